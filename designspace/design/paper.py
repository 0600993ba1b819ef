"""The reference paper's two designs, one bundled design file per mechanism (``designs/``)."""

from __future__ import annotations

from pathlib import Path

from ..models.mechanisms import KEMPE, SCOTT_RUSSELL

DESIGNS_DIR = Path(__file__).resolve().parents[2] / "designs"
# designs/design<N>_<mechanism name>.yaml
DESIGN1 = DESIGNS_DIR / f"design1_{SCOTT_RUSSELL.name}.yaml"
DESIGN2 = DESIGNS_DIR / f"design2_{KEMPE.name}.yaml"
PAPER_DESIGNS = {SCOTT_RUSSELL.name: DESIGN1, KEMPE.name: DESIGN2}
"""The paper's design of each mechanism: the search's template for masses, efficiencies,
stiffness assumptions, joints and materials."""
