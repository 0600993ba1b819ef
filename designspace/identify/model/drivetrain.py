"""The drivetrain effects of the library: the torque constant, the inertia, the seat payload, the
springs, a dead time, a torque offset, and the slow drift in time that no physics explains."""

from __future__ import annotations

import math
import warnings

import numpy as np

from .effects import (
    Effect,
    StandardCase,
    StressDraw,
    declared_torque_constant,
    delay_samples,
    log_uniform,
    not_below_declared,
    on_seat_rig,
    register_effect,
    scaled,
    stack,
)
from .nominal import Context, reflected_inertia_kg_m2
from .plant import HOLDS, SAMPLE_S


# ----------------------------------------------------------------------------- physical bounds
# on the columns' coefficients (the convex selection constrains its path with them): a friction
# level or a mass never below zero in total; a Stribeck excess and a joint friction are positive;
# the torque constant's correction keeps K_m positive
def _declared_inertia(c: Context) -> float:
    d = c.log.declared
    return d.seat_mass_kg if c.mechanism.axis_log else d.drive_inertia_kg_m2


def _torque_constant_columns(c, nl):
    return stack(c.tau_pred_raw)


def _torque_constant_params(p, nl, c):
    return {
        "torque_constant": c.log.declared.torque_constant / (1 + p[0]) if p[0] > -1 else math.inf
    }


def _torque_constant_valid(q):
    return 0 < q["torque_constant"] < math.inf


def _inertia_columns(c, nl):
    return stack(c.a / declared_torque_constant(c))


def _inertia_params(p, nl, c):
    d = c.log.declared
    if c.mechanism.axis_log:
        # a bare axis: the "motor" is the axis itself, the extra inertia is moving mass [kg]
        return {"inertia_extra_kg_m2": p[0], c.mechanism.moving_inertia_name: d.seat_mass_kg + p[0]}
    return {"inertia_extra_kg_m2": p[0], "drive_inertia_kg_m2": d.drive_inertia_kg_m2 + p[0]}


def _torque_constant_change(q, c):
    return q["torque_constant"] / c.log.declared.torque_constant - 1.0


def _inertia_change(q, c):
    return q["inertia_extra_kg_m2"] / reflected_inertia_kg_m2(c)


def _payload_change(q, c):
    m = c.log.declared.seat_mass_kg
    return q["seat_payload_kg"] / m if m > 0 else math.inf


def _inertia_valid(q):
    return min(v for k, v in q.items() if k != "inertia_extra_kg_m2") > 0


def _payload_columns(c, nl):
    return stack((c.ydd + c.log.declared.gravity_m_s2) * c.dydth / declared_torque_constant(c))


def _payload_params(p, nl, c):
    return {"seat_payload_kg": p[0], "seat_mass_kg": c.log.declared.seat_mass_kg + p[0]}


def _payload_valid(q):
    return q["seat_mass_kg"] > 0


def _spring_columns(c, nl):
    return stack(
        c.z_meas * c.dydth / declared_torque_constant(c), -c.dydth / declared_torque_constant(c)
    )


def _spring_params(p, nl, c):
    return {
        "stiffness_N_m": p[0],
        "preload_N": p[1],
        "total_stiffness_N_m": c.log.declared.spring_stiffness_N_m + p[0],
    }


def _spring_valid(q):
    return q["total_stiffness_N_m"] >= 0  # springs push back: no negative installed stiffness


def _delay_columns(c, nl):
    # a dead time d delays all the torque the drive applies, tau_ref(t) = tau_model(t + d), so it
    # delays every other effect's torque with the nominal model's. Stated on the target's side:
    # with this column (coefficient 1) the residual compares the logged reference moved back by
    # d, tau_ref(t - d), with the model at t, and the other effects' columns stay linear;
    # ``validation.predict`` moves the whole prediction forward by d instead, by the same
    # all-pass shift (:func:`.effects.delay_samples`), so the two residuals agree
    ref = c.tau_meas_raw if c.tau_meas_raw is not None else c.tau_meas
    return stack(ref - delay_samples(ref, -nl / c.dt))


DELAY_MIN_SAMPLES = 0.05  # the grid's shortest delay, in the log's sample periods (its edge)
DELAY_FINE_SAMPLES = 2.0  # 14 geometric steps (a ratio of 1.33) up to here, then coarser
DELAY_MAX_S = 6e-3


def _delay_grid(c):
    """A twentieth of a sample period to 6 ms: 14 geometric steps (a ratio of 1.33) up to two
    samples and 20 beyond. An optimum on the grid's first point is refused as every edge is, so
    the shortest delay taken is about a fifteenth of a sample. Sought from half a sample before:
    a virtual rig's speed steps put a delay at 1.5 to 3 times the noise at 0.1 to 0.5 samples,
    and one at half a sample had its optimum on the grid's edge. On the real EMPS log (1 kHz)
    no delay is taken when they are sought from a twentieth (an older loop, before the
    fractional delay was an all-pass shift, took a 0.3-sample one there, which predicted the
    reversals worse)."""
    lo = DELAY_MIN_SAMPLES * c.dt
    if lo >= DELAY_MAX_S:
        return (lo,)
    top = min(DELAY_FINE_SAMPLES * c.dt, DELAY_MAX_S)
    fine = np.geomspace(lo, top, 14)  # top > lo: lo is a twentieth of a sample, under 6 ms
    coarse = np.geomspace(top, DELAY_MAX_S, 21)[1:] if top < DELAY_MAX_S else ()
    return tuple(float(v) for v in np.concatenate([fine, coarse]))


def _delay_params(p, nl, c):
    return {"delay_s": nl}


def _offset_columns(c, nl):
    return stack(np.ones_like(c.t) / declared_torque_constant(c))


def _offset_params(p, nl, c):
    return {"offset_Nm": p[0]}


# ----------------------------------------------------------------------------- rig terms
def _torque_constant_rig(p, plant):
    if "torque_constant" in p:
        plant.torque_constant = float(p["torque_constant"])
    elif "K_m" in p:  # the name before the torque constant had one name everywhere
        warnings.warn(
            "torque_constant.K_m is deprecated: name it torque_constant.torque_constant",
            DeprecationWarning,
            stacklevel=2,
        )
        plant.torque_constant = float(p["K_m"])


def _inertia_rig(p, plant):
    plant.drive_inertia_kg_m2 += float(p.get("inertia_extra_kg_m2", 0.0))


def _payload_rig(p, plant):
    plant.seat_mass_kg += float(p.get("seat_payload_kg", 0.0))


def _spring_rig(p, plant):
    plant.spring_stiffness_N_m += float(p.get("stiffness_N_m", 0.0))
    plant.spring_preload_N += float(p.get("preload_N", 0.0))


def _delay_rig(p, plant):
    # the library's drive holds each reference over the sample; the rig also ramps across it
    plant.delay_s = float(p.get("delay_s", 0.0))
    plant.hold = str(p.get("hold", "zoh"))
    if plant.hold not in HOLDS:
        raise ValueError(f"hold {plant.hold!r} is not one of {', '.join(HOLDS)}")


def _offset_rig(p, plant):
    offset = float(p.get("offset_Nm", 0.0))
    plant.load_terms.append(lambda kin: lambda t, th, w: offset)


def _delay_draw(rng):
    """0.5 to 5 periods of the virtual rig's sample."""
    return {"delay_s": log_uniform(rng, 0.5, 5.0) * SAMPLE_S}


def _delay_ramped(p, rng, plant):
    """Half the delays with a drive that ramps across the sample instead of holding it."""
    if rng.random() < 0.5:
        p["hold"] = "ramp"


register_effect(
    Effect(
        "torque_constant",
        "torque",
        "proportional to the whole predicted torque",
        _torque_constant_columns,
        _torque_constant_params,
        valid=_torque_constant_valid,
        prior_change=_torque_constant_change,
        bounds=lambda c: [(-0.99, None)],
        rescales_torque=True,
        units={"torque_constant": "1"},
        rig=_torque_constant_rig,
        rig_params=("torque_constant", "K_m"),
        case=StandardCase(
            {"torque_constant": {"torque_constant": 1.27}},
            "speed_step",
            {"duration_s": 8.0},
            (("torque_constant", 1.27, 0.10),),
        ),
        # a linear axis declares its force gain (the log gives force, not a reference)
        applies_to=on_seat_rig,
        calibrates={"torque_constant": "torque_constant"},
        stress=StressDraw(
            seat=lambda rng: {
                "torque_constant": float(
                    rng.choice([log_uniform(rng, 0.75, 0.9), log_uniform(rng, 1.12, 1.35)])
                )
            },
            size=scaled("torque_constant", null_from="torque_constant"),
            seat_experiments=("speed_step",),
        ),
    )
)

register_effect(
    Effect(
        "inertia",
        "torque",
        "proportional to the motor acceleration",
        _inertia_columns,
        _inertia_params,
        valid=_inertia_valid,
        prior_change=_inertia_change,
        bounds=not_below_declared(_declared_inertia),
        units={
            "inertia_extra_kg_m2": "kg m^2",
            "drive_inertia_kg_m2": "kg m^2",
            "moving_mass_kg": "kg",
        },
        rig=_inertia_rig,
        rig_params=("inertia_extra_kg_m2",),
        case=StandardCase(
            {"inertia": {"inertia_extra_kg_m2": 0.5e-4}},
            "speed_step",
            {"duration_s": 8.0},
            (("inertia_extra_kg_m2", 0.5e-4, 0.10),),
        ),
        stress=StressDraw(
            seat=lambda rng: {"inertia_extra_kg_m2": log_uniform(rng, 0.4e-4, 1.0e-4)},
            axis=lambda rng: {"inertia_extra_kg_m2": log_uniform(rng, 6.0, 20.0)},
            rotor=lambda rng: {"inertia_extra_kg_m2": log_uniform(rng, 1e-3, 3e-3)},
            size=scaled("inertia_extra_kg_m2"),
            seat_experiments=("speed_step",),
            axis_experiments=("speed_step",),
        ),
    )
)

register_effect(
    Effect(
        "payload",
        "torque",
        "seat acceleration plus gravity, referred through the ratio",
        _payload_columns,
        _payload_params,
        valid=_payload_valid,
        prior_change=_payload_change,
        bounds=not_below_declared(lambda c: c.log.declared.seat_mass_kg),
        units={"seat_payload_kg": "kg", "seat_mass_kg": "kg"},
        rig=_payload_rig,
        rig_params=("seat_payload_kg",),
        case=StandardCase(
            {"payload": {"seat_payload_kg": 5.0}},
            "speed_step",
            {"duration_s": 8.0},
            (("seat_payload_kg", 5.0, 0.10),),
        ),
        applies_to=on_seat_rig,
        stress=StressDraw(
            seat=lambda rng: {"seat_payload_kg": log_uniform(rng, 4.0, 12.0)},
            size=scaled("seat_payload_kg"),
            seat_experiments=("speed_step",),
        ),
    )
)

register_effect(
    Effect(
        "spring",
        "torque",
        "a force that grows with the seat position, referred through the ratio",
        _spring_columns,
        _spring_params,
        valid=_spring_valid,
        bounds=lambda c: [(-c.log.declared.spring_stiffness_N_m, None), (None, None)],
        units={"stiffness_N_m": "N/m", "preload_N": "N", "total_stiffness_N_m": "N/m"},
        rig=_spring_rig,
        rig_params=("stiffness_N_m", "preload_N"),
        case=StandardCase(
            {"spring": {"stiffness_N_m": 9230.0, "preload_N": 50.0}},
            "spring",
            {"frequency_Hz": 0.5, "duration_s": 10.0},
            (("stiffness_N_m", 9230.0, 0.10), ("preload_N", 50.0, 0.10)),
        ),
        stress=StressDraw(
            seat=lambda rng: {
                "stiffness_N_m": log_uniform(rng, 6000.0, 14000.0),
                "preload_N": log_uniform(rng, 30.0, 80.0),
            },
            seat_experiments=("spring",),
        ),
    )
)

register_effect(
    Effect(
        "delay",
        "torque",
        "the rate of change of the torque (a lag)",
        _delay_columns,
        _delay_params,
        nonlinear=_delay_grid,
        refine=True,
        fixed=True,
        delays_prediction=True,
        units={"delay_s": "s"},
        rig=_delay_rig,
        rig_params=("delay_s", "hold"),
        # stated resolution: half the 0.5 ms sample (0.25 ms)
        case=StandardCase(
            {"delay": {"delay_s": 1e-3}},
            "speed_step",
            {"duration_s": 8.0},
            (("delay_s", 1e-3, 0.25),),
        ),
        stress=StressDraw(
            seat=_delay_draw,
            axis=_delay_draw,
            rotor=_delay_draw,
            size=scaled("delay_s"),
            seat_experiments=("speed_step",),
            axis_experiments=("speed_step",),
            other_form=_delay_ramped,
            in_other_form=lambda p: p.get("hold", "zoh") != "zoh",
        ),
    )
)

register_effect(
    Effect(
        "offset",
        "torque",
        "a constant bias of the torque or force",
        _offset_columns,
        _offset_params,
        units={"offset_Nm": "N m"},
        rig=_offset_rig,
        rig_params=("offset_Nm",),
        case=StandardCase(
            {"offset": {"offset_Nm": 0.05}},
            "slow_sine",
            {"frequency_Hz": 0.5, "duration_s": 10.0},
            (("offset_Nm", 0.05, 0.10),),
        ),
    )
)
