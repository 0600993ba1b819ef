"""Every registered effect through one suite, as Optuna's tests run every sampler: injected on the
virtual rig by its own rig term, found by the identification with its parameters within the
tolerance its standard case states, every reported parameter with a unit, and its calibration
consistent with the design's calibration contract."""

import math

import pytest

from designspace.calibration import CALIBRATION, TARGETS
from designspace.identify.data.logs import read_log
from designspace.identify.methods.loop import identify_logs
from designspace.identify.model.effects import EFFECTS
from designspace.identify.results.report import contract_json
from designspace.identify.simulation.virtual_rig import PAPER_DESIGN1_RIG, write_experiment


def _with_case():
    return [e.name for e in EFFECTS.values() if e.case is not None]


def run_standard_case(effect, tmp_path, seed: int = 3) -> dict:
    """The effect's standard case on Design 1's rig, identified: the contract JSON."""
    case = effect.case
    path = write_experiment(
        tmp_path / f"{effect.name}.csv",
        PAPER_DESIGN1_RIG,
        {k: dict(v) for k, v in case.effects.items()},
        experiment=case.experiment,
        seed=seed,
        **case.options,
    )
    return contract_json(identify_logs([read_log(path)]))


def check_found(effect, js) -> None:
    """The effect alone is found, each expected parameter within its tolerance, the residual
    falls to a third at most and nothing is left unexplained."""
    added = {e["effect"]: e for e in js["effects_added"]}
    assert set(added) == {effect.name}, js["effects_added"]
    for key, injected, tol in effect.case.expect:
        got = added[effect.name]["params"][key]
        assert got == pytest.approx(injected, rel=tol) if tol else got == injected, (key, got)
    on_position = effect.case.experiment == "locked" or effect.channel == "position"
    channel = "position_rms_m" if on_position else "torque_rms_Nm"
    assert js["after"][channel] * 3 <= js["before"][channel]
    assert not js["unexplained_residual"], js["residual_note"]
    assert all(0 < e["error_drop"] <= 1 for e in js["effects_added"])
    for e in js["effects_added"]:
        unitless = set(e["params"]) - set(effect.units)
        assert not unitless, f"{effect.name} reports {unitless} without a unit"


@pytest.mark.parametrize("name", _with_case())
def test_each_effect_is_injected_found_and_recovered(tmp_path, name):
    effect = EFFECTS[name]
    check_found(effect, run_standard_case(effect, tmp_path))


def test_every_physical_effect_has_a_rig_term_and_a_standard_case():
    """A nuisance term (no physics) is the only kind the rig does not inject."""
    missing = [
        e.name for e in EFFECTS.values() if not e.nuisance and (e.rig is None or e.case is None)
    ]
    assert missing == []
    for e in EFFECTS.values():
        assert e.case is None or set(e.case.effects) == {e.name}
        for key, value, tol in e.case.expect if e.case else ():
            assert key in e.units and math.isfinite(value) and 0 <= tol < 1


def test_the_calibration_contract_and_the_effects_agree():
    """Each design parameter an effect calibrates is a target of the contract, given by the
    reported key the effect names; every target is calibrated by some effect."""
    given = {}
    for e in EFFECTS.values():
        for parameter, key in e.calibrates.items():
            assert parameter in TARGETS, (e.name, parameter)
            assert key in TARGETS[parameter].keys, (e.name, key)
            assert key in e.units, (e.name, key)
            given[parameter] = e.name
    assert set(given) == {t.parameter for t in CALIBRATION}


def test_an_unknown_effect_is_refused_by_the_rig_naming_the_valid_ones(tmp_path):
    with pytest.raises(ValueError, match="not one the virtual rig can inject.*coulomb"):
        write_experiment(tmp_path / "x.csv", PAPER_DESIGN1_RIG, {"colomb": {}}, duration_s=1.0)
