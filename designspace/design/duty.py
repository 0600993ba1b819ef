"""Duty cycles: the seat-side motion and load samples that the drive is sized against.

A duty cycle is a set of samples of relative seat position, seat speed, relative seat acceleration
and actuator force on the seat, each with the time it stands for. It comes either from a ride
simulation (a time series: RMS torque and spindle life are meaningful) or from the peaks of
Table 1 (corner points only: peak torque-speed checks, no RMS and no life).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from .schema import Requirements


@dataclass(frozen=True, eq=False)
class DutyCycle:
    """Samples of the seat motion and load (SI), with the time each one stands for.

    Attributes
    ----------
    seat_position_m : ndarray
        Seat position relative to the central position, positive up [m].
    seat_speed_m_s : ndarray
        Seat speed relative to the base [m/s].
    seat_accel_m_s2 : ndarray
        Seat acceleration relative to the base [m/s^2].
    seat_force_N : ndarray
        Actuator force on the seat, positive up [N].
    weight_s : ndarray
        Time each sample stands for [s].
    time_series : bool
        True for a simulated or measured time series (RMS and life are meaningful).
    source : str
        Where the samples come from.
    """

    seat_position_m: np.ndarray
    seat_speed_m_s: np.ndarray
    seat_accel_m_s2: np.ndarray
    seat_force_N: np.ndarray
    weight_s: np.ndarray
    time_series: bool
    source: str

    def __post_init__(self):
        n = len(self.seat_position_m)
        for name in ("seat_speed_m_s", "seat_accel_m_s2", "seat_force_N", "weight_s"):
            if len(getattr(self, name)) != n:
                raise ParameterError(
                    f"duty cycle: {name} has {len(getattr(self, name))} samples, not {n}"
                )
        if n == 0:
            raise ParameterError("duty cycle: no samples")

    @property
    def n(self) -> int:
        return len(self.seat_position_m)

    def reduced(self, max_samples: int = 400) -> DutyCycle:
        """At most ``max_samples`` samples that keep the extremes of force, speed and acceleration.

        The peak checks only need the extreme points; the RMS and the life use the kept samples
        with weights that preserve the total time, so they are estimates of the full-series values.
        """
        if self.n <= max_samples:
            return self
        keep = set()
        for arr in (self.seat_force_N, self.seat_speed_m_s, self.seat_accel_m_s2):
            order = np.argsort(np.abs(arr))
            keep.update(order[-max_samples // 8 :].tolist())
        rest = max_samples - len(keep)
        if rest > 0:
            keep.update(np.linspace(0, self.n - 1, rest).astype(int).tolist())
        idx = np.array(sorted(keep))
        w = np.full(idx.size, float(np.sum(self.weight_s)) / idx.size)
        return DutyCycle(
            self.seat_position_m[idx],
            self.seat_speed_m_s[idx],
            self.seat_accel_m_s2[idx],
            self.seat_force_N[idx],
            w,
            self.time_series,
            f"{self.source} (reduced to {idx.size} samples)",
        )


def duty_from_requirements(req: Requirements, n_positions: int = 9) -> DutyCycle:
    """Corner points of Table 1 at ``n_positions`` seat positions over the stroke.

    At each position: the peak force at the peak speed (both directions) and the peak force while
    accelerating at the peak relative acceleration from standstill (both directions).
    """
    z = np.linspace(-0.5 * req.stroke_m, 0.5 * req.stroke_m, n_positions)
    v, a, f = req.seat_speed_m_s, req.seat_accel_m_s2, req.seat_force_N
    corners = [(v, 0.0, f), (-v, 0.0, -f), (0.0, a, f), (0.0, -a, -f)]
    pos = np.repeat(z, len(corners))
    cv = np.array(corners * n_positions)
    return DutyCycle(
        pos, cv[:, 0], cv[:, 1], cv[:, 2], np.ones(pos.size), False, "Table 1 peaks (corner points)"
    )


def duty_from_series(
    time_s, seat_position_m, seat_speed_m_s, seat_accel_m_s2, seat_force_N, source: str
) -> DutyCycle:
    """A time series (e.g. a ride simulation) as a duty cycle; each sample stands for its step."""
    t = np.asarray(time_s, dtype=float)
    if t.size < 2 or np.any(np.diff(t) <= 0):
        raise ParameterError("duty cycle: time must increase")
    w = np.gradient(t)
    return DutyCycle(
        np.asarray(seat_position_m, float),
        np.asarray(seat_speed_m_s, float),
        np.asarray(seat_accel_m_s2, float),
        np.asarray(seat_force_N, float),
        w,
        True,
        source,
    )
