"""Measured-data loop: nominal prediction, residuals, effect library, diagnosis by cross-validation.

The nominal model predicts the torque reference by inverse dynamics of the declared mechanism (exact
kinematics, Eq. 21-23, with its velocity terms; position-dependent reflected inertia; gravity; declared
springs and friction; torque constant) and the seat position from the motor angle. Each effect of the log
contract is a model term with a *signature*: columns that are linear in its parameters (with nonlinear
parameters found by search). Effects are added greedily by how much of the residual they explain on
time blocks they were not fitted on; an effect that does not lower the held-out error is refused.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Sequence

import numpy as np
from scipy import optimize, signal

from . import mechanisms
from .riglog import RigLog

SG_WINDOW = 41          # Savitzky-Golay window [samples]: 20 ms at 2 kHz
SG_ORDER = 3
N_BLOCKS = 10           # time blocks; even blocks train, odd blocks test, and the reverse
MIN_GAIN = 0.05         # an effect must remove at least 5 % of the held-out squared error
PICKUP_RATIO = 40.0     # a spectral line this far above its neighbourhood counts as structure
RESOLUTION_M = 2e-6     # linear encoder resolution (paper §5.2)
ENCODER_COUNTS = 131072  # rotary encoder counts per revolution in identification mode (paper §5.2)


# ----------------------------------------------------------------------------- preprocessing and prediction
def _sg(x, dt, deriv=0, window=SG_WINDOW):
    w = min(window, (len(x) // 2) * 2 - 1)
    return signal.savgol_filter(x, w, SG_ORDER, deriv=deriv, delta=dt, mode="interp")


def seat_kinematics(mech: str, L: float, yc: float, lead: float, th, w, a):
    """Seat height, speed, acceleration and dy/dth from the motor motion (positive angle raises the seat)."""
    k = lead / (2 * math.pi)
    if mech == "scott_russell":
        x_c = math.sqrt(L**2 - yc**2)
        xh = L - x_c + k * th           # carrier travel from the horizontal-lever position
        y, yd, ydd = mechanisms.scott_russell_seat_motion(xh, k * w, k * a, L)
        dydth = k * (L - xh) / y
    else:
        y, yd, ydd = yc + k * th, k * w, k * a
        dydth = np.full_like(np.asarray(th, float), k)
    return y, yd, ydd, dydth


@dataclass
class Context:
    """Everything the effect signatures need, for one log.

    Model terms are built from central-difference kinematics; every prediction, every effect column
    and the measured signals then pass one identical smoothing filter (:func:`smooth`), so linear terms
    match exactly whatever the filter is.
    """

    log: RigLog
    t: np.ndarray
    th: np.ndarray
    w: np.ndarray
    a: np.ndarray
    w_f: np.ndarray           # smoothed speed: standstill detection and reversal directions
    y: np.ndarray
    ydd: np.ndarray
    dydth: np.ndarray
    z_meas: np.ndarray        # smoothed
    z_pred: np.ndarray        # smoothed
    z_pred_raw: np.ndarray
    tau_meas: np.ndarray      # smoothed, aligned with the zero-order hold
    tau_pred: np.ndarray      # smoothed reference torque the nominal model predicts
    tau_pred_raw: np.ndarray
    nut_force: np.ndarray     # nut force from the measured torque [N] (raw)
    sgn: np.ndarray
    channels: tuple[str, ...]
    dt: float
    lever_length_m: float

    @property
    def r_tau(self):
        return self.tau_meas - self.tau_pred

    @property
    def r_z(self):
        return self.z_meas - self.z_pred

    def smooth(self, x):
        return _sg(x, self.dt)


def nominal_context(log: RigLog, lever_length_m: float | None = None) -> Context:
    d = log.declared
    dt = log.dt_s
    t = log.data["time_s"]
    th_raw = log.data["motor_angle_rad"]
    # central differences: an unfiltered speed and acceleration (the common smoothing comes after the model)
    th = th_raw
    w = np.gradient(th_raw, dt)
    a = np.concatenate([[0.0], (th_raw[2:] - 2 * th_raw[1:-1] + th_raw[:-2]) / dt**2, [0.0]])
    a[0], a[-1] = a[1], a[-2]
    w_f = _sg(w, dt)
    L = d.lever_length_m if lever_length_m is None else lever_length_m
    y, _, ydd, dydth = seat_kinematics(d.mechanism, L, d.central_height_m, d.screw_lead_m, th, w, a)
    zero = np.zeros(1)
    y0 = seat_kinematics(d.mechanism, L, d.central_height_m, d.screw_lead_m, zero, zero, zero)[0][0]
    k = d.screw_lead_m / (2 * math.pi)
    z = y - y0
    # the logged reference acts over the following sample (zero-order hold): align it with centred derivatives
    tq = log.data["torque_ref_Nm"]
    tq_aligned = np.concatenate([[tq[0]], 0.5 * (tq[1:] + tq[:-1])])
    sgn = np.tanh(w_f / (0.2 * stick_speed_rad_s(dt)))   # a sign, saturated wherever the torque channel is used
    spring_up = d.spring_preload_N - d.spring_stiffness_N_m * z
    f_seat = d.seat_mass_kg * (ydd + d.gravity_m_s2) - spring_up
    tau_need = (d.drive_inertia_kg_m2 + d.carrier_mass_kg * k**2) * a + f_seat * dydth + d.coulomb_friction_Nm * sgn
    tau_pred_raw = tau_need / d.torque_constant
    locked = log.experiment == "locked"
    nut_force = (d.torque_constant * tq_aligned - d.drive_inertia_kg_m2 * a - d.coulomb_friction_Nm * sgn) / k - d.carrier_mass_kg * k * a
    return Context(log, t, th, w, a, w_f, y, ydd, dydth, _sg(log.data["seat_position_m"], dt), _sg(z, dt), z,
                   _sg(tq_aligned, dt), _sg(tau_pred_raw, dt), tau_pred_raw, nut_force, sgn,
                   ("position",) if locked else ("torque", "position"), dt, L)


# ----------------------------------------------------------------------------- effect library
def _dahl_unit(th, w, sigma_over_fc):
    """Dahl friction of unit Coulomb level against the motor angle: dF/dth = s (1 - F sgn(dth)), closed form per stroke."""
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


@dataclass(frozen=True)
class Effect:
    name: str
    channel: str                          # torque | position
    signature: str                        # what the residual correlates with
    columns: Callable[[Context, float | None], np.ndarray]
    to_params: Callable[[np.ndarray, float | None, Context], dict]
    nonlinear: Sequence[float] | Callable[[Context], Sequence[float]] | None = None  # grid of the nonlinear parameter
    refine: bool = False      # refine the best grid value between its neighbours (bounded scalar search)
    experiments: tuple[str, ...] | None = None    # where the effect is identifiable (None: everywhere)
    valid: Callable[[dict], bool] | None = None   # physical plausibility of the fitted parameters
    fixed: bool = False       # the column enters with coefficient 1: the nonlinear parameter carries the size
    edge_ok: bool = False     # the nonlinear parameter is a nuisance (order, smoothing): its grid edge is acceptable
    prescreen: Callable | None = None   # (problem, residual rows, grid) -> the few grid values worth a full fit

    def grid(self, c: Context) -> Sequence[float]:
        return tuple(self.nonlinear(c)) if callable(self.nonlinear) else tuple(self.nonlinear or ())


def _K(c: Context) -> float:
    return c.log.declared.torque_constant


def _col(*cols):
    return np.column_stack(cols)


def _k(c):
    return c.log.declared.screw_lead_m / (2 * math.pi)


def _declared_coulomb(c):
    return c.log.declared.coulomb_friction_Nm


def _lever_grid(c: Context):
    L = c.log.declared.lever_length_m
    if c.log.declared.mechanism != "scott_russell":
        return ()
    return tuple(L * f for f in np.linspace(0.9, 1.1, 41) if L * f > c.log.declared.central_height_m + 0.05)


def _cogging_prescreen(prob: _Problem, base_X, base_fixed, grid, rows, keep: int = 3):
    """Periods per revolution whose raw sin/cos columns carry the most residual power (one pass each)."""
    y = prob.y - base_fixed
    coef = prob._solve(base_X, y, rows)
    r = (y - (base_X @ coef if coef.size else 0.0))[rows]
    th = np.concatenate([c.th for c in prob.ctxs])[rows]
    base = np.exp(-1j * th)
    z = np.ones_like(base)
    power, n_prev = [], 0
    for n in grid:                        # e^{-i n th} by repeated multiplication (grid ascending integers)
        for _ in range(int(n) - n_prev):
            z *= base
        n_prev = int(n)
        power.append(abs(np.mean(r * z)))
    best = np.argsort(power)[::-1][:keep]
    return tuple(grid[i] for i in sorted(best))


EFFECTS: dict[str, Effect] = {}


def _register(e: Effect):
    EFFECTS[e.name] = e


_register(Effect("coulomb", "torque", "a step with the sign of the motor speed",
                 lambda c, nl: _col(c.sgn / _K(c)),
                 lambda p, nl, c: {"coulomb_Nm": p[0], "total_coulomb_Nm": _declared_coulomb(c) + p[0]}))
_register(Effect("viscous", "torque", "proportional to the motor speed",
                 lambda c, nl: _col(c.w / _K(c)),
                 lambda p, nl, c: {"viscous_Nm_s_rad": p[0], "viscous_Nm_per_100rpm": p[0] * 100 * 2 * math.pi / 60}))
_register(Effect("stribeck", "torque", "a speed-sign step that decays as the speed rises",
                 lambda c, nl: _col(c.sgn * np.exp(-(c.w_f / nl) ** 2) / _K(c)),
                 lambda p, nl, c: {"static_extra_Nm": p[0], "stribeck_speed_rad_s": nl},
                 nonlinear=tuple(np.geomspace(0.3, 30, 13)), refine=True,
                 valid=lambda q: q["static_extra_Nm"] > 0))
_register(Effect("presliding", "torque", "hysteresis against displacement just after each reversal",
                 lambda c, nl: _col(max(_declared_coulomb(c), 1e-6) * (_dahl_unit(c.th, c.w_f, nl / max(_declared_coulomb(c), 1e-6)) - c.sgn) / _K(c)),
                 lambda p, nl, c: {"sigma0_Nm_rad": nl, "sigma0_Nm_deg": nl * math.pi / 180},
                 nonlinear=tuple(np.geomspace(1.0, 3000.0, 16)), refine=True, fixed=True,
                 experiments=("presliding",)))
_register(Effect("position_friction", "torque", "a speed-sign step whose size follows the transmission ratio",
                 lambda c, nl: _col(c.sgn * np.abs(c.dydth) / _K(c)),
                 lambda p, nl, c: {"seat_friction_N": p[0]}, valid=lambda q: q["seat_friction_N"] > 0))
_register(Effect("cogging", "torque", "periodic in the motor angle",
                 lambda c, nl: _col(np.sin(nl * c.th) / _K(c), np.cos(nl * c.th) / _K(c)),
                 lambda p, nl, c: {"amplitude_Nm": float(math.hypot(p[0], p[1])), "periods_per_rev": int(round(nl)),
                                   "phase_rad": float(math.atan2(p[1], p[0]))},
                 nonlinear=tuple(float(n) for n in range(1, 73)), edge_ok=True,
                 prescreen=_cogging_prescreen))
_register(Effect("torque_constant", "torque", "proportional to the whole predicted torque",
                 lambda c, nl: _col(c.tau_pred_raw),
                 lambda p, nl, c: {"K_m": c.log.declared.torque_constant / (1 + p[0]) if p[0] > -1 else math.inf},
                 valid=lambda q: 0 < q["K_m"] < math.inf))
_register(Effect("inertia", "torque", "proportional to the motor acceleration",
                 lambda c, nl: _col(c.a / _K(c)),
                 lambda p, nl, c: {"inertia_extra_kg_m2": p[0], "drive_inertia_kg_m2": c.log.declared.drive_inertia_kg_m2 + p[0]},
                 valid=lambda q: q["drive_inertia_kg_m2"] > 0))
_register(Effect("payload", "torque", "seat acceleration plus gravity, referred through the ratio",
                 lambda c, nl: _col((c.ydd + c.log.declared.gravity_m_s2) * c.dydth / _K(c)),
                 lambda p, nl, c: {"seat_payload_kg": p[0], "seat_mass_kg": c.log.declared.seat_mass_kg + p[0]},
                 valid=lambda q: q["seat_mass_kg"] > 0))
_register(Effect("spring", "torque", "a force that grows with the seat position, referred through the ratio",
                 lambda c, nl: _col(c.z_meas * c.dydth / _K(c), -c.dydth / _K(c)),
                 lambda p, nl, c: {"stiffness_N_m": p[0], "preload_N": p[1]}))
_register(Effect("delay", "torque", "the rate of change of the torque (a lag)",
                 lambda c, nl: _col(_shift(c.tau_pred_raw, nl / c.dt) - c.tau_pred_raw),
                 lambda p, nl, c: {"delay_s": nl},
                 nonlinear=tuple(np.arange(0.25e-3, 6.01e-3, 0.25e-3)), refine=True, fixed=True))
_register(Effect("lever_length", "position", "seat-position error that grows with the stroke",
                 lambda c, nl: _col(_z_with_lever(c, nl) - c.z_pred_raw),
                 lambda p, nl, c: {"lever_length_m": nl},
                 nonlinear=_lever_grid, refine=True, fixed=True))
_register(Effect("compliance", "position", "seat-position lag proportional to the nut force",
                 lambda c, nl: _col(-c.dydth / _k(c) * c.nut_force),
                 lambda p, nl, c: {"stiffness_N_m": 1 / p[0] if p[0] > 0 else math.inf,
                                   "stiffness_kN_mm": (1 / p[0]) / 1e6 if p[0] > 0 else math.inf},
                 valid=lambda q: math.isfinite(q["stiffness_N_m"]) and q["stiffness_N_m"] > 0))
_register(Effect("backlash", "position", "a seat-position jump where the nut force changes sign",
                 lambda c, nl: _col(-c.dydth / _k(c) * 0.5 * np.tanh(c.nut_force / nl)),
                 lambda p, nl, c: {"backlash_m": p[0], "force_scale_N": nl},
                 nonlinear=(0.5, 2.0, 5.0, 20.0, 50.0, 150.0, 500.0), valid=lambda q: q["backlash_m"] > 0,
                 edge_ok=True))


def _shift(x, n):
    """``x(t + n dt)`` by linear interpolation (edge values held)."""
    idx = np.arange(len(x), dtype=float) + n
    return np.interp(idx, np.arange(len(x)), x)


def _z_with_lever(c: Context, L: float):
    d = c.log.declared
    z0 = np.zeros(1)
    y, *_ = seat_kinematics(d.mechanism, L, d.central_height_m, d.screw_lead_m, c.th, c.w, c.a)
    y0 = seat_kinematics(d.mechanism, L, d.central_height_m, d.screw_lead_m, z0, z0, z0)[0][0]
    return y - y0


# ----------------------------------------------------------------------------- diagnosis
@dataclass
class Fitted:
    effect: str
    nl: float | None
    coef: np.ndarray
    params: dict
    uncertainty: dict
    evidence: str
    error_drop: float
    score: float


@dataclass
class Diagnosis:
    contexts: list[Context]
    effects_added: list[Fitted] = field(default_factory=list)
    candidates: list[dict] = field(default_factory=list)
    before: dict = field(default_factory=dict)
    after: dict = field(default_factory=dict)
    unexplained: bool = False
    residual_note: str = ""
    residuals_after: dict = field(default_factory=dict)


def _blocks(n: int):
    edges = np.linspace(0, n, N_BLOCKS + 1).astype(int)
    fold = np.zeros(n, dtype=bool)
    for b in range(N_BLOCKS):
        if b % 2 == 0:
            fold[edges[b]:edges[b + 1]] = True
    return fold


def stick_speed_rad_s(dt: float) -> float:
    """Below about one encoder count per filter window the motor is standing still [rad/s]."""
    return 1.2 * (2 * math.pi / ENCODER_COUNTS) / (SG_WINDOW * dt)


def _valid(c: Context, channel: str = "position"):
    """Drop the filter edges and the first second (ramp-in and start-up transients); on the torque channel
    also drop standstill, where friction is indeterminate (stiction) and no inverse-dynamics model applies."""
    m = np.ones(len(c.t), dtype=bool)
    m[: max(SG_WINDOW, int(1.0 / c.dt))] = False
    m[-SG_WINDOW:] = False
    if channel == "torque":
        if c.log.experiment == "presliding":
            slow = stick_speed_rad_s(c.dt)            # keep the presliding zone: that is what the test is for
        else:
            # around reversals the friction flips below the encoder's resolution (stick-slip): leave it out
            slow = max(3 * stick_speed_rad_s(c.dt), 0.02 * float(np.max(np.abs(c.w_f))))
        moving = np.abs(c.w_f) > slow
        # widen the standstill intervals by half a filter window: the filtered signals smear them
        moving = np.convolve(~moving, np.ones(SG_WINDOW), mode="same") == 0
        m &= moving
    return m


def _stack(ctxs, channel, fn):
    parts = [fn(c) for c in ctxs if channel in c.channels]
    return np.concatenate(parts) if parts else np.zeros((0,))


def noise_floor(c: Context, channel: str) -> float:
    """Residual RMS that sensor resolution alone leaves after the filters: encoder quantisation through the
    acceleration filter times the reflected inertia (torque), or linear-encoder quantisation (position)."""
    if channel == "position":
        return RESOLUTION_M / math.sqrt(12) * float(np.linalg.norm(signal.savgol_coeffs(SG_WINDOW, SG_ORDER)))
    d = c.log.declared
    k = d.screw_lead_m / (2 * math.pi)
    j_eff = d.drive_inertia_kg_m2 + d.carrier_mass_kg * k**2 + d.seat_mass_kg * float(np.median(c.dydth**2))
    h2 = np.convolve(np.array([1.0, -2.0, 1.0]) / c.dt**2, signal.savgol_coeffs(SG_WINDOW, SG_ORDER))
    q = 2 * math.pi / ENCODER_COUNTS
    return j_eff * q / math.sqrt(12) * float(np.linalg.norm(h2)) / d.torque_constant


class _Problem:
    """One channel over all logs: the residual target, masks, and smoothed effect columns."""

    def __init__(self, ctxs: list[Context], channel: str):
        self.ctxs = [c for c in ctxs if channel in c.channels]
        self.channel = channel
        masks = [_valid(c, channel) for c in self.ctxs]
        self.mask = np.concatenate(masks) if masks else np.zeros(0, bool)
        self.train = np.concatenate([_blocks(len(c.t)) for c in self.ctxs]) if self.ctxs else np.zeros(0, bool)
        target = [(c.r_tau if channel == "torque" else c.r_z) for c in self.ctxs]
        self.y = np.concatenate(target) if target else np.zeros(0)
        self.floor = max((noise_floor(c, channel) for c in self.ctxs), default=0.0)
        self.n_eval = max(1, int(self.mask.sum()))
        self._cache: dict = {}

    def columns(self, effect: Effect, nl):
        """Effect columns, each passed through the same smoothing as the measured signals (cached)."""
        key = (effect.name, None if nl is None else float(nl))
        if key not in self._cache:
            parts = []
            for c in self.ctxs:
                X = np.asarray(effect.columns(c, nl), dtype=float)
                parts.append(np.column_stack([c.smooth(X[:, j]) for j in range(X.shape[1])]))
            if len(self._cache) > 400:
                self._cache.clear()
            self._cache[key] = np.concatenate(parts, axis=0)
        return self._cache[key]

    def bandwidth_share(self, effect: Effect, nl, smoothed) -> float:
        """RMS of the smoothed columns over the RMS of the raw ones (1: inside the filter's passband)."""
        raw = np.concatenate([np.asarray(effect.columns(c, nl), dtype=float) for c in self.ctxs], axis=0)
        m = self.mask
        num = float(np.sqrt(np.mean(smoothed[m] ** 2)))
        den = float(np.sqrt(np.mean(raw[m] ** 2)))
        return num / den if den > 0 else 1.0

    def _solve(self, X, y, rows):
        """Least squares through the normal equations (few columns, many rows), lstsq if ill-conditioned."""
        if X is None or X.shape[1] == 0:
            return np.zeros(0)
        Xr = X[rows]
        A = Xr.T @ Xr
        b = Xr.T @ y[rows]
        try:
            if np.linalg.cond(A) < 1e10:
                return np.linalg.solve(A, b)
        except np.linalg.LinAlgError:
            pass
        coef, *_ = np.linalg.lstsq(Xr, y[rows], rcond=None)
        return coef

    def cv_sse(self, X, fixed):
        """Held-out squared error: fit on even blocks and test on odd, then the reverse."""
        y = self.y - fixed
        sse = 0.0
        for train in (self.train, ~self.train):
            tr, te = train & self.mask, ~train & self.mask
            coef = self._solve(X, y, tr)
            pred = X[te] @ coef if coef.size else 0.0
            sse += float(np.sum((y[te] - pred) ** 2))
        return sse

    def fit(self, X, fixed):
        return self._solve(X, self.y - fixed, self.mask)


def _with(X, extra):
    return extra if X is None else np.column_stack([X, extra])


def _best_nl(prob: _Problem, effect: Effect, base_X, base_fixed):
    """Choose the nonlinear parameter on the training blocks only (then refine), so the CV stays honest."""
    grid = effect.grid(prob.ctxs[0])
    if not grid:
        return None
    tr = prob.train & prob.mask
    if effect.prescreen is not None:
        grid = effect.prescreen(prob, base_X, base_fixed, grid, tr)

    def train_sse(v):
        col = prob.columns(effect, v)
        X, fixed = (base_X, base_fixed + col[:, 0]) if effect.fixed else (_with(base_X, col), base_fixed)
        y = prob.y - fixed
        coef = prob._solve(X, y, tr)
        r = y[tr] - (X[tr] @ coef if coef.size else 0.0)
        return float(np.sum(r**2))

    scores = [train_sse(v) for v in grid]
    i = int(np.argmin(scores))
    if not effect.edge_ok and len(grid) > 2 and i in (0, len(grid) - 1):
        return None                       # optimum on the edge of the search range: not identified, refuse
    best = grid[i]
    if effect.refine:
        lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)]
        if lo < hi:
            res = optimize.minimize_scalar(train_sse, bounds=(lo, hi), method="bounded",
                                           options={"xatol": 1e-7 * abs(best) + 1e-12})
            if res.fun <= scores[i]:
                best = float(res.x)
    return best


def _leave_one_block_out(prob: _Problem):
    """The evaluation mask with one of the ten time blocks (of every log) left out, block by block."""
    starts = np.cumsum([0] + [len(c.t) for c in prob.ctxs])
    for b in range(N_BLOCKS):
        keep = prob.mask.copy()
        for j in range(len(prob.ctxs)):
            edges = np.linspace(starts[j], starts[j + 1], N_BLOCKS + 1).astype(int)
            keep[edges[b]:edges[b + 1]] = False
        yield keep


def _jack_spread(vals) -> float:
    vals = np.asarray(vals, float)
    return float(math.sqrt((len(vals) - 1) / len(vals) * np.sum((vals - vals.mean()) ** 2)))


def _jackknife(prob: _Problem, fit_fn):
    """Parameter spread over the ten time blocks (leave one block out): honest for correlated residuals."""
    est = [fit_fn(keep) for keep in _leave_one_block_out(prob)]
    out = {}
    for k in est[0]:
        vals = [e[k] for e in est if isinstance(e.get(k), (int, float)) and math.isfinite(e[k])]
        if len(vals) > 1:
            out[k] = _jack_spread(vals)
    return out


def _nl_jackknife(prob: _Problem, effect: Effect, nl: float, others) -> float | None:
    """Jackknife spread of a fixed effect's nonlinear parameter: re-optimised with each time block left out,
    the other accepted effects refitted alongside."""
    X_o, fixed_o = _assemble(prob, others)
    lo, hi = 0.8 * nl, 1.25 * nl

    def sse(v, rows):
        y = prob.y - fixed_o - prob.columns(effect, v)[:, 0]
        coef = prob._solve(X_o, y, rows)
        r = y[rows] - (X_o[rows] @ coef if coef.size else 0.0)
        return float(np.sum(r**2))

    est = [optimize.minimize_scalar(lambda v, keep=keep: sse(v, keep), bounds=(lo, hi), method="bounded",
                                    options={"xatol": 1e-6 * abs(nl)}).x for keep in _leave_one_block_out(prob)]
    return _jack_spread(est)


def _rms(x):
    return float(np.sqrt(np.mean(x**2))) if len(x) else None


def _assemble(prob: _Problem, accepted):
    X, fixed = None, np.zeros_like(prob.y)
    for eff, nl in accepted:
        col = prob.columns(eff, nl)
        if eff.fixed:
            fixed = fixed + col[:, 0]
        else:
            X = _with(X, col)
    return X, fixed


def _backward_eliminate(prob: _Problem, accepted):
    """Drop, one at a time, any accepted effect whose removal costs less than ``MIN_GAIN`` of held-out error."""
    accepted = list(accepted)
    while len(accepted) > 1:
        full = prob.cv_sse(*_assemble(prob, accepted))
        costs = []
        for i in range(len(accepted)):
            rest = accepted[:i] + accepted[i + 1:]
            costs.append(prob.cv_sse(*_assemble(prob, rest)) / full - 1 if full > 0 else 0.0)
        i = int(np.argmin(costs))
        if costs[i] >= MIN_GAIN:
            break
        accepted.pop(i)
    return accepted


def _diagnose_channel(ctxs, channel, names, diag):
    prob = _Problem(ctxs, channel)
    if not prob.ctxs:
        return None
    key = "torque_rms_Nm" if channel == "torque" else "position_rms_m"
    diag.before[key] = _rms(prob.y[prob.mask])
    accepted: list[tuple[Effect, float | None]] = []
    base_X, base_fixed = None, np.zeros_like(prob.y)
    base_sse = prob.cv_sse(base_X, base_fixed)
    first_round: dict[str, float] = {}
    pool = [EFFECTS[n] for n in names if EFFECTS[n].channel == channel]
    while pool:
        trials = []
        for eff in pool:
            if eff.experiments and not any(c.log.experiment in eff.experiments for c in prob.ctxs):
                continue
            nl = _best_nl(prob, eff, base_X, base_fixed)
            if eff.nonlinear is not None and nl is None:
                first_round.setdefault(eff.name, 0.0)
                continue
            col = prob.columns(eff, nl)
            if not eff.fixed and prob.bandwidth_share(eff, nl, col) < 0.5:
                first_round.setdefault(eff.name, 0.0)
                continue                  # the signature lies mostly beyond the measurement bandwidth: refuse
            X, fixed = (base_X, base_fixed + col[:, 0]) if eff.fixed else (_with(base_X, col), base_fixed)
            if eff.valid is not None and not eff.fixed:
                coef = prob.fit(X, fixed)
                if not eff.valid(eff.to_params(coef[-col.shape[1]:], nl, prob.ctxs[0])):
                    first_round.setdefault(eff.name, 0.0)
                    continue              # the best fit is physically implausible: refuse
            sse = prob.cv_sse(X, fixed)
            gain = 1 - sse / base_sse if base_sse > 0 else 0.0
            trials.append((gain, eff, nl, X, fixed))
            first_round.setdefault(eff.name, gain)
        if not trials:
            break
        gain, eff, nl, X, fixed = max(trials, key=lambda t: t[0])
        heldout_rms = math.sqrt(base_sse / prob.n_eval)
        rms_drop = heldout_rms * (1 - math.sqrt(max(0.0, 1 - gain)))
        if gain < MIN_GAIN or heldout_rms < 2 * prob.floor or rms_drop < 0.5 * prob.floor:
            break                         # nothing that generalises, or nothing above the sensors' resolution
        accepted.append((eff, nl))
        pool = [e for e in pool if e.name != eff.name]
        base_X, base_fixed, base_sse = X, fixed, prob.cv_sse(X, fixed)
    accepted = _backward_eliminate(prob, accepted)
    base_X, base_fixed = _assemble(prob, accepted)
    # final joint fit of the accepted effects, their parameters, uncertainty and error drop
    resid = prob.y - base_fixed
    coef = prob.fit(base_X, base_fixed)
    if coef.size:
        resid = resid - base_X @ coef
    spans, col = [], 0
    for eff, nl in accepted:
        w = 0 if eff.fixed else prob.columns(eff, nl).shape[1]
        spans.append((col, w))
        col += w
    # torque-channel coefficients are in reference units: a delivered torque is coefficient x K_m(true)/K_m(declared)
    km_col = next((lo for (eff, _), (lo, _) in zip(accepted, spans) if eff.name == "torque_constant"), None)

    def km_ratio_of(cf):
        return 1.0 / (1.0 + cf[km_col]) if km_col is not None and cf.size else 1.0

    def params_of(eff, nl, cf, lo, w):
        scale = 1.0 if eff.name == "torque_constant" or channel != "torque" else km_ratio_of(cf)
        return eff.to_params(cf[lo:lo + w] * scale if cf.size else cf, nl, prob.ctxs[0])

    sse_chain = prob.cv_sse(None, np.zeros_like(prob.y))
    X_so_far, fixed_so_far = None, np.zeros_like(prob.y)
    for (eff, nl), (lo, w) in zip(accepted, spans):
        params = params_of(eff, nl, coef, lo, w)

        def refit(keep, lo=lo, w=w, eff=eff, nl=nl):
            return params_of(eff, nl, prob._solve(base_X, prob.y - base_fixed, keep), lo, w)

        unc = _jackknife(prob, refit) if w else {}
        if eff.fixed and nl is not None:
            others = [a for a in accepted if a[0].name != eff.name]
            spread = _nl_jackknife(prob, eff, float(nl), others)
            nl_name = next(k for k, v in params.items() if isinstance(v, float) and math.isclose(v, float(nl)))
            unc = {nl_name: spread}
            if eff.name == "presliding":
                unc["sigma0_Nm_deg"] = spread * math.pi / 180
        colv = prob.columns(eff, nl)
        if eff.fixed:
            fixed_so_far = fixed_so_far + colv[:, 0]
        else:
            X_so_far = _with(X_so_far, colv)
        sse_new = prob.cv_sse(X_so_far, fixed_so_far)
        drop = 1 - math.sqrt(sse_new / sse_chain) if sse_chain > 0 else 0.0
        sse_chain = sse_new
        diag.effects_added.append(Fitted(eff.name, nl, coef[lo:lo + w], _clean(params), _clean(unc),
                                         f"the {channel} residual correlates with {eff.signature}; on held-out blocks "
                                         f"it removes {first_round.get(eff.name, 0):.0%} of the squared error",
                                         drop, first_round.get(eff.name, 0.0)))
    for name, g in first_round.items():
        diag.candidates.append({"effect": name, "channel": channel, "score": float(g),
                                "accepted": any(e.name == name for e, _ in accepted)})
    diag.after[key] = _rms(resid[prob.mask])
    diag.residuals_after[channel] = (prob, resid)
    note = _structure(prob, resid, channel)
    if note:
        diag.unexplained = True
        diag.residual_note = (diag.residual_note + "; " if diag.residual_note else "") + note
    return accepted


def diagnose(logs: Sequence[RigLog], candidates: Sequence[str] | None = None) -> Diagnosis:
    """Position channel first (kinematics); an accepted lever length rebuilds the model for the torque channel."""
    ctxs = [nominal_context(lg) for lg in logs]
    diag = Diagnosis(ctxs)
    names = list(candidates or EFFECTS)
    accepted = _diagnose_channel(ctxs, "position", names, diag) or []
    lever = next((nl for e, nl in accepted if e.name == "lever_length"), None)
    if lever is not None:
        ctxs = [nominal_context(lg, lever) for lg in logs]
        diag.contexts = ctxs
    _diagnose_channel(ctxs, "torque", names, diag)
    if not any("torque" in c.channels for c in ctxs):
        diag.before.setdefault("torque_rms_Nm", None)
        diag.after.setdefault("torque_rms_Nm", None)
    diag.before = {k: diag.before.get(k) for k in ("torque_rms_Nm", "position_rms_m")}
    diag.after = {k: diag.after.get(k) for k in ("torque_rms_Nm", "position_rms_m")}
    diag.candidates.sort(key=lambda d: -d["score"])
    return diag


def _clean(d: Mapping[str, Any]) -> dict:
    out = {}
    for k, v in d.items():
        if isinstance(v, (np.floating, np.integer)):
            v = v.item()
        out[k] = v
    return out


def _structure(prob: _Problem, resid: np.ndarray, channel: str) -> str:
    """A narrow spectral peak far above the residual's median level is structure no effect explained."""
    notes = []
    start = 0
    for c in prob.ctxs:
        seg = resid[start:start + len(c.t)][_valid(c)]   # spectra need contiguous samples: keep standstill
        start += len(c.t)
        if len(seg) < 4096:
            continue
        if channel == "position" and np.sqrt(np.mean(seg**2)) < 2 * RESOLUTION_M:
            continue                      # at the linear encoder's resolution: sensor noise, not structure
        f, P = signal.welch(seg - seg.mean(), fs=1 / c.dt, nperseg=4096)
        band = np.flatnonzero(f > 2.0)
        if band.size < 50:
            continue
        # a narrow line: far above the median of its own neighbourhood (the filter shapes broadband noise smoothly)
        local = np.array([np.median(P[max(j - 25, 0):j + 26]) for j in band])
        ratio = P[band] / np.maximum(local, 1e-300)
        i = int(np.argmax(ratio))
        share = P[band][i] * (f[1] - f[0]) / max(np.var(seg), 1e-30)
        if ratio[i] > PICKUP_RATIO and share > 0.02:
            notes.append(f"a periodic component at {f[band[i]]:.1f} Hz in the {channel} residual of {c.log.csv_path.name} "
                         f"that no effect in the library explains")
    return "; ".join(dict.fromkeys(notes))


# ----------------------------------------------------------------------------- reports
def identify_logs(logs: Sequence[RigLog]) -> Diagnosis:
    return diagnose(list(logs))


def contract_json(diag: Diagnosis) -> dict:
    logs = [c.log for c in diag.contexts]
    channels = sorted({ch for c in diag.contexts for ch in c.channels}, key=["torque", "position"].index)
    return {
        "log": logs[0].csv_path.name if len(logs) == 1 else [lg.csv_path.name for lg in logs],
        "experiment": logs[0].experiment if len(logs) == 1 else [lg.experiment for lg in logs],
        "channels": channels,
        "before": diag.before,
        "after": diag.after,
        "effects_added": [{"effect": e.effect, "params": e.params, "uncertainty": e.uncertainty,
                           "evidence": e.evidence, "error_drop": float(e.error_drop)} for e in diag.effects_added],
        "candidates": diag.candidates,
        "unexplained_residual": bool(diag.unexplained),
        "residual_note": diag.residual_note,
    }
