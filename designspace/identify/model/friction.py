"""The friction effects of the library: Coulomb, viscous and its asymmetry, Stribeck, presliding
(Dahl), friction that follows the transmission ratio or varies along the travel, and cogging."""

from __future__ import annotations

import math

import numba
import numpy as np

from .effects import (
    Effect,
    StandardCase,
    StressDraw,
    declared_coulomb,
    declared_torque_constant,
    log_uniform,
    not_below_declared,
    positive,
    register_effect,
    scaled,
    stack,
)
from .plant import FRICTION_FORMS
from .problem import Problem
from .stribeck import (
    STRIBECK_EXPONENTS,
    stribeck_below_coulomb,
    stribeck_columns,
    stribeck_draw,
    stribeck_grid,
    stribeck_params,
    stribeck_resolved,
    stribeck_rig,
    stribeck_valid,
)


@numba.njit(cache=True)
def _dahl_kernel(th, direction, sigma_over_fc):
    """Sample by sample: within a stroke, ``F = s - (s - F0) exp(-sigma |th - th0|)`` from the
    stroke's first angle ``th0`` and force ``F0`` (the force the previous stroke ended at)."""
    out = np.empty_like(th)
    F0 = direction[0]
    start = 0
    for i in range(len(th)):
        if i > 0 and direction[i] != direction[i - 1]:
            F0 = out[i - 1]
            start = i
        s = direction[i]
        out[i] = s - (s - F0) * math.exp(-sigma_over_fc * abs(th[i] - th[start]))
    return out


def dahl_unit(th, w, sigma_over_fc):
    """Dahl friction of unit Coulomb level against the motor angle.

    ``dF/dth = s (1 - F sgn(dth))``, in closed form per stroke between reversals [1].
    """
    direction = np.sign(np.asarray(w, dtype=float))
    direction[direction == 0] = 1
    return _dahl_kernel(np.asarray(th, dtype=float), direction, float(sigma_over_fc))


def _cogging_prescreen(prob: Problem, base_X, base_fixed, grid, rows, keep: int = 3):
    """Periods per revolution whose raw sin/cos columns carry the most residual power (one pass
    each)."""
    y = prob.y - base_fixed
    coef = prob.solve(base_X, y, rows)
    r = (y - (base_X @ coef if coef.size else 0.0))[rows]
    th = np.concatenate([c.th for c in prob.ctxs])[rows]
    base = np.exp(-1j * th)
    z = np.ones_like(base)
    power, n_prev = [], 0
    for n in grid:  # e^{-i n th} by repeated multiplication (grid ascending integers)
        for _ in range(int(n) - n_prev):
            z *= base
        n_prev = int(n)
        power.append(abs(np.mean(r * z)))
    best = np.argsort(power)[::-1][:keep]
    return tuple(grid[i] for i in sorted(best))


# ----------------------------------------------------------------------------- torque channel
def _coulomb_columns(c, nl):
    return stack(c.sgn / declared_torque_constant(c))


def _coulomb_params(p, nl, c):
    return {"coulomb_Nm": p[0], "total_coulomb_Nm": declared_coulomb(c) + p[0]}


def _viscous_columns(c, nl):
    return stack(c.w / declared_torque_constant(c))


def _viscous_params(p, nl, c):
    return {
        "viscous_Nm_s_rad": p[0],
        "viscous_Nm_per_100rpm": p[0] * 100 * 2 * math.pi / 60,
        "total_viscous_Nm_s_rad": c.log.declared.viscous_Nm_s_rad + p[0],
    }


def _viscous_valid(q):
    return q["total_viscous_Nm_s_rad"] >= 0  # friction dissipates: never a negative coefficient


def _coulomb_valid(q):
    return q["total_coulomb_Nm"] >= 0


def _presliding_columns(c, nl):
    fc = max(declared_coulomb(c), 1e-6)
    return stack(fc * (dahl_unit(c.th, c.w_f, nl / fc) - c.sgn) / declared_torque_constant(c))


def _presliding_params(p, nl, c):
    return {"sigma0_Nm_rad": nl, "sigma0_Nm_deg": nl * math.pi / 180}


def _position_friction_columns(c, nl):
    return stack(c.sgn * np.abs(c.dydth) / declared_torque_constant(c))


def _position_friction_params(p, nl, c):
    return {"seat_friction_N": p[0]}


def _position_friction_valid(q):
    return q["seat_friction_N"] > 0


def _cogging_columns(c, nl):
    return stack(
        np.sin(nl * c.th) / declared_torque_constant(c),
        np.cos(nl * c.th) / declared_torque_constant(c),
    )


def _cogging_params(p, nl, c):
    return {
        "amplitude_Nm": float(math.hypot(p[0], p[1])),
        "periods_per_rev": int(round(nl)),
        "phase_rad": float(math.atan2(p[1], p[0])),
    }


RAD_S_PER_100RPM = 100 * 2 * math.pi / 60  # a speed of 100 rpm [rad/s]


# ----------------------------------------------------------------------------- rig terms
def _coulomb_rig(p, plant):
    plant.coulomb_Nm += float(p.get("coulomb_Nm", 0.0))


def _viscous_rig(p, plant):
    plant.viscous_Nm_s_rad += float(p.get("viscous_Nm_s_rad", 0.0))


def _presliding_rig(p, plant):
    # the library's form is Dahl's; the rig also simulates LuGre (bristle damping sigma1) and four
    # Maxwell-slip elements
    if "sigma0_Nm_rad" in p:
        plant.presliding_stiffness_Nm_rad = float(p["sigma0_Nm_rad"])
    plant.friction_form = str(p.get("form", "dahl"))
    if plant.friction_form not in FRICTION_FORMS:
        raise ValueError(f"form {plant.friction_form!r} is not one of {', '.join(FRICTION_FORMS)}")
    plant.bristle_damping_Nm_s_rad = float(p.get("sigma1_Nm_s_rad", 0.0))


def _position_friction_rig(p, plant):
    # joint friction Fj |y'(0)| (|y'| / |y'(0)|)^q: q = 1 is the library's form (the level at the
    # centre stays seat_friction_N |y'(0)| whatever the shape)
    fj = float(p.get("seat_friction_N", 0.0))
    q = float(p.get("shape_exponent", 1.0))

    def term(kin):
        scale = fj * abs(kin.derivs(0.0)[1]) ** (1.0 - q) if fj else 0.0
        return lambda th, w, yp: scale * abs(yp) ** q if scale else 0.0

    plant.friction_terms.append(term)


def _cogging_rig(p, plant):
    a = float(p.get("amplitude_Nm", 0.0))
    n = float(p.get("periods_per_rev", 1.0))
    ph = float(p.get("phase_rad", 0.0))
    plant.load_terms.append(lambda kin: lambda t, th, w: a * math.sin(n * th + ph))


# ----------------------------------------------------------------------------- stress draws
def _rig_coulomb(rig) -> float:
    """The declared Coulomb level of a rig (a seat's in N m, a linear axis's in N)."""
    return float(rig.get("coulomb_friction_Nm", rig.get("coulomb_friction_N", 0.0)))


def _cogging_draw(rng, lo_Nm, hi_Nm):
    return {
        "amplitude_Nm": log_uniform(rng, lo_Nm, hi_Nm),
        "periods_per_rev": int(rng.integers(4, 17)),
        "phase_rad": float(rng.uniform(0, 2 * math.pi)),
    }


def stribeck_answers(p):
    """A static level below the Coulomb level: the library's Stribeck term only falls with speed,
    so the right answer is the rest, with or without the library's terms for a friction that
    rises with speed (a viscous term, a Coulomb level changed from the declared one)."""
    if p["static_extra_Nm"] >= 0:
        return []
    s = {"stribeck"}
    return [(s, set()), (s, {"viscous"}), (s, {"coulomb"}), (s, {"viscous", "coulomb"})]


def _presliding_other_form(p, rng, plant):
    """Two thirds of the presliding as LuGre (bristle damping near critical for the drive's
    inertia, about 2e-4 kg m^2) or as four Maxwell-slip elements."""
    u = rng.random()
    if u < 1 / 3:
        p.update(form="lugre", sigma1_Nm_s_rad=2 * math.sqrt(p["sigma0_Nm_rad"] * 2e-4))
    elif u < 2 / 3:
        p["form"] = "maxwell"


def _position_friction_other_shape(p, rng, plant):
    """Half the joint frictions follow the ratio to another power (|y'|^q, q = 0.5, 2 or 3)."""
    if rng.random() < 0.5:
        p["shape_exponent"] = float(rng.choice([0.5, 2.0, 3.0]))


def _position_friction_answers(p):
    """A joint friction of another shape along the travel: the library's two position-dependent
    terms, position friction and the Coulomb level along the travel, alone or together."""
    if p.get("shape_exponent", 1.0) == 1.0:
        return []
    return [
        (set(), set()),
        (set(), {"travel_friction"}),
        ({"position_friction"}, {"travel_friction"}),
    ]


register_effect(
    Effect(
        "coulomb",
        "torque",
        "a step with the sign of the motor speed",
        _coulomb_columns,
        _coulomb_params,
        valid=_coulomb_valid,
        bounds=not_below_declared(declared_coulomb),
        units={"coulomb_Nm": "N m", "total_coulomb_Nm": "N m"},
        rig=_coulomb_rig,
        rig_params=("coulomb_Nm",),
        case=StandardCase(
            {"coulomb": {"coulomb_Nm": 0.115}},
            "slow_sine",
            {"frequency_Hz": 0.05, "duration_s": 20.0},
            (("total_coulomb_Nm", 0.19, 0.10),),
        ),
        calibrates={"coulomb_friction_Nm": "total_coulomb_Nm"},
        stress=StressDraw(
            seat=lambda rng: {"coulomb_Nm": log_uniform(rng, 0.04, 0.2)},
            axis=lambda rng: {"coulomb_Nm": log_uniform(rng, 5.0, 30.0)},
            rotor=lambda rng: {"coulomb_Nm": log_uniform(rng, 0.05, 0.3)},
            size=scaled("coulomb_Nm"),
            seat_experiments=("slow_sine", "speed_step"),
            axis_experiments=("slow_sine", "speed_step"),
            compare=lambda p, rig: {"total_coulomb_Nm": _rig_coulomb(rig) + p["coulomb_Nm"]},
        ),
    )
)

register_effect(
    Effect(
        "viscous",
        "torque",
        "proportional to the motor speed",
        _viscous_columns,
        _viscous_params,
        valid=_viscous_valid,
        bounds=not_below_declared(lambda c: c.log.declared.viscous_Nm_s_rad),
        units={
            "viscous_Nm_s_rad": "N m s/rad",
            "viscous_Nm_per_100rpm": "N m per 100 rpm",
            "total_viscous_Nm_s_rad": "N m s/rad",
        },
        rig=_viscous_rig,
        rig_params=("viscous_Nm_s_rad",),
        case=StandardCase(
            {"viscous": {"viscous_Nm_s_rad": 0.03 / RAD_S_PER_100RPM}},
            "slow_sine",
            {"frequency_Hz": 0.5, "duration_s": 10.0},
            (("viscous_Nm_per_100rpm", 0.03, 0.10),),
        ),
        stress=StressDraw(
            seat=lambda rng: {"viscous_Nm_s_rad": log_uniform(rng, 0.015, 0.06) / RAD_S_PER_100RPM},
            axis=lambda rng: {"viscous_Nm_s_rad": log_uniform(rng, 50.0, 250.0)},
            rotor=lambda rng: {"viscous_Nm_s_rad": log_uniform(rng, 3e-3, 1.2e-2)},
            size=scaled("viscous_Nm_s_rad"),
            seat_experiments=("slow_sine",),
            axis_experiments=("slow_sine",),
        ),
    )
)

register_effect(
    Effect(
        "stribeck",
        "torque",
        "a speed-sign step that decays as the speed rises",
        stribeck_columns,
        stribeck_params,
        nonlinear=stribeck_grid,
        shapes=STRIBECK_EXPONENTS,
        shape_default=2.0,
        resolved=stribeck_resolved,
        refine=True,
        valid=stribeck_valid,
        bounds=positive,
        units={"static_extra_Nm": "N m", "stribeck_speed_rad_s": "rad/s", "exponent": "1"},
        rig=stribeck_rig,
        rig_params=("static_extra_Nm", "stribeck_speed_rad_s", "exponent"),
        case=StandardCase(
            {"stribeck": {"static_extra_Nm": 0.1, "stribeck_speed_rad_s": 2.0}},
            "slow_sine",
            {"frequency_Hz": 0.1, "duration_s": 20.0},
            (
                ("static_extra_Nm", 0.1, 0.10),
                ("stribeck_speed_rad_s", 2.0, 0.10),
                ("exponent", 2.0, 0.10),
            ),
        ),
        stress=StressDraw(
            seat=lambda rng: stribeck_draw(rng, (0.06, 0.15), (1.0, 4.0)),
            axis=lambda rng: stribeck_draw(rng, (6.0, 20.0), (0.004, 0.02)),
            rotor=lambda rng: stribeck_draw(rng, (0.05, 0.2), (0.5, 3.0)),
            size=scaled("static_extra_Nm"),
            seat_experiments=("slow_sine",),
            axis_experiments=("slow_sine",),
            other_form=stribeck_below_coulomb,
            in_other_form=lambda p: p["static_extra_Nm"] < 0,
            compare=lambda p, rig: {"exponent": 2.0, **p},
            answers=stribeck_answers,
        ),
    )
)

register_effect(
    Effect(
        "presliding",
        "torque",
        "hysteresis against displacement just after each reversal",
        _presliding_columns,
        _presliding_params,
        nonlinear=tuple(np.geomspace(1.0, 3000.0, 16)),
        refine=True,
        fixed=True,
        experiments=("presliding",),
        units={"sigma0_Nm_rad": "N m/rad", "sigma0_Nm_deg": "N m/deg"},
        rig=_presliding_rig,
        rig_params=("sigma0_Nm_rad", "form", "sigma1_Nm_s_rad"),
        case=StandardCase(
            {"presliding": {"sigma0_Nm_rad": 0.5 * 180 / math.pi}},
            "presliding",
            {"frequency_Hz": 0.05, "amplitude_rad": math.radians(2.0), "duration_s": 40.0},
            (("sigma0_Nm_deg", 0.5, 0.10),),
        ),
        stress=StressDraw(
            seat=lambda rng: {"sigma0_Nm_rad": log_uniform(rng, 0.3, 0.8) * 180 / math.pi},
            seat_experiments=("presliding",),
            other_form=_presliding_other_form,
            in_other_form=lambda p: p.get("form", "dahl") != "dahl",
            compare=lambda p, rig: {"sigma0_Nm_deg": p["sigma0_Nm_rad"] * math.pi / 180},
        ),
    )
)

register_effect(
    Effect(
        "position_friction",
        "torque",
        "a speed-sign step whose size follows the transmission ratio",
        _position_friction_columns,
        _position_friction_params,
        valid=_position_friction_valid,
        bounds=positive,
        units={"seat_friction_N": "N"},
        rig=_position_friction_rig,
        rig_params=("seat_friction_N", "shape_exponent"),
        case=StandardCase(
            {"position_friction": {"seat_friction_N": 20.0}},
            "slow_sine",
            {"frequency_Hz": 0.05, "duration_s": 20.0},
            (("seat_friction_N", 20.0, 0.10),),
        ),
        # at a constant ratio a friction that follows the ratio is a Coulomb level: the log cannot
        # tell them apart, so the loop does not try
        applies_to=lambda m: not m.constant_ratio,
        stress=StressDraw(
            seat=lambda rng: {"seat_friction_N": log_uniform(rng, 12.0, 35.0)},
            size=scaled("seat_friction_N"),
            seat_experiments=("slow_sine",),
            other_form=_position_friction_other_shape,
            in_other_form=lambda p: p.get("shape_exponent", 1.0) != 1.0,
            answers=_position_friction_answers,
        ),
    )
)

register_effect(
    Effect(
        "cogging",
        "torque",
        "periodic in the motor angle",
        _cogging_columns,
        _cogging_params,
        nonlinear=tuple(float(n) for n in range(1, 73)),
        edge_ok=True,
        prescreen=_cogging_prescreen,
        same_both_ways=True,
        units={"amplitude_Nm": "N m", "periods_per_rev": "1/rev", "phase_rad": "rad"},
        rig=_cogging_rig,
        rig_params=("amplitude_Nm", "periods_per_rev", "phase_rad"),
        case=StandardCase(
            {"cogging": {"amplitude_Nm": 0.04, "periods_per_rev": 8, "phase_rad": 0.3}},
            "slow_sine",
            {"frequency_Hz": 0.1, "duration_s": 20.0},
            (("amplitude_Nm", 0.04, 0.10), ("periods_per_rev", 8, 0.0)),
        ),
        applies_to=lambda m: m.motor_angle_logged,  # a motor's angle (a seat rig, a rotor)
        stress=StressDraw(
            seat=lambda rng: _cogging_draw(rng, 0.025, 0.06),
            rotor=lambda rng: _cogging_draw(rng, 0.02, 0.08),
            size=scaled("amplitude_Nm"),
            seat_experiments=("slow_sine",),
            axis_experiments=("slow_sine",),
            compare=lambda p, rig: {
                "amplitude_Nm": p["amplitude_Nm"],
                "periods_per_rev": p["periods_per_rev"],
            },
        ),
    )
)
