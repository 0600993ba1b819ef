"""The identification page's virtual-rig examples, kept on disk: a simulated log is the same on
every visit and every server start until the code that makes it changes, and simulating one takes
1 to 6 s of pure Python (the rig's closed loop, step by step at 1 kHz).

Each example log is written once to ``.designspace/cache/virtual-rig/<digest>/<case>.pkl``, where
the digest covers the package version and the source of the simulation, the log contract and the
models (a change to any of them starts a new folder). ``python -m designspace.reporting.examples``
fills the cache; ``make run`` starts it in a separate, low-priority process, so the dashboard's
own process never waits for it (a case not yet written is simulated on demand, as before).
"""

from __future__ import annotations

import functools
import hashlib
import os
import pickle
import shutil
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path

from .. import __version__
from ..files import atomic_write_text

EXAMPLE_DEFAULT = "(none)"  # the identification page's default virtual-rig case
CACHE = Path(".designspace") / "cache" / "virtual-rig"
PACKAGE = Path(__file__).resolve().parents[1]
# what a simulated log depends on: the rig, the log contract and reader, the models
SOURCES = ("identify/simulation", "identify/data", "identify/model", "models")


@functools.cache
def code_digest() -> str:
    """A digest of the version and of every source file a simulated log depends on."""
    h = hashlib.sha256(__version__.encode())
    for folder in SOURCES:
        for path in sorted((PACKAGE / folder).rglob("*.py")):
            h.update(str(path.relative_to(PACKAGE)).encode())
            h.update(path.read_bytes())
    return h.hexdigest()[:16]


def example_path(case: str) -> Path:
    safe = "".join(ch if ch.isalnum() or ch in "-_" else "_" for ch in case.strip("()"))
    return CACHE / code_digest() / f"{safe or 'none'}.pkl"


def cached_example(case: str, simulate: Callable[[str], object]):
    """The example log of ``case``: read from the cache, or simulated by ``simulate(case)`` and
    written there (atomically; a cache that cannot be written or read costs only the time)."""
    path = example_path(case)
    try:
        with open(path, "rb") as fh:
            return pickle.load(fh)
    except Exception:  # noqa: BLE001  (none yet, or damaged: simulate it and write it)
        pass
    log = simulate(case)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_text(path, pickle.dumps(log, protocol=pickle.HIGHEST_PROTOCOL))
    except OSError:
        pass
    return log


def simulate_example(case: str):
    """Simulate the virtual-rig log of one standard case, read into memory; its files are written
    to a temporary folder that is removed at once."""
    from ..identify.data.logs import read_log
    from ..identify.simulation.cases import standard_cases
    from ..identify.simulation.virtual_rig import PAPER_DESIGN1_RIG, write_experiment

    effects, exp, kw = (
        ({}, "slow_sine", {"duration_s": 20.0})
        if case == EXAMPLE_DEFAULT
        else standard_cases()[case][:3]
    )
    with tempfile.TemporaryDirectory(prefix="designspace-rig-") as d:
        path = write_experiment(
            Path(d) / f"{case.strip('()')}.csv", PAPER_DESIGN1_RIG, effects, experiment=exp, **kw
        )
        return read_log(path)


def missing_examples() -> list[str]:
    """The examples not in the cache yet."""
    from ..identify.simulation.cases import standard_cases

    return [c for c in (EXAMPLE_DEFAULT, *standard_cases()) if not example_path(c).exists()]


def main() -> int:
    """Fill the cache (at low priority: a dashboard may be starting beside it); a second filler
    started meanwhile (another server) leaves at once."""
    import fcntl

    try:
        os.nice(10)
    except (AttributeError, OSError):
        pass
    folder = CACHE / code_digest()
    folder.mkdir(parents=True, exist_ok=True)
    with open(folder / ".filling", "w") as lock:
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            return 0
        for old in CACHE.iterdir():  # the logs of earlier code versions are of no more use
            if old.is_dir() and old.name != folder.name:
                shutil.rmtree(old, ignore_errors=True)
        for case in missing_examples():
            cached_example(case, simulate_example)
    return 0


if __name__ == "__main__":
    sys.exit(main())
