"""Virtual rig: writes contract logs of the paper's experiments with any mix of effects.

The simulation is written independently of the identification's predictor: it integrates the
Lagrange equation ``M(th) th'' + 0.5 M'(th) th'^2 = tau - Q - V'(th)`` with ``M = J + m_H k^2 + m_s
y'(th)^2``,
where ``y(th)`` is the rig's own kinematics and ``y'``, ``y''`` are central finite differences;
friction is
a Dahl state (Coulomb level possibly speed- and position-dependent); the drive delivers
``K_m tau_ref(t - d)``; a position (P) and speed (PI) controller closes the loop at the 0.5 ms
sample
time. Sensors: rotary encoder 131 072 counts/rev, linear encoder 2 um, noisy drive speed.

Effect parameters (``effects`` mapping, names as in the log contract): coulomb {coulomb_Nm}, viscous
{viscous_Nm_s_rad}, stribeck {static_extra_Nm, stribeck_speed_rad_s}, presliding {sigma0_Nm_rad},
position_friction {seat_friction_N}, cogging {amplitude_Nm, periods_per_rev, phase_rad},
torque_constant {K_m}, inertia {inertia_extra_kg_m2}, payload {seat_payload_kg}, spring
{stiffness_N_m, preload_N}, lever_length {lever_length_m}, backlash {backlash_m}, compliance
{stiffness_N_m}, delay {delay_s}; in forms other than the library's: presliding {form: lugre,
sigma1_Nm_s_rad} or {form: maxwell} (four Maxwell-slip elements), position_friction
{shape_exponent} (|y'|^p instead of |y'|), delay {hold: ramp} (the drive
ramps to each new reference across the sample instead of holding it); and, outside the library,
pickup {frequency_Hz, amplitude_Nm} (added to the logged torque only) and drift
{torque_Nm_per_s} (a load torque that grows with time, as a warming drive's friction or a
creeping offset does).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..constants import GRAVITY_M_S2
from ..models.drive import nut_travel_per_motor_angle_m
from ..models.mechanisms import LINEAR_AXIS, SCOTT_RUSSELL, get_mechanism
from .logs import DEFAULT_ENCODER_COUNTS as ENCODER_COUNTS
from .logs import DEFAULT_POSITION_RESOLUTION_M as LINEAR_RESOLUTION_M
from .logs import axis_declared, write_log

SAMPLE_S = 0.5e-3
LOCK_STIFFNESS_N_M = 7696.0 / 0.23e-3  # §6.5.2: 0.23 mm of lock deflection for 7696 N peak to peak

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


def _truth(
    declared: Mapping[str, Any],
    effects: Mapping[str, Mapping[str, float]],
    default_sigma0: float = 2.0e4,
):
    e = {k: dict(v) for k, v in (effects or {}).items()}

    def g(name, key, default):
        return float(e.get(name, {}).get(key, default))

    return {
        "J": declared["drive_inertia_kg_m2"] + g("inertia", "inertia_extra_kg_m2", 0.0),
        "Km": g("torque_constant", "K_m", declared["torque_constant"]),
        "ms": declared["seat_mass_kg"] + g("payload", "seat_payload_kg", 0.0),
        "mH": declared["carrier_mass_kg"],
        "ks": declared["spring_stiffness_N_m"] + g("spring", "stiffness_N_m", 0.0),
        "p": declared["spring_preload_N"] + g("spring", "preload_N", 0.0),
        "L": g("lever_length", "lever_length_m", declared["lever_length_m"]),
        "Fc": declared["coulomb_friction_Nm"] + g("coulomb", "coulomb_Nm", 0.0),
        "Fs": g("stribeck", "static_extra_Nm", 0.0),
        "ws": g("stribeck", "stribeck_speed_rad_s", 1.0),
        # the Stribeck curve's exponent: 2 (Gaussian) is the library's form, others are not
        "delta": g("stribeck", "exponent", 2.0),
        "Fj": g("position_friction", "seat_friction_N", 0.0),
        # the joint friction's shape along the travel: |y'|^p, p = 1 the library's (p is scaled
        # so that the level at the centre stays seat_friction_N |y'(0)|)
        "Fj_p": g("position_friction", "shape_exponent", 1.0),
        "b": g("viscous", "viscous_Nm_s_rad", 0.0),
        "sigma0": g("presliding", "sigma0_Nm_rad", default_sigma0),
        "Acog": g("cogging", "amplitude_Nm", 0.0),
        "ncog": g("cogging", "periods_per_rev", 1.0),
        "phcog": g("cogging", "phase_rad", 0.0),
        "delay": g("delay", "delay_s", 0.0),
        # forms other than the library's: presliding as LuGre (bristle damping sigma1) or as
        # Maxwell-slip elements; the delayed torque held per sample (zoh) or ramped across it
        "pre_form": str(e.get("presliding", {}).get("form", "dahl")),
        "sigma1": g("presliding", "sigma1_Nm_s_rad", 0.0),
        "hold": str(e.get("delay", {}).get("hold", "zoh")),
        "kc": g("compliance", "stiffness_N_m", 1e13),
        "gap": g("backlash", "backlash_m", 0.0),
        "pick_f": g("pickup", "frequency_Hz", 0.0),
        "pick_a": g("pickup", "amplitude_Nm", 0.0),
        "drift": g("drift", "torque_Nm_per_s", 0.0),
        "g": declared["gravity_m_s2"],
    }


class OutOfTravel(ValueError):
    """The simulated motion left the mechanism's travel (an excitation too large for the rig)."""


class _Kinematics:
    """The rig's seat height as a function of the motor angle (true lever length), differentiated
    numerically.

    The initialisation puts the seat at its central height (paper §5.3), whatever the true lever
    length.
    """

    def __init__(self, declared, L_true):
        self.k = nut_travel_per_motor_angle_m(declared["screw_lead_m"])
        self.mechanism = get_mechanism(declared["mechanism"])
        self.L = L_true
        self.yc = declared["central_height_m"]
        self.lead = declared["screw_lead_m"]
        self.y0 = self.y(0.0)

    def y(self, th):
        try:
            return self.mechanism.seat_height_at_motor_angle(th, self.L, self.yc, self.lead)
        except ValueError:
            raise OutOfTravel(
                f"the motion reaches a motor angle of {th:.3g} rad, outside the mechanism's travel"
            ) from None

    def derivs(self, th, h=1e-5):
        a, b, c = self.y(th - h), self.y(th), self.y(th + h)
        return b, (c - a) / (2 * h), (c - 2 * b + a) / (h * h)


WAVEFORMS = ("sine", "multisine", "chirp")


def _reference(waveform: str, f0: float, duration_s: float, t: float) -> tuple[float, float]:
    """Unit position reference and its time derivative."""
    if waveform == "multisine":
        x = dx = 0.0
        for h in (1, 3, 7):
            x += math.sin(2 * math.pi * h * f0 * t) / h
            dx += 2 * math.pi * f0 * math.cos(2 * math.pi * h * f0 * t)
        return x / 1.4, dx / 1.4  # peak of the sum is below 1.4
    if waveform == "chirp":
        rate = 9 * f0 / max(duration_s, 1e-9)  # f(t) = f0 + rate t
        phase = 2 * math.pi * (f0 * t + 0.5 * rate * t * t)
        return math.sin(phase), 2 * math.pi * (f0 + rate * t) * math.cos(phase)
    return math.sin(2 * math.pi * f0 * t), 2 * math.pi * f0 * math.cos(2 * math.pi * f0 * t)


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

    ``waveform`` shapes the position reference of the sine-type experiments: ``sine`` (at
    ``frequency_Hz``), ``multisine`` (``frequency_Hz`` and its 3rd and 7th harmonics, amplitudes
    1, 1/3, 1/7) or ``chirp`` (a sweep from ``frequency_Hz`` to 10 times it over the log).
    ``torque_noise_Nm`` adds white noise of that RMS to the logged torque. ``encoder_counts``
    (per revolution), ``torque_max_Nm`` (the drive's limit) and ``default_sigma0_Nm_rad`` (the
    drivetrain's presliding stiffness when no presliding effect is injected) size the drive: a
    linear axis (:func:`write_experiment`) runs through the same equations with its position as
    the angle and its force as the torque.
    """
    if waveform not in WAVEFORMS:
        raise ValueError(f"waveform {waveform!r} is not one of {', '.join(WAVEFORMS)}")
    tr = _truth(declared, effects or {}, default_sigma0_Nm_rad)
    kin = _Kinematics(declared, tr["L"])
    k = kin.k
    rng = np.random.default_rng(seed)
    n = int(round(duration_s / SAMPLE_S))
    dt = SAMPLE_S / substeps
    if amplitude_rad is None:
        # the stroke of ±40 mm at the seat, less a margin: nut travel over the lever ratio at the
        # centre
        amplitude_rad = 0.035 / (kin.derivs(0.0)[1])
    # controller tuned on the declared model at the central position
    _, yp0, _ = kin.derivs(0.0)
    Jm = (
        declared["drive_inertia_kg_m2"]
        + declared["carrier_mass_kg"] * k**2
        + declared["seat_mass_kg"] * yp0**2
    )
    wc = 250.0
    Kv, Ti, Kp = Jm * wc, 4.0 / wc, wc / 6.0
    tau_max = torque_max_Nm
    locked = experiment == "locked"
    delay_n = int(round(tr["delay"] / dt))
    buf = [0.0] * delay_n  # dead time in substeps (empty buffer: no delay)
    th, w, alpha, F, integ, s_gap = 0.0, 0.0, 0.0, 0.0, 0.0, 1.0
    z_bristle = 0.0  # LuGre's bristle deflection [rad]
    # Maxwell-slip: four elements of equal stiffness (a quarter of sigma0 each) whose slip forces
    # share the Coulomb level 1:2:3:4, so that they let go one after another
    ms_stiff = np.full(4, 0.25)
    ms_share = np.array([0.1, 0.2, 0.3, 0.4])
    ms_force = np.zeros(4)
    tau_prev = 0.0  # the last sample's torque reference (for the ramped hold)
    ramped = tr["hold"] == "ramp"
    pre_form = tr["pre_form"]
    # joint friction Fj |y'(0)| (|y'| / |y'(0)|)^p = fj_scale |y'|^p, p = 1 the library's form
    fj_scale = tr["Fj"] * abs(yp0) ** (1.0 - tr["Fj_p"]) if tr["Fj"] else 0.0
    q = 2 * math.pi / encoder_counts
    out = {
        c: np.empty(n)
        for c in (
            "time_s",
            "motor_angle_rad",
            "motor_speed_rad_s",
            "torque_ref_Nm",
            "seat_position_m",
            "seat_accel_m_s2",
            "angle_ref_rad",
        )
    }
    tau_ref = 0.0
    c_lock = None
    seat_z = 0.0  # locked test: seat deflection against the lock [m]
    defl = 0.0  # nut-to-seat deflection along the carrier (compliance + gap) [m]
    for i in range(n):
        t = i * SAMPLE_S
        # ---- sensors
        th_meas = round(th / q) * q
        w_meas = w + speed_noise_rad_s * rng.standard_normal()
        y, yp, ypp = kin.derivs(th)
        if locked:
            z = seat_z
        else:
            z = y - kin.y0 - (yp / k) * defl
        z_meas = round(z / LINEAR_RESOLUTION_M) * LINEAR_RESOLUTION_M
        # ---- controller
        ramp = 0.5 * (1 - math.cos(math.pi * min(t, 1.0))) if t < 1.0 else 1.0
        th_ref = 0.0
        if experiment in ("slow_sine", "spring", "presliding", "free"):
            shape, dshape = _reference(waveform, frequency_Hz, duration_s, t)
            th_ref = amplitude_rad * ramp * shape
            w_ref = amplitude_rad * ramp * dshape + Kp * (th_ref - th_meas)
        elif experiment == "speed_step":
            phase = (t / step_s) % 4.0
            w_ref = speed_rad_s * (1.0 if phase < 1 or phase >= 3 else -1.0) if t > 0.2 else 0.0
        if locked:
            tau_ref = torque_amplitude_Nm * ramp * math.sin(2 * math.pi * frequency_Hz * t)
        else:
            err = w_ref - w_meas
            integ += err * SAMPLE_S / Ti
            tau_ref = Kv * (err + integ)
            if abs(tau_ref) > tau_max:
                integ -= err * SAMPLE_S / Ti
                tau_ref = math.copysign(tau_max, tau_ref)
        out["time_s"][i] = t
        out["motor_angle_rad"][i] = th_meas
        out["motor_speed_rad_s"][i] = round(w_meas, 4)
        out["torque_ref_Nm"][i] = (
            tau_ref
            + (tr["pick_a"] * math.sin(2 * math.pi * tr["pick_f"] * t) if tr["pick_a"] else 0.0)
            + (torque_noise_Nm * rng.standard_normal() if torque_noise_Nm else 0.0)
        )
        out["seat_position_m"][i] = z_meas
        out["seat_accel_m_s2"][i] = (ypp * w * w + yp * alpha) + 0.01 * rng.standard_normal()
        out["angle_ref_rad"][i] = th_ref
        # ---- plant, substeps
        for j in range(substeps):
            if ramped:  # the drive ramps to each new reference across the sample
                buf.append(tau_prev + (tau_ref - tau_prev) * (j + 1) / substeps)
            else:
                buf.append(tau_ref)
            tau_del = tr["Km"] * buf.pop(0)
            y, yp, ypp = kin.derivs(th)
            # Dahl friction with a Coulomb level that may depend on speed (Stribeck) and position
            # (joint friction)
            Fc = (
                tr["Fc"]
                + tr["Fs"] * math.exp(-(abs(w / tr["ws"]) ** tr["delta"]))
                + (fj_scale * abs(yp) ** tr["Fj_p"] if fj_scale else 0.0)
            )
            dth = w * dt
            if Fc <= 0:
                F = 0.0
            elif pre_form == "lugre":
                # LuGre: bristles dz/dt = w - sigma0 |w| z / Fc, F = sigma0 z + sigma1 dz/dt
                dz = w - tr["sigma0"] * abs(w) * z_bristle / Fc
                z_bristle += dz * dt
                F = tr["sigma0"] * z_bristle + tr["sigma1"] * dz
            elif pre_form == "maxwell":
                # Maxwell-slip: each element sticks until its share of the Coulomb level, then
                # slips
                ms_force = np.clip(
                    ms_force + tr["sigma0"] * ms_stiff * dth, -Fc * ms_share, Fc * ms_share
                )
                F = float(ms_force.sum())
            else:
                F += (
                    tr["sigma0"] * (1.0 - math.copysign(1.0, dth) * F / Fc) * dth
                    if dth != 0
                    else 0.0
                )
                F = max(-Fc, min(Fc, F))
            Q = (
                F
                + tr["b"] * w
                + tr["Acog"] * math.sin(tr["ncog"] * th + tr["phcog"])
                + tr["drift"] * t
            )
            if locked:
                # seat held by the lock; the drivetrain (compliance + gap) carries the force quasi-
                # statically
                if c_lock is None:
                    c_lock = (k / yp) ** 2 / LOCK_STIFFNESS_N_M
                xh = k * th
                u = abs(xh) - 0.5 * tr["gap"]
                Fx = math.copysign(u * tr["kc"] / (1 + tr["kc"] * c_lock), xh) if u > 0 else 0.0
                seat_z = Fx * (k / yp) / LOCK_STIFFNESS_N_M
                M = tr["J"] + tr["mH"] * k * k
                alpha = (tau_del - Q - Fx * k) / M
            else:
                M = tr["J"] + tr["mH"] * k * k + tr["ms"] * yp * yp
                dM = 2 * tr["ms"] * yp * ypp
                Fs_up = tr["p"] - tr["ks"] * (y - kin.y0)
                dV = (tr["ms"] * tr["g"] - Fs_up) * yp
                alpha = (tau_del - Q - dV - 0.5 * dM * w * w) / M
                # nut-to-seat deflection (compliance + gap) under the seat-side force, quasi-static
                Fseat = tr["ms"] * (ypp * w * w + yp * alpha + tr["g"]) - Fs_up
                Fx = Fseat * yp / k
                if abs(Fx) > 1.0:
                    s_gap = math.copysign(1.0, Fx)
                defl = Fx / tr["kc"] + 0.5 * tr["gap"] * s_gap
            w += alpha * dt
            th += w * dt
        tau_prev = tau_ref
    return out


def write_experiment(
    path: str | Path,
    declared: Mapping[str, Any] | None = None,
    effects=None,
    *,
    experiment="slow_sine",
    description: str = "",
    **kw,
) -> Path:
    """Simulate and write ``path`` (.csv) and its sidecar; ``declared`` defaults to Design 1 on the
    rig."""
    declared = dict(declared or PAPER_DESIGN1_RIG)
    if get_mechanism(declared["mechanism"]).axis_log:
        return _write_axis_experiment(path, declared, effects, experiment, description, **kw)
    data = simulate_experiment(declared, effects, experiment=experiment, **kw)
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
AXIS_POSITION_QUANTUM_M = 5e-8
# what the axis's drive and experiments look like (forces in N, positions in m, speeds in m/s)
AXIS_OPTIONS = {
    "encoder_counts": 2 * math.pi / AXIS_POSITION_QUANTUM_M,
    "torque_max_Nm": 800.0,
    "default_sigma0_Nm_rad": 1.0e7,  # presliding within ~2 um when none is injected
    "amplitude_rad": 0.10,  # sine amplitude: 0.1 m
    "speed_rad_s": 0.2,  # speed steps: 0.2 m/s
}


def _write_axis_experiment(path, axis, effects, experiment, description, **kw) -> Path:
    """A linear-axis log: time, axis position, force and the position reference, with the
    axis's sidecar (declared moving mass, friction, force gain; the position quantum)."""
    opts = {**AXIS_OPTIONS, **kw}
    # the axis as the loop reads it: a ratio-1 drive, 1 m of travel per rad, the moving mass as
    # the seat mass and the force gain as the torque constant
    drive = axis_declared(axis, axis["mechanism"], f"{path}: the axis to simulate").as_dict()
    data = simulate_experiment(drive, effects, experiment=experiment, **opts)
    cols = {
        "time_s": data["time_s"],
        "axis_position_m": data["motor_angle_rad"],
        "force_N": data["torque_ref_Nm"],
        "axis_position_ref_m": data["angle_ref_rad"],
    }
    excitation = {"kind": "none"}
    if experiment in ("slow_sine", "free"):
        kind = opts.get("waveform", "sine")
        excitation = {"kind": kind, "base_frequency_Hz": opts.get("frequency_Hz", 0.05)}
    elif experiment == "speed_step":
        excitation = {"kind": "step", "speed_m_s": opts["speed_rad_s"]}
    sidecar = {
        "experiment": experiment,
        "description": description or f"virtual rig, linear axis: {experiment}",
        "excitation": excitation,
        "declared": dict(axis),
        "sensors": {
            "encoder_counts_per_rev": float(opts["encoder_counts"]),
            "seat_position_resolution_m": AXIS_POSITION_QUANTUM_M,
        },
    }
    return write_log(path, cols, sidecar)


W_PER_100RPM = 100 * 2 * math.pi / 60

# The paper's sizes where it gives them (§6): 0.19 Nm Coulomb of which 0.075 is the motor's,
# 0.03 Nm per 100 rpm, sigma0 0.5 Nm/deg, K_m 1.27, backlash 0.1 mm, 5.6 kN/mm; the rest are sizes
# of our choosing.
# name: (effects, experiment, simulation options, [(effect, parameter, injected value, tolerance)])
STANDARD_CASES = {
    "coulomb": (
        {"coulomb": {"coulomb_Nm": 0.115}},
        "slow_sine",
        {"frequency_Hz": 0.05, "duration_s": 20.0},
        [("coulomb", "total_coulomb_Nm", 0.19, 0.10)],
    ),
    "viscous": (
        {"viscous": {"viscous_Nm_s_rad": 0.03 / W_PER_100RPM}},
        "slow_sine",
        {"frequency_Hz": 0.5, "duration_s": 10.0},
        [("viscous", "viscous_Nm_per_100rpm", 0.03, 0.10)],
    ),
    "stribeck": (
        {"stribeck": {"static_extra_Nm": 0.1, "stribeck_speed_rad_s": 2.0}},
        "slow_sine",
        {"frequency_Hz": 0.1, "duration_s": 20.0},
        [
            ("stribeck", "static_extra_Nm", 0.1, 0.10),
            ("stribeck", "stribeck_speed_rad_s", 2.0, 0.10),
        ],
    ),
    "presliding": (
        {"presliding": {"sigma0_Nm_rad": 0.5 * 180 / math.pi}},
        "presliding",
        {"frequency_Hz": 0.05, "amplitude_rad": math.radians(2.0), "duration_s": 40.0},
        [("presliding", "sigma0_Nm_deg", 0.5, 0.10)],
    ),
    "position_friction": (
        {"position_friction": {"seat_friction_N": 20.0}},
        "slow_sine",
        {"frequency_Hz": 0.05, "duration_s": 20.0},
        [("position_friction", "seat_friction_N", 20.0, 0.10)],
    ),
    "cogging": (
        {"cogging": {"amplitude_Nm": 0.04, "periods_per_rev": 8, "phase_rad": 0.3}},
        "slow_sine",
        {"frequency_Hz": 0.1, "duration_s": 20.0},
        [("cogging", "amplitude_Nm", 0.04, 0.10), ("cogging", "periods_per_rev", 8, 0.0)],
    ),
    "torque_constant": (
        {"torque_constant": {"K_m": 1.27}},
        "speed_step",
        {"duration_s": 8.0},
        [("torque_constant", "K_m", 1.27, 0.10)],
    ),
    "inertia": (
        {"inertia": {"inertia_extra_kg_m2": 0.5e-4}},
        "speed_step",
        {"duration_s": 8.0},
        [("inertia", "inertia_extra_kg_m2", 0.5e-4, 0.10)],
    ),
    "payload": (
        {"payload": {"seat_payload_kg": 5.0}},
        "speed_step",
        {"duration_s": 8.0},
        [("payload", "seat_payload_kg", 5.0, 0.10)],
    ),
    "spring": (
        {"spring": {"stiffness_N_m": 9230.0, "preload_N": 50.0}},
        "spring",
        {"frequency_Hz": 0.5, "duration_s": 10.0},
        [("spring", "stiffness_N_m", 9230.0, 0.10), ("spring", "preload_N", 50.0, 0.10)],
    ),
    "lever_length": (
        {"lever_length": {"lever_length_m": 0.264}},
        "slow_sine",
        {"frequency_Hz": 0.5, "duration_s": 10.0},
        [("lever_length", "lever_length_m", 0.264, 0.10)],
    ),
    "backlash": (
        {"backlash": {"backlash_m": 0.1e-3}},
        "locked",
        {"duration_s": 20.0},
        [("backlash", "backlash_m", 0.1e-3, 0.10)],
    ),
    "compliance": (
        {"compliance": {"stiffness_N_m": 5.6e6}},
        "locked",
        {"duration_s": 20.0},
        [("compliance", "stiffness_N_m", 5.6e6, 0.10)],
    ),
    "delay": (
        {"delay": {"delay_s": 1e-3}},
        "speed_step",
        {"duration_s": 8.0},
        [("delay", "delay_s", 1e-3, 0.25)],
    ),  # stated resolution: half the 0.5 ms sample (0.25 ms)
}
