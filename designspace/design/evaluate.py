"""The one visible orchestration: design + catalogues -> parameters -> envelope -> checks.

``resolve()`` turns a :class:`~designspace.design.Design` into a flat, frozen set of SI numbers
(:class:`DesignParameters`), the same set an optimiser varies. ``envelope()`` evaluates every model
over the stroke; it broadcasts, so a batch of designs (arrays of shape (N, 1)) runs in one call.
``evaluate()`` adds the requirement checks.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from ..calibration import calibrated_values
from ..catalogs import Catalogs, load_catalogs
from ..errors import CatalogError, DesignError
from ..models import _math as _m
from ..models import drive, loads, spindle, spring, stiffness
from ..models.mechanisms import get_mechanism
from .checks import check_specs, reduce_value
from .data_gaps import data_gaps, missing
from .levers import lever_compliance_m_N, lever_rows
from .outcome import Check, Evaluation
from .outcome import check as _check

__all__ = ["Check", "DesignParameters", "Evaluation", "envelope", "evaluate", "resolve"]
from .duty import DutyCycle, duty_from_requirements
from .schema import Design, Requirements

N_POINTS = 41


@dataclass(frozen=True)
class DesignParameters:
    """Every number the models need, in SI. Built by :func:`resolve`; an optimiser may build it
    directly."""

    mechanism: str
    lever_length_m: float
    seat_height_low_m: float
    seat_height_high_m: float
    lead_m: float
    efficiency: float
    max_torque_Nm: float
    rated_torque_Nm: float
    rated_speed_rad_s: float
    motor_inertia_kg_m2: float
    coupling_inertia_kg_m2: float
    screw_inertia_kg_m2: float
    seat_mass_kg: float
    carrier_mass_kg: float
    spring_rate_N_m: float  # one spring, at the arm end (Eq. 10)
    spring_count: int
    bearing_stiffness_N_m: float
    nut_stiffness_N_m: float
    screw_core_diameter_m: float
    screw_youngs_modulus_Pa: float
    screw_free_length_min_m: float  # effective screw length at the nut's nearest position
    extra_compliance_m_N: float  # sum of 1/k of the extra series elements, divided by the paths
    near_bearing_at_low: bool
    torque_constant: float = 1.0  # K_m (calibration); delivered torque = K_m * reference
    coulomb_friction_Nm: float = 0.0  # identified Coulomb friction at the motor shaft (calibration)
    # for the checks (design.checks) and the search
    motor_max_speed_rad_s: float = math.inf
    motor_flange_m: float = math.nan  # nan: not in the catalogue
    motor_mass_kg: float = math.nan
    screw_nominal_diameter_m: float = math.nan
    screw_dynamic_load_N: float = math.nan
    screw_nut_length_m: float = math.nan
    screw_max_speed_rad_s: float = math.nan
    screw_threaded_length_m: float = math.nan
    screw_length_m: float = math.nan
    screw_mounting: str = "fixed_supported"
    thread_runout_m: float = 0.0
    coupling_rated_torque_Nm: float = math.nan
    spring_wire_diameter_m: float = math.nan
    spring_coil_diameter_m: float = math.nan
    spring_active_coils: float = math.nan
    spring_arm_length_m: float = math.nan
    spring_yield_Pa: float = math.nan
    spring_density_kg_m3: float = math.nan
    backlash_m: float = 0.0
    screw_preload_N: float = 0.0  # nut preload (life with preload)
    # the levers as declared, with their material (design.levers), and the joints' static rating
    levers: tuple[dict[str, Any], ...] = ()
    joint_static_load_N: float = math.nan
    joint_dynamic_load_N: float = math.nan  # the weakest joint bearing's C (life over the duty)
    # required checks whose catalogue data are missing: (check name, what is missing); such a
    # check is shown as failed for want of data, never dropped (design.checks)
    data_gaps: tuple[tuple[str, str], ...] = ()

    def as_dict(self) -> dict[str, Any]:
        # shallow: every value is a number, a string or an immutable tuple (a deep copy of the
        # levers' dicts, as dataclasses.asdict makes, cost a millisecond per call)
        return {f.name: getattr(self, f.name) for f in fields(self)}


def _part(catalogs: Catalogs, family: str, part_id: str, field_name: str):
    try:
        return catalogs[family][part_id]
    except CatalogError as exc:
        raise DesignError(f"parts.{field_name}: {exc}") from None


def resolve(design: Design, catalogs: Catalogs | None = None) -> DesignParameters:
    """Look up the catalogue parts and compute the derived constants of a design.

    Parameters
    ----------
    design : Design
        A validated design file (:func:`designspace.design.schema.load_design`).
    catalogs : Catalogs, optional
        The component catalogues; the bundled ``catalogs/`` when omitted.

    Returns
    -------
    DesignParameters
        Every number the models need, in SI (lengths [m], torques [N m], inertias [kg m^2],
        stiffnesses [N/m], speeds [rad/s]); calibrated ``K_m`` and Coulomb friction included.

    Raises
    ------
    DesignError
        A part id is not in its catalogue (the message names the ``parts`` field).
    """
    catalogs = catalogs or load_catalogs()
    p = design.parts
    motor = _part(catalogs, "servomotors", p.motor, "motor")
    screw = _part(catalogs, "ball_screws", p.ball_screw, "ball_screw")
    coup = _part(catalogs, "couplings", p.coupling, "coupling")
    mat = _part(catalogs, "materials", p.spring_material, "spring_material")
    for j, joint in enumerate(design.joints):
        _part(catalogs, "bearings", joint.bearing, f"joints[{j}].bearing")
    if p.lever_material:
        _part(catalogs, "materials", p.lever_material, "lever_material")
    if p.linear_guide:
        _part(catalogs, "linear_guides", p.linear_guide, "linear_guide")
    j_motor = motor.get("rotor_inertia_brake_kg_m2") if p.motor_brake else None
    if j_motor is None:
        j_motor = motor["rotor_inertia_kg_m2"]
    g, st, sp = design.geometry, design.stiffness, design.spring
    free_min = (
        st.support_bearing_width_m / 2
        + st.bearing_to_thread_m
        + st.thread_runout_m
        + screw["nut_length_m"] / 2
    )
    extra = sum(1 / k for k in st.extra_series_N_m) / st.parallel_paths
    cal = calibrated_values(design.calibration, design.mechanism)
    return DesignParameters(
        mechanism=design.mechanism,
        lever_length_m=g.lever_length_m,
        seat_height_low_m=g.seat_height_low_m,
        seat_height_high_m=g.seat_height_high_m,
        lead_m=screw["lead_m"],
        efficiency=design.efficiency.overall,
        max_torque_Nm=motor["max_torque_Nm"],
        rated_torque_Nm=motor["rated_torque_Nm"],
        rated_speed_rad_s=motor["rated_speed_rad_s"],
        motor_inertia_kg_m2=j_motor,
        coupling_inertia_kg_m2=coup["inertia_kg_m2"],
        screw_inertia_kg_m2=screw["inertia_per_length_kg_m2_per_m"] * g.screw_length_m,
        seat_mass_kg=design.masses.seat_mass_kg,
        carrier_mass_kg=design.masses.carrier_mass_kg,
        spring_rate_N_m=spring.torsion_spring_rate_N_m(
            sp.wire_diameter_m,
            sp.arm_length_m,
            sp.active_coils,
            sp.coil_diameter_m,
            mat["youngs_modulus_Pa"],
        ),
        spring_count=sp.count,
        bearing_stiffness_N_m=screw["bearing_stiffness_N_m"],
        nut_stiffness_N_m=screw["nut_stiffness_N_m"],
        screw_core_diameter_m=screw["core_diameter_m"],
        screw_youngs_modulus_Pa=st.screw_youngs_modulus_Pa,
        screw_free_length_min_m=free_min,
        extra_compliance_m_N=extra,
        near_bearing_at_low=(st.nut_near_bearing_at == "low"),
        torque_constant=cal["torque_constant"],
        motor_max_speed_rad_s=motor["max_speed_rad_s"],
        motor_flange_m=motor.get("flange_m", math.nan),
        motor_mass_kg=_first(
            motor, ("mass_brake_kg", "mass_kg") if p.motor_brake else ("mass_kg",)
        ),
        screw_nominal_diameter_m=screw["nominal_diameter_m"],
        screw_dynamic_load_N=screw["dynamic_load_N"],
        screw_nut_length_m=screw["nut_length_m"],
        screw_max_speed_rad_s=screw["max_speed_rad_s"],
        screw_threaded_length_m=g.screw_threaded_length_m,
        screw_length_m=g.screw_length_m,
        screw_mounting=st.screw_mounting,
        thread_runout_m=st.thread_runout_m,
        coupling_rated_torque_Nm=coup["rated_torque_Nm"],
        spring_wire_diameter_m=sp.wire_diameter_m,
        spring_coil_diameter_m=sp.coil_diameter_m,
        spring_active_coils=sp.active_coils,
        spring_arm_length_m=sp.arm_length_m,
        spring_yield_Pa=mat["yield_strength_Pa"],
        spring_density_kg_m3=mat["density_kg_m3"],
        data_gaps=data_gaps(design, catalogs),
        levers=_levers(design, catalogs),
        joint_static_load_N=min(
            (catalogs["bearings"][j.bearing]["static_load_N"] for j in design.joints),
            default=math.nan,
        ),
        joint_dynamic_load_N=min(
            (catalogs["bearings"][j.bearing]["dynamic_load_N"] for j in design.joints),
            default=math.nan,
        ),
        screw_preload_N=0.0 if missing(screw, "preload_N") else screw["preload_N"],
        backlash_m=loads.backlash_m(
            [catalogs["bearings"][j.bearing]["clearance_max_m"] * j.count for j in design.joints]
        ),
        coulomb_friction_Nm=cal["coulomb_friction_Nm"],
    )


def _levers(design: Design, catalogs: Catalogs) -> tuple[dict[str, Any], ...]:
    out = []
    for i, lv in enumerate(design.levers):
        mat = _part(catalogs, "materials", lv.material, f"levers[{i}].material")
        out.append(
            {
                **lv.model_dump(),
                "youngs_modulus_Pa": mat["youngs_modulus_Pa"],
                "yield_strength_Pa": mat["yield_strength_Pa"],
                "density_kg_m3": mat["density_kg_m3"],
            }
        )
    return tuple(out)


def _first(part, keys, default=math.nan):
    """The first of ``keys`` that the catalogue row gives (optional columns may be empty)."""
    for key in keys:
        v = part.get(key)
        if v is not None:
            return v
    return default


def envelope(
    p: Mapping[str, Any] | DesignParameters,
    req: Requirements | None = None,
    n_points: int = N_POINTS,
) -> dict[str, Any]:
    """Every model over the stroke, at ``n_points`` seat heights from the lowest to the highest.

    Scalars give arrays of ``n_points``; parameter arrays of shape (N, 1) give (N, n_points), so a
    batch of designs runs in one call; CasADi symbols give CasADi expressions (the optimiser).

    Parameters
    ----------
    p : DesignParameters or mapping
        The design's SI parameters (:func:`resolve`), or a mapping with the same keys whose numeric
        values may be arrays of shape (N, 1) or CasADi symbols.
    req : Requirements, optional
        Requirements for the required side (force [N], speed [m/s], acceleration [m/s^2]); the
        paper's Table 1 when omitted.
    n_points : int
        Points over the stroke [-].

    Returns
    -------
    dict
        Arrays over the stroke: ``seat_height_m`` [m], ``seat_position_m`` [m], ``lever_angle_rad``
        [rad], ``transmission_ratio`` [-], ``force_max_N`` and ``force_rated_N`` [N],
        ``accel_max_m_s2`` and ``accel_rated_m_s2`` [m/s^2], the required actuator force [N],
        speed [m/s], motor speed [rad/s] and torque [N m], nut acceleration [m/s^2], screw and
        drivetrain stiffness [N/m], reflected mass [kg], motor-side inertia [kg m^2] and the two
        natural frequencies ``frequency_low_Hz``, ``frequency_high_Hz`` [Hz].

    Notes
    -----
    Seat force and acceleration come from Eq. 9 with the delivered torque ``K_m M - M_fric``;
    the requirement side (actuator force, motor torque and speed, nut acceleration) from Eq. 5-8
    and the exact nut kinematics.
    """
    if isinstance(p, DesignParameters):
        p = p.as_dict()
    req = req or Requirements()
    mech = get_mechanism(p["mechanism"])
    s = np.linspace(0.0, 1.0, n_points)
    if _m.is_symbolic(*(v for v in p.values() if not isinstance(v, (str, bool)))):
        import casadi as ca

        s = ca.DM(s)
    L = p["lever_length_m"]
    y_low, y_high = p["seat_height_low_m"], p["seat_height_high_m"]
    y = y_low + (y_high - y_low) * s
    phi = mech.angle(y, L)
    x = mech.nut_position(y, L)
    r = mech.ratio(y, L)
    lead, eta = p["lead_m"], p["efficiency"]
    j_tot = drive.drive_inertia_kg_m2(
        p["motor_inertia_kg_m2"], p["coupling_inertia_kg_m2"], p["screw_inertia_kg_m2"]
    )
    km, mfric = p.get("torque_constant", 1.0), p.get("coulomb_friction_Nm", 0.0)
    args = (r, lead, eta, p["seat_mass_kg"], p["carrier_mass_kg"], j_tot)
    f_max, a_max = drive.seat_force_at_torque(km * p["max_torque_Nm"] - mfric, *args)
    f_rated, a_rated = drive.seat_force_at_torque(km * p["rated_torque_Nm"] - mfric, *args)
    f_act_req = req.seat_force_N / r
    v_act_req = req.seat_speed_m_s * r
    omega_req = drive.motor_speed_rad_s(v_act_req, lead)
    torque_req = drive.motor_torque_Nm(f_act_req, lead, eta)
    _, _, nut_acc = mech.nut_motion(y, req.seat_speed_m_s, req.seat_accel_m_s2, L)
    x_near = mech.nut_position(y_low if p["near_bearing_at_low"] else y_high, L)
    k_screw = stiffness.screw_axial_stiffness_N_m(
        p["screw_core_diameter_m"],
        p["screw_free_length_min_m"] + _m.fabs(x - x_near),
        p["screw_youngs_modulus_Pa"],
    )
    k_spin = stiffness.drivetrain_stiffness_N_m(
        p["bearing_stiffness_N_m"], p["nut_stiffness_N_m"], k_screw, p["extra_compliance_m_N"]
    )
    # the levers in series with the spindle's chain, from their sections (at the nut)
    c_levers = lever_compliance_m_N(p, phi, r)
    k_chain = 1 / (1 / k_spin + c_levers)
    m2 = drive.reflected_mass_at_seat_kg(r, p["carrier_mass_kg"], j_tot, lead)
    k1 = p["spring_rate_N_m"] * p["spring_count"]
    f1, f2 = stiffness.two_mass_frequencies_Hz(k1, p["seat_mass_kg"], k_chain * r**2, m2)
    return {
        "seat_height_m": y,
        "seat_position_m": y - 0.5 * (y_low + y_high),
        "lever_angle_rad": phi,
        "nut_position_m": x,
        "transmission_ratio": r,
        "force_max_N": f_max,
        "force_rated_N": f_rated,
        "accel_max_m_s2": a_max,
        "accel_rated_m_s2": a_rated,
        "actuator_force_required_N": f_act_req,
        "actuator_speed_required_m_s": v_act_req,
        "motor_speed_required_rad_s": omega_req,
        "motor_torque_required_Nm": torque_req,
        "nut_accel_required_m_s2": _m.fabs(nut_acc),
        "screw_stiffness_N_m": k_screw,
        "drivetrain_stiffness_N_m": k_spin,
        "lever_compliance_m_N": c_levers + 0 * y,
        "chain_stiffness_N_m": k_chain,
        "reflected_mass_kg": m2,
        "motor_side_inertia_kg_m2": drive.motor_side_inertia_kg_m2(
            r, j_tot, lead, p["carrier_mass_kg"], p["seat_mass_kg"]
        ),
        "frequency_low_Hz": f1,
        "frequency_high_Hz": f2,
        "drive_inertia_kg_m2": j_tot + 0 * y,
    }


def evaluate(
    design: Design,
    requirements: Requirements | None = None,
    catalogs: Catalogs | None = None,
    n_points: int = N_POINTS,
    duty: DutyCycle | None = None,
) -> Evaluation:
    """Evaluate a design against the requirements: envelope over the stroke plus every check.

    Parameters
    ----------
    design : Design
        A validated design file.
    requirements : Requirements, optional
        Table 1 of the paper when omitted, or e.g. ``designspace requirements --from-ride``.
    catalogs : Catalogs, optional
        The bundled catalogues when omitted.
    n_points : int
        Points over the stroke for the envelope [-].
    duty : DutyCycle, optional
        The duty cycle to size the drive against; the corner points of the requirements' peaks
        (:func:`~designspace.design.duty.duty_from_requirements`) when omitted.

    Returns
    -------
    Evaluation
        The design, requirements, resolved SI parameters, the :func:`envelope`, every
        :class:`Check` (value, limit, unit, pass/fail, required or advisory) and the summary
        figures (lever angles [deg], forces [N], stiffnesses [N/m], frequencies [Hz], ...).
    """
    catalogs = catalogs or load_catalogs()
    req = requirements or Requirements()
    p = resolve(design, catalogs)
    env = envelope(p, req, n_points)
    duty = duty if duty is not None else duty_from_requirements(req)
    screw = catalogs["ball_screws"][design.parts.ball_screw]
    g, sp = design.geometry, design.spring
    mech = get_mechanism(design.mechanism)

    stroke = g.seat_height_high_m - g.seat_height_low_m
    phi_min = float(np.min(env["lever_angle_rad"]))
    nut_travel = float(np.ptp(env["nut_position_m"]))
    f_act_req = float(np.max(env["actuator_force_required_N"]))
    torque_req = float(np.max(env["motor_torque_required_Nm"]))
    omega_req = float(np.max(env["motor_speed_required_rad_s"]))
    f_seat_max = float(env["force_max_N"][0])
    f_act_max = drive.actuator_force_N(
        p.torque_constant * p.max_torque_Nm - p.coulomb_friction_Nm, p.lead_m, p.efficiency
    )
    k_total = p.spring_rate_N_m * p.spring_count
    static_per_spring = req.spring_static_load_N / sp.count
    f_spring_max = spring.spring_max_force_N(static_per_spring, stroke, p.spring_rate_N_m)
    sigma = spring.torsion_spring_stress_Pa(
        f_spring_max, sp.arm_length_m, sp.wire_diameter_m, sp.coil_diameter_m
    )
    crit = spindle.critical_speed_rad_s(
        screw["core_diameter_m"], g.screw_length_m, design.stiffness.screw_mounting
    )
    footprint = float(mech.footprint(g.seat_height_low_m, g.lever_length_m))
    a_max = np.asarray(env["accel_max_m_s2"])
    covered = float(np.mean(a_max >= req.seat_accel_m_s2))
    pd = p.as_dict()
    checks = [
        _check(c.name, reduce_value(c), c.limit, c.unit, c.comparison, c.severity, c.note)
        for c in check_specs(pd, env, req, duty)
    ]
    backlash = p.backlash_m

    lever = mech.lever_loads_N(f_seat_max, f_act_max, phi_min)
    figures = {
        "lever_angle_min_deg": math.degrees(phi_min),
        "lever_angle_max_deg": math.degrees(float(np.max(env["lever_angle_rad"]))),
        "nut_travel_m": nut_travel,
        "actuator_force_required_N": f_act_req,
        "actuator_speed_required_m_s": float(np.max(env["actuator_speed_required_m_s"])),
        "motor_speed_required_rpm": omega_req * 60 / (2 * math.pi),
        "motor_torque_required_Nm": torque_req,
        "actuator_force_max_N": f_act_max,
        "seat_force_max_lowest_N": f_seat_max,
        "accel_coverage_fraction": covered,
        "drive_inertia_kg_m2": float(np.asarray(env["drive_inertia_kg_m2"]).ravel()[0]),
        "spring_rate_N_m": p.spring_rate_N_m,
        "spring_total_N_m": k_total,
        "spring_max_force_N": f_spring_max,
        "spring_stress_Pa": sigma,
        "spring_stress_uncorrected_Pa": spring.torsion_spring_stress_Pa(
            f_spring_max, sp.arm_length_m, sp.wire_diameter_m
        ),
        "spring_preload_angle_rad": spring.preload_angle_rad(
            static_per_spring, p.spring_rate_N_m, sp.arm_length_m
        ),
        "wire_length_m": spring.wire_length_m(sp.active_coils, sp.coil_diameter_m),
        "coil_length_m": spring.coil_length_m(sp.active_coils, sp.wire_diameter_m, sp.coil_gap_m),
        "drivetrain_stiffness_min_N_m": float(np.min(env["drivetrain_stiffness_N_m"])),
        "drivetrain_stiffness_max_N_m": float(np.max(env["drivetrain_stiffness_N_m"])),
        "screw_stiffness_min_N_m": float(np.min(env["screw_stiffness_N_m"])),
        "screw_stiffness_max_N_m": float(np.max(env["screw_stiffness_N_m"])),
        "frequency_low_min_Hz": float(np.min(env["frequency_low_Hz"])),
        "frequency_low_max_Hz": float(np.max(env["frequency_low_Hz"])),
        "frequency_high_min_Hz": float(np.min(env["frequency_high_Hz"])),
        "frequency_high_max_Hz": float(np.max(env["frequency_high_Hz"])),
        "friction_torque_estimate_Nm": drive.friction_torque_estimate_Nm(
            p.max_torque_Nm,
            screw["efficiency"],
            design.efficiency.guide,
            design.efficiency.bearing,
            design.efficiency.bearings_in_path,
        ),
        "backlash_m": backlash,
        "critical_speed_rad_s": crit,
        "footprint_m": footprint,
        "min_threaded_length_m": nut_travel + screw["nut_length_m"],
        **lever,
    }
    rows = tuple(lever_rows(design, pd, env, req))
    return Evaluation(design, req, p, env, tuple(checks), figures, rows)
