"""The local polish after a study: no reported front design may be beaten by changing one part.

A search samples; nothing tells it that a front design with one catalogue part swapped (the next
ball screw, another spring wire) would be lighter, cheaper and as fast. The polish evaluates every
one-step neighbour of every front design, per mechanism, through the same :class:`~.problem.Problem`
the search scores with, and repeats on the front that results until no front design is dominated by
a feasible neighbour.

A one-step neighbour of a point has exactly one catalogue choice changed (motor, ball screw,
coupling, spring wire or spring count) and everything else held: the geometry and the spring's
coils, coil diameter and arm. The mechanism is not a part of a neighbour (each mechanism has its
own front).
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np

from .pareto import nondominated_mask
from .problem import Outcome, Problem, to_minimization
from .space import Point

# the catalogue choices a neighbour may change, and where the space lists their options
PART_FIELDS = {
    "motor": "motors",
    "ball_screw": "screws",
    "coupling": "couplings",
    "spring_wire": "wires",
    "spring_count": "spring_counts",
}
MAX_ROUNDS = 20


def design_key(point: dict[str, Any]) -> tuple:
    """What makes two points the same design: their parts and their geometry to 9 significant
    digits (an NLP re-solved from another start lands within round-off of the same optimum).

    Parameters
    ----------
    point : dict
        :meth:`Point.as_dict` (SI).

    Returns
    -------
    tuple
        A hashable key.
    """
    return tuple(
        (k, float(f"{v:.9g}") if isinstance(v, float) else v) for k, v in sorted(point.items())
    )


def _key(pt: Point) -> tuple:
    """The polish's own key: the exact point. Its claim is about the exact neighbour of each
    front design; a recorded trial within round-off of that neighbour (the same
    :func:`design_key`) does not stand in for it, as its objectives may differ in the last digits
    just enough not to dominate a design the exact neighbour dominates."""
    return tuple(sorted(pt.as_dict().items()))


def neighbours(problem: Problem, pt: Point) -> list[Point]:
    """Every one-step neighbour of ``pt`` (one catalogue choice changed).

    Parameters
    ----------
    problem : Problem
        The study's problem (its space lists the options).
    pt : Point
        A design point.

    Returns
    -------
    list of Point
        The neighbours, in the space's order of options.
    """
    out = []
    for field, options in PART_FIELDS.items():
        for option in getattr(problem.space, options):
            if option != getattr(pt, field):
                out.append(pt.with_(**{field: option}))
    return out


def front_of(outcomes: Iterable[Outcome]) -> list[Outcome]:
    """The feasible, non-dominated outcomes, one per mechanism's own front."""
    out: list[Outcome] = []
    feasible = [o for o in outcomes if o.feasible]
    for mech in sorted({o.point.mechanism for o in feasible}):
        mine = [o for o in feasible if o.point.mechanism == mech]
        keep = nondominated_mask(np.array([to_minimization(o.objectives) for o in mine]))
        out += [o for o, k in zip(mine, keep) if k]
    return out


def polish(problem: Problem, outcomes: list[Outcome]) -> list[Outcome]:
    """Evaluate one-step neighbours of the per-mechanism fronts until none dominates a front
    design.

    Parameters
    ----------
    problem : Problem
        The study's problem (the same evaluation the search used).
    outcomes : list of Outcome
        The study's evaluated points (feasible or not).

    Returns
    -------
    list of Outcome
        The neighbours that were evaluated and are feasible and on a front at the end (what the
        study should add to its trials).
    """
    seen: dict[tuple, Outcome] = {}
    for o in outcomes:
        seen.setdefault(_key(o.point), o)
    polished: set[tuple] = set()
    added: dict[tuple, Outcome] = {}
    for _ in range(MAX_ROUNDS):
        front = front_of(seen.values())
        todo = [o for o in front if _key(o.point) not in polished]
        if not todo:
            break
        for o in todo:
            polished.add(_key(o.point))
            for nb in neighbours(problem, o.point):
                if _key(nb) not in seen:
                    seen[_key(nb)] = added[_key(nb)] = problem.evaluate(nb)
    final = {_key(o.point) for o in front_of(seen.values())}
    return [o for k, o in added.items() if k in final]
