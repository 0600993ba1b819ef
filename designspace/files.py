"""File helpers: YAML read with one-line errors, and atomic writes (temp file, then rename)."""

from __future__ import annotations

import math
import os
import sys
import tempfile
from pathlib import Path
from typing import Any

import yaml

from .errors import DesignError


def read_yaml(path: str | Path, error_cls=DesignError) -> Any:
    path = Path(path)
    if not path.is_file():
        raise error_cls(f"{path}: file not found")
    try:
        return yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" line {mark.line + 1}" if mark is not None else ""
        raise error_cls(
            f"{path}{where}: invalid YAML ({getattr(exc, 'problem', None) or 'parse error'})"
        ) from None
    except UnicodeDecodeError:
        raise error_cls(f"{path}: not a UTF-8 text file") from None


def atomic_write_text(path: str | Path, text: str) -> Path:
    """Write ``text`` to ``path`` through a temporary file in the same folder and a rename."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    return path


def dump_yaml(data: Any) -> str:
    return yaml.safe_dump(data, sort_keys=False, allow_unicode=True)


def parse_finite(text: str, where: str, error_cls=DesignError) -> float:
    """``float(text)``, or a one-line ``error_cls`` naming ``where`` when it is not a finite
    number."""
    try:
        value = float(text)
    except ValueError:
        raise error_cls(f"{where}: {text!r} is not a number") from None
    if not math.isfinite(value):
        raise error_cls(f"{where}: {text!r} is not a finite number")
    return value


def write_doc_or_print(text: str, path: str | Path | None) -> None:
    """A generated document: written atomically to ``path``, or printed when no path is given."""
    if path:
        atomic_write_text(path, text)
    else:
        sys.stdout.write(text + "\n")
