"""The reproduction's rows for the loads, the current loop and the rig (§3.3, §5, §6), and for
Design 2 (§4)."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np

from ..models import drive
from ..models.mechanisms import KEMPE
from .rows import Row


def loads_control_and_rig(v: SimpleNamespace) -> list[Row]:
    """Forces, lever loads, the current loop and the locked test (§3.3, §5, §6)."""
    return [
        Row(
            "D1 max actuator force at max torque",
            3695.0,
            v.f1["actuator_force_max_N"],
            "N",
            "§3.4.2",
            reason="7.1 Nm * 2 pi / 10 mm * 0.8 = 3569 N; the text does not say how 3695 N was "
            "found (it needs eta = 0.828, or 1200 N / tan 18 deg)",
        ),
        Row(
            "D1 long-lever load F1 (paper inputs)",
            540.0,
            v.lf_paper[0],
            "N",
            "§3.4.2 Eq. 14",
            note="F_seat,max = 1142 N, phi_min = 18 deg",
        ),
        Row(
            "D1 long-lever load F2 (paper inputs)",
            175.0,
            v.lf_paper[1],
            "N",
            "§3.4.2 Eq. 15",
            note="F_seat,max = 1142 N, phi_min = 18 deg",
        ),
        Row(
            "D1 short-lever force (paper inputs)",
            967.0,
            v.lf_paper[2],
            "N",
            "§3.4.2 Eq. 16",
            note="F_act,max = 3695 N",
        ),
        Row(
            "D1 long-lever load F1",
            540.0,
            v.f1["lever_load_F1_N"],
            "N",
            "§3.4.2 Eq. 14",
            note="model F_seat,max",
        ),
        Row(
            "D1 long-lever load F2",
            175.0,
            v.f1["lever_load_F2_N"],
            "N",
            "§3.4.2 Eq. 15",
            note="model F_seat,max",
        ),
        Row(
            "D1 short-lever force",
            967.0,
            v.f1["short_lever_force_N"],
            "N",
            "§3.4.2 Eq. 16",
            reason="follows the 3569 N vs 3695 N actuator-force difference",
        ),
        Row(
            "D1 backlash estimate",
            0.108,
            v.f1["backlash_m"] * 1e3,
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
        Row("Locked test: actuator travel for 64 deg", 1.8, v.dx * 1e3, "mm", "§6.5.2"),
        Row(
            "Locked test: net deformation",
            1.4,
            v.dx_net * 1e3,
            "mm",
            "§6.5.2",
            note="lock deflection 0.23 mm / tan 30 deg subtracted",
        ),
        Row(
            "Locked test: actuator force, peak to peak",
            7696.0,
            v.f_lock,
            "N",
            "§6.5.2",
            note="2 x 4.8 Nm x K_m 1.27 x 2 pi / 10 mm",
        ),
        Row("Locked test: mechanism stiffness", 5.6, v.k_lock / 1e6, "kN/mm", "§6.5.2"),
        Row(
            "D1 drivetrain mode with the identified stiffness, lowest",
            73.0,
            float(np.min(v.f_ident)),
            "Hz",
            "§6.5.2 Eq. 12",
            note=v.jnote,
            reason=v.jreason,
        ),
        Row(
            "D1 drivetrain mode with the identified stiffness, highest",
            80.0,
            float(np.max(v.f_ident)),
            "Hz",
            "§6.5.2 Eq. 12",
            note=v.jnote,
            reason=v.jreason,
        ),
    ]


def design2(v: SimpleNamespace) -> list[Row]:
    """Design 2 (Kempe) as Design 1 is checked (§4)."""
    return [
        Row(
            "D2 lever angle at the lowest seat position",
            26.0,
            v.f2["lever_angle_min_deg"],
            "deg",
            "§4.1",
            note="central angle 45.8 deg taken from the text as the design input",
            reason="a ±40 mm stroke about the paper's central angle 45.8 deg puts the lowest angle "
            "at 27.0 deg; 26 deg needs an 82.4 mm stroke",
        ),
        Row(
            "D2 lever angle at the highest seat position",
            78.6,
            v.f2["lever_angle_max_deg"],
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
            v.f2["lever_force_N"],
            "N",
            "§4.4 Eq. 17",
            reason="follows the model's F_act,max (3569 vs 3695 N) and phi_min (27.0 vs 26 deg)",
        ),
        Row(
            "D1/D2 ratio of required axial force",
            3.0,
            v.f1["actuator_force_required_N"] / v.f2["actuator_force_required_N"],
            "1",
            "§4.3",
            reason="the text says 'approximately by a factor of 3'; the exact ratio is 1 / tan(18 "
            "deg) = 3.09",
        ),
        Row(
            "D2 total spindle stiffness, lowest",
            76.0,
            v.f2["drivetrain_stiffness_min_N_m"] / 1e6,
            "kN/mm",
            "§4.3",
            note="bearing, nut and screw in series, as §4.3 sums them",
        ),
        Row(
            "D2 total spindle stiffness, highest",
            94.0,
            v.f2["drivetrain_stiffness_max_N_m"] / 1e6,
            "kN/mm",
            "§4.3",
            note="bearing, nut and screw in series, as §4.3 sums them",
        ),
        Row("D2 sprung-mass mode", 1.1, v.f2["frequency_low_min_Hz"], "Hz", "§4.3 Eq. 12"),
        Row(
            "D2 drivetrain mode, lowest",
            309.0,
            float(np.min(v.paper_chain2["frequency_high_Hz"])),
            "Hz",
            "§4.3 Eq. 12",
            note=v.jnote + "; the paper's stiffness model (levers rigid)",
            reason=v.jreason,
        ),
        Row(
            "D2 drivetrain mode, highest",
            348.0,
            float(np.max(v.paper_chain2["frequency_high_Hz"])),
            "Hz",
            "§4.3 Eq. 12",
            note=v.jnote + "; the paper's stiffness model (levers rigid)",
            reason=v.jreason,
        ),
        Row(
            "D2 drivetrain mode, lowest, levers from their sections",
            309.0,
            v.f2["frequency_high_min_Hz"],
            "Hz",
            "§4.3 Eq. 12",
            note=v.jnote,
            reason=v.lever_reason2,
        ),
    ]
