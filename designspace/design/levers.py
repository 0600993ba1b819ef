"""The levers and their joints as part of a design: their design loads (the mechanism's lever
members under the largest seat and actuator forces), the checks (nominal stress against yield,
compression against the Euler load, both with the requirements' safety factor; the largest joint
load against the joint bearings' static rating), and the lightest section of each lever's shape
that carries its loads (what the search uses: the sections are an exact subproblem, like the
spring set).

The design's masses include its levers as declared (the paper's masses are of the built seat); a
design the search derives from a template carries the template's masses plus the difference its
sized levers make, half to the seat and half to the carrier (a bar pinned between them moves with
both ends).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from ..models import _math as m
from ..models import drive, levers
from ..models.mechanisms import get_mechanism
from .drive_checks import duty_points
from .duty import DutyCycle
from .schema import Design, Requirements
from .spec import CheckSpec, want_of_data

SIZING_RESERVE = 1.01  # sized for 1 % more than the loads: masses shift them slightly afterwards


def _lowest(x, sym: bool):
    """The value at the lowest seat position (the first point over the stroke)."""
    if sym:
        return x[0]
    x = np.asarray(x)
    return x[..., :1] if x.ndim > 1 else x[0]


def design_members(p: Mapping[str, Any], env: Mapping[str, Any], sym: bool = False) -> list[dict]:
    """The mechanism's lever members under the design loads: the largest seat force (at the
    lowest position, Eq. 9 at max torque), the largest actuator force (max delivered torque through
    the screw) and the smallest lever angle.

    Parameters
    ----------
    p : mapping
        The design's SI parameters (numbers, batch columns or CasADi symbols).
    env : mapping
        Their envelope.
    sym : bool
        Whether ``p`` is symbolic.

    Returns
    -------
    list of dict
        :meth:`Mechanism.lever_members`.
    """
    mech = get_mechanism(p["mechanism"])
    km, fric = p.get("torque_constant", 1.0), p.get("coulomb_friction_Nm", 0.0)
    f_act = drive.actuator_force_N(km * p["max_torque_Nm"] - fric, p["lead_m"], p["efficiency"])
    f_seat = _lowest(env["force_max_N"], sym)
    phi_min = _lowest(env["lever_angle_rad"], sym)
    return mech.lever_members(p["lever_length_m"], f_seat, f_act, phi_min)


def lever_compliance_m_N(p: Mapping[str, Any], lever_angle_rad, transmission_ratio):
    """The levers' compliance at the nut [m/N] over the stroke (numbers, batch columns or
    CasADi): their members under a unit actuator force with the seat held (the seat force is the
    transmission ratio), from their declared sections (:func:`..models.levers.
    members_compliance_m_N`); 0 for a mechanism without levers to size."""
    mech = get_mechanism(p["mechanism"])
    unit = 1.0 + 0 * transmission_ratio
    members = mech.lever_members(p["lever_length_m"], transmission_ratio, unit, lever_angle_rad)
    sections = {
        lv["name"]: (lv["width_m"], lv["thickness_m"], lv["youngs_modulus_Pa"])
        for lv in p.get("levers", ())
    }
    return levers.members_compliance_m_N(members, sections)


def joint_load_N(members: list[dict]):
    """The largest joint load of the members [N] (numbers, batch columns or CasADi)."""
    load = members[0]["joint_load_N"]
    for mem in members[1:]:
        load = m.fmax(load, mem["joint_load_N"])
    return load


JOINT_LIFE_CHECK = "joint bearings: L10 life over the duty cycle"
# two levers that meet at a joint turn against each other by up to twice the lever angle's change
# (the Kempe's outer levers fold both ways at their middle joint): a conservative count of the
# angle a joint bearing turns through
JOINT_TURN_FACTOR = 2.0


def joint_duty(p: Mapping[str, Any], duty: DutyCycle) -> tuple[np.ndarray, np.ndarray]:
    """Per duty sample, the largest joint load of the levers [N] (the mechanism's members under
    that sample's seat and actuator force, at its lever angle) and the joints' turning rate
    [rad/s] (the lever angle's rate times :data:`JOINT_TURN_FACTOR`)."""
    mech = get_mechanism(p["mechanism"])
    L, y_lo, y_hi = p["lever_length_m"], p["seat_height_low_m"], p["seat_height_high_m"]
    y = np.clip(0.5 * (y_lo + y_hi) + np.asarray(duty.seat_position_m, float), y_lo, y_hi)
    h = 1e-6 * L
    dphi_dy = (mech.angle(y + h, L) - mech.angle(y - h, L)) / (2 * h)
    rate = JOINT_TURN_FACTOR * np.abs(dphi_dy * np.asarray(duty.seat_speed_m_s, float))
    axial = np.asarray(duty_points(p, duty)["axial_force_N"], float)
    members = mech.lever_members(L, np.abs(duty.seat_force_N), axial, mech.angle(y, L))
    return np.asarray(joint_load_N(members), float) if members else 0 * y, rate


def joint_life_h(p: Mapping[str, Any], duty: DutyCycle) -> float:
    """The weakest joint bearing's L10 life over the duty cycle [h]
    (:func:`..models.levers.joint_bearing_life_h`)."""
    load, rate = joint_duty(p, duty)
    return levers.joint_bearing_life_h(p["joint_dynamic_load_N"], load, rate, duty.weight_s)


def joint_dynamic_need_N(p: Mapping[str, Any], duty: DutyCycle, req: Requirements):
    """The dynamic rating [N] a joint bearing needs for the required life over the duty cycle
    (the life goes as ``C^3``); 0 without a time series. Numbers or batch columns."""
    if not duty.time_series:
        return 0.0
    unit = levers.joint_bearing_life_h(1.0, *joint_duty(p, duty), duty.weight_s)
    with np.errstate(divide="ignore"):
        need = np.where(np.isfinite(unit), (req.joint_life_min_h / unit) ** (1 / 3), 0.0)
    return float(need) if np.ndim(need) == 0 else need


def _joint_life_spec(p, req: Requirements, duty: DutyCycle | None, sym: bool) -> list[CheckSpec]:
    if sym or duty is None or not duty.time_series:
        return []  # a life needs a time series; the geometry NLP leaves the joints to the sizing
    note = (
        f"ISO 281, cubic mean joint load weighted by the angle turned (x{JOINT_TURN_FACTOR:g} "
        "the lever angle's change); the weakest joint's C under the largest joint load"
    )
    if not math.isfinite(p.get("joint_dynamic_load_N", math.nan)):
        return [want_of_data(JOINT_LIFE_CHECK, "h", "no data: no joint bearing's dynamic rating")]
    return [
        CheckSpec(
            JOINT_LIFE_CHECK, joint_life_h(p, duty), req.joint_life_min_h, "h", ">=", note=note
        )
    ]


def lever_specs(
    p, env, req: Requirements, sym: bool, duty: DutyCycle | None = None
) -> list[CheckSpec]:
    """Every lever's stress and buckling check and the joint-bearing checks (required): the
    static rating against the design load, the dynamic rating over the duty cycle (a ride time
    series)."""
    members = design_members(p, env, sym)
    if not members:
        return []
    declared = {lv["name"]: lv for lv in p.get("levers", ())}
    sf = req.lever_safety_factor
    out = []
    for mem in members:
        name, lv = mem["name"], declared.get(mem["name"])
        stress = f"lever {name}: nominal stress against yield / safety factor"
        if lv is None:
            out.append(
                want_of_data(stress, "Pa", f"no data: the design gives no section for its {name}")
            )
            continue
        if sym:  # the geometry NLP: the search sizes the sections after it (design_dict)
            continue
        w, t = lv["width_m"], lv["thickness_m"]
        out.append(
            CheckSpec(
                stress,
                levers.nominal_stress_Pa(mem["axial_N"], mem["moment_Nm"], w, t),
                lv["yield_strength_Pa"] / sf,
                "Pa",
                "<=",
                note=_section_note(lv),
            )
        )
        out.append(
            CheckSpec(
                f"lever {name}: compression against the Euler load / safety factor",
                mem["compression_N"],
                levers.euler_load_N(lv["youngs_modulus_Pa"], w, t, mem["length_m"]) / sf,
                "N",
                "<=",
                note="pinned-pinned strut, weak axis",
            )
        )
    joint = joint_load_N(members)
    out.append(
        CheckSpec(
            "joint bearings: largest joint load against the static rating / s0",
            joint,
            p.get("joint_static_load_N", math.nan) / req.joint_static_safety_min,
            "N",
            "<=",
            note=f"the weakest joint bearing's C0; s0 {req.joint_static_safety_min:g}",
        )
    )
    return out + _joint_life_spec(p, req, duty, sym)


def _section_note(lv) -> str:
    w, t = lv["width_m"], lv["thickness_m"]
    if np.ndim(w) or np.ndim(t):  # a batch of sections
        return f"{lv['material']}, beam theory, no notch"
    return f"{lv['material']} {w * 1e3:.3g} x {t * 1e3:.3g} mm, beam theory, no notch"


def lever_mass_kg(levers_: list[Mapping[str, Any]], members: list[dict]) -> Any:
    """The levers' total mass [kg] (numbers or batch columns)."""
    by_name = {mem["name"]: mem for mem in members}
    total = 0.0
    for lv in levers_:
        mem = by_name.get(lv["name"])
        if mem is not None:
            total = total + levers.lever_mass_kg(
                lv["density_kg_m3"], lv["width_m"], lv["thickness_m"], mem["length_m"], mem["count"]
            )
    return total


def sized_levers(
    p: Mapping[str, Any],
    env: Mapping[str, Any],
    req: Requirements,
    members: list[dict] | None = None,
) -> list[dict[str, Any]]:
    """Each declared lever scaled (width and thickness together, its shape kept) to the lightest
    section that carries its design loads (:func:`..models.levers.sized_scale`); numbers or batch
    columns.

    Parameters
    ----------
    p : mapping
        The design's SI parameters, with the template's levers.
    env : mapping
        Their envelope.
    req : Requirements
        Safety factor and minimum thickness.
    members : list of dict, optional
        :func:`design_members` of ``p`` and ``env``, when already made.

    Returns
    -------
    list of dict
        The levers of ``p`` with ``width_m`` and ``thickness_m`` replaced.
    """
    by_name = {mem["name"]: mem for mem in (members or design_members(p, env))}
    out = []
    for lv in p.get("levers", ()):
        mem = by_name.get(lv["name"])
        if mem is None:
            out.append(dict(lv))
            continue
        s = levers.sized_scale(
            SIZING_RESERVE * mem["axial_N"],
            SIZING_RESERVE * mem["moment_Nm"],
            SIZING_RESERVE * mem["compression_N"],
            mem["length_m"],
            lv["width_m"],
            lv["thickness_m"],
            lv["yield_strength_Pa"],
            lv["youngs_modulus_Pa"],
            req.lever_safety_factor,
            req.lever_min_thickness_m,
        )
        out.append({**lv, "width_m": s * lv["width_m"], "thickness_m": s * lv["thickness_m"]})
    return out


def lever_rows(design: Design, p, env, req: Requirements) -> list[dict[str, Any]]:
    """Per lever: section, material, loads, nominal stress and the allowed stress, Euler load,
    mass (the evaluation's report and the paper comparison)."""
    members = {mem["name"]: mem for mem in design_members(p, env)}
    rows = []
    for lv in p.get("levers", ()):
        mem = members.get(lv["name"])
        if mem is None:
            continue
        w, t = lv["width_m"], lv["thickness_m"]
        stress = levers.nominal_stress_Pa(mem["axial_N"], mem["moment_Nm"], w, t)
        rows.append(
            {
                "lever": lv["name"],
                "material": lv["material"],
                "width_m": float(w),
                "thickness_m": float(t),
                "length_m": float(mem["length_m"]),
                "count": int(mem["count"]),
                "axial_N": float(mem["axial_N"]),
                "moment_Nm": float(mem["moment_Nm"]),
                "stress_Pa": float(stress),
                "allowed_Pa": float(lv["yield_strength_Pa"] / req.lever_safety_factor),
                "euler_load_N": float(
                    levers.euler_load_N(lv["youngs_modulus_Pa"], w, t, mem["length_m"])
                ),
                "mass_kg": float(
                    levers.lever_mass_kg(lv["density_kg_m3"], w, t, mem["length_m"], mem["count"])
                ),
            }
        )
    return rows
