"""Virtual rig: writes contract logs of the paper's experiments with any mix of effects.

The simulation is written independently of the identification's predictor: it integrates the
Lagrange equation ``M(th) th'' + 0.5 M'(th) th'^2 = tau - Q - V'(th)`` with ``M = J + m_H k^2 +
m_s y'(th)^2``, where ``y(th)`` is the rig's own kinematics and ``y'``, ``y''`` are central finite
differences; friction is a Dahl state (LuGre and Maxwell-slip are the other forms) of a Coulomb
level that the effects' terms may make depend on speed and position; the drive delivers ``K_m
tau_ref(t - d)``; a position (P) and speed (PI) controller closes the loop at the 0.5 ms sample
time. Sensors: rotary encoder 131 072 counts/rev, linear encoder 2 um, noisy drive speed
(:mod:`.rig_physics`).

The ``effects`` mapping names effects and their parameters as the log contract reports them; each
effect is injected by its own rig term (``Effect.rig``, in :mod:`designspace.identify.model`),
which also takes the forms other than the library's that the effect defines (a presliding
``form``, a joint friction's ``shape_exponent``, a delay's ``hold``). Outside the library the rig
adds the :data:`DISTURBANCES`: ``pickup`` {frequency_Hz, amplitude_Nm} (added to
the logged torque only) and ``drift`` {torque_Nm_per_s} (a load torque that grows with time, as a
warming drive's friction or a creeping offset does).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ...constants import GRAVITY_M_S2
from ...errors import ParameterError
from ...models.mechanisms import LINEAR_AXIS, ROTARY_AXIS, SCOTT_RUSSELL, get_mechanism
from ..data.axis import axis_declared
from ..data.contract import DEFAULT_ENCODER_COUNTS as ENCODER_COUNTS
from ..data.contract import DEFAULT_POSITION_RESOLUTION_M as LINEAR_RESOLUTION_M
from ..data.logs import write_log
from ..model.effects import EFFECTS
from ..model.plant import Plant, declared_plant
from .rig_physics import (
    SAMPLE_S,
    WAVEFORMS,
    Body,
    Kinematics,
    SpeedLoop,
    Substeps,
    speed_reference,
)

PAPER_DESIGN1_RIG = {
    # Design 1 on the rig without seat and springs (§6): seat frame ~10 kg, carrier 10 kg
    "mechanism": SCOTT_RUSSELL.name,
    "lever_length_m": 0.260,
    "central_height_m": 0.120,
    "screw_lead_m": 0.010,
    "carrier_mass_kg": 10.0,
    "seat_mass_kg": 10.0,
    "drive_inertia_kg_m2": 1.24e-4,
    "torque_constant": 1.0,
    "spring_stiffness_N_m": 0.0,
    "spring_preload_N": 0.0,
    "coulomb_friction_Nm": 0.075,
    "gravity_m_s2": GRAVITY_M_S2,
}


# what the rig injects that no effect of the library explains (the stress test's disturbances):
# name -> its parameters
DISTURBANCES = {
    "pickup": ("frequency_Hz", "amplitude_Nm"),  # a line added to the logged torque only
    "drift": ("torque_Nm_per_s",),  # a load torque that grows with time
}


def rig_drive(declared: Mapping[str, Any]) -> dict[str, Any]:
    """The declared rig as the simulation runs it: a seat rig as it is, an axis as the loop's
    ratio-1 drive (1 m or 1 rad of travel per rad, its moving mass or inertia as the seat mass, its
    force or torque gain as the torque constant)."""
    if get_mechanism(declared["mechanism"]).axis_log:
        mech = declared["mechanism"]
        drive = axis_declared(declared, mech, "the axis to simulate").as_dict()
        if drive["unbalance_torque_Nm"] or drive["gear_ratio"] != 1.0:
            raise ParameterError(
                "the virtual rig simulates a balanced direct drive: gravity_torque_Nm 0 and "
                "gear_ratio 1"
            )
        return drive
    return dict(declared)


def _check_effects(effects) -> None:
    """Every injected name is an effect with a rig term or a disturbance, every parameter one it
    reads, every number a finite one: a one-line :class:`ParameterError` naming the first that is
    not, with the valid ones."""
    if not isinstance(effects, Mapping):
        raise ParameterError("effects: expected a mapping of effect name -> parameters")
    valid = {e.name: e.rig_params for e in EFFECTS.values() if e.rig is not None}
    valid.update(DISTURBANCES)
    for name, params in effects.items():
        if name not in valid:
            raise ParameterError(
                f"effect {name!r} is not one the virtual rig can inject (valid: {', '.join(valid)})"
            )
        if not isinstance(params, Mapping):
            raise ParameterError(f"effect {name}: expected a mapping of its parameters")
        for key, v in params.items():
            if key not in valid[name]:
                raise ParameterError(
                    f"effect {name}: unknown parameter {key!r} (valid: {', '.join(valid[name])})"
                )
            if (
                isinstance(v, bool)
                or (isinstance(v, (int, float)) and not math.isfinite(v))
                or not isinstance(v, (int, float, str))
            ):
                raise ParameterError(f"effect {name}: parameter {key}: {v!r} is not a number")


def rig_plant(
    declared: Mapping[str, Any],
    effects: Mapping[str, Mapping[str, Any]],
    default_sigma0_Nm_rad: float = 2.0e4,
) -> tuple[Plant, dict[str, dict[str, float]]]:
    """The true plant: the declared hardware changed by every injected effect's own rig term
    (applied in the library's order, whatever the order of ``effects``), and the disturbances
    outside the library. An effect the library does not have, or one without a rig term, is a
    ``ValueError`` naming the valid ones."""
    plant = declared_plant(declared, default_sigma0_Nm_rad)
    _check_effects(effects)
    for eff in EFFECTS.values():
        if eff.name in effects:
            try:
                eff.rig(dict(effects[eff.name]), plant)
            except (ValueError, TypeError) as exc:
                # a text where the rig term wants a number: name its parameter
                given = effects[eff.name]
                bad = [
                    k
                    for k, v in given.items()
                    if isinstance(v, str) and f"to float: {v!r}" in str(exc)
                ]
                what = f"parameter {bad[0]}: {given[bad[0]]!r} is not a number" if bad else exc
                raise ParameterError(f"effect {eff.name}: {what}") from None
    dist = {
        k: {p: float(effects[k].get(p, 0.0)) for p in DISTURBANCES[k]}
        for k in DISTURBANCES
        if k in effects
    }
    if dist.get("drift", {}).get("torque_Nm_per_s"):
        rate = dist["drift"]["torque_Nm_per_s"]
        plant.load_terms.append(lambda kin: lambda t, th, w: rate * t)
    return plant, dist


def simulate_experiment(
    declared: Mapping[str, Any],
    effects: Mapping[str, Mapping[str, float]] | None = None,
    *,
    experiment: str = "slow_sine",
    duration_s: float = 20.0,
    frequency_Hz: float = 0.05,
    amplitude_rad: float | None = None,
    speed_rad_s: float = 31.4,
    step_s: float = 0.25,
    torque_amplitude_Nm: float = 4.8,
    seed: int = 0,
    substeps: int = 8,
    speed_noise_rad_s: float = 0.005,
    torque_noise_Nm: float = 0.0,
    waveform: str = "sine",
    encoder_counts: float = ENCODER_COUNTS,
    torque_max_Nm: float = 14.2,
    default_sigma0_Nm_rad: float = 2.0e4,
) -> dict[str, np.ndarray]:
    """Run one experiment and return the logged columns (SI).

    Parameters
    ----------
    declared : mapping
        The rig as a sidecar declares it (``PAPER_DESIGN1_RIG``'s keys; SI).
    effects : mapping, optional
        Effect name -> parameters (the log contract's names), each injected through the effect's
        own rig term (:func:`rig_plant`), and the disturbances of :data:`DISTURBANCES`.
    experiment : str
        One of the contract's experiments.
    duration_s, frequency_Hz, amplitude_rad, speed_rad_s, step_s, torque_amplitude_Nm : float
        The excitation: its length [s], the sine's frequency [Hz] and amplitude [rad] (default:
        the ±40 mm stroke less a margin), the speed steps' speed [rad/s] and duration [s], the
        locked test's torque amplitude [N m].
    waveform : str
        The sine-type experiments' reference: ``sine`` (at ``frequency_Hz``), ``multisine``
        (``frequency_Hz`` and its 3rd and 7th harmonics, amplitudes 1, 1/3, 1/7) or ``chirp`` (a
        sweep from ``frequency_Hz`` to 10 times it over the log).
    seed, substeps, speed_noise_rad_s, torque_noise_Nm : int or float
        The noise's seed, integration substeps per 0.5 ms sample, the drive speed's noise
        [rad/s] and white noise added to the logged torque [N m RMS].
    encoder_counts, torque_max_Nm, default_sigma0_Nm_rad : float
        The drive: encoder counts per revolution, its torque limit [N m] and the drivetrain's
        presliding stiffness when no presliding effect is injected [N m/rad]. A linear axis
        (:func:`write_experiment`) runs through the same equations with its position as the
        angle and its force as the torque.

    Returns
    -------
    dict of str to ndarray
        ``time_s`` [s], ``motor_angle_rad`` [rad], ``motor_speed_rad_s`` [rad/s],
        ``torque_ref_Nm`` [N m], ``seat_position_m`` [m], ``seat_accel_m_s2`` [m/s^2],
        ``angle_ref_rad`` [rad].
    """
    if waveform not in WAVEFORMS:
        raise ValueError(f"waveform {waveform!r} is not one of {', '.join(WAVEFORMS)}")
    plant, dist = rig_plant(declared, effects or {}, default_sigma0_Nm_rad)
    kin = Kinematics(declared, plant.lever_length_m)
    k = kin.k
    rng = np.random.default_rng(seed)
    n = int(round(duration_s / SAMPLE_S))
    if amplitude_rad is None:
        # the stroke of ±40 mm at the seat, less a margin: nut travel over the lever ratio at the
        # centre
        amplitude_rad = 0.035 / (kin.derivs(0.0)[1])
    speed_loop = SpeedLoop(declared, kin, torque_max_Nm)
    ref_kw = {
        "waveform": waveform,
        "frequency_Hz": frequency_Hz,
        "duration_s": duration_s,
        "amplitude_rad": amplitude_rad,
        "Kp": speed_loop.Kp,
        "step_s": step_s,
        "speed_rad_s": speed_rad_s,
    }
    locked = experiment == "locked"
    th, w, alpha = 0.0, 0.0, 0.0
    pick = dist.get("pickup", {"frequency_Hz": 0.0, "amplitude_Nm": 0.0})
    pick_a, pick_f = pick["amplitude_Nm"], pick["frequency_Hz"]
    body = Body(plant, kin, locked)
    plant_steps = Substeps(plant, kin, body, substeps)
    q = 2 * math.pi / encoder_counts
    out = {c: np.empty(n) for c in LOGGED}
    tau_ref = 0.0
    for i in range(n):
        t = i * SAMPLE_S
        # ---- sensors
        th_meas = round(th / q) * q
        w_meas = w + speed_noise_rad_s * rng.standard_normal()
        y, yp, ypp = kin.derivs(th)
        z = body.seat_z if locked else y - kin.y0 - (yp / k) * body.defl
        z_meas = round(z / LINEAR_RESOLUTION_M) * LINEAR_RESOLUTION_M
        # ---- controller
        th_ref, w_ref = speed_reference(experiment, t, th_meas, ref_kw)
        if locked:
            ramp = 0.5 * (1 - math.cos(math.pi * min(t, 1.0))) if t < 1.0 else 1.0
            tau_ref = torque_amplitude_Nm * ramp * math.sin(2 * math.pi * frequency_Hz * t)
        else:
            tau_ref = speed_loop.torque(w_ref - w_meas)
        out["time_s"][i] = t
        out["motor_angle_rad"][i] = th_meas
        out["motor_speed_rad_s"][i] = round(w_meas, 4)
        out["torque_ref_Nm"][i] = (
            tau_ref
            + (pick_a * math.sin(2 * math.pi * pick_f * t) if pick_a else 0.0)
            + (torque_noise_Nm * rng.standard_normal() if torque_noise_Nm else 0.0)
        )
        out["seat_position_m"][i] = z_meas
        out["seat_accel_m_s2"][i] = (ypp * w * w + yp * alpha) + 0.01 * rng.standard_normal()
        out["angle_ref_rad"][i] = th_ref
        # ---- plant, substeps
        th, w, alpha = plant_steps.run(t, th, w, tau_ref)
    return out


LOGGED = (
    "time_s",
    "motor_angle_rad",
    "motor_speed_rad_s",
    "torque_ref_Nm",
    "seat_position_m",
    "seat_accel_m_s2",
    "angle_ref_rad",
)


def write_experiment(
    path: str | Path,
    declared: Mapping[str, Any] | None = None,
    effects=None,
    *,
    experiment="slow_sine",
    description: str = "",
    sensors: Mapping[str, float] | None = None,
    **kw,
) -> Path:
    """Simulate one experiment on the virtual rig and write its log.

    Parameters
    ----------
    path : str or Path
        The CSV to write; the sidecar is written beside it (``.yaml``).
    declared : mapping, optional
        The rig as a sidecar declares it (SI); Design 1 on the rig by default. A linear axis is
        declared as its logs declare it (moving mass [kg], friction [N], ...).
    effects : mapping, optional
        Effect name -> parameters (SI, the contract's names), each injected by its own rig term,
        and the rig's disturbances.
    experiment : str
        One of the contract's experiments.
    description : str
        The sidecar's description.
    sensors : mapping, optional
        A ``sensors:`` block for the sidecar (none by default: the loop measures them).
    kw : dict
        Options of :func:`simulate_experiment` (durations [s], frequencies [Hz], noise, seed).

    Returns
    -------
    Path
        The CSV written [no unit].
    """
    declared = dict(declared or PAPER_DESIGN1_RIG)
    if get_mechanism(declared["mechanism"]).axis_log:
        return _write_axis_experiment(
            path, declared, effects, experiment, description, sensors, **kw
        )
    data, _ = simulate_rig(declared, effects, experiment, **kw)
    excitation = {"kind": "none"}
    if experiment in ("slow_sine", "spring", "presliding", "free"):
        excitation = {"kind": "sine", "frequency_Hz": kw.get("frequency_Hz", 0.05)}
        if kw.get("waveform", "sine") != "sine":
            excitation = {"kind": kw["waveform"], "base_frequency_Hz": kw.get("frequency_Hz", 0.05)}
    elif experiment == "speed_step":
        excitation = {"kind": "step", "speed_rad_s": kw.get("speed_rad_s", 31.4)}
    elif experiment == "locked":
        excitation = {
            "kind": "sine",
            "frequency_Hz": kw.get("frequency_Hz", 0.05),
            "torque_amplitude_Nm": kw.get("torque_amplitude_Nm", 4.8),
        }
    sidecar = {
        "experiment": experiment,
        "description": description or f"virtual rig: {experiment}",
        "excitation": excitation,
        "declared": declared,
        **({"sensors": dict(sensors)} if sensors else {}),
    }
    return write_log(path, data, sidecar)


# ----------------------------------------------------------------------------- linear axis
# An EMPS-like axis (../shared/data/emps/README: a carriage of about 90 kg on a ball screw,
# horizontal, position quantum 5e-8 m), declared as a linear-axis log declares it
# (rig-log-format.md, "Linear axes and logs from elsewhere"); numbers of that size, not its own.
LINEAR_AXIS_RIG = {
    "mechanism": LINEAR_AXIS.name,
    "moving_mass_kg": 90.0,
    "gravity_along_axis_m_s2": 0.0,
    "coulomb_friction_N": 0.0,
    "viscous_N_s_m": 0.0,
    "force_gain": 1.0,
}
# a direct-drive rotor with a load (a servo test bench of that size): 0.01 kg m^2, a 17-bit encoder
ROTARY_AXIS_RIG = {"mechanism": ROTARY_AXIS.name, "inertia_kg_m2": 0.01}
AXIS_POSITION_QUANTUM_M = 5e-8
# what the axis's drive and experiments look like (forces in N, positions in m, speeds in m/s)
AXIS_OPTIONS = {
    "encoder_counts": 2 * math.pi / AXIS_POSITION_QUANTUM_M,
    "torque_max_Nm": 800.0,
    "default_sigma0_Nm_rad": 1.0e7,  # presliding within ~2 um when none is injected
    "amplitude_rad": 0.10,  # sine amplitude: 0.1 m
    "speed_rad_s": 0.2,  # speed steps: 0.2 m/s
}
ROTARY_OPTIONS = {
    "encoder_counts": float(2**17),
    "torque_max_Nm": 20.0,
    "default_sigma0_Nm_rad": 2.0e4,
    "amplitude_rad": 6.0,  # sine amplitude: about one turn
    "speed_rad_s": 30.0,  # speed steps
}
AXIS_RUNS = {LINEAR_AXIS.name: AXIS_OPTIONS, ROTARY_AXIS.name: ROTARY_OPTIONS}


def simulate_rig(declared: Mapping[str, Any], effects, experiment: str, **kw):
    """:func:`simulate_experiment` of a rig as its sidecar declares it: a seat rig as it is, an
    axis as the loop reads it (a ratio-1 drive, 1 m or 1 rad of travel per rad, with its run's
    defaults, :data:`AXIS_RUNS`). Returns the columns and the options used."""
    mech = get_mechanism(declared["mechanism"])
    if mech.axis_log:
        kw = {**AXIS_RUNS[mech.name], **kw}
        declared = rig_drive(declared)
    return simulate_experiment(declared, effects, experiment=experiment, **kw), kw


def _write_axis_experiment(path, axis, effects, experiment, description, sensors, **kw) -> Path:
    """An axis log: its mechanism's contract columns (a linear axis's time, position, force and
    position reference; a rotary axis's time, angle, torque and angle reference) and the sidecar
    as a user writes it: the declared quantities and no ``sensors:`` block (the loop measures
    them)."""
    mech = get_mechanism(axis["mechanism"])
    data, opts = simulate_rig(axis, effects, experiment, **kw)
    cols = {
        name: data[col]
        for name, (col, _) in mech.log_columns.items()
        if col in data and col != "motor_speed_rad_s"
    }
    excitation = {"kind": "none"}
    if experiment in ("slow_sine", "free"):
        kind = opts.get("waveform", "sine")
        excitation = {"kind": kind, "base_frequency_Hz": opts.get("frequency_Hz", 0.05)}
    elif experiment == "speed_step":
        excitation = {"kind": "step", "speed": opts["speed_rad_s"]}
    sidecar = {
        "experiment": experiment,
        "description": description or f"virtual rig, {mech.label}: {experiment}",
        "excitation": excitation,
        "declared": dict(axis),
        **({"sensors": dict(sensors)} if sensors else {}),
    }
    return write_log(path, cols, sidecar)
