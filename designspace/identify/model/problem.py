"""The regression problem of one channel over all logs: its target, masks, time blocks and smoothed
effect columns, and the least-squares solves on it (held-out errors on even/odd time blocks)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from .nominal import Context, noise_floor, quantum_taken_out, residual_floor, valid_mask

if TYPE_CHECKING:  # pragma: no cover
    from .effects import Effect

N_BLOCKS = 10  # time blocks; even blocks train, odd blocks test, and the reverse


def nl_key(nl):
    """A nonlinear parameter as a hashable value: None, a float, or a (value, shape) tuple of
    floats (from a tuple, or from the list a saved model holds)."""
    if nl is None:
        return None
    if isinstance(nl, (tuple, list, np.ndarray)):
        return tuple(float(v) for v in nl)
    return float(nl)


def block_index(n: int) -> np.ndarray:
    """Each of ``n`` samples' time block, 0 to ``N_BLOCKS - 1``."""
    edges = np.linspace(0, n, N_BLOCKS + 1).astype(int)
    return np.repeat(np.arange(N_BLOCKS), np.diff(edges))


def normal_solve(A, b, rows):
    """Least squares from the normal equations ``A coef = b``; if they are ill-conditioned,
    lstsq on the rows themselves (``rows()`` gives ``(X, y)``: built only then)."""
    try:
        if np.linalg.cond(A) < 1e10:
            return np.linalg.solve(A, b)
    except np.linalg.LinAlgError:
        pass
    X, y = rows()
    coef, *_ = np.linalg.lstsq(X, y, rcond=None)
    return coef


class Problem:
    """One channel over all logs: the residual target, masks, and smoothed effect columns."""

    def __init__(self, ctxs: list[Context], channel: str):
        self.ctxs = [c for c in ctxs if channel in c.channels]
        self.channel = channel
        masks = [valid_mask(c, channel) for c in self.ctxs]
        self.mask = np.concatenate(masks) if masks else np.zeros(0, bool)
        # each sample's time block (log by log); even blocks train, odd blocks test
        self.block = (
            np.concatenate([block_index(len(c.t)) for c in self.ctxs])
            if self.ctxs
            else np.zeros(0, int)
        )
        self.train = self.block % 2 == 0
        target = [(c.r_tau if channel == "torque" else c.r_z) for c in self.ctxs]
        self.y = np.concatenate(target) if target else np.zeros(0)
        self.floor = max((noise_floor(c, channel) for c in self.ctxs), default=0.0)
        self.n_eval = max(1, int(self.mask.sum()))
        # the floor as the residual is smoothed: what tells explanations apart (ambiguity)
        self.residual_floor = max((residual_floor(c, channel) for c in self.ctxs), default=0.0)
        # what the torque's second filter pass took out of the residual (:func:`judged`)
        self.quantum_taken_out = max(
            (quantum_taken_out(c) for c in self.ctxs if channel == "torque"), default=0.0
        )
        # the smoothed residual's correlation length [samples], the longest of the logs'
        self.correlation_samples = max(
            (c.correlation_samples(channel) for c in self.ctxs), default=1.0
        )
        self._cache: dict = {}

    def judged(self, rms: float | None) -> float | None:
        """A residual's RMS in the one filter pass's terms, as the floor is
        (:func:`..model.nominal.noise_floor`): with the quantum the second pass took out counted
        back in (None: no samples)."""
        return None if rms is None else math.hypot(rms, self.quantum_taken_out)

    def smoothed(self, fn) -> np.ndarray:
        """``fn(context)``'s columns, built log by log (each on its own time and travel), each
        passed through the same smoothing as the measured signals, stacked over the logs."""

        def smooth(c):
            return c.smooth_torque if self.channel == "torque" else c.smooth

        return np.concatenate(
            [np.column_stack([smooth(c)(x) for x in np.asarray(fn(c), float).T]) for c in self.ctxs]
        )

    def _cached(self, key, fn) -> np.ndarray:
        if key not in self._cache:
            if len(self._cache) > 400:
                self._cache.clear()
            self._cache[key] = self.smoothed(fn)
        return self._cache[key]

    def columns(self, effect: Effect, nl):
        """Effect columns, each passed through the same smoothing as the measured signals
        (cached)."""
        key = (effect.name, nl_key(nl))
        return self._cached(key, lambda c: effect.columns(c, nl))

    def confounders(self, effect: Effect) -> np.ndarray:
        """The effect's ``confounders`` basis, smoothed as its columns are (cached)."""
        return self._cached(("confounders", effect.name), effect.confounders)

    def split_by_direction(self, effect: Effect, nl) -> np.ndarray:
        """The effect's columns times the reversal sign, smoothed as its columns are (cached):
        beside the columns, the effect fitted apart in each direction of motion."""
        key = ("split", effect.name, nl_key(nl))
        return self._cached(key, lambda c: np.asarray(effect.columns(c, nl)) * c.sgn[:, None])

    def bandwidth_share(self, effect: Effect, nl, smoothed) -> np.ndarray:
        """Per time block, the RMS of the smoothed columns over the RMS of the raw ones (1:
        inside the filter's passband; 1 where the columns are zero)."""
        raw = np.concatenate(
            [np.asarray(effect.columns(c, nl), dtype=float) for c in self.ctxs], axis=0
        )
        m = self.mask
        idx = self.block[m]
        num = np.bincount(idx, weights=np.sum(smoothed[m] ** 2, axis=1), minlength=N_BLOCKS)
        den = np.bincount(idx, weights=np.sum(raw[m] ** 2, axis=1), minlength=N_BLOCKS)
        return np.sqrt(np.divide(num, den, out=np.ones(N_BLOCKS), where=den > 0))

    def solve(self, X, y, rows):
        """Least squares through the normal equations (few columns, many rows), lstsq if
        ill-conditioned."""
        if X is None or X.shape[1] == 0:
            return np.zeros(0)
        Xr, yr = (X, y) if rows is None else (X[rows], y[rows])
        return normal_solve(Xr.T @ Xr, Xr.T @ yr, lambda: (Xr, yr))

    def _heldout(self, X, fixed):
        """The two folds' test rows and residuals: fit on even blocks and test on odd, then the
        reverse."""
        y = self.y - fixed
        for train in (self.train, ~self.train):
            tr, te = train & self.mask, ~train & self.mask
            coef = self.solve(X, y, tr)
            pred = X[te] @ coef if coef.size else 0.0
            yield te, y[te] - pred

    def cv_sse(self, X, fixed):
        """Held-out squared error: fit on even blocks and test on odd, then the reverse."""
        return sum(float(np.sum(r**2)) for _, r in self._heldout(X, fixed))

    def cv_block_sse(self, X, fixed) -> np.ndarray:
        """The held-out squared error of :meth:`cv_sse` per time block."""
        out = np.zeros(N_BLOCKS)
        for te, r in self._heldout(X, fixed):
            out += np.bincount(self.block[te], weights=r**2, minlength=N_BLOCKS)
        return out

    def cv_squares(self, X, fixed) -> np.ndarray:
        """Each valid sample's held-out squared error (of :meth:`cv_sse`), in sample order."""
        out = np.zeros(len(self.y))
        for te, r in self._heldout(X, fixed):
            out[te] = r**2
        return out[self.mask]

    def fit(self, X, fixed):
        return self.solve(X, self.y - fixed, self.mask)


def with_columns(X, extra):
    """``X`` with the columns ``extra`` beside it (``X`` None: no columns yet)."""
    return extra if X is None else np.column_stack([X, extra])


class HeldOutGram:
    """The held-out squared error (:meth:`Problem.cv_sse`) of any set of effects drawn from one
    pool, from each fold's Gram matrix of the pool's columns and the target: one pass over the
    rows, then a small solve per set, where each set refitted on the rows costs a pass. Equal to
    :meth:`Problem.cv_sse` up to rounding (the normal equations'); a screen, not the evidence.
    ``pool`` holds each effect's smoothed columns and whether it is fixed (its column enters
    with coefficient 1)."""

    def __init__(self, prob: Problem, pool):
        self.index, self.fixed, start = [], [], 0
        for cols, fixed in pool:  # each effect's columns' places in the stacked matrix
            self.index.append(list(range(start, start + cols.shape[1])))
            self.fixed.append(bool(fixed))
            start += cols.shape[1]
        Z = np.column_stack([cols for cols, _ in pool] + [prob.y])
        self.folds = []
        for train in (prob.train, ~prob.train):
            tr, te = train & prob.mask, ~train & prob.mask
            self.folds.append((Z[tr].T @ Z[tr], Z[te].T @ Z[te]))

    def sse(self, chosen) -> float:
        """The held-out squared error with the pool's effects ``chosen`` (their indices)."""
        free = [i for j in chosen if not self.fixed[j] for i in self.index[j]]
        target = np.zeros(self.folds[0][0].shape[0])
        target[-1] = 1.0  # the target y, less each fixed effect's column
        for j in chosen:
            if self.fixed[j]:
                target[self.index[j][0]] = -1.0
        total = 0.0
        for g_train, g_test in self.folds:
            v = target.copy()
            if free:
                a, b = g_train[np.ix_(free, free)], g_train[free] @ target
                v[free] -= np.linalg.lstsq(a, b, rcond=None)[0]
            total += float(v @ g_test @ v)
        return total
