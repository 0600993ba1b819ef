"""File helpers: YAML read with one-line errors, and atomic writes (temp file, then rename)."""

from __future__ import annotations

import json
import math
import os
import re
import sys
import tempfile
from pathlib import Path
from typing import Any

import yaml

from .errors import DesignError, OutputError

MAX_YAML_ALIASES = 100
MAX_YAML_BYTES = 16 * 2**20


MAX_YAML_DEPTH = 40  # no design, requirement or sidecar nests deeper than a few levels
# nodes of the document with every alias expanded: a hundred aliases of aliases nest into
# millions of values that a validation or a dump then walks (9 levels of 9 make 43 million)
MAX_YAML_EXPANDED_NODES = 200_000


class _StrictLoader(yaml.SafeLoader):
    """SafeLoader that refuses duplicate keys and more than ``MAX_YAML_ALIASES`` aliases."""

    def __init__(self, stream):
        super().__init__(stream)
        self._aliases = 0
        self._depth = 0

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            self._aliases += 1
            if self._aliases > MAX_YAML_ALIASES:
                mark = self.peek_event().start_mark
                raise yaml.constructor.ConstructorError(
                    None, None, f"more than {MAX_YAML_ALIASES} aliases (refused)", mark
                )
        self._depth += 1
        try:
            if self._depth > MAX_YAML_DEPTH:
                mark = self.peek_event().start_mark
                raise yaml.constructor.ConstructorError(
                    None, None, f"nested deeper than {MAX_YAML_DEPTH} levels (refused)", mark
                )
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def construct_document(self, node):
        size: dict[int, int] = {}

        def expanded(n) -> int:  # memoised on the node: an alias is the node it names
            if id(n) in size:
                return size[id(n)]
            size[id(n)] = 1  # a cycle counts once (the constructor builds it as one object)
            if isinstance(n, yaml.SequenceNode):
                total = 1 + sum(expanded(c) for c in n.value)
            elif isinstance(n, yaml.MappingNode):
                total = 1 + sum(expanded(k) + expanded(v) for k, v in n.value)
            else:
                total = 1
            size[id(n)] = total
            return total

        if expanded(node) > MAX_YAML_EXPANDED_NODES:
            raise yaml.constructor.ConstructorError(
                None,
                None,
                f"more than {MAX_YAML_EXPANDED_NODES} values once its aliases are expanded "
                "(refused)",
                node.start_mark,
            )
        return super().construct_document(node)

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            if isinstance(key, (str, int, float, bool)) and key in seen:
                raise yaml.constructor.ConstructorError(
                    None, None, f"duplicate key {key!r}", key_node.start_mark
                )
            seen.add(key)
        return super().construct_mapping(node, deep)


def load_yaml_text(text: str) -> Any:
    """``yaml.safe_load`` that refuses duplicate keys and alias bombs (raises yaml.YAMLError)."""
    return yaml.load(text, Loader=_StrictLoader)  # noqa: S506 - a SafeLoader subclass


def read_yaml(path: str | Path, error_cls=DesignError) -> Any:
    path = Path(path)
    if not path.is_file():
        raise error_cls(f"{path}: file not found")
    if path.stat().st_size > MAX_YAML_BYTES:
        raise error_cls(f"{path}: larger than {MAX_YAML_BYTES // 2**20} MiB (refused)")
    return parse_yaml_bytes(path.read_bytes(), str(path), error_cls)


def parse_yaml_bytes(raw: bytes, source: str, error_cls=DesignError) -> Any:
    """YAML from bytes (a file's, or an upload's), with one-line errors that name ``source``:
    too large, not UTF-8, invalid YAML (with its line)."""
    if len(raw) > MAX_YAML_BYTES:
        raise error_cls(f"{source}: larger than {MAX_YAML_BYTES // 2**20} MiB (refused)")
    try:
        return load_yaml_text(raw.decode("utf-8"))
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" line {mark.line + 1}" if mark is not None else ""
        raise error_cls(
            f"{source}{where}: invalid YAML ({getattr(exc, 'problem', None) or 'parse error'})"
        ) from None
    except UnicodeDecodeError:
        raise error_cls(f"{source}: not a UTF-8 text file") from None


def check_output_path(path: str | Path, what: str = "output") -> Path:
    """Refuse, in one line, an output that cannot be written safely: a folder, a device or other
    special file, a read-only file, a missing parent folder, a parent that is a file, no permission.

    Call it before long work; :func:`atomic_write_text` calls it again before writing.
    """
    path = Path(path)
    if path.exists() or path.is_symlink():
        if path.is_dir():
            raise OutputError(f"{what} {path}: is a folder, not a file")
        if not path.is_file():
            raise OutputError(
                f"{what} {path}: is not a regular file (device, pipe or socket): refused"
            )
        if not os.access(path, os.W_OK) or not (path.stat().st_mode & 0o222):
            raise OutputError(f"{what} {path}: is read-only: refused")
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.exists():
        raise OutputError(f"{what} {path}: folder {parent} does not exist")
    if not parent.is_dir():
        raise OutputError(f"{what} {path}: {parent} is a file, not a folder")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise OutputError(f"{what} {path}: no permission to write in {parent}")
    return path


def atomic_write_text(path: str | Path, text: str | bytes) -> Path:
    """Write ``text`` (or bytes) to ``path`` through a temporary file in the same folder and a
    rename."""
    path = check_output_path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    umask = os.umask(0)
    os.umask(umask)
    # a replaced file keeps its mode; a new one gets the usual mode
    os.chmod(tmp, (path.stat().st_mode & 0o7777) if path.is_file() else 0o666 & ~umask)
    try:
        with os.fdopen(fd, "wb" if isinstance(text, bytes) else "w") as fh:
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


# libyaml's emitter where PyYAML was built with it (its wheels are): the same text as the pure
# Python one, five times faster (a design's export is written on every explorer step)
_DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)


def dump_yaml(data: Any) -> str:
    return yaml.dump(data, Dumper=_DUMPER, sort_keys=False, allow_unicode=True)


_NUMBER = re.compile(r"^\s*[+-]?(\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?\s*$")


def parse_finite(text: str, where: str, error_cls=DesignError) -> float:
    """``float(text)``, or a one-line ``error_cls`` naming ``where`` when it is not a finite
    number. Only plain decimal notation: no ``7_1`` (Python reads it as 71), no hex, no words."""
    if not _NUMBER.match(text):
        shown = text if len(text) <= 40 else text[:37] + "..."
        word = text.strip().lower().lstrip("+-")
        kind = "finite number" if word in ("inf", "infinity", "nan") else "number"
        raise error_cls(f"{where}: {shown!r} is not a {kind}")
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


def json_safe(obj: Any, path: str = "", found: list | None = None) -> Any:
    """``obj`` with every NaN or infinity replaced by None; ``found`` collects where they were."""
    if isinstance(obj, float):
        if math.isfinite(obj):
            return obj
        if found is not None:
            found.append(path or "(value)")
        return None
    if isinstance(obj, dict):
        return {k: json_safe(v, f"{path}.{k}" if path else str(k), found) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_safe(v, f"{path}[{i}]", found) for i, v in enumerate(obj)]
    if hasattr(obj, "item") and callable(obj.item):  # numpy scalars
        return json_safe(obj.item(), path, found)
    return obj


def write_json(obj: Any, stream=None) -> None:
    """Valid JSON on ``stream`` (stdout): non-finite numbers become null, with one warning line."""
    found: list[str] = []
    clean = json_safe(obj, "", found)
    stream = stream or sys.stdout
    json.dump(clean, stream, indent=1, allow_nan=False)
    stream.write("\n")
    if found:
        more = f" and {len(found) - 3} more" if len(found) > 3 else ""
        where = ", ".join(found[:3])
        print(
            f"designspace: warning: non-finite values reported as null: {where}{more}",
            file=sys.stderr,
        )
