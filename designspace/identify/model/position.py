"""The position-channel effects of the library: the lever length that sets the kinematics, the
drivetrain's compliance and its backlash."""

from __future__ import annotations

import math

import numpy as np

from .effects import (
    Effect,
    StandardCase,
    StressDraw,
    log_uniform,
    nut_travel,
    on_seat_rig,
    register_effect,
    stack,
)
from .nominal import Context, seat_kinematics


def _z_with_lever(c: Context, L: float):
    d = c.log.declared
    z0 = np.zeros(1)
    y, *_ = seat_kinematics(c.mechanism, L, d.central_height_m, c.lead_m, c.th, c.w, c.a)
    y0 = seat_kinematics(c.mechanism, L, d.central_height_m, c.lead_m, z0, z0, z0)[0][0]
    return y - y0


def _lever_grid(c: Context):
    L = c.log.declared.lever_length_m
    if not c.mechanism.lever_length_sets_kinematics:
        return ()
    yc = c.log.declared.central_height_m
    return tuple(L * f for f in np.linspace(0.9, 1.1, 41) if L * f > yc + 0.05)


# ----------------------------------------------------------------------------- position channel
def _lever_length_columns(c, nl):
    return stack(_z_with_lever(c, nl) - c.z_pred_raw)


def _lever_length_params(p, nl, c):
    return {"lever_length_m": nl}


def _compliance_columns(c, nl):
    return stack(-c.dydth / nut_travel(c) * c.nut_force)


def _compliance_params(p, nl, c):
    k = 1 / p[0] if p[0] > 0 else math.inf
    return {"stiffness_N_m": k, "stiffness_kN_mm": k / 1e6 if p[0] > 0 else math.inf}


def _compliance_valid(q):
    return math.isfinite(q["stiffness_N_m"]) and q["stiffness_N_m"] > 0


def _backlash_columns(c, nl):
    return stack(-c.dydth / nut_travel(c) * 0.5 * np.tanh(c.nut_force / nl))


def _backlash_params(p, nl, c):
    return {"backlash_m": p[0], "force_scale_N": nl}


def _backlash_valid(q):
    return q["backlash_m"] > 0


# ----------------------------------------------------------------------------- rig terms
def _lever_length_rig(p, plant):
    if "lever_length_m" in p:
        plant.lever_length_m = float(p["lever_length_m"])


def _compliance_rig(p, plant):
    if "stiffness_N_m" in p:
        plant.drivetrain_stiffness_N_m = float(p["stiffness_N_m"])


def _backlash_rig(p, plant):
    plant.backlash_m = float(p.get("backlash_m", 0.0))


def _lever_change(found, rig):
    """The reported lever length as a change from the rig's (what a tolerance is judged on)."""
    if "lever_length_m" in found:
        found["lever_length_change_m"] = found["lever_length_m"] - rig["lever_length_m"]
    return found


register_effect(
    Effect(
        "lever_length",
        "position",
        "seat-position error that grows with the stroke",
        _lever_length_columns,
        _lever_length_params,
        nonlinear=_lever_grid,
        refine=True,
        fixed=True,
        sets_kinematics=True,
        units={"lever_length_m": "m"},
        rig=_lever_length_rig,
        rig_params=("lever_length_m",),
        case=StandardCase(
            {"lever_length": {"lever_length_m": 0.264}},
            "slow_sine",
            {"frequency_Hz": 0.5, "duration_s": 10.0},
            (("lever_length_m", 0.264, 0.10),),
        ),
        applies_to=on_seat_rig,
        stress=StressDraw(
            seat=lambda rng: {
                "lever_length_m": 0.260
                * (1 + float(rng.choice([-1, 1])) * log_uniform(rng, 0.012, 0.04))
            },
            seat_experiments=("slow_sine",),
            # a mechanism whose kinematics do not follow the lever leaves it nothing to change
            drawn_on=lambda m: m.lever_length_sets_kinematics and not m.axis_log,
            compare=lambda p, rig: {
                "lever_length_change_m": p["lever_length_m"] - rig["lever_length_m"]
            },
            comparable=_lever_change,
        ),
    )
)

register_effect(
    Effect(
        "compliance",
        "position",
        "seat-position lag proportional to the nut force",
        _compliance_columns,
        _compliance_params,
        valid=_compliance_valid,
        units={"stiffness_N_m": "N/m", "stiffness_kN_mm": "kN/mm"},
        rig=_compliance_rig,
        rig_params=("stiffness_N_m",),
        case=StandardCase(
            {"compliance": {"stiffness_N_m": 5.6e6}},
            "locked",
            {"duration_s": 20.0},
            (("stiffness_N_m", 5.6e6, 0.10),),
        ),
        applies_to=on_seat_rig,
        stress=StressDraw(
            seat=lambda rng: {"stiffness_N_m": log_uniform(rng, 3.0e6, 8.0e6)},
            seat_experiments=("locked",),
        ),
    )
)

register_effect(
    Effect(
        "backlash",
        "position",
        "a seat-position jump where the nut force changes sign",
        _backlash_columns,
        _backlash_params,
        nonlinear=(0.5, 2.0, 5.0, 20.0, 50.0, 150.0, 500.0),
        valid=_backlash_valid,
        edge_ok=True,
        units={"backlash_m": "m", "force_scale_N": "N"},
        rig=_backlash_rig,
        rig_params=("backlash_m",),
        case=StandardCase(
            {"backlash": {"backlash_m": 0.1e-3}},
            "locked",
            {"duration_s": 20.0},
            (("backlash_m", 0.1e-3, 0.10),),
        ),
        applies_to=on_seat_rig,
        stress=StressDraw(
            seat=lambda rng: {"backlash_m": log_uniform(rng, 0.07e-3, 0.2e-3)},
            seat_experiments=("locked",),
        ),
    )
)
