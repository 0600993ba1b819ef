"""The paper's printed numbers, each with its section and equation.

Tolerances follow the printed digits: a figure printed with two significant digits (18 deg,
3.1 kN) is checked to half a unit in its last digit; where the model uses an estimated input,
the test pins the model's own closed form instead and the reproduction table reports the gap.
"""

import math

import numpy as np
import pytest

from designspace.design.evaluate import evaluate
from designspace.models import drive, spring
from designspace.models.mechanisms import KEMPE, SCOTT_RUSSELL
from designspace.reporting.reproduction import reproduction_rows


@pytest.fixture(scope="module")
def ev1(design1, catalogs):
    return evaluate(design1, None, catalogs)


@pytest.fixture(scope="module")
def ev2(design2, catalogs):
    return evaluate(design2, None, catalogs)


def test_lever_angles_and_nut_travel(ev1):
    f = ev1.figures
    assert f["lever_angle_min_deg"] == pytest.approx(18, abs=0.5)  # §3.1.2 Eq. 3
    assert f["lever_angle_max_deg"] == pytest.approx(38, abs=0.5)  # §3.1.2 Eq. 3
    assert f["nut_travel_m"] * 1e3 == pytest.approx(42, abs=0.5)  # §3.1.2 Eq. 4


def test_required_actuator_and_motor(ev1):
    f = ev1.figures
    assert f["actuator_force_required_N"] / 1e3 == pytest.approx(
        3.1, abs=0.05
    )  # §3.1.2 Eq. 5 (with the division)
    assert f["actuator_speed_required_m_s"] == pytest.approx(0.39, abs=0.005)  # §3.1.2 Eq. 6
    assert f["motor_speed_required_rpm"] == pytest.approx(2342, abs=0.5)  # §3.1.2 Eq. 7
    assert f["motor_torque_required_Nm"] == pytest.approx(6.15, abs=0.005)  # §3.1.4 Eq. 8


def test_eq9_lowest_position_force_near_paper(ev1):
    # §3.1.4 Eq. 9: 1142 N; our drive inertia is an estimate, so allow the 3 % reproduction band
    assert ev1.figures["seat_force_max_lowest_N"] == pytest.approx(1142, rel=0.03)


def test_spring_set(ev1):
    f = ev1.figures
    assert f["wire_length_m"] * 1e3 == pytest.approx(3391, abs=3)  # §3.2: N pi D = 3393
    assert f["coil_length_m"] * 1e3 == pytest.approx(216, abs=0.5)  # §3.2
    assert f["spring_max_force_N"] == pytest.approx(592, rel=0.01)  # §3.2
    assert f["spring_stress_Pa"] / 1e6 == pytest.approx(777, rel=0.015)  # §3.2 Eq. 11 with q
    # Eq. 10 with the paper's E = 210 GPa gives 2.42 N/mm, not the printed 2.31 (paper-notes)
    assert f["spring_rate_N_m"] / 1e3 == pytest.approx(2.42, abs=0.005)


def test_eq11_with_paper_spring_rate():
    # with the paper's own k_sp = 2.31 N/mm: F = 592 N and 676 MPa uncorrected, ~782 MPa with q
    # (paper 777)
    F = spring.spring_max_force_N(500.0, 0.08, 2310.0)
    assert F == pytest.approx(592.4, abs=0.05)
    assert spring.torsion_spring_stress_Pa(F, 0.112, 0.010) / 1e6 == pytest.approx(676, abs=1)
    assert spring.torsion_spring_stress_Pa(F, 0.112, 0.010, 0.060) / 1e6 == pytest.approx(
        777, rel=0.01
    )


def test_lever_loads_with_paper_inputs():
    # §3.4.2 Eq. 14-16
    f1, f2, fs = SCOTT_RUSSELL.lever_loads_N(1142.0, 3695.0, math.radians(18)).values()
    assert (round(f1, -1), round(f2), round(fs)) == (540, 176, 967)
    # §4.4 Eq. 17
    kempe = KEMPE.lever_loads_N(None, 3695.0, math.radians(26))["lever_force_N"]
    assert kempe == pytest.approx(4214, abs=1)


def test_friction_estimate_both_readings(ev1):
    assert ev1.figures["friction_torque_estimate_Nm"] == pytest.approx(
        1.83, abs=0.005
    )  # Eq. 13 as printed
    assert drive.friction_torque_estimate_Nm(7.1, 0.95, 0.94, 0.94, 1) == pytest.approx(
        1.13, rel=0.01
    )  # 1.140 vs printed 1.13


def test_locked_stiffness_arithmetic():
    dx, dxn, F, k = drive.locked_stiffness(
        math.radians(64), 4.8, 1.27, 0.01, 0.23e-3, math.radians(30)
    )  # §6.5.2
    assert dx * 1e3 == pytest.approx(1.8, abs=0.05)
    assert dxn * 1e3 == pytest.approx(1.4, abs=0.05)
    assert F == pytest.approx(7696, rel=0.01)
    assert k / 1e6 == pytest.approx(5.6, abs=0.05)


def test_kempe_geometry_and_stiffness(ev2):
    f = ev2.figures
    assert f["lever_angle_max_deg"] == pytest.approx(78.6, abs=0.05)  # §4.1
    assert f["lever_angle_min_deg"] == pytest.approx(
        27.0, abs=0.05
    )  # paper prints 26 (see reproduction.md)
    assert f["drivetrain_stiffness_max_N_m"] / 1e6 == pytest.approx(94, rel=0.03)  # §4.3
    assert f["drivetrain_stiffness_min_N_m"] / 1e6 == pytest.approx(76, rel=0.03)  # §4.3
    np.testing.assert_allclose(ev2.envelope["transmission_ratio"], 1.0)


def test_backlash_from_catalogue_clearances(ev1):
    # §3.3.2: six joints; CN upper limits 17 um (2200) and 18 um (6201) -> 0.104 mm (paper 0.108
    # with 18 um each)
    assert ev1.figures["backlash_m"] == pytest.approx(4 * 17e-6 + 2 * 18e-6)


def test_reproduction_table_contract(catalogs):
    rows = [r.as_dict() for r in reproduction_rows(catalogs)]
    assert len(rows) >= 25
    for r in rows:
        assert set(r) >= {"quantity", "paper", "model", "unit", "rel_error", "status", "note"}
        assert r["status"] in ("reproduced", "differs")
        assert (abs(r["rel_error"]) <= 0.03) == (r["status"] == "reproduced")
        if r["status"] == "differs":
            assert r["note"] and "no explanation" not in r["note"], r["quantity"]


def test_reproduction_doc_is_current(catalogs):
    from designspace.reporting.reproduction import ROOT, to_markdown

    assert (ROOT / "docs" / "reproduction.md").read_text() == to_markdown(
        reproduction_rows(catalogs)
    ), "regenerate with: designspace reproduce --write-doc docs/reproduction.md"
