"""YAML export of a chosen design: the full design, its evaluation summary and provenance.

The file is a valid design file (``designspace evaluate`` reads it back); the extra ``provenance``
records the package version, the catalogue hashes, and the seed and study/trial of a search when
given.
"""

from __future__ import annotations

import platform
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from .. import __version__
from ..catalogs import Catalogs, load_catalogs
from ..files import atomic_write_text, dump_yaml
from .duty import DutyCycle
from .evaluate import evaluate
from .schema import Design, Requirements


def export_dict(
    design: Design,
    requirements: Requirements | None = None,
    catalogs: Catalogs | None = None,
    duty: DutyCycle | None = None,
    **search_info: Any,
) -> dict:
    """The design file with its evaluation summary and provenance (a valid design file)."""
    catalogs = catalogs or load_catalogs()
    ev = evaluate(design, requirements, catalogs, duty=duty)
    data = design.model_dump(mode="json")
    data["provenance"] = {
        **(design.provenance or {}),
        "exported_by": f"designspace {__version__}",
        "exported_at": datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "python": platform.python_version(),
        "catalog_sha256": catalogs.hashes(),
        "requirements": ev.requirements.model_dump(mode="json"),
        "checks_passed": ev.passed,
        "failed_checks": [c.name for c in ev.checks if not c.passed and c.severity == "required"],
        "evaluation": {
            c.name: {
                "value": c.as_dict()["value"],
                "limit": c.as_dict()["limit"],
                "unit": c.unit,
                "passed": bool(c.passed),
            }
            for c in ev.checks
        },
        **{k: v for k, v in search_info.items() if v is not None},
    }
    return data


def export_yaml(
    design: Design,
    path: str | Path,
    requirements: Requirements | None = None,
    catalogs: Catalogs | None = None,
    **search_info: Any,
) -> Path:
    """Write the export atomically (temporary file, then rename)."""
    return atomic_write_text(
        path, export_text(export_dict(design, requirements, catalogs, **search_info))
    )


def export_text(exported: dict) -> str:
    """The text of an export (:func:`export_dict`'s record): what :func:`export_yaml` writes and
    the dashboard offers for download."""
    return "# designspace design export (SI units)\n" + dump_yaml(exported)
