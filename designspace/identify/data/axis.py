"""Axes and logs from elsewhere (``../shared/rig-log-format.md``): a linear axis's time, position
and force, or a rotary axis's time, angle and torque, read as the loop's ratio-1 drive (1 m or
1 rad of travel per rad, the force or torque as the torque). What columns and declared fields an
axis has is its mechanism's (``log_columns``, ``log_fields``): a new kind of axis is a mechanism."""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd  # the axis columns through its CSV parser

from ...errors import LogError
from ...models.mechanisms import get_mechanism
from .contract import Declared, RigLog, number, ranged, read_sensors, sidecar_path
from .plausibility import checked_log

# ----------------------------------------------------------------------------- axes
# each axis mechanism (``axis_log``) declares its own log contract: ``log_columns`` (contract
# column -> the loop's column, required) and ``log_fields`` (declared field -> min, max, default)


def axis_declared(dec: Mapping[str, Any], mech: str, label: str) -> Declared:
    """An axis's declared quantities (its mechanism's ``log_fields``), as the loop's ratio-1 drive
    (1 m or 1 rad of travel per rad); the virtual rig simulates an axis through the same drive."""
    fields = get_mechanism(mech).log_fields
    v = {}
    for name, (lo, hi, default) in fields.items():
        if name not in dec:
            if default is None:
                raise LogError(f"{label}: field declared.{name} is missing (a {mech} declares it)")
            v[name] = default
            continue
        v[name] = ranged(dec[name], f"{label}: field declared.{name}", lo, hi)
    unknown = [k for k in dec if k not in fields and k != "mechanism"]
    if unknown:
        raise LogError(
            f"{label}: field declared.{unknown[0]}: not a {mech} quantity "
            f"(valid: {', '.join(fields)})"
        )
    return Declared(
        mechanism=mech,
        lever_length_m=1e3,
        central_height_m=1.0,
        screw_lead_m=2 * math.pi,
        carrier_mass_kg=0.0,
        drive_inertia_kg_m2=1e-9,
        **get_mechanism(mech).loop_declared(v),
    )


def _axis_data(
    csv_path: Path, meta: Mapping[str, Any], label: str, side: str, columns: Mapping
) -> dict[str, np.ndarray]:
    """The contract columns of an axis log, through the sidecar's ``columns:`` map."""

    cmap = meta.get("columns") or {}
    if not isinstance(cmap, dict):
        raise LogError(f"{side}: field columns is not a mapping")
    for col, spec in cmap.items():
        if col not in columns:
            raise LogError(
                f"{side}: field columns.{col}: not a contract column ({', '.join(columns)})"
            )
        if not isinstance(spec, dict) or not isinstance(spec.get("from"), str):
            raise LogError(f"{side}: field columns.{col}.from: the source column is missing")
        if "scale" in spec:
            number(spec["scale"], f"{side}: field columns.{col}.scale")
    try:
        with open(csv_path, encoding="utf-8") as fh:
            df = pd.read_csv(fh)
    except UnicodeDecodeError:
        raise LogError(
            f"{label}: not a UTF-8 text file (compressed, or another encoding?)"
        ) from None
    except (pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
        raise LogError(f"{label}: not a CSV file ({str(exc).splitlines()[0][:120]})") from None
    header = [str(h).strip() for h in df.columns]
    df.columns = header
    out = {}
    for col, (_, required) in columns.items():
        spec = cmap.get(col, {"from": col})
        src = spec["from"]
        if src not in header:
            if not required:
                continue
            where = f"field columns.{col}.from" if col in cmap else "header"
            raise LogError(f"{label}: column {src!r} not in the file ({side} {where})")
        x = pd.to_numeric(df[src], errors="coerce").to_numpy(dtype=float)
        bad = np.flatnonzero(~np.isfinite(x))
        if bad.size:
            cell = df[src].iloc[bad[0]]
            raise LogError(
                f"{label} row {int(bad[0]) + 2} column {src}: {cell!r} is not a finite number"
            )
        out[col] = x * float(spec.get("scale", 1.0))
    if len(out["time_s"]) < 10:
        raise LogError(f"{label}: only {len(out['time_s'])} data rows")
    return out


def read_axis_log(csv_path: Path, meta: Mapping[str, Any], mech: str) -> RigLog:
    """An axis log as the loop reads it: position as the angle, force as the torque (a linear
    axis), or angle and torque as they are (a rotary axis)."""
    side = str(sidecar_path(csv_path))
    dec = meta.get("declared")
    declared = axis_declared(dec, mech, side)
    columns = get_mechanism(mech).log_columns
    cols = _axis_data(csv_path, meta, str(csv_path), side, columns)
    loop = {columns[name][0]: x for name, x in cols.items()}
    t, x = loop["time_s"], loop["motor_angle_rad"]
    bad = np.flatnonzero(np.diff(t) <= 0)
    if bad.size:
        raise LogError(f"{csv_path} row {int(bad[0]) + 3} column time_s: does not increase")
    loop.setdefault("motor_speed_rad_s", np.gradient(x, t))
    # the same sensor: the position channel has nothing to add
    loop["seat_position_m"] = x.copy()
    return checked_log(csv_path, meta, declared, loop, (), read_sensors(meta, side))
