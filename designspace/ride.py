"""Half-car + seat ride model (paper §2, Appendix A): state space, LQR, reduced-state feedback,
covariance analysis with the exact wheelbase delay, and time simulation.

States ``x`` (10): front tyre deflection, front unsprung velocity, rear tyre deflection, rear unsprung
velocity, front and rear suspension deflections, body heave velocity, pitch rate, seat-suspension
deflection ``z_ss`` and seat velocity. Inputs: actuator force ``u`` between seat and body at the seat
position (positive pushes the seat up) and the road velocities ``w = [w_f, w_r]``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
import scipy.linalg as sla
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from .errors import ParameterError
from .road import road_velocity_intensity

G = 9.81
STATE_NAMES = ("z_tf", "v_usf", "z_tr", "v_usr", "d_f", "d_r", "v_body", "pitch_rate", "z_ss", "v_seat")
I_ZSS, I_VSEAT = 8, 9


class RideParameters(BaseModel):
    """Appendix A values; ``l_s`` is the seat's distance behind the centre of gravity."""

    model_config = ConfigDict(frozen=True, extra="forbid")
    body_mass_kg: float = Field(500.0, gt=0, description="M_s: half of 1000 kg")
    pitch_inertia_kg_m2: float = Field(1237.5, gt=0, description="J_p: half of 2475 kg m^2")
    unsprung_mass_kg: float = Field(40.0, gt=0, description="m_us, each axle")
    seat_mass_kg: float = Field(200.0, gt=0, description="m_sd, seat and driver")
    tyre_stiffness_N_m: float = Field(160e3, gt=0)
    tyre_damping_N_s_m: float = Field(0.0, ge=0)
    suspension_stiffness_N_m: float = Field(16e3, gt=0)
    suspension_damping_N_s_m: float = Field(980.0, ge=0)
    seat_stiffness_N_m: float = Field(10e3, ge=0, description="k_ss")
    seat_damping_N_s_m: float = Field(0.0, ge=0, description="b_ss (0 for the active seat)")
    front_distance_m: float = Field(1.25, gt=0, description="l_f")
    rear_distance_m: float = Field(1.5, gt=0, description="l_r")
    seat_distance_m: float = Field(1.5, description="l_s (behind the CG)")
    speed_m_s: float = Field(15.0, gt=0, description="v_x")
    sample_time_s: float = Field(1e-3, gt=0, le=0.1, description="LQR discretisation step")

    @property
    def wheelbase_m(self) -> float:
        return self.front_distance_m + self.rear_distance_m

    @property
    def delay_s(self) -> float:
        return self.wheelbase_m / self.speed_m_s

    def with_(self, **kw) -> "RideParameters":
        try:
            return RideParameters.model_validate({**self.model_dump(), **kw})
        except ValidationError as exc:
            err = exc.errors()[0]
            raise ParameterError(f"ride parameter {'.'.join(map(str, err['loc']))}: {err['msg']} (got {err.get('input')!r})") from None


def ride_parameters(**kw) -> RideParameters:
    return RideParameters().with_(**kw)


@dataclass(frozen=True)
class RideModel:
    A: np.ndarray
    B: np.ndarray      # actuator force
    G: np.ndarray      # road velocities (2 columns)
    C_acc: np.ndarray  # seat acceleration row
    D_acc: float       # its direct dependence on u
    params: RideParameters


def ride_model(p: RideParameters) -> RideModel:
    """Continuous-time state-space matrices of the half-car + seat model."""
    Ms, Jp, mu, msd = p.body_mass_kg, p.pitch_inertia_kg_m2, p.unsprung_mass_kg, p.seat_mass_kg
    kt, bt, ks, bs = p.tyre_stiffness_N_m, p.tyre_damping_N_s_m, p.suspension_stiffness_N_m, p.suspension_damping_N_s_m
    kss, bss, lf, lr, ls = p.seat_stiffness_N_m, p.seat_damping_N_s_m, p.front_distance_m, p.rear_distance_m, p.seat_distance_m
    n = 10
    A = np.zeros((n, n))
    B = np.zeros((n, 1))
    Gm = np.zeros((n, 2))
    # kinematic rows
    A[0, 1] = 1; Gm[0, 0] = -1
    A[2, 3] = 1; Gm[2, 1] = -1
    A[4, [6, 7, 1]] = [1, lf, -1]
    A[5, [6, 7, 3]] = [1, -lr, -1]
    A[8, [9, 6, 7]] = [1, -1, ls]
    # forces as rows over the states (+ road columns)
    def row(**coef):
        r = np.zeros(n)
        for k, v in coef.items():
            r[STATE_NAMES.index(k)] += v
        return r
    dfd = row(v_body=1, pitch_rate=lf, v_usf=-1)
    drd = row(v_body=1, pitch_rate=-lr, v_usr=-1)
    dss = row(v_seat=1, v_body=-1, pitch_rate=ls)
    F_sf = -ks * row(d_f=1) - bs * dfd          # on the body, front
    F_sr = -ks * row(d_r=1) - bs * drd
    F_tf = -kt * row(z_tf=1) - bt * row(v_usf=1); F_tf_w = np.array([bt, 0.0])
    F_tr = -kt * row(z_tr=1) - bt * row(v_usr=1); F_tr_w = np.array([0.0, bt])
    F_seat = -kss * row(z_ss=1) - bss * dss     # on the seat (+ u)
    A[1] = (-F_sf + F_tf) / mu; Gm[1] = F_tf_w / mu
    A[3] = (-F_sr + F_tr) / mu; Gm[3] = F_tr_w / mu
    A[6] = (F_sf + F_sr - F_seat) / Ms; B[6] = -1 / Ms
    A[7] = (lf * F_sf - lr * F_sr + ls * F_seat) / Jp; B[7] = ls / Jp
    A[9] = F_seat / msd; B[9] = 1 / msd
    return RideModel(A, B, Gm, A[9].copy(), float(B[9, 0]), p)


def discretise(A, B, dt):
    """Zero-order-hold discretisation ``(Phi, Gamma)``."""
    n, m = B.shape
    M = np.zeros((n + m, n + m))
    M[:n, :n], M[:n, n:] = A * dt, B * dt
    E = sla.expm(M)
    return E[:n, :n], E[:n, n:]


_DISCRETE_CACHE: dict = {}


def discrete_plant(model: RideModel):
    """``(Phi, Gamma_u)`` of the open loop at ``sample_time_s`` (cached per parameter set)."""
    key = model.params
    if key not in _DISCRETE_CACHE:
        if len(_DISCRETE_CACHE) > 64:
            _DISCRETE_CACHE.clear()
        _DISCRETE_CACHE[key] = discretise(model.A, model.B, model.params.sample_time_s)
    return _DISCRETE_CACHE[key]


def _cost_matrices(model: RideModel, q: float):
    Ca, Da = model.C_acc[None, :], np.array([[model.D_acc]])
    e = np.zeros((1, 10)); e[0, I_ZSS] = 1
    Q = Ca.T @ Ca + q * e.T @ e
    N = Ca.T @ Da
    R = Da.T @ Da
    return Q, N, R


def _feedback_cost(Q, N, R, K):
    """Weight on the state of ``z''^2 + q z_ss^2`` once ``u = -K x`` is substituted."""
    return Q - N @ K - K.T @ N.T + K.T @ R @ K


def lqr_gain(model: RideModel, q: float) -> np.ndarray:
    """FAS: discrete-time LQR for ``sum(z_seat''^2 + q z_ss^2)`` with the cross term, via the DARE."""
    if not q > 0:
        raise ParameterError(f"q must be positive (got {q!r})")
    Ad, Bd = discrete_plant(model)
    Q, N, R = _cost_matrices(model, q)
    P = sla.solve_discrete_are(Ad, Bd, Q, R, s=N)
    return np.linalg.solve(R + Bd.T @ P @ Bd, Bd.T @ P @ Ad + N.T)


def _output_matrix_reduced() -> np.ndarray:
    C = np.zeros((2, 10)); C[0, I_ZSS] = 1; C[1, I_VSEAT] = 1
    return C


def design_cost(model: RideModel, K: np.ndarray, q: float, W: float = 1.0) -> float:
    """Expected cost rate ``E[z_seat''^2 + q z_ss^2]`` of the continuous closed loop under independent
    white road velocities of intensity ``W`` (the design model: no delay). ``inf`` if unstable."""
    Acl = model.A - model.B @ K
    if np.max(np.linalg.eigvals(Acl).real) >= 0:
        return math.inf
    P = sla.solve_continuous_lyapunov(Acl, -W * model.G @ model.G.T)
    Qk = _feedback_cost(*_cost_matrices(model, q), K)
    return float(np.trace(Qk @ P))


def _projected_newton(fg, theta0, lo, hi, max_iter: int = 60, tol: float = 1e-8):
    """Minimise a smooth 2-D function on a box: Newton steps with a Hessian from differenced analytic
    gradients, projected onto the bounds, with Armijo backtracking; gradient steps where the Hessian
    is not positive definite."""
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
    ``sample_time_s``: damping below ``0.5 m_sd / Ts`` and stiffness below ``m_sd (0.25 / Ts)^2``."""
    m_sd, ts = params.seat_mass_kg, params.sample_time_s
    return m_sd * (0.25 / ts) ** 2, 0.5 * m_sd / ts


def fasr_gain_box(params: RideParameters) -> tuple[tuple[float, float], tuple[float, float]]:
    """The search box ``((net stiffness lo, hi), (damping lo, hi))`` [N/m, N s/m]: the net seat stiffness
    ``k_ss + k1`` stays at least 2 % of ``k_ss``; the damping at least 1 N s/m; both within the sampling bounds."""
    k_max, c_max = fasr_gain_bounds(params)
    k_ss = params.seat_stiffness_N_m
    return (0.02 * max(k_ss, 1.0), k_ss + k_max), (1.0, c_max)


def fasr_bound_active(params: RideParameters, F) -> bool:
    """Whether FASr gains ``F = [k1, k2]`` sit on the search box (within a small tolerance)."""
    (n_lo, n_hi), (c_lo, c_hi) = fasr_gain_box(params)
    net = F[0] + params.seat_stiffness_N_m
    return bool(net >= n_lo + 0.999 * (n_hi - n_lo) or net <= 1.005 * n_lo or F[1] >= 0.999 * c_hi or F[1] <= 1.0001 * c_lo)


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
    # theta = [log(k_ss + k1), log(k2)]: net seat stiffness and skyhook damping, both positive, on log scales
    to_F = lambda th: np.array([math.exp(th[0]) - k_ss, math.exp(th[1])])
    dF_dth = lambda th: np.array([math.exp(th[0]), math.exp(th[1])])

    def fg(theta):
        F = to_F(theta)
        K = F[None, :] @ Cy
        Acl = model.A - model.B @ K
        growth = np.max(np.linalg.eigvals(Acl).real)
        if growth >= -1e-9:
            return 1e3 * (1 + growth), np.zeros(2)
        Qk = _feedback_cost(Q, N, R, K)
        P = sla.solve_continuous_lyapunov(Acl, -V)
        L = sla.solve_continuous_lyapunov(Acl.T, -Qk)
        E = Ca - Da * K
        grad_F = -2 * (Da * (E @ P) + model.B.T @ L @ P) @ Cy.T
        J = float(np.trace(Qk @ P))
        return math.log(J), grad_F.ravel() * dF_dth(theta) / J   # log J: the same minimiser, scale-free

    # At high q the reduced-state optimum lies at infinite gains (the seat locks to the body); bound the
    # gains to values that stay stable when sampled. The net stiffness stays at least 2 % of k_ss.
    (n_lo, n_hi), (c_lo, c_hi) = fasr_gain_box(model.params)
    lo, hi = np.log([n_lo, c_lo]), np.log([n_hi, c_hi])
    # optimum for an isolated seat mass on a fixed base: stiffness m sqrt(q), damping sqrt(2) m q^(1/4)
    guess = np.array([m_sd * math.sqrt(q) - k_ss, math.sqrt(2) * m_sd * q**0.25])
    starts = [guess] + ([np.asarray(F0, dtype=float)] if F0 is not None else [])
    to_theta = lambda F: np.clip(np.log(np.maximum([F[0] + k_ss, F[1]], 1e-12)), lo, hi)
    # the problem is not convex: run from each start and keep the best optimum
    results = [_projected_newton(fg, to_theta(s_), lo, hi) for s_ in starts]
    theta = min(results, key=lambda th: fg(th)[0])
    return to_F(theta)[None, :] @ Cy


# --------------------------------------------------------------------------- covariance analysis
OUTPUTS = ("seat_accel", "stroke", "stroke_velocity", "actuator_force", "heave_accel", "pitch_accel")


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
    lin = np.linspace(0.0, 400.0, 8001)[1:]       # 0.05 rad/s: resolves e^{-j w tau} (period 2 pi / tau ~ 34 rad/s)
    log = np.geomspace(400.0, omega_max, 800)[1:]
    return np.concatenate([[1e-6], lin, log])


def _responses(Acl, C, Gm, omega):
    """Transfer matrices ``H(j omega)`` (outputs x 2 road inputs x N) by modal decomposition."""
    lam, Vec = np.linalg.eig(Acl)
    CV = C @ Vec
    ViG = np.linalg.solve(Vec, Gm)
    inv = 1.0 / (1j * omega[None, :] - lam[:, None])   # modes x N
    residues = CV[:, :, None] * ViG[None, :, :]        # outputs x modes x inputs
    return np.tensordot(residues, inv, axes=([1], [0]))  # outputs x inputs x N


def rms_frequency_domain(model: RideModel, K: np.ndarray, W: float, correlation: Literal["delay", "none", "same"] = "delay",
                         omega=None, weighting: dict | None = None) -> dict:
    """RMS of every output: ``(1/pi) int_0^inf |H_f + H_r e^{-j w tau}|^2 W dw`` (``correlation='delay'``),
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
        out[name] = math.sqrt(np.trapezoid(S[OUTPUTS.index("seat_accel")] * gain**2, omega) * W / math.pi)
    return out


def rms_lyapunov(model: RideModel, K: np.ndarray, W: float, correlation: Literal["none", "same"] = "none") -> dict:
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


# --------------------------------------------------------------------------- the trade-off
Controller = Literal["PAS", "FAS", "FASr"]


def default_q_grid(n: int = 60) -> np.ndarray:
    """From a seat stiffer than the passive one (q = 1e5) down to q = 1e-2 (over 3x the passive stroke)."""
    return np.geomspace(1e5, 1e-2, n)


def comfort_tradeoff(params: RideParameters | None = None, road_class: str = "C", q_values=None,
                     passive_damping_N_s_m=None, correlation: str = "delay", controllers=("PAS", "FAS", "FASr"),
                     progress=None):
    """RMS seat acceleration (unweighted, Wk, Wf) and RMS stroke against q for FAS and FASr, and against
    the seat damping for PAS. Returns a tidy pandas DataFrame; ``progress(i, n)`` is called per point."""
    import pandas as pd

    from .comfort import msdv_m_s15, weighting_gain

    params = params or RideParameters()
    W = road_velocity_intensity(road_class, params.speed_m_s)
    q_values = default_q_grid() if q_values is None else np.asarray(q_values, dtype=float)
    if np.any(~(q_values > 0)):
        raise ParameterError("q values must be positive")
    b_values = np.geomspace(1e2, 1e5, 31) if passive_damping_N_s_m is None else np.asarray(passive_damping_N_s_m, float)
    omega = frequency_grid()
    wts = {"rms_seat_accel_wk_m_s2": weighting_gain("Wk", omega), "rms_seat_accel_wf_m_s2": weighting_gain("Wf", omega)}
    rows = []
    total = (len(b_values) if "PAS" in controllers else 0) + len(q_values) * (("FAS" in controllers) + ("FASr" in controllers))
    done = 0

    def record(ctrl, q, b, K, model, bound=False):
        nonlocal done
        r = rms_frequency_domain(model, K, W, correlation, omega, wts)
        rows.append({"controller": ctrl, "q": q, "seat_damping_N_s_m": b, "rms_stroke_m": r["stroke"],
                     "rms_seat_accel_m_s2": r["seat_accel"], "rms_seat_accel_wk_m_s2": r["rms_seat_accel_wk_m_s2"],
                     "rms_seat_accel_wf_m_s2": r["rms_seat_accel_wf_m_s2"],
                     "msdv_1h_m_s15": msdv_m_s15(r["rms_seat_accel_wf_m_s2"], 3600.0),
                     "rms_stroke_velocity_m_s": r["stroke_velocity"],
                     "rms_actuator_force_N": r["actuator_force"], "rms_heave_accel_m_s2": r["heave_accel"],
                     "stable": closed_loop_stable(model, K) if ctrl != "PAS" else True, "gain_bound_active": bound})
        done += 1
        if progress:
            progress(done, total)

    if "PAS" in controllers:
        for b in b_values:
            mp = ride_model(params.with_(seat_damping_N_s_m=float(b)))
            record("PAS", None, float(b), np.zeros((1, 10)), mp)
    model = ride_model(params)
    if "FAS" in controllers:
        for q in q_values:
            record("FAS", float(q), None, lqr_gain(model, float(q)), model)
    if "FASr" in controllers:
        F0 = None
        for q in np.sort(q_values):           # soft to stiff, warm-started
            K = reduced_gain(model, float(q), F0)
            F0 = K[0, [I_ZSS, I_VSEAT]]
            record("FASr", float(q), None, K, model, fasr_bound_active(params, F0))
    return pd.DataFrame(rows)


def tradeoff_figure(df, measure: str = "rms_seat_accel_m_s2"):
    """Plotly figure like the paper's Figure 3: RMS seat acceleration against RMS stroke."""
    import plotly.graph_objects as go

    fig = go.Figure()
    for ctrl, style in (("PAS", "dot"), ("FAS", "solid"), ("FASr", "dash")):
        d = df[df["controller"] == ctrl].sort_values("rms_stroke_m")
        if len(d):
            label = d["seat_damping_N_s_m"] if ctrl == "PAS" else d["q"]
            fig.add_scatter(x=d["rms_stroke_m"] * 1e3, y=d[measure], mode="lines+markers", name=ctrl,
                            line={"dash": style}, text=[f"{'b_ss' if ctrl == 'PAS' else 'q'} = {v:.3g}" for v in label])
    fig.update_layout(xaxis_title="RMS seat stroke [mm]", yaxis_title=measure.replace("_", " "),
                      title="Comfort against stroke (covariance analysis)")
    return fig


# --------------------------------------------------------------------------- time simulation
def simulate(params: RideParameters, K: np.ndarray, time_s, road_front_m, road_rear_m, dt_s=None):
    """Closed-loop response to given front and rear road profiles sampled on ``time_s`` (ZOH on the road
    velocity). Returns a tidy DataFrame with the eight quantities of the paper's Figures 4-5."""
    import pandas as pd

    model = ride_model(params)
    t = np.asarray(time_s, dtype=float)
    dt = float(t[1] - t[0]) if dt_s is None else dt_s
    wf = np.gradient(np.asarray(road_front_m, float), dt)
    wr = np.gradient(np.asarray(road_rear_m, float), dt)
    Acl = model.A - model.B @ K
    Phi, Gam = discretise(Acl, model.G, dt)
    x = np.zeros(10)
    X = np.empty((t.size, 10))
    for k in range(t.size):
        X[k] = x
        x = Phi @ x + Gam @ np.array([wf[k], wr[k]])
    u = -(X @ K[0])
    xdot = X @ Acl.T + np.column_stack([wf, wr]) @ model.G.T
    return pd.DataFrame({
        "time_s": t,
        "heave_accel_m_s2": xdot[:, 6],
        "pitch_accel_rad_s2": xdot[:, 7],
        "seat_accel_m_s2": xdot[:, I_VSEAT],
        "stroke_m": X[:, I_ZSS],
        "actuator_force_N": u,
        "stroke_velocity_m_s": xdot[:, I_ZSS],
        "stroke_accel_m_s2": xdot[:, I_VSEAT] - xdot[:, 6] + params.seat_distance_m * xdot[:, 7],
        "ground_velocity_front_m_s": wf,
        "ground_velocity_rear_m_s": wr,
        "road_front_m": np.asarray(road_front_m, float),
    })


def bump_scenario(params: RideParameters, height_m: float = 0.10, length_m: float | None = None,
                  frequency_Hz: float = 10.0, duration_s: float = 3.0, dt_s: float = 1e-3, lead_in_s: float = 0.2):
    """Cosine bump (paper §2.2: 10 cm, 10 Hz at 15 m/s, i.e. 1.5 m long) for front and rear wheels."""
    from .road import cosine_bump_profile

    if not height_m > 0:
        raise ParameterError(f"bump height must be positive (got {height_m!r})")
    length = params.speed_m_s / frequency_Hz if length_m is None else length_m
    t = np.arange(0.0, duration_s, dt_s)
    x = params.speed_m_s * t
    start = params.speed_m_s * lead_in_s
    front = cosine_bump_profile(x, height_m, length, start)
    rear = cosine_bump_profile(x, height_m, length, start + params.wheelbase_m)
    return t, front, rear


def stochastic_scenario(params: RideParameters, road_class: str = "C", duration_s: float = 20.0, dt_s: float = 1e-3,
                        seed: int = 0, events=None):
    """ISO 8608 road with added bumps and potholes (default: a 6 cm bump and a 5 cm pothole)."""
    from .road import add_events, stochastic_profile

    v = params.speed_m_s
    length = v * duration_s + params.wheelbase_m + 5.0
    dx = v * dt_s
    xs, z = stochastic_profile(length, dx, road_class, seed)
    events = events if events is not None else [(0.3 * v * duration_s, 0.5, 0.06), (0.65 * v * duration_s, 0.4, -0.05)]
    z = add_events(xs, z, events)
    t = np.arange(0.0, duration_s, dt_s)
    x_front = v * t + params.wheelbase_m
    front = np.interp(x_front, xs, z)
    rear = np.interp(x_front - params.wheelbase_m, xs, z)
    return t, front, rear


def scenario_figure(sims: dict):
    """The eight panels of the paper's Figures 4-5 for several controllers (``{name: DataFrame}``)."""
    from plotly.subplots import make_subplots

    panels = [("heave_accel_m_s2", "(a) heave acceleration [m/s^2]"), ("pitch_accel_rad_s2", "(b) pitch acceleration [rad/s^2]"),
              ("seat_accel_m_s2", "(c) seat acceleration [m/s^2]"), ("stroke_m", "(d) suspension stroke [m]"),
              ("actuator_force_N", "(e) actuator force [N]"), ("stroke_velocity_m_s", "(f) suspension velocity [m/s]"),
              ("ground_velocity_front_m_s", "(g) ground velocity, front [m/s]"), ("road_front_m", "(h) road profile [m]")]
    fig = make_subplots(rows=4, cols=2, subplot_titles=[p[1] for p in panels])
    for j, (name, df) in enumerate(sims.items()):
        for i, (col, _) in enumerate(panels):
            fig.add_scatter(x=df["time_s"], y=df[col], name=name, legendgroup=name, showlegend=(i == 0),
                            row=i // 2 + 1, col=i % 2 + 1, line={"color": ["#444", "#1f77b4", "#d62728"][j % 3]})
    fig.update_xaxes(title_text="time [s]", row=4)
    fig.update_layout(height=1000, title="Time responses")
    return fig


def controller_gain(params: RideParameters, controller: Controller, q: float | None):
    model = ride_model(params)
    if controller == "PAS":
        return np.zeros((1, 10))
    if q is None:
        raise ParameterError(f"{controller} needs q")
    return lqr_gain(model, q) if controller == "FAS" else reduced_gain(model, q)


def requirements_from_simulations(sims, reserve: float = 1.25, source: str = "ride simulation"):
    """Peak stroke, stroke velocity, relative acceleration and actuator force (and the RMS force) over a
    set of simulations, times ``reserve``, as a :class:`~designspace.design.Requirements` object."""
    from .design import Requirements

    if not reserve >= 1:
        raise ParameterError(f"reserve factor must be at least 1 (got {reserve!r})")
    frames = list(sims.values()) if isinstance(sims, dict) else list(sims)
    stroke = max(float(np.max(np.abs(d["stroke_m"]))) for d in frames)
    vel = max(float(np.max(np.abs(d["stroke_velocity_m_s"]))) for d in frames)
    acc = max(float(np.max(np.abs(d["stroke_accel_m_s2"]))) for d in frames)
    force = max(float(np.max(np.abs(d["actuator_force_N"]))) for d in frames)
    rms = max(float(np.sqrt(np.mean(np.asarray(d["actuator_force_N"]) ** 2))) for d in frames)
    base = Requirements()
    return Requirements(
        source=f"{source} (reserve x{reserve:g})",
        stroke_m=2 * stroke * reserve, seat_speed_m_s=vel * reserve, seat_accel_m_s2=acc * reserve,
        seat_force_N=force * reserve, seat_force_rms_N=max(rms * reserve, 1e-9),
        spring_static_load_N=base.spring_static_load_N, spring_stiffness_N_m=base.spring_stiffness_N_m,
    ), {"peak_stroke_m": stroke, "peak_stroke_velocity_m_s": vel, "peak_relative_accel_m_s2": acc,
        "peak_actuator_force_N": force, "rms_actuator_force_N": rms}


def q_from_paper(q_paper: float, scaling: str = "si") -> float:
    """The paper's q in SI units: ``si`` takes it as printed; ``per_g2`` reads it as ``q / g^2``
    (paper-notes: the paper may have used another scaling)."""
    if scaling == "si":
        return q_paper
    if scaling == "per_g2":
        return q_paper / G**2
    raise ParameterError(f"unknown q scaling {scaling!r} (valid: si, per_g2)")


def _interp_by_stroke(df, ctrl, strokes, col="rms_seat_accel_m_s2"):
    d = df[df["controller"] == ctrl].sort_values("rms_stroke_m")
    return np.interp(strokes, d["rms_stroke_m"], d[col], left=np.nan, right=np.nan)


def tradeoff_summary(df, params: RideParameters, road_class: str) -> dict:
    """The paper's claims, in this model's numbers."""
    pas = df[df["controller"] == "PAS"]
    fas = df[df["controller"] == "FAS"]
    out: dict = {"road_class": road_class, "speed_m_s": params.speed_m_s}
    if len(pas):
        best = pas.loc[pas["rms_seat_accel_m_s2"].idxmin()]
        out["best_passive"] = {"seat_damping_N_s_m": float(best["seat_damping_N_s_m"]),
                               "rms_seat_accel_m_s2": float(best["rms_seat_accel_m_s2"]), "rms_stroke_m": float(best["rms_stroke_m"])}
        for b in (1e3, 1e5):
            mp = ride_model(params.with_(seat_damping_N_s_m=b))
            r = rms_frequency_domain(mp, np.zeros((1, 10)), road_velocity_intensity(road_class, params.speed_m_s))
            out[f"passive_b_{b:.0e}"] = {"rms_seat_accel_m_s2": r["seat_accel"], "rms_stroke_m": r["stroke"]}
    if len(fas) and len(pas):
        strokes = np.array([1.0, 2.0, 3.0]) * out["best_passive"]["rms_stroke_m"]
        acc = _interp_by_stroke(df, "FAS", strokes)
        out["fas_reduction_vs_best_passive"] = [
            {"rms_stroke_m": float(s), "reduction": float(1 - a / out["best_passive"]["rms_seat_accel_m_s2"])}
            for s, a in zip(strokes, acc) if np.isfinite(a)]
        d = fas.sort_values("rms_stroke_m")
        red = 1 - d["rms_seat_accel_m_s2"].to_numpy() / out["best_passive"]["rms_seat_accel_m_s2"]
        out["fas_rms_stroke_for_90pct_reduction_m"] = (float(np.interp(0.9, red, d["rms_stroke_m"].to_numpy()))
                                                       if red.max() >= 0.9 else None)
    if len(fas) and len(df[df["controller"] == "FASr"]):
        s = np.sort(fas["rms_stroke_m"].to_numpy())
        ratio = _interp_by_stroke(df, "FASr", s) / _interp_by_stroke(df, "FAS", s)
        ok = np.isfinite(ratio)
        out["fasr_over_fas_at_equal_stroke"] = {"median": float(np.median(ratio[ok])), "max": float(np.max(ratio[ok])),
                                                "max_at_rms_stroke_m": float(s[ok][np.argmax(ratio[ok])]),
                                                "stroke_range_m": [float(s[ok].min()), float(s[ok].max())]}
    model = ride_model(params)
    W = road_velocity_intensity(road_class, params.speed_m_s)
    readings = {}
    for scaling in ("si", "per_g2"):
        r_fas = rms_frequency_domain(model, lqr_gain(model, q_from_paper(1e4, scaling)), W)
        r_fasr = rms_frequency_domain(model, reduced_gain(model, q_from_paper(5e4, scaling)), W)
        readings[scaling] = {"FAS_q1e4_rms_stroke_m": r_fas["stroke"], "FASr_q5e4_rms_stroke_m": r_fasr["stroke"],
                             "FAS_q1e4_rms_seat_accel_m_s2": r_fas["seat_accel"], "FASr_q5e4_rms_seat_accel_m_s2": r_fasr["seat_accel"]}
    out["paper_q_readings"] = readings
    return out
