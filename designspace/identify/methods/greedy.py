"""Greedy selection: effects added one at a time by how much of the held-out residual they remove
(ties to the simpler effect), each taken only on evidence (a held-out gain that is significant and
material against the measured sensor floor: :class:`.base.Evidence`), with
backfitting of the nonlinear parameters after each acceptance, a candidate that re-expresses an
accepted effect in its place where the log says so, simpler effects swapped in where an accepted
one's extra parameters do not earn their place, backward elimination at the end, and an exchange
of an accepted effect for one candidate or two where the log says so."""

from __future__ import annotations

import math

import numpy as np

from ..model.effects import Effect
from ..model.problem import HeldOutGram, Problem, with_columns
from .base import (
    EVIDENCE_P,
    MATERIAL_FLOOR_SHARE,
    PAIR_POOL,
    Selection,
    applies,
    assemble,
    best_nl,
    confounded,
    drop_unphysical,
    evidence,
    first_unphysical,
    n_params,
    observable,
    train_sse,
)


def refit_nonlinear(prob: Problem, accepted, passes: int = 2):
    """Backfitting of the nonlinear parameters: each accepted effect's (a delay, a Stribeck
    speed, ...) is sought again on its grid, on the training blocks, with every other accepted
    effect fitted beside it. A value chosen while a larger effect was still unexplained (a delay
    found before the Coulomb level) is otherwise kept and leaves a residual that the next
    candidates take. A new value is kept only when the joint training error falls."""
    accepted = list(accepted)
    sse = train_sse(prob, accepted)
    for _ in range(passes):
        changed = False
        for i, (eff, nl) in enumerate(accepted):
            if eff.nonlinear is None or nl is None:
                continue
            others = accepted[:i] + accepted[i + 1 :]
            new = best_nl(prob, eff, *assemble(prob, others))
            if new is None or new == nl:
                continue
            trial = accepted[:i] + [(eff, new)] + accepted[i + 1 :]
            trial_sse = train_sse(prob, trial)
            if trial_sse < sse:
                accepted, sse, changed = trial, trial_sse, True
        if not changed:
            break
    return accepted


def backward_eliminate(prob: Problem, accepted):
    """Drop, one at a time, the accepted effect with the least evidence for it beside the others,
    while that evidence would not be enough to take it (:class:`.base.Evidence`)."""
    accepted = list(accepted)
    while len(accepted) > 1:
        X, fixed = assemble(prob, accepted)
        ev = []
        for i in range(len(accepted)):
            rest = accepted[:i] + accepted[i + 1 :]
            k = n_params(prob, [accepted[i]])
            ev.append(evidence(prob, prob.cv_squares(*assemble(prob, rest)), X, fixed, k)[0])
        i = min(range(len(ev)), key=lambda j: (ev[j].taken(prob.floor), -ev[j].p, ev[j].gain))
        if ev[i].taken(prob.floor):
            break
        accepted.pop(i)
    return accepted


def subsumes(prob: Problem, accepted, candidate) -> bool:
    """Whether the candidate re-expresses an effect already taken rather than adding one: beside
    it, the joint fit leaves its physical range, or some accepted effect no longer has the
    evidence to be taken (on a single sine a spring's
    preload and stiffness span a payload's weight and inertia; the spring's spare parameter then
    fits what is left at the floor and would push the payload out)."""
    trial = list(accepted) + [candidate]
    if accepted and first_unphysical(prob, trial) is not None:
        return True  # beside it, the joint fit takes an effect out of its physical range
    X, fixed = assemble(prob, trial)
    for i in range(len(accepted)):
        rest = trial[:i] + trial[i + 1 :]
        k = n_params(prob, [accepted[i]])
        if not evidence(prob, prob.cv_squares(*assemble(prob, rest)), X, fixed, k)[0].taken(
            prob.floor
        ):
            return True
    return False


def swap(prob: Problem, accepted, candidate, base_squares):
    """A candidate that re-expresses an effect already taken (:func:`subsumes`) in its place,
    where the log says so: the accepted set with one effect replaced by the candidate, whose
    held-out error beats the accepted set's with the evidence to take it, where every effect kept
    has its evidence beside the candidate and none leaves its physical range. A Coulomb level
    taken before a Stribeck curve of exponent 0.5 stands for the curve's long tail; beside the
    curve it has nothing left to explain. Of several such sets, the one with the largest gain;
    None if there is none."""
    best = None
    for i in range(len(accepted)):
        trial = accepted[:i] + accepted[i + 1 :] + [candidate]
        if subsumes(prob, trial[:-1], candidate):
            continue
        X, fixed = assemble(prob, trial)
        ev, squares = evidence(prob, base_squares, X, fixed, n_params(prob, [candidate]))
        if ev.taken(prob.floor) and (best is None or ev.gain > best[0].gain):
            best = (ev, i, trial, X, fixed, squares)
    return best


def simpler_swaps(prob: Problem, accepted, pool, gains):
    """Replace, one at a time, an accepted effect by a candidate with fewer parameters wherever
    the accepted effect's extra parameters do not earn their place: the accepted set does not beat
    the set with the simpler candidate in its place with the evidence to take it, and the
    candidate has that evidence beside the rest (an effect that leaves its physical range beside
    it goes). An effect chosen while others were still unexplained is otherwise kept: on a speed
    step a Stribeck curve, taken before the delay and the inertia, stood for the Coulomb level,
    and a viscous term then for its tail. Of the swaps a round allows, the one with the least
    held-out error; each lowers the parameter count, so the rounds end. A nuisance term (a drift)
    is neither replaced nor put in: it is no physical effect's place. Returns the accepted effects,
    the pool with what was replaced back in it, and ``gains`` (each accepted effect's held-out gain
    when it was taken) with a swapped-in effect's gain beside the rest."""
    accepted, pool, gains = list(accepted), list(pool), dict(gains)
    while True:
        # none has fewer parameters than one; a drift is no effect's place
        sizes = [n_params(prob, [a]) for a in accepted]
        targets = [i for i, a in enumerate(accepted) if sizes[i] > 1 and not a[0].nuisance]
        if not targets:
            return accepted, pool, gains
        X, fixed = assemble(prob, accepted)
        k_all = sum(sizes)
        best = None
        for i in targets:
            k_old = sizes[i]
            rest = accepted[:i] + accepted[i + 1 :]
            rest_X, rest_fixed = assemble(prob, rest)
            for new in pool:
                if not applies(new, prob) or new.nuisance:
                    continue
                nl = best_nl(prob, new, rest_X, rest_fixed) if new.nonlinear is not None else None
                if not observable(prob, new, nl):
                    continue
                k_new = n_params(prob, [(new, nl)])
                if k_new >= k_old:
                    continue
                # beside it, an effect that leaves its physical range goes (a viscous term that
                # stood for a curve's tail)
                trial = drop_unphysical(prob, rest + [(new, nl)])
                if not trial or trial[-1][0] is not new:
                    continue
                trial_X, trial_fixed = assemble(prob, trial)
                squares = prob.cv_squares(trial_X, trial_fixed)
                k = k_all - n_params(prob, trial)
                if evidence(prob, squares, X, fixed, k)[0].taken(prob.floor):
                    continue  # the accepted effect's extra parameters earn their place
                kept_squares = prob.cv_squares(*assemble(prob, trial[:-1]))
                ev = evidence(prob, kept_squares, trial_X, trial_fixed, k_new)[0]
                if not ev.taken(prob.floor):
                    continue
                if best is None or squares.sum() < best[0]:
                    best = (float(squares.sum()), trial, new, ev.gain)
        if best is None:
            return accepted, pool, gains
        _, trial, new, gain = best
        dropped = [e for e, _ in accepted if all(e is not t for t, _ in trial)]
        accepted = refit_nonlinear(prob, trial) if len(trial) > 1 else trial
        pool = [e for e in pool if e is not new] + dropped
        gains[new.name] = gain
        for e in dropped:
            gains.pop(e.name, None)


def exchange(prob: Problem, accepted, tried, gains):
    """Replace an accepted effect by one candidate, or two together, wherever that lowers the
    held-out error significantly with no more parameters (the paired test of
    :class:`.base.Evidence`), or beats the accepted set with the evidence to take the parameters
    it adds; every effect kept with its evidence and none out of its physical range
    (``backward_eliminate``, ``drop_unphysical``). Where no set is better, a set with fewer
    parameters takes the accepted set's place when the accepted set does not beat it with the
    evidence for the parameters it has over it (:func:`simpler_swaps`' rule, for a replacement
    whose saving comes after the elimination: on speed steps a torque constant and an inertia
    stood for a payload alone). The forward steps take the largest gain first,
    and what they took first may stand for two effects: on speed steps a torque constant, which
    scales the declared inertia's and gravity's torques, took a payload's and an inertia's place,
    and a Coulomb level what was left; on a rotor a Coulomb level took the place of a Stribeck
    curve and a viscous term, neither of which had the evidence to be added beside it.
    ``tried`` holds each candidate with its nonlinear parameter from the last round it was tried.
    Returns the accepted effects and ``gains`` with each effect put in at its held-out gain
    beside the rest."""
    accepted, gains = list(accepted), dict(gains)
    seen = {frozenset(e.name for e, _ in accepted)}
    none_squares = prob.cv_squares(None, np.zeros_like(prob.y))

    def sse(effects):
        return prob.cv_sse(*assemble(prob, effects))

    while True:
        X0, fixed0 = assemble(prob, accepted)
        squares0 = prob.cv_squares(X0, fixed0)
        k0 = n_params(prob, accepted)
        names = {e.name for e, _ in accepted}
        alts = [
            t
            for t in tried
            if t[0].name not in names and not t[0].nuisance and observable(prob, *t)
        ]
        # the screen: every set's held-out error from the folds' Gram matrices
        gram = HeldOutGram(prob, [(prob.columns(*t), t[0].fixed) for t in accepted + alts])
        n = len(accepted)
        screen0 = gram.sse(range(n))
        # a set no better may still be simpler: within the materiality of the accepted set's
        # held-out RMS before the elimination, it can be after it too
        near = (
            prob.n_eval
            * (math.sqrt(screen0 / prob.n_eval) + MATERIAL_FLOOR_SHARE * prob.floor) ** 2
        )
        best, simpler = None, None
        for i, (eff, _) in enumerate(accepted):
            if eff.nuisance:
                continue
            rest = accepted[:i] + accepted[i + 1 :]
            kept_idx = [j for j in range(n) if j != i]
            singles = sorted((gram.sse(kept_idx + [n + j]), j) for j in range(len(alts)))
            top = [j for _, j in singles[:PAIR_POOL]]
            options = [[j] for _, j in singles] + [
                [a, b] for m, a in enumerate(top) for b in top[m + 1 :]
            ]
            for idx in options:
                screened = gram.sse(kept_idx + [n + j for j in idx])
                if screened >= near or (screened >= screen0 and best is not None):
                    continue  # no better (nor near) before the elimination: none after it
                new = [alts[j] for j in idx]
                # the nonlinear parameters sought again beside the new ones (a Stribeck speed
                # found beside the Coulomb level it is to replace is not its own)
                trial = refit_nonlinear(prob, rest + new)
                trial = backward_eliminate(prob, drop_unphysical(prob, trial))
                kept = {e.name for e, _ in trial}
                if not all(a[0].name in kept for a in new) or frozenset(kept) in seen:
                    continue  # what remains is a removal (backward elimination's) or met before
                X, fixed = assemble(prob, trial)
                k = n_params(prob, trial)
                if len(trial) == 1 and not evidence(prob, none_squares, X, fixed, k)[0].taken(
                    prob.floor
                ):
                    continue  # alone: its evidence against no effect at all (the elimination
                    # leaves the last effect unjudged)
                ev, squares = evidence(prob, squares0, X, fixed, max(k - k0, 1))
                value = float(squares.sum())
                # more parameters: the evidence to take them; no more: a significant gain (on a
                # Kempe speed step a payload and an inertia beside a drift fit alike, to 1e-16)
                if ev.taken(prob.floor) if k > k0 else ev.gain > 0 and ev.p < EVIDENCE_P:
                    if best is None or value < best[0]:
                        best = (value, trial, new)
                elif k < k0 and best is None:
                    # fewer parameters, where the accepted set's extra ones do not earn their
                    # place beside it (simpler_swaps' rule)
                    if evidence(prob, squares, X0, fixed0, k0 - k)[0].taken(prob.floor):
                        continue
                    if simpler is None or (k, value) < simpler[:2]:
                        simpler = (k, value, trial, new)
        if best is None and simpler is None:
            return accepted, gains
        value, trial, new = best if best is not None else simpler[1:]
        accepted = refit_nonlinear(prob, trial) if len(trial) > 1 else trial
        seen.add(frozenset(e.name for e, _ in accepted))
        gains = {e.name: gains[e.name] for e, _ in accepted if e.name in gains}
        for a in new:
            without = sse([t for t in accepted if t[0] is not a[0]])
            gains[a[0].name] = 1 - value / without if without > 0 else 0.0


TIE_SHARE = 0.9  # candidates within this share of the best held-out gain count as ties


def parsimonious(trials, prob):
    """The best candidate, except that among those whose held-out gain is within ``TIE_SHARE`` of
    the best, the one with the fewest parameters wins (the simpler explanation of the same data)."""
    best = max(t[0] for t in trials)
    close = [t for t in trials if t[0] >= best - (1 - TIE_SHARE) * abs(best)]
    return min(close, key=lambda t: (n_params(prob, [(t[1], t[2])]), -t[0]))


def select_greedy(prob: Problem, pool: list[Effect]) -> Selection:
    """Forward selection by held-out gain (ties to the simpler effect, :func:`parsimonious`),
    each effect taken on evidence (:class:`.base.Evidence`), then backward elimination and the
    exchanges (:func:`exchange`)."""
    accepted: list[tuple[Effect, float | None]] = []
    base_X, base_fixed = None, np.zeros_like(prob.y)
    base_squares = prob.cv_squares(base_X, base_fixed)
    first_round: dict[str, float] = {}
    round_gain: dict[str, float] = {}  # held-out gain of each accepted effect when it was added
    last_gain: dict[str, float] = {}  # held-out gain in the last round a candidate was tried
    last_nl: dict[str, float | None] = {}  # its nonlinear parameter then
    last_evidence: dict = {}  # its evidence then
    seen: set[frozenset] = set()  # the accepted sets met so far
    while pool:
        trials = []
        for eff in pool:
            if not applies(eff, prob):
                continue
            nl = best_nl(prob, eff, base_X, base_fixed)
            if not observable(prob, eff, nl):
                first_round.setdefault(eff.name, 0.0)
                continue  # no optimum inside the grid, or a signature beyond the bandwidth
            col = prob.columns(eff, nl)
            X, fixed = (
                (base_X, base_fixed + col[:, 0])
                if eff.fixed
                else (with_columns(base_X, col), base_fixed)
            )
            if eff.valid is not None and not eff.fixed:
                coef = prob.fit(X, fixed)
                params = eff.to_params(coef[-col.shape[1] :], nl, prob.ctxs[0])
                if not eff.valid(params):
                    first_round.setdefault(eff.name, 0.0)
                    continue  # the best fit is physically implausible: refuse
            ev, squares = evidence(prob, base_squares, X, fixed, n_params(prob, [(eff, nl)]))
            if not math.isfinite(ev.gain):
                first_round.setdefault(eff.name, 0.0)
                continue  # its columns overflow on this log (a curve far outside its range)
            trials.append((ev.gain, eff, nl, X, fixed, ev, squares))
            last_nl[eff.name] = nl
            first_round.setdefault(eff.name, ev.gain)
            last_gain[eff.name] = ev.gain
            last_evidence[eff.name] = ev
        # the round's choice, unless what it explains could as well be another quantity's doing
        # or the evidence is not enough; one that re-expresses an accepted effect may replace it
        swapped = None
        while trials:
            pick = parsimonious(trials, prob)
            if pick[5].taken(prob.floor) and not confounded(
                prob, pick[1], pick[2], base_X, base_fixed
            ):
                if not subsumes(prob, accepted, (pick[1], pick[2])):
                    break
                swapped = swap(prob, accepted, (pick[1], pick[2]), base_squares)
                if swapped is not None:
                    break
            trials = [t for t in trials if t[1] is not pick[1]]
        if not trials:
            break  # no candidate with the evidence to be taken
        gain, eff, nl, X, fixed, ev, squares = pick
        if swapped is None:
            accepted.append((eff, nl))
        else:  # the replaced effect goes back to the pool, to be tried again beside the rest
            ev, i, trial, X, fixed, squares = swapped
            replaced = accepted[i][0]
            accepted, gain = trial, ev.gain
            round_gain.pop(replaced.name, None)
            pool.append(replaced)
        round_gain[eff.name] = gain
        pool = [e for e in pool if e.name != eff.name]
        if len(accepted) > 1 and any(e.nonlinear is not None for e, _ in accepted[:-1]):
            accepted = refit_nonlinear(prob, accepted)
            X, fixed = assemble(prob, accepted)
            squares = prob.cv_squares(X, fixed)
        swapped_in, pool, round_gain = simpler_swaps(prob, accepted, pool, round_gain)
        if swapped_in != accepted:
            accepted = swapped_in
            X, fixed = assemble(prob, accepted)
            squares = prob.cv_squares(X, fixed)
        state = frozenset(e.name for e, _ in accepted)
        if state in seen:
            break  # a set met before: the swaps and additions go round
        seen.add(state)
        base_X, base_fixed, base_squares = X, fixed, squares
    accepted = backward_eliminate(prob, accepted)
    tried = [(e, last_nl[e.name]) for e in pool if e.name in last_nl and applies(e, prob)]
    accepted, round_gain = exchange(prob, accepted, tried, round_gain)
    return Selection(accepted, first_round, round_gain, last_gain, last_nl, last_evidence)
