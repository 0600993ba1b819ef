"""Friction of shapes found on real axes beyond the paper's: viscous friction that differs with the
direction of motion, and a Coulomb level that varies along the travel."""

from __future__ import annotations

import numpy as np

from .effects import (
    Effect,
    StandardCase,
    declared_torque_constant,
    hat_basis,
    register_effect,
    stack,
)


def _viscous_asymmetry_columns(c, nl):
    return stack(np.abs(c.w) / declared_torque_constant(c))


def _viscous_asymmetry_params(p, nl, c):
    # viscous friction b+ w (w > 0) and b- w (w < 0) is b w + a |w| with a = (b+ - b-) / 2
    return {"viscous_asymmetry_Nm_s_rad": p[0]}


def _travel_friction_columns(c, nl):
    # the Coulomb level as a quadratic in the motor angle (the axis position on a linear axis),
    # about the angle zero of the log; the constant part is the coulomb effect's
    return stack(
        c.sgn * c.th / declared_torque_constant(c), c.sgn * c.th**2 / declared_torque_constant(c)
    )


def _speed_shaped_friction(c):
    # a Coulomb level that depends on the speed in any smooth way (sign times hats in |speed|)
    return c.sgn[:, None] * hat_basis(np.abs(c.w_f)) / declared_torque_constant(c)


def _travel_friction_params(p, nl, c):
    th = np.asarray(c.th, float)
    grid = np.linspace(th.min(), th.max(), 201)
    level = p[0] * grid + p[1] * grid**2
    return {
        "slope_Nm_per_rad": p[0],
        "curvature_Nm_per_rad2": p[1],
        "variation_over_travel_Nm": float(level.max() - level.min()),
    }


# ----------------------------------------------------------------------------- rig terms
def _viscous_asymmetry_rig(p, plant):
    a = float(p.get("viscous_asymmetry_Nm_s_rad", 0.0))
    plant.load_terms.append(lambda kin: lambda t, th, w: a * abs(w))


def _travel_friction_rig(p, plant):
    slope = float(p.get("slope_Nm_per_rad", 0.0))
    curv = float(p.get("curvature_Nm_per_rad2", 0.0))
    plant.friction_terms.append(lambda kin: lambda th, w, yp: slope * th + curv * th * th)


register_effect(
    Effect(
        "viscous_asymmetry",
        "torque",
        "a term in the speed's magnitude: viscous friction that differs with the direction",
        _viscous_asymmetry_columns,
        _viscous_asymmetry_params,
        units={"viscous_asymmetry_Nm_s_rad": "N m s/rad"},
        rig=_viscous_asymmetry_rig,
        rig_params=("viscous_asymmetry_Nm_s_rad",),
        case=StandardCase(
            {"viscous_asymmetry": {"viscous_asymmetry_Nm_s_rad": 2e-4}},
            "slow_sine",
            {"frequency_Hz": 0.5, "duration_s": 10.0},
            (("viscous_asymmetry_Nm_s_rad", 2e-4, 0.10),),
        ),
    )
)


register_effect(
    Effect(
        "travel_friction",
        "torque",
        "a speed-sign step whose size varies smoothly along the travel",
        _travel_friction_columns,
        _travel_friction_params,
        confounders=_speed_shaped_friction,
        units={
            "slope_Nm_per_rad": "N m/rad",
            "curvature_Nm_per_rad2": "N m/rad^2",
            "variation_over_travel_Nm": "N m",
        },
        rig=_travel_friction_rig,
        rig_params=("slope_Nm_per_rad", "curvature_Nm_per_rad2"),
        # on a slow sine the level's slope along the travel is not a speed dependence (its
        # curvature would be: the position's square is the speed's, mirrored)
        case=StandardCase(
            {"travel_friction": {"slope_Nm_per_rad": 1e-3}},
            "slow_sine",
            {"frequency_Hz": 0.1, "duration_s": 20.0},
            (("slope_Nm_per_rad", 1e-3, 0.10),),
        ),
    )
)
