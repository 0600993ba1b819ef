"""What a residual still holds once the accepted effects are fitted: a narrow spectral line, or a
dependence on time, position or speed that no effect of the library explains (held-out tests)."""

from __future__ import annotations

import math

import numpy as np
from scipy import ndimage, signal

from ..model.effects import hat_basis
from ..model.nominal import valid_mask
from ..model.problem import Problem

PICKUP_RATIO = 40.0  # a spectral line this far above its neighbourhood counts as structure
LINE_HALF_WIDTH = 2  # bins each side of a spectral peak that hold its power (Hann window's lobe)

STRUCTURE_GAIN = 0.10  # a basis that removes this share of the held-out residual is structure


def _unit(x):
    lo, hi = float(np.min(x)), float(np.max(x))
    return 2 * (x - lo) / (hi - lo) - 1 if hi > lo else 0 * x


def _legendre(u, orders):
    from numpy.polynomial import legendre

    return np.column_stack([legendre.legval(u, np.eye(k + 1)[k]) for k in orders])


# what the residual may still depend on: name -> (columns of one log, what it suggests)
DEPENDENCE_BASES = {
    "time": (
        lambda c: _legendre(_unit(c.t), (1, 2, 3)),
        "a slow drift in time (warming, creep, an offset that wanders)",
    ),
    "position": (
        lambda c: np.column_stack(
            [
                _legendre(_unit(c.th), (1, 2, 3, 4)),
                c.sgn[:, None] * _legendre(_unit(c.th), (1, 2, 3)),
            ]
        ),
        "a force or friction that varies along the travel",
    ),
    "speed": (
        lambda c: hat_basis(c.w_f),
        "a speed dependence of another shape than the library's",
    ),
}


def dependence_gains(prob: Problem, resid: np.ndarray) -> dict[str, float]:
    """The held-out share of the residual that a smooth function of time, of position and of
    speed removes (:data:`DEPENDENCE_BASES`), each on its own [share, no unit]."""
    m = prob.mask
    fixed = prob.y - resid  # so that the target of the CV is the residual itself
    ones = np.ones((len(resid), 1))  # a constant is no dependence: it is in the base
    base = prob.cv_sse(ones, fixed)
    out = {}
    for name, (fn, _) in DEPENDENCE_BASES.items():
        X = prob.smoothed(fn)  # log by log, smoothed as the effect columns are
        X = X[:, np.std(X[m], axis=0) > 0]
        if X.shape[1] == 0 or base <= 0:
            continue
        out[name] = max(0.0, 1 - prob.cv_sse(np.column_stack([ones, X]), fixed) / base)
    return out


def remains(prob: Problem, resid: np.ndarray, word: str) -> str:
    """What a residual that no effect explained still holds, in words: its dominant frequency and
    how much of it a smooth function of speed, position or time removes on held-out blocks."""
    if prob.mask.sum() < 200:
        return ""
    c, seg = prob.ctxs[0], resid[: len(prob.ctxs[0].t)][prob.mask[: len(prob.ctxs[0].t)]]
    parts = []
    if len(seg) >= 256:
        f, P = signal.welch(seg - seg.mean(), fs=1 / c.dt, nperseg=min(4096, len(seg)))
        parts.append(f"its spectrum peaks at {f[int(np.argmax(P[1:])) + 1]:.3g} Hz")
    gains = dependence_gains(prob, resid)
    if gains:
        parts.append(
            "a smooth function removes "
            + ", ".join(
                f"{g:.0%} of it in {n}" for n, g in sorted(gains.items(), key=lambda t: -t[1])
            )
        )
    return "; ".join(parts) + ("; no effect of the library explains it" if parts else "")


def dependence(prob: Problem, resid: np.ndarray, channel: str) -> list[str]:
    """Held-out test of what the residual still depends on (time, position, speed): a smooth basis
    in that quantity that removes at least ``STRUCTURE_GAIN`` of the held-out squared residual, by
    more than the sensor floor, is structure that no effect of the library explains."""
    if prob.mask.sum() < 200:
        return []
    rms = float(np.sqrt(np.mean(resid[prob.mask] ** 2)))
    if prob.judged(rms) < 2 * prob.floor:
        return []
    notes = []
    for name, gain in dependence_gains(prob, resid).items():
        drop = rms * (1 - math.sqrt(max(0.0, 1 - gain)))
        if gain >= STRUCTURE_GAIN and drop >= prob.floor:
            notes.append(
                f"the {channel} residual depends on {name} ({DEPENDENCE_BASES[name][1]}): a "
                f"smooth function of {name} removes {gain:.0%} of it on held-out blocks"
            )
    return notes


def _bridged(x: np.ndarray, keep: np.ndarray) -> np.ndarray:
    """``x`` with the samples outside ``keep`` interpolated linearly between the kept ones."""
    if keep.all() or not keep.any():
        return x
    i = np.arange(len(x))
    return np.where(keep, x, np.interp(i, i[keep], x[keep]))


def structure(prob: Problem, resid: np.ndarray, channel: str, word: str = "") -> str:
    """Structure that no effect explained: a narrow spectral line far above the residual's median
    level, or a dependence on time, position or speed (:func:`dependence`). ``word`` is the
    channel's name in the report (the force of a linear axis)."""
    word = word or channel
    notes = []
    start = 0
    for c in prob.ctxs:
        # spectra need contiguous samples: across the samples the model does not apply to (a
        # standstill's indeterminate friction) the residual is interpolated, not kept, so that
        # its spikes at each reversal do not raise the broadband level a line must stand out of
        # (zeros there instead gated the residual's slow part at the reversals' rate, a comb of
        # false lines at 2 to 5 Hz)
        part = slice(start, start + len(c.t))
        seg = _bridged(resid[part], prob.mask[part])[valid_mask(c)]
        start += len(c.t)
        if len(seg) < 4096:
            continue
        if channel == "position" and np.sqrt(np.mean(seg**2)) < 2 * c.position_resolution_m:
            continue  # at the linear encoder's resolution: sensor noise, not structure
        f, P = signal.welch(seg - seg.mean(), fs=1 / c.dt, nperseg=4096)
        band = np.flatnonzero(f > 2.0)
        if band.size < 50:
            continue
        # a narrow line: a peak (the highest bin of its window's main lobe, so that a spectrum
        # that only falls off is none) whose power over the lobe (so that a line between two
        # bins counts as much as one on a bin) stands far above the median level of its own
        # neighbourhood (the filter shapes broadband noise smoothly)
        h = LINE_HALF_WIDTH
        local = np.array([np.median(P[max(j - 25, 0) : j + 26]) for j in band])
        lobe = np.convolve(P, np.ones(2 * h + 1), mode="same")[band]
        peak = (P >= ndimage.maximum_filter1d(P, 2 * h + 1, mode="nearest"))[band]
        excess = np.where(peak, lobe - (2 * h + 1) * local, 0.0)
        ratio = excess / np.maximum(local, 1e-300)
        i = int(np.argmax(ratio))
        share = excess[i] * (f[1] - f[0]) / max(np.var(seg), 1e-30)
        if ratio[i] > PICKUP_RATIO and share > 0.02:
            notes.append(
                f"a periodic component at {f[band[i]]:.1f} Hz in the {word} residual of "
                f"{c.log.csv_path.name} "
                f"that no effect in the library explains"
            )
    notes += dependence(prob, resid, word)
    return "; ".join(dict.fromkeys(notes))
