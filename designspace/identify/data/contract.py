"""The rig-log contract's vocabulary (``../shared/rig-log-format.md``): required and optional
columns, experiments, declared fields with their physical ranges, sensor defaults, and the frozen
:class:`Declared` and :class:`RigLog` that every reader returns."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ...calibration import TARGETS
from ...errors import LogError

REQUIRED_COLUMNS = (
    "time_s",
    "motor_angle_rad",
    "motor_speed_rad_s",
    "torque_ref_Nm",
    "seat_position_m",
)


OPTIONAL_COLUMNS = ("seat_accel_m_s2", "angle_ref_rad")


EXPERIMENTS = ("slow_sine", "presliding", "spring", "locked", "speed_step", "free")


DECLARED_FIELDS = {
    # name: (min, max) physical range
    "lever_length_m": (1e-3, 5.0),
    "central_height_m": (1e-4, 5.0),
    "screw_lead_m": (1e-4, 0.2),
    "carrier_mass_kg": (0.0, 1e4),
    "seat_mass_kg": (0.0, 1e4),
    "drive_inertia_kg_m2": (1e-8, 10.0),
    # the torque constant's range is the calibration contract's (one range for one quantity)
    "torque_constant": (TARGETS["torque_constant"].low, TARGETS["torque_constant"].high),
    "spring_stiffness_N_m": (0.0, 1e9),
    "spring_preload_N": (-1e6, 1e6),
    "coulomb_friction_Nm": (0.0, 1e3),
    "gravity_m_s2": (0.0, 30.0),
}


# sensor resolutions when the sidecar's optional ``sensors`` mapping does not give them (paper §5.2)
DEFAULT_ENCODER_COUNTS = 131072  # rotary encoder counts per revolution in identification mode


DEFAULT_POSITION_RESOLUTION_M = 2e-6  # linear (seat-position) encoder resolution [m]


SENSOR_FIELDS = {
    # name: (min, max)
    "encoder_counts_per_rev": (1.0, 1e9),
    "seat_position_resolution_m": (1e-12, 1e-2),
    "torque_noise_rms": (0.0, 1e6),
}


# plausibility limits that catch unit mistakes (degrees for radians, mm for m)
MAX_SPEED_RAD_S = 2000.0


MAX_TORQUE_NM = 2000.0


@dataclass(frozen=True)
class Declared:
    mechanism: str
    lever_length_m: float
    central_height_m: float
    screw_lead_m: float
    carrier_mass_kg: float
    seat_mass_kg: float
    drive_inertia_kg_m2: float
    torque_constant: float
    spring_stiffness_N_m: float
    spring_preload_N: float
    coulomb_friction_Nm: float
    gravity_m_s2: float
    viscous_Nm_s_rad: float = 0.0  # declared viscous friction (axes declare it)
    gear_ratio: float = 1.0  # motor turns per output turn (a rotary axis)
    unbalance_torque_Nm: float = 0.0  # an unbalanced load's torque amplitude (a rotary axis)

    def as_dict(self) -> dict[str, Any]:
        return dict(self.__dict__)


@dataclass(frozen=True)
class RigLog:
    csv_path: Path
    experiment: str
    description: str
    excitation: Mapping[str, Any]
    declared: Declared
    data: Mapping[str, np.ndarray]
    extra_columns: tuple[str, ...] = field(default=())
    # the sensors as the data show them (:mod:`.sensors`), a declared figure where they show none
    sensors: Mapping[str, float] = field(default_factory=dict)
    window_s: tuple[float, float] | None = None  # the time window kept (None: the whole log)
    warnings: tuple[str, ...] = ()  # plausibility warnings (the data may still be right)
    declared_sensors: Mapping[str, float] = field(default_factory=dict)  # the sidecar's own
    declared_values: Mapping[str, float] = field(default_factory=dict)  # the sidecar's numbers

    @property
    def n(self) -> int:
        return len(self.data["time_s"])

    @property
    def dt_s(self) -> float:
        return float(np.median(np.diff(self.data["time_s"])))


def sidecar_path(csv_path: str | Path) -> Path:
    return Path(csv_path).with_suffix(".yaml")


def ranged(v, where: str, lo: float, hi: float, what: str = "physical range") -> float:
    """A finite number within ``[lo, hi]``, or a one-line error naming ``where``."""
    x = number(v, where)
    if not lo <= x <= hi:
        raise LogError(f"{where}: {x:g} outside its {what} [{lo:g}, {hi:g}]")
    return x


def number(v, where: str) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise LogError(f"{where}: {v!r} is not a finite number")
    return float(v)


def read_sensors(meta: Mapping[str, Any], label: str) -> dict[str, float]:
    """The optional ``sensors`` mapping: resolutions that replace the defaults of paper §5.2."""
    sensors = meta.get("sensors")
    if sensors is None:
        return {}
    if not isinstance(sensors, dict):
        raise LogError(f"{label}: field sensors is not a mapping")
    out = {}
    for name, v in sensors.items():
        if name not in SENSOR_FIELDS:
            raise LogError(
                f"{label}: field sensors.{name}: unknown (valid: {', '.join(SENSOR_FIELDS)})"
            )
        lo, hi = SENSOR_FIELDS[name]
        out[name] = ranged(v, f"{label}: field sensors.{name}", lo, hi, "range")
    return out
