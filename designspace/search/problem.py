"""The search problem: objectives and normalized constraints of a point, apart from any algorithm.

Every solver (Optuna with the inner NLP, plain Optuna, random search, exhaustive enumeration) asks
this module. A point is turned into a design file and evaluated by
:func:`designspace.design.evaluate.evaluate`, the same function as ``designspace evaluate``; the
constraints are that evaluation's required checks, normalized so that ``g <= 0`` is feasible, and
the objectives are computed from its envelope:

- ``moving_mass_kg`` (minimise): actuator and carrier inertia referred to the seat, the largest
  over the stroke (the bracket of Eq. 9 times ``r^2``) [kg];
- ``cost_index`` (minimise): the documented proxy of ``catalogs/cost_index.yaml`` (estimated) [1];
- ``accel_margin`` (maximise): the lowest seat acceleration at max torque over the stroke divided
  by the required one [1];
- ``comfort_wk_m_s2`` (minimise): the design's own ride (:mod:`designspace.ride.own_ride`), the
  ISO 2631 Wk-weighted RMS seat acceleration with its actuator on the requirements' road [m/s^2];
  the ideal actuator's figure is its bound (not a strict one: a reflected inertia on the stroke
  is an inerter that the controller is designed with, and rides up to about 0.2 % below it).

A study optimises one objective set of :data:`OBJECTIVE_SETS`: ``drive`` (the first three, the
default) or ``comfort`` (comfort, cost and moving mass).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..catalogs import Catalogs
from ..design.checks import CheckSpec, normalized
from ..design.drive_checks import DUTY_STROKE_CHECK
from ..design.duty import DutyCycle, duty_from_requirements
from ..design.evaluate import Check, Evaluation, evaluate
from ..design.schema import Design, Requirements
from ..errors import DesignspaceError
from .space import DesignSpace, Point

OBJECTIVE_SETS = {
    "drive": ("moving_mass_kg", "cost_index", "accel_margin"),
    "comfort": ("comfort_wk_m_s2", "cost_index", "moving_mass_kg"),
}
OBJECTIVES = OBJECTIVE_SETS["drive"]
DIRECTIONS = {
    "moving_mass_kg": "minimize",
    "cost_index": "minimize",
    "accel_margin": "maximize",
    "comfort_wk_m_s2": "minimize",
}
LABELS = {
    "moving_mass_kg": "moving mass referred to the seat [kg]",
    "cost_index": "cost index [-] (estimated; the paper's 750 W motor costs 1)",
    "accel_margin": "acceleration margin (lowest a_max / required) [-]",
    "comfort_wk_m_s2": "own ride: Wk-weighted RMS seat acceleration [m/s^2]",
}
# the same, short, where space is tight (a 3-D figure's axes), with each objective's unit
SHORT_LABELS = {
    "moving_mass_kg": "moving mass [kg]",
    "cost_index": "cost index [-]",
    "accel_margin": "acceleration margin [-]",
    "comfort_wk_m_s2": "Wk RMS [m/s^2]",
}
UNITS = {"moving_mass_kg": "kg", "cost_index": "", "accel_margin": "", "comfort_wk_m_s2": "m/s^2"}
# hypervolume reference point in the objectives' own units: worse than any design worth keeping
REFERENCE_POINT = {
    "moving_mass_kg": 300.0,
    "cost_index": 6.0,
    "accel_margin": 0.0,
    "comfort_wk_m_s2": 1.0,  # a seat locked to the car's body rides at about 0.4 on class C
}


# the own-ride figures a comfort trial records; its duty cycle, reduced to this many samples
RIDE_KEYS = ("wk_rms_m_s2", "saturation_fraction", "peak_stroke_m", "loop_spectral_radius")
OWN_DUTY_SAMPLES = 400


def objective_set(name: str) -> tuple[str, ...]:
    """The objectives of a set of :data:`OBJECTIVE_SETS`, by its name."""
    try:
        return OBJECTIVE_SETS[name]
    except KeyError:
        raise DesignspaceError(
            f"objectives {name!r}: not one of {', '.join(OBJECTIVE_SETS)}"
        ) from None


def objective_names(objectives: Mapping[str, Any]) -> tuple[str, ...]:
    """The objective set whose names a record's objectives carry (in the set's order)."""
    keys = set(objectives)
    for names in OBJECTIVE_SETS.values():
        if keys == set(names):
            return names
    raise DesignspaceError(f"objectives {sorted(keys)}: not an objective set")


def check_constraint(check: Check) -> float:
    """A check as one normalized constraint (worst point), feasible when ``<= 0``."""
    v, lim = check.value, check.limit
    if isinstance(v, float) and math.isnan(v):
        return 1.0  # a required check failed for want of catalogue data
    if check.comparison == "<=":
        return v / lim - 1 if lim != 0 else v
    if check.comparison == ">=":
        return 1 - v / lim if lim != 0 else -v
    lo, hi = lim
    return max(1 - v / lo, v / hi - 1)


def spec_constraint(spec: CheckSpec):
    """A check before reduction as one normalized constraint: the worst of its points."""
    gs = [np.asarray(g, dtype=float) for g in normalized(spec)]
    worst = [np.max(g, axis=-1) if spec.reduce else g for g in gs]
    out = worst[0]
    for w in worst[1:]:
        out = np.maximum(out, w)
    return out


@dataclass
class Outcome:
    """A point's objectives (in their own directions), constraints and the evaluation behind
    them."""

    point: Point
    objectives: dict[str, float]
    constraints: dict[str, float]
    evaluation: Evaluation | None = None
    error: str = ""
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def feasible(self) -> bool:
        return not self.error and all(g <= 1e-9 for g in self.constraints.values())

    @property
    def violation(self) -> float:
        """Total normalized violation (0 when feasible)."""
        if self.error:
            return float("inf")
        return float(sum(max(g, 0.0) for g in self.constraints.values()))

    def binding(self, tol: float = 0.02) -> list[str]:
        """Constraints that are violated or within ``tol`` of their limit."""
        return [k for k, g in sorted(self.constraints.items(), key=lambda kv: -kv[1]) if g > -tol]

    def minimization_vector(self) -> np.ndarray:
        return to_minimization(self.objectives)


def to_minimization(
    objectives: Mapping[str, float], names: tuple[str, ...] | None = None
) -> np.ndarray:
    """Objectives as a vector to minimise, in their set's order (``names``: the set; the one
    whose names ``objectives`` carries when omitted)."""
    names = names or objective_names(objectives)
    return np.array(
        [objectives[k] if DIRECTIONS[k] == "minimize" else -objectives[k] for k in names]
    )


def reference_vector(names: tuple[str, ...] = OBJECTIVES) -> np.ndarray:
    return to_minimization(REFERENCE_POINT, names)


class Problem:
    """Objectives and constraints of the points of a :class:`DesignSpace`."""

    def __init__(
        self,
        space: DesignSpace,
        duty: DutyCycle | None = None,
        objectives: tuple[str, ...] = OBJECTIVES,
    ):
        self.space = space
        self.requirements: Requirements = space.requirements
        self.duty = duty if duty is not None else duty_from_requirements(self.requirements)
        self.objectives = tuple(objectives)
        self.n_evaluations = 0
        self._comfort = None
        if "comfort_wk_m_s2" in self.objectives:
            from ..ride.own_ride import comfort_setting

            self._comfort = comfort_setting(self.requirements)

    def objectives_from(
        self, pt: Point, ev: Evaluation, ride: dict[str, float] | None = None
    ) -> dict[str, float]:
        """The objectives of the set; ``ride``: the design's own ride figures when already
        simulated."""
        env = ev.envelope
        values = {
            "moving_mass_kg": lambda: float(np.max(env["reflected_mass_kg"])),
            "cost_index": lambda: float(
                self.space.cost_index(pt, ev.design.geometry.screw_length_m)
            ),
            "accel_margin": lambda: float(
                np.min(env["accel_max_m_s2"]) / self.requirements.seat_accel_m_s2
            ),
            "comfort_wk_m_s2": lambda: (ride or self.comfort(ev).figures)["wk_rms_m_s2"],
        }
        return {k: values[k]() for k in self.objectives}

    def comfort(self, ev: Evaluation):
        """The design's own ride (:func:`~designspace.ride.own_ride.design_comfort`) under the
        requirements' ride."""
        from ..ride.own_ride import comfort_setting, design_comfort

        setting = self._comfort or comfort_setting(self.requirements)
        return design_comfort(ev.parameters, setting)

    def evaluate(self, pt: Point) -> Outcome:
        """Objectives and normalized constraints of one point (an invalid point: an error, not a
        raise)."""
        self.n_evaluations += 1
        try:
            design = self.space.design(pt, duty=self.duty)
            ev = evaluate(design, self.requirements, self.space.catalogs, duty=self.duty)
        except DesignspaceError as exc:
            return Outcome(pt, {k: float("nan") for k in self.objectives}, {}, None, str(exc))
        cons = {c.name: float(check_constraint(c)) for c in ev.checks if c.severity == "required"}
        ride = None
        if "comfort_wk_m_s2" in self.objectives:
            try:
                ride = self._own_ride(design, ev, cons)
            except DesignspaceError as exc:
                return Outcome(pt, {k: float("nan") for k in self.objectives}, {}, None, str(exc))
        out = Outcome(pt, self.objectives_from(pt, ev, ride), cons, ev)
        out.extra["frequency_high_min_Hz"] = ev.figures["frequency_high_min_Hz"]
        if ride is not None:
            out.extra["ride"] = {k: ride[k] for k in RIDE_KEYS}
        return out

    def _own_ride(self, design: Design, ev: Evaluation, cons: dict[str, float]) -> dict:
        """The design's own ride, and its duty cycle's checks merged into ``cons`` (each check
        the worse of the requirements' duty and the design's own). The own duty's stroke is the
        controller's and the road's, nearly the same for every actuator: it is reported in the
        ride figures (``peak_stroke_m``), not made a constraint no design could meet."""
        comfort = self.comfort(ev)
        own = evaluate(
            design,
            self.requirements,
            self.space.catalogs,
            duty=comfort.duty_cycle().reduced(OWN_DUTY_SAMPLES),
        )
        for c in own.checks:
            if c.severity == "required" and c.name != DUTY_STROKE_CHECK:
                g = float(check_constraint(c))
                cons[c.name] = max(cons.get(c.name, g), g)
        return comfort.figures


def design_objectives(
    design: Design,
    requirements: Requirements,
    catalogs: Catalogs,
    duty: DutyCycle | None = None,
    ev: Evaluation | None = None,
    objectives: tuple[str, ...] = OBJECTIVES,
) -> dict[str, float]:
    """A design's search objectives, by the functions the search scores its points with: the
    design is its own template (its joints, brake and guide count in the cost) and its point is
    :meth:`DesignSpace.paper_point` (the spring wire: the nearest catalogue size).

    Parameters
    ----------
    design : Design
        Any design (a file, an export, the paper's).
    requirements : Requirements
        What it is checked against (the acceleration margin is relative to its seat acceleration).
    catalogs : Catalogs
        The catalogues.
    duty : DutyCycle, optional
        The ride duty cycle of the requirements.
    ev : Evaluation, optional
        The design's evaluation, when already made.
    objectives : tuple of str
        The objective set (:data:`OBJECTIVE_SETS`).

    Returns
    -------
    dict
        ``moving_mass_kg`` [kg], ``cost_index`` [1], ``accel_margin`` [1] (the ``drive`` set),
        or ``comfort_wk_m_s2`` [m/s^2], ``cost_index``, ``moving_mass_kg``.
    """
    space = DesignSpace(catalogs, requirements, (design.mechanism,), {design.mechanism: design})
    problem = Problem(space, duty, objectives)
    if ev is None:
        ev = evaluate(design, requirements, catalogs, duty=problem.duty)
    return problem.objectives_from(space.paper_point(design.mechanism), ev)
