"""A Stribeck curve's exponent, fitted beside its speed: the heavy tail of an exponent of 0.5 had
been answered with a Coulomb level. And a candidate that re-expresses an effect already taken
replaces it where the log says so."""

import json
import math
import re
from dataclasses import replace

import pytest
import yaml

from designspace.cli import main
from designspace.identify.data.logs import read_log
from designspace.identify.methods.loop import identify_logs
from designspace.identify.model.effects import EFFECTS
from designspace.identify.model.stribeck import STRIBECK_BAND, stribeck_band
from designspace.identify.simulation.stress import draw_cases, simulate_case
from designspace.models.mechanisms import LINEAR_AXIS, SCOTT_RUSSELL


def _case(index):
    return draw_cases(360, 2026)[index]


def test_the_band_a_curve_falls_through_follows_its_exponent():
    """exp(-x^d) falls from 90 % to 2 % of its static level between these speeds (closed form)."""
    for exponent in (0.5, 1.0, 1.5, 2.0):
        lo, hi = stribeck_band(exponent)
        assert math.exp(-(lo**exponent)) == pytest.approx(0.9)
        assert math.exp(-(hi**exponent)) == pytest.approx(0.02)
    assert STRIBECK_BAND == pytest.approx((0.3246, 1.9779), abs=1e-4)


def test_a_heavy_tailed_curve_is_a_stribeck_curve_with_its_exponent(tmp_path):
    """The main draw's linear-axis multi-sine with a Stribeck curve of exponent 0.5 and nothing
    else, its sidecar silent on the sensors: it had been answered with a Coulomb level alone.
    Now the curve, its static level, speed and exponent each within 5 %."""
    case = _case(409)
    assert case.mechanism == LINEAR_AXIS.name and case.sensors == "omitted"
    assert set(case.effects) == {"stribeck"} and case.effects["stribeck"]["exponent"] == 0.5
    diag = identify_logs([read_log(simulate_case(case, tmp_path / "s.csv"))])
    assert [f.effect for f in diag.effects_added] == ["stribeck"]
    found = diag.effects_added[0]
    truth = case.effects["stribeck"]
    assert found.params["static_extra_Nm"] == pytest.approx(truth["static_extra_Nm"], rel=0.05)
    assert found.params["stribeck_speed_rad_s"] == pytest.approx(
        truth["stribeck_speed_rad_s"], rel=0.05
    )
    assert found.params["exponent"] == pytest.approx(0.5, rel=0.05)
    # the speed and the exponent carry their own spreads (the coefficients' refit alone held
    # them fixed and stated none)
    for name in ("stribeck_speed_rad_s", "exponent"):
        assert 0 < found.uncertainty[name] < 0.1 * found.params[name]


def test_a_gaussian_stays_a_gaussian(tmp_path):
    """The standard case's Gaussian curve: its exponent found at 2 within 10 %."""
    from designspace.identify.simulation.virtual_rig import write_experiment

    std = EFFECTS["stribeck"].case
    log = write_experiment(
        tmp_path / "g.csv", effects=std.effects, experiment=std.experiment, **std.options
    )
    diag = identify_logs([read_log(log)])
    found = {f.effect: f.params for f in diag.effects_added}
    assert found["stribeck"]["exponent"] == pytest.approx(2.0, rel=0.10)


def test_a_coulomb_level_taken_first_is_replaced_by_the_curve_it_stood_for(tmp_path):
    """The main draw's Scott-Russell sine with a lever-length change, viscous friction and a
    Stribeck curve of exponent 0.5. A Coulomb level is taken first (the curve's long tail); beside
    it the curve removes 99 % of the held-out error left, and the Coulomb level then has nothing to
    explain: the curve had been refused for making an accepted effect lose its evidence, and the
    Coulomb level stayed. Now the curve replaces it."""
    case = _case(96)
    assert case.mechanism == SCOTT_RUSSELL.name and case.effects["stribeck"]["exponent"] == 0.5
    diag = identify_logs([read_log(simulate_case(case, tmp_path / "s.csv"))])
    assert {f.effect for f in diag.effects_added} == set(case.effects)


def test_a_saved_model_holds_the_speed_and_the_exponent(tmp_path, capsys):
    """A model file holds the pair as ``[speed, exponent]`` and validates a log with it. A file
    written before the exponent (a bare speed) is read as the Gaussian it was, with the same
    prediction; a pair of the wrong length is refused in one line naming the field."""
    from designspace.identify.simulation.virtual_rig import write_experiment

    std = EFFECTS["stribeck"].case
    log = write_experiment(
        tmp_path / "g.csv", effects=std.effects, experiment=std.experiment, **std.options
    )
    model = tmp_path / "m.yaml"
    assert main(["identify", str(log), "--save-model", str(model)]) == 0
    capsys.readouterr()
    data = yaml.safe_load(model.read_text())
    entry = next(e for e in data["effects"] if e["effect"] == "stribeck")
    assert len(entry["nonlinear"]) == 2
    assert entry["nonlinear"][1] == pytest.approx(2.0, rel=0.1)
    assert main(["validate", str(log), "--model", str(model), "--json"]) == 0
    now = json.loads(capsys.readouterr().out)
    older = tmp_path / "older.yaml"
    entry["nonlinear"] = entry["nonlinear"][0]
    older.write_text(yaml.safe_dump(data))
    assert main(["validate", str(log), "--model", str(older), "--json"]) == 0
    then = json.loads(capsys.readouterr().out)
    assert then["relative_error_after"] == pytest.approx(now["relative_error_after"], rel=1e-6)
    entry["nonlinear"] = [entry["nonlinear"], 2.0, 1.0]
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(data))
    assert main(["validate", str(log), "--model", str(bad)]) != 0
    assert re.search(r"effects\[\d+\]\.nonlinear", capsys.readouterr().err)


def test_a_curve_taken_before_the_delay_gives_way_to_the_coulomb_level(tmp_path):
    """The main draw's Scott-Russell speed step with a Coulomb level, a delay and an inertia. A
    Stribeck curve was taken first (before the delay and the inertia were explained), and a
    viscous term then for its tail; the true set has the lower held-out error. The curve's
    extra parameters do not earn their place once the delay and the inertia are in, and the
    Coulomb level replaces it (the viscous term, unphysical beside it, goes)."""
    # the main draw's sidecar declares the sensors; a user's says nothing of them
    case = replace(_case(20), sensors="omitted")
    assert set(case.effects) == {"coulomb", "delay", "inertia"}
    diag = identify_logs([read_log(simulate_case(case, tmp_path / "s.csv"))])
    assert {f.effect for f in diag.effects_added} == set(case.effects)
    # its evidence states what it removed when swapped in, beside the rest (not 0 %)
    coulomb = next(f for f in diag.effects_added if f.effect == "coulomb")
    removed = re.search(r"removed (\d+)% of the squared error left", coulomb.evidence)
    assert removed and int(removed.group(1)) > 50


def test_a_drift_is_not_swapped_for_an_offset(tmp_path):
    """The main draw's rotor speed step with nothing injected, its sidecar silent on the
    sensors: the residual drifts (a nuisance term takes it, reported as unexplained). A simpler
    offset in the drift's place would be reported as an effect: no swap touches a nuisance."""
    case = _case(436)
    assert not case.effects and case.sensors == "omitted"
    diag = identify_logs([read_log(simulate_case(case, tmp_path / "s.csv"))])
    assert not diag.effects_added
