"""CLI: ``optimize`` (run or resume a study), ``worker`` (join one), ``pareto`` (its front)."""

from __future__ import annotations

from ..errors import SearchError
from ..files import write_json
from .terminal import progress


def _bar_update(update):
    def show(s: dict):
        if update is not None and s.get("target"):
            update(
                s["trials_complete"],
                s["target"],
                f"{s['feasible']} feasible, HV {s['hypervolume']:.4g}",
            )

    return show


def cmd_optimize(args) -> int:
    from ..catalogs import load_catalogs
    from ..design.schema import load_requirements
    from ..reporting.search_report import (
        front_rows,
        infeasible_report,
        mechanism_fronts,
        print_front,
    )
    from ..search import jobs

    mechanisms = None if args.mechanism == "both" else (args.mechanism,)
    if mechanisms:
        from ..models.mechanisms import get_mechanism

        try:
            get_mechanism(args.mechanism)
        except Exception as exc:
            raise SearchError(f"--mechanism: {exc}") from None
    req = load_requirements(args.requirements)
    cats = load_catalogs(args.catalogs)
    from ..search.problem import objective_set

    objectives = objective_set(args.objectives)
    suffix = "" if args.objectives == "drive" else f"-{args.objectives}"
    name = args.study or f"designspace-{args.method}-seed{args.seed}{suffix}"
    with progress("trials") as update:
        summary = jobs.run(
            args.storage,
            name,
            args.trials,
            method=args.method,
            seed=args.seed,
            workers=args.workers,
            requirements=req,
            mechanisms=mechanisms,
            catalogs=cats,
            heartbeat_s=args.heartbeat_s,
            progress=_bar_update(update),
            objectives=objectives,
        )
    study = jobs.load_study(jobs.open_storage(args.storage), name)
    rows = front_rows(study, cats)
    if args.json:
        fronts = mechanism_fronts(study, cats)
        write_json(
            {"summary": summary, "front": rows, "fronts": fronts}
            if rows
            else {"summary": summary, **infeasible_report(study)}
        )
    else:
        print(
            f"study {name}: {summary['trials_complete']} trials, {summary['feasible']} feasible, "
            f"hypervolume {summary['hypervolume']:.4g} (storage "
            f"{jobs._safe(jobs.storage_url(args.storage))})"
        )
        bound = study.user_attrs.get("comfort_bound_wk_m_s2")
        if bound is not None:
            print(f"comfort bound (the ideal actuator on the same ride): {bound:.4g} m/s^2")
        if rows:
            print_front(rows)
        else:
            rep = infeasible_report(study)
            print("no feasible design: " + rep["message"])
            for d in rep["least_violation"]:
                print(
                    f"  trial {d['trial']} ({d['mechanism']}): violation {d['violation']:.3g}; "
                    f"binding: {', '.join(d['binding'])}"
                )
    return 0 if rows else 1


def cmd_worker(args) -> int:
    from ..search import jobs

    jobs.worker(
        args.storage, args.study, args.trials, args.seed, args.heartbeat_s, args.until_target
    )
    return 0


def cmd_pareto(args) -> int:
    from ..catalogs import load_catalogs
    from ..reporting.search_report import front_rows, infeasible_report, print_front
    from ..search import jobs

    study = jobs.load_study(jobs.open_storage(args.storage), args.study)
    searched = study.user_attrs["settings"]["mechanisms"]
    if args.mechanism is not None and args.mechanism not in searched:
        raise SearchError(
            f"--mechanism {args.mechanism!r}: study {args.study!r} searched {', '.join(searched)}"
        )
    rows = front_rows(
        study, load_catalogs(args.catalogs), with_design=args.json, mechanism=args.mechanism
    )
    bound = study.user_attrs.get("comfort_bound_wk_m_s2")
    if args.json:
        write_json(rows)
        return 0 if rows else 1
    if bound is not None:
        print(f"comfort bound (the ideal actuator on the same ride): {bound:.4g} m/s^2")
    if rows:
        print_front(rows)
    else:
        print("no feasible design: " + infeasible_report(study)["message"])
    return 0 if rows else 1


def cmd_search_report(args) -> int:
    from ..files import write_doc_or_print
    from ..reporting.search_doc import search_report_markdown

    with progress("search trials") as update:
        text = search_report_markdown(args.trials, args.seed, update)
    write_doc_or_print(text, args.write_doc)
    return 0


def _positive(text: str) -> int:
    import argparse

    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if v <= 0:
        raise argparse.ArgumentTypeError(f"{v} must be at least 1")
    return v


def register(sub) -> None:
    import argparse

    from ..search.optuna_search import DEFAULT_METHOD, METHOD_LABELS, METHODS

    def storage(p):
        p.add_argument(
            "--storage",
            default=None,
            help="sqlite:///FILE (default .designspace/studies.db) or postgresql://USER@HOST/DB",
        )

    p = sub.add_parser(
        "optimize", help="search the catalogues for the best designs (an Optuna study)"
    )
    p.add_argument(
        "--requirements", default=None, help="requirements YAML (default: the paper's Table 1)"
    )
    p.add_argument(
        "--mechanism", default="both", help="both, or the name of one registered mechanism"
    )
    p.add_argument(
        "--trials", type=_positive, required=True, help="complete trials the study should have"
    )
    p.add_argument("--seed", type=int, default=0)
    storage(p)
    p.add_argument("--study", default=None, help="study name (default: from method and seed)")
    p.add_argument("--workers", type=_positive, default=1, help="worker processes on this machine")
    p.add_argument(
        "--method",
        choices=METHODS,
        default=DEFAULT_METHOD,
        # the same words as the Search page's choice (one table, optuna_search.METHOD_LABELS)
        help="; ".join(METHOD_LABELS.values()).replace("%", "%%") + f" (default: {DEFAULT_METHOD})",
    )
    p.add_argument(
        "--objectives",
        choices=["drive", "comfort"],
        default="drive",
        help="drive: moving mass, cost, acceleration margin (default); comfort: the design's own "
        "ride (Wk RMS with its actuator on the requirements' road), cost, moving mass",
    )
    p.add_argument(
        "--heartbeat-s", type=_positive, default=None, help="worker heartbeat interval [s]"
    )
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_optimize)

    p = sub.add_parser(
        "worker", help="join a study as one more worker (any machine that reaches the storage)"
    )
    storage(p)
    p.add_argument("--study", required=True)
    p.add_argument("--trials", type=_positive, required=True)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--heartbeat-s", type=_positive, default=None)
    # the workers optimize starts stop at the study's target (--trials of optimize)
    p.add_argument("--until-target", action="store_true", help=argparse.SUPPRESS)
    p.set_defaults(func=cmd_worker)

    p = sub.add_parser("pareto", help="print a study's Pareto front")
    storage(p)
    p.add_argument("--study", required=True)
    p.add_argument(
        "--mechanism",
        default=None,
        help="that mechanism's own front (default: the joint front of all mechanisms)",
    )
    p.add_argument(
        "--json",
        action="store_true",
        help="objects with trial, mechanism, objectives, feasible, design",
    )
    p.set_defaults(func=cmd_pareto)

    p = sub.add_parser(
        "search-report", help="the fronts and the paper's designs against them (docs/search.md)"
    )
    p.add_argument("--trials", type=_positive, default=300)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--write-doc", default=None, metavar="PATH")
    p.set_defaults(func=cmd_search_report)
