"""A design's own ride: the time one comfort takes, and a study with the comfort objective.

Run with ``python benchmarks/bench_comfort.py [--repeats 20] [--trials 1000 --workers 2]``.

- One comfort: :func:`designspace.ride.own_ride.design_comfort` of each paper design (actuator
  from the envelope, the controller's design, the road and the bump runs, the figures) on one core,
  after a warm-up call (Numba's compiled loop loaded, the road generated once); min and median of
  ``--repeats`` calls. The road is the requirements' (20 s at 1 kHz) and is cached between
  designs, as the search reuses it.
- A study: ``optimize --objectives comfort --trials N --workers W`` on a fresh SQLite store, the
  wall time and the trials per second. ``--trials 0`` skips it (the last study's figures are
  kept).

Writes ``benchmarks/results/comfort.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from designspace.design.evaluate import resolve  # noqa: E402
from designspace.design.paper import paper_designs  # noqa: E402
from designspace.design.schema import load_design  # noqa: E402
from designspace.ride.own_ride import comfort_setting, design_comfort  # noqa: E402

RESULTS = Path(__file__).parent / "results" / "comfort.json"


def one_comfort(repeats: int) -> dict:
    setting = comfort_setting()
    out = {}
    for mech, path in paper_designs().items():
        p = resolve(load_design(path))
        design_comfort(p, setting)  # warm-up: compiled loop, road
        times = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            design_comfort(p, setting)
            times.append(time.perf_counter() - t0)
        out[mech] = {
            "min_ms": 1e3 * min(times),
            "median_ms": 1e3 * statistics.median(times),
            "repeats": repeats,
        }
        print(
            f"{mech}: one comfort min {out[mech]['min_ms']:.1f} ms, median "
            f"{out[mech]['median_ms']:.1f} ms ({repeats} runs)"
        )
    return out


def study(trials: int, workers: int, requirements: str | None) -> dict:
    with tempfile.TemporaryDirectory(prefix="designspace-bench-comfort-") as d:
        cmd = [
            sys.executable,
            "-m",
            "designspace.cli",
            "optimize",
            "--objectives",
            "comfort",
            "--trials",
            str(trials),
            "--workers",
            str(workers),
            "--storage",
            f"sqlite:///{d}/s.db",
            "--json",
        ]
        if requirements:
            cmd += ["--requirements", str(Path(requirements).resolve())]
        t0 = time.perf_counter()
        res = subprocess.run(cmd, capture_output=True, text=True, cwd=d)
        wall = time.perf_counter() - t0
    data = json.loads(res.stdout)
    s = data["summary"]
    out = {
        "trials": s["trials_complete"],
        "polish_trials": s["polish_trials"],
        "workers": workers,
        "feasible": s["feasible"],
        "front_size": len(data.get("front", [])),
        "wall_s": wall,
        "trials_per_s": s["trials_complete"] / wall,
        "requirements": requirements or "Table 1",
    }
    print(
        f"study: {out['trials']} trials on {workers} workers in {wall:.0f} s "
        f"({out['trials_per_s']:.2f} trials/s), {out['feasible']} feasible, front "
        f"{out['front_size']}"
    )
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=20)
    ap.add_argument("--trials", type=int, default=1000)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--requirements", default=None)
    args = ap.parse_args()
    result = {"machine_cores": os.cpu_count(), "one_comfort": one_comfort(args.repeats)}
    if args.trials > 0:
        result["study"] = study(args.trials, args.workers, args.requirements)
    elif RESULTS.exists():  # keep the last study's figures
        old = json.loads(RESULTS.read_text())
        if "study" in old:
            result["study"] = old["study"]
    RESULTS.parent.mkdir(exist_ok=True)
    tmp = RESULTS.with_suffix(".tmp")
    tmp.write_text(json.dumps(result, indent=1) + "\n")
    tmp.replace(RESULTS)


if __name__ == "__main__":
    main()
