"""What identification reports: the contract JSON (``../shared/rig-log-format.md``) and the
calibration that ``identify --update`` writes into a design file."""

from __future__ import annotations

import fcntl
import os
from contextlib import contextmanager
from datetime import UTC, datetime
from pathlib import Path

from .diagnosis import Diagnosis


@contextmanager
def folder_lock(folder: Path):
    """An advisory exclusive lock on a folder (``flock``): concurrent updates of a file in it queue
    instead of losing one another's changes. Locking the folder, not the file, survives the
    atomic rename that replaces the file, and leaves no lock file behind."""
    fd = os.open(folder, os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        fcntl.flock(fd, fcntl.LOCK_UN)
        os.close(fd)


def update_design(design_path: Path, diag, log_names) -> None:
    """Write the identified effects into the design's calibration section (atomically, validated,
    under an advisory lock so that concurrent updates queue).

    Parameters
    ----------
    design_path : Path
        The design file, edited in place (comments and layout kept).
    diag : Diagnosis
        The identification whose effects it takes (SI parameters).
    log_names : sequence of str
        The logs the calibration came from (its provenance).

    Returns
    -------
    None
        The file is replaced atomically [no unit].
    """
    design_path = Path(design_path)
    with folder_lock(design_path.resolve().parent):
        _update_locked(design_path, diag, log_names)


def calibrated(data: dict, diag: Diagnosis, log_names, source: str = "design") -> dict:
    """A design file's mapping with the identified effects in its calibration (validated).

    Parameters
    ----------
    data : dict
        The design file's mapping (as read from its YAML).
    diag : Diagnosis
        The identification whose effects go into the ``calibration`` block, each under its
        name with its reported parameters (SI, the contract's names).
    log_names : sequence of str
        The logs the calibration came from (its provenance).
    source : str
        The name errors give for the design.

    Returns
    -------
    dict
        The mapping with ``calibration`` replaced (parameters in SI: torques [N m], ...), still a
        valid design.
    """
    from ...calibration import calibrated_values
    from ...design.schema import design_from_dict
    from ...errors import DesignError

    if not isinstance(data, dict):
        raise DesignError(f"{source}: expected a mapping at the top level (a design file)")
    mech = diag.contexts[0].mechanism
    data = dict(data)
    cal = dict(data.get("calibration") or {})
    for e in diag.effects_added:
        cal[e.effect] = {
            k: (float(v) if isinstance(v, (int, float)) else v) for k, v in e.params.items()
        }
    cal["provenance"] = {
        "source": "designspace identify",
        "mechanism": mech.name,  # the parameters are this mechanism's, in SI on the motor side
        "logs": list(log_names),
        "date": datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
    }
    data["calibration"] = cal
    # a log's parameters are in its own mechanism's units (a linear axis's friction in N): the
    # contract refuses them for a design of another mechanism, as the evaluation does
    try:
        calibrated_values(cal, data.get("mechanism"))
    except DesignError as exc:
        raise DesignError(f"{source}: {exc} ({', '.join(log_names)})") from None
    design_from_dict(data, source)  # still a valid design
    return data


def _update_locked(design_path: Path, diag, log_names) -> None:
    from ...files import atomic_write_text, read_yaml

    data = calibrated(read_yaml(design_path), diag, log_names, str(design_path))
    atomic_write_text(design_path, round_trip_update(design_path.read_text(), data["calibration"]))


def round_trip_update(text: str, calibration: dict) -> str:
    """``text`` (a design file) with its ``calibration`` section replaced, every comment, key
    order and layout elsewhere kept (ruamel.yaml's round trip). Keys of an existing calibration
    section are updated in place, so their comments stay too."""
    import io

    from ruamel.yaml import YAML

    yaml = YAML(typ="rt")
    yaml.preserve_quotes = True
    yaml.width = 100
    doc = yaml.load(text)
    cal = doc.get("calibration")
    if cal is None or not hasattr(cal, "items"):
        doc["calibration"] = calibration
    else:
        for key, value in calibration.items():
            if key in cal and hasattr(cal[key], "items") and isinstance(value, dict):
                for k in [k for k in cal[key] if k not in value]:
                    del cal[key][k]
                for k, v in value.items():
                    cal[key][k] = v
            else:
                cal[key] = value
    buf = io.StringIO()
    yaml.dump(doc, buf)
    return buf.getvalue()
