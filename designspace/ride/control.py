"""Seat controllers (paper §2.3): full-state discrete LQR (FAS) and two-gain reduced-state feedback
(FASr).

The cost is ``sum(z_seat''^2 + q z_ss^2)``; FAS solves it exactly by the discrete Riccati equation
with the cross term, FASr minimises its continuous expected value over two static gains on the
stroke and the seat velocity (analytic gradient from two Lyapunov equations).
"""

from __future__ import annotations

import functools
import hashlib
import math
from collections import OrderedDict
from typing import Literal

import numpy as np
import scipy.linalg as sla

from ..constants import GRAVITY_M_S2
from ..errors import ParameterError
from .model import I_VSEAT, I_ZSS, RideModel, RideParameters, discrete_plant, ride_model

Controller = Literal["PAS", "FAS", "FASr"]

PAPER_Q = {"FAS": 1e4, "FASr": 5e4}
"""The paper's operating points (§2.3): q for the full-state and the reduced-state controller, as
printed."""


def _stroke_weight() -> np.ndarray:
    """``e' e``: the state weight of ``z_ss^2``."""
    e = np.zeros((1, 10))
    e[0, I_ZSS] = 1
    return e.T @ e


def _cost_matrices(model: RideModel, q):
    """``Q, N, R`` of ``z''^2 + q z_ss^2``; ``q`` an array gives a stack of ``Q``."""
    Ca, Da = model.C_acc[None, :], np.array([[model.D_acc]])
    Q = Ca.T @ Ca + np.multiply.outer(q, _stroke_weight())
    N = Ca.T @ Da
    R = Da.T @ Da
    return Q, N, R


def _feedback_cost(Q, N, R, K):
    """Weight on the state of ``z''^2 + q z_ss^2`` once ``u = -K x`` is substituted (``K`` one
    ``1 x n`` gain, or a stack of them with a stack of ``Q``)."""
    Kt = np.swapaxes(K, -1, -2)
    return Q - N @ K - Kt @ N.T + Kt @ R @ K


GAIN_CACHE_SIZE = 4096  # gains kept per process (a sweep of 60 q values holds 120)


def _gain_key(model: RideModel, q: float, F0) -> tuple:
    """A gain's identity: the model's matrices and every parameter but the speed (which no gain
    reads: it sets only the road's delay and intensity), the weight and the warm start."""
    h = hashlib.blake2b(digest_size=16)
    for x in (model.A, model.B, model.G, model.C_acc, np.array([model.D_acc])):
        h.update(np.ascontiguousarray(x, dtype=float).tobytes())
    h.update(model.params.model_dump_json(exclude={"speed_m_s"}).encode())
    start = None if F0 is None else np.asarray(F0, dtype=float).tobytes()
    return h.hexdigest(), float(q), start


class _GainCache:
    """Gains computed once per process for the same model, weight and warm start (a ride page's
    road or speed changes no gain), the last ``GAIN_CACHE_SIZE``; each caller gets its own
    copy."""

    def __init__(self):
        self._kept: OrderedDict = OrderedDict()

    def get(self, key):
        if key not in self._kept:
            return None
        self._kept.move_to_end(key)
        return self._kept[key].copy()

    def put(self, key, K) -> None:
        self._kept[key] = K.copy()
        while len(self._kept) > GAIN_CACHE_SIZE:
            self._kept.popitem(last=False)

    def clear(self) -> None:
        self._kept.clear()


def _memoised(fn):
    """``fn(model, q)`` kept in a :class:`_GainCache`."""
    cache = _GainCache()

    @functools.wraps(fn)
    def gain(model: RideModel, q: float):
        key = _gain_key(model, q, None)
        K = cache.get(key)
        if K is None:
            K = fn(model, q)
            cache.put(key, K)
        return K

    gain.cache_clear = cache.clear
    return gain


@_memoised
def lqr_gain(model: RideModel, q: float) -> np.ndarray:
    """FAS: discrete-time LQR for ``sum(z_seat''^2 + q z_ss^2)`` with the cross term, via the
    DARE."""
    if not q > 0:
        raise ParameterError(f"q must be positive (got {q!r})")
    Ad, Bd = discrete_plant(model)
    Q, N, R = _cost_matrices(model, q)
    P = sla.solve_discrete_are(Ad, Bd, Q, R, s=N)
    return np.linalg.solve(R + Bd.T @ P @ Bd, Bd.T @ P @ Ad + N.T)


def _output_matrix_reduced() -> np.ndarray:
    C = np.zeros((2, 10))
    C[0, I_ZSS] = 1
    C[1, I_VSEAT] = 1
    return C


def design_cost(model: RideModel, K: np.ndarray, q: float, W: float = 1.0) -> float:
    """Expected cost rate ``E[z_seat''^2 + q z_ss^2]`` of the continuous closed loop under
    independent white road velocities of intensity ``W`` (the design model: no delay). ``inf`` if
    unstable."""
    Acl = model.A - model.B @ K
    if np.max(np.linalg.eigvals(Acl).real) >= 0:
        return math.inf
    P = sla.solve_continuous_lyapunov(Acl, -W * model.G @ model.G.T)
    Qk = _feedback_cost(*_cost_matrices(model, q), K)
    return float(np.trace(Qk @ P))


def _projected_newton(fg, theta0, lo, hi, max_iter: int = 60, tol: float = 1e-8):
    """Minimise smooth 2-D functions on a box, many problems at once (a row of ``theta0`` each;
    ``fg(theta, rows) -> (f, g)`` evaluates the problems ``rows`` at once): Newton steps with a
    Hessian from differenced analytic gradients, projected onto the bounds, with Armijo
    backtracking; where the Hessian is not positive definite, its eigenvalues are taken by
    magnitude (:func:`_newton_step`)."""
    theta = np.clip(np.asarray(theta0, dtype=float), lo, hi)
    rows = np.arange(len(theta))
    f, g = fg(theta, rows)
    active = np.ones(len(theta), dtype=bool)
    for _ in range(max_iter):
        free = ~(((theta <= lo) & (g > 0)) | ((theta >= hi) & (g < 0)))
        converged = ~free.any(axis=1) | (np.where(free, np.abs(g), 0.0).max(axis=1) < tol)
        active &= ~converged
        if not active.any():
            break
        a = np.flatnonzero(active)
        th, fa, ga, fr = theta[a], f[a], g[a], free[a]
        h = 1e-6 * np.maximum(1.0, np.abs(th))
        H = np.empty((len(a), 2, 2))
        for i in range(2):
            tp = th.copy()
            tp[:, i] += np.where(th[:, i] + h[:, i] <= hi[i], h[:, i], -h[:, i])
            H[:, :, i] = (fg(tp, a)[1] - ga) / (tp[:, i] - th[:, i])[:, None]
        H = 0.5 * (H + np.swapaxes(H, 1, 2))
        step = _newton_step(H, ga, fr)
        alpha = np.ones(len(a))
        slope = np.minimum(np.einsum("ij,ij->i", ga, step), 0.0)
        cand, fc, gc = th.copy(), fa.copy(), ga.copy()
        pending = np.ones(len(a), dtype=bool)
        failed = np.zeros(len(a), dtype=bool)
        while pending.any():
            p = np.flatnonzero(pending)
            cp = np.clip(th[p] + alpha[p, None] * step[p], lo, hi)
            fp, gp = fg(cp, a[p])
            ok = fp <= fa[p] + 1e-4 * alpha[p] * slope[p]
            cand[p[ok]], fc[p[ok]], gc[p[ok]] = cp[ok], fp[ok], gp[ok]
            pending[p[ok]] = False
            alpha[p[~ok]] *= 0.5
            lost = p[~ok][alpha[p[~ok]] <= 1e-8]
            failed[lost], pending[lost] = True, False
        moved = np.max(np.abs(cand - th), axis=1)
        decrease = fa - fc
        theta[a], f[a], g[a] = cand, fc, gc
        active[a[failed | (moved < tol) | (decrease < 1e-13)]] = False
    return theta, f


def _newton_step(H, g, free):
    """Per problem, on the free coordinates: the Newton step with the Hessian's eigenvalues taken
    by magnitude (floored at a millionth of the largest): the Newton step where the Hessian is
    positive definite, and a descent step that still follows the curvature where it is not (in
    the cost's narrow valleys a plain gradient step zig-zags for dozens of iterations)."""
    Hf = np.where(free[:, :, None] & free[:, None, :], H, 0.0)
    Hf += np.where(free, 0.0, 1.0)[:, :, None] * np.eye(2)  # a fixed coordinate: unit, no step
    lam, vec = np.linalg.eigh(Hf)
    mag = np.abs(lam)
    mag = np.maximum(mag, 1e-6 * mag.max(axis=1, keepdims=True) + 1e-300)
    gf = np.where(free, g, 0.0)
    step = -np.einsum("mij,mj->mi", vec, np.einsum("mji,mj->mi", vec, gf) / mag)
    return np.where(free, step, 0.0)


def fasr_gain_bounds(params: RideParameters) -> tuple[float, float]:
    """Largest FASr stiffness and damping gains [N/m, N s/m] that stay stable when sampled at
    ``sample_time_s``: damping below ``0.5 m_sd / Ts`` and stiffness below ``m_sd (0.25 /
    Ts)^2``."""
    m_sd, ts = params.seat_mass_kg, params.sample_time_s
    return m_sd * (0.25 / ts) ** 2, 0.5 * m_sd / ts


def fasr_gain_box(params: RideParameters) -> tuple[tuple[float, float], tuple[float, float]]:
    """The search box ``((net stiffness lo, hi), (damping lo, hi))`` [N/m, N s/m]: the net seat
    stiffness
    ``k_ss + k1`` stays at least 2 % of ``k_ss``; the damping at least 1 N s/m; both within the
    sampling bounds."""
    k_max, c_max = fasr_gain_bounds(params)
    k_ss = params.seat_stiffness_N_m
    return (0.02 * max(k_ss, 1.0), k_ss + k_max), (1.0, c_max)


def fasr_bound_active(params: RideParameters, F) -> bool:
    """Whether FASr gains ``F = [k1, k2]`` sit on the search box (within a small tolerance)."""
    (n_lo, n_hi), (c_lo, c_hi) = fasr_gain_box(params)
    net = F[0] + params.seat_stiffness_N_m
    return bool(
        net >= n_lo + 0.999 * (n_hi - n_lo)
        or net <= 1.005 * n_lo
        or F[1] >= 0.999 * c_hi
        or F[1] <= 1.0001 * c_lo
    )


COARSE_GRID = 7  # per gain: the grid over the FASr box whose best point is one more start
MODAL_CONDITION_MAX = 1e8  # eigenvectors worse conditioned than this: Bartels-Stewart instead


def _lyapunov_pair(A, lam, vec, V, Q):
    """``P`` and ``L`` of ``A P + P A' + V = 0`` and ``A' L + L A + Q = 0`` for a stack of ``A``
    (``m x n x n``, ``A = vec diag(lam) vec^-1``; ``V`` one ``n x n``, ``Q`` one per ``A``), in the
    modes, element by element (a tenth of the time of two Schur solutions); Bartels-Stewart where
    the eigenvectors are ill conditioned."""
    inv = np.linalg.inv(vec)
    # the 1-norm condition number of the eigenvectors (an SVD would cost as much as the rest)
    cond = np.abs(vec).sum(axis=1).max(axis=1) * np.abs(inv).sum(axis=1).max(axis=1)
    d = lam[:, :, None] + lam[:, None, :]
    vt, it = np.swapaxes(vec, 1, 2), np.swapaxes(inv, 1, 2)
    P = (vec @ (-(inv @ V @ it) / d) @ vt).real
    L = (it @ (-(vt @ Q @ vec) / d) @ inv).real
    for i in np.flatnonzero(cond > MODAL_CONDITION_MAX):
        P[i] = sla.solve_continuous_lyapunov(A[i], -V)
        L[i] = sla.solve_continuous_lyapunov(A[i].T, -Q[i])
    return P, L


_REDUCED = _GainCache()


def reduced_gain(model: RideModel, q: float, F0=None) -> np.ndarray:
    """FASr: two static gains on ``[z_ss, v_seat]`` minimising :func:`design_cost`, with ``F0``
    (``[k1, k2]``) as one more start; :func:`reduced_gains` for one weight."""
    return reduced_gains(model, [q], None if F0 is None else [F0])[0]


reduced_gain.cache_clear = _REDUCED.clear


def reduced_gains(model: RideModel, q_values, starts=None) -> list[np.ndarray]:
    """FASr for several weights at once: two static gains on ``[z_ss, v_seat]`` minimising
    :func:`design_cost` for each ``q``, as the equivalent 1x10 state-feedback gains.

    Analytic gradient from two Lyapunov equations: with ``A_F = A - B F C_y``,
    ``A_F P + P A_F' + G G' = 0`` and ``A_F' L + L A_F + Q_F = 0``,
    ``dJ/dF = -2 (D_a E P + B' L P) C_y'``, ``E = C_a - D_a F C_y``. The problem is not convex:
    each ``q`` starts from the optimum of an isolated seat mass, from the stiffest and most damped
    corner of the box (where the optimum sits at high ``q``), from the best point of a coarse grid
    over the box and from its entry of ``starts`` when given (``[k1, k2]`` or ``None``), all
    solved together, and keeps the best. Computed once per
    process for the same model, weight and start.
    """
    q_values = [float(q) for q in q_values]
    for q in q_values:
        if not q > 0:
            raise ParameterError(f"q must be positive (got {q!r})")
    starts = [None] * len(q_values) if starts is None else list(starts)
    keys = [_gain_key(model, q, F0) for q, F0 in zip(q_values, starts)]
    out = [_REDUCED.get(k) for k in keys]
    todo = [i for i, K in enumerate(out) if K is None]
    if todo:
        solved = _reduced_gains_solve(model, [q_values[i] for i in todo], [starts[i] for i in todo])
        for i, K in zip(todo, solved):
            _REDUCED.put(keys[i], K)
            out[i] = K
    return out


def _reduced_gains_solve(model: RideModel, q_values, starts) -> list[np.ndarray]:
    _, N, R = _cost_matrices(model, 0.0)
    Cy = _output_matrix_reduced()
    Ca, Da = model.C_acc, model.D_acc
    V = model.G @ model.G.T
    A, b = model.A, model.B[:, 0]
    m_sd, k_ss = model.params.seat_mass_kg, model.params.seat_stiffness_N_m
    (n_lo, n_hi), (c_lo, c_hi) = fasr_gain_box(model.params)
    lo, hi = np.log([n_lo, c_lo]), np.log([n_hi, c_hi])

    # theta = [log(k_ss + k1), log(k2)]: net seat stiffness and skyhook damping, both positive,
    # on log scales; at high q the optimum lies at infinite gains (the seat locks to the body), so
    # the gains are bounded to values that stay stable when sampled (fasr_gain_box)
    def cost(theta, q):
        gains = np.exp(theta)
        F = gains - [k_ss, 0.0]
        K = F @ Cy
        Acl = A[None] - b[None, :, None] * K[:, None, :]
        lam, vec = np.linalg.eig(Acl)
        growth = lam.real.max(axis=1)
        f, g = 1e3 * (1 + growth), np.zeros_like(theta)
        s = np.flatnonzero(growth < -1e-9)
        if len(s):
            Ks = K[s]
            Qk = _feedback_cost(_cost_matrices(model, q[s])[0], N, R, Ks[:, None, :])
            P, L = _lyapunov_pair(Acl[s], lam[s], vec[s], V, Qk)
            E = Ca[None] - Da * Ks
            inner = Da * np.einsum("mi,mij->mj", E, P) + np.einsum(
                "mi,mij->mj", np.einsum("i,mij->mj", b, L), P
            )
            J = np.einsum("mij,mji->m", Qk, P)
            # log J: the same minimiser, scale-free
            f[s] = np.log(J)
            g[s] = -2 * (inner @ Cy.T) * gains[s] / J[:, None]
        return f, g

    # starts for each q: the optimum of an isolated seat mass on a fixed base (stiffness
    # m sqrt(q), damping sqrt(2) m q^(1/4)), the stiffest and most damped corner, the best point of
    # a coarse grid over the box (the cost has up to four basins), and the caller's start
    grid = np.stack(
        np.meshgrid(*(np.linspace(lo[i], hi[i], COARSE_GRID) for i in range(2))), axis=-1
    ).reshape(-1, 2)
    q_arr = np.asarray(q_values, dtype=float)
    coarse = cost(np.tile(grid, (len(q_arr), 1)), np.repeat(q_arr, len(grid)))[0]
    coarse_best = grid[np.argmin(coarse.reshape(len(q_arr), len(grid)), axis=1)]
    problem_q, theta0, n_starts = [], [], []
    for q, F0, best in zip(q_values, starts, coarse_best):
        guess = [m_sd * math.sqrt(q) - k_ss, math.sqrt(2) * m_sd * q**0.25]
        given = [guess, [n_hi - k_ss, c_hi]] + ([F0] if F0 is not None else [])
        th = [np.clip(np.log(np.maximum([F[0] + k_ss, F[1]], 1e-12)), lo, hi) for F in given]
        th.append(best)
        problem_q += [q] * len(th)
        theta0 += th
        n_starts.append(len(th))
    problem_q = np.asarray(problem_q)

    theta, f = _projected_newton(
        lambda th, rows: cost(th, problem_q[rows]), np.array(theta0), lo, hi
    )
    out, i = [], 0
    for n in n_starts:
        best = theta[i + int(np.argmin(f[i : i + n]))]
        out.append((np.exp(best) - [k_ss, 0.0])[None, :] @ Cy)
        i += n
    return out


def controller_gain(params: RideParameters, controller: Controller, q: float | None):
    model = ride_model(params)
    if controller == "PAS":
        return np.zeros((1, 10))
    if q is None:
        raise ParameterError(f"{controller} needs q")
    return lqr_gain(model, q) if controller == "FAS" else reduced_gain(model, q)


def q_from_paper(q_paper: float, scaling: str = "si") -> float:
    """The paper's q in SI units: ``si`` takes it as printed; ``per_g2`` reads it as ``q / g^2``
    (paper-notes: the paper may have used another scaling)."""
    if scaling == "si":
        return q_paper
    if scaling == "per_g2":
        return q_paper / GRAVITY_M_S2**2
    raise ParameterError(f"unknown q scaling {scaling!r} (valid: si, per_g2)")
