"""Half-car + seat ride model (paper §2, Appendix A): parameters, state space, discretisation.

States ``x`` (10): front tyre deflection, front unsprung velocity, rear tyre deflection, rear
unsprung velocity, front and rear suspension deflections, body heave velocity, pitch rate,
seat-suspension deflection ``z_ss`` and seat velocity. Inputs: actuator force ``u`` between seat and
body at the seat position (positive pushes the seat up) and the road velocities ``w = [w_f, w_r]``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from ..errors import ParameterError

STATE_NAMES = (
    "z_tf",
    "v_usf",
    "z_tr",
    "v_usr",
    "d_f",
    "d_r",
    "v_body",
    "pitch_rate",
    "z_ss",
    "v_seat",
)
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
    actuator_mass_kg: float = Field(
        0.0,
        ge=0,
        le=1e4,
        description="an actuator's inertia referred to the seat stroke (an inerter between seat "
        "and body; 0: the ideal actuator)",
    )

    @property
    def wheelbase_m(self) -> float:
        return self.front_distance_m + self.rear_distance_m

    @property
    def delay_s(self) -> float:
        return self.wheelbase_m / self.speed_m_s

    def with_(self, **kw) -> RideParameters:
        try:
            return RideParameters.model_validate({**self.model_dump(), **kw})
        except ValidationError as exc:
            err = exc.errors()[0]
            raise ParameterError(
                f"ride parameter {'.'.join(map(str, err['loc']))}: {err['msg']} (got "
                f"{err.get('input')!r})"
            ) from None


def ride_parameters(**kw) -> RideParameters:
    return RideParameters().with_(**kw)


@dataclass(frozen=True)
class RideModel:
    A: np.ndarray
    B: np.ndarray  # actuator force
    G: np.ndarray  # road velocities (2 columns)
    C_acc: np.ndarray  # seat acceleration row
    D_acc: float  # its direct dependence on u
    params: RideParameters


def ride_model(p: RideParameters) -> RideModel:
    """Continuous-time state-space matrices of the half-car + seat model."""
    Ms, Jp, mu, msd = p.body_mass_kg, p.pitch_inertia_kg_m2, p.unsprung_mass_kg, p.seat_mass_kg
    kt, bt, ks, bs = (
        p.tyre_stiffness_N_m,
        p.tyre_damping_N_s_m,
        p.suspension_stiffness_N_m,
        p.suspension_damping_N_s_m,
    )
    kss, bss, lf, lr, ls = (
        p.seat_stiffness_N_m,
        p.seat_damping_N_s_m,
        p.front_distance_m,
        p.rear_distance_m,
        p.seat_distance_m,
    )
    n = 10
    A = np.zeros((n, n))
    B = np.zeros((n, 1))
    Gm = np.zeros((n, 2))
    # kinematic rows
    A[0, 1] = 1
    Gm[0, 0] = -1
    A[2, 3] = 1
    Gm[2, 1] = -1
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
    F_sf = -ks * row(d_f=1) - bs * dfd  # on the body, front
    F_sr = -ks * row(d_r=1) - bs * drd
    F_tf = -kt * row(z_tf=1) - bt * row(v_usf=1)
    F_tf_w = np.array([bt, 0.0])
    F_tr = -kt * row(z_tr=1) - bt * row(v_usr=1)
    F_tr_w = np.array([0.0, bt])
    F_seat = -kss * row(z_ss=1) - bss * dss  # on the seat (+ u)
    A[1] = (-F_sf + F_tf) / mu
    Gm[1] = F_tf_w / mu
    A[3] = (-F_sr + F_tr) / mu
    Gm[3] = F_tr_w / mu
    A[6] = (F_sf + F_sr - F_seat) / Ms
    B[6] = -1 / Ms
    A[7] = (lf * F_sf - lr * F_sr + ls * F_seat) / Jp
    B[7] = ls / Jp
    A[9] = F_seat / msd
    B[9] = 1 / msd
    if p.actuator_mass_kg > 0:
        _add_inerter(A, B, Gm, p)
    return RideModel(A, B, Gm, A[9].copy(), float(B[9, 0]), p)


_VELOCITY_ROWS = (1, 3, 6, 7, 9)  # v_usf, v_usr, v_body, pitch_rate, v_seat


def _add_inerter(A, B, Gm, p: RideParameters) -> None:
    """An inertia ``b`` on the seat-suspension stroke (an actuator's reflected mass), in place.

    Its kinetic energy ``b/2 (dz_ss/dt)^2`` with ``dz_ss/dt = v_seat - v_body + l_s pitch_rate``
    adds ``b c c'`` to the mass matrix of the velocity states; the force rows are solved through
    it (the seat and the body point under it exchange ``b z_ss''``).
    """
    idx = list(_VELOCITY_ROWS)
    masses = np.array(
        [
            p.unsprung_mass_kg,
            p.unsprung_mass_kg,
            p.body_mass_kg,
            p.pitch_inertia_kg_m2,
            p.seat_mass_kg,
        ]
    )
    c = np.array([0.0, 0.0, -1.0, p.seat_distance_m, 1.0])
    M = np.diag(masses) + p.actuator_mass_kg * np.outer(c, c)
    for mat in (A, B, Gm):
        mat[idx] = np.linalg.solve(M, masses[:, None] * mat[idx])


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
