"""Pareto analysis: non-dominated sets and the exact hypervolume (minimisation, any of 1 to 3
objectives)."""

from __future__ import annotations

import numpy as np


def nondominated_mask(F: np.ndarray) -> np.ndarray:
    """Rows of ``F`` (minimised) that no other row dominates; duplicates keep their first copy."""
    F = np.asarray(F, dtype=float)
    n = len(F)
    if n == 0:
        return np.zeros(0, dtype=bool)
    order = np.lexsort(F.T[::-1])
    keep = np.zeros(n, dtype=bool)
    front = np.empty((0, F.shape[1]))
    for i in order:
        f = F[i]
        if front.size:
            dominated = np.all(front <= f, axis=1) & np.any(front < f, axis=1)
            same = np.all(front == f, axis=1)
            if dominated.any() or same.any():
                continue
        keep[i] = True
        front = np.vstack([front, f])
    return keep


def hypervolume(F: np.ndarray, reference: np.ndarray) -> float:
    """Exact hypervolume dominated by ``F`` (minimised) and bounded by ``reference``.

    Points that do not strictly improve on the reference in every objective add nothing.
    Three objectives: slices along the first objective, each an exact 2-D staircase area.
    """
    F = np.asarray(F, dtype=float)
    ref = np.asarray(reference, dtype=float)
    if F.size == 0:
        return 0.0
    F = F[np.all(F < ref, axis=1)]
    if len(F) == 0:
        return 0.0
    F = F[nondominated_mask(F)]
    m = F.shape[1]
    if m == 1:
        return float(ref[0] - F[:, 0].min())
    if m == 2:
        return _hv2(F, ref)
    if m != 3:
        raise ValueError("hypervolume: 1 to 3 objectives")
    order = np.argsort(F[:, 0])
    F = F[order]
    total = 0.0
    for k in range(len(F)):
        x_next = F[k + 1, 0] if k + 1 < len(F) else ref[0]
        width = x_next - F[k, 0]
        if width > 0:
            total += width * _hv2(F[: k + 1, 1:], ref[1:])
    return float(total)


def _hv2(P: np.ndarray, ref: np.ndarray) -> float:
    P = P[np.all(P < ref, axis=1)]
    if len(P) == 0:
        return 0.0
    P = P[np.argsort(P[:, 0])]
    area, best_y = 0.0, ref[1]
    for i in range(len(P)):
        if P[i, 1] < best_y:  # the staircase: each step adds the band between its y and the last
            area += (ref[0] - P[i, 0]) * (best_y - P[i, 1])
            best_y = P[i, 1]
    return float(area)
