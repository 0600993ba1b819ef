"""What identification reports: the contract JSON (``../shared/rig-log-format.md``) and the
calibration that ``identify --update`` writes into a design file."""

from __future__ import annotations

import fcntl
import os
from contextlib import contextmanager
from datetime import UTC, datetime
from pathlib import Path

from ..models.mechanisms import get_mechanism
from .selection import Diagnosis


def contract_names(mechanism: str):
    """The contract's names for a mechanism's channels, RMS keys and parameters (linear axes
    report force in N where the loop computes a "torque")."""
    mech = get_mechanism(mechanism)
    chan = {k: v[0] for k, v in mech.channel_names.items()}
    keys = {f"{k}_rms_Nm": v[1] for k, v in mech.channel_names.items()}

    def param(name):
        for old, new in mech.param_suffixes:
            if name.endswith(old):
                return None if new is None else name[: -len(old)] + new
        return name

    def params(d):
        out = {}
        for k, v in d.items():
            n = param(k)
            if n is not None:
                out[n] = v
        return out

    return chan, keys, params


def contract_json(diag: Diagnosis) -> dict:
    logs = [c.log for c in diag.contexts]
    chan, keys, params = contract_names(logs[0].declared.mechanism)
    channels = sorted(
        {ch for c in diag.contexts for ch in c.channels}, key=["torque", "position"].index
    )
    before = {keys.get(k, k): v for k, v in diag.before.items()}
    after = {keys.get(k, k): v for k, v in diag.after.items()}
    return {
        "log": logs[0].csv_path.name if len(logs) == 1 else [lg.csv_path.name for lg in logs],
        "experiment": logs[0].experiment if len(logs) == 1 else [lg.experiment for lg in logs],
        "channels": [chan.get(ch, ch) for ch in channels],
        "before": before,
        "after": after,
        "effects_added": [
            {
                "effect": e.effect,
                "params": params(e.params),
                "uncertainty": params(e.uncertainty),
                "evidence": e.evidence,
                "error_drop": float(e.error_drop),
                "ambiguous_with": list(e.ambiguous_with),
            }
            for e in diag.effects_added
        ],
        "candidates": diag.candidates,
        "unexplained_residual": bool(diag.unexplained),
        "residual_note": diag.residual_note,
        "warnings": list(diag.warnings),
        "selection": diag.selection,
    }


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
    under an advisory lock so that concurrent updates queue)."""
    design_path = Path(design_path)
    with folder_lock(design_path.resolve().parent):
        _update_locked(design_path, diag, log_names)


def calibrated(data: dict, diag: Diagnosis, log_names, source: str = "design") -> dict:
    """A design file's mapping with the identified effects in its calibration (validated)."""
    from ..design.schema import design_from_dict

    data = dict(data)
    cal = dict(data.get("calibration") or {})
    for e in diag.effects_added:
        cal[e.effect] = {
            k: (float(v) if isinstance(v, (int, float)) else v) for k, v in e.params.items()
        }
    cal["provenance"] = {
        "source": "designspace identify",
        "logs": list(log_names),
        "date": datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
    }
    data["calibration"] = cal
    design_from_dict(data, source)  # still a valid design
    return data


def _update_locked(design_path: Path, diag, log_names) -> None:
    from ..files import atomic_write_text, read_yaml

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
