"""Linear axes and logs from elsewhere (``../shared/rig-log-format.md``): time, axis position and
force, read as the loop's ratio-1 drive (1 m of travel per rad, the force as the torque)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd  # the axis columns through its CSV parser

from ...errors import LogError
from .contract import Declared, RigLog, number, ranged, read_sensors, sidecar_path
from .plausibility import checked_log

# ----------------------------------------------------------------------------- linear axes
AXIS_COLUMNS = ("time_s", "axis_position_m", "force_N")


AXIS_OPTIONAL = ("axis_position_ref_m",)


AXIS_FIELDS = {
    # name: (min, max, required)
    "moving_mass_kg": (1e-3, 1e5, True),
    "gravity_along_axis_m_s2": (-30.0, 30.0, True),
    "coulomb_friction_N": (0.0, 1e5, True),
    "viscous_N_s_m": (0.0, 1e7, True),
    "force_gain": (1e-6, 1e6, True),
    "spring_stiffness_N_m": (0.0, 1e9, False),
    "spring_preload_N": (-1e6, 1e6, False),
}


def axis_declared(dec: Mapping[str, Any], mech: str, label: str) -> Declared:
    """A linear axis's declared quantities, as the loop's ratio-1 drive (1 m of travel per rad);
    the virtual rig simulates an axis through the same drive."""
    v = {}
    for name, (lo, hi, required) in AXIS_FIELDS.items():
        if name not in dec:
            if required:
                raise LogError(
                    f"{label}: field declared.{name} is missing (a linear axis declares it)"
                )
            v[name] = 0.0
            continue
        v[name] = ranged(dec[name], f"{label}: field declared.{name}", lo, hi)
    return Declared(
        mechanism=mech,
        lever_length_m=1e3,
        central_height_m=1.0,
        screw_lead_m=2 * math.pi,
        carrier_mass_kg=0.0,
        seat_mass_kg=v["moving_mass_kg"],
        drive_inertia_kg_m2=1e-9,
        torque_constant=v["force_gain"],
        spring_stiffness_N_m=v["spring_stiffness_N_m"],
        spring_preload_N=v["spring_preload_N"],
        coulomb_friction_Nm=v["coulomb_friction_N"],
        gravity_m_s2=v["gravity_along_axis_m_s2"],
        viscous_Nm_s_rad=v["viscous_N_s_m"],
    )


def _axis_data(
    csv_path: Path, meta: Mapping[str, Any], label: str, side: str
) -> dict[str, np.ndarray]:
    """The contract columns of a linear-axis log, through the sidecar's ``columns:`` map."""

    cmap = meta.get("columns") or {}
    if not isinstance(cmap, dict):
        raise LogError(f"{side}: field columns is not a mapping")
    for col, spec in cmap.items():
        if col not in AXIS_COLUMNS + AXIS_OPTIONAL:
            raise LogError(
                f"{side}: field columns.{col}: not a contract column "
                f"({', '.join(AXIS_COLUMNS + AXIS_OPTIONAL)})"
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
    for col in AXIS_COLUMNS + AXIS_OPTIONAL:
        spec = cmap.get(col, {"from": col})
        src = spec["from"]
        if src not in header:
            if col in AXIS_OPTIONAL:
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
    """A linear-axis log as the loop reads it: position as the angle, force as the torque."""
    side = str(sidecar_path(csv_path))
    dec = meta.get("declared")
    declared = axis_declared(dec, mech, side)
    cols = _axis_data(csv_path, meta, str(csv_path), side)
    t, x = cols["time_s"], cols["axis_position_m"]
    bad = np.flatnonzero(np.diff(t) <= 0)
    if bad.size:
        raise LogError(f"{csv_path} row {int(bad[0]) + 3} column time_s: does not increase")
    data = {
        "time_s": t,
        "motor_angle_rad": x,
        "motor_speed_rad_s": np.gradient(x, t),
        "torque_ref_Nm": cols["force_N"],
        "seat_position_m": x.copy(),  # the same sensor: the position channel has nothing to add
    }
    if "axis_position_ref_m" in cols:
        data["angle_ref_rad"] = cols["axis_position_ref_m"]
    return checked_log(csv_path, meta, declared, data, (), read_sensors(meta, side))
