"""Stress test of the measured-data loop on seeded virtual-rig cases it was not written for
(designspace.identify.simulation.stress): the confusion table per effect, exact effect sets,
parameter errors, the unexplained-residual flags, the sidecar's sensors (omitted, declared,
wrong), delays by sample periods, and the effect-to-noise study
(designspace.identify.simulation.effect_to_noise). Writes
benchmarks/results/stress_identify.json, docs/stress-test.md and
docs/figures/stress_effect_to_noise.png.

    python benchmarks/bench_stress.py [--cases 360] [--seed 2026] [--workers 2] [--ratio-reps 2]
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from designspace.files import atomic_write_text, json_safe  # noqa: E402
from designspace.identify.simulation.effect_to_noise import (  # noqa: E402
    calibrate,
    draw_ratio_cases,
)
from designspace.identify.simulation.stress import Case, draw_cases  # noqa: E402
from designspace.identify.simulation.stress_score import (  # noqa: E402
    Outcome,
    effect_to_noise,
    judge,
    score,
    truth_ambiguities,
)
from designspace.reporting.stress_report import (  # noqa: E402
    delay_lines,
    pct,
    ratio_lines,
    sensor_lines,
    write_figure,
)

FIGURES = ROOT / "docs" / "figures"


def run_ratio_case(case, selection="greedy"):
    """An effect-to-noise case: its effect sized by simulation, then run as any case."""
    return run_case(calibrate(case), selection)


def run_case(case, selection="greedy"):
    from designspace.identify.data.logs import read_log
    from designspace.identify.methods.loop import identify_logs
    from designspace.identify.results.report import contract_json
    from designspace.identify.simulation.stress import simulate_case

    with tempfile.TemporaryDirectory() as tmp:
        path = simulate_case(case, Path(tmp) / f"case{case.index}.csv")
        t0 = time.perf_counter()
        try:
            log = read_log(path)
            js = contract_json(identify_logs([log], selection=selection))
        except Exception as exc:  # noqa: BLE001 - a crash is a result of the stress test
            return Outcome(case, set(), {}, False, "", 0.0, error=f"{type(exc).__name__}: {exc}")
        out = judge(case, js, time.perf_counter() - t0)
        out.truth_ambiguous = truth_ambiguities(case, log)
        out.sensor_warnings = sum("field sensors." in w for w in log.warnings)
        return out


SELECTION_WORDS = {
    "greedy": "greedy forward selection by held-out gain with parsimony ties and backward "
    "elimination (`identify --selection greedy`, the default)",
    "convex": "a group-lasso path in cvxpy with physical bounds, its supports refitted and "
    "chosen by blocked cross-validation with the one-standard-error rule "
    "(`identify --selection convex`, `designspace.identify.methods.convex`)",
}


def comparison(summaries: dict) -> list[str]:
    """The two selection methods side by side on the same cases (when both have been run)."""

    def worst_fp(s):
        rates = [r["false_positive_rate"] or 0.0 for r in s["per_effect"].values()]
        return max(rates) if rates else None

    rows = [
        ("cases run", lambda s: str(s["cases"])),
        ("exact sets, identifiable cases", lambda s: pct(s["identifiable_exact"]["share"])),
        ("exact sets, all cases", lambda s: pct(s["exact_share"])),
        (
            "not identifiable: reported ambiguous or exact",
            lambda s: pct(s["not_identifiable_reported_ambiguous_or_exact"]["share"]),
        ),
        (
            "ambiguous truth: reported ambiguous or exact",
            lambda s: pct(s["ambiguous_truth_reported_ambiguous_or_exact"]["share"]),
        ),
        ("highest false-positive rate of an effect", lambda s: pct(worst_fp(s))),
        (
            "exact sets with every parameter within 10 %",
            lambda s: (
                f"{s['exact_with_params_within_10pct']} of "
                f"{s.get('exact_sets_params_compared', s['exact_sets'])}"
            ),
        ),
        (
            "drift or 50 Hz flagged when present",
            lambda s: pct(s["flagged_when_disturbed"]["share"]),
        ),
        (
            "identification time per case, median",
            lambda s: f"{s['identify_s_min_median_max'][1]:.2f} s",
        ),
    ]
    names = list(summaries)
    lines = [
        "",
        "## The two selection methods on the same cases",
        "",
        "| | " + " | ".join(names) + " |",
        "|---|" + "---:|" * len(names),
    ]
    for label, fn in rows:
        lines.append(f"| {label} | " + " | ".join(fn(summaries[n]) for n in names) + " |")
    lines += [
        "",
        "Each column is its own run's results file: the times are that run's, on its machine "
        "and load, and compare only between runs made together.",
    ]
    return lines


def _results_path(selection: str) -> Path:
    """Where a selection method's stress results are stored."""
    suffix = "" if selection == "greedy" else f"_{selection}"
    return ROOT / "benchmarks" / "results" / f"stress_identify{suffix}.json"


def _doc_path(selection: str) -> Path:
    suffix = "" if selection == "greedy" else f"-{selection}"
    return ROOT / "docs" / f"stress-test{suffix}.md"


def _other_summaries(selection: str) -> dict:
    out = {}
    for name in SELECTION_WORDS:
        path = _results_path(name)
        if name != selection and path.exists():
            out[name] = json.loads(path.read_text())["summary"]
    return out


def markdown(summary, outcomes, seed) -> str:
    s = summary
    selection = s.get("selection", "greedy")
    others = _other_summaries(selection)
    lines = [
        "# Stress test of the measured-data loop"
        + ("" if selection == "greedy" else f" ({selection} selection)"),
        "",
        f"Selection: {SELECTION_WORDS[selection]}.",
        "",
        "Generated by `benchmarks/bench_stress.py` "
        "(seeded; `designspace.identify.simulation.stress`): "
        f"{s['cases']} virtual-rig cases drawn with seed {seed}, each with a mechanism "
        "(Scott-Russell or Kempe on the seat rig, an EMPS-like linear axis logged as position "
        "and force, or a servo rotor logged as a rotary axis, angle and torque), a sidecar "
        "that omits its sensors, declares them or declares each a factor of ten wrong (a third "
        "each), an experiment and excitation (sine, multi-sine or chirp; speed steps; the "
        "locked, spring and presliding tests), 0 to 3 effects with parameters across realistic "
        "ranges (delays of 0.5 to 5 sample periods; half the Stribeck curves with an exponent "
        "of 0.5, 1 or 1.5 instead of the Gaussian's 2, which the library fits beside the "
        "Stribeck speed), some in forms other than the library's (a third of the Stribeck "
        "curves, where there is a Coulomb level to lie below, "
        "with a static level 30 to 70 % below it; two thirds of the presliding as LuGre or as four "
        "Maxwell-slip elements; half the delays with a drive that ramps across the sample "
        "instead of holding it; half the joint frictions as |y'|^p, p = 0.5, 2 or 3), three "
        "speed-noise and three torque-noise levels, and in about one case in six a disturbance "
        "no effect explains (a drift in time, a 50 Hz line). An effect in another form is "
        "answered right by the library's terms that can stand for it: a joint friction of "
        "another shape by position friction and/or the Coulomb level along the travel, a "
        "Stribeck curve below the Coulomb level by no Stribeck term, with or without viscous "
        "friction and a changed Coulomb level; recall is counted on the effects that every "
        "right answer holds.",
        "",
        f"- **identifiable cases** (the injected set is not itself ambiguous on its log: no "
        f"other candidate, fitted in an injected effect's place, explains the log as well; "
        f"{s['identifiable_exact']['n']} cases): exact effect sets "
        f"**{pct(s['identifiable_exact']['share'])}**, exact or the truth among the "
        "explanations reported as equivalent "
        f"{pct(s['identifiable_exact_or_reported_ambiguous']['share'])}",
        f"- not identifiable ({s['not_identifiable_covered']['n']} cases): reported ambiguous "
        f"or exact {pct(s['not_identifiable_reported_ambiguous_or_exact']['share'])}, the truth "
        f"among the reported explanations {pct(s['not_identifiable_covered']['share'])}; of "
        f"these, where another candidate explains the log as well "
        f"({s['ambiguous_truth_reported_ambiguous_or_exact']['n']} cases): reported ambiguous "
        f"or exact **{pct(s['ambiguous_truth_reported_ambiguous_or_exact']['share'])}**; where "
        f"an injected effect leaves no trace the log can show "
        f"({s['undetectable_rest_exact']['n']} cases): the rest found exactly "
        f"{pct(s['undetectable_rest_exact']['share'])}",
        f"- exact effect sets over all cases: **{s['exact_sets']} of {s['cases'] - s['errors']} "
        f"({s['exact_share']:.1%})**; with the library's forms only: "
        f"{s['exact_share_standard_forms']['share']:.1%} of {s['exact_share_standard_forms']['n']}",
        f"- the injected set among the explanations reported as equivalent (`ambiguous_with`): "
        f"{pct(s['exact_or_reported_ambiguous']['share'])}; wrong and not reported ambiguous: "
        f"{pct(s['wrong_and_not_reported_ambiguous']['share'])}",
        f"- ambiguity reported in {pct(s['ambiguity_reported']['share'])} of the cases "
        f"({pct(s['ambiguity_reported_when_exact']['share'])} of those had the exact set as "
        f"first answer); of the answers with no ambiguity, "
        f"{pct(s['unambiguous_answers_exact']['share'])} are exact "
        f"({s['unambiguous_answers_exact']['n']} cases)",
        f"- exact sets with every parameter within 10 %: {s['exact_with_params_within_10pct']} "
        f"of the {s.get('exact_sets_params_compared', s['exact_sets'])} whose effects are all "
        "in the library's form (with one in another form, how correlated terms share the curve "
        "is the model's choice, not the truth's); "
        f"parameter error median {pct(s['param_error_median'])}, 90th percentile "
        f"{pct(s['param_error_p90'])}",
        f"- unexplained residual flagged: {pct(s['flagged_when_disturbed']['share'])} of "
        f"{s['flagged_when_disturbed']['n']} disturbed cases, "
        f"{pct(s['flagged_when_clean']['share'])} of {s['flagged_when_clean']['n']} others",
        f"- crashes: {s['errors']}",
        "",
        "| effect | injected | found | missed | false positives | recall | precision | "
        "false-positive rate |",
        "|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for e, r in s["per_effect"].items():
        lines.append(
            f"| {e} | {r['injected']} | {r['found']} | {r['missed']} | {r['false_positives']} | "
            f"{pct(r['recall'])} | {pct(r['precision'])} | {pct(r['false_positive_rate'])} |"
        )
    lines += ["", "| experiment | cases | exact sets |", "|---|---:|---:|"]
    for x, r in s["by_experiment"].items():
        lines.append(f"| {x} | {r['n']} | {pct(r['share'])} |")
    lines += ["", "| mechanism | cases | exact sets |", "|---|---:|---:|"]
    for x, r in s["by_mechanism"].items():
        lines.append(f"| {x} | {r['n']} | {pct(r['share'])} |")
    lines += sensor_lines(s) + delay_lines(s)
    if s.get("effect_to_noise"):
        lines += ratio_lines(s["effect_to_noise"], selection)
    if others:
        lines += comparison({selection: s, **others})
    wrong = [o for o in outcomes if not o.error and not o.exact]
    lines += [
        "",
        "## The cases it did not get exactly",
        "",
        "| case | mechanism | experiment | injected | found | reported as equivalent | "
        "injected set equivalent to |",
        "|---:|---|---|---|---|---|---|",
    ]
    for o in wrong:
        lines.append(
            f"| {o.case.index} | {o.case.mechanism} | {o.case.experiment} "
            f"({o.case.options.get('waveform', '')}) | {', '.join(sorted(o.case.expected)) or '-'}"
            f"{' + ' + ', '.join(o.case.unexplained) if o.case.unexplained else ''} | "
            f"{', '.join(sorted(o.found)) or '-'} | "
            + "; ".join(f"{k} ~ {' / '.join(v)}" for k, v in sorted(o.ambiguous.items()))
            + " | "
            + "; ".join(f"{k} ~ {' / '.join(v)}" for k, v in sorted(o.truth_ambiguous.items()))
            + " |"
        )
    return "\n".join(lines) + "\n"


def _detail(o) -> dict:
    return {
        "case": o.case.index,
        "mechanism": o.case.mechanism,
        "experiment": o.case.experiment,
        "options": o.case.options,
        "sensors": o.case.sensors,
        "study": o.case.study,
        "injected": o.case.effects,
        "disturbances": o.case.disturbances,
        "found": sorted(o.found),
        "params": o.params,
        "param_errors": o.param_errors,
        "ambiguous_with": o.ambiguous,
        "truth_ambiguous_with": o.truth_ambiguous,
        "sensor_warnings": o.sensor_warnings,
        "unexplained_residual": o.unexplained,
        "residual_note": o.note,
        "error": o.error,
        "seconds": o.seconds,
    }


def _outcome(d, case) -> Outcome:
    o = Outcome(
        case,
        set(d["found"]),
        d["params"],
        d["unexplained_residual"],
        d["residual_note"],
        d.get("seconds", 0.0),
        d["error"],
    )
    o.param_errors, o.ambiguous = d["param_errors"], d["ambiguous_with"]
    o.truth_ambiguous = d["truth_ambiguous_with"]
    o.sensor_warnings = d.get("sensor_warnings", 0)
    return o


def _doc_only(args) -> int:
    """The document again from the stored answers (the cases drawn anew from the same seed),
    scored as :func:`designspace.identify.simulation.stress.score` scores now."""
    res = json.loads(args.results.read_text())
    by_index = {c.index: c for c in draw_cases(args.cases, args.seed)}
    outcomes = [_outcome(d, by_index[d["case"]]) for d in res["cases"]]
    ratio = [
        _outcome(
            d,
            Case(
                d["case"],
                d["mechanism"],
                d["experiment"],
                d["injected"],
                d["options"],
                study=d["study"],
            ),
        )
        for d in res.get("effect_to_noise_cases", [])
    ]
    summary = score(outcomes)  # the scoring as it is now, on the stored answers
    if ratio:
        summary["effect_to_noise"] = effect_to_noise(ratio)
        write_figure(summary["effect_to_noise"], FIGURES, args.selection)
    for k in ("wall_s", "identify_s_min_median_max", "selection"):
        if k in res["summary"]:
            summary[k] = res["summary"][k]
    res["summary"] = summary
    atomic_write_text(args.results, json.dumps(json_safe(res), indent=1))
    atomic_write_text(args.doc, markdown(summary, outcomes, args.seed))
    print(f"wrote {args.doc}")
    return 0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=360)
    ap.add_argument(
        "--ratio-reps",
        type=int,
        default=2,
        help="effect-to-noise cases per effect, rig, experiment and ratio (0: none)",
    )
    ap.add_argument("--seed", type=int, default=2026)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument(
        "--selection",
        default="greedy",
        choices=list(SELECTION_WORDS),
        help="the loop's selection method (designspace.identify.methods.loop.SELECTIONS)",
    )
    ap.add_argument(
        "--doc",
        default=None,
        help="default: docs/stress-test.md (greedy), docs/stress-test-convex.md (convex)",
    )
    ap.add_argument(
        "--doc-only",
        action="store_true",
        help="rewrite the document from benchmarks/results/stress_identify.json (no new run)",
    )
    args = ap.parse_args()
    args.results = _results_path(args.selection)
    if args.doc is None:
        args.doc = str(_doc_path(args.selection))
    if args.doc_only:
        return _doc_only(args)
    from rich.progress import Progress

    cases = draw_cases(args.cases, args.seed)
    ratio_cases = draw_ratio_cases(args.seed, args.ratio_reps, start=100_000)
    outcomes, ratio = [], []
    t0 = time.perf_counter()
    with ProcessPoolExecutor(args.workers) as pool, Progress() as bar:
        task = bar.add_task("stress cases", total=len(cases) + len(ratio_cases))
        for o in pool.map(run_case, cases, [args.selection] * len(cases)):
            outcomes.append(o)
            bar.advance(task)
        for o in pool.map(run_ratio_case, ratio_cases, [args.selection] * len(ratio_cases)):
            ratio.append(o)
            bar.advance(task)
    wall = time.perf_counter() - t0
    summary = score(outcomes)
    summary["wall_s"] = wall
    times = sorted(o.seconds for o in outcomes if not o.error)
    summary["identify_s_min_median_max"] = [times[0], times[len(times) // 2], times[-1]]
    summary["selection"] = args.selection
    if ratio:
        summary["effect_to_noise"] = effect_to_noise(ratio)
    out = args.results
    out.parent.mkdir(exist_ok=True)
    res = {
        "summary": summary,
        "cases": [_detail(o) for o in outcomes],
        "effect_to_noise_cases": [_detail(o) for o in ratio],
    }
    atomic_write_text(out, json.dumps(json_safe(res), indent=1))
    atomic_write_text(args.doc, markdown(summary, outcomes, args.seed))
    if ratio:  # after the results: a figure that cannot be drawn loses nothing (--doc-only)
        write_figure(summary["effect_to_noise"], FIGURES, args.selection)
    print(json.dumps(json_safe({k: v for k, v in summary.items() if k != "per_effect"}), indent=1))
    print(f"wrote {out} and {args.doc} ({wall:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
