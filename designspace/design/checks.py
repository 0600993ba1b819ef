"""Every requirement check of a design, as one function that serves the evaluator and the search.

:func:`check_specs` takes the design's SI parameters and their envelope
(:func:`~designspace.design.evaluate.envelope`) and returns one :class:`CheckSpec` per check.
Values may be floats, numpy arrays (a batch of designs along the first axis, the stroke or the
duty cycle along the last) or CasADi expressions (the geometry NLP). Checks "over the stroke"
keep the stroke dimension and name their reduction, so the evaluator reports the worst point and
the optimiser constrains every point. :func:`normalized` turns a check into constraints that are
feasible when ``<= 0``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from ..models import _math as m
from ..models import drive, spindle, spring
from ..models.mechanisms import get_mechanism
from .drive_checks import duty_points, sizing_specs
from .duty import DutyCycle
from .levers import lever_specs
from .schema import Requirements
from .spec import CheckSpec, nut_travel, want_of_data

__all__ = ["CheckSpec", "check_specs", "duty_points", "normalized", "reduce_value"]

RPM_PER_RAD_S = 60 / (2 * math.pi)


def check_specs(
    p: Mapping[str, Any], env: Mapping[str, Any], req: Requirements, duty: DutyCycle | None = None
) -> list[CheckSpec]:
    """Every check of a design: Table 1, the paper's extra checks, and the drive sizing.

    Parameters
    ----------
    p : mapping
        The design's SI parameters (:class:`~designspace.design.evaluate.DesignParameters` as a
        dict); numbers, numpy arrays of shape (N, 1), or CasADi symbols.
    env : mapping
        :func:`~designspace.design.evaluate.envelope` of the same parameters.
    req : Requirements
        The requirements.
    duty : DutyCycle, optional
        Samples to size the drive against; the torque-speed, RMS, buckling, DN and life checks
        are added when given.

    Returns
    -------
    list of CheckSpec
        In a fixed order; values in SI (forces [N], torques [N m], speeds [rad/s], ...).
    """
    sym = m.is_symbolic(*(v for v in p.values() if not isinstance(v, (str, bool, tuple))))
    specs = _motion_specs(p, env, req, sym)
    specs += _spindle_and_coupling_specs(p, env, req, sym)
    specs += _spring_and_package_specs(p, env, req)
    specs += sizing_specs(p, env, req, duty, sym)
    specs += lever_specs(p, env, req, sym, duty)
    return specs


def _spring_packaging_specs(p, req: Requirements, stroke) -> list[CheckSpec]:
    """The arm reaches past the coil, the coil fits under the installation height, the arm's
    swing over the stroke stays within its limit."""
    D, d, L = p["spring_coil_diameter_m"], p["spring_wire_diameter_m"], p["spring_arm_length_m"]
    return [
        CheckSpec(
            "spring arm clears the coil",
            spring.arm_clearance_m(L, D, d),
            req.spring_arm_clearance_m,
            "m",
            ">=",
            note="the arm's load point beyond the coil's outer radius",
            g=(req.spring_arm_clearance_m - spring.arm_clearance_m(L, D, d)) / L,
        ),
        CheckSpec(
            "spring coil within the installation height",
            spring.coil_outer_diameter_m(D, d),
            req.installation_height_m - req.joint_allowance_m,
            "m",
            "<=",
            note="coil outer diameter against the height between base and seat joints",
        ),
        CheckSpec(
            "spring arm swing over the stroke",
            spring.arm_swing_rad(stroke, L),
            req.spring_arm_swing_max_rad,
            "rad",
            "<=",
        ),
    ]


def _motion_specs(p, env, req: Requirements, sym: bool) -> list[CheckSpec]:
    """Table 1's stroke, force, acceleration, torque and speed, and the spindle's speeds."""
    y_lo, y_hi = p["seat_height_low_m"], p["seat_height_high_m"]
    stroke = y_hi - y_lo
    crit = spindle.critical_speed_rad_s(
        p["screw_core_diameter_m"], p["screw_length_m"], p["screw_mounting"]
    )
    a_max = env["accel_max_m_s2"]
    note_acc = ""
    note_crit = f"critical speed ({p['screw_mounting']})"
    if not sym and np.ndim(a_max) == 1:
        covered = float(np.mean(a_max >= req.seat_accel_m_s2))
        note_acc = f"required acceleration reached over {covered:.0%} of the stroke"
        note_crit = f"critical speed {float(crit):.0f} rad/s ({p['screw_mounting']})"
    return [
        CheckSpec("suspension stroke", stroke, req.stroke_m, "m", ">="),
        CheckSpec(
            "seat force at max torque, lowest over stroke (Eq. 9)",
            env["force_max_N"],
            req.seat_force_N,
            "N",
            ">=",
            reduce="min",
        ),
        CheckSpec(
            "seat acceleration at max torque, lowest over stroke (Eq. 9)",
            a_max,
            req.seat_accel_m_s2,
            "m/s^2",
            ">=",
            note=note_acc,
            reduce="min",
        ),
        CheckSpec(
            "required motor torque (Eq. 8, no inertia)",
            env["motor_torque_required_Nm"],
            p["max_torque_Nm"],
            "N m",
            "<=",
            reduce="max",
        ),
        CheckSpec(
            "required motor speed (Eq. 7)",
            env["motor_speed_required_rad_s"],
            p["rated_speed_rad_s"],
            "rad/s",
            "<=",
            reduce="max",
        ),
        CheckSpec(
            "spindle speed against its permissible speed",
            env["motor_speed_required_rad_s"],
            req.spindle_speed_fraction * p["screw_max_speed_rad_s"],
            "rad/s",
            "<=",
            note=f"{req.spindle_speed_fraction:.0%} of the catalogue maximum",
            reduce="max",
        ),
        CheckSpec(
            "spindle critical speed margin",
            env["motor_speed_required_rad_s"],
            req.critical_speed_fraction * crit,
            "rad/s",
            "<=",
            note=note_crit,
            reduce="max",
        ),
    ]


def _spindle_and_coupling_specs(p, env, req: Requirements, sym: bool) -> list[CheckSpec]:
    """The spindle's load factor and threaded length, the nut's acceleration, the coupling."""
    threaded_needed = nut_travel(env, sym) + p["screw_nut_length_m"] + 2 * p["thread_runout_m"]
    return [
        CheckSpec(
            "spindle load factor C_dyn / F_act,req",
            p["screw_dynamic_load_N"] / env["actuator_force_required_N"],
            req.spindle_load_factor_min,
            "1",
            ">=",
            reduce="min",
        ),
        CheckSpec(
            "spindle threaded length",
            threaded_needed,
            p["screw_threaded_length_m"],
            "m",
            "<=",
            note="nut travel + nut length + thread run-out",
        ),
        CheckSpec(
            "nut acceleration at required seat motion",
            env["nut_accel_required_m_s2"],
            req.nut_accel_max_m_s2,
            "m/s^2",
            "<=",
            severity="advisory",
            note="preferably below 1 g (§3.1.2, Zou et al.)",
            reduce="max",
        ),
        CheckSpec(
            "coupling rated torque against motor max torque",
            p["coupling_rated_torque_Nm"],
            p["max_torque_Nm"],
            "N m",
            ">=",
        ),
    ]


def _spring_and_package_specs(p, env, req: Requirements) -> list[CheckSpec]:
    """The springs, the drivetrain mode, the backlash, the installation space, the motor's flange
    and, when the requirements give an RMS seat force, the thermal torque."""
    mech = get_mechanism(p["mechanism"])
    y_lo, y_hi, L = p["seat_height_low_m"], p["seat_height_high_m"], p["lever_length_m"]
    stroke = y_hi - y_lo
    k_total = p["spring_rate_N_m"] * p["spring_count"]
    static_per_spring = req.spring_static_load_N / p["spring_count"]
    f_spring_max = spring.spring_max_force_N(static_per_spring, stroke, p["spring_rate_N_m"])
    sigma = spring.torsion_spring_stress_Pa(
        f_spring_max,
        p["spring_arm_length_m"],
        p["spring_wire_diameter_m"],
        p["spring_coil_diameter_m"],
    )
    footprint = mech.footprint(y_lo, L)
    lo_k = req.spring_stiffness_N_m * (1 - req.spring_stiffness_tolerance)
    hi_k = req.spring_stiffness_N_m * (1 + req.spring_stiffness_tolerance)
    specs = [
        CheckSpec("spring total stiffness", k_total, (lo_k, hi_k), "N/m", "within"),
        CheckSpec(
            "spring stress at largest deflection (Eq. 11 with q)",
            sigma,
            req.spring_stress_fraction * p["spring_yield_Pa"],
            "Pa",
            "<=",
        ),
        CheckSpec(
            "drivetrain mode, lowest over stroke (Eq. 12)",
            env["frequency_high_Hz"],
            req.bandwidth_Hz,
            "Hz",
            ">=",
            reduce="min",
        ),
        CheckSpec(
            "backlash estimate (joint clearances)", p["backlash_m"], req.backlash_max_m, "m", "<="
        ),
        CheckSpec(
            "installation height",
            y_hi + req.joint_allowance_m,
            req.installation_height_m,
            "m",
            "<=",
        ),
        CheckSpec(
            "installation length (both mechanisms)", footprint, req.installation_length_m, "m", "<="
        ),
        *_spring_packaging_specs(p, req, stroke),
    ]
    gaps = dict(p.get("data_gaps", ()))
    name = "motor flange within installation height"
    specs.append(
        want_of_data(name, "m", gaps[name])
        if name in gaps
        else CheckSpec(name, p["motor_flange_m"], req.installation_height_m, "m", "<=")
    )
    name = "motor inertia with its holding brake (catalogue data)"
    if name in gaps:
        specs.append(want_of_data(name, "kg m^2", gaps[name]))
    if req.seat_force_rms_N is not None:
        rms_torque = drive.motor_torque_Nm(
            req.seat_force_rms_N / env["transmission_ratio"], p["lead_m"], p["efficiency"]
        )
        specs.append(
            CheckSpec(
                "RMS motor torque (thermal)",
                rms_torque,
                p["rated_torque_Nm"],
                "N m",
                "<=",
                note="RMS seat force at the lowest transmission ratio",
                reduce="max",
            )
        )
    return specs


def reduce_value(spec: CheckSpec):
    """The reported value: the worst point over the stroke or duty cycle, or the scalar itself."""
    if spec.reduce == "min":
        return np.min(spec.value, axis=-1)
    if spec.reduce == "max":
        return np.max(spec.value, axis=-1)
    return spec.value


def normalized(spec: CheckSpec):
    """Constraint values, feasible when ``<= 0``: ``value/limit - 1`` or ``1 - value/limit``.

    Over-the-stroke checks keep their points (one constraint each); ``within`` gives two.
    """
    if spec.g is not None:
        return [spec.g]
    v, lim = spec.value, spec.limit
    if spec.comparison == "<=":
        return [v / lim - 1]
    if spec.comparison == ">=":
        return [1 - v / lim]
    lo, hi = lim
    return [1 - v / lo, v / hi - 1]
