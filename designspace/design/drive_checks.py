"""Drive sizing over a duty cycle, as servo vendors' tools do it (catalog-facts.md §8): the
torque-speed points, the RMS torque, the inertia ratio, and the spindle's buckling, DN value,
permissible and critical speed and L10 life at every duty sample; and the check that fails for
want of catalogue data (:mod:`.data_gaps`)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from ..models import _math as m
from ..models import drive, spindle
from ..models.mechanisms import get_mechanism
from .duty import DutyCycle
from .schema import Requirements
from .spec import CheckSpec, as_column, nut_travel, want_of_data

DUTY_STROKE_CHECK = "duty cycle: seat motion within the suspension stroke"


def duty_points(p: Mapping[str, Any], duty: DutyCycle) -> dict[str, Any]:
    """Motor speed [rad/s], motor torque [N m] and axial spindle force [N] at every duty sample.

    The seat height of a sample is the design's central height plus its relative position,
    clipped to the design's stroke; the nut motion comes from the mechanism's exact kinematics.
    """
    mech = get_mechanism(p["mechanism"])
    sym = m.is_symbolic(*(v for v in p.values() if not isinstance(v, (str, bool, tuple))))
    L, y_lo, y_hi = p["lever_length_m"], p["seat_height_low_m"], p["seat_height_high_m"]
    z = as_column(duty.seat_position_m, sym)
    v = as_column(duty.seat_speed_m_s, sym)
    a = as_column(duty.seat_accel_m_s2, sym)
    f = as_column(duty.seat_force_N, sym)
    y = m.fmin(m.fmax(0.5 * (y_lo + y_hi) + z, y_lo), y_hi)
    r = mech.ratio(y, L)
    # orientation of the nut coordinate: +1 when the nut coordinate grows as the seat rises
    y_mid = 0.5 * (y_lo + y_hi)
    xd_unit = mech.nut_motion(y_mid, 1.0 + 0 * y_mid, 0 * y_mid, L)[1]
    sgn = m.sign(xd_unit)
    _, xd, xdd = mech.nut_motion(y, v, a, L)
    j_tot = drive.drive_inertia_kg_m2(
        p["motor_inertia_kg_m2"], p["coupling_inertia_kg_m2"], p["screw_inertia_kg_m2"]
    )
    omega = drive.motor_speed_rad_s(sgn * xd, p["lead_m"])
    torque_load = drive.motor_torque_for_seat_load_Nm(
        f, r, sgn * xdd, p["lead_m"], p["efficiency"], p["carrier_mass_kg"], j_tot
    )
    # the drive also overcomes the identified Coulomb friction (smoothly signed)
    torque = torque_load + p.get("coulomb_friction_Nm", 0.0) * m.tanh(omega / 1.0)
    axial = m.fabs(f / r + p["carrier_mass_kg"] * sgn * xdd)
    return {"motor_speed_rad_s": omega, "motor_torque_Nm": torque, "axial_force_N": axial}


def _sum(x, sym: bool):
    if sym:
        import casadi as ca

        return ca.sum1(x)
    x = np.asarray(x)
    return np.sum(x, axis=-1, keepdims=x.ndim > 1)


def sizing_specs(p, env, req: Requirements, duty: DutyCycle | None, sym: bool) -> list[CheckSpec]:
    """Servo-vendor sizing (catalog-facts.md §8) and the spindle's buckling, DN and life checks."""
    out = []
    km, fric = p.get("torque_constant", 1.0), p.get("coulomb_friction_Nm", 0.0)
    j_motor = p["motor_inertia_kg_m2"]
    ratio = env["motor_side_inertia_kg_m2"] / j_motor - 1
    out.append(
        CheckSpec(
            "load-to-rotor inertia ratio, highest over stroke",
            ratio,
            req.inertia_ratio_max,
            "1",
            "<=",
            note="servo sizing practice: inertia matching for a stable, stiff loop",
            reduce="max",
        )
    )
    free_max = p["screw_free_length_min_m"] + nut_travel(env, sym)
    f_buckle = spindle.buckling_load_N(p["screw_core_diameter_m"], free_max, p["screw_mounting"])
    omega_env = env["motor_speed_required_rad_s"]
    axial_env = env["actuator_force_required_N"]
    if duty is None:
        out += _spindle_specs(p, req, axial_env, omega_env, f_buckle)
        return out
    pts = duty_points(p, duty)
    w = m.fabs(pts["motor_speed_rad_s"])
    # the kinematics clip a sample to the stroke: say so where the duty runs past it
    out.append(
        CheckSpec(
            DUTY_STROKE_CHECK,
            float(np.max(np.abs(duty.seat_position_m))),
            0.5 * (p["seat_height_high_m"] - p["seat_height_low_m"]),
            "m",
            "<=",
            note="the duty's largest excursion from the central position against half the stroke",
        )
    )
    t_abs = m.fabs(pts["motor_torque_Nm"])
    margin = 1 - req.torque_speed_margin
    lim = (
        km
        * drive.motor_torque_limit_Nm(
            w,
            p["max_torque_Nm"],
            p["rated_torque_Nm"],
            p["rated_speed_rad_s"],
            p["motor_max_speed_rad_s"],
        )
        - fric
    )
    g_ts = (t_abs - margin * lim) / (margin * p["max_torque_Nm"])
    util = t_abs / lim if sym else np.where(lim > 0, t_abs / np.where(lim > 0, lim, 1.0), np.inf)
    out.append(
        CheckSpec(
            "duty cycle: torque-speed points under the motor's limit",
            util,
            margin,
            "1",
            "<=",
            note=f"{req.torque_speed_margin:.0%} margin; limit: peak torque to rated speed, "
            "then a line to rated torque at max speed",
            reduce="max",
            g=g_ts,
        )
    )
    wts = as_column(duty.weight_s, sym)
    total_s = float(np.sum(duty.weight_s))
    if duty.time_series:
        rms = m.sqrt(_sum(pts["motor_torque_Nm"] ** 2 * wts, sym) / total_s)
        out.append(
            CheckSpec(
                "duty cycle: RMS motor torque against the rated torque (thermal)",
                rms,
                km * p["rated_torque_Nm"],
                "N m",
                "<=",
            )
        )
    axial = pts["axial_force_N"]  # a magnitude already
    out += _spindle_specs(p, req, axial, w, f_buckle)
    out += _duty_speed_specs(p, req, w)
    life = "spindle L10 life over the duty cycle"
    gaps = dict(p.get("data_gaps", ()))
    if duty.time_series and life in gaps:
        out.append(want_of_data(life, "h", gaps[life]))
    elif duty.time_series:
        revs = w * wts  # weights by revolutions (ISO 3408-5 cubic mean load)
        loaded = spindle.preloaded_axial_load_N(axial, p.get("screw_preload_N", 0.0))
        f_m = (_sum(loaded**3 * revs, sym) / (_sum(revs, sym) + 1e-300)) ** (1 / 3)
        n_mean = _sum(revs, sym) / total_s / (2 * math.pi)  # [rev/s]
        hours = (
            spindle.l10_life_revolutions(p["screw_dynamic_load_N"], f_m + 1e-9)
            / (n_mean + 1e-12)
            / 3600
        )
        out.append(
            CheckSpec(
                "spindle L10 life over the duty cycle",
                hours,
                req.screw_life_min_h,
                "h",
                ">=",
                note="ISO 3408-5, cubic mean load weighted by revolutions, with the nut preload",
            )
        )
    return out


def _duty_speed_specs(p, req: Requirements, speed_rad_s) -> list[CheckSpec]:
    """The spindle's permissible and critical speed at every duty sample (Table 1's speed is
    checked apart, in :func:`_motion_specs`)."""
    crit = spindle.critical_speed_rad_s(
        p["screw_core_diameter_m"], p["screw_length_m"], p["screw_mounting"]
    )
    return [
        CheckSpec(
            "duty cycle: spindle speed against its permissible speed",
            speed_rad_s,
            req.spindle_speed_fraction * p["screw_max_speed_rad_s"],
            "rad/s",
            "<=",
            note=f"{req.spindle_speed_fraction:.0%} of the catalogue maximum, every duty sample",
            reduce="max",
        ),
        CheckSpec(
            "duty cycle: spindle critical speed margin",
            speed_rad_s,
            req.critical_speed_fraction * crit,
            "rad/s",
            "<=",
            note=f"{req.critical_speed_fraction:.0%} of the critical speed, every duty sample",
            reduce="max",
        ),
    ]


def _spindle_specs(p, req: Requirements, axial_N, speed_rad_s, buckling_load_N) -> list[CheckSpec]:
    """Buckling (HIWIN §3.7.4) and DN value (§3.7.6) of the spindle for axial forces and speeds."""
    return [
        CheckSpec(
            "spindle buckling: axial force against the buckling load",
            axial_N,
            req.buckling_fraction * buckling_load_N,
            "N",
            "<=",
            reduce="max",
            note=f"{req.buckling_fraction:.0%} of the Euler load (HIWIN §3.7.4)",
        ),
        CheckSpec(
            "spindle DN value (nominal diameter x speed)",
            spindle.dn_value(p["screw_nominal_diameter_m"], speed_rad_s),
            req.screw_dn_max_mm_rpm,
            "mm rpm",
            "<=",
            reduce="max",
        ),
    ]
