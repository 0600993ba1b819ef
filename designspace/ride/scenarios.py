"""Time simulations of the closed loop (paper Figures 4-5): cosine bump, ISO 8608 road with events,
and the requirements that the peaks of a set of simulations give."""

from __future__ import annotations

import math

import numpy as np

from ..errors import ParameterError
from ..models.road import add_events, cosine_bump_profile, stochastic_profile
from .model import I_VSEAT, I_ZSS, RideParameters, discretise, ride_model

MIN_ROAD_S = 1.0  # a road shorter than this holds too little to size anything on


def simulate(params: RideParameters, K: np.ndarray, time_s, road_front_m, road_rear_m, dt_s=None):
    """Closed-loop response to given front and rear road profiles sampled on ``time_s`` (ZOH on the
    road velocity). Returns a tidy DataFrame with the eight quantities of the paper's Figures
    4-5."""
    import pandas as pd

    model = ride_model(params)
    t = np.asarray(time_s, dtype=float)
    dt = float(t[1] - t[0]) if dt_s is None else dt_s
    wf = np.gradient(np.asarray(road_front_m, float), dt)
    wr = np.gradient(np.asarray(road_rear_m, float), dt)
    Acl = model.A - model.B @ K
    Phi, Gam = discretise(Acl, model.G, dt)
    x = np.zeros(10)
    X = np.empty((t.size, 10))
    for k in range(t.size):
        X[k] = x
        x = Phi @ x + Gam @ np.array([wf[k], wr[k]])
    u = -(X @ K[0])
    xdot = X @ Acl.T + np.column_stack([wf, wr]) @ model.G.T
    return pd.DataFrame(
        {
            "time_s": t,
            "heave_accel_m_s2": xdot[:, 6],
            "pitch_accel_rad_s2": xdot[:, 7],
            "seat_accel_m_s2": xdot[:, I_VSEAT],
            "stroke_m": X[:, I_ZSS],
            "actuator_force_N": u,
            "stroke_velocity_m_s": xdot[:, I_ZSS],
            "stroke_accel_m_s2": xdot[:, I_VSEAT]
            - xdot[:, 6]
            + params.seat_distance_m * xdot[:, 7],
            "ground_velocity_front_m_s": wf,
            "ground_velocity_rear_m_s": wr,
            "road_front_m": np.asarray(road_front_m, float),
        }
    )


def bump_scenario(
    params: RideParameters,
    height_m: float = 0.10,
    length_m: float | None = None,
    frequency_Hz: float = 10.0,
    duration_s: float = 3.0,
    dt_s: float = 1e-3,
    lead_in_s: float = 0.2,
):
    """Cosine bump (paper §2.2: 10 cm, 10 Hz at 15 m/s, i.e. 1.5 m long) for front and rear
    wheels."""
    if not height_m > 0:
        raise ParameterError(f"bump height must be positive (got {height_m!r})")
    length = params.speed_m_s / frequency_Hz if length_m is None else length_m
    t = np.arange(0.0, duration_s, dt_s)
    x = params.speed_m_s * t
    start = params.speed_m_s * lead_in_s
    front = cosine_bump_profile(x, height_m, length, start)
    rear = cosine_bump_profile(x, height_m, length, start + params.wheelbase_m)
    return t, front, rear


def stochastic_scenario(
    params: RideParameters,
    road_class: str = "C",
    duration_s: float = 20.0,
    dt_s: float = 1e-3,
    seed: int = 0,
    events=None,
):
    """ISO 8608 road with added bumps and potholes (default: a 6 cm bump and a 5 cm pothole)."""
    if not (math.isfinite(duration_s) and duration_s >= MIN_ROAD_S):
        raise ParameterError(
            f"duration_s {duration_s!r}: a road simulation needs at least {MIN_ROAD_S:g} s"
        )
    v = params.speed_m_s
    length = v * duration_s + params.wheelbase_m + 5.0
    dx = v * dt_s
    xs, z = stochastic_profile(length, dx, road_class, seed)
    events = (
        events
        if events is not None
        else [(0.3 * v * duration_s, 0.5, 0.06), (0.65 * v * duration_s, 0.4, -0.05)]
    )
    z = add_events(xs, z, events)
    t = np.arange(0.0, duration_s, dt_s)
    x_front = v * t + params.wheelbase_m
    front = np.interp(x_front, xs, z)
    rear = np.interp(x_front - params.wheelbase_m, xs, z)
    return t, front, rear


REQUIREMENT_RESERVE = 1.25  # requirements are the simulated peaks times this reserve factor


def requirements_from_simulations(
    sims, reserve: float = REQUIREMENT_RESERVE, source: str = "ride simulation"
):
    """Peak stroke, stroke velocity, relative acceleration and actuator force (and the RMS force)
    over a set of simulations, times ``reserve``, as a :class:`~designspace.design.Requirements`
    object."""
    from ..design.schema import Requirements

    if not reserve >= 1:
        raise ParameterError(f"reserve factor must be at least 1 (got {reserve!r})")
    frames = list(sims.values()) if isinstance(sims, dict) else list(sims)
    stroke = max(float(np.max(np.abs(d["stroke_m"]))) for d in frames)
    vel = max(float(np.max(np.abs(d["stroke_velocity_m_s"]))) for d in frames)
    acc = max(float(np.max(np.abs(d["stroke_accel_m_s2"]))) for d in frames)
    force = max(float(np.max(np.abs(d["actuator_force_N"]))) for d in frames)
    rms = max(float(np.sqrt(np.mean(np.asarray(d["actuator_force_N"]) ** 2))) for d in frames)
    base = Requirements()
    return Requirements(
        source=f"{source} (reserve x{reserve:g})",
        stroke_m=2 * stroke * reserve,
        seat_speed_m_s=vel * reserve,
        seat_accel_m_s2=acc * reserve,
        seat_force_N=force * reserve,
        seat_force_rms_N=max(rms * reserve, 1e-9),
        spring_static_load_N=base.spring_static_load_N,
        spring_stiffness_N_m=base.spring_stiffness_N_m,
    ), {
        "peak_stroke_m": stroke,
        "peak_stroke_velocity_m_s": vel,
        "peak_relative_accel_m_s2": acc,
        "peak_actuator_force_N": force,
        "rms_actuator_force_N": rms,
    }


def duty_cycle(spec, params: RideParameters | None = None):
    """The duty cycle a requirements file's ``duty_cycle`` block stands for (deterministic, seeded).

    The bump(s) and the ISO 8608 road of ``spec`` (a
    :class:`~designspace.design.schema.DutyCycleSpec`)
    simulated with its controller; the samples are the seat-suspension stroke, its velocity and
    acceleration and the actuator force, one after the other in time.
    """
    from ..design.duty import duty_from_series
    from .control import controller_gain, q_from_paper

    params = (params or RideParameters()).with_(speed_m_s=spec.speed_m_s)
    K = controller_gain(params, spec.controller, q_from_paper(spec.q, spec.q_scaling))
    frames = []
    for f in spec.bump_frequencies_Hz:
        t, fr, rr = bump_scenario(params, spec.bump_height_m, frequency_Hz=f)
        frames.append(simulate(params, K, t, fr, rr))
    t, fr, rr = stochastic_scenario(
        params, spec.road_class.upper(), spec.duration_s, seed=spec.seed
    )
    frames.append(simulate(params, K, t, fr, rr))
    offset, cols = 0.0, {k: [] for k in ("t", "z", "v", "a", "f")}
    for d in frames:
        tt = d["time_s"].to_numpy()
        cols["t"].append(tt + offset)
        offset += tt[-1] + (tt[1] - tt[0])
        cols["z"].append(d["stroke_m"].to_numpy())
        cols["v"].append(d["stroke_velocity_m_s"].to_numpy())
        cols["a"].append(d["stroke_accel_m_s2"].to_numpy())
        cols["f"].append(d["actuator_force_N"].to_numpy())
    c = {k: np.concatenate(v) for k, v in cols.items()}
    src = (
        f"ride: {spec.controller} q={spec.q:g} ({spec.q_scaling}), {spec.speed_m_s:g} m/s, class "
        f"{spec.road_class}, bumps {spec.bump_height_m:g} m"
    )
    return duty_from_series(c["t"], c["z"], c["v"], c["a"], c["f"], src)
