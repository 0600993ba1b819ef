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


def _cost_matrices(model: RideModel, q: float):
    Ca, Da = model.C_acc[None, :], np.array([[model.D_acc]])
    e = np.zeros((1, 10))
    e[0, I_ZSS] = 1
    Q = Ca.T @ Ca + q * e.T @ e
    N = Ca.T @ Da
    R = Da.T @ Da
    return Q, N, R


def _feedback_cost(Q, N, R, K):
    """Weight on the state of ``z''^2 + q z_ss^2`` once ``u = -K x`` is substituted."""
    return Q - N @ K - K.T @ N.T + K.T @ R @ K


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


def _memoised(fn):
    """A gain computed once per process for the same model, weight and warm start (a ride page's
    road or speed changes no gain); each caller gets its own copy."""
    cache: OrderedDict = OrderedDict()

    @functools.wraps(fn)
    def gain(model: RideModel, q: float, *args, **kwargs):
        start = args[0] if args else kwargs.get("F0")
        key = _gain_key(model, q, start)
        if key in cache:
            cache.move_to_end(key)
            return cache[key].copy()
        K = fn(model, q, *args, **kwargs)
        cache[key] = K.copy()
        while len(cache) > GAIN_CACHE_SIZE:
            cache.popitem(last=False)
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
    """Minimise a smooth 2-D function on a box: Newton steps with a Hessian from differenced
    analytic gradients, projected onto the bounds, with Armijo backtracking; gradient steps where
    the Hessian is not positive definite."""
    theta = np.clip(np.asarray(theta0, dtype=float), lo, hi)
    f, g = fg(theta)
    for _ in range(max_iter):
        free = ~(((theta <= lo) & (g > 0)) | ((theta >= hi) & (g < 0)))
        if not np.any(free) or np.max(np.abs(g[free])) < tol:
            break
        h = 1e-6 * np.maximum(1.0, np.abs(theta))
        H = np.empty((2, 2))
        for i in range(2):
            tp = theta.copy()
            tp[i] += h[i] if theta[i] + h[i] <= hi[i] else -h[i]
            H[:, i] = (fg(tp)[1] - g) / (tp[i] - theta[i])
        H = 0.5 * (H + H.T)
        step = np.zeros(2)
        idx = np.flatnonzero(free)
        Hf = H[np.ix_(idx, idx)]
        if np.all(np.linalg.eigvalsh(Hf) > 0):
            step[idx] = -np.linalg.solve(Hf, g[idx])
        else:
            step[idx] = -g[idx] / max(np.max(np.abs(np.diag(Hf))), 1.0)
        alpha, slope = 1.0, float(g @ step)
        while alpha > 1e-8:
            cand = np.clip(theta + alpha * step, lo, hi)
            fc, gc = fg(cand)
            if fc <= f + 1e-4 * alpha * min(slope, 0.0):
                break
            alpha *= 0.5
        else:
            break
        moved = np.max(np.abs(cand - theta))
        decrease = f - fc
        theta, f, g = cand, fc, gc
        if moved < tol or decrease < 1e-13:
            break
    return theta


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


MODAL_CONDITION_MAX = 1e8  # eigenvectors worse conditioned than this: Bartels-Stewart instead


def _lyapunov_pair(A, lam, vec, V, Q):
    """``P`` and ``L`` of ``A P + P A' + V = 0`` and ``A' L + L A + Q = 0`` in the modes of
    ``A = vec diag(lam) vec^-1``, element by element (a tenth of the time of two Schur
    solutions); Bartels-Stewart where the eigenvectors are ill conditioned."""
    inv = np.linalg.inv(vec)
    # the 1-norm condition number of the eigenvectors (an SVD would cost as much as the rest)
    if np.abs(vec).sum(axis=0).max() * np.abs(inv).sum(axis=0).max() > MODAL_CONDITION_MAX:
        return sla.solve_continuous_lyapunov(A, -V), sla.solve_continuous_lyapunov(A.T, -Q)
    d = lam[:, None] + lam[None, :]
    P = vec @ (-(inv @ V @ inv.T) / d) @ vec.T
    L = inv.T @ (-(vec.T @ Q @ vec) / d) @ inv
    return P.real, L.real


@_memoised
def reduced_gain(model: RideModel, q: float, F0=None) -> np.ndarray:
    """FASr: two static gains on ``[z_ss, v_seat]`` minimising :func:`design_cost`.

    Analytic gradient from two Lyapunov equations: with ``A_F = A - B F C_y``,
    ``A_F P + P A_F' + G G' = 0`` and ``A_F' L + L A_F + Q_F = 0``,
    ``dJ/dF = -2 (D_a E P + B' L P) C_y'``, ``E = C_a - D_a F C_y``. Warm-started from ``F0``.
    Returns the equivalent 1x10 state-feedback gain.
    """
    if not q > 0:
        raise ParameterError(f"q must be positive (got {q!r})")
    Q, N, R = _cost_matrices(model, q)
    Cy = _output_matrix_reduced()
    Ca, Da = model.C_acc[None, :], model.D_acc
    V = model.G @ model.G.T
    m_sd, k_ss = model.params.seat_mass_kg, model.params.seat_stiffness_N_m
    # theta = [log(k_ss + k1), log(k2)]: net seat stiffness and skyhook damping, both positive,
    # on log scales

    def to_F(th):
        return np.array([math.exp(th[0]) - k_ss, math.exp(th[1])])

    def dF_dth(th):
        return np.array([math.exp(th[0]), math.exp(th[1])])

    def fg(theta):
        F = to_F(theta)
        K = F[None, :] @ Cy
        Acl = model.A - model.B @ K
        lam, vec = np.linalg.eig(Acl)
        growth = float(np.max(lam.real))
        if growth >= -1e-9:
            return 1e3 * (1 + growth), np.zeros(2)
        Qk = _feedback_cost(Q, N, R, K)
        P, L = _lyapunov_pair(Acl, lam, vec, V, Qk)
        E = Ca - Da * K
        grad_F = -2 * (Da * (E @ P) + model.B.T @ L @ P) @ Cy.T
        J = float(np.trace(Qk @ P))
        # log J: the same minimiser, scale-free
        return math.log(J), grad_F.ravel() * dF_dth(theta) / J

    # At high q the reduced-state optimum lies at infinite gains (the seat locks to the body):
    # bound the gains to values that stay stable when sampled. The net stiffness stays at least
    # 2 % of k_ss.
    (n_lo, n_hi), (c_lo, c_hi) = fasr_gain_box(model.params)
    lo, hi = np.log([n_lo, c_lo]), np.log([n_hi, c_hi])
    # optimum for an isolated seat mass on a fixed base: stiffness m sqrt(q), damping
    # sqrt(2) m q^(1/4)
    guess = np.array([m_sd * math.sqrt(q) - k_ss, math.sqrt(2) * m_sd * q**0.25])
    starts = [guess] + ([np.asarray(F0, dtype=float)] if F0 is not None else [])

    def to_theta(F):
        return np.clip(np.log(np.maximum([F[0] + k_ss, F[1]], 1e-12)), lo, hi)

    # the problem is not convex: run from each start and keep the best optimum
    results = [_projected_newton(fg, to_theta(s_), lo, hi) for s_ in starts]
    theta = min(results, key=lambda th: fg(th)[0])
    return to_F(theta)[None, :] @ Cy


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
