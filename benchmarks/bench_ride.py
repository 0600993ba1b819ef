"""Ride covariance sweep: 60 q values for FAS and FASr with the exact wheelbase delay (frequency
domain).

Run with ``python benchmarks/bench_ride.py``; prints the wall time (best of 3, after one warm-up).
"""

from __future__ import annotations

import time

from designspace.ride.model import ride_parameters
from designspace.ride.tradeoff import comfort_tradeoff, default_q_grid


def main() -> None:
    p = ride_parameters()
    q = default_q_grid(60)
    comfort_tradeoff(p, "C", q[:2], controllers=("FAS", "FASr"))
    times = []
    for _ in range(3):
        t0 = time.perf_counter()
        df = comfort_tradeoff(p, "C", q, controllers=("FAS", "FASr"), correlation="delay")
        times.append(time.perf_counter() - t0)
    assert len(df) == 120 and df["stable"].all()
    print(
        f"60-point q sweep, FAS + FASr, exact delay: best {min(times):.2f} s, mean "
        f"{sum(times) / len(times):.2f} s"
    )


if __name__ == "__main__":
    main()
