"""Search benchmark, per mechanism: each method's hypervolume against the model evaluations and
the wall time, median of several seeds, on the bundled catalogues.

Honest terms (issue 18): every method gets the same subproblem solvers (the coupling that follows
from the motor and the cheapest feasible spring set), so that they differ only in how they search
the mechanism's motor, screw, lever length and seat height; the objectives are normalised by the
ideal and nadir of every feasible design any method or the enumeration found, and the reference
point lies 10 % beyond that nadir; the enumeration grid is refined once and called converged only
if its hypervolume moves by less than 0.5 %, else a lower bound. Methods: the product's own
(:mod:`designspace.search.optuna_search`): ``nlp`` (Optuna TPE on the parts + CasADi/IPOPT
geometry), ``tpe`` and ``nsga2`` (Optuna, with the constraint) and ``random``.

Run with ``python benchmarks/bench_search.py [--seeds 5] [--trials-nlp 200] [--trials 3000]``.
Writes ``benchmarks/results/search.md`` (tables), ``search.json`` and ``search.html`` (plot).
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
import optuna  # noqa: E402

from designspace.catalogs import load_catalogs  # noqa: E402
from designspace.design.schema import Requirements  # noqa: E402
from designspace.models.mechanisms import search_mechanisms  # noqa: E402
from designspace.search.exhaustive import enumerate_designs  # noqa: E402
from designspace.search.jobs import quiet_optuna  # noqa: E402
from designspace.search.optuna_search import (  # noqa: E402
    TrialObjective,
    directions,
    make_sampler,
)
from designspace.search.pareto import hypervolume  # noqa: E402
from designspace.search.problem import Problem, to_minimization  # noqa: E402
from designspace.search.space import DesignSpace  # noqa: E402

OUT = Path(__file__).resolve().parent / "results"
# Scott-Russell designs are rare in the bundled catalogues at the vendors' 10:1 inertia ratio: the
# benchmark uses the 40:1 the paper's built Design 1 runs at, for both mechanisms
REQUIREMENTS = Requirements(inertia_ratio_max=40.0)
# the product's methods that share the subproblem solvers (``plain`` does not: it is left out)
METHODS = ("nlp", "tpe", "nsga2", "random")


def run_method(problem: Problem, method: str, n_trials: int, seed: int) -> dict:
    """One in-memory study: per trial the evaluations and wall time so far, and every feasible
    design's objectives (minimised) with the evaluation count at which it was found."""
    obj = TrialObjective(problem, method)
    study = optuna.create_study(directions=directions(), sampler=make_sampler(method, seed))
    feas, found_at, curve = [], [], []
    t0 = time.perf_counter()

    def cb(study, trial):
        if trial.user_attrs.get("feasible"):
            feas.append(to_minimization(trial.user_attrs["objectives"]))
            found_at.append(obj.n_model_evaluations)
        curve.append((obj.n_model_evaluations, time.perf_counter() - t0))

    study.optimize(obj, n_trials=n_trials, callbacks=[cb])
    return {
        "F": np.array(feas).reshape(-1, 3),
        "found_at": np.array(found_at),
        "curve": np.array(curve),
    }


def _normaliser(sets: list[np.ndarray]):
    allF = np.vstack([F for F in sets if len(F)])
    ideal, nadir = allF.min(axis=0), allF.max(axis=0)
    span = np.where(nadir > ideal, nadir - ideal, 1.0)
    return lambda F: (np.asarray(F) - ideal) / span, np.full(3, 1.1)


def hv_at(run: dict, evals: float, norm, ref) -> float:
    """Hypervolume of the designs a run had found within ``evals`` model evaluations."""
    keep = run["found_at"] <= evals
    return hypervolume(norm(run["F"][keep]), ref) if keep.any() else 0.0


def hv_at_time(run: dict, wall_s: float, norm, ref) -> float:
    c = run["curve"]
    ok = c[:, 1] <= wall_s
    return hv_at(run, c[ok, 0].max(), norm, ref) if ok.any() else 0.0


def _enumerate(problem: Problem, grid: tuple[int, int]):
    t0 = time.perf_counter()
    ex = enumerate_designs(problem, *grid)
    F = np.column_stack([ex.F[:, 0], ex.F[:, 1], -ex.F[:, 2]]) if ex.F.size else np.zeros((0, 3))
    return F, ex.n_evaluations, time.perf_counter() - t0


def bench_mechanism(mech: str, args) -> tuple[list[str], dict]:
    """Every method over the seeds and the enumeration at two grids, for one mechanism."""
    cats = load_catalogs()

    def problem():
        return Problem(DesignSpace(cats, REQUIREMENTS, (mech,)))

    coarse, fine = (24, 12), (48, 24)
    F_c, n_c, t_c = _enumerate(problem(), coarse)
    F_f, n_f, t_f = _enumerate(problem(), fine)
    trials = {
        "nlp": args.trials_nlp,
        "tpe": args.trials,
        "nsga2": args.trials,
        "random": args.trials,
    }
    runs = {
        m: [run_method(problem(), m, trials[m], seed) for seed in range(args.seeds)]
        for m in args.methods.split(",")
    }
    norm, ref = _normaliser([F_c, F_f] + [r["F"] for rs in runs.values() for r in rs])
    hv_c, hv_f = hypervolume(norm(F_c), ref), hypervolume(norm(F_f), ref)
    union = np.vstack([F_f] + [r["F"] for rs in runs.values() for r in rs])
    best = hypervolume(norm(union), ref)
    change = abs(hv_f - hv_c) / max(hv_f, 1e-300)
    grid_word = "converged" if change < 0.005 else "a lower bound"
    lead_name = "nlp" if "nlp" in runs else next(iter(runs))  # the budget: nlp's, else the first's
    lead = runs[lead_name]
    budget = float(np.median([r["curve"][-1, 0] for r in lead]))
    wall = float(np.median([r["curve"][-1, 1] for r in lead]))
    L = [
        f"## {mech}",
        "",
        f"Enumeration: {coarse[0]} x {coarse[1]} grid {n_c} evaluations ({t_c:.0f} s), "
        f"HV {hv_c:.4f}; {fine[0]} x {fine[1]} grid {n_f} evaluations ({t_f:.0f} s), HV "
        f"{hv_f:.4f}: a change of {change:.2%}, so the grid is {grid_word}. Best-known HV (every "
        f"feasible design found by any method and the fine grid): {best:.4f}. Objectives "
        "normalised by the ideal and nadir of all of them, reference point 1.1 in each.",
        "",
        f"Median of {args.seeds} seeds, at the {lead_name} method's median budget "
        f"({budget:.0f} model evaluations, {wall:.1f} s) and at the end of each method's run:",
        "",
        "| method | trials | HV at nlp's evaluations / best | HV at nlp's wall time / best | "
        "HV at its end / best | its evaluations | its wall [s] |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for m, rs in runs.items():
        at_e = np.median([hv_at(r, budget, norm, ref) for r in rs]) / best
        at_t = np.median([hv_at_time(r, wall, norm, ref) for r in rs]) / best
        end = np.median([hv_at(r, np.inf, norm, ref) for r in rs]) / best
        ev = np.median([r["curve"][-1, 0] for r in rs])
        wl = np.median([r["curve"][-1, 1] for r in rs])
        L.append(
            f"| {m} | {trials[m]} | {at_e:.3f} | {at_t:.3f} | {end:.3f} | {ev:.0f} | {wl:.1f} |"
        )
    L.append(f"| enumeration (fine) | - | - | - | {hv_f / best:.3f} | {n_f} | {t_f:.0f} |")
    hits = []
    for r in lead:
        order = np.argsort(r["found_at"])
        reached = None
        for k in range(1, len(order) + 1):
            e = r["found_at"][order[k - 1]]
            if hv_at(r, e, norm, ref) >= 0.99 * best:
                reached = e
                break
        hits.append(reached)
    ok = [h for h in hits if h is not None]
    L += [
        "",
        f"{lead_name} reaches 99 % of the best-known HV in {len(ok)} of {len(hits)} seeds"
        + (
            f", after a median {np.median(ok):.0f} model evaluations ({n_f / np.median(ok):.0f} "
            f"times fewer than the fine enumeration, {n_c / np.median(ok):.1f} times fewer than "
            "the coarse one)."
            if ok
            else "."
        ),
        "",
    ]
    curves = {
        m: [
            [float(e), hv_at(r, e, norm, ref) / best]
            for r in rs[:1]
            for e in np.unique(np.r_[r["found_at"], r["curve"][-1, 0]])
        ]
        for m, rs in runs.items()
    }
    return L, {"best_hv": best, "grid": grid_word, "curves": curves}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--trials-nlp", type=int, default=200)
    ap.add_argument("--trials", type=int, default=3000, help="TPE, NSGA-II and random trials")
    ap.add_argument(
        "--mechanisms",
        default=",".join(m.name for m in search_mechanisms()),
        help="comma-separated mechanism names (default: every one the search offers)",
    )
    ap.add_argument("--output", default="search", help="results/NAME.md, .json and .html")
    ap.add_argument("--methods", default=",".join(METHODS), help="comma-separated, nlp first")
    args = ap.parse_args()
    quiet_optuna()
    OUT.mkdir(exist_ok=True)
    lines = [
        "# Search benchmark",
        "",
        "Generated by `benchmarks/bench_search.py` (see its docstring for the terms). The "
        "requirements are Table 1 with the inertia ratio at 40:1 (at the vendors' 10:1 "
        "Scott-Russell designs are rare in the bundled catalogues).",
        "",
    ]
    results, figs = {}, {}
    for mech in args.mechanisms.split(","):
        L, res = bench_mechanism(mech, args)
        lines += L
        results[mech] = {k: v for k, v in res.items() if k != "curves"}
        figs[mech] = res["curves"]
        print("\n".join(L), flush=True)
    text = "\n".join(lines) + "\n"
    (OUT / f"{args.output}.md").write_text(text)
    (OUT / f"{args.output}.json").write_text(
        json.dumps({"results": results, "curves": figs}, indent=1)
    )
    from plotly.subplots import make_subplots

    fig = make_subplots(rows=1, cols=len(figs), subplot_titles=list(figs))
    for i, (mech, curves) in enumerate(figs.items()):
        for m, pts in curves.items():
            a = np.array(pts).reshape(-1, 2)
            fig.add_scatter(
                x=a[:, 0], y=a[:, 1], name=f"{m} ({mech})", mode="lines", row=1, col=i + 1
            )
    fig.update_xaxes(type="log", title="model evaluations")
    fig.update_yaxes(title="hypervolume / best known")
    fig.update_layout(title="Search methods per mechanism (first seed)")
    fig.write_html(OUT / f"{args.output}.html", include_plotlyjs="cdn")


if __name__ == "__main__":
    main()
