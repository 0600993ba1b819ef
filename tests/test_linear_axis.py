"""Linear axes and logs from elsewhere: the real EMPS log (../shared/data/emps/) through a column
map, against the benchmark's published IDIM-LS model, and bad column maps and declarations."""

import json
import shutil
from pathlib import Path

import pytest
import yaml

from designspace.cli import main
from designspace.errors import LogError
from designspace.identify.data.logs import read_log
from designspace.identify.methods.loop import identify_logs
from designspace.identify.methods.reference import idim_ls
from designspace.identify.model.nominal import nominal_context, valid_mask
from designspace.identify.results.report import contract_json

ROOT = Path(__file__).resolve().parent.parent
EMPS = ROOT / "examples" / "emps" / "emps_estimation.csv"
# the benchmark's reference model (IDIM-LS), ../shared/data/emps/README.md
REF = {"M": 95.1089, "Fv": 203.5034, "Fc": 20.3935, "offset": -3.1648}


REF_TERMS = "coulomb,viscous,inertia,offset".split(",")


def _emps_log():
    if not EMPS.exists():
        pytest.skip("the EMPS log is not beside the checkout (../shared/data/emps/)")
    return read_log(EMPS)


@pytest.fixture(scope="module")
def emps():
    return contract_json(identify_logs([_emps_log()]))


@pytest.fixture(scope="module")
def emps_reference_structure():
    """The loop told to consider only the reference model's terms."""
    return contract_json(identify_logs([_emps_log()], REF_TERMS))


def _params(js):
    return {e["effect"]: e["params"] for e in js["effects_added"]}


def test_emps_is_read_through_its_column_map():
    log = _emps_log()
    assert log.n == 24841 and log.declared.seat_mass_kg == 90.0
    assert log.data["torque_ref_Nm"][0] == pytest.approx(2.5386280888756465 * 35.15065188)


def test_independent_idim_ls_reproduces_the_published_model():
    d = _emps_log().data
    ref = idim_ls(d["time_s"], d["motor_angle_rad"], d["torque_ref_Nm"])
    assert ref["mass_kg"] == pytest.approx(REF["M"], rel=0.01)
    assert ref["viscous_N_s_m"] == pytest.approx(REF["Fv"], rel=0.015)
    assert ref["coulomb_N"] == pytest.approx(REF["Fc"], rel=0.015)
    assert ref["offset_N"] == pytest.approx(REF["offset"], rel=0.015)


def test_emps_reference_terms_are_found_and_their_difference_explained(emps_reference_structure):
    js = emps_reference_structure
    added = _params(js)
    assert set(added) == set(REF_TERMS)
    assert js["channels"][0] == "force" and "force_rms_N" in js["after"]
    mass = 90.0 + added["inertia"]["inertia_extra_kg"]
    loop = {
        "mass_kg": mass,
        "coulomb_N": added["coulomb"]["coulomb_N"],
        "viscous_N_s_m": added["viscous"]["viscous_N_s_m"],
        "offset_N": added["offset"]["offset_N"],
    }
    assert loop["mass_kg"] == pytest.approx(REF["M"], rel=0.03)
    # Coulomb and viscous differ from the published values by about 4 %: the loop leaves out the
    # slow zones around the reversals (stick-slip) that IDIM-LS keeps. The same IDIM-LS with the
    # loop's standstill mask lands on the loop's values: that is the whole difference.
    log = _emps_log()
    d = log.data
    masked = idim_ls(
        d["time_s"],
        d["motor_angle_rad"],
        d["torque_ref_Nm"],
        keep=valid_mask(nominal_context(log), "torque"),
    )
    for k, v in loop.items():
        assert v == pytest.approx(masked[k], rel=0.02), k
    assert js["after"]["force_rms_N"] < 0.05 * js["before"]["force_rms_N"]


def test_emps_offset_is_direction_dependent_viscous_friction(emps):
    """With the whole library the loop finds friction that differs with the direction; the
    reference model's offset was its average over the motion: IDIM-LS with that term finds no
    offset left."""
    added = _params(emps)
    assert {"coulomb", "viscous", "inertia", "viscous_asymmetry"} <= set(added)
    assert "offset" not in added
    d = _emps_log().data
    ref = idim_ls(d["time_s"], d["motor_angle_rad"], d["torque_ref_Nm"], extra=["abs_speed"])
    assert abs(ref["offset_N"]) < 0.1 * abs(REF["offset"])
    assert added["viscous_asymmetry"]["viscous_asymmetry_N_s_m"] == pytest.approx(
        ref["abs_speed_N_s_m"], rel=0.1
    )
    assert emps["unexplained_residual"] is False


@pytest.mark.slow
def test_emps_added_effects_beat_the_reference_model_on_held_out_time(tmp_path, capsys):
    """Fit on one half of the log, validate on the other (both ways): the relative force error of
    the loop's model is clearly below that of the published model (fitted on the whole log)."""
    _emps_log()
    ref_model = ROOT / "examples" / "emps" / "reference_model.yaml"
    for fit, held in (("0:12.4", "12.4:"), ("12.4:", "0:12.4")):
        model = tmp_path / "m.yaml"
        assert main(["identify", str(EMPS), "--time-window", fit, "--save-model", str(model)]) == 0
        capsys.readouterr()
        errs = {}
        for name, m in (("loop", model), ("published", ref_model)):
            assert (
                main(["validate", str(EMPS), "--model", str(m), "--time-window", held, "--json"])
                == 0
            )
            js = json.loads(capsys.readouterr().out)
            assert js["samples"] > 12000 and js["masked_samples"] == 0
            errs[name] = js["relative_error_filtered_after"]["force_rms_N"]
        assert errs["loop"] < 0.85 * errs["published"], errs


def _copy(tmp_path, edit):
    csv = tmp_path / "e.csv"
    shutil.copy(EMPS, csv)
    meta = yaml.safe_load(EMPS.with_suffix(".yaml").read_text())
    edit(meta)
    csv.with_suffix(".yaml").write_text(yaml.safe_dump(meta))
    return csv


@pytest.mark.parametrize(
    "edit,expect",
    [
        (
            lambda m: m["columns"]["force_N"].__setitem__("from", "torque"),
            "'torque' not in the file",
        ),
        (
            lambda m: m["columns"]["force_N"].__setitem__("scale", float("nan")),
            "columns.force_N.scale",
        ),
        (lambda m: m["declared"].pop("moving_mass_kg"), "declared.moving_mass_kg"),
        (
            lambda m: m["columns"].__setitem__("torque_ref_Nm", {"from": "vir"}),
            "columns.torque_ref_Nm",
        ),
    ],
)
def test_bad_column_maps_and_declarations(tmp_path, edit, expect):
    if not EMPS.exists():
        pytest.skip("no EMPS log")
    with pytest.raises(LogError, match=expect.replace("(", r"\(").replace(".", r"\.")):
        read_log(_copy(tmp_path, edit))


@pytest.mark.slow
def test_emps_doc_is_current():
    from designspace.reporting.real_log_report import FIGURE_FILES, emps_markdown, run_study

    _emps_log()
    text = emps_markdown(run_study(), {k: f"figures/{v}" for k, v in FIGURE_FILES.items()})
    assert (ROOT / "docs" / "emps.md").read_text() == text, (
        "regenerate with: designspace emps-report --write-doc docs/emps.md"
    )
    for name in FIGURE_FILES.values():
        assert (ROOT / "docs" / "figures" / name).stat().st_size > 10_000


@pytest.mark.parametrize(
    "extra,expect",
    [
        (["--time-window", "5:3"], "--time-window"),
        (["--time-window", "100:200"], "time window 100 s to 200 s holds 0 samples"),
        (["--time-window", "a:b"], "--time-window"),
        (["--effects", "coulomb,bogus"], "--effects: bogus is not an effect"),
    ],
)
def test_bad_windows_and_effect_lists_are_one_line_errors(tmp_path, capsys, extra, expect):
    _emps_log()
    model = tmp_path / "m.yaml"
    code = main(["identify", str(EMPS), "--save-model", str(model), *extra])
    err = capsys.readouterr().err.strip()
    assert code == 2 and expect in err and "\n" not in err
    assert not model.exists()


def test_validate_speaks_the_linear_axis_names(tmp_path, capsys):
    _emps_log()
    ref_model = ROOT / "examples" / "emps" / "reference_model.yaml"
    pred = tmp_path / "p.csv"
    assert (
        main(
            ["validate", str(EMPS), "--model", str(ref_model), "--json", "--predictions", str(pred)]
        )
        == 0
    )
    js = json.loads(capsys.readouterr().out)
    assert set(js["before"]) == {"force_rms_N", "position_rms_m"}
    header = pred.read_text().splitlines()[0].split(",")
    assert header == ["time_s", "axis_position_pred_m", "force_pred_N"] or set(header) == {
        "time_s",
        "axis_position_pred_m",
        "force_pred_N",
    }
    # the published model on its own log: the filtered error is of the size the benchmark quotes
    assert 0.02 < js["relative_error_filtered_after"]["force_rms_N"] < 0.06
    # the position is the axis's input (the declared model matches it to round-off): no verdict;
    # the force gets one against the log's own noise floor
    assert set(js["verdict"]) == {"force_rms_N"}
    assert js["against_noise_after"]["force_rms_N"]["ratio"] > 1.5  # the model is not perfect
    assert "times the noise floor" in js["verdict"]["force_rms_N"]
