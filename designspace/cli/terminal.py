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
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    bar = Progress(
        TextColumn("{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        TextColumn("{task.fields[info]}"),
        transient=True,
    )
    bar.start()
    task = bar.add_task(label, total=1, info="")

    def update(done, total, info=""):
        bar.update(task, completed=done, total=total, info=info)

    try:
        yield update
    finally:
        bar.stop()
