"""Helpers the command-line modules share: a table on the terminal, and the requirements a design
is checked against."""

from __future__ import annotations

from ..reporting.format import fmt as _fmt


def _print_table(headers: list[str], rows: list[list], title: str | None = None) -> None:
    try:
        from rich.console import Console
        from rich.table import Table

        table = Table(title=title, show_lines=False)
        for h in headers:
            table.add_column(h)
        for r in rows:
            table.add_row(*[_fmt(x) for x in r])
        Console(width=160).print(table)
    except ImportError:  # pragma: no cover
        print("\t".join(headers))
        for r in rows:
            print("\t".join(_fmt(x) for x in r))


def _requirements_for(args, design):
    """The requirements to check a design against, and where they come from: ``--requirements``
    when given, else those its file records (an export from a study records the study's), else
    Table 1."""
    from ..design.schema import load_requirements, requirements_from_dict

    if args.requirements is not None:
        return load_requirements(args.requirements), str(args.requirements)
    recorded = (design.provenance or {}).get("requirements")
    if recorded is not None:
        where = f"{args.design}: provenance.requirements"
        return requirements_from_dict(recorded, where), (
            "recorded in the design file (provenance.requirements; --requirements to override)"
        )
    return load_requirements(None), "the paper's Table 1 (the default)"
