"""Vectorised design-evaluation throughput: full 41-point envelopes, both mechanisms, one core.

Run with ``make bench`` (or ``python benchmarks/bench_evaluate.py [--n 200000]``). Prints designs/s.
Random designs vary lever length, stroke heights, lead, efficiency, torques, inertias, masses,
spring rate and stiffness around the paper's designs; each is evaluated with the same
``designspace.evaluate.envelope`` the CLI uses.
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from designspace.catalogs import load_catalogs  # noqa: E402
from designspace.design.evaluate import envelope, resolve  # noqa: E402
from designspace.design.schema import load_design  # noqa: E402
from designspace.reporting.reproduction import DESIGN1, DESIGN2  # noqa: E402

VARY = [
    "lead_m",
    "efficiency",
    "max_torque_Nm",
    "rated_torque_Nm",
    "motor_inertia_kg_m2",
    "coupling_inertia_kg_m2",
    "screw_inertia_kg_m2",
    "seat_mass_kg",
    "carrier_mass_kg",
    "spring_rate_N_m",
    "bearing_stiffness_N_m",
    "nut_stiffness_N_m",
    "screw_core_diameter_m",
    "screw_free_length_min_m",
]


def batch(base: dict, n: int, rng) -> dict:
    p = dict(base)
    for k in VARY:
        p[k] = base[k] * rng.uniform(0.7, 1.3, (n, 1))
    p["seat_height_low_m"] = base["seat_height_low_m"] * rng.uniform(0.9, 1.1, (n, 1))
    p["seat_height_high_m"] = p["seat_height_low_m"] + 0.08
    p["lever_length_m"] = p["seat_height_high_m"] * rng.uniform(1.05, 2.0, (n, 1))
    return p


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=100_000, help="designs per mechanism and repeat")
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    cats = load_catalogs()
    rng = np.random.default_rng(0)
    total_designs, total_time = 0, 0.0
    for path in (DESIGN1, DESIGN2):
        base = resolve(load_design(path), cats).as_dict()
        best = np.inf
        for _ in range(args.repeats):
            p = batch(base, args.n, rng)
            t0 = time.perf_counter()
            env = envelope(p)
            dt = time.perf_counter() - t0
            assert env["force_max_N"].shape == (args.n, 41)
            best = min(best, dt)
        print(
            f"{base['mechanism']:14s}: {args.n} designs x 41 points in {best:.3f} s -> "
            f"{args.n / best:,.0f} designs/s"
        )
        total_designs += args.n
        total_time += best
    print(
        f"both mechanisms: {total_designs / total_time:,.0f} designs/s (one core, best of "
        f"{args.repeats})"
    )


if __name__ == "__main__":
    main()
