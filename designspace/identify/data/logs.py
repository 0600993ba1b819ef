"""Rig logs (``../shared/rig-log-format.md``): a CSV of samples and a YAML sidecar with the
declared hardware.

``read_log`` validates both files and returns a frozen :class:`RigLog`; every problem is one line
naming the file and the row, column or field. ``write_log`` writes both files atomically.
"""

from __future__ import annotations

import csv
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd  # every log is read through its CSV parser

from ...constants import GRAVITY_M_S2
from ...errors import LogError, ParameterError
from ...files import atomic_write_text, dump_yaml, parse_finite, read_yaml
from ...models.mechanisms import get_mechanism, mechanism_names
from .axis import axis_declared, read_axis_log
from .contract import (
    DECLARED_FIELDS,
    EXPERIMENTS,
    MAX_SPEED_RAD_S,
    MAX_TORQUE_NM,
    OPTIONAL_COLUMNS,
    REQUIRED_COLUMNS,
    Declared,
    RigLog,
    ranged,
    read_sensors,
    sidecar_path,
)
from .plausibility import checked_log


def _declared_from_design(path: Path, where: str) -> dict[str, Any]:
    from ...catalogs import load_catalogs
    from ...design.evaluate import resolve
    from ...design.schema import load_design
    from ...errors import DesignError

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
        values[name] = ranged(dec[name], f"{label}: field declared.{name}", lo, hi)
    if values["lever_length_m"] <= values["central_height_m"]:
        raise LogError(
            f"{label}: field declared.lever_length_m: {values['lever_length_m']:g} is shorter than "
            f"declared.central_height_m ({values['central_height_m']:g}); the lever cannot reach "
            "the central position"
        )
    return meta, Declared(mechanism=mech, **values)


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
    sensors = read_sensors(meta, str(sidecar_path(csv_path)))
    return checked_log(
        csv_path, meta, declared, data, tuple(c for c in header if c not in wanted), sensors
    )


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
    """Write ``NAME.csv`` and ``NAME.yaml`` (each through a temporary file and a rename).

    Parameters
    ----------
    csv_path : str or Path
        The CSV to write; the sidecar goes beside it.
    data : mapping of str to ndarray
        The columns (SI: time [s], angle [rad], speed [rad/s], torque [N m], position [m]).
    sidecar : mapping
        The sidecar's content (experiment, description, excitation, declared, ...).

    Returns
    -------
    Path
        The CSV written [no unit].
    """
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
    again, with error messages that name ``csv_name`` and ``yaml_name``, not the temporary files.

    Parameters
    ----------
    csv_name, yaml_name : str
        The two files' names as the user gave them.
    csv_bytes, yaml_bytes : bytes
        Their contents.

    Returns
    -------
    RigLog
        The log, as :func:`read_log` returns it (SI columns: time [s], angle [rad], ...).
    """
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


def sidecar_mismatch(csv_name: str, yaml_name: str) -> str | None:
    """A warning when an uploaded sidecar does not carry its log's name (``NAME.csv`` with
    ``NAME.yaml``, the contract's pairing): it is read as that log's sidecar all the same, and
    the user is told, naming both; None when the names pair."""
    if Path(csv_name).stem == Path(yaml_name).stem:
        return None
    return (
        f"{yaml_name} is read as the sidecar of {csv_name}, though the names differ (the contract "
        f"pairs NAME.csv with NAME.yaml): check that it describes this log"
    )
