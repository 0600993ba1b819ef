"""An independent cross-check of the loop on a rigid axis: the inverse-dynamics least squares
(IDIM-LS) that published benchmarks use, written from its description, not from the loop.

The EMPS benchmark's reference model (``../shared/data/emps/README.md``) is
``force = M qdd + Fv qd + Fc sign(qd) + offset``, identified by least squares on the position
filtered by a 4th-order zero-phase Butterworth low-pass at 100 Hz, speed and acceleration by central
differences, the force filtered alike, and every 10th sample kept. :func:`idim_ls` does exactly
that on any log's position and force columns, with optional extra regressors and an optional mask,
so that a difference between the loop and the published values can be traced to its cause.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy import signal

REFERENCE_TERMS = ("mass_kg", "viscous_N_s_m", "coulomb_N", "offset_N")
# each IDIM-LS term as the loop reports it on a linear axis: the parameter that carries it
TERM_PARAMETERS = {
    "mass_kg": "moving_mass_kg",
    "viscous_N_s_m": "viscous_N_s_m",
    "coulomb_N": "coulomb_N",
    "offset_N": "offset_N",
}


def idim_ls(
    time_s: np.ndarray,
    position_m: np.ndarray,
    force_N: np.ndarray,
    *,
    cutoff_Hz: float = 100.0,
    decimate: int = 10,
    keep: np.ndarray | None = None,
    extra: Sequence[str] = (),
) -> dict[str, float]:
    """IDIM-LS of a rigid axis.

    Parameters
    ----------
    time_s, position_m, force_N : array
        One log's samples: time [s], axis position [m], force along the axis [N].
    cutoff_Hz : float
        Cut-off of the zero-phase 4th-order Butterworth low-pass on position and force [Hz].
    decimate : int
        Keep every ``decimate``-th sample after filtering.
    keep : bool array, optional
        Samples allowed into the regression (say, the loop's own standstill mask).
    extra : sequence of str
        Extra regressors: ``"abs_speed"`` (viscous friction that differs with the direction).

    Returns
    -------
    dict
        ``mass_kg`` [kg], ``viscous_N_s_m`` [N s/m], ``coulomb_N`` and ``offset_N`` [N], any
        extra coefficient (``abs_speed_N_s_m`` [N s/m]), the relative error ``||F - F_model|| /
        ||F||`` on the samples used (``relative_error`` [1]) and their number (``samples``).
    """
    t = np.asarray(time_s, float)
    dt = float(np.median(np.diff(t)))
    b, a = signal.butter(4, cutoff_Hz / (0.5 / dt))
    q = signal.filtfilt(b, a, np.asarray(position_m, float))
    f = signal.filtfilt(b, a, np.asarray(force_N, float))
    qd = np.gradient(q, dt)
    qdd = np.gradient(qd, dt)
    cols = [qdd, qd, np.sign(qd), np.ones_like(qd)]
    names = list(REFERENCE_TERMS)
    for e in extra:
        if e != "abs_speed":
            raise ValueError(f"unknown extra regressor {e!r}")
        cols.append(np.abs(qd))
        names.append("abs_speed_N_s_m")
    rows = np.ones(len(t), bool) if keep is None else np.asarray(keep, bool)
    idx = np.flatnonzero(rows)[::decimate]
    A = np.column_stack(cols)[idx]
    coef, *_ = np.linalg.lstsq(A, f[idx], rcond=None)
    r = f[idx] - A @ coef
    out = {n: float(v) for n, v in zip(names, coef)}
    out["relative_error"] = float(np.linalg.norm(r) / np.linalg.norm(f[idx]))
    out["samples"] = int(len(idx))
    return out
