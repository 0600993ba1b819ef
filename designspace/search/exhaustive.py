"""Exhaustive enumeration: every catalogue combination times a fine geometry grid, vectorised.

The ground truth for the bundled catalogues. For each mechanism, motor, ball screw and coupling the
lever length and the lowest seat height run over a grid, and every grid point goes through the same
:func:`~designspace.design.evaluate.envelope` and :func:`~designspace.design.checks.check_specs` as
``evaluate`` (as numpy arrays along the grid). The spring set is separable (it enters the objectives
only through its cost, the constraints through its own checks and, negligibly, Eq. 12's sprung-mass
rate): every grid point takes the cheapest feasible spring set of the catalogue wires and counts
(:func:`~.springs.best_springs`), so the front is exact up to the grid spacing.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..design.checks import check_specs
from ..design.evaluate import envelope, resolve
from ..errors import DesignspaceError
from ..models.mechanisms import get_mechanism
from .problem import Problem, spec_constraint
from .space import Point
from .springs import SpringSolution, best_springs


@dataclass
class ExhaustiveResult:
    F: np.ndarray  # objectives of the feasible points, in OBJECTIVES order (own directions)
    points: list[Point]
    n_evaluations: int
    n_feasible: int
    wall_s: float
    spring: SpringSolution


def _column(a) -> np.ndarray:
    """A grid of values as a column, the shape envelope() broadcasts against the stroke."""
    return np.asarray(a, dtype=float)[:, None]


def cheapest_spring(problem: Problem) -> SpringSolution:
    """The feasible spring set (wire, count, geometry) with the lowest cost-index share."""
    c = problem.space.cost["spring"]
    feas = [s for s in best_springs(problem.space) if s.feasible]
    if not feas:
        raise DesignspaceError("no spring set of the catalogue wires meets the spring checks")
    return min(feas, key=lambda s: c["per_spring"] * s.count + c["per_wire_kg"] * s.wire_mass_kg)


def enumerate_designs(
    problem: Problem,
    n_lever: int = 24,
    n_height: int = 12,
    progress: Callable[[int, int], None] | None = None,
) -> ExhaustiveResult:
    """All combinations on an ``n_lever`` x ``n_height`` geometry grid; returns the feasible
    points."""
    t0 = time.perf_counter()
    space, req = problem.space, problem.requirements
    spring = cheapest_spring(problem)
    combos = [
        (m, mo, s, c)
        for m in space.mechanisms
        for s in space.screws
        for c in space.couplings
        for mo in space.motors
    ]
    y_lo, y_hi = space.seat_height_low_bounds_m()
    ys = np.linspace(y_lo, y_hi, n_height)
    F_all, pts, n_eval = [], [], 0
    for k, (mech, motor, screw, coupling) in enumerate(combos):
        l_lo, l_hi = space.lever_bounds_m(mech)
        Ls = np.linspace(l_lo, l_hi, n_lever)
        LL, YY = np.meshgrid(Ls, ys, indexing="ij")
        LL, YY = LL.ravel(), YY.ravel()
        ok = LL > get_mechanism(mech).lever_length_min_m(YY + req.stroke_m)
        LL, YY = LL[ok], YY[ok]
        if LL.size == 0:
            continue
        base_pt = Point(
            mech,
            motor,
            screw,
            coupling,
            spring.wire,
            spring.count,
            float(LL[0]),
            float(YY[0]),
            spring.active_coils,
            spring.coil_diameter_m,
            spring.arm_length_m,
        )
        p = resolve(space.design(base_pt), space.catalogs).as_dict()
        threaded, total = space.screw_lengths_m(mech, LL, YY, screw)
        j_per_len = space.catalogs["ball_screws"][screw]["inertia_per_length_kg_m2_per_m"]
        p.update(
            lever_length_m=_column(LL),
            seat_height_low_m=_column(YY),
            seat_height_high_m=_column(YY + req.stroke_m),
            screw_threaded_length_m=_column(threaded),
            screw_length_m=_column(total),
            screw_inertia_kg_m2=_column(j_per_len * total),
        )
        # the levers sized for every grid point's loads, as the scalar path does (space.design)
        p = space.sized_levers(mech, p, envelope(p, req), problem.duty)
        env = envelope(p, req)
        specs = [s for s in check_specs(p, env, req, problem.duty) if s.severity == "required"]
        # a check of the parts alone is one number: broadcast it over the grid
        G = np.column_stack(
            [np.broadcast_to(np.ravel(spec_constraint(s)), LL.shape) for s in specs]
        )
        n_eval += LL.size
        feas = np.all(np.nan_to_num(G, nan=-1.0) <= 1e-9, axis=1)
        if feas.any():
            mass = np.max(env["reflected_mass_kg"], axis=-1)[feas]
            margin = (np.min(env["accel_max_m_s2"], axis=-1) / req.seat_accel_m_s2)[feas]
            cost = space.cost_index(base_pt, np.asarray(total)[feas])  # vectorised over the grid
            F_all.append(np.column_stack([mass, cost, margin]))
            pts += [
                base_pt.with_(lever_length_m=float(a), seat_height_low_m=float(b))
                for a, b in zip(LL[feas], YY[feas])
            ]
        if progress:
            progress(k + 1, len(combos))
    F = np.vstack(F_all) if F_all else np.zeros((0, 3))
    return ExhaustiveResult(F, pts, n_eval, len(pts), time.perf_counter() - t0, spring)
