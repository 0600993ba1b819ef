"""Levers sized as part of a design (issue 18): beam theory against closed forms, the sizing
subproblem against its own conditions, the paper's designs against the paper's FEA, and a search
design whose levers are sized for its own loads."""

import math

import numpy as np
import pytest

from designspace.catalogs import load_catalogs
from designspace.design.evaluate import evaluate
from designspace.design.schema import Requirements, load_design
from designspace.models import levers
from designspace.search.problem import Problem
from designspace.search.space import DesignSpace

# the paper's FEA peaks (§3.4.2 and §4.4) [Pa]
FEA_PA = {
    "design1_scott_russell": {"long": 10.4e6, "short": 22.3e6},
    "design2_kempe": {"diamond": 281e6, "outer_upper": 113e6, "outer_lower": 84e6},
}


def test_beam_theory_against_closed_forms():
    w, t = 0.02, 0.005  # a 20 x 5 bar
    assert levers.section_area_m2(w, t) == pytest.approx(1e-4)
    assert levers.section_modulus_m3(w, t) == pytest.approx(0.005 * 0.02**2 / 6)
    # bending about the in-plane axis: sigma = M c / I with c = w / 2, I = t w^3 / 12
    M = 12.0
    assert levers.nominal_stress_Pa(0.0, M, w, t) == pytest.approx(M * (w / 2) / (t * w**3 / 12))
    # the weak axis buckles: pi^2 E (w t^3 / 12) / L^2
    E, L = 70e9, 0.15
    assert levers.euler_load_N(E, w, t, L) == pytest.approx(math.pi**2 * E * w * t**3 / 12 / L**2)


@pytest.mark.parametrize("N,M,L", [(4000.0, 0.0, 0.15), (200.0, 70.0, 0.26), (50.0, 0.0, 0.9)])
def test_the_sized_section_just_carries_its_loads(N, M, L):
    w0, t0, fy, E, sf, tmin = 0.012, 0.2, 145e6, 72e9, 2.0, 0.003
    s = levers.sized_scale(N, M, N, L, w0, t0, fy, E, sf, tmin)
    w, t = s * w0, s * t0
    stress = levers.nominal_stress_Pa(N, M, w, t) / (fy / sf)
    buckle = N / (levers.euler_load_N(E, w, t, L) / sf)
    thick = tmin / t
    # one of the three conditions is active, none is violated
    assert max(stress, buckle, thick) == pytest.approx(1.0, rel=1e-9)
    # and the batch form gives the same
    pair = (np.array([N, 2 * N]), np.array([M, 2 * M]))
    sb = levers.sized_scale(*pair, N, L, w0, t0, fy, E, sf, tmin)
    assert sb[0] == pytest.approx(s, rel=1e-12)


@pytest.mark.parametrize("name", list(FEA_PA))
def test_the_paper_designs_report_lever_stresses_beside_the_fea(name):
    ev = evaluate(load_design(f"designs/{name}.yaml"), None, load_catalogs())
    rows = {r["lever"]: r for r in ev.levers}
    assert set(rows) == set(FEA_PA[name])
    for lever, fea in FEA_PA[name].items():
        r = rows[lever]
        assert 0 < r["stress_Pa"] < r["allowed_Pa"]
        # the sections are estimated (the paper gives none): nominal stress and the FEA peak lie
        # within a factor of 15 of each other; the note in docs/levers.md says why they differ
        assert 1 / 15 < r["stress_Pa"] / fea < 15, (lever, r["stress_Pa"], fea)
    names = {c.name for c in ev.checks}
    assert "joint bearings: largest joint load against the static rating / s0" in names


def test_a_search_design_sizes_its_levers_for_its_own_loads():
    space = DesignSpace(load_catalogs(), Requirements())
    problem = Problem(space)
    pt = space.paper_point("kempe")
    low = pt.with_(seat_height_low_m=0.02)
    a, b = space.design(pt, "paper"), space.design(low, "low")
    # a lower seat on the same lever: a smaller lever angle, a larger lever force, a heavier
    # diamond lever
    area = {d.name: {lv.name: lv.width_m * lv.thickness_m for lv in d.levers} for d in (a, b)}
    assert area[b.name]["diamond"] > area[a.name]["diamond"]
    for d in (a, b):
        ev = evaluate(d, space.requirements, space.catalogs, duty=problem.duty)
        for c in ev.checks:
            if c.name.startswith("lever "):
                assert c.passed, c.name


def test_joint_bearing_life_against_iso_281_closed_form():
    """A constant load turning at a constant rate: ``(C / P)^3 10^6`` revolutions at
    ``omega / 2 pi`` revolutions per second; a sample that does not turn does not count in the
    cubic mean."""
    C, P, omega = 5700.0, 300.0, 0.8
    n = 1000
    h = levers.joint_bearing_life_h(C, np.full(n, P), np.full(n, omega), np.full(n, 0.01))
    assert h == pytest.approx((C / P) ** 3 * 1e6 / (omega / (2 * math.pi) * 3600), rel=1e-12)
    # the same turning under 300 N, and standing still under 3000 N half the time
    loads = np.r_[np.full(n, P), np.full(n, 10 * P)]
    rates = np.r_[np.full(n, omega), np.zeros(n)]
    h2 = levers.joint_bearing_life_h(C, loads, rates, np.full(2 * n, 0.01))
    assert h2 == pytest.approx(2 * h, rel=1e-12)  # half the revolutions per hour, same mean load
    # a joint that never turns does not wear by rolling
    assert levers.joint_bearing_life_h(C, loads, 0 * rates, np.full(2 * n, 0.01)) == math.inf
    # a batch of ratings: one life per row, as C^3
    batch = levers.joint_bearing_life_h(
        np.array([[C], [2 * C]]), np.full(n, P), np.full(n, omega), np.full(n, 0.01)
    )
    assert batch.shape == (2, 1) and batch[1, 0] == pytest.approx(8 * batch[0, 0])


def test_the_joint_bearings_life_is_a_required_check_the_search_sizes_for():
    """With a ride duty cycle the joint bearings' L10 life is checked (required), from the same
    function the search's bearing choice inverts: a duty the template's bearing cannot carry for
    the required life makes the search take a stronger one of its type, which then does."""
    from dataclasses import replace

    from designspace.design.evaluate import resolve
    from designspace.design.levers import JOINT_LIFE_CHECK, joint_dynamic_need_N, joint_life_h
    from designspace.design.schema import DutyCycleSpec
    from designspace.ride.scenarios import duty_cycle

    duty = duty_cycle(DutyCycleSpec(duration_s=4.0))
    cats, req = load_catalogs(), Requirements()
    d1 = load_design("designs/design1_scott_russell.yaml")
    p = resolve(d1, cats).as_dict()
    ev = evaluate(d1, req, cats, duty=duty)
    (check,) = [c for c in ev.checks if c.name == JOINT_LIFE_CHECK]
    assert check.severity == "required" and check.value == pytest.approx(joint_life_h(p, duty))
    # the rating a life needs inverts the C^3 law
    need = joint_dynamic_need_N(p, duty, Requirements(joint_life_min_h=6000.0))
    assert need == pytest.approx(p["joint_dynamic_load_N"] * (6000.0 / check.value) ** (1 / 3))
    # seat forces scaled until the template's bearing lasts a third of the required life
    k = (check.value / (req.joint_life_min_h / 3)) ** (1 / 3)
    for _ in range(3):  # the actuator force is not quite proportional to the seat force
        hard = replace(duty, seat_force_N=duty.seat_force_N * k)
        k *= (joint_life_h(p, hard) / (req.joint_life_min_h / 3)) ** (1 / 3)
    hard = replace(duty, seat_force_N=duty.seat_force_N * k)
    assert not _check(evaluate(d1, req, cats, duty=hard), JOINT_LIFE_CHECK).passed
    space = DesignSpace(cats, req, mechanisms=["scott_russell"])
    design = space.design(space.paper_point("scott_russell"), "long_life", duty=hard)
    chosen = min(cats["bearings"][j.bearing]["dynamic_load_N"] for j in design.joints)
    # the C its own loads need (its levers are sized for them), about 3^(1/3) times the template's
    need = joint_dynamic_need_N(resolve(design, cats).as_dict(), hard, req)
    assert chosen >= need > 1.3 * p["joint_dynamic_load_N"]
    assert _check(evaluate(design, req, cats, duty=hard), JOINT_LIFE_CHECK).passed


def _check(ev, name):
    (c,) = [c for c in ev.checks if c.name == name]
    return c


def test_the_levers_stiffness_enters_the_drivetrain_mode():
    """Design 2's levers are struts: at the nut their compliance is
    ``sum count (F_act / (2 sin phi))^2 L / (E A)`` per newton (virtual work), computed here from
    the design's sections and the material table, not from the model's function; the drivetrain
    mode uses that compliance in series with the spindle's chain, and stiffer levers raise it."""
    from designspace.design.evaluate import envelope, resolve
    from designspace.models import stiffness

    cats = load_catalogs()
    d2 = load_design("designs/design2_kempe.yaml")
    p = resolve(d2, cats).as_dict()
    env = envelope(p)
    phi, L = env["lever_angle_rad"], p["lever_length_m"]
    lengths = {"diamond": (L / 2, 4), "outer_upper": (L, 2), "outer_lower": (L / 2, 2)}
    expect = 0 * phi
    for lv in d2.levers:
        E = cats["materials"][lv.material]["youngs_modulus_Pa"]
        length, count = lengths[lv.name]
        f = 1 / (2 * np.sin(phi))
        expect = expect + count * f**2 * length / (E * lv.width_m * lv.thickness_m)
    np.testing.assert_allclose(env["lever_compliance_m_N"], expect, rtol=1e-12)
    chain = 1 / (1 / env["drivetrain_stiffness_N_m"] + expect)
    np.testing.assert_allclose(env["chain_stiffness_N_m"], chain, rtol=1e-12)
    m2 = env["reflected_mass_kg"]
    k1 = p["spring_rate_N_m"] * p["spring_count"]
    f_hi = stiffness.two_mass_frequencies_Hz(k1, p["seat_mass_kg"], chain, m2)[1]
    np.testing.assert_allclose(env["frequency_high_Hz"], f_hi, rtol=1e-12)
    # twice as thick levers: half the compliance, a higher mode everywhere
    thick = d2.model_copy(
        update={
            "levers": tuple(
                lv.model_copy(update={"thickness_m": 2 * lv.thickness_m}) for lv in d2.levers
            )
        }
    )
    env2 = envelope(resolve(thick, cats))
    np.testing.assert_allclose(env2["lever_compliance_m_N"], expect / 2, rtol=1e-12)
    assert np.all(env2["frequency_high_Hz"] > env["frequency_high_Hz"])


def test_the_scott_russell_long_lever_bends_as_two_cantilevers():
    """The long lever bent about its middle joint by F1 at its seat end: each half a cantilever
    of length L/2 with a tip load (deflection ``P a^3 / (3 E I)``), so its compliance per newton
    at the nut is twice the strain energy of the two bars' four halves."""
    L, w, t, E = 0.26, 0.012, 0.2, 71e9
    inertia = t * w**3 / 12
    F1 = 0.3  # per newton of actuator force
    members = [{"name": "long", "length_m": L, "axial_N": 0.0, "moment_Nm": F1 * L / 2, "count": 2}]
    c = levers.members_compliance_m_N(members, {"long": (w, t, E)})
    a = L / 2
    energy = 2 * 2 * 0.5 * F1 * (F1 * a**3 / (3 * E * inertia))  # two bars, two halves each
    assert c == pytest.approx(2 * energy, rel=1e-12)
    # a member without a section adds nothing (its stress check fails for want of data)
    assert levers.members_compliance_m_N(members, {}) == 0.0
