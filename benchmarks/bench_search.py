"""Search benchmark: each method's hypervolume as a fraction of the exhaustive front's, against the
number of model evaluations and the wall time, on the bundled catalogues with the paper's
requirements; then the same methods on a catalogue scaled up a hundredfold by synthetic variants.

Run with ``python benchmarks/bench_search.py [--trials-nlp 300] [--trials-baseline 2000]``.
Writes ``benchmarks/results/search.md`` (tables) and ``search.html`` (plot). One core per run.
"""

from __future__ import annotations

import argparse
import csv
import os
import shutil
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
import optuna  # noqa: E402

from designspace.catalogs import DEFAULT_DIR, load_catalogs  # noqa: E402
from designspace.design.schema import Requirements  # noqa: E402
from designspace.search.exhaustive import enumerate_designs  # noqa: E402
from designspace.search.jobs import quiet_optuna  # noqa: E402
from designspace.search.optuna_search import TrialObjective, directions, make_sampler  # noqa: E402
from designspace.search.pareto import hypervolume  # noqa: E402
from designspace.search.problem import Problem, reference_vector, to_minimization  # noqa: E402
from designspace.search.space import DesignSpace  # noqa: E402

OUT = Path(__file__).resolve().parent / "results"


def run_method(problem: Problem, method: str, n_trials: int, seed: int):
    """One in-memory study; returns per-trial (evaluations so far, wall so far, hypervolume so
    far)."""
    obj = TrialObjective(problem, method)
    study = optuna.create_study(directions=directions(), sampler=make_sampler(method, seed))
    ref = reference_vector()
    feas, curve = [], []
    t0 = time.perf_counter()

    def cb(study, trial):
        if trial.user_attrs.get("feasible"):
            feas.append(to_minimization(trial.user_attrs["objectives"]))
        curve.append(
            (
                obj.n_model_evaluations,
                time.perf_counter() - t0,
                hypervolume(np.array(feas), ref) if feas else 0.0,
            )
        )

    study.optimize(obj, n_trials=n_trials, callbacks=[cb])
    return np.array(curve)


def at_budget(curve: np.ndarray, evals: float) -> float:
    """Hypervolume reached within ``evals`` model evaluations."""
    ok = curve[:, 0] <= evals
    return float(curve[ok, 2].max()) if ok.any() else 0.0


def scaled_catalogue(factor_motor: int, factor_screw: int) -> Path:
    """A temporary catalogue whose motors and screws have synthetic variants (marked synthetic).

    Each variant scales torque, inertia and mass (motors) or load ratings, stiffness and inertia
    (screws) by a seeded factor in [0.85, 1.15]; provenance kind ``estimated``, note ``synthetic``.
    """
    rng = np.random.default_rng(0)
    d = Path(tempfile.mkdtemp(prefix="designspace-synthetic-"))
    for f in DEFAULT_DIR.iterdir():
        if f.is_file():
            shutil.copy(f, d / f.name)
    plan = {
        "servomotors.csv": (
            factor_motor,
            [
                "rated_torque_Nm",
                "max_torque_Nm",
                "rotor_inertia_kg_m2",
                "rotor_inertia_brake_kg_m2",
                "mass_kg",
                "mass_brake_kg",
                "rated_power_W",
            ],
        ),
        "ball_screws.csv": (
            factor_screw,
            [
                "dynamic_load_N",
                "static_load_N",
                "nut_stiffness_N_m",
                "inertia_per_length_kg_m2_per_m",
            ],
        ),
    }
    for name, (k, cols) in plan.items():
        rows = list(csv.DictReader(open(DEFAULT_DIR / name)))
        out = []
        for r in rows:
            out.append(r)
            for v in range(1, k):
                s = rng.uniform(0.85, 1.15)
                q = dict(r)
                q["id"] = f"{r['id']}_syn{v}"
                for c in cols:
                    if q.get(c):
                        q[c] = f"{float(q[c]) * s:.6g}"
                q["kind"], q["estimated_fields"] = (
                    "estimated",
                    ";".join(c for c in cols if r.get(c)),
                )
                q["note"] = f"synthetic variant {v} of {r['id']} (x{s:.3f}); never a real part"
                out.append(q)
        with open(d / name, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(out)
    return d


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials-nlp", type=int, default=800)
    ap.add_argument("--trials-plain", type=int, default=3000)
    ap.add_argument("--trials-random", type=int, default=25000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--skip-scaled", action="store_true")
    args = ap.parse_args()
    quiet_optuna()
    OUT.mkdir(exist_ok=True)
    req = Requirements()
    problem = Problem(DesignSpace(load_catalogs(), req))
    ex = enumerate_designs(problem)
    Fm = np.column_stack([ex.F[:, 0], ex.F[:, 1], -ex.F[:, 2]])
    hv_ex = hypervolume(Fm, reference_vector())
    lines = [
        "# Search benchmark",
        "",
        f"Exhaustive (bundled catalogues, 24 x 12 geometry grid): "
        f"{ex.n_evaluations} evaluations, {ex.n_feasible} feasible, HV {hv_ex:.1f}, "
        f"{ex.wall_s:.1f} s.",
        "",
    ]
    curves = {}
    plan = (("nlp", args.trials_nlp), ("plain", args.trials_plain), ("random", args.trials_random))
    for method, n in plan:
        curves[method] = run_method(
            Problem(DesignSpace(load_catalogs(), req)), method, n, args.seed
        )
    nlp = curves["nlp"]
    lines += [
        "| method | trials | model evaluations | wall [s] | HV / exhaustive | nlp at the same "
        "evaluations | "
        "nlp at the same wall time |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for method, c in curves.items():
        same_t = nlp[nlp[:, 1] <= c[-1, 1], 2].max() if np.any(nlp[:, 1] <= c[-1, 1]) else 0.0
        lines.append(
            f"| {method} | {len(c)} | {c[-1, 0]:.0f} | {c[-1, 1]:.1f} | {c[-1, 2] / hv_ex:.3f} | "
            f"{at_budget(nlp, c[-1, 0]) / hv_ex:.3f} | {same_t / hv_ex:.3f} |"
        )
    lines.append(f"| exhaustive | - | {ex.n_evaluations} | {ex.wall_s:.1f} | 1.000 | - |")
    for frac in (0.99, 1.0):
        hit = np.flatnonzero(nlp[:, 2] >= frac * hv_ex)
        if hit.size:
            k = hit[0]
            lines.append(
                f"\nnlp reaches {frac:.0%} of the exhaustive hypervolume after {k + 1} trials, "
                f"{nlp[k, 0]:.0f} model evaluations ({ex.n_evaluations / nlp[k, 0]:.0f} times "
                "fewer than "
                f"exhaustive), {nlp[k, 1]:.1f} s."
            )
    if not args.skip_scaled:
        cat_dir = scaled_catalogue(10, 10)
        try:
            big = Problem(DesignSpace(load_catalogs(cat_dir), req))
            n_combo = len(big.space.motors) * len(big.space.screws) * len(big.space.couplings) * 2
            lines += [
                "",
                f"Scaled catalogue (synthetic variants: {len(big.space.motors)} motors, "
                f"{len(big.space.screws)} screws; {n_combo} part combinations, 100x the bundled): "
                "hypervolume against the model evaluations (no exhaustive reference).",
                "",
                "| method | after 25 % of its trials | 50 % | 100 % | model evaluations | wall [s] "
                "|",
                "|---|---:|---:|---:|---:|---:|",
            ]
            for method, n in plan:
                c = run_method(big, method, n, args.seed)
                q = [c[max(int(len(c) * f) - 1, 0), 2] for f in (0.25, 0.5, 1.0)]
                lines.append(
                    f"| {method} | {q[0]:.1f} | {q[1]:.1f} | {q[2]:.1f} | {c[-1, 0]:.0f} | "
                    f"{c[-1, 1]:.1f} |"
                )
                curves[f"{method} (scaled)"] = c
        finally:
            shutil.rmtree(cat_dir, ignore_errors=True)
    text = "\n".join(lines) + "\n"
    (OUT / "search.md").write_text(text)
    import plotly.graph_objects as go

    fig = go.Figure()
    for name, c in curves.items():
        fig.add_scatter(x=c[:, 0], y=c[:, 2] / hv_ex, name=name, mode="lines")
    fig.update_layout(
        xaxis_type="log",
        xaxis_title="model evaluations",
        yaxis_title="hypervolume / exhaustive",
        title="Search methods against the exhaustive front",
    )
    fig.write_html(OUT / "search.html", include_plotlyjs="cdn")
    print(text)


if __name__ == "__main__":
    main()
