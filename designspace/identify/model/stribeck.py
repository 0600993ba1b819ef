"""The Stribeck curve: a speed-sign step that decays as the speed rises, ``F_s exp(-(|w| /
w_s)^d)``, of static level ``F_s`` [N m], Stribeck speed ``w_s`` [rad/s] and exponent ``d`` (the
Gaussian's 2 to the heavy tail of 0.5): its columns, parameters, search grid, the speeds its fall
spans and whether the logs resolve them, its term on the virtual rig and the stress test's draws.
The effect is registered with the other friction effects (:mod:`.friction`)."""

from __future__ import annotations

import math

import numpy as np

from ...models.drive import nut_travel_per_motor_angle_m
from .effects import declared_torque_constant, log_uniform, nut_travel, stack
from .nominal import SG_WINDOW, Context
from .problem import Problem


def stribeck_columns(c, nl):
    speed, exponent = nl
    return stack(
        c.sgn * np.exp(-((np.abs(c.w_f) / speed) ** exponent)) / declared_torque_constant(c)
    )


def stribeck_params(p, nl, c):
    speed, exponent = nl
    return {"static_extra_Nm": p[0], "stribeck_speed_rad_s": speed, "exponent": exponent}


_K_RIG = nut_travel_per_motor_angle_m(0.010)  # the rig's 10 mm lead, where the grid was set


def stribeck_grid(c: Context):
    """Stribeck speeds from 0.3 to 30 rad/s on the rig's 10 mm lead, i.e. 0.5 to 48 mm/s at the
    nut; the same nut speeds on another lead or on a linear axis (1 m per rad: 0.5 to 48 mm/s).
    A rotary axis has no nut: its angle is a motor's, and the grid is the motor speeds (it had
    been the linear axis's, 0.5 to 48 mrad/s, below any rotor's curve)."""
    rotor = c.mechanism.axis_log and c.mechanism.motor_angle_logged
    return tuple(np.geomspace(0.3, 30, 13) * (1.0 if rotor else _K_RIG / nut_travel(c)))


# the curve's exponent (its shape, searched with the speed and refined between these): the
# Gaussian of 2 to the heavy tail of 0.5, the range reported for lubricated contacts
STRIBECK_EXPONENTS = (0.5, 1.0, 2.0)
STRIBECK_FALL = (0.9, 0.02)  # the share of its static level the curve falls from, and to


def stribeck_band(exponent: float = 2.0) -> tuple[float, float]:
    """The speeds, over the Stribeck speed, where a curve of this exponent falls through
    :data:`STRIBECK_FALL` (0.325 to 1.98 for the Gaussian; 0.011 to 15 for an exponent of a
    half)."""
    return tuple((-math.log(share)) ** (1.0 / exponent) for share in STRIBECK_FALL)


STRIBECK_BAND = stribeck_band(2.0)


def stribeck_resolved(prob: Problem, nl) -> bool:
    """Whether the valid samples resolve a Stribeck curve's fall: at least a smoothing window of
    them at speeds within its :func:`stribeck_band` of its Stribeck speed. A linear axis's speed
    steps reverse within a sample or two, so a narrow curve's whole fall lies between two samples
    at every reversal (8 to 14 such samples in a log), where it stands for anything that happens
    at the reversal: in the stress test such curves took static levels 17 to 52 times the Coulomb
    level beside them. Curves found where they were injected had 69 such samples and more."""
    speed, exponent = nl
    w = np.abs(np.concatenate([c.w_f for c in prob.ctxs]))[prob.mask]
    lo, hi = stribeck_band(exponent)
    return np.count_nonzero((w > lo * speed) & (w < hi * speed)) >= SG_WINDOW


def stribeck_valid(q):
    return q["static_extra_Nm"] > 0


def stribeck_rig(p, plant):
    # the Gaussian (exponent 2) unless an exponent is given
    fs = float(p.get("static_extra_Nm", 0.0))
    ws = float(p.get("stribeck_speed_rad_s", 1.0))
    delta = float(p.get("exponent", 2.0))
    plant.friction_terms.append(
        lambda kin: lambda th, w, yp: fs * math.exp(-(abs(w / ws) ** delta))
    )


def stribeck_draw(rng, static, speed):
    p = {
        "static_extra_Nm": log_uniform(rng, *static),
        "stribeck_speed_rad_s": log_uniform(rng, *speed),
    }
    if rng.random() < 0.5:
        p["exponent"] = float(rng.choice([0.5, 1.0, 1.5]))  # not the Gaussian
    return p


def stribeck_below_coulomb(p, rng, plant):
    """A third of the curves, where there is a Coulomb level to lie below, start from a static
    level 30 to 70 % below it: the friction rises to the Coulomb level as the speed grows."""
    level = plant.coulomb_Nm
    if rng.random() < 1 / 3 and level > 0:
        p["static_extra_Nm"] = -float(rng.uniform(0.3, 0.7)) * level
