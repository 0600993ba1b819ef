"""Optuna adapters: the ways a trial picks a point, all scored by :class:`~.problem.Problem`.

Every method but ``plain`` gets the structure the problem has: the coupling follows from the
motor, and the spring set is separable (its cheapest feasible set, :mod:`.springs`, solved once).

- ``nlp`` (the default): TPE chooses the parts and a weight ``theta``; the lever geometry comes
  from the CasADi/IPOPT NLP (:mod:`.geometry_nlp`) at that weight. Each trial costs tens of
  model evaluations, but each one finds a feasible geometry for its parts where there is one: in
  a few dozen trials it finds designs of a thin feasible region (the Scott-Russell's).
- ``tpe``: Optuna's TPE sampler chooses the mechanism, motor, screw, lever length and lowest seat
  height (multivariate, with the constraint), one model evaluation a trial.
- ``nsga2``: the same variables chosen by Optuna's NSGA-II (with the constraint).
- ``random``: the same variables as ``tpe``, drawn by Optuna's random sampler.
- ``plain``: TPE chooses every variable itself, coupling and spring geometry included (no
  subproblems; what a search that ignores the structure gets).

``benchmarks/bench_search.py`` compares them on equal terms: over budgets of a thousand trials and
more, ``tpe`` and ``nsga2`` reach better fronts than ``nlp`` at equal evaluations and wall time
(README).

Trials are multi-objective (the directions of :data:`~.problem.DIRECTIONS`) with one constraint
value, the worst normalized check (feasible when ``<= 0``), and record the point, the objectives,
the feasibility, the binding constraints and the number of model evaluations as user attributes.
"""

from __future__ import annotations

import math
import os
from typing import Any

import optuna

from .geometry_nlp import GeometryNLP
from .polish import polish
from .problem import DIRECTIONS, OBJECTIVES, REFERENCE_POINT, Outcome, Problem, objective_names
from .space import ARM_RANGE_M, COILS_RANGE, SPRING_INDEX_RANGE, Point
from .springs import SpringSolution

METHODS = ("nlp", "tpe", "nsga2", "random", "plain")
DEFAULT_METHOD = "nlp"
METHOD_LABELS = {  # what each method is, in a person's words (the Search page's choice)
    "nlp": "nlp: TPE on the parts, CasADi/IPOPT geometry (feasible designs in few trials)",
    "tpe": "tpe: TPE on parts and geometry (better fronts over a thousand trials and more)",
    "nsga2": "nsga2: NSGA-II on parts and geometry (as tpe; the Kempe's best in the benchmark)",
    "random": "random: parts and geometry drawn at random (a baseline)",
    "plain": "plain: TPE on every variable, springs included (no subproblems; a baseline)",
}


# the trial's one constraint (Optuna's ``Trial.set_constraint``): the worst normalized check,
# feasible when <= 0; a trial that never ran (pruned) gets NOT_RUN
CONSTRAINT = "worst_check"
NOT_RUN = 1e3


def make_sampler(method: str, seed: int) -> optuna.samplers.BaseSampler:
    if method == "random":
        return optuna.samplers.RandomSampler(seed=seed)
    if method == "nsga2":
        return optuna.samplers.NSGAIISampler(seed=seed)
    return optuna.samplers.TPESampler(seed=seed, multivariate=True, n_startup_trials=20)


class TrialObjective:
    """The Optuna objective of one method; counts the model evaluations it spends."""

    def __init__(self, problem: Problem, method: str):
        """Every method but ``plain`` gets the coupling that follows from its motor and the
        cheapest feasible spring set, and samples only the mechanism, motor, screw, lever length
        and seat height (or, ``nlp``, the parts and the NLP's weight)."""
        if method not in METHODS:
            raise ValueError(f"unknown method {method!r} (valid: {', '.join(METHODS)})")
        self.problem, self.method = problem, method
        self.subproblems = method != "plain"
        self.space = problem.space
        self._nlps: dict[str, GeometryNLP] = {}
        self._cheapest: SpringSolution | None = None
        self.n_model_evaluations = 0

    def nlp(self, mechanism: str) -> GeometryNLP:
        if mechanism not in self._nlps:
            self._nlps[mechanism] = GeometryNLP(self.space, mechanism, self.problem.duty.reduced())
        return self._nlps[mechanism]

    def coupling_for(self, motor: str) -> str:
        """The coupling a motor needs: the lowest inertia (then torque) that carries its max
        torque."""
        cats = self.space.catalogs
        m_max = cats["servomotors"][motor]["max_torque_Nm"]
        ok = [c for c in self.space.couplings if cats["couplings"][c]["rated_torque_Nm"] >= m_max]
        pool = ok or list(self.space.couplings)
        return min(
            pool,
            key=lambda c: (
                cats["couplings"][c]["inertia_kg_m2"],
                cats["couplings"][c]["rated_torque_Nm"],
            ),
        )

    def cheapest_spring(self) -> SpringSolution:
        """The cheapest feasible spring set (the spring subproblem is separable; solved once)."""
        if self._cheapest is None:
            from .exhaustive import cheapest_spring

            self._cheapest = cheapest_spring(self.problem)
        return self._cheapest

    def with_subproblems(self, mech, motor, screw, lever_length_m, seat_height_low_m) -> Point:
        """A point whose coupling follows from its motor and whose spring set is the cheapest
        feasible one (the separable subproblems, solved once)."""
        s = self.cheapest_spring()
        return Point(
            mech,
            motor,
            screw,
            self.coupling_for(motor),
            s.wire,
            s.count,
            lever_length_m,
            seat_height_low_m,
            s.active_coils,
            s.coil_diameter_m,
            s.arm_length_m,
        )

    def suggest(self, trial: optuna.Trial) -> Point:
        sp = self.space
        mech = trial.suggest_categorical("mechanism", list(sp.mechanisms))
        motor = trial.suggest_categorical("motor", list(sp.motors))
        screw = trial.suggest_categorical("ball_screw", list(sp.screws))
        tpl = sp.templates[mech].geometry
        if self.method == "nlp":
            # the structure the NLP method exploits: the coupling follows from the motor, and the
            # spring set is separable (its cheapest feasible set, solved once)
            theta = trial.suggest_float("theta", 0.0, 1.0)
            pt = self.with_subproblems(
                mech, motor, screw, tpl.lever_length_m, tpl.seat_height_low_m
            )
            nlp = self.nlp(mech)
            n0 = nlp.n_evaluations
            geo = nlp.solve(pt, theta)
            self.n_model_evaluations += nlp.n_evaluations - n0
            return pt.with_(
                lever_length_m=geo.lever_length_m, seat_height_low_m=geo.seat_height_low_m
            )
        lo, hi = sp.lever_bounds_m(mech)
        if self.subproblems:
            L = trial.suggest_float(f"{mech}.lever_length_m", lo, hi)
            y = trial.suggest_float("seat_height_low_m", *sp.seat_height_low_bounds_m())
            return self.with_subproblems(mech, motor, screw, L, y)
        coupling = trial.suggest_categorical("coupling", list(sp.couplings))
        wire = trial.suggest_categorical("spring_wire", list(sp.wires))
        count = trial.suggest_categorical("spring_count", list(sp.spring_counts))
        L = trial.suggest_float(f"{mech}.lever_length_m", lo, hi)
        y_lo, y_hi = sp.seat_height_low_bounds_m()
        y = trial.suggest_float("seat_height_low_m", y_lo, y_hi)
        d = sp.wire_diameter_m(wire)
        coils = trial.suggest_float("active_coils", *COILS_RANGE)
        index = trial.suggest_float("spring_index", *SPRING_INDEX_RANGE)
        arm = trial.suggest_float("arm_length_m", *ARM_RANGE_M)
        return Point(mech, motor, screw, coupling, wire, count, L, y, coils, index * d, arm)

    def __call__(self, trial: optuna.Trial):
        n0 = self.n_model_evaluations
        try:
            pt = self.suggest(trial)
            out = self.problem.evaluate(pt)
        except Exception as exc:  # the trial fails; the study's trial table says why
            trial.set_user_attr("error", f"{type(exc).__name__}: {exc}"[:300])
            raise
        self.n_model_evaluations += 1
        record(trial, out, self.n_model_evaluations - n0)
        names = self.problem.objectives
        if out.error:
            return tuple(REFERENCE_POINT[k] for k in names)
        return tuple(out.objectives[k] for k in names)


def record(trial: optuna.Trial, out: Outcome, n_evaluations: int) -> None:
    """Store what a front needs on the trial: point, objectives, feasibility, violation, and the
    model evaluations the trial spent (inner NLP included); and its constraint, which the
    samplers read."""
    attrs = trial_attrs(out, n_evaluations)
    for key, value in attrs.items():
        trial.set_user_attr(key, value)
    trial.set_constraint(CONSTRAINT, attrs["constraints"][0])


def trial_attrs(out: Outcome, n_evaluations: int) -> dict[str, Any]:
    """The user attributes :func:`record` stores for an outcome."""
    worst = max(out.constraints.values()) if out.constraints else NOT_RUN
    if out.feasible:  # within the feasibility tolerance: feasible for the samplers too
        worst = min(worst, 0.0)
    return {
        "constraints": [float(worst if math.isfinite(worst) else NOT_RUN)],
        "point": out.point.as_dict(),
        "objectives": {k: _finite(v) for k, v in out.objectives.items()},
        "feasible": bool(out.feasible),
        "violation": _finite(out.violation),
        "binding": out.binding()[:5],
        "margins": {k: _finite(-v) for k, v in out.constraints.items()},
        "error": out.error,
        "model_evaluations": int(n_evaluations),
        "worker": os.getpid(),
        **(
            {"ride": {k: _finite(v) for k, v in out.extra["ride"].items()}}
            if "ride" in out.extra
            else {}
        ),
    }


def outcome_of(trial: optuna.trial.FrozenTrial) -> Outcome:
    """A recorded trial's outcome again (point, objectives, constraints), without re-evaluating."""
    a = trial.user_attrs
    cons = {k: (float("inf") if v is None else -float(v)) for k, v in a.get("margins", {}).items()}
    objectives = {k: (float("nan") if v is None else v) for k, v in a["objectives"].items()}
    return Outcome(Point(**a["point"]), objectives, cons, None, a.get("error") or "")


def add_polish_trial(study: optuna.Study, out: Outcome) -> None:
    """Add a polish neighbour to the study as a complete trial (tagged ``polish``, no sampled
    parameters) so that the front, ``pareto`` and ``export`` treat it as any trial."""
    attrs = {**trial_attrs(out, 1), "polish": True}
    study.add_trial(
        optuna.trial.create_trial(
            values=[out.objectives[k] for k in objective_names(out.objectives)],
            user_attrs=attrs,
            constraints={CONSTRAINT: attrs["constraints"][0]},
            state=optuna.trial.TrialState.COMPLETE,
        )
    )


def _finite(v: Any):
    v = float(v)
    return v if math.isfinite(v) else None


def directions(names: tuple[str, ...] = OBJECTIVES) -> list[str]:
    return [DIRECTIONS[k] for k in names]


def polish_study(study: optuna.Study, problem: Problem) -> int:
    """The local polish (:mod:`.polish`) on a study's trials: the neighbours that end on a front
    are added as trials tagged ``polish``, and every evaluation it made is counted in the study's
    ``polish_evaluations``; returns how many trials it added."""
    done = study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))
    n0 = problem.n_evaluations
    new = polish(problem, [outcome_of(t) for t in done if "point" in t.user_attrs])
    spent = problem.n_evaluations - n0 - len(new)  # the added trials count one each already
    study.set_user_attr("polish_evaluations", study.user_attrs.get("polish_evaluations", 0) + spent)
    for out in new:
        add_polish_trial(study, out)
    return len(new)
