"""The virtual rig's physics: the kinematics from the motor angle, the drive's speed loop and its
references, the friction state (Dahl, LuGre, Maxwell-slip), the rigid-body dynamics about the motor
angle with the drivetrain's compliance and gap, and one sample's integration substeps. The
quantities come from the plant (:mod:`..model.plant`); nothing here names an effect."""

from __future__ import annotations

import math

import numpy as np

from ...models.drive import nut_travel_per_motor_angle_m
from ...models.mechanisms import get_mechanism
from ..model.plant import SAMPLE_S, Plant

LOCK_STIFFNESS_N_M = 7696.0 / 0.23e-3  # §6.5.2: 0.23 mm of lock deflection for 7696 N peak to peak


class OutOfTravel(ValueError):
    """The simulated motion left the mechanism's travel (an excitation too large for the rig)."""


class Kinematics:
    """The rig's seat height as a function of the motor angle (true lever length), differentiated
    numerically.

    The initialisation puts the seat at its central height (paper §5.3), whatever the true lever
    length.
    """

    def __init__(self, declared, L_true: float):
        self.k = nut_travel_per_motor_angle_m(declared["screw_lead_m"])
        self.mechanism = get_mechanism(declared["mechanism"])
        self.L = L_true
        self.yc = declared["central_height_m"]
        self.lead = declared["screw_lead_m"]
        self.y0 = self.y(0.0)

    def y(self, th):
        try:
            return self.mechanism.seat_height_at_motor_angle(th, self.L, self.yc, self.lead)
        except ValueError:
            raise OutOfTravel(
                f"the motion reaches a motor angle of {th:.3g} rad, outside the mechanism's travel"
            ) from None

    def derivs(self, th, h=1e-5):
        a, b, c = self.y(th - h), self.y(th), self.y(th + h)
        return b, (c - a) / (2 * h), (c - 2 * b + a) / (h * h)


WAVEFORMS = ("sine", "multisine", "chirp")


def reference_shape(waveform: str, f0: float, duration_s: float, t: float) -> tuple[float, float]:
    """Unit position reference and its time derivative."""
    if waveform == "multisine":
        x = dx = 0.0
        for h in (1, 3, 7):
            x += math.sin(2 * math.pi * h * f0 * t) / h
            dx += 2 * math.pi * f0 * math.cos(2 * math.pi * h * f0 * t)
        return x / 1.4, dx / 1.4  # peak of the sum is below 1.4
    if waveform == "chirp":
        rate = 9 * f0 / max(duration_s, 1e-9)  # f(t) = f0 + rate t
        phase = 2 * math.pi * (f0 * t + 0.5 * rate * t * t)
        return math.sin(phase), 2 * math.pi * (f0 + rate * t) * math.cos(phase)
    return math.sin(2 * math.pi * f0 * t), 2 * math.pi * f0 * math.cos(2 * math.pi * f0 * t)


class Friction:
    """The drivetrain's friction state against the motor angle, of a Coulomb level that may vary
    each substep: Dahl's (the library's form), LuGre's bristles, or four Maxwell-slip elements."""

    def __init__(self, plant: Plant):
        self.form = plant.friction_form
        self.sigma0 = plant.presliding_stiffness_Nm_rad
        self.sigma1 = plant.bristle_damping_Nm_s_rad
        self.F = 0.0
        self.z = 0.0  # LuGre's bristle deflection [rad]
        # Maxwell-slip: four elements of equal stiffness (a quarter of sigma0 each) whose slip
        # forces share the Coulomb level 1:2:3:4, so that they let go one after another
        self.ms_stiff = np.full(4, 0.25)
        self.ms_share = np.array([0.1, 0.2, 0.3, 0.4])
        self.ms_force = np.zeros(4)

    def step(self, w: float, dth: float, dt: float, Fc: float) -> float:
        """The friction torque after a substep of ``dth`` [rad] at speed ``w``, level ``Fc``."""
        if Fc <= 0:
            self.F = 0.0
        elif self.form == "lugre":
            # bristles dz/dt = w - sigma0 |w| z / Fc, F = sigma0 z + sigma1 dz/dt
            dz = w - self.sigma0 * abs(w) * self.z / Fc
            self.z += dz * dt
            self.F = self.sigma0 * self.z + self.sigma1 * dz
        elif self.form == "maxwell":
            # each element sticks until its share of the Coulomb level, then slips
            self.ms_force = np.clip(
                self.ms_force + self.sigma0 * self.ms_stiff * dth,
                -Fc * self.ms_share,
                Fc * self.ms_share,
            )
            self.F = float(self.ms_force.sum())
        else:
            F = self.F
            F += self.sigma0 * (1.0 - math.copysign(1.0, dth) * F / Fc) * dth if dth != 0 else 0.0
            self.F = max(-Fc, min(Fc, F))
        return self.F


class Body:
    """The rig's rigid-body dynamics about the motor angle (the Lagrange equation of the module
    docstring), with the nut-to-seat deflection (compliance and gap) carried quasi-statically; in
    the locked test the seat is held by the lock instead."""

    def __init__(self, plant: Plant, kin, locked: bool):
        self.kin, self.k, self.locked = kin, kin.k, locked
        self.J, self.ms, self.mH = (
            plant.drive_inertia_kg_m2,
            plant.seat_mass_kg,
            plant.carrier_mass_kg,
        )
        self.ks, self.p0 = plant.spring_stiffness_N_m, plant.spring_preload_N
        self.kc, self.gap, self.g = (
            plant.drivetrain_stiffness_N_m,
            plant.backlash_m,
            plant.gravity_m_s2,
        )
        self.c_lock = None
        self.seat_z = 0.0  # locked test: seat deflection against the lock [m]
        self.defl = 0.0  # nut-to-seat deflection along the carrier (compliance + gap) [m]
        self.s_gap = 1.0  # the side of the gap the nut bears on

    def accel(self, th, w, y, yp, ypp, tau: float, Q: float) -> float:
        """The motor's angular acceleration [rad/s^2] at angle ``th`` and speed ``w`` (seat
        height ``y`` and its derivatives by the angle) under the delivered torque ``tau`` and the
        load ``Q`` (friction and load terms) [N m]."""
        k, kc, gap = self.k, self.kc, self.gap
        if self.locked:
            # seat held by the lock; the drivetrain (compliance + gap) carries the force
            # quasi-statically
            if self.c_lock is None:
                self.c_lock = (k / yp) ** 2 / LOCK_STIFFNESS_N_M
            xh = k * th
            u = abs(xh) - 0.5 * gap
            Fx = math.copysign(u * kc / (1 + kc * self.c_lock), xh) if u > 0 else 0.0
            self.seat_z = Fx * (k / yp) / LOCK_STIFFNESS_N_M
            return (tau - Q - Fx * k) / (self.J + self.mH * k * k)
        ms = self.ms
        M = self.J + self.mH * k * k + ms * yp * yp
        dM = 2 * ms * yp * ypp
        Fs_up = self.p0 - self.ks * (y - self.kin.y0)
        dV = (ms * self.g - Fs_up) * yp
        alpha = (tau - Q - dV - 0.5 * dM * w * w) / M
        # nut-to-seat deflection (compliance + gap) under the seat-side force, quasi-static
        Fx = (ms * (ypp * w * w + yp * alpha + self.g) - Fs_up) * yp / k
        if abs(Fx) > 1.0:
            self.s_gap = math.copysign(1.0, Fx)
        self.defl = Fx / kc + 0.5 * gap * self.s_gap
        return alpha


def built_terms(kin, factories):
    """The plant's terms built on the rig's kinematics (each called every substep)."""
    return tuple(make(kin) for make in factories)


class SpeedLoop:
    """The drive's PI speed loop with anti-windup, its P position gain ``Kp`` [1/s] for the
    sine-type references; tuned on the declared model at the central position."""

    def __init__(self, declared, kin, torque_max_Nm: float):
        _, yp0, _ = kin.derivs(0.0)
        Jm = (
            declared["drive_inertia_kg_m2"]
            + declared["carrier_mass_kg"] * kin.k**2
            + declared["seat_mass_kg"] * yp0**2
        )
        wc = 250.0
        self.Kv, self.Ti, self.Kp = Jm * wc, 4.0 / wc, wc / 6.0
        self.torque_max_Nm = torque_max_Nm
        self.integ = 0.0

    def torque(self, err: float) -> float:
        """The torque reference [N m] for a speed error ``err`` [rad/s] over one sample."""
        self.integ += err * SAMPLE_S / self.Ti
        tau = self.Kv * (err + self.integ)
        if abs(tau) > self.torque_max_Nm:
            self.integ -= err * SAMPLE_S / self.Ti
            tau = math.copysign(self.torque_max_Nm, tau)
        return tau


class Substeps:
    """One sample of the plant in ``substeps`` integration steps: the drive's dead time and hold,
    the friction level and state, the load terms and the body's dynamics."""

    def __init__(self, plant: Plant, kin, body: Body, substeps: int):
        self.kin, self.body, self.substeps = kin, body, substeps
        self.dt = SAMPLE_S / substeps
        # the dead time in whole substeps and a fraction of one, interpolated between the two
        # references it falls between (a delay is no multiple of the integration step)
        whole, self.frac = divmod(plant.delay_s / self.dt, 1.0)
        self.buf = [0.0] * (int(whole) + 1)
        self.ramped = plant.hold == "ramp"
        self.tau_prev = 0.0  # the last sample's torque reference (for the ramped hold)
        self.friction = Friction(plant)
        self.levels, self.loads = (
            built_terms(kin, plant.friction_terms),
            built_terms(kin, plant.load_terms),
        )
        self.torque_constant, self.Fc0, self.b = (
            plant.torque_constant,
            plant.coulomb_Nm,
            plant.viscous_Nm_s_rad,
        )

    def run(self, t: float, th: float, w: float, tau_ref: float) -> tuple[float, float, float]:
        """The motor angle [rad], speed [rad/s] and acceleration [rad/s^2] after one sample."""
        buf, dt, n, derivs, frac = self.buf, self.dt, self.substeps, self.kin.derivs, self.frac
        levels, loads, step, accel = self.levels, self.loads, self.friction.step, self.body.accel
        torque_constant, Fc0, b, ramped = self.torque_constant, self.Fc0, self.b, self.ramped
        tau_prev, alpha = self.tau_prev, 0.0
        for j in range(n):
            if ramped:  # the drive ramps to each new reference across the sample
                buf.append(tau_prev + (tau_ref - tau_prev) * (j + 1) / n)
            else:
                buf.append(tau_ref)
            # a Coulomb level that the effects' terms may make depend on speed and position
            y, yp, ypp = derivs(th)
            Fc = Fc0
            for level in levels:
                Fc += level(th, w, yp)
            Q = step(w, w * dt, dt, Fc) + b * w
            for load in loads:
                Q += load(t, th, w)
            older, newer = buf.pop(0), buf[0]
            applied = (1.0 - frac) * newer + frac * older
            alpha = accel(th, w, y, yp, ypp, torque_constant * applied, Q)
            # the substep's acceleration held across it, as the drive holds its torque (the
            # semi-implicit step th += w_new dt would lead the motion by half a substep)
            th += (w + 0.5 * alpha * dt) * dt
            w += alpha * dt
        self.tau_prev = tau_ref
        return th, w, alpha


def speed_reference(experiment, t, th_meas, kw) -> tuple[float, float]:
    """The angle reference and the speed reference of one sample."""
    ramp = 0.5 * (1 - math.cos(math.pi * min(t, 1.0))) if t < 1.0 else 1.0
    th_ref, w_ref = 0.0, 0.0
    if experiment in ("slow_sine", "spring", "presliding", "free"):
        shape, dshape = reference_shape(kw["waveform"], kw["frequency_Hz"], kw["duration_s"], t)
        th_ref = kw["amplitude_rad"] * ramp * shape
        w_ref = kw["amplitude_rad"] * ramp * dshape + kw["Kp"] * (th_ref - th_meas)
    elif experiment == "speed_step":
        phase = (t / kw["step_s"]) % 4.0
        on = 1.0 if phase < 1 or phase >= 3 else -1.0
        w_ref = kw["speed_rad_s"] * on if t > 0.2 else 0.0
    return th_ref, w_ref
