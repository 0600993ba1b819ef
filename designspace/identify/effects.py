"""The effect library: every effect of the rig-log contract as a model term with a signature.

An effect contributes columns that are linear in its parameters (``columns(context, nl)``), with at
most one nonlinear parameter ``nl`` found by search on a grid (Stribeck speed, Dahl sigma0, cogging
order, delay, backlash force scale, lever length). ``params(coef, nl, context)`` turns the fitted
coefficients into the parameters under the contract's names. Effects are registered in
:data:`EFFECTS`; the selection (:mod:`.selection`) knows nothing of any single effect.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..models.drive import nut_travel_per_motor_angle_m
from ..models.mechanisms import get_mechanism
from .nominal import Context, seat_kinematics

if TYPE_CHECKING:  # pragma: no cover
    from .selection import Problem


@dataclass(frozen=True)
class Effect:
    """One model term: its columns, its parameters and how it may be searched and accepted."""

    name: str
    channel: str  # torque | position
    signature: str  # what the residual correlates with
    columns: Callable[[Context, float | None], np.ndarray]
    to_params: Callable[[np.ndarray, float | None, Context], dict]
    # grid of the nonlinear parameter
    nonlinear: Sequence[float] | Callable[[Context], Sequence[float]] | None = None
    refine: bool = (
        False  # refine the best grid value between its neighbours (bounded scalar search)
    )
    experiments: tuple[str, ...] | None = (
        None  # where the effect is identifiable (None: everywhere)
    )
    valid: Callable[[dict], bool] | None = None  # physical plausibility of the fitted parameters
    fixed: bool = (
        False  # the column enters with coefficient 1: the nonlinear parameter carries the size
    )
    edge_ok: bool = (
        False  # the nonlinear parameter is a nuisance (order, smoothing): grid edge accepted
    )
    prescreen: Callable | None = (
        None  # (problem, base X, base fixed, grid, rows) -> grid values to fit
    )
    # a nuisance term with no physics behind it: it may take its share of the fit (so that no
    # physical effect is invented to explain it) but is reported as unexplained residual, never
    # as an effect, and never saved in a model
    nuisance: bool = False
    # physical bounds on the coefficients of the columns, [(low, high)] with None for no bound,
    # from the declared model (the convex selection constrains its path with them)
    bounds: Callable[[Context], Sequence[tuple[float | None, float | None]]] | None = None
    # a dead time: the nonlinear parameter [s] delays the whole predicted torque (the identification
    # compares the logged reference moved back by it; a prediction is moved forward by it)
    delays_prediction: bool = False
    # a basis in another quantity that the library does not model (a Context -> columns): when
    # the effect adds nothing beyond it, the log cannot tell them apart and the effect is not
    # reported (``selection._confounded``)
    confounders: Callable[[Context], np.ndarray] | None = None

    def grid(self, c: Context) -> Sequence[float]:
        return tuple(self.nonlinear(c)) if callable(self.nonlinear) else tuple(self.nonlinear or ())


EFFECTS: dict[str, Effect] = {}


def register_effect(effect: Effect) -> Effect:
    EFFECTS[effect.name] = effect
    return effect


# ----------------------------------------------------------------------------- helpers
def _K(c: Context) -> float:
    return c.log.declared.torque_constant


def _col(*cols):
    return np.column_stack(cols)


def _k(c: Context) -> float:
    return nut_travel_per_motor_angle_m(c.log.declared.screw_lead_m)


def _declared_coulomb(c: Context) -> float:
    return c.log.declared.coulomb_friction_Nm


def shift_samples(x, n):
    """``x(t + n dt)`` by linear interpolation (edge values held)."""
    idx = np.arange(len(x), dtype=float) + n
    return np.interp(idx, np.arange(len(x)), x)


def _z_with_lever(c: Context, L: float):
    d = c.log.declared
    z0 = np.zeros(1)
    y, *_ = seat_kinematics(d.mechanism, L, d.central_height_m, d.screw_lead_m, c.th, c.w, c.a)
    y0 = seat_kinematics(d.mechanism, L, d.central_height_m, d.screw_lead_m, z0, z0, z0)[0][0]
    return y - y0


def dahl_unit(th, w, sigma_over_fc):
    """Dahl friction of unit Coulomb level against the motor angle.

    ``dF/dth = s (1 - F sgn(dth))``, in closed form per stroke between reversals [1].
    """
    direction = np.sign(w)
    direction[direction == 0] = 1
    out = np.empty_like(th)
    F = float(direction[0])
    start = 0
    change = np.flatnonzero(np.diff(direction) != 0) + 1
    for stop in list(change) + [len(th)]:
        s = direction[start]
        seg = slice(start, stop)
        dist = np.abs(th[seg] - th[start])
        out[seg] = s - (s - F) * np.exp(-sigma_over_fc * dist)
        F = out[stop - 1]
        start = stop
    return out


def _lever_grid(c: Context):
    L = c.log.declared.lever_length_m
    if not get_mechanism(c.log.declared.mechanism).lever_length_sets_kinematics:
        return ()
    yc = c.log.declared.central_height_m
    return tuple(L * f for f in np.linspace(0.9, 1.1, 41) if L * f > yc + 0.05)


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


# ----------------------------------------------------------------------------- physical bounds
# on the columns' coefficients (the convex selection constrains its path with them): a friction
# level or a mass never below zero in total; a Stribeck excess and a joint friction are positive;
# the torque constant's correction keeps K_m positive
def _declared_inertia(c: Context) -> float:
    d = c.log.declared
    return d.seat_mass_kg if get_mechanism(d.mechanism).axis_log else d.drive_inertia_kg_m2


def _not_below_declared(declared):
    """One column whose coefficient may not take the declared total below zero."""
    return lambda c: [(-declared(c), None)]


def _positive(c):
    return [(0.0, None)]


# ----------------------------------------------------------------------------- torque channel
def _coulomb_columns(c, nl):
    return _col(c.sgn / _K(c))


def _coulomb_params(p, nl, c):
    return {"coulomb_Nm": p[0], "total_coulomb_Nm": _declared_coulomb(c) + p[0]}


def _viscous_columns(c, nl):
    return _col(c.w / _K(c))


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


def _stribeck_columns(c, nl):
    return _col(c.sgn * np.exp(-((c.w_f / nl) ** 2)) / _K(c))


def _stribeck_params(p, nl, c):
    return {"static_extra_Nm": p[0], "stribeck_speed_rad_s": nl}


_K_RIG = nut_travel_per_motor_angle_m(0.010)  # the rig's 10 mm lead, where the grid was set


def _stribeck_grid(c: Context):
    """Stribeck speeds from 0.3 to 30 rad/s on the rig's 10 mm lead, i.e. 0.5 to 48 mm/s at the
    nut; the same nut speeds on another lead or on a linear axis (1 m per rad: 0.5 to 48 mm/s)."""
    return tuple(np.geomspace(0.3, 30, 13) * (_K_RIG / _k(c)))


def _stribeck_valid(q):
    return q["static_extra_Nm"] > 0


def _presliding_columns(c, nl):
    fc = max(_declared_coulomb(c), 1e-6)
    return _col(fc * (dahl_unit(c.th, c.w_f, nl / fc) - c.sgn) / _K(c))


def _presliding_params(p, nl, c):
    return {"sigma0_Nm_rad": nl, "sigma0_Nm_deg": nl * math.pi / 180}


def _position_friction_columns(c, nl):
    return _col(c.sgn * np.abs(c.dydth) / _K(c))


def _position_friction_params(p, nl, c):
    return {"seat_friction_N": p[0]}


def _position_friction_valid(q):
    return q["seat_friction_N"] > 0


def _cogging_columns(c, nl):
    return _col(np.sin(nl * c.th) / _K(c), np.cos(nl * c.th) / _K(c))


def _cogging_params(p, nl, c):
    return {
        "amplitude_Nm": float(math.hypot(p[0], p[1])),
        "periods_per_rev": int(round(nl)),
        "phase_rad": float(math.atan2(p[1], p[0])),
    }


def _torque_constant_columns(c, nl):
    return _col(c.tau_pred_raw)


def _torque_constant_params(p, nl, c):
    return {"K_m": c.log.declared.torque_constant / (1 + p[0]) if p[0] > -1 else math.inf}


def _torque_constant_valid(q):
    return 0 < q["K_m"] < math.inf


def _inertia_columns(c, nl):
    return _col(c.a / _K(c))


def _inertia_params(p, nl, c):
    d = c.log.declared
    if get_mechanism(d.mechanism).axis_log:
        # a bare axis: the "motor" is the axis itself, the extra inertia is moving mass [kg]
        return {"inertia_extra_kg_m2": p[0], "moving_mass_kg": d.seat_mass_kg + p[0]}
    return {"inertia_extra_kg_m2": p[0], "drive_inertia_kg_m2": d.drive_inertia_kg_m2 + p[0]}


def _inertia_valid(q):
    return q.get("drive_inertia_kg_m2", q.get("moving_mass_kg", 0.0)) > 0


def _payload_columns(c, nl):
    return _col((c.ydd + c.log.declared.gravity_m_s2) * c.dydth / _K(c))


def _payload_params(p, nl, c):
    return {"seat_payload_kg": p[0], "seat_mass_kg": c.log.declared.seat_mass_kg + p[0]}


def _payload_valid(q):
    return q["seat_mass_kg"] > 0


def _spring_columns(c, nl):
    return _col(c.z_meas * c.dydth / _K(c), -c.dydth / _K(c))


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
    # ``validation.predict`` moves the whole prediction forward by d instead
    ref = c.tau_meas_raw if c.tau_meas_raw is not None else c.tau_meas
    return _col(ref - shift_samples(ref, -nl / c.dt))


def _delay_params(p, nl, c):
    return {"delay_s": nl}


def _offset_columns(c, nl):
    return _col(np.ones_like(c.t) / _K(c))


def _offset_params(p, nl, c):
    return {"offset_Nm": p[0]}


def _viscous_asymmetry_columns(c, nl):
    return _col(np.abs(c.w) / _K(c))


def _viscous_asymmetry_params(p, nl, c):
    # viscous friction b+ w (w > 0) and b- w (w < 0) is b w + a |w| with a = (b+ - b-) / 2
    return {"viscous_asymmetry_Nm_s_rad": p[0]}


def _travel_friction_columns(c, nl):
    # the Coulomb level as a quadratic in the motor angle (the axis position on a linear axis),
    # about the angle zero of the log; the constant part is the coulomb effect's
    return _col(c.sgn * c.th / _K(c), c.sgn * c.th**2 / _K(c))


def hat_basis(v, n=8):
    """Piecewise-linear hat functions over the range of ``v`` (any smooth shape of dependence on
    it; they sum to one)."""
    knots = np.linspace(float(np.min(v)), float(np.max(v)), n)
    step = knots[1] - knots[0] if n > 1 and knots[1] > knots[0] else 1.0
    return np.column_stack([np.clip(1 - np.abs(v - k) / step, 0, None) for k in knots])


def _speed_shaped_friction(c):
    # a Coulomb level that depends on the speed in any smooth way (sign times hats in |speed|)
    return c.sgn[:, None] * hat_basis(np.abs(c.w_f)) / _K(c)


def _travel_friction_params(p, nl, c):
    th = np.asarray(c.th, float)
    grid = np.linspace(th.min(), th.max(), 201)
    level = p[0] * grid + p[1] * grid**2
    return {
        "slope_Nm_per_rad": p[0],
        "curvature_Nm_per_rad2": p[1],
        "variation_over_travel_Nm": float(level.max() - level.min()),
    }


def _time_drift_columns(c, nl):
    from numpy.polynomial import legendre

    t = np.asarray(c.t, float)
    u = 2 * (t - t[0]) / (t[-1] - t[0]) - 1 if t[-1] > t[0] else 0 * t
    return _col(*(legendre.legval(u, np.eye(k + 1)[k]) for k in (0, 1, 2)))


def _time_drift_params(p, nl, c):
    t = np.asarray(c.t, float)
    u = np.linspace(-1, 1, 201)
    trend = p[0] + p[1] * u + p[2] * 0.5 * (3 * u**2 - 1)
    return {"change_over_log_Nm": float(trend[-1] - trend[0]), "duration_s": float(t[-1] - t[0])}


# ----------------------------------------------------------------------------- position channel
def _lever_length_columns(c, nl):
    return _col(_z_with_lever(c, nl) - c.z_pred_raw)


def _lever_length_params(p, nl, c):
    return {"lever_length_m": nl}


def _compliance_columns(c, nl):
    return _col(-c.dydth / _k(c) * c.nut_force)


def _compliance_params(p, nl, c):
    k = 1 / p[0] if p[0] > 0 else math.inf
    return {"stiffness_N_m": k, "stiffness_kN_mm": k / 1e6 if p[0] > 0 else math.inf}


def _compliance_valid(q):
    return math.isfinite(q["stiffness_N_m"]) and q["stiffness_N_m"] > 0


def _backlash_columns(c, nl):
    return _col(-c.dydth / _k(c) * 0.5 * np.tanh(c.nut_force / nl))


def _backlash_params(p, nl, c):
    return {"backlash_m": p[0], "force_scale_N": nl}


def _backlash_valid(q):
    return q["backlash_m"] > 0


register_effect(
    Effect(
        "coulomb",
        "torque",
        "a step with the sign of the motor speed",
        _coulomb_columns,
        _coulomb_params,
        valid=_coulomb_valid,
        bounds=_not_below_declared(_declared_coulomb),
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
        bounds=_not_below_declared(lambda c: c.log.declared.viscous_Nm_s_rad),
    )
)
register_effect(
    Effect(
        "stribeck",
        "torque",
        "a speed-sign step that decays as the speed rises",
        _stribeck_columns,
        _stribeck_params,
        nonlinear=_stribeck_grid,
        refine=True,
        valid=_stribeck_valid,
        bounds=_positive,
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
        bounds=_positive,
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
    )
)
register_effect(
    Effect(
        "torque_constant",
        "torque",
        "proportional to the whole predicted torque",
        _torque_constant_columns,
        _torque_constant_params,
        valid=_torque_constant_valid,
        bounds=lambda c: [(-0.99, None)],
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
        bounds=_not_below_declared(_declared_inertia),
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
        bounds=_not_below_declared(lambda c: c.log.declared.seat_mass_kg),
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
    )
)
register_effect(
    Effect(
        "delay",
        "torque",
        "the rate of change of the torque (a lag)",
        _delay_columns,
        _delay_params,
        nonlinear=tuple(np.arange(0.25e-3, 6.01e-3, 0.25e-3)),
        refine=True,
        fixed=True,
        delays_prediction=True,
    )
)
register_effect(
    Effect(
        "offset",
        "torque",
        "a constant bias of the torque or force",
        _offset_columns,
        _offset_params,
    )
)
register_effect(
    Effect(
        "viscous_asymmetry",
        "torque",
        "a term in the speed's magnitude: viscous friction that differs with the direction",
        _viscous_asymmetry_columns,
        _viscous_asymmetry_params,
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
    )
)
register_effect(
    Effect(
        "time_drift",
        "torque",
        "a slow trend in time over the log",
        _time_drift_columns,
        _time_drift_params,
        nuisance=True,
    )
)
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
    )
)
