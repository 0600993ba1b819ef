"""What every selection method shares: the nonlinear parameter's grid search on the training
blocks, the assembly of accepted effects into columns, the acceptance tests (observable, physical,
not confounded), the ambiguity search and the jackknife uncertainties.

A selection method (:mod:`.greedy`, :mod:`.convex`) takes a :class:`~..model.problem.Problem` and a
pool of effects and returns a :class:`Selection`; :mod:`.loop` runs it channel by channel.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import optimize, stats

from ..model.effects import Effect
from ..model.problem import N_BLOCKS, Problem, normal_solve, with_columns

MIN_GAIN = 0.05  # the convex path's practical minimum: 5 % of the held-out squared error
NOISE_STOP = 1.5  # the convex path stops when the held-out RMS is within 1.5 x the floor
# selection by evidence (greedy): the held-out gain, paired segment by segment, must be
# significant (one-sided Student's t over the segments) and material against the measured sensor
# floor (an RMS drop the sensors can vouch for)
EVIDENCE_P = 0.005  # one-sided significance of the paired segment test
WEAK_P = 0.05  # evidence below this p that is not taken is listed as weak, never dropped silently
# the held-out RMS must fall by this share of the sensor floor: a guard against a model mismatch
# that a clean log makes significant, not a second significance test. At 0.1 a rotor's Coulomb
# levels at 1.5 times the noise were found (its floor is the encoder's quantum through the
# acceleration filter; 0.25 refuses them at p = 1e-49), but slow spring tests took a -27 %
# inertia and the EMPS log a drift: the inertia's false-positive rate rose from 0.7 to 3.1 %.
# The floor is the one filter pass's (:func:`..model.nominal.noise_floor`); where the torque takes
# a second pass the quantum's noise leaves the residual and the drop shows the whole effect, so
# those rotor levels are found at this share
MATERIAL_FLOOR_SHARE = 0.25


@dataclass(frozen=True)
class Evidence:
    """What the held-out samples say of one model against another: the share of the held-out
    squared error removed, the paired segment test's t and one-sided p, and the RMS drop [the
    channel's unit]."""

    gain: float
    t: float
    p: float
    rms_drop: float
    criterion: float = 0.0  # the held-out information criterion's margin (> 0: significant)

    def significant(self) -> bool:
        """The paired test, or the information criterion on the held-out error (a gain that a few
        segments carry, as a presliding loop's, fails the first and passes the second)."""
        return self.p < EVIDENCE_P or self.criterion > 0

    def taken(self, floor: float) -> bool:
        """Significant, material against the sensor floor, and a gain."""
        return (
            self.gain > 0 and self.significant() and self.rms_drop >= MATERIAL_FLOOR_SHARE * floor
        )

    def weak(self, floor: float) -> bool:
        """Some evidence, not enough to be taken."""
        return not self.taken(floor) and self.gain > 0 and (self.p < WEAK_P or self.criterion > 0)

    def words(self) -> str:
        return (
            f"held-out gain {self.gain:.1%}, paired test t = {self.t:.2f} (p = {self.p:.2g}), "
            f"information criterion margin {self.criterion:.3g}"
        )


EVIDENCE_SEGMENTS = 40  # the paired test's segments of held-out samples (each hundreds long)


def _criterion(prob: Problem, base: float, new: float, n_params: int) -> float:
    """The held-out information criterion's margin: ``n_eff ln(base / new) - k ln(n_eff)``, with
    ``n_eff`` the valid samples over the smoothing window (the residual's correlation length) and
    ``k`` the effect's parameter count (> 0: the effect earns its parameters on data it was not
    fitted on)."""
    if not (0 < base < math.inf and 0 < new < math.inf):
        return 0.0  # a column that overflows on this log: no evidence (its gain says so too)
    n_eff = max(prob.n_eval / prob.correlation_samples, 2.0)
    return n_eff * math.log(base / new) - n_params * math.log(n_eff)


def evidence(
    prob: Problem, base_squares: np.ndarray, X, fixed, n_params: int = 1
) -> tuple[Evidence, np.ndarray]:
    """The evidence for the model ``(X, fixed)`` against a base whose held-out squared errors
    are ``base_squares`` (:meth:`Problem.cv_squares`); and the model's own.

    The held-out gain is summed over ``EVIDENCE_SEGMENTS`` contiguous segments of the valid
    samples (each far longer than the smoothing filter, so nearly independent), and the paired
    one-sided t-test asks whether its mean over the segments is above zero."""
    squares = prob.cv_squares(X, fixed)
    k = min(EVIDENCE_SEGMENTS, len(squares) // 50)
    base, new = float(base_squares.sum()), float(squares.sum())
    gain = 1 - new / base if base > 0 else 0.0
    n = prob.n_eval
    drop = math.sqrt(base / n) - math.sqrt(new / n)
    crit = _criterion(prob, base, new, n_params)
    if k < 3:
        return Evidence(gain, 0.0, 1.0, drop, crit), squares
    d = np.array([seg.sum() for seg in np.array_split(base_squares - squares, k)])
    sd = float(np.std(d, ddof=1))
    mean = float(np.mean(d))
    if sd > 0:
        t = mean / (sd / math.sqrt(k))
        p = float(stats.t.sf(t, k - 1))
    else:
        t, p = (math.inf, 0.0) if mean > 0 else (0.0, 1.0)
    return Evidence(gain, t, p, drop, crit), squares


def best_nl(prob: Problem, effect: Effect, base_X, base_fixed):
    """Choose the nonlinear parameter on the training blocks only (then refine), so the CV stays
    honest."""
    grid = effect.grid(prob.ctxs[0])
    if not grid:
        return None
    tr = prob.train & prob.mask
    if effect.prescreen is not None:
        grid = effect.prescreen(prob, base_X, base_fixed, grid, tr)

    # the training rows once, and their normal equations: each grid value then only adds its own
    # column's products (the base's X'X is not rebuilt 20 to 70 times over 40 000 rows)
    Xb = None if base_X is None else base_X[tr]
    yb = (prob.y - base_fixed)[tr]
    G0 = None if Xb is None else Xb.T @ Xb
    b0 = None if Xb is None else Xb.T @ yb
    yy = float(yb @ yb)

    def ols_sse(G, b, y_sq, rows):
        """Residual sum of squares of the least-squares fit, from its normal equations:
        ``y'y - b' coef``."""
        return y_sq - float(b @ normal_solve(G, b, rows))

    def train_sse(v):
        col = prob.columns(effect, v)[tr]
        if effect.fixed:
            y = yb - col[:, 0]
            if Xb is None:
                return float(y @ y)
            return ols_sse(G0, b0 - Xb.T @ col[:, 0], float(y @ y), lambda: (Xb, y))
        if Xb is None:
            return ols_sse(col.T @ col, col.T @ yb, yy, lambda: (col, yb))
        cross = Xb.T @ col
        G = np.block([[G0, cross], [cross.T, col.T @ col]])
        b = np.concatenate([b0, col.T @ yb])
        return ols_sse(G, b, yy, lambda: (np.column_stack([Xb, col]), yb))

    if effect.shapes is None:
        scores = [train_sse(v) for v in grid]
        i = int(np.argmin(scores))
        if not effect.edge_ok and len(grid) > 2 and i in (0, len(grid) - 1):
            return None  # optimum on the edge of the search range: not identified, refuse
        best = grid[i]
        if effect.refine:
            best, _ = _refine(train_sse, grid, i, best, scores[i])
    else:
        best = _best_shaped(prob, effect, grid, train_sse, base_X, base_fixed)
        if best is None:
            return None
    if effect.resolved is not None and not effect.resolved(prob, best):
        return None  # an optimum the logs do not resolve: not identified, refuse
    return best


SHAPE_XATOL = 1e-3  # a shape (an exponent) is refined to this, absolute


def _best_shaped(prob: Problem, effect: Effect, grid, train_sse, base_X, base_fixed):
    """The best (value, shape) of an effect with ``shapes``: on the training blocks, each shape
    at its best value, refined (value, then shape, then value); the default shape unless the best
    other beats it on the held-out blocks by the information criterion, with one parameter more.
    A sine whose reversals fall two blocks apart puts nearly all its low speeds in one fold;
    fitted on the other, a free exponent followed its noise, and the curve failed on the held-out
    blocks where the Gaussian had been found. None: the value's optimum on its range's edge (the
    shape's edge is physical)."""
    shapes = tuple(effect.shapes)
    table = np.array([[train_sse((v, s)) for v in grid] for s in shapes])
    rows = [int(np.argmin(np.min(table, axis=1)))]
    if effect.shape_default is not None and shapes[rows[0]] != effect.shape_default:
        rows.append(shapes.index(effect.shape_default))
    found = []
    for j in rows:
        i = int(np.argmin(table[j]))
        if not effect.edge_ok and len(grid) > 2 and i in (0, len(grid) - 1):
            found.append(None)
            continue
        v, s, f = float(grid[i]), float(shapes[j]), float(table[j, i])
        if effect.refine:
            v, f = _refine(lambda x, s=s: train_sse((x, s)), grid, i, v, f)
        if shapes[j] != effect.shape_default:  # the default shape is held
            s, f = _refine(lambda x, v=v: train_sse((v, x)), shapes, j, s, f, SHAPE_XATOL)
            if effect.refine:
                v, f = _refine(lambda x, s=s: train_sse((x, s)), grid, i, v, f)
        found.append((v, s))
    if len(found) == 1 or found[1] is None:
        return found[0]
    if found[0] is None:
        return found[1]

    def heldout(nl):
        return prob.cv_sse(with_columns(base_X, prob.columns(effect, nl)), base_fixed)

    other, default = found
    return other if _criterion(prob, heldout(default), heldout(other), 1) > 0 else default


def _refine(f, grid, i, best, f_best, xatol=None):
    """The minimum of ``f`` between ``grid[i]``'s neighbours (bounded scalar search, to
    ``xatol``; by default a ten-millionth of the value), kept only where it improves on ``f_best``
    at ``best``: ``(value, f at it)``."""
    lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)]
    if not lo < hi:
        return best, f_best
    tol = 1e-7 * abs(best) + 1e-12 if xatol is None else xatol
    res = optimize.minimize_scalar(f, bounds=(lo, hi), method="bounded", options={"xatol": tol})
    return (float(res.x), float(res.fun)) if res.fun <= f_best else (best, f_best)


def leave_one_block_out(prob: Problem):
    """The evaluation mask with one of the ten time blocks (of every log) left out, block by
    block."""
    for b in range(N_BLOCKS):
        yield prob.mask & (prob.block != b)


def jack_spread(vals) -> float:
    vals = np.asarray(vals, float)
    return float(math.sqrt((len(vals) - 1) / len(vals) * np.sum((vals - vals.mean()) ** 2)))


def jackknife(prob: Problem, fit_fn):
    """Parameter spread over the ten time blocks (leave one block out): honest for correlated
    residuals."""
    est = [fit_fn(keep) for keep in leave_one_block_out(prob)]
    out = {}
    for k in est[0]:
        vals = [e[k] for e in est if isinstance(e.get(k), (int, float)) and math.isfinite(e[k])]
        if len(vals) > 1:
            out[k] = jack_spread(vals)
    return out


def nl_jackknife(prob: Problem, effect: Effect, nl: float, others) -> float | None:
    """Jackknife spread of a fixed effect's nonlinear parameter: re-optimised with each time block
    left out, the other accepted effects refitted alongside."""
    X_o, fixed_o = assemble(prob, others)
    lo, hi = 0.8 * nl, 1.25 * nl

    def sse(v, rows):
        y = prob.y - fixed_o - prob.columns(effect, v)[:, 0]
        coef = prob.solve(X_o, y, rows)
        r = y[rows] - (X_o[rows] @ coef if coef.size else 0.0)
        return float(np.sum(r**2))

    est = [
        optimize.minimize_scalar(
            lambda v, keep=keep: sse(v, keep),
            bounds=(lo, hi),
            method="bounded",
            options={"xatol": 1e-6 * abs(nl)},
        ).x
        for keep in leave_one_block_out(prob)
    ]
    return jack_spread(est)


def nl_derivatives(prob: Problem, eff: Effect, nl, coef) -> np.ndarray:
    """The model's derivatives in an effect's nonlinear parameter (and in its shape, unless it is
    the default held), by central differences: each column's derivative times the effect's
    coefficients ``coef``, one column per parameter. Beside the accepted effects' columns, a
    least-squares fit's coefficients on them are the (Gauss-Newton) steps in the parameters."""
    vals = _nl_values(nl)
    steps = []
    for k in range(1 + eff.shape_fitted(nl)):
        h = 1e-4 * abs(vals[k]) or 1e-6
        up, down = list(vals), list(vals)
        up[k], down[k] = vals[k] + h, vals[k] - h
        d = (prob.columns(eff, _as_nl(up, nl)) - prob.columns(eff, _as_nl(down, nl))) / (2 * h)
        steps.append(d @ np.ravel(coef))
    return np.column_stack(steps)


def stepped_nl(nl, step):
    """``nl`` moved by the steps in its free parameters (:func:`nl_derivatives`)."""
    vals = _nl_values(nl)
    for k, d in enumerate(step):
        vals[k] += float(d)
    return _as_nl(vals, nl)


def _nl_values(nl) -> list[float]:
    return list(nl) if isinstance(nl, tuple) else [float(nl)]


def _as_nl(values, like):
    return tuple(values) if isinstance(like, tuple) else values[0]


def rms(x):
    return float(np.sqrt(np.mean(x**2))) if len(x) else None


def assemble(prob: Problem, accepted):
    X, fixed = None, np.zeros_like(prob.y)
    for eff, nl in accepted:
        col = prob.columns(eff, nl)
        if eff.fixed:
            fixed = fixed + col[:, 0]
        else:
            X = with_columns(X, col)
    return X, fixed


PAIR_POOL = 6  # two-effect alternatives are sought among the six best single ones
AMBIGUITY_TOL = 0.01  # held-out RMS within 1 % (or half the residual's sensor floor): equally good


def ambiguities(prob: Problem, accepted, tried) -> dict[str, list[str]]:
    """For each accepted effect, the alternatives that explain the log as well: one candidate, or
    two together, put in its place give a held-out RMS error within ``AMBIGUITY_TOL`` of the
    accepted set's (or within half the sensor floor). Such a log cannot tell them apart."""
    physical = [a for a in accepted if not a[0].nuisance]
    if not physical:
        return {}
    names = {a[0].name for a in accepted}
    alts = [t for t in tried if t[0].name not in names and not t[0].nuisance]
    n = prob.n_eval
    rms0 = math.sqrt(prob.cv_sse(*assemble(prob, accepted)) / n)
    tol = max(AMBIGUITY_TOL * rms0, 0.5 * prob.residual_floor)
    out: dict[str, list[str]] = {}
    for i, (eff, _nl) in enumerate(accepted):
        if eff.nuisance:
            continue
        rest = accepted[:i] + accepted[i + 1 :]
        rms_without = math.sqrt(prob.cv_sse(*assemble(prob, rest)) / n)
        if rms_without - rms0 <= tol:
            continue  # the effect barely matters: nothing to be ambiguous about
        found, single = [], []
        for a in alts:
            rms = math.sqrt(prob.cv_sse(*assemble(prob, rest + [a])) / n)
            single.append((rms, a))
            if rms - rms0 <= tol:
                found.append(a[0].name)
        if not found:
            # pairs among the alternatives that came closest on their own
            best = [a for _, a in sorted(single, key=lambda t: t[0])[:PAIR_POOL]]
            for j, a in enumerate(best):
                for b in best[j + 1 :]:
                    rms = math.sqrt(prob.cv_sse(*assemble(prob, rest + [a, b])) / n)
                    if rms - rms0 <= tol:
                        found.append(f"{a[0].name}+{b[0].name}")
        if found:
            out[eff.name] = found
    return out


def confounded(prob: Problem, eff: Effect, nl, base_X, base_fixed) -> bool:
    """Whether what the effect explains on these logs could as well be another quantity's doing
    that the library does not model: with its ``confounders`` basis in the model beside the base,
    the effect no longer has the evidence to be taken (:class:`Evidence`). On a sine the Coulomb
    level's curvature along the travel is a friction that varies with the speed (the position's
    square is the speed's, mirrored), and only an excitation that moves at one speed over the
    whole travel tells them apart. An effect the same both ways (``same_both_ways``) is also
    confounded where its signature is mostly the direction's (:func:`_direction_dependent`): a
    50 Hz line on steps at one speed is a cogging order's frequency, but its phase against the
    angle differs from stroke to stroke."""
    if eff.same_both_ways and _direction_dependent(prob, eff, nl, base_X, base_fixed):
        return True
    if eff.confounders is None:
        return False
    XB = with_columns(base_X, prob.confounders(eff))
    without = prob.cv_squares(XB, base_fixed)
    col = prob.columns(eff, nl)
    X, fixed = (XB, base_fixed + col[:, 0]) if eff.fixed else (with_columns(XB, col), base_fixed)
    k = n_params(prob, [(eff, nl)])
    return not evidence(prob, without, X, fixed, k)[0].taken(prob.floor)


def _direction_dependent(prob: Problem, eff: Effect, nl, base_X, base_fixed) -> bool:
    """Whether the effect's signature is mostly the direction's: its columns split by the
    direction of motion (its columns times the reversal sign beside them) have the evidence to
    be taken beside it and remove more of the held-out error than the columns alone do. A
    cogging found while a Stribeck curve is still unexplained has a material split too, though a
    far smaller one than its own (0.17 against 0.88 of the held-out error)."""
    col = prob.columns(eff, nl)
    X = with_columns(base_X, col)
    split = prob.split_by_direction(eff, nl)
    base = float(prob.cv_squares(base_X, base_fixed).sum())
    squares = prob.cv_squares(X, base_fixed)
    ev, split_squares = evidence(prob, squares, with_columns(X, split), base_fixed, col.shape[1])
    own, more = base - float(squares.sum()), float(squares.sum() - split_squares.sum())
    return ev.taken(prob.floor) and more > own


def first_unphysical(prob: Problem, accepted) -> int | None:
    """The first accepted effect whose parameters, in the joint fit of all of them, leave their
    physical range, or that another quantity explains as well (:func:`confounded`) (None: every
    one is in range)."""
    X, fixed = assemble(prob, accepted)
    coef = prob.fit(X, fixed)
    col = 0
    for i, (eff, nl) in enumerate(accepted):
        w = 0 if eff.fixed else prob.columns(eff, nl).shape[1]
        if w and eff.valid is not None:
            if not eff.valid(eff.to_params(coef[col : col + w], nl, prob.ctxs[0])):
                return i
        if eff.confounders is not None or eff.same_both_ways:
            if confounded(prob, eff, nl, *assemble(prob, accepted[:i] + accepted[i + 1 :])):
                return i
        col += w
    return None


def drop_unphysical(prob: Problem, accepted):
    """Refit the accepted effects jointly and drop, one at a time, any whose fitted parameters
    leave their physical range: no coefficient outside it is ever reported as an effect."""
    accepted = list(accepted)
    while accepted:
        bad = first_unphysical(prob, accepted)
        if bad is None:
            return accepted
        accepted.pop(bad)
    return accepted


def train_sse(prob: Problem, accepted) -> float:
    """Squared error of the joint fit of ``accepted`` on the training blocks."""
    X, fixed = assemble(prob, accepted)
    tr = prob.train & prob.mask
    y = prob.y - fixed
    coef = prob.solve(X, y, tr)
    r = y[tr] - (X[tr] @ coef if coef.size else 0.0)
    return float(r @ r)


def n_params(prob: Problem, accepted) -> int:
    """Parameters of a set of effects: their columns' coefficients and nonlinear parameters."""
    return sum(
        (0 if eff.fixed else prob.columns(eff, nl).shape[1]) + eff.fitted_nonlinear(nl)
        for eff, nl in accepted
    )


def applies(eff: Effect, prob: Problem) -> bool:
    """The effect is identifiable on these logs' experiments."""
    return not eff.experiments or any(c.log.experiment in eff.experiments for c in prob.ctxs)


# the share of a signature's RMS that must pass the smoothing filter: the log and the columns pass
# the same filter, so an attenuated signature is still fitted with its own coefficient (a Kempe
# seat's cogging passes at 0.2-0.5 and was refused at 0.5); below this its columns are leakage
BAND_SHARE = 0.2


def observable(prob: Problem, eff: Effect, nl) -> bool:
    """A nonlinear optimum inside its grid, and a signature inside the measurement bandwidth (at
    least ``BAND_SHARE`` of its RMS through the smoothing filter) in a training block and in a
    test block: a chirp carries cogging inside the band at its slow start, though not at its fast
    end."""
    if eff.nonlinear is not None and nl is None:
        return False
    if eff.fixed:
        return True
    inside = np.flatnonzero(prob.bandwidth_share(eff, nl, prob.columns(eff, nl)) >= BAND_SHARE)
    return bool(np.any(inside % 2 == 0) and np.any(inside % 2 == 1))


@dataclass
class Selection:
    """What a selection method returns for one channel: the accepted effects (each with its
    nonlinear parameter) and, for the report, every candidate's held-out gain on its own, in the
    last round it was tried and when it was accepted."""

    accepted: list
    first_round: dict[str, float] = field(default_factory=dict)
    round_gain: dict[str, float] = field(default_factory=dict)
    last_gain: dict[str, float] = field(default_factory=dict)
    last_nl: dict[str, float | None] = field(default_factory=dict)
    last_evidence: dict[str, Evidence] = field(default_factory=dict)  # in the last round tried
