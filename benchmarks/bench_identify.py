"""End-to-end identification of a 40 s log at 2 kHz (80 000 rows): read CSV + sidecar, predict,
diagnose. The scenario is data: ``benchmarks/identify_scenario.yaml``.

Run with ``python benchmarks/bench_identify.py``; prints the first run of the process, the warm
runs' minimum and median and, apart, the package's import time (numpy, scipy, pandas and the
package itself). The log has Coulomb and viscous friction added on a 0.1 Hz slow sine.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

t_import = time.perf_counter()
from designspace.files import read_yaml  # noqa: E402
from designspace.identify.data.logs import read_log  # noqa: E402
from designspace.identify.methods.loop import identify_logs  # noqa: E402
from designspace.identify.results.report import contract_json  # noqa: E402
from designspace.identify.simulation.virtual_rig import PAPER_DESIGN1_RIG, write_experiment  # noqa: E402

IMPORT_S = time.perf_counter() - t_import
SCENARIO = Path(__file__).resolve().parent / "identify_scenario.yaml"


def main() -> None:
    with tempfile.TemporaryDirectory() as d:
        sc = read_yaml(SCENARIO)
        path = write_experiment(
            Path(d) / "bench.csv",
            PAPER_DESIGN1_RIG,
            sc["effects"],
            experiment=sc["experiment"],
            **sc["options"],
        )
        times = []
        for _ in range(6):
            t0 = time.perf_counter()
            log = read_log(path)
            js = contract_json(identify_logs([log]))
            times.append(time.perf_counter() - t0)
        assert log.n == 80000 and {e["effect"] for e in js["effects_added"]} == set(sc["effects"])
        warm = sorted(times[1:])
        print(
            f"{log.n} rows: first run {times[0]:.2f} s, warm min {warm[0]:.2f} s, median "
            f"{warm[len(warm) // 2]:.2f} s of {len(warm)} (package import {IMPORT_S:.2f} s not "
            "included)"
        )


if __name__ == "__main__":
    main()
