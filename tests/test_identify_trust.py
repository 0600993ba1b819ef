"""The loop on logs it was not written for: ambiguity and the experiment that separates it, what
nothing explains (drift, a 50 Hz line), and the stress-test scoring."""

import json
import shlex

import pytest

from designspace.cli import main
from designspace.identify.data.logs import read_log
from designspace.identify.methods.loop import identify_logs
from designspace.identify.results.report import contract_json
from designspace.identify.simulation.stress import Case, draw_cases
from designspace.identify.simulation.stress_score import Outcome, score
from designspace.identify.simulation.virtual_rig import PAPER_DESIGN1_RIG, write_experiment


def _js(*paths):
    return contract_json(identify_logs([read_log(p) for p in paths]))


@pytest.mark.slow
def test_payload_on_a_slow_sine_is_ambiguous_and_the_suggested_experiment_separates_it(
    tmp_path, capsys, monkeypatch
):
    """m y'' is -m omega^2 y on a single sine: on a seat with springs installed, a payload and a
    spring that is weaker than declared explain it equally well. The loop says so, ``rig
    --suggest`` names an experiment, and with that log the payload stands alone."""
    eff = {"payload": {"seat_payload_kg": 5.0}}
    sprung = {**PAPER_DESIGN1_RIG, "spring_stiffness_N_m": 9230.0, "spring_preload_N": 400.0}
    sine = write_experiment(
        tmp_path / "sine.csv",
        sprung,
        eff,
        experiment="spring",
        frequency_Hz=0.05,
        duration_s=20.0,
        seed=3,
    )
    js = _js(sine)
    (payload,) = [e for e in js["effects_added"] if e["effect"] == "payload"]
    assert "spring" in payload["ambiguous_with"]
    assert main(["rig", "--suggest", str(sine)]) == 0
    out = capsys.readouterr().out
    assert "payload and spring: run" in out
    cmd = shlex.split(out.split("together: ")[1].strip())
    assert cmd[:2] == ["designspace", "rig"]
    (tmp_path / "eff.yaml").write_text(json.dumps(eff))
    monkeypatch.chdir(tmp_path)
    assert main(cmd[1:] + ["--effects", "eff.yaml"]) == 0
    capsys.readouterr()
    both = _js(sine, tmp_path / "NEW.csv")
    added = {e["effect"]: e for e in both["effects_added"]}
    assert set(added) == {"payload"} and added["payload"]["ambiguous_with"] == []
    assert added["payload"]["params"]["seat_payload_kg"] == pytest.approx(5.0, rel=0.02)


def test_without_springs_the_equivalent_spring_would_be_negative_and_is_refused(tmp_path):
    """On a seat without springs the spring that mimics a payload has a negative stiffness:
    physics, not the log, rules it out, so the payload is not reported ambiguous with it."""
    eff = {"payload": {"seat_payload_kg": 5.0}}
    sine = write_experiment(tmp_path / "sine.csv", PAPER_DESIGN1_RIG, eff, duration_s=20.0, seed=3)
    (payload,) = [e for e in _js(sine)["effects_added"] if e["effect"] == "payload"]
    assert "spring" not in payload["ambiguous_with"]
    assert payload["params"]["seat_payload_kg"] == pytest.approx(5.0, rel=0.02)


def test_a_clean_log_reports_no_ambiguity_and_suggest_says_so(tmp_path, capsys):
    log = write_experiment(
        tmp_path / "c.csv",
        PAPER_DESIGN1_RIG,
        {"coulomb": {"coulomb_Nm": 0.1}},
        duration_s=20.0,
        seed=1,
    )
    js = _js(log)
    assert [e["ambiguous_with"] for e in js["effects_added"]] == [[]]
    assert main(["rig", "--suggest", str(log)]) == 0
    assert "no ambiguity" in capsys.readouterr().out


@pytest.mark.parametrize("rate", [0.002, -0.004])
def test_a_slow_drift_is_flagged_and_not_explained_by_an_effect(tmp_path, rate):
    log = write_experiment(
        tmp_path / "d.csv",
        PAPER_DESIGN1_RIG,
        {"drift": {"torque_Nm_per_s": rate}, "coulomb": {"coulomb_Nm": 0.1}},
        duration_s=20.0,
        seed=2,
    )
    js = _js(log)
    assert {e["effect"] for e in js["effects_added"]} == {"coulomb"}
    assert js["unexplained_residual"] is True
    assert "drifts in time" in js["residual_note"]
    change = float(js["residual_note"].split(", ")[1].split(" N m")[0])
    assert change == pytest.approx(rate * 20.0, rel=0.15)


def test_a_50_hz_line_is_flagged_whatever_else_is_added(tmp_path):
    log = write_experiment(
        tmp_path / "h.csv",
        PAPER_DESIGN1_RIG,
        {
            "pickup": {"frequency_Hz": 50.0, "amplitude_Nm": 0.02},
            "viscous": {"viscous_Nm_s_rad": 0.003},
        },
        frequency_Hz=0.5,
        duration_s=10.0,
        seed=4,
    )
    js = _js(log)
    assert {e["effect"] for e in js["effects_added"]} == {"viscous"}
    assert js["unexplained_residual"] is True
    hz = float(js["residual_note"].split(" Hz")[0].split()[-1])
    assert hz == pytest.approx(50.0, abs=0.5)  # Welch bins are 0.49 Hz wide


def test_the_draw_is_seeded_and_spans_what_the_issue_asks():
    a, b = draw_cases(300, seed=7), draw_cases(300, seed=7)
    assert [c.effects for c in a] == [c.effects for c in b]
    assert {c.mechanism for c in a} == {"scott_russell", "kempe", "linear_axis", "rotary_axis"}
    assert {len(c.effects) for c in a} == {0, 1, 2, 3}
    assert {c.options.get("waveform") for c in a} >= {"sine", "multisine", "chirp"}
    assert any(c.alternative_forms for c in a) and any(c.disturbances for c in a)
    assert len(a) >= 300
    # forms other than the library's: Stribeck exponents, LuGre and Maxwell-slip presliding, a
    # ramped hold of a delay, joint friction of other shapes
    assert {e for c in a for e in c.alternative_forms} == {
        "stribeck",
        "presliding",
        "delay",
        "position_friction",
    }
    forms = {p.get("form") for c in a for p in [c.effects.get("presliding", {})] if p}
    assert {"lugre", "maxwell"} <= forms
    assert {c.experiment for c in a} == {
        "slow_sine",
        "speed_step",
        "spring",
        "locked",
        "presliding",
    }


def _outcome(expected, found, ambiguous=None):
    case = Case(0, "kempe", "speed_step", {e: {} for e in expected}, {})
    o = Outcome(case, set(found), {}, False, "", 0.0)
    o.ambiguous = ambiguous or {}
    return o


def test_scoring_counts_exact_covered_and_false_positives():
    outs = [
        _outcome({"payload"}, {"payload"}),
        _outcome({"payload"}, {"inertia", "offset"}),  # wrong and not reported ambiguous
        _outcome(
            {"inertia", "payload"}, {"torque_constant", "inertia"}, {"torque_constant": ["payload"]}
        ),
        _outcome({"coulomb"}, {"coulomb", "offset"}),
    ]
    assert [o.exact for o in outs] == [True, False, False, False]
    assert [o.covered for o in outs] == [True, False, True, False]
    s = score(outs)
    assert s["exact_sets"] == 1 and s["exact_or_reported_ambiguous"]["share"] == 0.5
    assert s["per_effect"]["offset"]["false_positives"] == 2
    assert s["per_effect"]["offset"]["false_positive_rate"] == 0.5
    assert s["per_effect"]["payload"]["recall"] == pytest.approx(1 / 3)
