"""Time windows of a log: fits and validation on held-out stretches of one experiment."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ...errors import LogError, ParameterError
from ...files import parse_finite
from .contract import RigLog

MIN_WINDOW_SAMPLES = 200  # a time window shorter than this leaves too little to fit or judge


def parse_time_window(text: str, where: str = "--time-window") -> tuple[float, float]:
    """``"T0:T1"`` (seconds, either side may be empty) as a pair of floats; one-line error.

    Parameters
    ----------
    text : str
        The window, ``START:END`` in seconds.
    where : str
        What an error names (the option or field).

    Returns
    -------
    tuple of float
        ``(start_s, end_s)`` [s]; an empty side is minus or plus infinity.
    """
    parts = str(text).split(":")
    if len(parts) != 2:
        raise LogError(f"{where}: {text!r} is not START:END in seconds (for example 0:12.4)")
    vals = []
    for p, default in zip(parts, (-math.inf, math.inf)):
        p = p.strip()
        if not p:
            vals.append(default)
            continue
        try:
            vals.append(parse_finite(p, where))
        except ParameterError as exc:
            raise LogError(str(exc)) from None
    if not vals[0] < vals[1]:
        raise LogError(f"{where}: {text!r}: the start must come before the end")
    return vals[0], vals[1]


def time_window(log: RigLog, start_s: float, end_s: float) -> RigLog:
    """The samples of ``log`` with ``start_s <= time_s < end_s`` (for fits and validation on
    held-out time blocks); one-line error if too few remain.

    Parameters
    ----------
    log : RigLog
        The log.
    start_s, end_s : float
        The window's start and end [s] (either may be infinite).

    Returns
    -------
    RigLog
        The same log restricted to the window, with ``window_s`` [s] set.
    """
    t = np.asarray(log.data["time_s"], float)
    keep = (t >= start_s) & (t < end_s)
    n = int(keep.sum())
    if n < MIN_WINDOW_SAMPLES:
        raise LogError(
            f"{log.csv_path}: time window {start_s:g} s to {end_s:g} s holds {n} samples "
            f"(the log runs from {t[0]:g} s to {t[-1]:g} s; at least {MIN_WINDOW_SAMPLES} needed)"
        )
    data = {k: np.asarray(v)[keep] for k, v in log.data.items()}
    return replace(log, data=data, window_s=(float(t[keep][0]), float(t[keep][-1])))
