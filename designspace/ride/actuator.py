"""The seat with a real actuator: its reflected mass, its drivetrain's first mode, its force limit
over the stroke and its friction, in the time domain with saturation.

The ride model's ten states (:mod:`.model`) gain two: the drivetrain's deflection
``delta = z_m - z_ss`` between the motor-side stroke ``z_m`` and the seat's, and the motor-side
stroke velocity ``v_m``. The actuator's inertia referred to the seat stroke, ``m_a``, moves with
``z_m``; the drivetrain (stiffness ``k_d`` and damping ``c_d`` referred to the seat) passes
``F_d = k_d delta + c_d delta'`` to the seat and its reaction to the body under it::

    m_a v_m' = F_m - F_c(v_m) - F_d,       F_m = clip(u, -F_lim(z_ss, v_m), F_lim(z_ss, v_m))

with ``u = -K x`` the controller's command on the ten ride states (designed on the rigid model:
the ride model with ``m_a`` as an inerter), ``F_lim`` the motor's torque-speed limit through the
mechanism's transfer at the present stroke, and ``F_c`` the Coulomb friction, regularised over a
velocity that the sampling can resolve. A rigid drivetrain (``k_d`` infinite) or no actuator mass
gives the ten-state model with the inerter.

The linear part is discretised exactly (zero-order hold over the controller's sample); the loop
over the samples, where the limit and the friction act, is compiled by Numba.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numba
import numpy as np

from ..errors import ParameterError
from ..models import drive
from .model import I_VSEAT, I_ZSS, RideParameters, discretise, ride_model

DRIVETRAIN_DAMPING_RATIO = 0.05
"""Damping ratio of the drivetrain's first mode (estimated: ball-screw drives are lightly damped,
a few per cent; no datasheet gives it)."""

N_STATES = 12
I_DELTA, I_VM = 10, 11


@dataclass(frozen=True)
class Actuator:
    """A design's actuator as the seat sees it (SI, referred to the seat stroke).

    Attributes
    ----------
    mass_kg : float
        Reflected inertia of motor, coupling, spindle and carrier at the static seat position [kg].
    stiffness_N_m : float
        Drivetrain stiffness referred to the seat at the static position [N/m] (``inf``: rigid).
    friction_torque_Nm : float
        Coulomb friction at the motor shaft [N m].
    max_torque_Nm, rated_torque_Nm : float
        Peak torque and the torque at the maximum speed's end of the torque-speed line [N m].
    rated_speed_rad_s, max_speed_rad_s : float
        Motor speeds of the torque-speed corners [rad/s]; past the maximum speed the drive adds no
        torque in the direction of motion.
    torque_constant : float
        Delivered torque per commanded torque (calibration) [1].
    force_per_torque_poly : tuple of float
        Seat force per motor torque as a polynomial in the stroke ``z_ss`` [N/(N m)]
        (``numpy.polyval`` order), over the design's stroke.
    speed_per_stroke_speed_poly : tuple of float
        Motor speed per stroke velocity, a polynomial in ``z_ss`` [rad/m].
    stroke_half_m : float
        Half the design's stroke [m]; the polynomials are evaluated inside it.
    efficiency : float
        Of the drive in motoring [1]; the seat force per torque includes it, the friction (a
        loss at the shaft) does not.
    damping_ratio : float
        Of the drivetrain's first mode [1].
    """

    mass_kg: float
    stiffness_N_m: float
    friction_torque_Nm: float
    max_torque_Nm: float
    rated_torque_Nm: float
    rated_speed_rad_s: float
    max_speed_rad_s: float
    torque_constant: float
    force_per_torque_poly: tuple[float, ...]
    speed_per_stroke_speed_poly: tuple[float, ...]
    stroke_half_m: float
    efficiency: float = 1.0
    damping_ratio: float = DRIVETRAIN_DAMPING_RATIO

    def __post_init__(self):
        for name in ("mass_kg", "friction_torque_Nm"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ParameterError(f"actuator {name}: {v!r} is not a finite value >= 0")
        for name in ("max_torque_Nm", "rated_torque_Nm", "max_speed_rad_s", "torque_constant"):
            v = getattr(self, name)
            if not v > 0:
                raise ParameterError(f"actuator {name}: {v!r} is not > 0")
        if not self.stiffness_N_m > 0:
            raise ParameterError(f"actuator stiffness_N_m: {self.stiffness_N_m!r} is not > 0")

    @property
    def rigid(self) -> bool:
        return math.isinf(self.stiffness_N_m) or self.mass_kg == 0

    @property
    def ideal(self) -> bool:
        """No mass, rigid, no friction and no limit: no motor to speak of."""
        return (
            self.rigid and self.mass_kg == 0 and self.friction_torque_Nm == 0 and not (self.limited)
        )

    @property
    def limited(self) -> bool:
        return math.isfinite(self.max_torque_Nm)

    def force_per_torque(self, z_m):
        return np.polyval(self.force_per_torque_poly, np.clip(z_m, *self._span()))

    def speed_per_stroke_speed(self, z_m):
        return np.polyval(self.speed_per_stroke_speed_poly, np.clip(z_m, *self._span()))

    def friction_N(self, z_m):
        """Coulomb friction referred to the seat at stroke ``z_m`` [N]."""
        return self.friction_torque_Nm * self.force_per_torque(z_m) / self.efficiency

    def _span(self):
        return -self.stroke_half_m, self.stroke_half_m

    def frequency_Hz(self) -> float:
        """The drivetrain mode with the seat held [Hz] (``inf`` when rigid)."""
        if self.rigid:
            return math.inf
        return math.sqrt(self.stiffness_N_m / self.mass_kg) / (2 * math.pi)


def ideal_actuator() -> Actuator:
    """No mass, rigid, no friction, no limit: the ideal actuator of the comfort trade-off."""
    return Actuator(
        0.0,
        math.inf,
        0.0,
        math.inf,
        math.inf,
        math.inf,
        math.inf,
        1.0,
        (1.0,),
        (1.0,),
        1.0,
    )


def control_parameters(params: RideParameters, act: Actuator) -> RideParameters:
    """The ride parameters the controller is designed on: the rigid model, the actuator's mass as
    an inerter on the stroke."""
    return params.with_(actuator_mass_kg=act.mass_kg)


@functools.lru_cache(maxsize=8)
def sampled_plant(params: RideParameters, act: Actuator):
    """``(A, B, G, Phi, Gam)``: :func:`plant_matrices` and their zero-order-hold discretisation
    at the controller's step (``Gam``: the force column, then the two road columns), computed once
    per car and actuator (a comfort runs the road, the bump and the loop's stability on them)."""
    A, B, G = plant_matrices(params, act)
    Phi, Gam = discretise(A, np.hstack([B, G]), params.sample_time_s)
    out = (A, B, G, Phi, Gam)
    for m in out:  # shared between calls: read-only
        m.flags.writeable = False
    return out


def plant_matrices(params: RideParameters, act: Actuator):
    """``(A, B, G)`` of the seat with the actuator: 12 states (10 when rigid), ``B`` the net
    motor-side force (command minus friction), ``G`` the two road velocities."""
    if act.rigid:
        m = ride_model(control_parameters(params, act))
        return m.A, m.B, m.G
    m = ride_model(params)  # the seat and car without the actuator's mass
    n = N_STATES
    A = np.zeros((n, n))
    A[:10, :10] = m.A
    G = np.zeros((n, 2))
    G[:10] = m.G
    zss_rate = np.zeros(n)
    zss_rate[:10] = m.A[I_ZSS]
    delta_rate = -zss_rate
    delta_rate[I_VM] += 1.0
    k, mass = act.stiffness_N_m, act.mass_kg
    c = 2 * act.damping_ratio * math.sqrt(k * mass)
    f_d = np.zeros(n)  # the drivetrain's force on the seat, over the states
    f_d[I_DELTA] = k
    f_d += c * delta_rate
    A[:10] += m.B @ f_d[None, :]
    A[I_DELTA] = delta_rate
    A[I_VM] = -f_d / mass
    B = np.zeros((n, 1))
    B[I_VM, 0] = 1.0 / mass
    return A, B, G


@dataclass(frozen=True, eq=False)
class ActuatedRun:
    """One time response of the seat with an actuator: arrays over the samples (SI)."""

    time_s: np.ndarray
    states: np.ndarray  # samples x states
    command_N: np.ndarray  # the controller's u, a seat force
    force_N: np.ndarray  # the motor's force referred to the seat, after its limit
    friction_N: np.ndarray  # the Coulomb friction referred to the seat
    limit_N: np.ndarray  # the force limit at the sample's stroke and speed
    seat_accel_m_s2: np.ndarray  # the mean over each sample
    stroke_m: np.ndarray
    stroke_velocity_m_s: np.ndarray
    stroke_accel_m_s2: np.ndarray  # the mean over each sample
    seat_force_N: np.ndarray  # the drive's force on the seat
    motor_speed_rad_s: np.ndarray
    motor_torque_Nm: np.ndarray  # delivered
    saturated: np.ndarray  # bool: the command exceeded the limit


def loop_spectral_radius(params: RideParameters, act: Actuator, K: np.ndarray) -> float:
    """Spectral radius of the sampled linear loop (no limit, no friction): below 1 when the
    controller keeps the seat with this actuator stable [1]."""
    A, B, _, Phi, Gam = sampled_plant(params, act)
    Gam = Gam[:, :1]
    K_full = np.zeros((1, A.shape[0]))
    K_full[0, :10] = np.asarray(K, dtype=float).reshape(-1)[:10]
    return float(np.max(np.abs(np.linalg.eigvals(Phi - Gam @ K_full))))


def slip_speed_m_s(act: Actuator, params: RideParameters) -> float:
    """The velocity over which the Coulomb friction is regularised (``tanh(v / v_s)``) [m/s].

    The friction's slope at rest, ``F_c / v_s``, is an extra damping on the moving mass; held over
    a sample ``T_s`` it stays stable while ``F_c T_s / (m v_s) <= 1``. So ``v_s`` is the larger
    of 0.1 mm/s and ``F_c T_s / m``, with ``m`` the motor-side mass (the actuator's, or the seat's
    and the actuator's on a rigid drivetrain) and ``F_c`` the largest over the stroke: the stick
    phases shorter than a sample are not resolved.
    """
    z = np.linspace(-act.stroke_half_m, act.stroke_half_m, 21)
    f_c = float(np.max(np.abs(act.friction_N(z)))) if act.friction_torque_Nm > 0 else 0.0
    mass = act.mass_kg if not act.rigid else act.mass_kg + params.seat_mass_kg
    return max(1e-4, f_c * params.sample_time_s / mass)


def torque_speed_table(act: Actuator) -> tuple[np.ndarray, np.ndarray]:
    """The motor's torque limit (:func:`~designspace.models.drive.motor_torque_limit_Nm`) at its
    corner speeds and beyond, for linear interpolation in the loop: exact, the limit is piecewise
    linear between these speeds [rad/s], [N m]."""
    if not act.limited:
        return np.array([0.0, 1.0]), np.array([1e300, 1e300])
    w = np.array([0.0, act.rated_speed_rad_s, act.max_speed_rad_s, 2 * act.max_speed_rad_s, 1e300])
    w = np.maximum.accumulate(np.where(np.isfinite(w), w, 1e300))
    torque = drive.motor_torque_limit_Nm(
        w[:-1], act.max_torque_Nm, act.rated_torque_Nm, act.rated_speed_rad_s, act.max_speed_rad_s
    )
    return w, np.maximum(np.append(torque, torque[-1]), 0.0)


@numba.njit(cache=True)
def _horner(c, x):
    y = 0.0
    for ci in c:
        y = y * x + ci
    return y


@numba.njit(cache=True)
def _dot(a, x):
    y = 0.0
    for i in range(x.size):
        y += a[i] * x[i]
    return y


@numba.njit(cache=True)
def _loop(Phi, gam_u, d, k_row, z_row, v_row, gain_poly, speed_poly, table_w, table_T, scalars):
    """The sampled loop: ``x+ = Phi x + gam_u (F_m - F_c) + d_k`` with the command, its limit and
    the friction at each sample (``d``: samples x states; ``scalars``: stroke half, torque
    constant, max speed, friction torque, efficiency, slip speed, the fraction of the friction fed
    forward)."""
    half, k_m, w_max, t_c, eta, v_s, comp = scalars
    n, n_steps = Phi.shape[0], d.shape[0]
    X = np.zeros((n_steps + 1, n))  # and the state after the last sample
    out = np.empty((n_steps, 5))  # command, force, friction, limit, motor speed
    for k in range(n_steps):
        x = X[k]
        z = min(max(_dot(z_row, x), -half), half)
        v = _dot(v_row, x)
        gain = _horner(gain_poly, z)
        fric = t_c * gain / eta * np.tanh(v / v_s)
        u = -_dot(k_row, x) + comp * fric
        omega = _horner(speed_poly, z) * v
        limit = k_m * np.interp(abs(omega), table_w, table_T) * gain
        upper = 0.0 if (abs(omega) > w_max and v > 0) else limit
        lower = 0.0 if (abs(omega) > w_max and v < 0) else limit
        force = min(max(u, -lower), upper)
        out[k, 0], out[k, 1], out[k, 2], out[k, 3], out[k, 4] = u, force, fric, limit, omega
        net = force - fric
        nxt = X[k + 1]
        for i in range(n):
            nxt[i] = _dot(Phi[i], x) + gam_u[i] * net + d[k, i]
    return X, out


def simulate_actuated(
    params: RideParameters,
    act: Actuator,
    K: np.ndarray,
    time_s,
    road_front_m,
    road_rear_m,
    friction_compensation: float = 0.0,
) -> ActuatedRun:
    """Time response of the seat with the actuator under the gain ``K`` (1 x 10, on the ride
    states) to front and rear road profiles sampled at the controller's ``sample_time_s``.

    Parameters
    ----------
    params : RideParameters
        The car and seat (without the actuator's mass: it comes from ``act``).
    act : Actuator
        The actuator (:func:`ideal_actuator` for none).
    K : ndarray
        The controller's gain on the ten ride states [N per state unit].
    time_s, road_front_m, road_rear_m : array_like
        Sample times [s] (uniform, at ``params.sample_time_s``) and road heights [m].
    friction_compensation : float
        The fraction of the actuator's friction (at the sampled speed) that the controller adds
        to its command [1]: 0 none, 1 all of it.

    Returns
    -------
    ActuatedRun
    """
    t = np.asarray(time_s, dtype=float)
    dt = params.sample_time_s
    if not (0.0 <= friction_compensation <= 2.0):
        raise ParameterError(
            f"friction_compensation {friction_compensation!r}: a fraction in [0, 2]"
        )
    if t.size < 2 or not np.allclose(np.diff(t), dt, rtol=1e-6, atol=1e-12):
        raise ParameterError(
            f"actuated seat: the road must be sampled at the controller's step {dt:g} s"
        )
    A, B, G, Phi, Gam = sampled_plant(params, act)
    n = A.shape[0]
    w = np.column_stack(
        [
            np.gradient(np.asarray(road_front_m, float), dt),
            np.gradient(np.asarray(road_rear_m, float), dt),
        ]
    )
    k_row = np.zeros(n)
    k_row[:10] = np.asarray(K, dtype=float).reshape(-1)[:10]
    v_row = np.eye(n)[I_VM] if n == N_STATES else A[I_ZSS].copy()
    table_w, table_T = torque_speed_table(act)
    scalars = np.array(
        [
            act.stroke_half_m,
            act.torque_constant,
            act.max_speed_rad_s if math.isfinite(act.max_speed_rad_s) else 1e300,
            act.friction_torque_Nm,
            act.efficiency,
            slip_speed_m_s(act, params),
            friction_compensation,
        ]
    )
    X_all, out = _loop(
        np.ascontiguousarray(Phi),
        np.ascontiguousarray(Gam[:, 0]),
        np.ascontiguousarray(w @ Gam[:, 1:].T),
        k_row,
        np.eye(n)[I_ZSS],
        v_row,
        np.asarray(act.force_per_torque_poly, float),
        np.asarray(act.speed_per_stroke_speed_poly, float),
        table_w,
        table_T,
        scalars,
    )
    u, force, fric, limit, omega = out.T
    net = force - fric
    X = X_all[:-1]
    # accelerations as the mean over each sample (the velocity change over it): the force is held
    # over the sample, and an instant's value would depend on which side of the step it is read
    stroke_rate = A[I_ZSS]
    seat_acc = np.diff(X_all[:, I_VSEAT]) / dt
    stroke_vel = X @ stroke_rate
    stroke_acc = np.diff(X_all @ stroke_rate) / dt
    if n == N_STATES:
        k, mass = act.stiffness_N_m, act.mass_kg
        c = 2 * act.damping_ratio * math.sqrt(k * mass)
        delta_rate = X @ A[I_DELTA]
        seat_force = k * X[:, I_DELTA] + c * delta_rate
    else:
        seat_force = net - act.mass_kg * stroke_acc
    gain = act.force_per_torque(X[:, I_ZSS])
    return ActuatedRun(
        time_s=t,
        states=X,
        command_N=u,
        force_N=force,
        friction_N=fric,
        limit_N=limit,
        seat_accel_m_s2=seat_acc,
        stroke_m=X[:, I_ZSS],
        stroke_velocity_m_s=stroke_vel,
        stroke_accel_m_s2=stroke_acc,
        seat_force_N=seat_force,
        motor_speed_rad_s=omega,
        motor_torque_Nm=force / gain,
        saturated=np.abs(u - force) > 1e-9 * np.maximum(1.0, np.abs(u)),
    )
