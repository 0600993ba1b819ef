"""Number formatting shared by the terminal tables and the generated reports."""

from __future__ import annotations


def fmt(v) -> str:
    """Short human form of a value: 4 significant digits, lists in brackets, None as '-'."""
    if v is None:
        return "-"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(fmt(x) for x in v) + "]"
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


# the unit a person reads a quantity in (the glossary's choice): stresses in MPa, strokes and
# lengths in mm, ratios without a unit
DISPLAY_UNITS = {"Pa": ("MPa", 1e-6), "m": ("mm", 1e3), "1": ("-", 1.0)}


def display(value, unit: str):
    """``(value, unit)`` in the unit a person reads (:data:`DISPLAY_UNITS`); ranges and lists
    element-wise, non-numbers unchanged."""
    shown, factor = DISPLAY_UNITS.get(unit, (unit, 1.0))
    if isinstance(value, (list, tuple)):
        return [display(v, unit)[0] for v in value], shown
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return value * factor, shown
    return value, shown


def display_unit(unit: str) -> str:
    """The unit a person reads a quantity of ``unit`` in (:data:`DISPLAY_UNITS`)."""
    return DISPLAY_UNITS.get(unit, (unit, 1.0))[0]


def limit_text(limit) -> str:
    """A check's limit (already in its display unit) as text: a range as "lo to hi"."""
    return " to ".join(fmt(x) for x in limit) if isinstance(limit, list) else fmt(limit)


def markdown_table(rows, columns: list[str] | None = None) -> str:
    """``rows`` (a DataFrame, or dicts) as a Markdown table: each cell's text as :func:`fmt` gives
    it, booleans as "yes" and "**no**", a "|" in a cell escaped and a line break made a space.
    (The dashboard's overview draws its tables so: a page of Markdown needs none of the table
    widget's scripts, half a second of a first visit.)"""
    if hasattr(rows, "to_dict"):
        columns = list(rows.columns) if columns is None else columns
        rows = rows.to_dict("records")
    rows = list(rows)
    if columns is None:
        columns = list(rows[0]) if rows else []
    if not columns:
        return ""

    def cell(v) -> str:
        text = ("yes" if v else "**no**") if isinstance(v, bool) else fmt(v)
        return text.replace("|", "\\|").replace("\r", " ").replace("\n", " ")

    out = ["| " + " | ".join(cell(c) for c in columns) + " |", "|" + "---|" * len(columns)]
    out += ["| " + " | ".join(cell(r.get(c)) for c in columns) + " |" for r in rows]
    return "\n".join(out)
