"""Rig logs (``../shared/rig-log-format.md``): a CSV of samples and a YAML sidecar with the
declared hardware.

``read_log`` validates both files and returns a frozen :class:`RigLog`; every problem is one line
naming the file and the row, column or field. ``write_log`` writes both files atomically.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd  # every log is read through its CSV parser

from ..constants import GRAVITY_M_S2
from ..errors import LogError, ParameterError
from ..files import atomic_write_text, dump_yaml, parse_finite, read_yaml
from ..models.mechanisms import get_mechanism, mechanism_names

REQUIRED_COLUMNS = (
    "time_s",
    "motor_angle_rad",
    "motor_speed_rad_s",
    "torque_ref_Nm",
    "seat_position_m",
)
OPTIONAL_COLUMNS = ("seat_accel_m_s2", "angle_ref_rad")
EXPERIMENTS = ("slow_sine", "presliding", "spring", "locked", "speed_step", "free")
DECLARED_FIELDS = {
    # name: (min, max) physical range
    "lever_length_m": (1e-3, 5.0),
    "central_height_m": (1e-4, 5.0),
    "screw_lead_m": (1e-4, 0.2),
    "carrier_mass_kg": (0.0, 1e4),
    "seat_mass_kg": (0.0, 1e4),
    "drive_inertia_kg_m2": (1e-8, 10.0),
    "torque_constant": (1e-3, 1e3),
    "spring_stiffness_N_m": (0.0, 1e9),
    "spring_preload_N": (-1e6, 1e6),
    "coulomb_friction_Nm": (0.0, 1e3),
    "gravity_m_s2": (0.0, 30.0),
}
# sensor resolutions when the sidecar's optional ``sensors`` mapping does not give them (paper §5.2)
DEFAULT_ENCODER_COUNTS = 131072  # rotary encoder counts per revolution in identification mode
DEFAULT_POSITION_RESOLUTION_M = 2e-6  # linear (seat-position) encoder resolution [m]
SENSOR_FIELDS = {
    # name: (min, max)
    "encoder_counts_per_rev": (1.0, 1e9),
    "seat_position_resolution_m": (1e-12, 1e-2),
}
# plausibility limits that catch unit mistakes (degrees for radians, mm for m)
MAX_SPEED_RAD_S = 2000.0
MAX_TORQUE_NM = 2000.0


@dataclass(frozen=True)
class Declared:
    mechanism: str
    lever_length_m: float
    central_height_m: float
    screw_lead_m: float
    carrier_mass_kg: float
    seat_mass_kg: float
    drive_inertia_kg_m2: float
    torque_constant: float
    spring_stiffness_N_m: float
    spring_preload_N: float
    coulomb_friction_Nm: float
    gravity_m_s2: float
    viscous_Nm_s_rad: float = 0.0  # declared viscous friction (linear axes declare it)

    def as_dict(self) -> dict[str, Any]:
        return dict(self.__dict__)


@dataclass(frozen=True)
class RigLog:
    csv_path: Path
    experiment: str
    description: str
    excitation: Mapping[str, Any]
    declared: Declared
    data: Mapping[str, np.ndarray]
    extra_columns: tuple[str, ...] = field(default=())
    sensors: Mapping[str, float] = field(default_factory=dict)  # optional sidecar resolutions
    window_s: tuple[float, float] | None = None  # the time window kept (None: the whole log)
    warnings: tuple[str, ...] = ()  # plausibility warnings (the data may still be right)

    @property
    def n(self) -> int:
        return len(self.data["time_s"])

    @property
    def dt_s(self) -> float:
        return float(np.median(np.diff(self.data["time_s"])))


def sidecar_path(csv_path: str | Path) -> Path:
    return Path(csv_path).with_suffix(".yaml")


def _declared_from_design(path: Path, where: str) -> dict[str, Any]:
    from ..catalogs import load_catalogs
    from ..design.evaluate import resolve
    from ..design.schema import load_design
    from ..errors import DesignError

    try:
        d = load_design(path)
        p = resolve(d, load_catalogs())
    except DesignError as exc:
        raise LogError(f"{where}: declared.design: {exc}") from None
    return {
        "mechanism": d.mechanism,
        "lever_length_m": d.geometry.lever_length_m,
        "central_height_m": 0.5 * (d.geometry.seat_height_low_m + d.geometry.seat_height_high_m),
        "screw_lead_m": p.lead_m,
        "carrier_mass_kg": d.masses.carrier_mass_kg,
        "seat_mass_kg": d.masses.seat_mass_kg,
        "drive_inertia_kg_m2": p.motor_inertia_kg_m2
        + p.coupling_inertia_kg_m2
        + p.screw_inertia_kg_m2,
        "torque_constant": p.torque_constant,
        "spring_stiffness_N_m": p.spring_rate_N_m * p.spring_count,
        "spring_preload_N": 0.0,
        "coulomb_friction_Nm": p.coulomb_friction_Nm,
        "gravity_m_s2": GRAVITY_M_S2,
    }


def _read_sidecar(path: Path) -> tuple[dict, Declared]:
    label = str(path)
    if not path.is_file():
        raise LogError(f"{label}: sidecar file not found (a log is NAME.csv plus NAME.yaml)")
    meta = read_yaml(path, LogError)
    if not isinstance(meta, dict):
        raise LogError(f"{label}: expected a mapping at the top level")
    exp = meta.get("experiment")
    if exp is None:
        raise LogError(f"{label}: field experiment is missing")
    if exp not in EXPERIMENTS:
        raise LogError(f"{label}: field experiment: {exp!r} not one of {', '.join(EXPERIMENTS)}")
    dec = meta.get("declared")
    if not isinstance(dec, dict):
        raise LogError(f"{label}: field declared is missing or not a mapping")
    if "design" in dec:
        dpath = Path(dec["design"])
        if not dpath.is_absolute():
            dpath = (path.parent / dpath).resolve()
        dec = {
            **_declared_from_design(dpath, label),
            **{k: v for k, v in dec.items() if k != "design"},
        }
    mech = dec.get("mechanism")
    if mech is None:
        raise LogError(f"{label}: field declared.mechanism is missing")
    try:
        get_mechanism(mech)
    except ParameterError:
        raise LogError(
            f"{label}: field declared.mechanism: {mech!r} not one of {', '.join(mechanism_names())}"
        ) from None
    if get_mechanism(mech).axis_log:
        return meta, axis_declared(dec, mech, label)
    values = {}
    for name, (lo, hi) in DECLARED_FIELDS.items():
        if name not in dec:
            raise LogError(f"{label}: field declared.{name} is missing")
        values[name] = _ranged(dec[name], f"{label}: field declared.{name}", lo, hi)
    if values["lever_length_m"] <= values["central_height_m"]:
        raise LogError(
            f"{label}: field declared.lever_length_m: {values['lever_length_m']:g} is shorter than "
            f"declared.central_height_m ({values['central_height_m']:g}); the lever cannot reach "
            "the central position"
        )
    return meta, Declared(mechanism=mech, **values)


def _ranged(v, where: str, lo: float, hi: float, what: str = "physical range") -> float:
    """A finite number within ``[lo, hi]``, or a one-line error naming ``where``."""
    x = _number(v, where)
    if not lo <= x <= hi:
        raise LogError(f"{where}: {x:g} outside its {what} [{lo:g}, {hi:g}]")
    return x


def _number(v, where: str) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise LogError(f"{where}: {v!r} is not a finite number")
    return float(v)


def _read_sensors(meta: Mapping[str, Any], label: str) -> dict[str, float]:
    """The optional ``sensors`` mapping: resolutions that replace the defaults of paper §5.2."""
    sensors = meta.get("sensors")
    if sensors is None:
        return {}
    if not isinstance(sensors, dict):
        raise LogError(f"{label}: field sensors is not a mapping")
    out = {}
    for name, v in sensors.items():
        if name not in SENSOR_FIELDS:
            raise LogError(
                f"{label}: field sensors.{name}: unknown (valid: {', '.join(SENSOR_FIELDS)})"
            )
        lo, hi = SENSOR_FIELDS[name]
        out[name] = _ranged(v, f"{label}: field sensors.{name}", lo, hi, "range")
    return out


MAX_LOG_ROWS = 2_000_000  # about 17 minutes at 2 kHz
BYTES_PER_ROW = 1500  # peak memory of read + identification per row (benchmarks/bench_identify.py)


def estimated_rows(csv_path: Path) -> int:
    """Rows of a CSV estimated from its size and the length of its first lines (no full read)."""
    size = csv_path.stat().st_size
    with open(csv_path, "rb") as fh:
        head = fh.read(1 << 16)
    lines = head.count(b"\n")
    if lines < 2:
        return lines
    return int(size / (len(head) / lines))


def _check_size(csv_path: Path) -> None:
    """Refuse, before reading it, a log whose identification would not fit the memory bound."""
    rows = estimated_rows(csv_path)
    if rows > MAX_LOG_ROWS:
        raise LogError(
            f"{csv_path}: about {rows:,} rows ({csv_path.stat().st_size / 1e6:.0f} MB); "
            f"identification needs about {BYTES_PER_ROW} bytes per row, so logs are limited to "
            f"{MAX_LOG_ROWS:,} rows (about {MAX_LOG_ROWS * BYTES_PER_ROW / 1e9:.0f} GB): split it "
            "into files of at most that many rows, each with a copy of the sidecar, and identify "
            "them together"
        )


def read_log(csv_path: str | Path) -> RigLog:
    """Read and validate a rig log: ``NAME.csv`` and its sidecar ``NAME.yaml``.

    Parameters
    ----------
    csv_path : str or Path
        The CSV of samples; the sidecar is the same path with the suffix ``.yaml``.

    Returns
    -------
    RigLog
        The experiment, the declared hardware (SI: lengths [m], masses [kg], inertia [kg m^2],
        torques [N m], stiffness [N/m]), optional sensor resolutions, and the columns as float
        arrays (``time_s`` [s], ``motor_angle_rad`` [rad], ``motor_speed_rad_s`` [rad/s],
        ``torque_ref_Nm`` [N m], ``seat_position_m`` [m], ...).

    Raises
    ------
    LogError
        One line naming the file and the row, column or field that breaks the contract.
    """
    csv_path = Path(csv_path)
    label = str(csv_path)
    if not csv_path.is_file():
        raise LogError(f"{label}: file not found")
    _check_size(csv_path)
    meta, declared = _read_sidecar(sidecar_path(csv_path))
    if get_mechanism(declared.mechanism).axis_log:
        return read_axis_log(csv_path, meta, declared.mechanism)
    data, header = _fast_read(csv_path)
    if data is None:
        data, header = _validating_read(csv_path, label)
    wanted = [c for c in header if c in REQUIRED_COLUMNS or c in OPTIONAL_COLUMNS]
    t = data["time_s"]
    bad = np.flatnonzero(np.diff(t) <= 0)
    if bad.size:
        r = int(bad[0]) + 3
        raise LogError(
            f"{label} row {r} column time_s: {t[bad[0] + 1]!r} does not increase (previous "
            f"{t[bad[0]]!r})"
        )
    _check_ranges(label, data, declared)
    sensors = _read_sensors(meta, str(sidecar_path(csv_path)))
    return _checked_log(
        csv_path, meta, declared, data, tuple(c for c in header if c not in wanted), sensors
    )


def _checked_log(csv_path, meta, declared, data, extra_columns, sensors) -> RigLog:
    """The RigLog of a read sidecar and columns, after the plausibility checks (which raise, or
    leave their warnings on the log)."""
    from .plausibility import check_log

    log = RigLog(
        csv_path,
        meta["experiment"],
        str(meta.get("description", "")),
        dict(meta.get("excitation") or {}),
        declared,
        data,
        extra_columns,
        sensors,
    )
    warnings = check_log(log)
    return replace(log, warnings=tuple(warnings)) if warnings else log


def _fast_read(csv_path: Path):
    """pandas' C parser for well-formed files; ``(None, None)`` sends anything unusual to the
    validating reader."""

    try:
        df = pd.read_csv(csv_path, skipinitialspace=True)
    except Exception:  # noqa: BLE001 - any parser complaint: let the validating reader name the place
        return None, None
    header = [str(h).strip() for h in df.columns]
    if (
        any(c not in header for c in REQUIRED_COLUMNS)
        or len(set(header)) != len(header)
        or len(df) < 10
    ):
        return None, None
    wanted = [c for c in header if c in REQUIRED_COLUMNS or c in OPTIONAL_COLUMNS]
    try:
        arr = df[wanted].to_numpy(dtype=float)
    except (ValueError, TypeError):
        return None, None
    if not np.all(np.isfinite(arr)) or df.isna().to_numpy().any():
        return None, None
    return {c: arr[:, j].copy() for j, c in enumerate(wanted)}, header


def _validating_read(csv_path: Path, label: str):
    with open(csv_path, newline="", encoding="utf-8", errors="strict") as fh:
        try:
            head = fh.read(1 << 16)
        except UnicodeDecodeError:
            raise LogError(
                f"{label}: not a UTF-8 text file (compressed, or another encoding?)"
            ) from None
        fh.seek(0)
        if "\x00" in head:
            raise LogError(f"{label}: not a text file (binary content)")
        reader = csv.reader(fh)
        try:
            header = [h.strip() for h in next(reader)]
        except StopIteration:
            raise LogError(f"{label}: empty file (no header row)") from None
        except csv.Error as exc:
            raise LogError(f"{label} row 1: {exc}") from None
        missing = [c for c in REQUIRED_COLUMNS if c not in header]
        if missing:
            raise LogError(f"{label}: header lacks required column(s) {', '.join(missing)}")
        if len(set(header)) != len(header):
            raise LogError(f"{label}: duplicate column names in the header")
        wanted = [c for c in header if c in REQUIRED_COLUMNS or c in OPTIONAL_COLUMNS]
        idx = [header.index(c) for c in wanted]
        rows = []
        for rownum, cells in enumerate(reader, start=2):
            if len(cells) != len(header):
                raise LogError(
                    f"{label} row {rownum}: {len(cells)} cells, header has {len(header)} "
                    "(truncated or malformed row)"
                )
            vals = []
            for c, i in zip(wanted, idx):
                cell = cells[i].strip()
                if cell == "":
                    raise LogError(f"{label} row {rownum} column {c}: missing value")
                vals.append(parse_finite(cell, f"{label} row {rownum} column {c}", LogError))
            rows.append(vals)
    if len(rows) < 10:
        raise LogError(f"{label}: only {len(rows)} data rows")
    arr = np.asarray(rows)
    return {c: arr[:, j].copy() for j, c in enumerate(wanted)}, header


def _check_ranges(label: str, data: Mapping[str, np.ndarray], d: Declared) -> None:
    th_min, th_max = get_mechanism(d.mechanism).motor_angle_travel_rad(
        d.lever_length_m, d.central_height_m, d.screw_lead_m
    )
    th = data["motor_angle_rad"]
    for i in (int(np.argmax(th)), int(np.argmin(th))):
        if not th_min < th[i] < th_max:
            raise LogError(
                f"{label} row {i + 2} column motor_angle_rad: {th[i]:.6g} rad is outside the "
                "declared mechanism's "
                f"travel ({th_min:.4g} to {th_max:.4g} rad); degrees instead of radians?"
            )
    w = data["motor_speed_rad_s"]
    i = int(np.argmax(np.abs(w)))
    if abs(w[i]) > MAX_SPEED_RAD_S:
        raise LogError(
            f"{label} row {i + 2} column motor_speed_rad_s: {w[i]:.6g} exceeds {MAX_SPEED_RAD_S:g} "
            "rad/s; rpm or deg/s instead of rad/s?"
        )
    z = data["seat_position_m"]
    i = int(np.argmax(np.abs(z)))
    if abs(z[i]) > d.lever_length_m:
        raise LogError(
            f"{label} row {i + 2} column seat_position_m: {z[i]:.6g} m is larger than the lever "
            f"({d.lever_length_m:g} m); mm instead of m?"
        )
    tq = data["torque_ref_Nm"]
    i = int(np.argmax(np.abs(tq)))
    if abs(tq[i]) > MAX_TORQUE_NM:
        raise LogError(
            f"{label} row {i + 2} column torque_ref_Nm: {tq[i]:.6g} exceeds {MAX_TORQUE_NM:g} N m"
        )


def write_log(
    csv_path: str | Path, data: Mapping[str, np.ndarray], sidecar: Mapping[str, Any]
) -> Path:
    """Write ``NAME.csv`` and ``NAME.yaml`` (each through a temporary file and a rename)."""
    csv_path = Path(csv_path)
    cols = [c for c in (*REQUIRED_COLUMNS, *OPTIONAL_COLUMNS) if c in data] + [
        c for c in data if c not in REQUIRED_COLUMNS + OPTIONAL_COLUMNS
    ]
    arr = np.column_stack([np.asarray(data[c], dtype=float) for c in cols])
    lines = [",".join(cols)]
    lines += [",".join(f"{v:.10g}" for v in row) for row in arr]
    atomic_write_text(sidecar_path(csv_path), dump_yaml(dict(sidecar)))
    atomic_write_text(csv_path, "\n".join(lines) + "\n")
    return csv_path


def read_log_bytes(csv_name: str, csv_bytes: bytes, yaml_name: str, yaml_bytes: bytes) -> RigLog:
    """Read a log pair given as bytes (an upload): through a temporary folder that is removed
    again, with error messages that name ``csv_name`` and ``yaml_name``, not the temporary files."""
    import tempfile

    with tempfile.TemporaryDirectory(prefix="designspace-upload-") as d:
        stem = Path(csv_name).stem or "upload"
        path = Path(d) / f"{stem}.csv"
        path.write_bytes(csv_bytes)
        sidecar_path(path).write_bytes(yaml_bytes)
        try:
            return read_log(path)
        except LogError as exc:
            msg = str(exc).replace(str(sidecar_path(path)), yaml_name).replace(str(path), csv_name)
            raise LogError(msg) from None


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
        v[name] = _ranged(dec[name], f"{label}: field declared.{name}", lo, hi)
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
            _number(spec["scale"], f"{side}: field columns.{col}.scale")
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
    return _checked_log(csv_path, meta, declared, data, (), _read_sensors(meta, side))


MIN_WINDOW_SAMPLES = 200  # a time window shorter than this leaves too little to fit or judge


def parse_time_window(text: str, where: str = "--time-window") -> tuple[float, float]:
    """``"T0:T1"`` (seconds, either side may be empty) as a pair of floats; one-line error."""
    parts = str(text).split(":")
    if len(parts) != 2:
        raise LogError(f"{where}: {text!r} is not START:END in seconds (for example 0:12.4)")
    vals = []
    for p, default in zip(parts, (-math.inf, math.inf)):
        p = p.strip()
        if not p:
            vals.append(default)
            continue
        try:
            vals.append(parse_finite(p, where))
        except ParameterError as exc:
            raise LogError(str(exc)) from None
    if not vals[0] < vals[1]:
        raise LogError(f"{where}: {text!r}: the start must come before the end")
    return vals[0], vals[1]


def time_window(log: RigLog, start_s: float, end_s: float) -> RigLog:
    """The samples of ``log`` with ``start_s <= time_s < end_s`` (for fits and validation on
    held-out time blocks); one-line error if too few remain."""
    t = np.asarray(log.data["time_s"], float)
    keep = (t >= start_s) & (t < end_s)
    n = int(keep.sum())
    if n < MIN_WINDOW_SAMPLES:
        raise LogError(
            f"{log.csv_path}: time window {start_s:g} s to {end_s:g} s holds {n} samples "
            f"(the log runs from {t[0]:g} s to {t[-1]:g} s; at least {MIN_WINDOW_SAMPLES} needed)"
        )
    data = {k: np.asarray(v)[keep] for k, v in log.data.items()}
    return replace(log, data=data, window_s=(float(t[keep][0]), float(t[keep][-1])))
