"""CLI: ``identify``, ``identify-report`` and ``rig`` (the measured-data loop)."""

from __future__ import annotations

import math
from pathlib import Path

from ..files import write_json
from ..reporting.format import fmt as _fmt
from .terminal import progress


def positive_float(text: str) -> float:
    """An argparse type: a positive finite number."""
    import argparse

    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not (math.isfinite(v) and v > 0):
        raise argparse.ArgumentTypeError(f"{text!r} must be a positive finite number")
    return v


WINDOW_HELP = (
    "use only the samples with T0 <= time_s < T1 (seconds; either side may be empty), "
    "to fit on some time blocks and validate on the others"
)


def _windowed(logs, text):
    from ..identify.data.window import parse_time_window, time_window

    if not text:
        return logs
    t0, t1 = parse_time_window(text)
    return [time_window(lg, t0, t1) for lg in logs]


def _warn(warnings) -> None:
    import sys

    for w in warnings:
        print(f"designspace: warning: {w}", file=sys.stderr)


def _effect_list(text):
    from ..errors import LogError
    from ..identify.model.effects import EFFECTS

    if not text:
        return None
    names = [n.strip() for n in text.split(",") if n.strip()]
    bad = [n for n in names if n not in EFFECTS]
    if bad or not names:
        raise LogError(
            f"--effects: {', '.join(bad) or repr(text)} is not an effect of the library "
            f"({', '.join(EFFECTS)})"
        )
    return names


def cmd_identify(args) -> int:
    from ..identify.data.logs import read_log
    from ..identify.methods.loop import identify_logs
    from ..identify.results.calibration import update_design
    from ..identify.results.report import contract_json
    from ..reporting.identification_report import write_report

    logs = _windowed([read_log(p) for p in args.logs], args.time_window)
    diag = identify_logs(logs, _effect_list(args.effects), selection=args.selection)
    js = contract_json(diag)
    _warn(js["warnings"])
    if args.report:
        write_report(diag, Path(args.report))
    if args.update:
        update_design(Path(args.update), diag, [str(p) for p in args.logs])
    if args.save_model:
        from ..files import atomic_write_text
        from ..identify.results.validation import model_yaml

        atomic_write_text(args.save_model, model_yaml(diag))
    if args.json:
        write_json(js)
    else:
        print(
            f"logs: {js['log']}  experiment: {js['experiment']}  channels: "
            f"{', '.join(js['channels'])}"
        )
        print(f"RMS error before: {js['before']}")
        print(f"RMS error after:  {js['after']}")
        if not js["effects_added"]:
            print("no effect added: the declared model explains the log")
        for e in js["effects_added"]:
            ps = ", ".join(
                f"{k} = {_fmt(v)}"
                + (f" ± {_fmt(e['uncertainty'][k])}" if k in e["uncertainty"] else "")
                for k, v in e["params"].items()
            )
            print(f"+ {e['effect']}: {ps} (error drop {e['error_drop']:.0%})\n    {e['evidence']}")
            if e["ambiguous_with"]:
                print(
                    f"    ambiguous with {' or '.join(e['ambiguous_with'])}: this log explains "
                    "them equally well (designspace rig --suggest LOG.csv names an experiment "
                    "that separates them)"
                )
        print(
            "candidates: "
            + ", ".join(
                f"{c['effect']} {c['score']:.2f}{'*' if c['accepted'] else ''}"
                for c in js["candidates"]
            )
        )
        if js["unexplained_residual"]:
            print(f"unexplained residual: {js['residual_note']}")
    return 0


def cmd_validate(args) -> int:
    from ..files import atomic_write_text
    from ..identify.data.logs import read_log
    from ..identify.results.validation import load_model, validate_log

    model = load_model(args.model)
    (log,) = _windowed([read_log(args.log)], args.time_window)
    res = validate_log(log, model, str(args.model))
    _warn(res["warnings"])
    pred = res.pop("predictions")
    if args.predictions:
        import pandas as pd

        atomic_write_text(
            args.predictions, pd.DataFrame(pred).to_csv(index=False, float_format="%.10g")
        )
    if args.json:
        write_json(res)
    else:
        print(
            f"log: {res['log']}  model fitted on: {res['model_fitted_on']}  ({res['samples']} "
            "samples, none masked)"
        )
        for key, b in res["before"].items():
            a = res["after"][key]
            if b is not None:
                print(
                    f"{key}: declared model {_fmt(b)}, fitted model {_fmt(a)} "
                    f"(relative {res['relative_error_before'][key]:.2%} -> "
                    f"{res['relative_error_after'][key]:.2%}; filtered "
                    f"{res['relative_error_filtered_before'][key]:.2%} -> "
                    f"{res['relative_error_filtered_after'][key]:.2%})"
                )
        for key, verdict in res["verdict"].items():
            v = res["against_noise_after"][key]
            print(
                f"{key} where the identification compares: {_fmt(v['rms'])} against a noise "
                f"floor of {_fmt(v['noise_floor'])}: {verdict}"
            )
    return 0


def cmd_identify_report(args) -> int:
    from ..files import write_doc_or_print
    from ..reporting.identification_report import identification_markdown

    with progress("virtual-rig logs") as update:
        text = identification_markdown(update)
    write_doc_or_print(text, args.write_doc)
    return 0


def cmd_emps_report(args) -> int:
    from pathlib import Path

    from ..files import check_output_path
    from ..reporting.real_log_report import run_study, write_emps_doc

    if args.write_doc:
        check_output_path(args.write_doc, "--write-doc")
    with progress("EMPS fits and validations") as update:
        study = run_study(progress=update)
    if args.write_doc:
        write_emps_doc(Path(args.write_doc), study, figures=not args.no_figures)
    else:
        from ..reporting.real_log_report import emps_markdown

        print(emps_markdown(study))
    return 0


def cmd_rig(args) -> int:
    from ..errors import LogError, ParameterError
    from ..files import read_yaml
    from ..identify.data.logs import read_log
    from ..identify.simulation.virtual_rig import PAPER_DESIGN1_RIG, write_experiment
    from ..models.mechanisms import get_mechanism

    if args.suggest:
        from ..identify.methods.loop import identify_logs
        from ..identify.simulation.experiment_design import suggest, suggestion_lines

        log = read_log(args.suggest)
        if get_mechanism(log.declared.mechanism).axis_log:
            raise LogError(
                f"{args.suggest}: --suggest: the virtual rig simulates seat mechanisms only"
            )
        for line in suggestion_lines(suggest(log, identify_logs([log]))):
            print(line)
        if not args.output:
            return 0
    if not args.output:
        raise LogError("rig: give the output LOG.csv (or --suggest LOG.csv)")
    declared = PAPER_DESIGN1_RIG
    if args.like:
        like = read_log(args.like)
        if get_mechanism(like.declared.mechanism).axis_log:
            raise LogError(f"{args.like}: --like: the virtual rig simulates seat mechanisms only")
        declared = like.declared.as_dict()
    effects = read_yaml(args.effects) if args.effects else {}
    kw = {
        k: v
        for k, v in (
            ("frequency_Hz", args.frequency_Hz),
            ("duration_s", args.duration_s),
            ("speed_rad_s", args.speed_rad_s),
            ("waveform", args.waveform),
        )
        if v is not None
    }
    try:
        path = write_experiment(
            args.output,
            declared,
            effects or {},
            experiment=args.experiment,
            seed=args.seed,
            **kw,
        )
    except ParameterError as exc:  # the effects file names what the rig cannot inject
        raise LogError(f"{args.effects or 'rig'}: {exc}") from None
    print(path)
    return 0


def register(sub) -> None:
    p = sub.add_parser(
        "identify", help="identify missing effects from rig logs (CSV + YAML sidecar)"
    )
    p.add_argument("logs", nargs="+", metavar="LOG.csv")
    p.add_argument("--json", action="store_true")
    p.add_argument(
        "--report", default=None, metavar="DIR", help="write plots, tables and parameters to DIR"
    )
    p.add_argument(
        "--update",
        default=None,
        metavar="DESIGN.yaml",
        help="write the identified effects into the design's calibration",
    )
    p.add_argument(
        "--save-model",
        default=None,
        metavar="MODEL.yaml",
        help="write the fitted model (declared quantities and every effect added)",
    )
    p.add_argument("--time-window", default=None, metavar="T0:T1", help=WINDOW_HELP)
    p.add_argument(
        "--effects",
        default=None,
        metavar="A,B,...",
        help="consider only these effects of the library (say, a reference model's terms)",
    )
    p.add_argument(
        "--selection",
        default="greedy",
        choices=["greedy", "convex"],
        help="how effects are chosen: forward by held-out gain (greedy, the default) or a "
        "group-lasso path chosen by blocked cross-validation (convex); docs/stress-test.md "
        "compares them",
    )
    p.set_defaults(func=cmd_identify)
    p = sub.add_parser("validate", help="apply a fitted model to another log, without refitting")
    p.add_argument("log", metavar="LOG.csv")
    p.add_argument(
        "--model", required=True, metavar="MODEL.yaml", help="written by identify --save-model"
    )
    p.add_argument("--json", action="store_true")
    p.add_argument("--predictions", default=None, metavar="OUT.csv", help="one row per input row")
    p.add_argument("--time-window", default=None, metavar="T0:T1", help=WINDOW_HELP)
    p.set_defaults(func=cmd_validate)
    p = sub.add_parser(
        "identify-report", help="virtual-rig table for every effect (docs/identification.md)"
    )
    p.add_argument("--write-doc", default=None, metavar="PATH")
    p.set_defaults(func=cmd_identify_report)
    p = sub.add_parser(
        "emps-report",
        help="the EMPS real log against the published reference model (docs/emps.md)",
    )
    p.add_argument("--write-doc", default=None, metavar="PATH")
    p.add_argument("--no-figures", action="store_true", help="the text only, no PNG figures")
    p.set_defaults(func=cmd_emps_report)
    p = sub.add_parser("rig", help="write a virtual-rig log of one experiment")
    p.add_argument("output", metavar="LOG.csv", nargs="?", default=None)
    p.add_argument(
        "--suggest",
        default=None,
        metavar="LOG.csv",
        help="identify LOG.csv and, for each ambiguity, print the experiment that separates it",
    )
    p.add_argument(
        "--like", default=None, metavar="LOG.csv", help="simulate the hardware this log declares"
    )
    p.add_argument("--waveform", default=None, choices=["sine", "multisine", "chirp"])
    p.add_argument("--speed-rad-s", type=positive_float, default=None)
    p.add_argument(
        "--experiment",
        default="slow_sine",
        choices=["slow_sine", "presliding", "spring", "locked", "speed_step", "free"],
    )
    p.add_argument(
        "--effects", default=None, metavar="EFFECTS.yaml", help="mapping effect -> parameters"
    )
    p.add_argument("--frequency-Hz", type=positive_float, default=None)
    p.add_argument("--duration-s", type=positive_float, default=None)
    p.add_argument("--seed", type=int, default=0)
    p.set_defaults(func=cmd_rig)
