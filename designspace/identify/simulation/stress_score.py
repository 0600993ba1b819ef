"""The stress test's scoring: what the loop reports against what was injected, per case
(:func:`judge`) and over all cases (:func:`score`): recall and precision per effect, exact effect
sets, parameter errors, ambiguous truths and undetectable effects, and the flags of what nothing
explains."""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..model.effects import EFFECTS
from .rig_physics import SAMPLE_S
from .stress import EXPERIMENTS, RIGS, SENSOR_VARIANTS, Case

ON_TARGET = 0.25  # an effect-to-noise case counts at its target when it reached it within this
DELAY_BINS = ((0.5, 1.0), (1.0, 2.0), (2.0, 5.0))  # in sample periods


def expected_params(case: Case) -> dict[str, dict[str, float]]:
    """What the loop should report for each injected effect, under the contract's names; effects
    injected in another form than the library's have no parameter to compare."""
    from ..results.report import contract_names

    rig = RIGS[case.mechanism]
    out: dict[str, dict[str, float]] = {}
    for e, p in case.effects.items():
        if e in case.alternative_forms:
            continue
        s = EFFECTS[e].stress
        out[e] = s.compare(p, rig) if s is not None and s.compare else dict(p)
    _, _, names = contract_names(case.mechanism)  # a linear axis reports N, N s/m, kg
    return {e: names(v) for e, v in out.items()}


@dataclass
class Outcome:
    case: Case
    found: set[str]
    params: dict[str, dict[str, float]]
    unexplained: bool
    note: str
    seconds: float
    error: str = ""
    param_errors: dict[str, float] = field(default_factory=dict)
    ambiguous: dict[str, list[str]] = field(default_factory=dict)  # effect -> alternatives
    truth_ambiguous: dict[str, list[str]] = field(default_factory=dict)  # of the injected set
    sensor_warnings: int = 0  # the log's warnings about a declared sensor

    @property
    def exact(self) -> bool:
        return not self.error and self.case.accepts(self.found)

    @property
    def covered(self) -> bool:
        """The injected set is one of the explanations the loop reported as equivalent: each
        effect found replaced by itself or by one of its reported alternatives."""
        if self.error:
            return False
        if self.exact:
            return True
        options = [
            [{e}] + [set(a.split("+")) for a in self.ambiguous.get(e, [])] for e in self.found
        ]
        return (
            any(set().union(*combo) == self.case.expected for combo in itertools.product(*options))
            if options
            else not self.case.expected
        )


def judge(case: Case, js: Mapping[str, Any], seconds: float) -> Outcome:
    """Compare the loop's contract JSON with the case."""
    found = {e["effect"] for e in js["effects_added"]}
    params = {e["effect"]: dict(e["params"]) for e in js["effects_added"]}
    for name, found_params in params.items():
        s = EFFECTS[name].stress if name in EFFECTS else None
        if s is not None and s.comparable is not None:
            params[name] = s.comparable(found_params, RIGS[case.mechanism])
    out = Outcome(
        case, found, params, bool(js["unexplained_residual"]), js["residual_note"], seconds
    )
    out.ambiguous = {
        e["effect"]: list(e["ambiguous_with"])
        for e in js["effects_added"]
        if e.get("ambiguous_with")
    }
    if case.accepts(found):
        for e, want in expected_params(case).items():
            for k, v in want.items():
                got = params.get(e, {}).get(k)
                if got is not None and v != 0:
                    out.param_errors[f"{e}.{k}"] = abs(got - v) / abs(v)
    return out


def truth_ambiguities(case: Case, log) -> dict[str, list[str]]:
    """Whether the injected set itself is ambiguous on its log, independently of what the loop
    selected: the injected effects are fitted (each nonlinear parameter by its own grid search)
    and the same swap test as the loop's (:func:`~..methods.base.ambiguities`) asks whether another
    candidate explains the log as well. A case with an answer here is not identifiable from
    its log alone."""
    from ..methods.base import ambiguities, applies, best_nl
    from ..model.nominal import nominal_context
    from ..model.problem import Problem

    # the injected value of an effect that sets the kinematics (a lever length) rebuilds the model
    lever = next(
        (
            p[EFFECTS[name].rig_params[0]]
            for name, p in case.effects.items()
            if EFFECTS[name].sets_kinematics
        ),
        None,
    )
    ctxs = [nominal_context(log, lever)]
    mech = ctxs[0].mechanism
    out: dict[str, list[str]] = {}
    for channel in ("position", "torque"):
        prob = Problem(ctxs, channel)
        if not prob.ctxs:
            continue
        pool = [
            e
            for e in EFFECTS.values()
            if e.channel == channel and e.applies(mech) and not e.nuisance and applies(e, prob)
        ]
        injected = [e for e in pool if e.name in case.effects]
        truth = _fit_truth(prob, injected, lever)
        if not truth or any(e.nonlinear is not None and nl is None for e, nl in truth):
            continue
        zero = np.zeros_like(prob.y)
        tried = [
            (e, lever if e.sets_kinematics else best_nl(prob, e, None, zero))
            for e in pool
            if e.name not in case.effects
        ]
        tried = [(e, nl) for e, nl in tried if e.nonlinear is None or nl is not None]
        out.update(ambiguities(prob, truth, tried))
        out.update(_undetectable(prob, truth))
    return out


def _fit_truth(prob, injected, lever):
    """The injected effects with their nonlinear parameters found on the training blocks, each
    with the other injected effects fitted alongside, twice round (alone, a Stribeck speed sought
    while the Coulomb level is unexplained lands on the grid's edge, and the case could not be
    judged at all)."""
    from ..methods.base import assemble, best_nl

    known: dict[str, float | None] = {}
    for _ in range(2):
        for eff in injected:
            if eff.nonlinear is None:
                continue
            if eff.sets_kinematics:
                known[eff.name] = lever
                continue
            others = [(e, known.get(e.name)) for e in injected if e.name != eff.name]
            others = [(e, v) for e, v in others if e.nonlinear is None or v is not None]
            known[eff.name] = best_nl(prob, eff, *assemble(prob, others))
    return [(e, known.get(e.name) if e.nonlinear is not None else None) for e in injected]


def _undetectable(prob, truth) -> dict[str, list[str]]:
    """Injected effects that the log cannot show: left out of the injected set, the held-out
    error grows by less than the loop's acceptance thresholds (``MIN_GAIN`` of the squared error,
    half the sensor floor in RMS), say a Stribeck curve that lives below the speeds the log keeps
    (standstill and reversals are left out)."""
    from ..methods.base import MIN_GAIN, assemble

    n = prob.n_eval
    full = prob.cv_sse(*assemble(prob, truth))
    out = {}
    for i, (eff, _nl) in enumerate(truth):
        rest = truth[:i] + truth[i + 1 :]
        without = prob.cv_sse(*assemble(prob, rest))
        gain = 1 - full / without if without > 0 else 0.0
        drop = math.sqrt(without / n) - math.sqrt(full / n)
        if gain < MIN_GAIN or drop < 0.5 * prob.residual_floor:
            out[eff.name] = ["(undetectable on this log)"]
    return out


def score(outcomes: Sequence[Outcome]) -> dict[str, Any]:
    """Confusion table per effect, exact-set accuracy, parameter errors and the flags."""
    ok = [o for o in outcomes if not o.error]
    table = _per_effect(ok)
    exact = [o for o in ok if o.exact]
    # parameters are compared where every injected effect is in the library's form: with one in
    # another form, how correlated terms share the curve is the model's choice, not the truth's
    # (a Coulomb level takes part of a |y'|^0.5 joint friction)
    compared = [o for o in exact if not o.case.alternative_forms]
    errs = [v for o in compared for v in o.param_errors.values()]
    within = sum(1 for o in compared if all(v <= 0.10 for v in o.param_errors.values()))
    ambiguous = [o for o in ok if o.ambiguous]
    identifiable = [o for o in ok if not o.truth_ambiguous]
    not_identifiable = [o for o in ok if o.truth_ambiguous]
    undetectable = [o for o in not_identifiable if _only_undetectable(o)]
    swap_ambiguous = [o for o in not_identifiable if not _only_undetectable(o)]
    disturbed = [o for o in ok if o.case.unexplained]
    clean = [o for o in ok if not o.case.unexplained]
    return {
        "cases": len(outcomes),
        "errors": len(outcomes) - len(ok),
        "exact_sets": len(exact),
        "exact_share": len(exact) / len(ok) if ok else None,
        "exact_share_standard_forms": _share(
            [o for o in ok if not o.case.alternative_forms], lambda o: o.exact
        ),
        "identifiable_exact": _share(identifiable, lambda o: o.exact),
        "identifiable_exact_or_reported_ambiguous": _share(identifiable, lambda o: o.covered),
        "not_identifiable_reported_ambiguous_or_exact": _share(
            not_identifiable, lambda o: bool(o.ambiguous) or o.exact
        ),
        "not_identifiable_covered": _share(not_identifiable, lambda o: o.covered),
        # of those, the cases where another candidate explains the log as well (the swap test):
        # the loop should say so, or find the injected set
        "ambiguous_truth_reported_ambiguous_or_exact": _share(
            swap_ambiguous, lambda o: bool(o.ambiguous) or o.exact
        ),
        # and those where an injected effect leaves no trace the log can show: the loop should
        # find the rest, and not invent something in its place
        "undetectable_rest_exact": _share(
            undetectable, lambda o: o.found in (o.case.expected - _hidden(o), o.case.expected)
        ),
        "exact_or_reported_ambiguous": _share(ok, lambda o: o.covered),
        "wrong_and_not_reported_ambiguous": _share(ok, lambda o: not o.covered),
        "ambiguity_reported": _share(ok, lambda o: bool(o.ambiguous)),
        "ambiguity_reported_when_exact": _share(ambiguous, lambda o: o.exact),
        "unambiguous_answers_exact": _share([o for o in ok if not o.ambiguous], lambda o: o.exact),
        "exact_with_params_within_10pct": within,
        "exact_sets_params_compared": len(compared),
        "param_error_median": float(np.median(errs)) if errs else None,
        "param_error_p90": float(np.quantile(errs, 0.9)) if errs else None,
        "flagged_when_disturbed": _share(disturbed, lambda o: o.unexplained),
        "flagged_when_clean": _share(clean, lambda o: o.unexplained),
        "per_effect": table,
        "by_experiment": {
            x: _share([o for o in ok if o.case.experiment == x], lambda o: o.exact)
            for x in EXPERIMENTS
        },
        "by_mechanism": {
            m: _share([o for o in ok if o.case.mechanism == m], lambda o: o.exact) for m in RIGS
        },
        "by_sensors": {
            v: _by_sensors([o for o in ok if o.case.sensors == v]) for v in SENSOR_VARIANTS
        },
        "delay_by_samples": _delay_by_samples(ok),
    }


def _per_effect(ok: Sequence[Outcome]) -> dict[str, dict[str, Any]]:
    """Per effect: injected, found, missed, false positives, recall, precision and the
    false-positive rate (over the cases whose right answers do not hold it)."""
    names = sorted({e for o in ok for e in o.case.expected | o.found})
    table = {}
    for e in names:
        tp = sum(1 for o in ok if e in o.case.required and e in o.found)
        fn = sum(1 for o in ok if e in o.case.required and e not in o.found)
        fp = sum(1 for o in ok if e not in o.case.allowed and e in o.found)
        negatives = sum(1 for o in ok if e not in o.case.allowed)
        table[e] = {
            "injected": tp + fn,
            "found": tp,
            "missed": fn,
            "false_positives": fp,
            "recall": tp / (tp + fn) if tp + fn else None,
            "precision": tp / (tp + fp) if tp + fp else None,
            "false_positive_rate": fp / negatives if negatives else None,
        }
    return table


def _by_sensors(items: Sequence[Outcome]) -> dict[str, Any]:
    identifiable = [o for o in items if not o.truth_ambiguous]
    return {
        "n": len(items),
        "exact": _share(items, lambda o: o.exact)["share"],
        "identifiable_n": len(identifiable),
        "identifiable_exact": _share(identifiable, lambda o: o.exact)["share"],
        "warned": _share(items, lambda o: o.sensor_warnings > 0)["share"],
        "highest_false_positive_rate": _worst_fp(items),
    }


def _worst_fp(items: Sequence[Outcome]) -> float | None:
    rates = [r["false_positive_rate"] for r in _per_effect(items).values()]
    rates = [r for r in rates if r is not None]
    return max(rates) if rates else None


def _delay_by_samples(ok: Sequence[Outcome]) -> dict[str, Any]:
    """The dead time's recall by its length in sample periods (the effect that delays the
    prediction, its first rig parameter a time [s])."""
    dead = [e for e in EFFECTS.values() if e.delays_prediction]
    out = {}
    for lo, hi in DELAY_BINS:
        items = [
            (o, e)
            for o in ok
            for e in dead
            if e.name in o.case.required
            and lo <= o.case.effects[e.name][e.rig_params[0]] / SAMPLE_S < hi + 1e-9
        ]
        out[f"{lo:g}-{hi:g}"] = {
            "n": len(items),
            "share": (sum(e.name in o.found for o, e in items) / len(items)) if items else None,
        }
    return out


def effect_to_noise(outcomes: Sequence[Outcome]) -> dict[str, Any]:
    """The effect-to-noise study's answers (:mod:`.effect_to_noise`) by target ratio: the share
    of cases that found the effect, found exactly it, and found something else too, overall, per
    effect and per mechanism; and the share found at 1.5 times the noise or more."""
    ok = [o for o in outcomes if not o.error]
    on = [o for o in ok if _on_target(o)]
    ratios = sorted({float(o.case.study["target_ratio"]) for o in ok})

    def row(items):
        return {
            "n": len(items),
            "found": _share(items, _found_it)["share"],
            "exact": _share(items, lambda o: o.exact)["share"],
            "with_false_positive": _share(items, lambda o: bool(o.found - o.case.allowed))["share"],
        }

    def by_ratio(items):
        return {r: row([o for o in items if o.case.study["target_ratio"] == r]) for r in ratios}

    effects = sorted({e for o in ok for e in o.case.effects})
    strong = [o for o in on if o.case.study["target_ratio"] >= 1.5]
    return {
        "cases": len(outcomes),
        "errors": len(outcomes) - len(ok),
        "off_target": len(ok) - len(on),
        "by_ratio": by_ratio(on),
        "by_effect": {e: by_ratio([o for o in on if e in o.case.effects]) for e in effects},
        "by_mechanism": {m: by_ratio([o for o in on if o.case.mechanism == m]) for m in RIGS},
        "found_at_1_5_or_more": _share(strong, _found_it),
        "measured_ratio": {
            r: [
                float(np.min(v)) if v else None,
                float(np.max(v)) if v else None,
            ]
            for r in ratios
            for v in [
                [o.case.study["effect_to_noise"] for o in on if o.case.study["target_ratio"] == r]
            ]
        },
    }


def _found_it(o: Outcome) -> bool:
    return o.case.required <= o.found


def _on_target(o: Outcome) -> bool:
    r, t = o.case.study.get("effect_to_noise", 0.0), o.case.study["target_ratio"]
    return abs(r / t - 1.0) <= ON_TARGET


def _hidden(o: Outcome) -> set[str]:
    return {e for e, v in o.truth_ambiguous.items() if v == ["(undetectable on this log)"]}


def _only_undetectable(o: Outcome) -> bool:
    return all(v == ["(undetectable on this log)"] for v in o.truth_ambiguous.values())


def _share(items, pred):
    return {
        "n": len(items),
        "share": (sum(1 for o in items if pred(o)) / len(items)) if items else None,
    }
