"""Plausibility of a log before any fit: units, sample period, dead channels, the experiment.

A log can pass every format check and still be wrong in a way that no fit survives: time in
milliseconds, an angle in degrees, a seat position in millimetres, a dead encoder, a sidecar that
names the wrong mechanism or an experiment the data contradict. Each check compares two things
that must agree (the logged speed and the angle's rate of change; the seat position and what the
declared kinematics make of the angle) or that must differ (a channel and a constant). Where the
data cannot be right, :func:`check_log` raises a one-line :class:`~designspace.errors.LogError`
naming the quantity and the likely cause; where they may still be right, it returns a warning.
:func:`model_warnings` adds the checks that need the declared model's prediction.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ...errors import LogError
from ...models.drive import nut_travel_per_motor_angle_m
from ...models.mechanisms import get_mechanism
from .contract import DEFAULT_ENCODER_COUNTS, DEFAULT_POSITION_RESOLUTION_M, RigLog
from .sensors import compare_sensors, measured_sensors

LOCKED_MAX_TRAVEL_M = 1e-3  # a locked seat moves less (paper 6.5.2: 0.23 mm of lock deflection)
MIN_SAMPLES = 200  # fewer rows leave nothing to fit once the filter edges are dropped
SCALE_TOL = 0.25  # a ratio between two channels that must agree may be off by 25 % at most
MIN_CORRELATION = 0.8  # below this the two channels do not follow each other

# a ratio near one of these names its likely cause
_CAUSES = (
    (1000.0, "time_s looks like milliseconds"),
    (0.001, "time_s looks like microseconds or the speed like rad/ms"),
    (180 / math.pi, "motor_speed_rad_s looks like deg/s"),
    (math.pi / 180, "motor_angle_rad looks like degrees"),
    (60 / (2 * math.pi), "motor_speed_rad_s looks like rpm"),
    (2.0, "time_s runs at half the real sample period"),
    (0.5, "time_s runs at twice the real sample period"),
)


def _cause(ratio: float) -> str:
    for value, text in _CAUSES:
        if abs(math.log(ratio / value)) < math.log(1 + SCALE_TOL):
            return text
    return "a unit or sample-period mismatch"


def _fit_scale(measured: np.ndarray, predicted: np.ndarray) -> tuple[float, float]:
    """Least-squares scale of ``predicted`` onto ``measured`` and their correlation."""
    p = predicted - predicted.mean()
    m = measured - measured.mean()
    den = float(p @ p)
    if den <= 0 or float(m @ m) <= 0:
        return math.nan, 0.0
    return float(p @ m) / den, float(p @ m) / math.sqrt(den * float(m @ m))


def check_log(log) -> list[str]:
    """Raise on a log that cannot be right; return warnings for one that may be (see module).

    Parameters
    ----------
    log : RigLog
        A log as its reader built it (SI columns: time [s], angle [rad], torque [N m], ...).

    Returns
    -------
    list of str
        One-line warnings (the data may still be right) [text, no unit].

    Raises
    ------
    LogError
        One line naming the quantity and the likely cause (time in ms, an angle in degrees, ...).
    """
    label = str(log.csv_path)
    d = log.declared
    mech = get_mechanism(d.mechanism)
    data = log.data
    t = np.asarray(data["time_s"], float)
    th = np.asarray(data["motor_angle_rad"], float)
    tq = np.asarray(data["torque_ref_Nm"], float)
    warnings: list[str] = []
    if len(t) < MIN_SAMPLES:
        raise LogError(
            f"{label}: only {len(t)} data rows; identification needs at least {MIN_SAMPLES} "
            "(a few seconds of samples)"
        )
    force, angle = mech.contract_column("torque_ref_Nm"), mech.contract_column("motor_angle_rad")
    if np.ptp(tq) == 0:
        raise LogError(
            f"{label} column {force}: constant ({tq[0]:g}) over the whole log: a dead channel?"
        )
    quantum = 2 * math.pi / float(log.sensors.get("encoder_counts_per_rev", DEFAULT_ENCODER_COUNTS))
    moving = np.ptp(th) > 4 * quantum
    if log.experiment == "locked":
        # locked: the seat is held (paper 6.5.2: 0.23 mm of lock deflection at the peak force)
        z_span = float(np.ptp(np.asarray(data["seat_position_m"], float)))
        nut_span = nut_travel_per_motor_angle_m(d.screw_lead_m) * float(np.ptp(th))
        if z_span > LOCKED_MAX_TRAVEL_M or nut_span > 2.5 * LOCKED_MAX_TRAVEL_M:
            raise LogError(
                f"{label}: experiment: locked, but the seat moves {1e3 * z_span:.3g} mm and the "
                f"nut {1e3 * nut_span:.3g} mm: the sidecar names the wrong experiment?"
            )
        return warnings
    if not moving:
        raise LogError(
            f"{label} column {angle}: the axis does not move (span {np.ptp(th):.3g}) although the "
            f"experiment is {log.experiment}: a dead encoder, or experiment: locked?"
        )
    if mech.axis_log:
        return warnings  # the speed is derived from the position: nothing to compare it with
    # the logged speed against the angle's rate of change
    # compared as displacements: the speed integrated over time_s against the angle travelled
    # (differentiating a quantised angle would bias the comparison on small, slow motions)
    w = np.asarray(data["motor_speed_rad_s"], float)
    travelled = np.concatenate([[0.0], np.cumsum(0.5 * (w[1:] + w[:-1]) * np.diff(t))])
    scale, corr = _fit_scale(travelled, th - th[0])
    if (
        math.isfinite(scale)
        and corr > MIN_CORRELATION
        and abs(math.log(abs(scale))) > math.log(1 + SCALE_TOL)
    ):
        raise LogError(
            f"{label} column motor_speed_rad_s: integrated over time_s it travels {scale:.4g} "
            f"times the change of motor_angle_rad ({_cause(scale)})"
        )
    if np.ptp(w) == 0:
        raise LogError(
            f"{label} column motor_speed_rad_s: constant over the whole log: a dead channel?"
        )
    if corr <= MIN_CORRELATION:
        warnings.append(
            f"{label}: motor_speed_rad_s integrated over time_s does not follow motor_angle_rad "
            f"(correlation {corr:.2f}): a time_s or speed column from another source?"
        )
    # the seat position against what the declared kinematics make of the angle
    z = np.asarray(data["seat_position_m"], float)
    y = np.array(
        [
            mech.seat_height_at_motor_angle(v, d.lever_length_m, d.central_height_m, d.screw_lead_m)
            for v in th[:: max(1, len(th) // 4000)]
        ]
    )
    z_pred = y - mech.seat_height_at_motor_angle(
        0.0, d.lever_length_m, d.central_height_m, d.screw_lead_m
    )
    z_sub = z[:: max(1, len(th) // 4000)][: len(z_pred)]
    res = float(log.sensors.get("seat_position_resolution_m", DEFAULT_POSITION_RESOLUTION_M))
    if np.ptp(z_pred) > 200 * res:
        if np.ptp(z_sub) <= 2 * res:
            raise LogError(
                f"{label} column seat_position_m: constant while the declared kinematics move the "
                f"seat by {1e3 * np.ptp(z_pred):.3g} mm: a dead seat encoder?"
            )
        scale, corr = _fit_scale(z_sub, z_pred)
        if corr < MIN_CORRELATION:
            raise LogError(
                f"{label} column seat_position_m: does not follow the seat motion that the "
                f"declared {d.mechanism} kinematics give from motor_angle_rad (correlation "
                f"{corr:.2f}): the wrong mechanism, a dead or swapped encoder?"
            )
        if abs(math.log(abs(scale))) > math.log(1 + SCALE_TOL):
            cause = (
                "seat_position_m looks like millimetres"
                if abs(math.log(scale / 1000.0)) < math.log(1 + SCALE_TOL)
                else f"the wrong mechanism or lever length declared ({d.mechanism}, "
                f"{d.lever_length_m:g} m), or a unit mismatch"
            )
            raise LogError(
                f"{label} column seat_position_m: {scale:.4g} times the seat motion that the "
                f"declared kinematics give from motor_angle_rad ({cause})"
            )
    return warnings


def model_warnings(ctx) -> list[str]:
    """Checks that need the declared model's torque prediction (a :class:`Context`)."""
    out = []
    if "torque" not in ctx.channels:
        return out
    meas = float(np.sqrt(np.mean((ctx.tau_meas - ctx.tau_meas.mean()) ** 2)))
    pred = float(np.sqrt(np.mean((ctx.tau_pred - ctx.tau_pred.mean()) ** 2)))
    if pred > 0 and meas > 0 and not 0.01 < meas / pred < 100:
        word = "force" if get_mechanism(ctx.log.declared.mechanism).axis_log else "torque"
        out.append(
            f"{ctx.log.csv_path}: the measured {word} varies {meas / pred:.3g} times as much as "
            f"the declared model predicts: a unit or gain mismatch, or declared masses and "
            "inertias far from the truth?"
        )
    return out


def checked_log(csv_path, meta, declared, data, extra_columns, sensors) -> RigLog:
    """The RigLog of a read sidecar and columns, with the sensors the data show
    (:mod:`.sensors`: the data's figures are used, a declared figure only where the data show
    none), after the plausibility checks (which raise, or leave their warnings on the log)."""
    log = RigLog(
        csv_path,
        meta["experiment"],
        str(meta.get("description", "")),
        dict(meta.get("excitation") or {}),
        declared,
        data,
        extra_columns,
        dict(sensors),
        declared_sensors=dict(sensors),
        declared_values={
            **{k: v for k, v in declared.as_dict().items() if isinstance(v, float)},
            **{
                k: float(v)
                for k, v in (meta.get("declared") or {}).items()
                if isinstance(v, (int, float)) and not isinstance(v, bool)
            },
        },
    )
    measured = {}
    if log.n >= MIN_SAMPLES:
        # (an axis's position is its angle: the same encoder, measured twice)
        measured = measured_sensors(
            data["motor_angle_rad"], data["torque_ref_Nm"], data["seat_position_m"], log.dt_s
        )
    log = replace(log, sensors={**dict(sensors), **measured})
    warnings = compare_sensors(sensors, measured, str(csv_path)) + check_log(log)
    return replace(log, warnings=tuple(warnings)) if warnings else log
