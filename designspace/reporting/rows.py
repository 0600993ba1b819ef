"""A reproduction row: one paper figure beside the model's value, its unit, its section and why it
differs when it does (rendered by :func:`.reproduction.to_markdown`)."""

from __future__ import annotations

from dataclasses import dataclass

TOLERANCE = 0.03


@dataclass(frozen=True)
class Row:
    quantity: str
    paper: float
    model: float
    unit: str
    section: str
    note: str = ""  # what the model assumes (always shown)
    reason: str = ""  # why it differs (shown when it does)

    @property
    def rel_error(self) -> float:
        return (self.model - self.paper) / self.paper

    @property
    def status(self) -> str:
        return "reproduced" if abs(self.rel_error) <= TOLERANCE else "differs"

    def as_dict(self) -> dict:
        note = self.note
        if self.status == "differs":
            note = (self.reason or "no explanation recorded") + (
                f" ({self.note})" if self.note else ""
            )
        return {
            "quantity": self.quantity,
            "paper": self.paper,
            "model": float(self.model),
            "unit": self.unit,
            "rel_error": float(self.rel_error),
            "status": self.status,
            "note": note,
            "section": self.section,
        }
