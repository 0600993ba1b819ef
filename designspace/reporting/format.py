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
