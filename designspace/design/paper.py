"""The reference paper's two designs, one bundled design file per mechanism (``designs/``): each
mechanism's template (:attr:`~designspace.models.mechanisms.Mechanism.template`)."""

from __future__ import annotations

from ..models.mechanisms import DESIGNS_DIR, KEMPE, SCOTT_RUSSELL, search_mechanisms

__all__ = ["DESIGNS_DIR", "DESIGN1", "DESIGN2", "paper_designs"]

DESIGN1 = SCOTT_RUSSELL.template_path()
DESIGN2 = KEMPE.template_path()


def paper_designs() -> dict:
    """Mechanism name -> its template design file, for every mechanism the search offers (a
    mechanism registered later, with a template, is included from then on)."""
    return {m.name: m.template_path() for m in search_mechanisms()}
