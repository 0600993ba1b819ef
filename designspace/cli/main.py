"""The ``designspace`` entry point: the parser, the design sub-commands, and one-line errors."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from ..errors import DesignspaceError
from ..files import write_json
from . import identify as _identify_cli
from . import ride as _ride_cli
from . import search as _search_cli
from .common import _print_table, _requirements_for


def cmd_evaluate(args) -> int:
    from ..catalogs import load_catalogs
    from ..design.evaluate import evaluate
    from ..design.schema import load_design
    from ..search.problem import design_objectives

    catalogs = load_catalogs(args.catalogs)
    design = load_design(args.design)
    req, req_from = _requirements_for(args, design)
    duty = _duty(req)
    ev = evaluate(design, req, catalogs, duty=duty)
    if args.json:
        write_json(
            {
                **ev.to_json_dict(),
                "requirements_from": req_from,
                "requirements": req.model_dump(mode="json"),
                "objectives": design_objectives(design, req, catalogs, duty, ev),
            }
        )
    else:
        print(f"requirements: {req_from}")
        rows = [
            [
                c.name,
                c.value,
                c.limit,
                c.unit,
                ("pass" if c.passed else "FAIL")
                + ("" if c.severity == "required" else " (advisory)"),
            ]
            for c in ev.checks
        ]
        _print_table(
            ["check", "value", "limit", "unit", "result"],
            rows,
            title=f"{design.name} ({design.mechanism}) against {req.source}",
        )
        n_fail = sum(not c.passed and c.severity == "required" for c in ev.checks)
        print(f"{len(ev.checks)} checks, {n_fail} required check(s) failed")
    return 1 if (args.strict and not ev.passed) else 0


def cmd_reproduce(args) -> int:
    from ..catalogs import load_catalogs
    from ..files import atomic_write_text
    from ..reporting.reproduction import reproduction_rows, to_markdown

    catalogs = load_catalogs(args.catalogs)
    rows = reproduction_rows(catalogs)
    if args.write_doc:
        atomic_write_text(args.write_doc, to_markdown(rows, catalogs))
    if args.json:
        write_json([r.as_dict() for r in rows])
    elif not args.write_doc:
        _print_table(
            ["quantity", "paper", "model", "unit", "error", "status"],
            [[r.quantity, r.paper, r.model, r.unit, f"{r.rel_error:+.1%}", r.status] for r in rows],
        )
    return 0


def cmd_export(args) -> int:
    from ..catalogs import load_catalogs
    from ..design.export import export_yaml
    from ..design.schema import load_design, load_requirements
    from ..errors import DesignError
    from ..files import atomic_write_text, dump_yaml

    if args.study is not None or args.trial is not None:
        from ..reporting.search_report import trial_export
        from ..search import jobs

        if args.design is not None:
            raise DesignError("export: give a design file or --study/--trial, not both")
        if args.study is None or args.trial is None:
            raise DesignError("export: --study and --trial go together")
        study = jobs.load_study(jobs.open_storage(args.storage), args.study)
        data = trial_export(
            study, jobs.trial_by_number(study, args.trial), load_catalogs(args.catalogs)
        )
        path = atomic_write_text(
            args.output, "# designspace design export (SI units)\n" + dump_yaml(data)
        )
        print(path)
        return 0
    if args.design is None:
        raise DesignError("export: give a design file, or --study and --trial")
    req = load_requirements(args.requirements)
    path = export_yaml(
        load_design(args.design),
        args.output,
        req,
        load_catalogs(args.catalogs),
        seed=args.seed,
        duty=_duty(req),
    )
    print(path)
    return 0


def _duty(req):
    """The ride duty cycle of requirements that carry one (``requirements --from-ride``)."""
    if req.duty_cycle is None:
        return None
    from ..ride.scenarios import duty_cycle

    return duty_cycle(req.duty_cycle)


def cmd_catalog(args) -> int:
    from ..catalogs import load_catalogs

    cats = load_catalogs(args.catalogs)
    if args.gaps:
        from ..design.data_gaps import catalog_gaps

        gaps = catalog_gaps(cats)
        if args.json:
            write_json(gaps)
        else:
            _print_table(
                ["check", "family", "column", "rows without it"],
                [[g["check"], g["family"], g["column"], ", ".join(g["rows"]) or "-"] for g in gaps],
            )
        return 0
    if args.family:
        fam = cats[args.family]
        df = fam.to_dataframe()
        if args.json:
            sys.stdout.write(df.to_json(orient="records", indent=1) + "\n")
        else:
            print(df.to_string(max_colwidth=40))
    else:
        summary = {name: {"rows": len(f), "sha256": f.sha256} for name, f in cats.families.items()}
        if args.json:
            write_json(summary)
        else:
            _print_table(
                ["family", "rows", "sha256"],
                [[k, v["rows"], v["sha256"][:12]] for k, v in summary.items()],
            )
    return 0


class OneLineParser(argparse.ArgumentParser):
    """Usage errors as one line on stderr with exit status 2 (``--help`` still shows the usage)."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    ap = OneLineParser(prog="designspace", description="Active car-seat suspension design tool")
    ap.add_argument(
        "--catalogs", default=None, help="catalogue folder (default: the bundled catalogs/)"
    )
    sub = ap.add_subparsers(dest="command", required=True)

    p = sub.add_parser("evaluate", help="check a design file against the requirements")
    p.add_argument("design")
    p.add_argument(
        "--requirements", default=None, help="requirements YAML (default: the paper's Table 1)"
    )
    p.add_argument("--json", action="store_true")
    p.add_argument("--strict", action="store_true", help="exit 1 when a required check fails")
    p.set_defaults(func=cmd_evaluate)

    p = sub.add_parser("reproduce", help="reproduce the reference paper's numbers")
    p.add_argument("--json", action="store_true")
    p.add_argument(
        "--write-doc",
        default=None,
        metavar="PATH",
        help="write the markdown report (docs/reproduction.md)",
    )
    p.set_defaults(func=cmd_reproduce)

    p = sub.add_parser(
        "export", help="export a design with its evaluation summary and provenance (YAML)"
    )
    p.add_argument("design", nargs="?", default=None, help="a design file (or --study and --trial)")
    p.add_argument("--storage", default=None, help="study storage URL (default: the local store)")
    p.add_argument("--study", default=None, help="export a trial of this study")
    p.add_argument("--trial", type=int, default=None, help="the trial number (designspace pareto)")
    p.add_argument("-o", "--output", required=True)
    p.add_argument("--requirements", default=None)
    p.add_argument("--seed", type=int, default=None, help="search seed to record")
    p.set_defaults(func=cmd_export)

    p = sub.add_parser("catalog", help="validate and list the catalogues")
    p.add_argument("family", nargs="?")
    p.add_argument("--json", action="store_true")
    p.add_argument(
        "--gaps",
        action="store_true",
        help="per required check, the catalogue rows that lack the data it needs",
    )
    p.set_defaults(func=cmd_catalog)

    _ride_cli.register(sub)
    _identify_cli.register(sub)
    _search_cli.register(sub)
    return ap


def check_outputs(args) -> None:
    """Every output path of a command checked before any work (one-line errors, exit 2)."""
    from pathlib import Path

    from ..errors import OutputError
    from ..files import check_output_path

    for attr, flag in (
        ("output", "-o"),
        ("write_doc", "--write-doc"),
        ("plot", "--plot"),
        ("save_model", "--save-model"),
        ("predictions", "--predictions"),
    ):
        value = getattr(args, attr, None)
        if value:
            check_output_path(value, flag)
    if getattr(args, "command", None) == "rig" and args.output:
        out = Path(args.output)
        if out.suffix != ".csv":
            raise OutputError(
                f"rig {out}: a log is NAME.csv (its sidecar NAME.yaml is written beside it)"
            )
        check_output_path(out.with_suffix(".yaml"), "rig sidecar")
    report = getattr(args, "report", None)
    if report:
        rp = Path(report)
        if rp.exists() and not rp.is_dir():
            raise OutputError(f"--report {rp}: is a file, not a folder")
        check_output_path(rp / "report.md" if rp.is_dir() else rp, "--report")
    update = getattr(args, "update", None)
    if update:
        up = Path(update)
        if not up.is_file():
            raise OutputError(f"--update {up}: design file not found")
        check_output_path(up, "--update")


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        check_outputs(args)
        code = args.func(args)
        sys.stdout.flush()  # a full disk or closed pipe on stdout shows here, not at exit
        return code
    except DesignspaceError as exc:
        print(f"designspace: error: {excerpt(str(exc))}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # pragma: no cover - the reader went away: nothing more to say
        return 0
    except OSError as exc:  # writing the output failed (a full disk on stdout, say)
        print(
            f"designspace: error: cannot write the output: {exc.strerror or exc}", file=sys.stderr
        )
        return 2


MAX_MESSAGE = 400  # characters of an error message; longer ones keep their start and end


def excerpt(message: str) -> str:
    """An error message of at most ``MAX_MESSAGE`` characters: a message that quotes a huge
    input keeps the file and field it names (its start) and the cause (its end)."""
    if len(message) <= MAX_MESSAGE:
        return message
    return message[:250] + " [...] " + message[-(MAX_MESSAGE - 257) :]


if __name__ == "__main__":
    sys.exit(main())
