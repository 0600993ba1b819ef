"""Terminal helpers shared by the command-line modules: number formatting and a progress bar."""
from __future__ import annotations

import sys
from contextlib import contextmanager


def fmt(v) -> str:
    """Short human form of a value: 4 significant digits, lists in brackets, None as '-'."""
    if v is None:
        return "-"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(fmt(x) for x in v) + "]"
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


@contextmanager
def progress(label: str):
    """A rich progress bar on stderr when it is a terminal; yields ``update(done, total)`` (or None)."""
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
