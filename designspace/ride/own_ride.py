"""A design's own ride: the half-car + seat with that design's actuator, under the
requirements' controller, on their ISO 8608 road and on the bump, in the time domain with
saturation (:mod:`designspace.ride.actuator`).

``actuator_of`` reads the actuator off the design's envelope (the same model functions as the
evaluation): its reflected mass and drivetrain stiffness at the static seat position, its seat force
per motor torque and its motor speed per stroke velocity over the stroke, the motor's torque-speed
corners and the calibrated Coulomb friction and torque constant. ``design_comfort`` runs it and
``ideal_comfort`` runs the same roads with the ideal actuator.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np

from ..design.duty import DutyCycle, duty_from_series
from ..design.evaluate import DesignParameters, envelope
from ..design.schema import DutyCycleSpec, Requirements
from ..errors import ParameterError
from ..models import drive
from ..models.comfort import weighted_series
from ..models.road import road_velocity_intensity
from .actuator import (
    ActuatedRun,
    Actuator,
    control_parameters,
    ideal_actuator,
    loop_spectral_radius,
    simulate_actuated,
)
from .control import controller_gain, q_from_paper
from .covariance import rms_covariance
from .model import RideParameters, ride_model
from .scenarios import bump_scenario, stochastic_scenario

POLY_DEGREE = 4  # the transfer over the stroke, fitted for the loop (its error is reported)
SETTLE_S = 2.0  # the start of a road run left out of its RMS (the weighting filter settles)


@dataclass(frozen=True)
class ComfortSetting:
    """Where a comfort is measured: the controller, its q (SI) and the roads."""

    controller: str
    q: float
    road_class: str
    speed_m_s: float
    duration_s: float
    seed: int
    bump_height_m: float
    bump_frequency_Hz: float
    friction_compensation: float = 0.0

    @property
    def label(self) -> str:
        comp = (
            f", {self.friction_compensation:.0%} of the friction fed forward"
            if self.friction_compensation
            else ""
        )
        return (
            f"{self.controller} q={self.q:.4g}{comp}, ISO 8608 class {self.road_class} at "
            f"{self.speed_m_s:g} m/s for {self.duration_s:g} s; {self.bump_height_m * 1e3:g} mm "
            f"bump at {self.bump_frequency_Hz:g} Hz"
        )


def comfort_setting(
    req: Requirements | None = None,
    controller: str | None = None,
    q: float | None = None,
    friction_compensation: float = 0.0,
) -> ComfortSetting:
    """The requirements' ride (their ``duty_cycle`` block, or its defaults), with the controller
    and the SI ``q`` optionally chosen instead, and the fraction of the friction the controller
    feeds forward."""
    spec = (req.duty_cycle if req is not None else None) or DutyCycleSpec()
    ctrl = controller or spec.controller
    if ctrl not in ("PAS", "FAS", "FASr"):
        raise ParameterError(f"controller {ctrl!r} (valid: PAS, FAS, FASr)")
    q_si = float(q) if q is not None else q_from_paper(spec.q, spec.q_scaling)
    if not (math.isfinite(q_si) and q_si > 0):
        raise ParameterError(f"q {q!r}: a positive number")
    if spec.duration_s < SETTLE_S + 1.0:
        raise ParameterError(
            f"duty_cycle.duration_s {spec.duration_s:g}: a comfort run needs at least "
            f"{SETTLE_S + 1:g} s"
        )
    return ComfortSetting(
        ctrl,
        q_si,
        spec.road_class.upper(),
        spec.speed_m_s,
        spec.duration_s,
        spec.seed,
        spec.bump_height_m,
        spec.bump_frequencies_Hz[0] if spec.bump_frequencies_Hz else 10.0,
        float(friction_compensation),
    )


def actuator_of(p: DesignParameters, friction_torque_Nm: float | None = None) -> Actuator:
    """A design's actuator as the seat sees it.

    Parameters
    ----------
    p : DesignParameters
        The resolved design (:func:`~designspace.design.evaluate.resolve`).
    friction_torque_Nm : float, optional
        Coulomb friction at the motor shaft [N m]; the design's calibrated one (0 without a
        calibration) when omitted.

    Returns
    -------
    Actuator
    """
    env = envelope(p, n_points=21)
    z = np.asarray(env["seat_position_m"], float)
    r = np.asarray(env["transmission_ratio"], float)
    mid = int(np.argmin(np.abs(z)))
    i = drive.spindle_ratio_rad_m(p.lead_m)
    deg = min(POLY_DEGREE, z.size - 1)
    fric = p.coulomb_friction_Nm if friction_torque_Nm is None else float(friction_torque_Nm)
    if not (math.isfinite(fric) and fric >= 0):
        raise ParameterError(f"friction_torque_Nm {friction_torque_Nm!r}: a number >= 0")
    return Actuator(
        mass_kg=float(np.asarray(env["reflected_mass_kg"])[mid]),
        # the whole chain: the spindle's and the levers' (from their sections), at the seat
        stiffness_N_m=float(np.asarray(env["chain_stiffness_N_m"])[mid] * r[mid] ** 2),
        friction_torque_Nm=fric,
        max_torque_Nm=p.max_torque_Nm,
        rated_torque_Nm=p.rated_torque_Nm,
        rated_speed_rad_s=p.rated_speed_rad_s,
        max_speed_rad_s=p.motor_max_speed_rad_s,
        torque_constant=p.torque_constant,
        force_per_torque_poly=tuple(np.polyfit(z, i * p.efficiency * r, deg)),
        speed_per_stroke_speed_poly=tuple(np.polyfit(z, i * r, deg)),
        stroke_half_m=0.5 * (p.seat_height_high_m - p.seat_height_low_m),
        efficiency=p.efficiency,
    )


@functools.lru_cache(maxsize=8)
def _roads(params: RideParameters, s: ComfortSetting):
    road = stochastic_scenario(
        params, s.road_class, s.duration_s, dt_s=params.sample_time_s, seed=s.seed, events=[]
    )
    bump = bump_scenario(
        params, s.bump_height_m, frequency_Hz=s.bump_frequency_Hz, dt_s=params.sample_time_s
    )
    return road, bump


@dataclass(frozen=True, eq=False)
class Comfort:
    """A seat's comfort with one actuator, and the runs behind it.

    ``figures``: ``wk_rms_m_s2`` (ISO 2631 Wk-weighted RMS seat acceleration on the road) [m/s^2],
    ``rms_stroke_m`` [m], ``peak_stroke_m`` (road and bump) [m], ``stroke_half_m`` (the design's)
    [m], ``saturation_s`` and ``saturation_fraction`` (time the command exceeded the limit, road
    and bump) [s], [1], ``torque_rms_Nm`` and ``torque_peak_Nm`` (delivered) [N m],
    ``motor_speed_peak_rad_s`` [rad/s], ``bump_peak_seat_accel_m_s2`` [m/s^2],
    ``friction_torque_Nm`` [N m], ``actuator_mass_kg`` [kg], ``drivetrain_frequency_Hz`` [Hz],
    ``loop_spectral_radius`` (of the sampled linear loop: 1 or more is unstable, the limits then
    bound a limit cycle) [1].
    """

    setting: ComfortSetting
    actuator: Actuator
    road: ActuatedRun
    bump: ActuatedRun
    figures: dict[str, float]
    gain: np.ndarray = field(repr=False)

    def duty_cycle(self) -> DutyCycle:
        """The design's own duty cycle: the bump, then the road (seat-side samples)."""
        runs = (self.bump, self.road)
        t, offset = [], 0.0
        for run in runs:
            t.append(run.time_s - run.time_s[0] + offset)
            offset = t[-1][-1] + (run.time_s[1] - run.time_s[0])
        cat = {
            k: np.concatenate([getattr(r, k) for r in runs])
            for k in ("stroke_m", "stroke_velocity_m_s", "stroke_accel_m_s2", "seat_force_N")
        }
        return duty_from_series(
            np.concatenate(t),
            cat["stroke_m"],
            cat["stroke_velocity_m_s"],
            cat["stroke_accel_m_s2"],
            cat["seat_force_N"],
            f"the design's own ride: {self.setting.label}",
        )


def seat_comfort(
    act: Actuator, setting: ComfortSetting, params: RideParameters | None = None
) -> Comfort:
    """The comfort of the seat with actuator ``act`` (the controller designed on the rigid model
    with the actuator's mass)."""
    params = (params or RideParameters()).with_(speed_m_s=setting.speed_m_s)
    K = controller_gain(control_parameters(params, act), setting.controller, setting.q)
    (t, fr, rr), (tb, fb, rb) = _roads(params, setting)
    comp = setting.friction_compensation
    road = simulate_actuated(params, act, K, t, fr, rr, comp)
    bump = simulate_actuated(params, act, K, tb, fb, rb, comp)
    dt = params.sample_time_s
    settled = t >= t[0] + SETTLE_S
    wk = weighted_series("Wk", road.seat_accel_m_s2, dt)
    torque = np.concatenate([road.motor_torque_Nm, bump.motor_torque_Nm])
    speed = np.concatenate([road.motor_speed_rad_s, bump.motor_speed_rad_s])
    sat = int(np.sum(road.saturated) + np.sum(bump.saturated))
    figures = {
        "wk_rms_m_s2": float(np.sqrt(np.mean(wk[settled] ** 2))),
        "rms_stroke_m": float(np.sqrt(np.mean(road.stroke_m[settled] ** 2))),
        "peak_stroke_m": float(max(np.max(np.abs(road.stroke_m)), np.max(np.abs(bump.stroke_m)))),
        "stroke_half_m": act.stroke_half_m,
        "saturation_s": sat * dt,
        "saturation_fraction": sat / (t.size + tb.size),
        "road_saturation_fraction": float(np.mean(road.saturated)),
        "bump_saturation_fraction": float(np.mean(bump.saturated)),
        "torque_rms_Nm": float(np.sqrt(np.mean(torque**2))),
        "torque_peak_Nm": float(np.max(np.abs(torque))),
        "motor_speed_peak_rad_s": float(np.max(np.abs(speed))),
        "bump_peak_seat_accel_m_s2": float(np.max(np.abs(bump.seat_accel_m_s2))),
        "friction_torque_Nm": act.friction_torque_Nm,
        "actuator_mass_kg": act.mass_kg,
        "drivetrain_frequency_Hz": act.frequency_Hz(),
        "loop_spectral_radius": loop_spectral_radius(params, act, K),
    }
    if act.ideal:  # no motor, no stroke end: its torque, speed and stroke have no meaning
        for k in ("torque_rms_Nm", "torque_peak_Nm", "motor_speed_peak_rad_s", "stroke_half_m"):
            figures[k] = math.nan
    return Comfort(setting, act, road, bump, figures, K)


def design_comfort(
    p: DesignParameters,
    setting: ComfortSetting,
    friction_torque_Nm: float | None = None,
    params: RideParameters | None = None,
) -> Comfort:
    """The comfort of a resolved design (:func:`~designspace.design.evaluate.resolve`)."""
    return seat_comfort(actuator_of(p, friction_torque_Nm), setting, params)


def ideal_comfort(setting: ComfortSetting, params: RideParameters | None = None) -> Comfort:
    """The same roads and controller with the ideal actuator (no mass, limit or friction)."""
    return seat_comfort(ideal_actuator(), setting, params)


def ideal_comfort_covariance(
    setting: ComfortSetting, params: RideParameters | None = None
) -> float:
    """The ideal actuator's Wk-weighted RMS seat acceleration on the stationary road, from the
    stationary covariance with the exact wheelbase delay [m/s^2]: the bound a design's
    comfort approaches as its actuator becomes ideal."""
    params = (params or RideParameters()).with_(speed_m_s=setting.speed_m_s)
    K = controller_gain(params, setting.controller, setting.q)
    W = road_velocity_intensity(setting.road_class, setting.speed_m_s)
    return rms_covariance(ride_model(params), K, W, "delay", {"wk": "Wk"})["wk"]
