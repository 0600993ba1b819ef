"""The calibration contract between identification and design: which design parameter an
identified effect gives, under which reported key, in which unit and physical range, and its
default when nothing was identified.

``designspace identify --update`` writes each identified effect's parameters into a design file's
``calibration`` block, under the effect's name (``calibration: {EFFECT: {KEY: value}, provenance:
{...}}``); the evaluation reads the design parameters back through :func:`calibrated_values`,
which looks each target's keys up in every effect's entry. Neither side names the other's effects:
an effect declares the design parameters it calibrates (``Effect.calibrates``, checked against
this table by the tests), and a design parameter names only the reported keys that give it.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from .errors import DesignError

__all__ = ["CALIBRATION", "PROVENANCE_KEY", "TARGETS", "CalibrationTarget", "calibrated_values"]

PROVENANCE_KEY = "provenance"  # the block's entry that records where the calibration came from


@dataclass(frozen=True)
class CalibrationTarget:
    """One design parameter that identification may calibrate.

    Attributes
    ----------
    parameter : str
        The field of :class:`~designspace.design.evaluate.DesignParameters` it sets.
    keys : tuple of str
        The reported parameter names that give it, the first one found wins.
    unit : str
        Its unit (``"1"`` for a ratio).
    low, high : float
        Its physical range (both ends included).
    default : float
        Its value when no effect gives it.
    deprecated_keys : tuple of str
        Older names still read, with a :class:`DeprecationWarning`.
    """

    parameter: str
    keys: tuple[str, ...]
    unit: str
    low: float
    high: float
    default: float
    deprecated_keys: tuple[str, ...] = ()

    def check(self, value: Any, where: str) -> float:
        """``value`` as a float inside the physical range, or a one-line :class:`DesignError`
        naming ``where``."""
        ok = (
            isinstance(value, (int, float))
            and not isinstance(value, bool)
            and math.isfinite(value)
            and self.low <= value <= self.high
        )
        if not ok:
            raise DesignError(
                f"{where}: {value!r} outside its physical range [{self.low:g}, "
                f"{self.high:g}] {self.unit}"
            )
        return float(value)


CALIBRATION: tuple[CalibrationTarget, ...] = (
    # the delivered torque per reference torque (K_m in the paper, §6.5)
    CalibrationTarget("torque_constant", ("torque_constant",), "1", 1e-3, 100.0, 1.0, ("K_m",)),
    # the Coulomb friction at the motor shaft (the drive overcomes it in the duty cycle)
    CalibrationTarget(
        "coulomb_friction_Nm", ("total_coulomb_Nm", "coulomb_Nm"), "N m", 0.0, 1e3, 0.0
    ),
)
TARGETS: dict[str, CalibrationTarget] = {t.parameter: t for t in CALIBRATION}


def _entries(calibration: Mapping[str, Any]):
    for effect, params in calibration.items():
        if effect != PROVENANCE_KEY and isinstance(params, Mapping):
            yield effect, params


def calibrated_values(
    calibration: Mapping[str, Any] | None, mechanism: str | None = None
) -> dict[str, float]:
    """Every design parameter of :data:`CALIBRATION` from a design file's calibration block.

    Parameters
    ----------
    calibration : mapping or None
        The design's ``calibration`` block: effect name -> its reported parameters (SI), and
        the ``provenance``.
    mechanism : str, optional
        The design's mechanism: a calibration whose provenance names another one is refused
        (its parameters are in that mechanism's units).

    Returns
    -------
    dict of str to float
        Design parameter -> its value in its target's unit (``torque_constant`` [1],
        ``coulomb_friction_Nm`` [N m]): the identified value where an effect's entry reports
        one of the target's keys, its default otherwise.

    Raises
    ------
    DesignError
        One line naming ``calibration.EFFECT.KEY`` when a value is outside its range.
    """
    cal = calibration or {}
    prov = cal.get(PROVENANCE_KEY)
    source = prov.get("mechanism") if isinstance(prov, Mapping) else None
    if mechanism is not None and source is not None and source != mechanism:
        raise DesignError(
            f"calibration.{PROVENANCE_KEY}.mechanism: the calibration comes from a {source!r} "
            f"log, the design is a {mechanism!r}; a calibration applies to a design of its own "
            "mechanism only"
        )
    out = {}
    for target in CALIBRATION:
        out[target.parameter] = target.default
        found = _lookup(cal, target)
        if found is not None:
            where, value = found
            out[target.parameter] = target.check(value, where)
    return out


def _lookup(cal: Mapping[str, Any], target: CalibrationTarget):
    for key in target.keys:
        for effect, params in _entries(cal):
            if key in params:
                return f"calibration.{effect}.{key}", params[key]
    for key in target.deprecated_keys:
        for effect, params in _entries(cal):
            if key in params:
                warnings.warn(
                    f"calibration.{effect}.{key} is deprecated: name it "
                    f"calibration.{effect}.{target.keys[0]}",
                    DeprecationWarning,
                    stacklevel=3,
                )
                return f"calibration.{effect}.{key}", params[key]
    return None
