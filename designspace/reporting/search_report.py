"""Search results for people: the front as rows and tables, the no-feasible-design report, figures,
and ``docs/search.md`` (the paper's designs against the front)."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..catalogs import Catalogs
from ..constants import GRAVITY_M_S2
from ..design.export import export_dict
from ..search import jobs
from ..search.problem import LABELS, OBJECTIVES
from ..search.space import DesignSpace, Point
from .format import fmt


def trial_design(study, trial, catalogs: Catalogs, problem=None):
    """The design file of a trial (the point it evaluated, through the study's space).

    ``problem`` is the study's problem (:func:`designspace.search.jobs.problem_for`); building it
    may run the ride simulation of the duty cycle, so callers with many trials pass it once.
    """
    space = (problem or jobs.problem_for(study, catalogs)).space
    pt = Point(**trial.user_attrs["point"])
    return space, space.design(pt, name=f"{study.study_name}_trial{trial.number}")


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


def front_rows(study, catalogs: Catalogs, with_design: bool = False) -> list[dict[str, Any]]:
    """The feasible non-dominated trials: trial, mechanism, objectives, feasible, binding,
    design."""
    rows = []
    problem = jobs.problem_for(study, catalogs) if with_design else None
    for t in sorted(
        jobs.feasible_front(study),
        key=lambda t: (
            t.user_attrs["point"]["mechanism"],
            t.user_attrs["objectives"]["cost_index"],
        ),
    ):
        row = {
            "trial": t.number,
            "mechanism": t.user_attrs["point"]["mechanism"],
            "objectives": t.user_attrs["objectives"],
            "feasible": True,
            "binding": t.user_attrs.get("binding", []),
            "margins": t.user_attrs.get("margins", {}),
            "point": t.user_attrs["point"],
        }
        if with_design:
            row["design"] = trial_export(study, t, catalogs, problem)
        rows.append(row)
    return rows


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
    for h in ("trial", "mechanism", "motor", "ball screw", *OBJECTIVES):
        table.add_column(h)
    for r in rows:
        p = r["point"]
        table.add_row(
            str(r["trial"]),
            r["mechanism"],
            p["motor"],
            p["ball_screw"],
            *[fmt(r["objectives"][k]) for k in OBJECTIVES],
        )
    Console(width=160).print(table)


def front_figure(
    points: dict[str, np.ndarray],
    x: str = "cost_index",
    y: str = "accel_margin",
    marks: dict[str, dict[str, float]] | None = None,
    title: str = "Pareto front",
):
    """Scatter of fronts (``{label: array of objective rows in OBJECTIVES order}``), paper designs
    marked."""
    import plotly.graph_objects as go

    ix, iy = OBJECTIVES.index(x), OBJECTIVES.index(y)
    fig = go.Figure()
    for label, F in points.items():
        F = np.asarray(F)
        if F.size:
            fig.add_scatter(x=F[:, ix], y=F[:, iy], mode="markers", name=label)
    for label, obj in (marks or {}).items():
        fig.add_scatter(
            x=[obj[x]],
            y=[obj[y]],
            mode="markers+text",
            text=[label],
            textposition="top center",
            marker={"symbol": "x", "size": 14, "color": "black"},
            name=label,
        )
    fig.update_layout(title=title, xaxis_title=LABELS[x], yaxis_title=LABELS[y])
    return fig


# ----------------------------------------------------------------------------- docs/search.md
def _dominators(F_front: np.ndarray, f: np.ndarray) -> np.ndarray:
    """Indices of front rows (minimised) that dominate ``f``."""
    if F_front.size == 0:
        return np.zeros(0, dtype=int)
    return np.flatnonzero(np.all(F_front <= f, axis=1) & np.any(F_front < f, axis=1))


def search_report_markdown(trials: int = 300, seed: int = 0, progress=None) -> str:
    """``docs/search.md``: the method, the fronts of both mechanisms against the exhaustive ground
    truth, and the paper's Design 1 and Design 2 placed against them (a few minutes)."""
    import optuna

    from ..catalogs import load_catalogs
    from ..design.schema import Requirements
    from ..search.exhaustive import enumerate_designs
    from ..search.optuna_search import TrialObjective, directions, make_sampler
    from ..search.pareto import hypervolume, nondominated_mask
    from ..search.problem import REFERENCE_POINT, Problem, reference_vector, to_minimization

    jobs.quiet_optuna()
    cats = load_catalogs()
    req = Requirements()
    problem = Problem(DesignSpace(cats, req))
    ex = enumerate_designs(problem)
    Fm_ex = (
        np.column_stack([ex.F[:, 0], ex.F[:, 1], -ex.F[:, 2]]) if ex.F.size else np.zeros((0, 3))
    )
    hv_ex = hypervolume(Fm_ex, reference_vector())
    obj = TrialObjective(problem, "nlp")
    study = optuna.create_study(directions=directions(), sampler=make_sampler("nlp", seed))
    study.optimize(
        obj,
        n_trials=trials,
        callbacks=[(lambda s, t: progress(t.number + 1, trials))] if progress else [],
    )
    feas = [t for t in study.trials if t.user_attrs.get("feasible")]
    Fm_s = (
        np.array([to_minimization(t.user_attrs["objectives"]) for t in feas])
        if feas
        else np.zeros((0, 3))
    )
    hv_s = hypervolume(Fm_s, reference_vector())
    # one pool of feasible designs: exhaustive grid points and search trials
    pool_F = np.vstack([Fm_ex, Fm_s]) if len(Fm_s) else Fm_ex
    pool_pts = list(ex.points) + [Point(**t.user_attrs["point"]) for t in feas]
    # the same design found twice (by the grid and the search, or by two trials) is listed once
    _, first = np.unique(np.round(pool_F, 6), axis=0, return_index=True)
    first = np.sort(first)
    pool_F, pool_pts = pool_F[first], [pool_pts[i] for i in first]
    keep = nondominated_mask(pool_F)
    front_F, front_pts = pool_F[keep], [p for p, k in zip(pool_pts, keep) if k]
    L = [
        "# Design-space search: fronts and the paper's designs",
        "",
        "Generated by `designspace search-report --write-doc docs/search.md`; do not edit by hand.",
        "",
        "## Problem",
        "",
        "Variables: mechanism; servomotor, ball screw (diameter and lead) and coupling from the "
        "catalogues; "
        "lever length and lowest seat height (the highest is the lowest plus the required stroke, "
        "inside the "
        "installation height); spring wire (catalogue sizes), count, active coils, coil diameter "
        "and arm. "
        "Constraints: every required check of `designspace evaluate` (Table 1, the paper's extra "
        "checks, and the "
        "drive sizing: torque-speed points under the motor's limit with a 10 % margin, spindle "
        "buckling and DN "
        "value; with a ride duty cycle also RMS torque and L10 life), normalized so that g <= 0 is "
        "feasible. "
        "Objectives: "
        + "; ".join(
            f"{k} ({LABELS[k]}, {'min' if k != 'accel_margin' else 'max'})" for k in OBJECTIVES
        )
        + f". Hypervolume reference point: {REFERENCE_POINT} (worse than any design worth "
        "keeping). The cost "
        "index is a documented proxy (`catalogs/cost_index.yaml`): no public prices were found, "
        "every "
        "coefficient is estimated.",
        "",
        "## Fronts (paper requirements, Table 1 corner-point duty cycle)",
        "",
        f"- Exhaustive enumeration (ground truth): {ex.n_evaluations} evaluated designs (all part "
        "combinations "
        f"on a 24 x 12 geometry grid, the cheapest feasible spring set), {ex.n_feasible} feasible, "
        "hypervolume "
        f"{hv_ex:.1f}.",
        f"- Optuna + CasADi/IPOPT (seed {seed}, {trials} trials): {obj.n_model_evaluations} model "
        "evaluations "
        f"(inner NLP included), {len(feas)} feasible trials, hypervolume {hv_s:.1f} "
        f"({hv_s / hv_ex:.1%} of the exhaustive front's).",
        "",
        "| mechanism | feasible designs (exhaustive) | on the joint front | lowest moving mass "
        "[kg] | lowest cost index | "
        "highest acceleration margin |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for mech in problem.space.mechanisms:
        idx = [i for i, p in enumerate(ex.points) if p.mechanism == mech]
        on_front = sum(p.mechanism == mech for p in front_pts)
        if idx:
            Fm = ex.F[idx]
            L.append(
                f"| {mech} | {len(idx)} | {on_front} | {Fm[:, 0].min():.1f} | {Fm[:, 1].min():.3f} "
                "| "
                f"{Fm[:, 2].max():.2f} |"
            )
        else:
            L.append(f"| {mech} | 0 | 0 | - | - | - |")
    mech_front = {}
    for mech in problem.space.mechanisms:
        idx = [i for i, p in enumerate(pool_pts) if p.mechanism == mech]
        if not idx:
            continue
        Fm = pool_F[idx]
        k = nondominated_mask(Fm)
        mech_front[mech] = (Fm[k], [pool_pts[i] for i, kk in zip(idx, k) if kk])
    for mech, (Ff, pts) in mech_front.items():
        L += [
            "",
            f"Front of {mech} alone ({len(pts)} designs; exhaustive and search together; lever "
            "force from "
            "the mechanism's lever-load equations, reported, not limited: the paper sizes the "
            "levers by FEA):",
            "",
            "| motor | ball screw | coupling | lever [mm] | lowest seat height [mm] | moving mass "
            "[kg] | cost index | "
            "accel margin | largest lever force [kN] |",
            "|---|---|---|---:|---:|---:|---:|---:|---:|",
        ]
        for i in np.argsort(Ff[:, 1]):
            p, f = pts[i], Ff[i]
            ev = problem.evaluate(p).evaluation
            lever = max(
                v
                for k2, v in ev.figures.items()
                if k2.startswith(("lever_", "short_lever")) and k2.endswith("_N")
            )
            L.append(
                f"| {p.motor} | {p.ball_screw} | {p.coupling} | {p.lever_length_m * 1e3:.1f} | "
                f"{p.seat_height_low_m * 1e3:.1f} | {f[0]:.1f} | {f[1]:.3f} | {-f[2]:.2f} | "
                f"{lever / 1e3:.2f} |"
            )
    from ..search.geometry_nlp import GeometryNLP, motor_family

    fam = motor_family(problem.space)
    L += [
        "",
        "## Catalogue gap",
        "",
        "The continuous optimum relaxes the parts to continuous ratings: the motor's max torque is "
        "a variable and "
        f"its inertia follows the catalogue's family fit (J = exp({fam['log_inertia_a']:.2f}) "
        f"M_max^{fam['log_inertia_b']:.2f}, rated torque M_max / {fam['max_over_rated']:.2f}, "
        "speeds "
        f"{fam['rated_speed_rad_s'] * 60 / (2 * np.pi):.0f} / "
        f"{fam['max_speed_rad_s'] * 60 / (2 * np.pi):.0f} rpm), "
        "the lead is continuous within the catalogue's range (each screw's other ratings kept), "
        "the coupling "
        "just carries the torque. It is the lowest moving mass the same constraints allow; the "
        "best real design "
        "is the lightest feasible catalogue design. The spring set's gap compares the cvxpy bound "
        "(wire "
        "diameter continuous, stress factor relaxed to 1) with the lightest catalogue spring set.",
        "",
        "| mechanism | continuous optimum: moving mass [kg] | its max torque [N m], lead [mm] | "
        "best real design "
        "[kg] | gap |",
        "|---|---:|---:|---:|---:|",
    ]
    for mech in problem.space.mechanisms:
        nlp = GeometryNLP(problem.space, mech, problem.duty.reduced(), relax=True)
        base = problem.space.paper_point(mech)
        relaxed = [nlp.solve_relaxed(base.with_(ball_screw=k)) for k in problem.space.screws]
        best_rel = min(relaxed, key=lambda r: r["moving_mass_kg"])
        own = mech_front.get(mech)
        real = float(own[0][:, 0].min()) if own else float("nan")
        if np.isfinite(best_rel["moving_mass_kg"]):
            L.append(
                f"| {mech} | {best_rel['moving_mass_kg']:.1f} | {best_rel['max_torque_Nm']:.2f}, "
                f"{best_rel['lead_m'] * 1e3:.1f} | {real:.1f} | "
                f"{real / best_rel['moving_mass_kg'] - 1:+.0%} |"
            )
        else:
            L.append(f"| {mech} | no feasible relaxed design | - | {real:.1f} | - |")
    mat = (
        problem.space.catalogs["materials"]["en10270_1_sm"]
        if "en10270_1_sm" in problem.space.catalogs["materials"].parts
        else None
    )
    if mat is not None:
        from ..search import springs as _springs

        wires = [problem.space.wire_diameter_m(w) for w in problem.space.wires]
        real_springs = [x for x in _springs.best_springs(problem.space) if x.feasible]
        for count in problem.space.spring_counts:
            gp = _springs.spring_relaxation(
                req,
                count,
                mat["youngs_modulus_Pa"],
                mat["yield_strength_Pa"],
                mat["density_kg_m3"],
                (min(wires), max(wires)),
            )
            real_c = [x.wire_mass_kg for x in real_springs if x.count == count]
            if gp.feasible and real_c:
                L.append(
                    f"| spring set, {count} springs (wire mass) | {gp.wire_mass_kg:.2f} kg (bound) "
                    "| d "
                    f"{gp.wire_diameter_m * 1e3:.2f} mm | {min(real_c):.2f} kg | "
                    f"{min(real_c) / gp.wire_mass_kg - 1:+.0%} |"
                )
    L += ["", "## The paper's designs against the front", ""]
    for mech in problem.space.mechanisms:
        pt = problem.space.paper_point(mech)
        out = problem.evaluate(pt)
        f = out.minimization_vector()
        failed = [k for k, g in sorted(out.constraints.items(), key=lambda kv: -kv[1]) if g > 1e-9]
        own_F, own_pts = mech_front.get(mech, (np.zeros((0, 3)), []))
        dom = _dominators(own_F, f)
        dom_joint = _dominators(front_F, f)
        tpl = problem.space.templates[mech]
        L.append(
            f"**{tpl.name}** ({mech}; {pt.motor}, {pt.ball_screw}, lever "
            f"{pt.lever_length_m * 1e3:.0f} mm, "
            f"seat {pt.seat_height_low_m * 1e3:.0f}-"
            f"{(pt.seat_height_low_m + req.stroke_m) * 1e3:.0f} mm): "
            f"moving mass {out.objectives['moving_mass_kg']:.1f} kg, cost index "
            f"{out.objectives['cost_index']:.3f}, "
            f"acceleration margin {out.objectives['accel_margin']:.2f}."
        )
        if failed:
            L.append(
                f"It is infeasible for these requirements: it fails {len(failed)} required "
                "check(s): "
                + "; ".join(f"{k} (g = {out.constraints[k]:+.3f})" for k in failed)
                + "."
            )
        else:
            L.append("It meets every required check.")
        for label, D, FF, PP in (
            ("its own mechanism's", dom, own_F, own_pts),
            ("the joint", dom_joint, front_F, front_pts),
        ):
            if len(D):
                j = min(D, key=lambda i: float(np.sum((FF[i] - f) / np.abs(f))))
                q, g = PP[j], FF[j]
                L.append(
                    f"On {label} front {len(D)} feasible design(s) dominate it; the closest: "
                    f"{q.mechanism}, "
                    f"{q.motor}, {q.ball_screw}, lever {q.lever_length_m * 1e3:.1f} mm, seat from "
                    f"{q.seat_height_low_m * 1e3:.1f} mm: moving mass {g[0]:.1f} kg "
                    f"({g[0] / f[0] - 1:+.0%}), "
                    f"cost index {g[1]:.3f} ({g[1] / f[1] - 1:+.0%}), acceleration margin "
                    f"{-g[2]:.2f} "
                    f"({-g[2] / -f[2] - 1:+.0%})."
                )
            else:
                L.append(
                    f"No feasible design on {label} front dominates it in all three objectives: "
                    "the front "
                    "trades against it (it is cheaper, lighter or stronger than each front design "
                    "in one "
                    "objective, but infeasible where it fails a check)."
                )
        if len(own_pts):
            lowest = min(-own_F[:, 2])
            same_motor = [i for i, q in enumerate(own_pts) if q.motor == pt.motor]
            L.append(
                f"What the search does for {mech}: every design on its front meets the required "
                "acceleration "
                f"at every point of the stroke (lowest margin on the front {lowest:.2f})."
            )
            j = min(
                range(len(own_pts)), key=lambda i: float(np.sum(np.abs(own_F[i] - f) / np.abs(f)))
            )
            q, g = own_pts[j], own_F[j]
            L.append(
                f"The feasible {mech} design nearest to it in the objectives: {q.motor}, "
                f"{q.ball_screw}, lever "
                f"{q.lever_length_m * 1e3:.1f} mm, seat from {q.seat_height_low_m * 1e3:.1f} "
                "mm: moving mass "
                f"{g[0] / f[0] - 1:+.0%}, cost index {g[1] / f[1] - 1:+.0%}, acceleration "
                "margin "
                f"{-g[2] / -f[2] - 1:+.0%}: that is what meeting every check costs against it."
            )
            if same_motor:
                q = own_pts[same_motor[0]]
                L.append(
                    f"With the paper's motor it keeps {q.ball_screw}, lever "
                    f"{q.lever_length_m * 1e3:.1f} mm, "
                    f"seat from {q.seat_height_low_m * 1e3:.1f} mm."
                )
        if out.evaluation is not None:
            env = out.evaluation.envelope
            a_low = float(env["accel_max_m_s2"][0]) / GRAVITY_M_S2
            rpm = float(np.max(env["motor_speed_required_rad_s"])) * 60 / (2 * np.pi)
            L.append(
                f"(Its acceleration at max torque is {a_low:.2f} g at the lowest seat position; "
                "its spindle "
                f"runs at up to {rpm:.0f} rpm for the required seat speed.)"
            )
        L.append("")
    return "\n".join(L)
