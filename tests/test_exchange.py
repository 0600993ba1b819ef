"""The greedy selection's exchange step: an accepted effect replaced by one candidate or two
wherever the held-out error falls with no more parameters. Cases of a fresh draw (seed 2027), the
sidecars silent on the sensors, as a user's are."""

import re

import pytest

from designspace.identify.data.logs import read_log
from designspace.identify.methods.loop import identify_logs
from designspace.identify.simulation.stress import draw_cases, simulate_case
from designspace.models.mechanisms import SCOTT_RUSSELL


@pytest.fixture(scope="module")
def fresh_draw():
    return draw_cases(360, 2027)


def _identify(case, tmp_path):
    assert case.sensors == "omitted"
    return identify_logs([read_log(simulate_case(case, tmp_path / f"case{case.index}.csv"))])


def _assert_injected_found(case, diag, rel):
    """Exactly the injected effects found, each parameter within ``rel`` of the truth."""
    found = {f.effect: f.params for f in diag.effects_added}
    assert set(found) == set(case.effects)
    for name, params in case.effects.items():
        for key, value in params.items():
            assert found[name][key] == pytest.approx(value, rel=rel), (name, key)


def test_a_torque_constant_gives_way_to_the_payload_and_inertia_it_stood_for(fresh_draw, tmp_path):
    """Scott-Russell speed steps with a payload and an inertia: the torque constant (which scales
    the declared gravity's and inertia's torques) took the first round, a Coulomb level the
    second, and the two stood. The payload and the inertia in their place leave a lower held-out
    error with the same two parameters; both are now found, each within 2 %, and each states its
    own held-out gain."""
    case = fresh_draw[349]
    assert case.mechanism == SCOTT_RUSSELL.name and case.experiment == "speed_step"
    diag = _identify(case, tmp_path)
    found = {f.effect: f for f in diag.effects_added}
    assert set(found) == {"payload", "inertia"}
    truth = case.effects
    assert found["payload"].params["seat_payload_kg"] == pytest.approx(
        truth["payload"]["seat_payload_kg"], rel=0.02
    )
    assert found["inertia"].params["inertia_extra_kg_m2"] == pytest.approx(
        truth["inertia"]["inertia_extra_kg_m2"], rel=0.02
    )
    for f in found.values():
        removed = float(re.search(r"removed (\d+)%", f.evidence).group(1))
        assert removed > 0


def test_a_travel_friction_gives_way_to_the_joint_friction_and_viscous_term(fresh_draw, tmp_path):
    """A Scott-Russell sine with viscous friction, a joint friction and a Coulomb level: the
    Coulomb level varying along the travel had stood for the joint friction and the viscous term.
    Now the three injected, each parameter within 5 %."""
    case = fresh_draw[271]
    assert set(case.effects) == {"viscous", "position_friction", "coulomb"}
    _assert_injected_found(case, _identify(case, tmp_path), rel=0.05)


def test_a_coulomb_level_gives_way_to_a_curve_and_a_viscous_term(fresh_draw, tmp_path):
    """A rotor's multi-sine with a cogging, a Stribeck curve (exponent 1.5) and viscous friction:
    a Coulomb level took the first round, and beside it neither the curve nor the viscous term had
    the evidence to be added. The two in its place beat it with the evidence for the parameters
    they add; each has its own beside the rest."""
    case = fresh_draw[452]
    assert case.mechanism == "rotary_axis"
    assert set(case.effects) == {"cogging", "stribeck", "viscous"}
    diag = _identify(case, tmp_path)
    found = {f.effect: f.params for f in diag.effects_added}
    assert set(found) == set(case.effects)
    assert found["viscous"]["viscous_Nm_s_rad"] == pytest.approx(
        case.effects["viscous"]["viscous_Nm_s_rad"], rel=0.05
    )


def test_no_exchange_between_explanations_the_log_cannot_tell_apart(fresh_draw, tmp_path):
    """A Kempe speed step with a payload and a drift in time: an inertia beside the drift fits
    as well as the payload does (to 1e-16 of the held-out error). A lower error that is no
    significant gain exchanges nothing: the payload stays."""
    case = fresh_draw[64]
    assert set(case.effects) == {"payload"} and case.unexplained == ("drift",)
    diag = _identify(case, tmp_path)
    assert [f.effect for f in diag.effects_added] == ["payload"]


def test_a_simpler_pair_takes_the_place_of_three_that_fit_no_better(tmp_path):
    """Scott-Russell speed steps with a Coulomb level and a payload (a third draw, seed 2028): a
    torque constant, a Coulomb level and an inertia had been taken, three parameters with a
    held-out RMS of 0.0019358 N m, against the injected pair's two and 0.0019397. The three do not
    beat the pair with the evidence for the parameter they add, so the pair is reported, each
    parameter within 1 %."""
    case = draw_cases(360, 2028)[125]
    assert case.mechanism == SCOTT_RUSSELL.name and case.experiment == "speed_step"
    assert set(case.effects) == {"coulomb", "payload"}
    _assert_injected_found(case, _identify(case, tmp_path), rel=0.01)


def test_a_lone_effect_put_in_by_the_exchange_needs_its_own_evidence(tmp_path):
    """A rotor's sine with a cogging of order 13 sized against the noise (an effect-to-noise case
    of seed 2027, sensors omitted). The exchange's simpler set is the lone effect the elimination
    leaves, and the elimination never judges a last effect: a delay with no evidence against no
    effect at all had taken the cogging's place. The cogging stays."""
    from designspace.identify.simulation.effect_to_noise import calibrate, draw_ratio_cases

    case = {c.index: c for c in draw_ratio_cases(2027, 2, start=100_000)}[100284]
    assert case.mechanism == "rotary_axis" and set(case.effects) == {"cogging"}
    diag = _identify(calibrate(case), tmp_path)
    assert [f.effect for f in diag.effects_added] == ["cogging"]
