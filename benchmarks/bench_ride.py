"""Ride covariance sweep: 60 q values for FAS and FASr with the exact wheelbase delay (the
stationary covariance in the closed loop's modes), on one core.

Two figures: ``cold``, every gain computed (the process's gain cache emptied before each run),
and ``cached``, the same sweep at another speed, road class and rear-input correlation each run,
whose gains the cache holds (a gain depends on neither the speed nor the road). Min and median
over five runs, after one warm-up.

    python benchmarks/bench_ride.py
"""

from __future__ import annotations

import statistics
import time

from designspace.ride import control
from designspace.ride.model import ride_parameters
from designspace.ride.tradeoff import comfort_tradeoff, default_q_grid

CONTROLLERS = ("FAS", "FASr")


def _sweep(speed_m_s: float, road: str, correlation: str) -> float:
    q = default_q_grid(60)
    t0 = time.perf_counter()
    df = comfort_tradeoff(
        ride_parameters(speed_m_s=speed_m_s),
        road,
        q,
        controllers=CONTROLLERS,
        correlation=correlation,
    )
    elapsed = time.perf_counter() - t0
    assert len(df) == 120 and df["stable"].all()
    return elapsed


def main() -> None:
    comfort_tradeoff(ride_parameters(), "C", default_q_grid(2), controllers=CONTROLLERS)
    cold = []
    for i in range(5):
        control.lqr_gain.cache_clear()
        control.reduced_gain.cache_clear()
        cold.append(_sweep(15.0 + i, "C", "delay"))
    cached = [
        _sweep(10.0 + 3 * i, road, corr)
        for i, (road, corr) in enumerate(
            [("B", "delay"), ("D", "none"), ("A", "same"), ("E", "delay"), ("C", "none")]
        )
    ]
    for label, t in (("cold", cold), ("cached gains", cached)):
        print(
            f"60-point q sweep, FAS + FASr, exact delay, {label}: min {min(t):.3f} s, median "
            f"{statistics.median(t):.3f} s (5 runs)"
        )


if __name__ == "__main__":
    main()
