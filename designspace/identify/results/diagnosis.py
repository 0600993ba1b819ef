"""What a diagnosis holds: the fitted effects and the before/after errors of every channel."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..model.nominal import Context


@dataclass
class Fitted:
    effect: str
    nl: float | tuple[float, float] | None  # the value, or the value and a shape
    coef: np.ndarray
    params: dict
    uncertainty: dict
    evidence: str
    error_drop: float
    score: float
    ambiguous_with: list[str] = field(default_factory=list)  # equally good alternatives


@dataclass
class Diagnosis:
    contexts: list[Context]
    effects_added: list[Fitted] = field(default_factory=list)
    candidates: list[dict] = field(default_factory=list)
    before: dict = field(default_factory=dict)
    after: dict = field(default_factory=dict)
    unexplained: bool = False
    residual_note: str = ""
    residuals_after: dict = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)  # plausibility warnings on the logs
    selection: str = "greedy"  # the selection method (:data:`SELECTIONS`)
    floor: dict = field(default_factory=dict)  # each channel's measured sensor floor (RMS key)
    weak_evidence: list[str] = field(default_factory=list)  # candidates not taken, with evidence


def clean(d: Mapping[str, Any]) -> dict:
    out = {}
    for k, v in d.items():
        if isinstance(v, (np.floating, np.integer)):
            v = v.item()
        out[k] = v
    return out
