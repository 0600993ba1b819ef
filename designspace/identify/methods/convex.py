"""Principled selection: the effects as groups of one convex problem, chosen by blocked
cross-validation with the one-standard-error rule.

Every candidate effect contributes its columns (a fixed-form effect, whose size sits in its
nonlinear parameter, one column with a free scale) to a group lasso on the residual,

    minimise  1/(2n) ||y - X b||^2 + lam * sum_k sqrt(p_k) ||b_k||_2
    subject to the physical bounds of each effect's coefficients (friction levels, masses and the
    installed stiffness not below zero in total, a Stribeck excess positive, ...),

solved in cvxpy along a path of ``lam`` from the value where every group is zero down to 1e-4 of
it (warm-started; the problem is stated through the Cholesky factor of ``X'X``, so its size is the
number of columns, not of samples). The path gives a sequence of supports. Each support is
refitted without penalty (the relaxed lasso), as is each support less one of its effects
(collinear signatures enter the path together), and scored on held-out time blocks, the same
even/odd blocks as the greedy's; the per-block errors give the standard error of that score.
The chosen support is the one with the fewest parameters whose held-out error is within one
standard error of the best, or that the best improves by less than the greedy's minimum gain
(5 % of the squared error) or by less than half the sensor floor in RMS: when two explanations
tie, statistically or in practice, the simpler wins.
Nonlinear parameters (Stribeck speed, delay, ...) are found on their grids, first for each effect
alone and then again with the first pass's support as the base, and the path is run again.

The greedy (:func:`designspace.identify.methods.greedy.select_greedy`) and this method are
compared on the stress test (``benchmarks/bench_stress.py --selection convex``,
``docs/stress-test.md``).
"""

from __future__ import annotations

import math

import numpy as np

from ..model.effects import Effect
from ..model.problem import N_BLOCKS, Problem
from .base import (
    MIN_GAIN,
    NOISE_STOP,
    Selection,
    applies,
    assemble,
    best_nl,
    first_unphysical,
    n_params,
    observable,
)

PATH_POINTS = 40  # lambda values on the path, log-spaced
PATH_DEPTH = 1e-4  # the path runs from lambda_max down to this fraction of it
ZERO_TOL = 1e-6  # a group whose coefficients' norm is below this (standardised units) is zero


def _candidates(prob: Problem, pool, base) -> list[tuple[Effect, float | None]]:
    """Each effect with its nonlinear parameter chosen on the training blocks, the effects of
    ``base`` (other than itself) fitted alongside."""
    out = []
    for eff in pool:
        if not applies(eff, prob):
            continue
        others = [(e, v) for e, v in base if e.name != eff.name]
        X_o, f_o = assemble(prob, others)
        nl = best_nl(prob, eff, X_o, f_o) if eff.nonlinear is not None else None
        if observable(prob, eff, nl):
            out.append((eff, nl))
    return out


def _path_supports(prob: Problem, cands) -> list[tuple[int, ...]]:
    """The supports (indices into ``cands``) along the group-lasso path, in the order they
    appear, the empty support first."""
    import cvxpy as cp

    m = prob.mask
    cols, groups, lo, hi = [], [], [], []
    for k, (eff, nl) in enumerate(cands):
        X = prob.columns(eff, nl)
        bounds = (
            eff.bounds(prob.ctxs[0]) if eff.bounds is not None and not eff.fixed else None
        ) or [(None, None)] * X.shape[1]
        for j in range(X.shape[1]):
            cols.append(X[:, j])
            groups.append(k)
            lo.append(bounds[j][0])
            hi.append(bounds[j][1])
    if not cols:
        return [()]
    X = np.column_stack(cols)[m]
    y = prob.y[m]
    scale = np.sqrt(np.mean(X**2, axis=0))
    scale[scale == 0] = 1.0
    Z = X / scale
    n, p = Z.shape
    G = Z.T @ Z / n
    b = Z.T @ y / n
    groups = np.asarray(groups)
    members = [np.flatnonzero(groups == k) for k in range(len(cands))]
    weights = [math.sqrt(len(idx)) for idx in members]
    lam_max = max(
        (np.linalg.norm(b[idx]) / w for idx, w in zip(members, weights) if len(idx)), default=0.0
    )
    if lam_max <= 0:
        return [()]
    # 1/(2n)||y - Zb||^2 = 1/2 b'Gb - b'(Z'y/n) + const = 1/2 ||R b - c||^2 + const
    R = np.linalg.cholesky(G + 1e-10 * np.trace(G) / p * np.eye(p)).T
    c = np.linalg.solve(R.T, b)
    beta = cp.Variable(p)
    lam = cp.Parameter(nonneg=True)
    penalty = sum(w * cp.norm(beta[idx], 2) for idx, w in zip(members, weights) if len(idx))
    cons = []
    for j in range(p):  # bounds in standardised units
        if lo[j] is not None:
            cons.append(beta[j] >= lo[j] * scale[j])
        if hi[j] is not None:
            cons.append(beta[j] <= hi[j] * scale[j])
    problem = cp.Problem(cp.Minimize(0.5 * cp.sum_squares(R @ beta - c) + lam * penalty), cons)
    supports: list[tuple[int, ...]] = [()]
    for frac in np.geomspace(1.0, PATH_DEPTH, PATH_POINTS):
        lam.value = lam_max * frac
        try:
            problem.solve(solver=cp.CLARABEL, warm_start=True)
        except cp.SolverError:
            continue
        if beta.value is None:
            continue
        tol = ZERO_TOL * max(1.0, float(np.linalg.norm(c)))
        sup = tuple(k for k, idx in enumerate(members) if np.linalg.norm(beta.value[idx]) > tol)
        if sup not in supports:
            supports.append(sup)
    return supports


def _choose(prob: Problem, cands, supports):
    """The support with the fewest parameters whose held-out error is within one standard error
    of the best support's (or within half the sensor floor in RMS). Collinear signatures (a
    Coulomb level and a friction that follows a ratio near one) enter the path together, so the
    path alone may never hold the smaller explanation: from the smallest tying support, its
    one-effect reductions are scored, and the best tying one reduced again, until none ties."""
    n = prob.n_eval
    scored: dict[tuple[int, ...], tuple[float, np.ndarray, list]] = {}

    def score(sup):
        if sup in scored:
            return
        acc = [cands[k] for k in sup]
        if acc and first_unphysical(prob, acc) is not None:
            scored[sup] = (math.inf, np.zeros(N_BLOCKS), acc)
            return
        blocks = prob.cv_block_sse(*assemble(prob, acc))
        scored[sup] = (float(blocks.sum()), blocks, acc)

    for sup in supports:
        score(sup)

    def ties_now():
        best_sse, best_blocks, _ = min(scored.values(), key=lambda t: t[0])
        # standard error of the held-out mean squared error, from the per-block errors
        se = float(np.std(best_blocks * N_BLOCKS / n, ddof=1) / math.sqrt(N_BLOCKS))
        best_rms = math.sqrt(best_sse / n)
        tie_mse = max(
            best_sse / n + se,  # one standard error
            best_sse / n / (1 - MIN_GAIN),  # less than the greedy's minimum gain: no practical use
            (best_rms + 0.5 * prob.floor) ** 2,  # below the sensors' resolution
        )
        return [sup for sup, t in scored.items() if t[0] / n <= tie_mse]

    # backward from the smallest tying support: its one-effect reductions, as long as one ties
    current = min(ties_now(), key=lambda sup: (len(sup), scored[sup][0]))
    while current:
        reds = [tuple(j for j in current if j != k) for k in current]
        for red in reds:
            score(red)
        now = set(ties_now())
        tying = [red for red in reds if red in now]
        if not tying:
            break
        current = min(tying, key=lambda sup: scored[sup][0])
    ties = ties_now()
    return min((scored[s] for s in ties), key=lambda t: (n_params(prob, t[2]), t[0]))[2]


def select_convex(prob: Problem, pool: list[Effect]) -> Selection:
    """The group-lasso path with physical bounds, its supports chosen by blocked CV and the
    one-standard-error rule (module docstring); the report's per-candidate gains as the greedy
    gives them (on its own, and when accepted, in the order of the path)."""
    zero = np.zeros_like(prob.y)
    base_sse = prob.cv_sse(None, zero)
    first_round: dict[str, float] = {}
    last_nl: dict[str, float | None] = {}
    for eff in pool:
        first_round[eff.name] = 0.0
    if math.sqrt(base_sse / prob.n_eval) < NOISE_STOP * prob.floor:
        return Selection([], first_round, {}, dict(first_round), last_nl)
    cands = _candidates(prob, pool, [])
    for eff, nl in cands:
        X, fixed = assemble(prob, [(eff, nl)])
        first_round[eff.name] = 1 - prob.cv_sse(X, fixed) / base_sse if base_sse > 0 else 0.0
        last_nl[eff.name] = nl
    chosen = _choose(prob, cands, _path_supports(prob, cands))
    if chosen:  # nonlinear parameters again, with the first pass's choice as the base
        cands = _candidates(prob, pool, chosen)
        for eff, nl in cands:
            last_nl[eff.name] = nl
        chosen = _choose(prob, cands, _path_supports(prob, cands))
    # the order in which the chosen effects entered, and each one's gain when it was added
    round_gain: dict[str, float] = {}
    so_far: list = []
    sse = base_sse
    for a in chosen:
        so_far.append(a)
        new = prob.cv_sse(*assemble(prob, so_far))
        round_gain[a[0].name] = 1 - new / sse if sse > 0 else 0.0
        sse = new
    last_gain = dict(first_round)
    return Selection(list(chosen), first_round, round_gain, last_gain, last_nl)
