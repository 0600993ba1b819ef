"""Diagnosis: which effects the log needs, chosen by cross-validation on time blocks.

Effects (:mod:`.effects`) are added greedily by how much of the residual they explain on time blocks
they were not fitted on; an effect that does not lower the held-out error, whose fitted parameters
are unphysical, or whose nonlinear optimum sits on the edge of its search range is refused. Accepted
effects are then pruned by backward elimination and fitted jointly, with jackknife uncertainties.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy import ndimage, optimize, signal

from ..models.mechanisms import get_mechanism
from .effects import EFFECTS, Effect, hat_basis
from .logs import RigLog
from .nominal import Context, noise_floor, nominal_context, valid_mask

N_BLOCKS = 10  # time blocks; even blocks train, odd blocks test, and the reverse
MIN_GAIN = 0.05  # an effect must remove at least 5 % of the held-out squared error
NOISE_STOP = 1.5  # stop when the held-out RMS error is within 1.5 x the sensor floor
PICKUP_RATIO = 40.0  # a spectral line this far above its neighbourhood counts as structure
LINE_HALF_WIDTH = 2  # bins each side of a spectral peak that hold its power (Hann window's lobe)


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
    ambiguous_with: list[str] = field(default_factory=list)  # equally good alternatives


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
    warnings: list[str] = field(default_factory=list)  # plausibility warnings on the logs
    selection: str = "greedy"  # the selection method (:data:`SELECTIONS`)


def _block_index(n: int) -> np.ndarray:
    """Each of ``n`` samples' time block, 0 to ``N_BLOCKS - 1``."""
    edges = np.linspace(0, n, N_BLOCKS + 1).astype(int)
    return np.repeat(np.arange(N_BLOCKS), np.diff(edges))


def _normal_solve(A, b, rows):
    """Least squares from the normal equations ``A coef = b``; if they are ill-conditioned,
    lstsq on the rows themselves (``rows()`` gives ``(X, y)``: built only then)."""
    try:
        if np.linalg.cond(A) < 1e10:
            return np.linalg.solve(A, b)
    except np.linalg.LinAlgError:
        pass
    X, y = rows()
    coef, *_ = np.linalg.lstsq(X, y, rcond=None)
    return coef


class Problem:
    """One channel over all logs: the residual target, masks, and smoothed effect columns."""

    def __init__(self, ctxs: list[Context], channel: str):
        self.ctxs = [c for c in ctxs if channel in c.channels]
        self.channel = channel
        masks = [valid_mask(c, channel) for c in self.ctxs]
        self.mask = np.concatenate(masks) if masks else np.zeros(0, bool)
        # each sample's time block (log by log); even blocks train, odd blocks test
        self.block = (
            np.concatenate([_block_index(len(c.t)) for c in self.ctxs])
            if self.ctxs
            else np.zeros(0, int)
        )
        self.train = self.block % 2 == 0
        target = [(c.r_tau if channel == "torque" else c.r_z) for c in self.ctxs]
        self.y = np.concatenate(target) if target else np.zeros(0)
        self.floor = max((noise_floor(c, channel) for c in self.ctxs), default=0.0)
        self.n_eval = max(1, int(self.mask.sum()))
        self._cache: dict = {}

    def smoothed(self, fn) -> np.ndarray:
        """``fn(context)``'s columns, built log by log (each on its own time and travel), each
        passed through the same smoothing as the measured signals, stacked over the logs."""
        return np.concatenate(
            [np.column_stack([c.smooth(x) for x in np.asarray(fn(c), float).T]) for c in self.ctxs]
        )

    def _cached(self, key, fn) -> np.ndarray:
        if key not in self._cache:
            if len(self._cache) > 400:
                self._cache.clear()
            self._cache[key] = self.smoothed(fn)
        return self._cache[key]

    def columns(self, effect: Effect, nl):
        """Effect columns, each passed through the same smoothing as the measured signals
        (cached)."""
        key = (effect.name, None if nl is None else float(nl))
        return self._cached(key, lambda c: effect.columns(c, nl))

    def confounders(self, effect: Effect) -> np.ndarray:
        """The effect's ``confounders`` basis, smoothed as its columns are (cached)."""
        return self._cached(("confounders", effect.name), effect.confounders)

    def bandwidth_share(self, effect: Effect, nl, smoothed) -> np.ndarray:
        """Per time block, the RMS of the smoothed columns over the RMS of the raw ones (1:
        inside the filter's passband; 1 where the columns are zero)."""
        raw = np.concatenate(
            [np.asarray(effect.columns(c, nl), dtype=float) for c in self.ctxs], axis=0
        )
        m = self.mask
        idx = self.block[m]
        num = np.bincount(idx, weights=np.sum(smoothed[m] ** 2, axis=1), minlength=N_BLOCKS)
        den = np.bincount(idx, weights=np.sum(raw[m] ** 2, axis=1), minlength=N_BLOCKS)
        return np.sqrt(np.divide(num, den, out=np.ones(N_BLOCKS), where=den > 0))

    def solve(self, X, y, rows):
        """Least squares through the normal equations (few columns, many rows), lstsq if
        ill-conditioned."""
        if X is None or X.shape[1] == 0:
            return np.zeros(0)
        Xr, yr = (X, y) if rows is None else (X[rows], y[rows])
        return _normal_solve(Xr.T @ Xr, Xr.T @ yr, lambda: (Xr, yr))

    def _heldout(self, X, fixed):
        """The two folds' test rows and residuals: fit on even blocks and test on odd, then the
        reverse."""
        y = self.y - fixed
        for train in (self.train, ~self.train):
            tr, te = train & self.mask, ~train & self.mask
            coef = self.solve(X, y, tr)
            pred = X[te] @ coef if coef.size else 0.0
            yield te, y[te] - pred

    def cv_sse(self, X, fixed):
        """Held-out squared error: fit on even blocks and test on odd, then the reverse."""
        return sum(float(np.sum(r**2)) for _, r in self._heldout(X, fixed))

    def cv_block_sse(self, X, fixed) -> np.ndarray:
        """The held-out squared error of :meth:`cv_sse` per time block."""
        out = np.zeros(N_BLOCKS)
        for te, r in self._heldout(X, fixed):
            out += np.bincount(self.block[te], weights=r**2, minlength=N_BLOCKS)
        return out

    def fit(self, X, fixed):
        return self.solve(X, self.y - fixed, self.mask)


def _with(X, extra):
    return extra if X is None else np.column_stack([X, extra])


def _best_nl(prob: Problem, effect: Effect, base_X, base_fixed):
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
        return y_sq - float(b @ _normal_solve(G, b, rows))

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

    scores = [train_sse(v) for v in grid]
    i = int(np.argmin(scores))
    if not effect.edge_ok and len(grid) > 2 and i in (0, len(grid) - 1):
        return None  # optimum on the edge of the search range: not identified, refuse
    best = grid[i]
    if effect.refine:
        lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)]
        if lo < hi:
            res = optimize.minimize_scalar(
                train_sse,
                bounds=(lo, hi),
                method="bounded",
                options={"xatol": 1e-7 * abs(best) + 1e-12},
            )
            if res.fun <= scores[i]:
                best = float(res.x)
    return best


def _leave_one_block_out(prob: Problem):
    """The evaluation mask with one of the ten time blocks (of every log) left out, block by
    block."""
    for b in range(N_BLOCKS):
        yield prob.mask & (prob.block != b)


def _jack_spread(vals) -> float:
    vals = np.asarray(vals, float)
    return float(math.sqrt((len(vals) - 1) / len(vals) * np.sum((vals - vals.mean()) ** 2)))


def _jackknife(prob: Problem, fit_fn):
    """Parameter spread over the ten time blocks (leave one block out): honest for correlated
    residuals."""
    est = [fit_fn(keep) for keep in _leave_one_block_out(prob)]
    out = {}
    for k in est[0]:
        vals = [e[k] for e in est if isinstance(e.get(k), (int, float)) and math.isfinite(e[k])]
        if len(vals) > 1:
            out[k] = _jack_spread(vals)
    return out


def _nl_jackknife(prob: Problem, effect: Effect, nl: float, others) -> float | None:
    """Jackknife spread of a fixed effect's nonlinear parameter: re-optimised with each time block
    left out, the other accepted effects refitted alongside."""
    X_o, fixed_o = _assemble(prob, others)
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
        for keep in _leave_one_block_out(prob)
    ]
    return _jack_spread(est)


def _rms(x):
    return float(np.sqrt(np.mean(x**2))) if len(x) else None


def _assemble(prob: Problem, accepted):
    X, fixed = None, np.zeros_like(prob.y)
    for eff, nl in accepted:
        col = prob.columns(eff, nl)
        if eff.fixed:
            fixed = fixed + col[:, 0]
        else:
            X = _with(X, col)
    return X, fixed


LEFT_FLOOR_RATIO = 10.0  # a residual this far above the sensor floor ...
LEFT_SHARE = 0.25  # ... that keeps this share of the declared model's error is never "explained"
PAIR_POOL = 6  # two-effect alternatives are sought among the six best single ones
AMBIGUITY_TOL = 0.01  # held-out RMS within 1 % (or half the sensor floor): equally good


def _ambiguities(prob: Problem, accepted, tried) -> dict[str, list[str]]:
    """For each accepted effect, the alternatives that explain the log as well: one candidate, or
    two together, put in its place give a held-out RMS error within ``AMBIGUITY_TOL`` of the
    accepted set's (or within half the sensor floor). Such a log cannot tell them apart."""
    physical = [a for a in accepted if not a[0].nuisance]
    if not physical:
        return {}
    names = {a[0].name for a in accepted}
    alts = [t for t in tried if t[0].name not in names and not t[0].nuisance]
    n = prob.n_eval
    rms0 = math.sqrt(prob.cv_sse(*_assemble(prob, accepted)) / n)
    tol = max(AMBIGUITY_TOL * rms0, 0.5 * prob.floor)
    out: dict[str, list[str]] = {}
    for i, (eff, _nl) in enumerate(accepted):
        if eff.nuisance:
            continue
        rest = accepted[:i] + accepted[i + 1 :]
        rms_without = math.sqrt(prob.cv_sse(*_assemble(prob, rest)) / n)
        if rms_without - rms0 <= tol:
            continue  # the effect barely matters: nothing to be ambiguous about
        found, single = [], []
        for a in alts:
            rms = math.sqrt(prob.cv_sse(*_assemble(prob, rest + [a])) / n)
            single.append((rms, a))
            if rms - rms0 <= tol:
                found.append(a[0].name)
        if not found:
            # pairs among the alternatives that came closest on their own
            best = [a for _, a in sorted(single, key=lambda t: t[0])[:PAIR_POOL]]
            for j, a in enumerate(best):
                for b in best[j + 1 :]:
                    rms = math.sqrt(prob.cv_sse(*_assemble(prob, rest + [a, b])) / n)
                    if rms - rms0 <= tol:
                        found.append(f"{a[0].name}+{b[0].name}")
        if found:
            out[eff.name] = found
    return out


def _confounded(prob: Problem, eff: Effect, nl, base_X, base_fixed) -> bool:
    """Whether what the effect explains on these logs could as well be another quantity's doing
    that the library does not model: with its ``confounders`` basis in the model beside the base,
    the effect no longer passes the acceptance thresholds (``MIN_GAIN`` of the held-out squared
    error, half the sensor floor in RMS). On a sine the Coulomb level's curvature along the travel
    is a friction that varies with the speed (the position's square is the speed's, mirrored),
    and only an excitation that moves at one speed over the whole travel tells them apart."""
    if eff.confounders is None:
        return False
    XB = _with(base_X, prob.confounders(eff))
    without = prob.cv_sse(XB, base_fixed)
    col = prob.columns(eff, nl)
    X, fixed = (XB, base_fixed + col[:, 0]) if eff.fixed else (_with(XB, col), base_fixed)
    full = prob.cv_sse(X, fixed)
    gain = 1 - full / without if without > 0 else 0.0
    drop = math.sqrt(without / prob.n_eval) - math.sqrt(full / prob.n_eval)
    return gain < MIN_GAIN or drop < 0.5 * prob.floor


def _first_unphysical(prob: Problem, accepted) -> int | None:
    """The first accepted effect whose parameters, in the joint fit of all of them, leave their
    physical range, or that another quantity explains as well (:func:`_confounded`) (None: every
    one is in range)."""
    X, fixed = _assemble(prob, accepted)
    coef = prob.fit(X, fixed)
    col = 0
    for i, (eff, nl) in enumerate(accepted):
        w = 0 if eff.fixed else prob.columns(eff, nl).shape[1]
        if w and eff.valid is not None:
            if not eff.valid(eff.to_params(coef[col : col + w], nl, prob.ctxs[0])):
                return i
        if eff.confounders is not None:
            if _confounded(prob, eff, nl, *_assemble(prob, accepted[:i] + accepted[i + 1 :])):
                return i
        col += w
    return None


def _drop_unphysical(prob: Problem, accepted):
    """Refit the accepted effects jointly and drop, one at a time, any whose fitted parameters
    leave their physical range: no coefficient outside it is ever reported as an effect."""
    accepted = list(accepted)
    while accepted:
        bad = _first_unphysical(prob, accepted)
        if bad is None:
            return accepted
        accepted.pop(bad)
    return accepted


def _train_sse(prob: Problem, accepted) -> float:
    """Squared error of the joint fit of ``accepted`` on the training blocks."""
    X, fixed = _assemble(prob, accepted)
    tr = prob.train & prob.mask
    y = prob.y - fixed
    coef = prob.solve(X, y, tr)
    r = y[tr] - (X[tr] @ coef if coef.size else 0.0)
    return float(r @ r)


def _refit_nonlinear(prob: Problem, accepted, passes: int = 2):
    """Backfitting of the nonlinear parameters: each accepted effect's (a delay, a Stribeck
    speed, ...) is sought again on its grid, on the training blocks, with every other accepted
    effect fitted beside it. A value chosen while a larger effect was still unexplained (a delay
    found before the Coulomb level) is otherwise kept and leaves a residual that the next
    candidates take. A new value is kept only when the joint training error falls."""
    accepted = list(accepted)
    sse = _train_sse(prob, accepted)
    for _ in range(passes):
        changed = False
        for i, (eff, nl) in enumerate(accepted):
            if eff.nonlinear is None or nl is None:
                continue
            others = accepted[:i] + accepted[i + 1 :]
            new = _best_nl(prob, eff, *_assemble(prob, others))
            if new is None or new == nl:
                continue
            trial = accepted[:i] + [(eff, new)] + accepted[i + 1 :]
            trial_sse = _train_sse(prob, trial)
            if trial_sse < sse:
                accepted, sse, changed = trial, trial_sse, True
        if not changed:
            break
    return accepted


def _backward_eliminate(prob: Problem, accepted):
    """Drop, one at a time, any accepted effect whose removal costs less than ``MIN_GAIN`` of
    held-out error."""
    accepted = list(accepted)
    while len(accepted) > 1:
        full = prob.cv_sse(*_assemble(prob, accepted))
        costs = []
        for i in range(len(accepted)):
            rest = accepted[:i] + accepted[i + 1 :]
            costs.append(prob.cv_sse(*_assemble(prob, rest)) / full - 1 if full > 0 else 0.0)
        i = int(np.argmin(costs))
        if costs[i] >= MIN_GAIN:
            break
        accepted.pop(i)
    return accepted


TIE_SHARE = 0.9  # candidates within this share of the best held-out gain count as ties


def _parsimonious(trials, prob):
    """The best candidate, except that among those whose held-out gain is within ``TIE_SHARE`` of
    the best, the one with the fewest parameters wins (the simpler explanation of the same data)."""
    best = max(t[0] for t in trials)
    close = [t for t in trials if t[0] >= best - (1 - TIE_SHARE) * abs(best)]
    return min(close, key=lambda t: (_n_params(prob, [(t[1], t[2])]), -t[0]))


def _n_params(prob: Problem, accepted) -> int:
    """Parameters of a set of effects: their columns' coefficients and nonlinear parameters."""
    return sum(
        (0 if eff.fixed else prob.columns(eff, nl).shape[1]) + (eff.nonlinear is not None)
        for eff, nl in accepted
    )


def _applies(eff: Effect, prob: Problem) -> bool:
    """The effect is identifiable on these logs' experiments."""
    return not eff.experiments or any(c.log.experiment in eff.experiments for c in prob.ctxs)


def _observable(prob: Problem, eff: Effect, nl) -> bool:
    """A nonlinear optimum inside its grid, and a signature inside the measurement bandwidth (at
    least half its RMS through the smoothing filter) in a training block and in a test block: a
    chirp carries cogging inside the band at its slow start, though not at its fast end."""
    if eff.nonlinear is not None and nl is None:
        return False
    if eff.fixed:
        return True
    inside = np.flatnonzero(prob.bandwidth_share(eff, nl, prob.columns(eff, nl)) >= 0.5)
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


def select_greedy(prob: Problem, pool: list[Effect]) -> Selection:
    """Forward selection by held-out gain (ties to the simpler effect, :func:`_parsimonious`),
    stopped at the sensor floor, then backward elimination."""
    accepted: list[tuple[Effect, float | None]] = []
    base_X, base_fixed = None, np.zeros_like(prob.y)
    base_sse = prob.cv_sse(base_X, base_fixed)
    first_round: dict[str, float] = {}
    round_gain: dict[str, float] = {}  # held-out gain of each accepted effect when it was added
    last_gain: dict[str, float] = {}  # held-out gain in the last round a candidate was tried
    last_nl: dict[str, float | None] = {}  # its nonlinear parameter then
    while pool:
        trials = []
        for eff in pool:
            if not _applies(eff, prob):
                continue
            nl = _best_nl(prob, eff, base_X, base_fixed)
            if not _observable(prob, eff, nl):
                first_round.setdefault(eff.name, 0.0)
                continue  # no optimum inside the grid, or a signature beyond the bandwidth
            col = prob.columns(eff, nl)
            X, fixed = (
                (base_X, base_fixed + col[:, 0]) if eff.fixed else (_with(base_X, col), base_fixed)
            )
            if eff.valid is not None and not eff.fixed:
                coef = prob.fit(X, fixed)
                if not eff.valid(eff.to_params(coef[-col.shape[1] :], nl, prob.ctxs[0])):
                    first_round.setdefault(eff.name, 0.0)
                    continue  # the best fit is physically implausible: refuse
            sse = prob.cv_sse(X, fixed)
            gain = 1 - sse / base_sse if base_sse > 0 else 0.0
            trials.append((gain, eff, nl, X, fixed))
            last_nl[eff.name] = nl
            first_round.setdefault(eff.name, gain)
            last_gain[eff.name] = gain
        # the round's choice, unless what it explains could as well be another quantity's doing
        while trials:
            pick = _parsimonious(trials, prob)
            if not _confounded(prob, pick[1], pick[2], base_X, base_fixed):
                break
            trials = [t for t in trials if t[1] is not pick[1]]
        if not trials:
            break
        gain, eff, nl, X, fixed = pick
        heldout_rms = math.sqrt(base_sse / prob.n_eval)
        rms_drop = heldout_rms * (1 - math.sqrt(max(0.0, 1 - gain)))
        if gain < MIN_GAIN or heldout_rms < NOISE_STOP * prob.floor or rms_drop < 0.5 * prob.floor:
            break  # nothing that generalises, or nothing above the sensors' resolution
        accepted.append((eff, nl))
        round_gain[eff.name] = gain
        pool = [e for e in pool if e.name != eff.name]
        if len(accepted) > 1 and any(e.nonlinear is not None for e, _ in accepted[:-1]):
            accepted = _refit_nonlinear(prob, accepted)
            X, fixed = _assemble(prob, accepted)
        base_X, base_fixed, base_sse = X, fixed, prob.cv_sse(X, fixed)
    accepted = _backward_eliminate(prob, accepted)
    return Selection(accepted, first_round, round_gain, last_gain, last_nl)


def _select_convex(prob: Problem, pool: list[Effect]) -> Selection:
    from .convex_selection import select_convex

    return select_convex(prob, pool)


SELECTIONS = {"greedy": select_greedy, "convex": _select_convex}
DEFAULT_SELECTION = "greedy"


def _diagnose_channel(ctxs, channel, names, diag, selection: str = DEFAULT_SELECTION):
    prob = Problem(ctxs, channel)
    if not prob.ctxs:
        return None
    key = "torque_rms_Nm" if channel == "torque" else "position_rms_m"
    diag.before[key] = _rms(prob.y[prob.mask])
    mech = get_mechanism(prob.ctxs[0].log.declared.mechanism)
    excluded = set(mech.excluded_effects)
    channel_word = mech.channel_names.get(channel, (channel,))[0]
    pool = [EFFECTS[n] for n in names if EFFECTS[n].channel == channel and n not in excluded]
    sel = SELECTIONS[selection](prob, pool)
    first_round, round_gain, last_gain, last_nl = (
        sel.first_round,
        sel.round_gain,
        sel.last_gain,
        sel.last_nl,
    )
    accepted = _drop_unphysical(prob, sel.accepted)
    ambiguity = _ambiguities(prob, accepted, [(EFFECTS[n], v) for n, v in last_nl.items()])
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
    # torque-channel coefficients are in reference units: a delivered torque is coefficient x
    # K_m(true)/K_m(declared)
    km_col = next(
        (lo for (eff, _), (lo, _) in zip(accepted, spans) if eff.name == "torque_constant"), None
    )

    def km_ratio_of(cf):
        return 1.0 / (1.0 + cf[km_col]) if km_col is not None and cf.size else 1.0

    def params_of(eff, nl, cf, lo, w):
        scale = 1.0 if eff.name == "torque_constant" or channel != "torque" else km_ratio_of(cf)
        return eff.to_params(cf[lo : lo + w] * scale if cf.size else cf, nl, prob.ctxs[0])

    sse_chain = prob.cv_sse(None, np.zeros_like(prob.y))
    X_so_far, fixed_so_far = None, np.zeros_like(prob.y)
    nuisance_notes: list[str] = []
    unit = "N" if channel_word == "force" else "N m"
    for (eff, nl), (lo, w) in zip(accepted, spans):
        params = params_of(eff, nl, coef, lo, w)

        def refit(keep, lo=lo, w=w, eff=eff, nl=nl):
            return params_of(eff, nl, prob.solve(base_X, prob.y - base_fixed, keep), lo, w)

        unc = _jackknife(prob, refit) if w else {}
        if eff.fixed and nl is not None:
            others = [a for a in accepted if a[0].name != eff.name]
            spread = _nl_jackknife(prob, eff, float(nl), others)
            nl_name = next(
                k for k, v in params.items() if isinstance(v, float) and math.isclose(v, float(nl))
            )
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
        if eff.nuisance:
            change = params.get("change_over_log_Nm")
            nuisance_notes.append(
                f"the {channel_word} residual drifts in time ({eff.signature}"
                + (f", {change:+.3g} {unit} over the log" if change is not None else "")
                + f"): no physical effect explains it; it takes {drop:.0%} of the error"
            )
            continue
        diag.effects_added.append(
            Fitted(
                eff.name,
                nl,
                coef[lo : lo + w],
                _clean(params),
                _clean(unc),
                f"signature in the {channel_word} residual: {eff.signature}; on held-out blocks it "
                f"removed {round_gain.get(eff.name, 0):.0%} of the squared error left when it was "
                f"added ({first_round.get(eff.name, 0):.0%} on its own)",
                drop,
                first_round.get(eff.name, 0.0),
                ambiguity.get(eff.name, []),
            )
        )
    for name, g in first_round.items():
        diag.candidates.append(
            {
                "effect": name,
                "channel": channel,
                "score": float(g),
                "last_score": float(last_gain.get(name, g)),
                "accepted": any(e.name == name for e, _ in accepted),
            }
        )
    diag.after[key] = _rms(resid[prob.mask])
    left = diag.after[key] or 0.0
    if left > LEFT_FLOOR_RATIO * prob.floor and left > LEFT_SHARE * (diag.before[key] or 0.0):
        nuisance_notes.append(
            f"the model leaves {left / diag.before[key]:.0%} of the declared model's "
            f"{channel_word} error, {left / prob.floor:.0f} times the sensor floor"
        )
    diag.residuals_after[channel] = (prob, resid)
    note = "; ".join(
        nuisance_notes + ([n] if (n := _structure(prob, resid, channel, channel_word)) else [])
    )
    if note:
        diag.unexplained = True
        diag.residual_note = (diag.residual_note + "; " if diag.residual_note else "") + note
    return accepted


def diagnose(
    logs: Sequence[RigLog],
    candidates: Sequence[str] | None = None,
    selection: str = DEFAULT_SELECTION,
) -> Diagnosis:
    """Position channel first (kinematics); an accepted lever length rebuilds the model for the
    torque channel."""
    from .plausibility import model_warnings

    ctxs = [nominal_context(lg) for lg in logs]
    diag = Diagnosis(ctxs)
    diag.warnings = [w for lg in logs for w in lg.warnings] + [
        w for c in ctxs for w in model_warnings(c)
    ]
    names = list(candidates or EFFECTS)
    if selection not in SELECTIONS:
        raise ValueError(f"selection {selection!r} is not one of {', '.join(SELECTIONS)}")
    diag.selection = selection
    accepted = _diagnose_channel(ctxs, "position", names, diag, selection) or []
    lever = next((nl for e, nl in accepted if e.name == "lever_length"), None)
    if lever is not None:
        ctxs = [nominal_context(lg, lever) for lg in logs]
        diag.contexts = ctxs
    _diagnose_channel(ctxs, "torque", names, diag, selection)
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


STRUCTURE_GAIN = 0.10  # a basis that removes this share of the held-out residual is structure


def _unit(x):
    lo, hi = float(np.min(x)), float(np.max(x))
    return 2 * (x - lo) / (hi - lo) - 1 if hi > lo else 0 * x


def _legendre(u, orders):
    from numpy.polynomial import legendre

    return np.column_stack([legendre.legval(u, np.eye(k + 1)[k]) for k in orders])


# what the residual may still depend on: name -> (columns of one log, what it suggests)
DEPENDENCE_BASES = {
    "time": (
        lambda c: _legendre(_unit(c.t), (1, 2, 3)),
        "a slow drift in time (warming, creep, an offset that wanders)",
    ),
    "position": (
        lambda c: np.column_stack(
            [
                _legendre(_unit(c.th), (1, 2, 3, 4)),
                c.sgn[:, None] * _legendre(_unit(c.th), (1, 2, 3)),
            ]
        ),
        "a force or friction that varies along the travel",
    ),
    "speed": (
        lambda c: hat_basis(c.w_f),
        "a speed dependence of another shape than the library's",
    ),
}


def _dependence(prob: Problem, resid: np.ndarray, channel: str) -> list[str]:
    """Held-out test of what the residual still depends on (time, position, speed): a smooth basis
    in that quantity that removes at least ``STRUCTURE_GAIN`` of the held-out squared residual, by
    more than the sensor floor, is structure that no effect of the library explains."""
    m = prob.mask
    if m.sum() < 200:
        return []
    rms = float(np.sqrt(np.mean(resid[m] ** 2)))
    if rms < 2 * prob.floor:
        return []
    fixed = prob.y - resid  # so that the target of the CV is the residual itself
    ones = np.ones((len(resid), 1))  # a constant is no dependence: it is in the base
    base = prob.cv_sse(ones, fixed)
    notes = []
    for name, (fn, meaning) in DEPENDENCE_BASES.items():
        X = prob.smoothed(fn)  # log by log, smoothed as the effect columns are
        X = X[:, np.std(X[m], axis=0) > 0]
        if X.shape[1] == 0:
            continue
        gain = 1 - prob.cv_sse(np.column_stack([ones, X]), fixed) / base if base > 0 else 0.0
        drop = rms * (1 - math.sqrt(max(0.0, 1 - gain)))
        if gain >= STRUCTURE_GAIN and drop >= prob.floor:
            notes.append(
                f"the {channel} residual depends on {name} ({meaning}): a smooth function of "
                f"{name} removes {gain:.0%} of it on held-out blocks"
            )
    return notes


def _structure(prob: Problem, resid: np.ndarray, channel: str, word: str = "") -> str:
    """Structure that no effect explained: a narrow spectral line far above the residual's median
    level, or a dependence on time, position or speed (:func:`_dependence`). ``word`` is the
    channel's name in the report (the force of a linear axis)."""
    word = word or channel
    notes = []
    start = 0
    for c in prob.ctxs:
        seg = resid[start : start + len(c.t)][
            valid_mask(c)
        ]  # spectra need contiguous samples: keep standstill
        start += len(c.t)
        if len(seg) < 4096:
            continue
        if channel == "position" and np.sqrt(np.mean(seg**2)) < 2 * c.position_resolution_m:
            continue  # at the linear encoder's resolution: sensor noise, not structure
        f, P = signal.welch(seg - seg.mean(), fs=1 / c.dt, nperseg=4096)
        band = np.flatnonzero(f > 2.0)
        if band.size < 50:
            continue
        # a narrow line: a peak (the highest bin of its window's main lobe, so that a spectrum
        # that only falls off is none) whose power over the lobe (so that a line between two
        # bins counts as much as one on a bin) stands far above the median level of its own
        # neighbourhood (the filter shapes broadband noise smoothly)
        h = LINE_HALF_WIDTH
        local = np.array([np.median(P[max(j - 25, 0) : j + 26]) for j in band])
        lobe = np.convolve(P, np.ones(2 * h + 1), mode="same")[band]
        peak = (P >= ndimage.maximum_filter1d(P, 2 * h + 1, mode="nearest"))[band]
        excess = np.where(peak, lobe - (2 * h + 1) * local, 0.0)
        ratio = excess / np.maximum(local, 1e-300)
        i = int(np.argmax(ratio))
        share = excess[i] * (f[1] - f[0]) / max(np.var(seg), 1e-30)
        if ratio[i] > PICKUP_RATIO and share > 0.02:
            notes.append(
                f"a periodic component at {f[band[i]]:.1f} Hz in the {word} residual of "
                f"{c.log.csv_path.name} "
                f"that no effect in the library explains"
            )
    notes += _dependence(prob, resid, word)
    return "; ".join(dict.fromkeys(notes))


def identify_logs(
    logs: Sequence[RigLog],
    effects: Sequence[str] | None = None,
    selection: str = DEFAULT_SELECTION,
) -> Diagnosis:
    """Find the effects that the declared model lacks, from one or more logs of one rig.

    Parameters
    ----------
    logs : sequence of RigLog
        Logs read by :func:`designspace.identify.logs.read_log`; several logs share one set of
        parameters.
    effects : sequence of str, optional
        The candidate effects (names in :data:`designspace.identify.effects.EFFECTS`); all of
        them by default.
    selection : str
        ``"greedy"`` (forward selection by held-out gain with parsimony ties and backward
        elimination, the default) or ``"convex"`` (a group-lasso path in cvxpy with physical
        bounds, its supports refitted and chosen by blocked cross-validation with the
        one-standard-error rule; :mod:`designspace.identify.convex_selection`).

    Returns
    -------
    Diagnosis
        The effects added with their parameters (under the contract's names, SI units: torques
        [N m], stiffnesses [N/m], lengths [m], delays [s]), jackknife uncertainties and evidence;
        every candidate's held-out score; the RMS error before and after per channel (torque
        [N m], position [m]); and whether a residual is left that no effect explains.
        :func:`designspace.identify.results.contract_json` turns it into the contract JSON.
    """
    return diagnose(list(logs), effects, selection)
