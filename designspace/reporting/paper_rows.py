"""The reproduction's shared inputs (the evaluated paper designs and the figures several rows use)
and its rows for Design 1's geometry, drive, springs and stiffness (§3.1, §3.2, §4.3). Each row
computes the model's value from the bundled design files and catalogues through the functions the
evaluator uses."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np

from ..catalogs import Catalogs, load_catalogs
from ..constants import GRAVITY_M_S2 as G
from ..constants import RPM_PER_RAD_S as RPM
from ..design.evaluate import envelope, evaluate, resolve
from ..design.paper import DESIGN1, DESIGN2
from ..design.schema import Requirements, load_design
from ..models import drive, spring, stiffness
from ..models.mechanisms import SCOTT_RUSSELL
from .rows import Row

PAPER_D1_SERIES_N_M = (30.0e6, 5.0e6)  # §3.3.1: a joint bearing 30 kN/mm, the main lever 5 kN/mm


def _kn_mm_range(stiffness_N_m) -> str:
    """A stiffness's range over the stroke in words, ``"7.4-30.0 kN/mm"``."""
    k = np.asarray(stiffness_N_m, float) / 1e6
    return f"{np.min(k):.1f}-{np.max(k):.1f} kN/mm"


def _implied_inertia(f_Hz, k_spin_N_m, lead_m, carrier_mass_kg, ratio, seat_mass_kg, k1_N_m):
    """J_tot that makes Eq. 12's high mode equal ``f_Hz`` (bisection on the model itself)."""
    lo, hi = 1e-7, 1e-2
    for _ in range(200):
        mid = math.sqrt(lo * hi)
        m2 = drive.reflected_mass_at_seat_kg(ratio, carrier_mass_kg, mid, lead_m)
        f = stiffness.two_mass_frequencies_Hz(k1_N_m, seat_mass_kg, k_spin_N_m * ratio**2, m2)[1]
        lo, hi = (mid, hi) if f > f_Hz else (lo, mid)
    return math.sqrt(lo * hi)


def inputs(catalogs: Catalogs) -> SimpleNamespace:
    """The evaluated paper designs and the figures the rows share."""
    catalogs = catalogs or load_catalogs()
    req = Requirements()
    d1, d2 = load_design(DESIGN1), load_design(DESIGN2)
    e1, e2 = evaluate(d1, req, catalogs), evaluate(d2, req, catalogs)
    f1, f2 = e1.figures, e2.figures
    p1 = resolve(d1, catalogs)
    fine = envelope(p1, req, n_points=4001)
    above = fine["accel_max_m_s2"] >= req.seat_accel_m_s2
    coverage = float(np.mean(above))
    j_tot = f1["drive_inertia_kg_m2"]
    j_text = f"J_tot = {j_tot * 1e4:.2f} kg cm^2"
    jnote = f"{j_text} from catalogue estimates (motor inertia not in the text)"
    r_low = math.tan(math.radians(f1["lever_angle_min_deg"]))
    j_implied = _implied_inertia(
        89.0, 7.9e6, p1.lead_m, p1.carrier_mass_kg, r_low, p1.seat_mass_kg, f1["spring_total_N_m"]
    )
    jreason = (
        f"the motor inertia is not in the text (Table 2 lost); with {j_text} the drivetrain mode "
        f"is lower; the paper's 89 Hz at 7.9 kN/mm implies J_tot = {j_implied * 1e4:.2f} kg cm^2"
    )
    # the paper's own drivetrain model (§3.3.1): the spindle's chain with its joint and main-lever
    # estimates, per load path, and no lever sections; the design file's levers are sized
    paper_chain = envelope(
        {
            **p1.as_dict(),
            "extra_compliance_m_N": sum(1 / k for k in PAPER_D1_SERIES_N_M) / 2,
            "levers": (),
        },
        req,
    )
    lever_reason = (
        f"the design's levers in series from their sections (beam theory, the long lever bent "
        f"about its middle joint): {_kn_mm_range(1 / e1.envelope['lever_compliance_m_N'])} at "
        f"the nut over the stroke, where the paper assumed {PAPER_D1_SERIES_N_M[1] / 1e6:.0f} "
        "kN/mm per path, and the motor inertia is not in the text"
    )
    paper_chain2 = envelope({**resolve(d2, catalogs).as_dict(), "levers": ()}, req)
    lever_reason2 = (
        f"the diamond and outer levers in series as struts from their sections: "
        f"{_kn_mm_range(1 / e2.envelope['lever_compliance_m_N'])} at the nut (softest at the "
        "lowest position, where each strut carries F_act / (2 sin phi)); §4.3 sums only bearing, "
        f"nut and screw ({_kn_mm_range(e2.envelope['drivetrain_stiffness_N_m'])}), and the motor "
        "inertia is not in the text"
    )
    screw = catalogs["ball_screws"][d1.parts.ball_screw]
    sp = d1.spring
    top = math.radians(f1["lever_angle_max_deg"])
    nut_acc_simple = req.seat_accel_m_s2 * math.tan(top) / G
    single_path = stiffness.series_stiffness_N_m(
        screw["bearing_stiffness_N_m"],
        screw["nut_stiffness_N_m"],
        float(np.min(e1.envelope["screw_stiffness_N_m"])),
        *PAPER_D1_SERIES_N_M,
    )
    eta_sp = screw["efficiency"]
    fric_one = drive.friction_torque_estimate_Nm(
        p1.max_torque_Nm, eta_sp, d1.efficiency.guide, d1.efficiency.bearing, 1
    )
    lf_paper = list(SCOTT_RUSSELL.lever_loads_N(1142.0, 3695.0, math.radians(18.0)).values())
    dx, dx_net, f_lock, k_lock = drive.locked_stiffness(
        math.radians(64.0), 4.8, 1.27, p1.lead_m, 0.23e-3, math.radians(30.0)
    )
    # drivetrain mode with the identified stiffness (§6.5.2), over the Design 1 stroke
    r = e1.envelope["transmission_ratio"]
    m2 = e1.envelope["reflected_mass_kg"]
    f_ident = stiffness.two_mass_frequencies_Hz(
        f1["spring_total_N_m"], p1.seat_mass_kg, k_lock * r**2, m2
    )[1]
    spring_note = "E = 210 GPa as §3.2 states for 51CrV4"
    q_spring = spring.stress_correction_factor(sp.coil_diameter_m, sp.wire_diameter_m)
    k_reason = (
        "with E = 210 GPa, as the text states, Eq. 10 gives 2.42 N/mm per spring; "
        "the paper's 2.31 needs E = 200 GPa"
    )
    two_paths = "two parallel load paths (front and back mechanism) for the joint and lever terms"
    return SimpleNamespace(**locals())


def design1_geometry_and_drive(v: SimpleNamespace) -> list[Row]:
    """Design 1: its geometry, travel, the required force, speed and torque (§3.1.2)."""
    return [
        Row(
            "D1 lever angle at y = 80 mm", 18.0, v.f1["lever_angle_min_deg"], "deg", "§3.1.2 Eq. 3"
        ),
        Row(
            "D1 lever angle at y = 160 mm", 38.0, v.f1["lever_angle_max_deg"], "deg", "§3.1.2 Eq. 3"
        ),
        Row("D1 nut travel", 42.0, v.f1["nut_travel_m"] * 1e3, "mm", "§3.1.2 Eq. 4"),
        Row(
            "D1 required actuator force (18 deg)",
            3.1,
            v.f1["actuator_force_required_N"] / 1e3,
            "kN",
            "§3.1.2 Eq. 5",
            note="F_act = F_seat / tan(phi): the printed 'F_seat tan(phi)' lost its fraction bar",
        ),
        Row(
            "D1 required actuator speed (38 deg)",
            0.39,
            v.f1["actuator_speed_required_m_s"],
            "m/s",
            "§3.1.2 Eq. 6",
        ),
        Row(
            "D1 required motor speed (P_h = 10 mm)",
            2342.0,
            v.f1["motor_speed_required_rpm"],
            "rpm",
            "§3.1.2 Eq. 7",
        ),
        Row(
            "D1 required motor torque (eta = 0.8)",
            6.15,
            v.f1["motor_torque_required_Nm"],
            "N m",
            "§3.1.4 Eq. 8",
        ),
        Row(
            "D1 required motor torque, figure printed in §3.1.2",
            6.5,
            v.f1["motor_torque_required_Nm"],
            "N m",
            "§3.1.2",
            reason="the paper contradicts itself: §3.1.2 prints 6.5 Nm, §3.1.4 prints 6.15 Nm; Eq. "
            "8 gives 6.15",
        ),
        Row(
            "D1 motor speed with a 5 mm lead",
            4684.0,
            drive.motor_speed_rad_s(v.f1["actuator_speed_required_m_s"], 0.005) * RPM,
            "rpm",
            "§3.1.3 Eq. 7",
        ),
    ]


def design1_force_and_travel(v: SimpleNamespace) -> list[Row]:
    """Design 1: the force and acceleration at max torque, and the spindle's threaded length and
    the spring rate (§3.1.3, §3.1.4, §3.2)."""
    return [
        Row(
            "D1 max seat force at the lowest position (max torque)",
            1142.0,
            v.f1["seat_force_max_lowest_N"],
            "N",
            "§3.1.4 Eq. 9",
            note=v.jnote,
        ),
        Row(
            "D1 share of the stroke where 1 g is reached at max torque",
            75.0,
            v.coverage * 100,
            "%",
            "§3.1.4 Fig. 8b",
            note=v.jnote,
            reason="the reflected drive inertia lowers the acceleration envelope; " + v.jreason,
        ),
        Row(
            "D1 seat acceleration at max torque, lowest position",
            0.8,
            float(v.fine["accel_max_m_s2"][0]) / G,
            "g",
            "§3.1.4",
            note=v.jnote,
            reason="the paper rounds to 0.8 g; even without drive inertia Eq. 9 gives 0.78 g at 18 "
            "deg",
        ),
        Row(
            "D1 nut acceleration at the top for a 1 g seat",
            1.27,
            v.nut_acc_simple,
            "g",
            "§3.1.2",
            reason=f"a_act = a_seat tan(phi) = {v.nut_acc_simple:.2f} g at 38 deg (exact "
            "kinematics at 0.5 m/s: "
            f"{float(np.max(v.e1.envelope['nut_accel_required_m_s2'])) / G:.2f} g); the paper's "
            "1.27 = 1/tan(38 deg) divides instead",
        ),
        Row(
            "D1 minimum threaded length (travel + nut)",
            87.0,
            v.f1["min_threaded_length_m"] * 1e3,
            "mm",
            "§3.1.3",
        ),
        Row(
            "Threaded length that Design 2 needs (travel + nut + taper)",
            130.0,
            (v.f2["nut_travel_m"] + v.screw["nut_length_m"] + 2 * v.d2.stiffness.thread_runout_m)
            * 1e3,
            "mm",
            "§3.1.3",
        ),
        Row(
            "Spring rate k_sp, one spring",
            2.31,
            v.f1["spring_rate_N_m"] / 1e3,
            "N/mm",
            "§3.2 Eq. 10",
            note=v.spring_note,
            reason=v.k_reason,
        ),
        Row(
            "Spring set total 4 k_sp",
            9.23,
            v.f1["spring_total_N_m"] / 1e3,
            "N/mm",
            "§3.2 Eq. 10",
            note=v.spring_note,
            reason=v.k_reason,
        ),
        Row(
            "Spring max force F_st + 0.5 dy k_sp",
            592.0,
            v.f1["spring_max_force_N"],
            "N",
            "§3.2",
            note=v.spring_note,
        ),
        Row(
            "Spring max stress, Eq. 11 with the EN 13906-3 factor q",
            777.0,
            v.f1["spring_stress_Pa"] / 1e6,
            "MPa",
            "§3.2 Eq. 11",
            note=f"q = {v.q_spring:.3f} at D/d = 6",
        ),
        Row(
            "Spring max stress, Eq. 11 as printed (no correction)",
            777.0,
            v.f1["spring_stress_uncorrected_Pa"] / 1e6,
            "MPa",
            "§3.2 Eq. 11",
            reason="Eq. 11 alone gives 681 MPa; the paper's 777 MPa matches the bending stress "
            "times the curvature factor q",
        ),
    ]


def springs_and_stiffness(v: SimpleNamespace) -> list[Row]:
    """The springs and the drivetrain's stiffness (§3.2, §4.3)."""
    return [
        Row("Spring wire length N pi D", 3391.0, v.f1["wire_length_m"] * 1e3, "mm", "§3.2"),
        Row("Spring coil length N (d + 2 mm)", 216.0, v.f1["coil_length_m"] * 1e3, "mm", "§3.2"),
        Row(
            "D1 sprung-mass mode, lowest",
            1.2,
            v.f1["frequency_low_min_Hz"],
            "Hz",
            "§3.3.1 Eq. 12",
            note=v.jnote,
            reason="the larger reflected mass at 38 deg lowers the mode; the paper prints one "
            "decimal",
        ),
        Row(
            "D1 sprung-mass mode, highest",
            1.3,
            v.f1["frequency_low_max_Hz"],
            "Hz",
            "§3.3.1 Eq. 12",
            note=v.jnote,
            reason="our spring set is 9.69 N/mm (E = 210 GPa); the paper prints one decimal",
        ),
        Row(
            "D1 drivetrain mode, lowest",
            89.0,
            float(np.min(v.paper_chain["frequency_high_Hz"])),
            "Hz",
            "§3.3.1 Eq. 12",
            note=v.jnote + "; the paper's stiffness model (joints 30, main lever 5 kN/mm)",
            reason=v.jreason,
        ),
        Row(
            "D1 drivetrain mode, lowest, levers from their sections",
            89.0,
            v.f1["frequency_high_min_Hz"],
            "Hz",
            "§3.3.1 Eq. 12",
            note=v.jnote,
            reason=v.lever_reason,
        ),
        Row(
            "D1 drivetrain mode, highest",
            98.0,
            float(np.max(v.paper_chain["frequency_high_Hz"])),
            "Hz",
            "§3.3.1 Eq. 12",
            note=v.jnote,
            reason=v.jreason + "; the paper's stiffness range also spans 7.9-8.9 kN/mm",
        ),
        Row(
            "D1 total spindle stiffness, lowest",
            7.9,
            float(np.min(v.paper_chain["drivetrain_stiffness_N_m"])) / 1e6,
            "kN/mm",
            "§3.3.1",
            note=v.two_paths,
        ),
        Row(
            "D1 stiffness of the whole chain, lowest, levers from their sections",
            7.9,
            float(np.min(v.e1.envelope["chain_stiffness_N_m"])) / 1e6,
            "kN/mm",
            "§3.3.1",
            note="bearing, nut, screw and joints as the paper lists them; the levers from the "
            "design's sections",
            reason=v.lever_reason,
        ),
        Row(
            "D1 total spindle stiffness, highest",
            8.9,
            float(np.max(v.paper_chain["drivetrain_stiffness_N_m"])) / 1e6,
            "kN/mm",
            "§3.3.1",
            note=v.two_paths,
            reason="the listed series elements give 7.76-7.85 kN/mm: the screw term moves 1/k by "
            "only 0.0013 mm/kN over the stroke, "
            "the paper's 7.9-8.9 range needs 0.014; §6.5.2 quotes the same range as 7.9-9.8",
        ),
        Row(
            "D1 total spindle stiffness, plain series with one load path",
            7.9,
            v.single_path / 1e6,
            "kN/mm",
            "§3.3.1",
            reason="bearing, nut, screw, one joint (30) and one lever (5 kN/mm) in series give 4.1 "
            "kN/mm; "
            "the paper's figure needs the joint and lever terms counted twice in parallel",
        ),
        Row(
            "D1 friction torque estimate, Eq. 13 as printed",
            1.13,
            v.f1["friction_torque_estimate_Nm"],
            "N m",
            "§3.3.2 Eq. 13",
            reason="7.1 (1 - 0.95 * 0.94 * 0.94^3) = 1.83 Nm; the paper's 1.13 Nm follows with one "
            "bearing factor instead of three",
        ),
        Row(
            "D1 friction torque estimate, one bearing factor",
            1.13,
            v.fric_one,
            "N m",
            "§3.3.2 Eq. 13",
            note="reading of the paper's arithmetic, not of Eq. 13 as printed",
        ),
    ]
