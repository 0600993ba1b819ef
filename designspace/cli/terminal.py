"""Terminal helpers shared by the command-line modules: a progress bar on stderr."""

from __future__ import annotations

import sys
from contextlib import contextmanager


@contextmanager
def progress(label: str):
    """A rich progress bar on stderr when it is a terminal; yields ``update(done, total)`` (or
    None)."""
    if not sys.stderr.isatty():
        yield None
        return
    from rich.progress import Progress

    bar = Progress(transient=True)
    bar.start()
    task = bar.add_task(label, total=1)
    try:
        yield lambda done, total: bar.update(task, completed=done, total=total)
    finally:
        bar.stop()
