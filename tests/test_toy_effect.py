"""A toy effect defined here alone goes through the whole loop: the virtual rig injects it by its
own rig term, the identification finds it among the library's effects with its parameter, a saved
model with it validates on another log, and a design takes its calibration. No other file names
it (a test checks), as ``docs/extending.md`` promises."""

from pathlib import Path

import numpy as np
import pytest

from designspace.design.evaluate import evaluate
from designspace.design.schema import design_from_dict
from designspace.identify.data.logs import read_log
from designspace.identify.methods.loop import identify_logs
from designspace.identify.model import effects
from designspace.identify.results.calibration import calibrated
from designspace.identify.results.report import contract_json
from designspace.identify.results.validation import model_dict, validate_log
from designspace.identify.simulation.cases import standard_cases
from designspace.identify.simulation.virtual_rig import PAPER_DESIGN1_RIG, write_experiment

ROOT = Path(__file__).resolve().parent.parent
TOY = "toy_quadratic_drag"


def _columns(c, nl):
    # a drag that grows with the square of the speed, against the motion: c w |w|
    return effects.stack(c.w * np.abs(c.w) / effects.declared_torque_constant(c))


def _params(p, nl, c):
    return {"drag_Nm_s2_rad2": float(p[0])}


def _rig(p, plant):
    drag = float(p.get("drag_Nm_s2_rad2", 0.0))
    plant.load_terms.append(lambda kin: lambda t, th, w: drag * w * abs(w))


TOY_EFFECT = effects.Effect(
    TOY,
    "torque",
    "grows with the square of the motor speed, against the motion",
    _columns,
    _params,
    valid=lambda q: q["drag_Nm_s2_rad2"] > 0,
    bounds=effects.positive,
    units={"drag_Nm_s2_rad2": "N m s^2/rad^2"},
    rig=_rig,
    rig_params=("drag_Nm_s2_rad2",),
    case=effects.StandardCase(
        {TOY: {"drag_Nm_s2_rad2": 2e-5}},
        "slow_sine",
        {"frequency_Hz": 0.5, "duration_s": 10.0},
        (("drag_Nm_s2_rad2", 2e-5, 0.10),),
    ),
)


@pytest.fixture
def toy(monkeypatch):
    monkeypatch.setitem(effects.EFFECTS, TOY, TOY_EFFECT)
    return TOY_EFFECT


def _log(tmp_path, name, seed):
    case = TOY_EFFECT.case
    path = write_experiment(
        tmp_path / f"{name}.csv",
        PAPER_DESIGN1_RIG,
        dict(case.effects),
        experiment=case.experiment,
        seed=seed,
        **case.options,
    )
    return read_log(path)


def test_the_toy_effect_runs_through_the_conformance_suite(toy, tmp_path):
    from test_effect_conformance import check_found, run_standard_case

    check_found(toy, run_standard_case(toy, tmp_path))
    assert TOY in standard_cases()


def test_a_model_with_the_toy_effect_validates_on_another_log(toy, tmp_path):
    diag = identify_logs([_log(tmp_path, "fit", 3)])
    assert [e.effect for e in diag.effects_added] == [TOY]
    model = model_dict(diag)
    out = validate_log(_log(tmp_path, "other", 11), model)
    after, before = out["relative_error_filtered_after"], out["relative_error_filtered_before"]
    assert after["torque_rms_Nm"] * 3 <= before["torque_rms_Nm"], (after, before)


def test_a_design_takes_the_toy_effects_calibration(toy, tmp_path, design1, catalogs):
    diag = identify_logs([_log(tmp_path, "fit", 3)])
    data = calibrated(design1.model_dump(mode="json"), diag, ["fit.csv"])
    assert data["calibration"][TOY]["drag_Nm_s2_rad2"] == pytest.approx(2e-5, rel=0.1)
    ev = evaluate(design_from_dict(data, "calibrated"), None, catalogs)
    assert ev.parameters.torque_constant == 1.0  # the toy calibrates no design parameter


def test_the_toy_effect_is_named_in_this_file_alone():
    here = Path(__file__).resolve()
    named = [
        str(p.relative_to(ROOT))
        for d in ("designspace", "app", "benchmarks", "tests", "docs")
        for p in (ROOT / d).rglob("*")
        if p.is_file() and p.suffix in {".py", ".md", ".yaml"} and p.resolve() != here
        if TOY in p.read_text(errors="ignore")
    ]
    assert named == []


def test_without_the_fixture_the_library_does_not_know_it(tmp_path):
    assert TOY not in effects.EFFECTS
    with pytest.raises(ValueError, match=TOY):
        _log(tmp_path, "unknown", 3)


def test_the_stress_test_draws_the_toy_effect_and_scores_it(monkeypatch, tmp_path):
    """With a stress draw of its own, the generator offers it to its experiments' cases, the rig
    simulates such a case and the scorer compares its parameter."""
    from dataclasses import replace

    from designspace.identify.simulation.stress import draw_cases, simulate_case
    from designspace.identify.simulation.stress_score import judge

    drawn = replace(
        TOY_EFFECT,
        stress=effects.StressDraw(
            seat=lambda rng: {"drag_Nm_s2_rad2": effects.log_uniform(rng, 1.5e-5, 3e-5)},
            seat_experiments=("slow_sine",),
        ),
    )
    monkeypatch.setitem(effects.EFFECTS, TOY, drawn)
    cases = [c for c in draw_cases(120, 7, n_axis=0) if c.effects == {TOY: c.effects.get(TOY)}]
    assert cases, "no case drew the toy effect alone"
    case = min(cases, key=lambda c: c.options.get("duration_s", 99))
    log = read_log(simulate_case(case, tmp_path / "case.csv"))
    out = judge(case, contract_json(identify_logs([log])), 0.0)
    assert out.found == {TOY}
    assert out.param_errors[f"{TOY}.drag_Nm_s2_rad2"] < 0.10
