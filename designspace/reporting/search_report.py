"""Search results for people: the front as rows and tables, the no-feasible-design report, figures,
and ``docs/search.md`` (the paper's designs against the front)."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..catalogs import Catalogs
from ..design.export import export_dict
from ..search import jobs
from ..search.polish import design_key
from ..search.problem import LABELS, OBJECTIVES, objective_names
from ..search.space import Point
from .format import fmt


def trial_design(study, trial, catalogs: Catalogs, problem=None):
    """The design file of a trial (the point it evaluated, through the study's space).

    ``problem`` is the study's problem (:func:`designspace.search.jobs.problem_for`); building it
    may run the ride simulation of the duty cycle, so callers with many trials pass it once.
    """
    problem = problem or jobs.problem_for(study, catalogs)
    pt = Point(**trial.user_attrs["point"])
    name = f"{study.study_name}_trial{trial.number}"
    # the study's duty cycle: the joint bearings are chosen for their life over it, as the trial was
    return problem.space, problem.space.design(pt, name=name, duty=problem.duty)


def trial_export(study, trial, catalogs: Catalogs, problem=None) -> dict[str, Any]:
    """A trial's design as ``export`` writes it, with the study, trial and seed in its
    provenance."""
    problem = problem or jobs.problem_for(study, catalogs)
    space, design = trial_design(study, trial, catalogs, problem)
    s = study.user_attrs["settings"]
    return export_dict(
        design,
        space.requirements,
        catalogs,
        study=study.study_name,
        trial=trial.number,
        seed=s["seed"],
        method=s["method"],
        duty=problem.duty,
    )


def front_rows(
    study, catalogs: Catalogs, with_design: bool = False, mechanism: str | None = None
) -> list[dict[str, Any]]:
    """The feasible non-dominated designs, each once: trial (the first that found it), trials (all
    that did), mechanism, objectives, feasible, binding, margins, point and (``with_design``) the
    design file. ``mechanism``: that mechanism's own front instead of the joint one."""
    rows: dict[tuple, dict[str, Any]] = {}
    problem = jobs.problem_for(study, catalogs) if with_design else None
    for t in sorted(
        jobs.feasible_front(study, mechanism),
        key=lambda t: (
            t.user_attrs["point"]["mechanism"],
            t.user_attrs["objectives"]["cost_index"],
            t.number,
        ),
    ):
        key = design_key(t.user_attrs["point"])
        if key in rows:
            rows[key]["trials"].append(t.number)
            continue
        row = {
            "trial": t.number,
            "trials": [t.number],
            "mechanism": t.user_attrs["point"]["mechanism"],
            "objectives": t.user_attrs["objectives"],
            "feasible": True,
            "found_by": "polish" if t.user_attrs.get("polish") else "search",
            "binding": t.user_attrs.get("binding", []),
            "margins": t.user_attrs.get("margins", {}),
            "point": t.user_attrs["point"],
        }
        if with_design:
            row["design"] = trial_export(study, t, catalogs, problem)
        rows[key] = row
    return list(rows.values())


def mechanism_fronts(study, catalogs: Catalogs) -> dict[str, list[dict[str, Any]]]:
    """Each mechanism's own front (:func:`front_rows`), for every mechanism the study searched."""
    return {
        m: front_rows(study, catalogs, mechanism=m)
        for m in study.user_attrs["settings"]["mechanisms"]
    }


def front_frame(rows: list[dict[str, Any]]):
    """The front as a tidy pandas DataFrame: one row per design, objectives and point as columns."""
    import pandas as pd

    return pd.DataFrame(
        [
            {
                "trial": r["trial"],
                "mechanism": r["mechanism"],
                **r["objectives"],
                **{k: v for k, v in r["point"].items() if k != "mechanism"},
                "binding": "; ".join(r.get("binding", [])),
            }
            for r in rows
        ]
    )


def margins_frame(rows: list[dict[str, Any]]):
    """Each front design's margin on each required check (``-g``: positive is inside the limit)."""
    import pandas as pd

    return pd.DataFrame(
        [
            {"trial": r["trial"], "check": k, "margin": v}
            for r in rows
            for k, v in r.get("margins", {}).items()
        ]
    )


def infeasible_report(study, n: int = 5) -> dict[str, Any]:
    """When nothing is feasible: the least-violation trials and the constraints that bind them."""
    worst = jobs.least_violation(study, n)
    counts: dict[str, int] = {}
    for t in worst:
        for b in t.user_attrs.get("binding", [])[:3]:
            counts[b] = counts.get(b, 0) + 1
    binding = [k for k, _ in sorted(counts.items(), key=lambda kv: -kv[1])]
    msg = f"none of {len(study.trials)} trials meets every required check; binding: " + (
        "; ".join(binding[:4]) if binding else "no complete trial"
    )
    return {
        "feasible": False,
        "message": msg,
        "binding_constraints": binding,
        "least_violation": [
            {
                "trial": t.number,
                "mechanism": t.user_attrs["point"]["mechanism"],
                "violation": t.user_attrs["violation"],
                "binding": t.user_attrs.get("binding", [])[:3],
                "objectives": t.user_attrs["objectives"],
                "point": t.user_attrs["point"],
            }
            for t in worst
        ],
    }


def print_front(rows: list[dict[str, Any]]) -> None:
    from rich.console import Console
    from rich.table import Table

    table = Table(title=f"Pareto front ({len(rows)} designs)")
    names = objective_names(rows[0]["objectives"]) if rows else OBJECTIVES
    for h in ("trial", "found in", "mechanism", "motor", "ball screw", *names):
        table.add_column(h)
    for r in rows:
        p = r["point"]
        n = len(r.get("trials", [r["trial"]]))
        table.add_row(
            str(r["trial"]),
            f"{n} trials" if n > 1 else r.get("found_by", "search"),
            r["mechanism"],
            p["motor"],
            p["ball_screw"],
            *[fmt(r["objectives"][k]) for k in names],
        )
    Console(width=160).print(table)


def front_figure(
    points: dict[str, np.ndarray],
    x: str = "cost_index",
    y: str = "accel_margin",
    marks: dict[str, dict[str, float]] | None = None,
    title: str = "Pareto front",
    names: tuple[str, ...] = OBJECTIVES,
):
    """Scatter of fronts (``{label: array of objective rows in the order of the set
    ``names``}``), paper designs marked."""
    import plotly.graph_objects as go

    from .study_views import add_marks

    ix, iy = names.index(x), names.index(y)
    fig = go.Figure()
    for label, F in points.items():
        F = np.asarray(F)
        if F.size:
            fig.add_scatter(x=F[:, ix], y=F[:, iy], mode="markers", name=label)
    add_marks(fig, marks, x, y)
    fig.update_layout(title=title, xaxis_title=LABELS[x], yaxis_title=LABELS[y])
    return fig
