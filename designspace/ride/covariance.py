"""Stationary responses of the closed loop to a white road velocity: frequency domain with the exact
wheelbase delay, and the Lyapunov equation (no delay) as a cross-check."""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
import scipy.linalg as sla

from ..errors import ParameterError
from .model import I_ZSS, RideModel, discrete_plant

OUTPUTS = (
    "seat_accel",
    "stroke",
    "stroke_velocity",
    "actuator_force",
    "heave_accel",
    "pitch_accel",
)


# how the rear wheel's road input follows the front's: delayed by the wheelbase, independent or
# the same
CORRELATIONS = ("delay", "none", "same")


def _closed_loop(model: RideModel, K: np.ndarray):
    Acl = model.A - model.B @ K
    Cacc = model.C_acc[None, :] - model.D_acc * K
    rows = {
        "seat_accel": Cacc[0],
        "stroke": np.eye(10)[I_ZSS],
        "stroke_velocity": Acl[I_ZSS],
        "actuator_force": -K[0],
        "heave_accel": Acl[6],
        "pitch_accel": Acl[7],
    }
    C = np.vstack([rows[o] for o in OUTPUTS])
    return Acl, C


def frequency_grid(omega_max: float = 2e4) -> np.ndarray:
    lin = np.linspace(0.0, 400.0, 8001)[
        1:
    ]  # 0.05 rad/s: resolves e^{-j w tau} (period 2 pi / tau ~ 34 rad/s)
    log = np.geomspace(400.0, omega_max, 800)[1:]
    return np.concatenate([[1e-6], lin, log])


def _responses(Acl, C, Gm, omega):
    """Transfer matrices ``H(j omega)`` (outputs x 2 road inputs x N) by modal decomposition."""
    lam, Vec = np.linalg.eig(Acl)
    CV = C @ Vec
    ViG = np.linalg.solve(Vec, Gm)
    inv = 1.0 / (1j * omega[None, :] - lam[:, None])  # modes x N
    residues = CV[:, :, None] * ViG[None, :, :]  # outputs x modes x inputs
    return np.tensordot(residues, inv, axes=([1], [0]))  # outputs x inputs x N


def rms_frequency_domain(
    model: RideModel,
    K: np.ndarray,
    W: float,
    correlation: Literal["delay", "none", "same"] = "delay",
    omega=None,
    weighting: dict | None = None,
) -> dict:
    """RMS of every output: ``(1/pi) int_0^inf |H_f + H_r e^{-j w tau}|^2 W dw``
    (``correlation='delay'``),
    ``|H_f|^2 + |H_r|^2`` for uncorrelated axles, or ``|H_f + H_r|^2`` for the delay ignored.
    ``weighting`` maps an output name to a gain array over ``omega`` (ISO 2631 weighting)."""
    omega = frequency_grid() if omega is None else omega
    Acl, C = _closed_loop(model, K)
    if np.max(np.linalg.eigvals(Acl).real) >= 0:
        raise ParameterError("closed loop is unstable")
    H = _responses(Acl, C, model.G, omega)
    if correlation == "delay":
        S = np.abs(H[:, 0] + H[:, 1] * np.exp(-1j * omega * model.params.delay_s)[None, :]) ** 2
    elif correlation == "same":
        S = np.abs(H[:, 0] + H[:, 1]) ** 2
    elif correlation == "none":
        S = np.abs(H[:, 0]) ** 2 + np.abs(H[:, 1]) ** 2
    else:
        raise ParameterError(f"unknown correlation {correlation!r} (valid: delay, none, same)")
    out = {}
    for i, name in enumerate(OUTPUTS):
        out[name] = math.sqrt(np.trapezoid(S[i], omega) * W / math.pi)
    for name, gain in (weighting or {}).items():
        out[name] = math.sqrt(
            np.trapezoid(S[OUTPUTS.index("seat_accel")] * gain**2, omega) * W / math.pi
        )
    return out


def rms_covariance(
    model: RideModel,
    K: np.ndarray,
    W: float,
    correlation: Literal["delay", "none", "same"] = "delay",
    weightings: dict[str, str] | None = None,
) -> dict:
    """Exact stationary RMS of every output (the frequency-domain integral of
    :func:`rms_frequency_domain`, without its grid), with the wheelbase delay.

    The rear input is the front's delayed by ``tau``: the state covariance is
    ``W (P_f + P_r + e^{A tau} X + (e^{A tau} X)')``, where ``P_f``, ``P_r`` are the Lyapunov
    solutions of each axle's input alone and ``A X + X A' + g_f g_r' = 0`` (the front input's
    correlation with the rear's, ``tau`` later). ``weightings`` maps an output name to an ISO 2631
    weighting (``"Wk"``, ``"Wf"``) of the seat acceleration, realised as its state space
    (:func:`~designspace.models.comfort.weighting_ss`) in series with the closed loop.
    """
    from ..models.comfort import weighting_ss

    if correlation not in CORRELATIONS:
        raise ParameterError(f"unknown correlation {correlation!r} (valid: delay, none, same)")
    Acl, C = _closed_loop(model, K)
    acc = C[OUTPUTS.index("seat_accel")][None, :]
    A, rows, names = Acl, list(C), list(OUTPUTS)
    for name, weighting in (weightings or {}).items():
        Aw, Bw, Cw, Dw = weighting_ss(weighting)
        n, m = A.shape[0], Aw.shape[0]
        A = np.block([[A, np.zeros((n, m))], [np.hstack([Bw @ acc, np.zeros((m, n - 10))]), Aw]])
        rows = [np.concatenate([r, np.zeros(m)]) for r in rows]
        rows.append(np.concatenate([(Dw @ acc)[0], np.zeros(n - 10), Cw[0]]))
        names.append(name)
    G = np.vstack([model.G, np.zeros((A.shape[0] - 10, 2))])
    # in the closed loop's modes every Lyapunov equation is solved element by element:
    # A = V diag(lam) V^-1, and A P + P A' + g h' = 0 is P~_ij = -(g~ h~^H)_ij / (lam_i + lam_j*)
    lam, V = np.linalg.eig(A)  # the loop's modes and the (stable) weightings'
    if np.max(lam.real) >= 0:
        raise ParameterError("closed loop is unstable")
    gm = np.linalg.solve(V, G)
    gf, gr = gm[:, :1], gm[:, 1:]
    denom = -1.0 / (lam[:, None] + lam.conj()[None, :])
    if correlation == "same":
        P = (gf + gr) @ (gf + gr).conj().T * denom
    else:
        P = (gf @ gf.conj().T + gr @ gr.conj().T) * denom
        if correlation == "delay":
            cross = np.exp(lam * model.params.delay_s)[:, None] * (gf @ gr.conj().T * denom)
            P = P + cross + cross.conj().T
    CV = np.vstack(rows) @ V
    var = np.einsum("oi,ij,oj->o", CV, P, CV.conj()).real * W
    return {name: math.sqrt(max(v, 0.0)) for name, v in zip(names, var)}


def rms_lyapunov(
    model: RideModel, K: np.ndarray, W: float, correlation: Literal["none", "same"] = "none"
) -> dict:
    """Stationary RMS from the continuous Lyapunov equation (no delay)."""
    Acl, C = _closed_loop(model, K)
    Gm = model.G if correlation == "none" else model.G.sum(axis=1, keepdims=True)
    P = sla.solve_continuous_lyapunov(Acl, -W * Gm @ Gm.T)
    var = np.einsum("oi,ij,oj->o", C, P, C)
    return {name: math.sqrt(v) for name, v in zip(OUTPUTS, var)}


def closed_loop_stable(model: RideModel, K: np.ndarray) -> bool:
    """Stable both as the sampled (ZOH) loop and as the continuous loop with the static gain."""
    Ad, Bd = discrete_plant(model)
    disc = np.max(np.abs(np.linalg.eigvals(Ad - Bd @ K))) < 1
    cont = np.max(np.linalg.eigvals(model.A - model.B @ K).real) < 0
    return bool(disc and cont)
