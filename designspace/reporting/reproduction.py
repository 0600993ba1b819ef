"""Reproduce the reference paper's numbers with the project's models (``designspace reproduce``).

Each row computes the model value from the bundled design files and catalogues through the same
functions the evaluator uses. Rows marked "(paper inputs)" feed one equation with the paper's own
intermediate figures, so an equation can be checked apart from the upstream differences.
A row is ``reproduced`` within 3 %; otherwise ``differs`` and its note says why.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..catalogs import Catalogs, load_catalogs
from ..constants import GRAVITY_M_S2 as G
from ..constants import RPM_PER_RAD_S as RPM
from ..design.evaluate import envelope, evaluate, resolve
from ..design.paper import DESIGN1, DESIGN2
from ..design.schema import Requirements, load_design
from ..models import drive, spring, stiffness
from ..models.mechanisms import KEMPE, SCOTT_RUSSELL

TOLERANCE = 0.03
ROOT = Path(__file__).resolve().parents[2]


@dataclass(frozen=True)
class Row:
    quantity: str
    paper: float
    model: float
    unit: str
    section: str
    note: str = ""  # what the model assumes (always shown)
    reason: str = ""  # why it differs (shown when it does)

    @property
    def rel_error(self) -> float:
        return (self.model - self.paper) / self.paper

    @property
    def status(self) -> str:
        return "reproduced" if abs(self.rel_error) <= TOLERANCE else "differs"

    def as_dict(self) -> dict:
        note = self.note
        if self.status == "differs":
            note = (self.reason or "no explanation recorded") + (
                f" ({self.note})" if self.note else ""
            )
        return {
            "quantity": self.quantity,
            "paper": self.paper,
            "model": float(self.model),
            "unit": self.unit,
            "rel_error": float(self.rel_error),
            "status": self.status,
            "note": note,
            "section": self.section,
        }


def _implied_inertia(f_Hz, k_spin_N_m, lead_m, carrier_mass_kg, ratio, seat_mass_kg, k1_N_m):
    """J_tot that makes Eq. 12's high mode equal ``f_Hz`` (bisection on the model itself)."""
    lo, hi = 1e-7, 1e-2
    for _ in range(200):
        mid = math.sqrt(lo * hi)
        m2 = drive.reflected_mass_at_seat_kg(ratio, carrier_mass_kg, mid, lead_m)
        f = stiffness.two_mass_frequencies_Hz(k1_N_m, seat_mass_kg, k_spin_N_m * ratio**2, m2)[1]
        lo, hi = (mid, hi) if f > f_Hz else (lo, mid)
    return math.sqrt(lo * hi)


def reproduction_rows(catalogs: Catalogs | None = None) -> list[Row]:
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
    screw = catalogs["ball_screws"][d1.parts.ball_screw]
    sp = d1.spring
    top = math.radians(f1["lever_angle_max_deg"])
    nut_acc_simple = req.seat_accel_m_s2 * math.tan(top) / G
    single_path = stiffness.series_stiffness_N_m(
        screw["bearing_stiffness_N_m"],
        screw["nut_stiffness_N_m"],
        float(np.min(e1.envelope["screw_stiffness_N_m"])),
        *d1.stiffness.extra_series_N_m,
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
    rows = [
        Row("D1 lever angle at y = 80 mm", 18.0, f1["lever_angle_min_deg"], "deg", "§3.1.2 Eq. 3"),
        Row("D1 lever angle at y = 160 mm", 38.0, f1["lever_angle_max_deg"], "deg", "§3.1.2 Eq. 3"),
        Row("D1 nut travel", 42.0, f1["nut_travel_m"] * 1e3, "mm", "§3.1.2 Eq. 4"),
        Row(
            "D1 required actuator force (18 deg)",
            3.1,
            f1["actuator_force_required_N"] / 1e3,
            "kN",
            "§3.1.2 Eq. 5",
            note="F_act = F_seat / tan(phi): the printed 'F_seat tan(phi)' lost its fraction bar",
        ),
        Row(
            "D1 required actuator speed (38 deg)",
            0.39,
            f1["actuator_speed_required_m_s"],
            "m/s",
            "§3.1.2 Eq. 6",
        ),
        Row(
            "D1 required motor speed (P_h = 10 mm)",
            2342.0,
            f1["motor_speed_required_rpm"],
            "rpm",
            "§3.1.2 Eq. 7",
        ),
        Row(
            "D1 required motor torque (eta = 0.8)",
            6.15,
            f1["motor_torque_required_Nm"],
            "N m",
            "§3.1.4 Eq. 8",
        ),
        Row(
            "D1 required motor torque, figure printed in §3.1.2",
            6.5,
            f1["motor_torque_required_Nm"],
            "N m",
            "§3.1.2",
            reason="the paper contradicts itself: §3.1.2 prints 6.5 Nm, §3.1.4 prints 6.15 Nm; Eq. "
            "8 gives 6.15",
        ),
        Row(
            "D1 motor speed with a 5 mm lead",
            4684.0,
            drive.motor_speed_rad_s(f1["actuator_speed_required_m_s"], 0.005) * RPM,
            "rpm",
            "§3.1.3 Eq. 7",
        ),
        Row(
            "D1 max seat force at the lowest position (max torque)",
            1142.0,
            f1["seat_force_max_lowest_N"],
            "N",
            "§3.1.4 Eq. 9",
            note=jnote,
        ),
        Row(
            "D1 share of the stroke where 1 g is reached at max torque",
            75.0,
            coverage * 100,
            "%",
            "§3.1.4 Fig. 8b",
            note=jnote,
            reason="the reflected drive inertia lowers the acceleration envelope; " + jreason,
        ),
        Row(
            "D1 seat acceleration at max torque, lowest position",
            0.8,
            float(fine["accel_max_m_s2"][0]) / G,
            "g",
            "§3.1.4",
            note=jnote,
            reason="the paper rounds to 0.8 g; even without drive inertia Eq. 9 gives 0.78 g at 18 "
            "deg",
        ),
        Row(
            "D1 nut acceleration at the top for a 1 g seat",
            1.27,
            nut_acc_simple,
            "g",
            "§3.1.2",
            reason=f"a_act = a_seat tan(phi) = {nut_acc_simple:.2f} g at 38 deg (exact kinematics "
            "at 0.5 m/s: "
            f"{float(np.max(e1.envelope['nut_accel_required_m_s2'])) / G:.2f} g); the paper's 1.27 "
            "= 1/tan(38 deg) divides instead",
        ),
        Row(
            "D1 minimum threaded length (travel + nut)",
            87.0,
            f1["min_threaded_length_m"] * 1e3,
            "mm",
            "§3.1.3",
        ),
        Row(
            "Threaded length that Design 2 needs (travel + nut + taper)",
            130.0,
            (f2["nut_travel_m"] + screw["nut_length_m"] + 2 * d2.stiffness.thread_runout_m) * 1e3,
            "mm",
            "§3.1.3",
        ),
        Row(
            "Spring rate k_sp, one spring",
            2.31,
            f1["spring_rate_N_m"] / 1e3,
            "N/mm",
            "§3.2 Eq. 10",
            note=spring_note,
            reason=k_reason,
        ),
        Row(
            "Spring set total 4 k_sp",
            9.23,
            f1["spring_total_N_m"] / 1e3,
            "N/mm",
            "§3.2 Eq. 10",
            note=spring_note,
            reason=k_reason,
        ),
        Row(
            "Spring max force F_st + 0.5 dy k_sp",
            592.0,
            f1["spring_max_force_N"],
            "N",
            "§3.2",
            note=spring_note,
        ),
        Row(
            "Spring max stress, Eq. 11 with the EN 13906-3 factor q",
            777.0,
            f1["spring_stress_Pa"] / 1e6,
            "MPa",
            "§3.2 Eq. 11",
            note=f"q = {q_spring:.3f} at D/d = 6",
        ),
        Row(
            "Spring max stress, Eq. 11 as printed (no correction)",
            777.0,
            f1["spring_stress_uncorrected_Pa"] / 1e6,
            "MPa",
            "§3.2 Eq. 11",
            reason="Eq. 11 alone gives 681 MPa; the paper's 777 MPa matches the bending stress "
            "times the curvature factor q",
        ),
        Row("Spring wire length N pi D", 3391.0, f1["wire_length_m"] * 1e3, "mm", "§3.2"),
        Row("Spring coil length N (d + 2 mm)", 216.0, f1["coil_length_m"] * 1e3, "mm", "§3.2"),
        Row(
            "D1 sprung-mass mode, lowest",
            1.2,
            f1["frequency_low_min_Hz"],
            "Hz",
            "§3.3.1 Eq. 12",
            note=jnote,
            reason="the larger reflected mass at 38 deg lowers the mode; the paper prints one "
            "decimal",
        ),
        Row(
            "D1 sprung-mass mode, highest",
            1.3,
            f1["frequency_low_max_Hz"],
            "Hz",
            "§3.3.1 Eq. 12",
            note=jnote,
            reason="our spring set is 9.69 N/mm (E = 210 GPa); the paper prints one decimal",
        ),
        Row(
            "D1 drivetrain mode, lowest",
            89.0,
            f1["frequency_high_min_Hz"],
            "Hz",
            "§3.3.1 Eq. 12",
            note=jnote,
            reason=jreason,
        ),
        Row(
            "D1 drivetrain mode, highest",
            98.0,
            f1["frequency_high_max_Hz"],
            "Hz",
            "§3.3.1 Eq. 12",
            note=jnote,
            reason=jreason + "; the paper's stiffness range also spans 7.9-8.9 kN/mm",
        ),
        Row(
            "D1 total spindle stiffness, lowest",
            7.9,
            f1["drivetrain_stiffness_min_N_m"] / 1e6,
            "kN/mm",
            "§3.3.1",
            note=two_paths,
        ),
        Row(
            "D1 total spindle stiffness, highest",
            8.9,
            f1["drivetrain_stiffness_max_N_m"] / 1e6,
            "kN/mm",
            "§3.3.1",
            note=two_paths,
            reason="the listed series elements give 7.76-7.85 kN/mm: the screw term moves 1/k by "
            "only 0.0013 mm/kN over the stroke, "
            "the paper's 7.9-8.9 range needs 0.014; §6.5.2 quotes the same range as 7.9-9.8",
        ),
        Row(
            "D1 total spindle stiffness, plain series with one load path",
            7.9,
            single_path / 1e6,
            "kN/mm",
            "§3.3.1",
            reason="bearing, nut, screw, one joint (30) and one lever (5 kN/mm) in series give 4.1 "
            "kN/mm; "
            "the paper's figure needs the joint and lever terms counted twice in parallel",
        ),
        Row(
            "D1 friction torque estimate, Eq. 13 as printed",
            1.13,
            f1["friction_torque_estimate_Nm"],
            "N m",
            "§3.3.2 Eq. 13",
            reason="7.1 (1 - 0.95 * 0.94 * 0.94^3) = 1.83 Nm; the paper's 1.13 Nm follows with one "
            "bearing factor instead of three",
        ),
        Row(
            "D1 friction torque estimate, one bearing factor",
            1.13,
            fric_one,
            "N m",
            "§3.3.2 Eq. 13",
            note="reading of the paper's arithmetic, not of Eq. 13 as printed",
        ),
        Row(
            "D1 max actuator force at max torque",
            3695.0,
            f1["actuator_force_max_N"],
            "N",
            "§3.4.2",
            reason="7.1 Nm * 2 pi / 10 mm * 0.8 = 3569 N; the text does not say how 3695 N was "
            "found (it needs eta = 0.828, or 1200 N / tan 18 deg)",
        ),
        Row(
            "D1 long-lever load F1 (paper inputs)",
            540.0,
            lf_paper[0],
            "N",
            "§3.4.2 Eq. 14",
            note="F_seat,max = 1142 N, phi_min = 18 deg",
        ),
        Row(
            "D1 long-lever load F2 (paper inputs)",
            175.0,
            lf_paper[1],
            "N",
            "§3.4.2 Eq. 15",
            note="F_seat,max = 1142 N, phi_min = 18 deg",
        ),
        Row(
            "D1 short-lever force (paper inputs)",
            967.0,
            lf_paper[2],
            "N",
            "§3.4.2 Eq. 16",
            note="F_act,max = 3695 N",
        ),
        Row(
            "D1 long-lever load F1",
            540.0,
            f1["lever_load_F1_N"],
            "N",
            "§3.4.2 Eq. 14",
            note="model F_seat,max",
        ),
        Row(
            "D1 long-lever load F2",
            175.0,
            f1["lever_load_F2_N"],
            "N",
            "§3.4.2 Eq. 15",
            note="model F_seat,max",
        ),
        Row(
            "D1 short-lever force",
            967.0,
            f1["short_lever_force_N"],
            "N",
            "§3.4.2 Eq. 16",
            reason="follows the 3569 N vs 3695 N actuator-force difference",
        ),
        Row(
            "D1 backlash estimate",
            0.108,
            f1["backlash_m"] * 1e3,
            "mm",
            "§3.3.2",
            reason="the paper takes 18 um for all six joints; the 2200's CN upper limit is 17 um "
            "(DIN 620-4, bore <= 10 mm)",
        ),
        Row(
            "Current loop equivalent bandwidth 1/(2 pi (T_d + T_t))",
            80.0,
            drive.equivalent_bandwidth_Hz(1e-3, 0.5e-3),
            "Hz",
            "§6.2.1",
            reason="the paper's own formula with 1 ms + 0.5 ms gives 106 Hz, not 80 Hz",
        ),
        Row("Locked test: actuator travel for 64 deg", 1.8, dx * 1e3, "mm", "§6.5.2"),
        Row(
            "Locked test: net deformation",
            1.4,
            dx_net * 1e3,
            "mm",
            "§6.5.2",
            note="lock deflection 0.23 mm / tan 30 deg subtracted",
        ),
        Row(
            "Locked test: actuator force, peak to peak",
            7696.0,
            f_lock,
            "N",
            "§6.5.2",
            note="2 x 4.8 Nm x K_m 1.27 x 2 pi / 10 mm",
        ),
        Row("Locked test: mechanism stiffness", 5.6, k_lock / 1e6, "kN/mm", "§6.5.2"),
        Row(
            "D1 drivetrain mode with the identified stiffness, lowest",
            73.0,
            float(np.min(f_ident)),
            "Hz",
            "§6.5.2 Eq. 12",
            note=jnote,
            reason=jreason,
        ),
        Row(
            "D1 drivetrain mode with the identified stiffness, highest",
            80.0,
            float(np.max(f_ident)),
            "Hz",
            "§6.5.2 Eq. 12",
            note=jnote,
            reason=jreason,
        ),
        Row(
            "D2 lever angle at the lowest seat position",
            26.0,
            f2["lever_angle_min_deg"],
            "deg",
            "§4.1",
            note="central angle 45.8 deg taken from the text as the design input",
            reason="a ±40 mm stroke about the paper's central angle 45.8 deg puts the lowest angle "
            "at 27.0 deg; 26 deg needs an 82.4 mm stroke",
        ),
        Row(
            "D2 lever angle at the highest seat position",
            78.6,
            f2["lever_angle_max_deg"],
            "deg",
            "§4.1",
            note="central angle 45.8 deg taken from the text as the design input",
        ),
        Row(
            "D2 lever force (paper inputs)",
            4214.0,
            KEMPE.lever_loads_N(None, 3695.0, math.radians(26.0))["lever_force_N"],
            "N",
            "§4.4 Eq. 17",
            note="F_act,max = 3695 N, phi_min = 26 deg",
        ),
        Row(
            "D2 lever force",
            4214.0,
            f2["lever_force_N"],
            "N",
            "§4.4 Eq. 17",
            reason="follows the model's F_act,max (3569 vs 3695 N) and phi_min (27.0 vs 26 deg)",
        ),
        Row(
            "D1/D2 ratio of required axial force",
            3.0,
            f1["actuator_force_required_N"] / f2["actuator_force_required_N"],
            "1",
            "§4.3",
            reason="the text says 'approximately by a factor of 3'; the exact ratio is 1 / tan(18 "
            "deg) = 3.09",
        ),
        Row(
            "D2 total spindle stiffness, lowest",
            76.0,
            f2["drivetrain_stiffness_min_N_m"] / 1e6,
            "kN/mm",
            "§4.3",
            note="bearing, nut and screw in series, as §4.3 sums them",
        ),
        Row(
            "D2 total spindle stiffness, highest",
            94.0,
            f2["drivetrain_stiffness_max_N_m"] / 1e6,
            "kN/mm",
            "§4.3",
            note="bearing, nut and screw in series, as §4.3 sums them",
        ),
        Row("D2 sprung-mass mode", 1.1, f2["frequency_low_min_Hz"], "Hz", "§4.3 Eq. 12"),
        Row(
            "D2 drivetrain mode, lowest",
            309.0,
            f2["frequency_high_min_Hz"],
            "Hz",
            "§4.3 Eq. 12",
            note=jnote,
            reason=jreason,
        ),
        Row(
            "D2 drivetrain mode, highest",
            348.0,
            f2["frequency_high_max_Hz"],
            "Hz",
            "§4.3 Eq. 12",
            note=jnote,
            reason=jreason,
        ),
    ]
    return rows


def to_markdown(rows: list[Row]) -> str:
    n_rep = sum(r.status == "reproduced" for r in rows)
    out = [
        "# Reproduction of the reference paper's numbers",
        "",
        "Generated by `designspace reproduce --write-doc docs/reproduction.md`; do not edit by "
        "hand.",
        "",
        f"{len(rows)} rows: {n_rep} reproduced within {TOLERANCE:.0%}, {len(rows) - n_rep} differ. "
        f"Model values come from `designs/{DESIGN1.name}`, `designs/{DESIGN2.name}` and the "
        "bundled catalogues, "
        "through the same functions `designspace evaluate` uses. Rows marked *(paper inputs)* feed "
        "one equation with the paper's "
        "own intermediate figures, to check that equation apart from upstream differences.",
        "",
        "| quantity | section | paper | model | unit | error | status |",
        "|---|---|---:|---:|---|---:|---|",
    ]
    for r in rows:
        out.append(
            f"| {r.quantity} | {r.section} | {r.paper:g} | {r.model:.4g} | {r.unit} | "
            f"{r.rel_error:+.1%} | {r.status} |"
        )
    out += ["", "## Why rows differ", ""]
    for r in rows:
        if r.status == "differs":
            out.append(
                f"- **{r.quantity}** ({r.paper:g} vs {r.model:.4g} {r.unit}): "
                f"{r.as_dict()['note']}."
            )
    out += ["", "## Assumptions behind reproduced rows", ""]
    for r in rows:
        if r.status == "reproduced" and r.note:
            out.append(f"- {r.quantity}: {r.note}.")
    out += [
        "",
        "## The one unknown that moves most rows",
        "",
        "The paper's Table 2 (motor, coupling and spindle data) did not survive the text "
        "extraction, and no public data sheet "
        "for the 1FT2104-5AF10 was found. The catalogue therefore estimates its rotor inertia from "
        "the Rexroth MSM041B, "
        "which has the same 2.4 Nm / 7.1 Nm ratings (0.975 kg cm^2 with brake). With the coupling "
        "and spindle the drive "
        "inertia is 1.24 kg cm^2; the paper's drivetrain frequencies imply about 0.4 kg cm^2. The "
        "model is not tuned to that "
        "figure: when the real data sheet is found, correcting one catalogue row updates every "
        "dependent row.",
        "",
    ]
    return "\n".join(out)
