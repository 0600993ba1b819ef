"""Measured-data loop: every effect of the log contract, clean logs, two effects, a disturbance
outside the library, several logs at once, bad input, and the design update."""

import builtins
import io
import json
import math
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from designspace.cli import main
from designspace.errors import LogError
from designspace.identify.data.logs import read_log
from designspace.identify.methods.loop import identify_logs
from designspace.identify.model.friction import RAD_S_PER_100RPM
from designspace.identify.results.report import contract_json
from designspace.identify.simulation.virtual_rig import PAPER_DESIGN1_RIG, write_experiment

ROOT = Path(__file__).resolve().parent.parent


def _identify(path):
    return contract_json(identify_logs([read_log(path)]))


@pytest.mark.parametrize(
    "exp,kw",
    [
        ("slow_sine", {"duration_s": 20.0}),
        ("speed_step", {"duration_s": 8.0}),
        ("locked", {"duration_s": 20.0}),
        ("spring", {"duration_s": 10.0, "frequency_Hz": 0.5}),
        ("presliding", {"duration_s": 40.0, "amplitude_rad": math.radians(2)}),
    ],
)
def test_clean_logs_get_no_effect(tmp_path, exp, kw):
    path = write_experiment(
        tmp_path / "clean.csv", PAPER_DESIGN1_RIG, None, experiment=exp, seed=5, **kw
    )
    js = _identify(path)
    assert js["effects_added"] == []
    assert js["unexplained_residual"] is False


def test_two_effects_are_both_found(tmp_path):
    eff = {
        "coulomb": {"coulomb_Nm": 0.115},
        "viscous": {"viscous_Nm_s_rad": 0.03 / RAD_S_PER_100RPM},
    }
    js = _identify(
        write_experiment(
            tmp_path / "two.csv", PAPER_DESIGN1_RIG, eff, frequency_Hz=0.5, duration_s=10.0, seed=2
        )
    )
    added = {e["effect"]: e["params"] for e in js["effects_added"]}
    assert set(added) == {"coulomb", "viscous"}
    assert added["coulomb"]["total_coulomb_Nm"] == pytest.approx(0.19, rel=0.1)
    assert added["viscous"]["viscous_Nm_per_100rpm"] == pytest.approx(0.03, rel=0.1)


def test_disturbance_outside_the_library_is_flagged_not_explained(tmp_path):
    eff = {"pickup": {"frequency_Hz": 50.0, "amplitude_Nm": 0.02}}
    js = _identify(
        write_experiment(tmp_path / "hum.csv", PAPER_DESIGN1_RIG, eff, duration_s=20.0, seed=4)
    )
    assert js["effects_added"] == []
    assert js["unexplained_residual"] is True
    hz = float(js["residual_note"].split(" Hz")[0].split()[-1])
    assert hz == pytest.approx(50.0, abs=0.5)  # Welch bins are 0.49 Hz wide


def test_several_logs_share_parameters(tmp_path):
    eff = {
        "coulomb": {"coulomb_Nm": 0.115},
        "viscous": {"viscous_Nm_s_rad": 0.03 / RAD_S_PER_100RPM},
    }
    paths = [
        write_experiment(
            tmp_path / f"s{f}.csv", PAPER_DESIGN1_RIG, eff, frequency_Hz=f, duration_s=d, seed=i
        )
        for i, (f, d) in enumerate(((0.05, 20.0), (0.1, 10.0), (0.5, 6.0)))
    ]
    js = contract_json(identify_logs([read_log(p) for p in paths]))
    assert js["log"] == [p.name for p in paths]
    added = {e["effect"]: e["params"] for e in js["effects_added"]}
    assert added["coulomb"]["total_coulomb_Nm"] == pytest.approx(0.19, rel=0.05)
    assert added["viscous"]["viscous_Nm_per_100rpm"] == pytest.approx(0.03, rel=0.05)


def test_logs_from_another_writer_and_only_the_two_files_are_read(tmp_path, monkeypatch):
    (tmp_path / "rig").mkdir()
    src = write_experiment(
        tmp_path / "rig" / "a.csv",
        PAPER_DESIGN1_RIG,
        {"coulomb": {"coulomb_Nm": 0.115}},
        duration_s=20.0,
        seed=6,
    )
    other = tmp_path / "bench"
    other.mkdir()
    df = pd.read_csv(src)
    df["temperature_C"] = 21.5  # unknown extra column, different order
    df = df[
        [
            "temperature_C",
            "seat_position_m",
            "time_s",
            "torque_ref_Nm",
            "motor_speed_rad_s",
            "motor_angle_rad",
        ]
    ]
    df.to_csv(other / "run7.csv", index=False, float_format="%.9g")
    meta = yaml.safe_load(src.with_suffix(".yaml").read_text())
    (other / "run7.yaml").write_text(
        yaml.safe_dump({"declared": meta["declared"], "experiment": "slow_sine"})
    )
    opened = []
    real_open = builtins.open

    def spy(file, *a, **k):
        opened.append(str(file))
        return real_open(file, *a, **k)

    # builtins.open and io.open are one function; Path.read_text calls io.open, so patch both names
    monkeypatch.setattr(builtins, "open", spy)
    monkeypatch.setattr(io, "open", spy)
    js = _identify(other / "run7.csv")
    monkeypatch.undo()
    data_files = {
        Path(f).name
        for f in opened
        if not f.endswith((".py", ".pyc", ".so")) and "site-packages" not in f
    }
    assert data_files == {"run7.csv", "run7.yaml"}  # both seen (the spy works), nothing else read
    assert [e["effect"] for e in js["effects_added"]] == ["coulomb"]


def test_sidecar_may_name_a_design(tmp_path):
    path = write_experiment(tmp_path / "d.csv", PAPER_DESIGN1_RIG, None, duration_s=12.0, seed=7)
    meta = yaml.safe_load(path.with_suffix(".yaml").read_text())
    shutil.copy(ROOT / "designs" / "design1_scott_russell.yaml", tmp_path / "d1.yaml")
    meta["declared"] = {
        "design": "d1.yaml",
        "seat_mass_kg": 10.0,
        "coulomb_friction_Nm": 0.075,
        "spring_stiffness_N_m": 0.0,
        "drive_inertia_kg_m2": PAPER_DESIGN1_RIG["drive_inertia_kg_m2"],
    }
    path.with_suffix(".yaml").write_text(yaml.safe_dump(meta))
    log = read_log(path)
    assert log.declared.lever_length_m == 0.26 and log.declared.central_height_m == pytest.approx(
        0.12
    )
    assert _identify(path)["effects_added"] == []


@pytest.fixture
def good_log(tmp_path):
    return write_experiment(tmp_path / "g.csv", PAPER_DESIGN1_RIG, None, duration_s=3.0, seed=8)


def _lines(path):
    return path.read_text().splitlines()


@pytest.mark.parametrize(
    "mutate,expect",
    [
        (
            lambda p: p.write_text(
                "\n".join(_lines(p)[:-1] + [_lines(p)[-1].rsplit(",", 2)[0]]) + "\n"
            ),
            "cells, header has",
        ),
        (
            lambda p: p.write_text(
                _lines(p)[0]
                + "\n"
                + "\n".join(
                    _lines(p)[1:50]
                    + [_lines(p)[50].replace(_lines(p)[50].split(",")[3], "nan", 1)]
                    + _lines(p)[51:]
                )
                + "\n"
            ),
            "row 51 column torque_ref_Nm",
        ),
        (
            lambda p: p.write_text(
                "\n".join(_lines(p)[:20] + [_lines(p)[21], _lines(p)[20]] + _lines(p)[22:]) + "\n"
            ),
            "column time_s",
        ),
        (
            lambda p: p.with_suffix(".yaml").write_text(
                p.with_suffix(".yaml").read_text().replace("screw_lead_m", "screw_pitch")
            ),
            "declared.screw_lead_m is missing",
        ),
        (
            lambda p: (
                pd.read_csv(p)
                .assign(motor_angle_rad=lambda d: np.degrees(d.motor_angle_rad))
                .to_csv(p, index=False)
            ),
            "degrees instead of radians",
        ),
        (
            lambda p: p.with_suffix(".yaml").write_text(
                p.with_suffix(".yaml")
                .read_text()
                .replace("carrier_mass_kg: 10.0", "carrier_mass_kg: -10.0")
            ),
            "declared.carrier_mass_kg",
        ),
        (
            lambda p: p.with_suffix(".yaml").write_text(
                p.with_suffix(".yaml")
                .read_text()
                .replace("lever_length_m: 0.26", "lever_length_m: 0.1")
            ),
            "lever_length_m",
        ),
    ],
)
def test_bad_logs_give_one_line_errors(good_log, capsys, mutate, expect):
    mutate(good_log)
    with pytest.raises(LogError, match=None) as exc:
        read_log(good_log)
    assert expect in str(exc.value) and "\n" not in str(exc.value)
    assert main(["identify", str(good_log)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and expect in err[0]


def test_update_writes_calibration_that_evaluate_uses(tmp_path, capsys):
    path = write_experiment(
        tmp_path / "k.csv",
        PAPER_DESIGN1_RIG,
        {"torque_constant": {"torque_constant": 1.27}},
        experiment="speed_step",
        duration_s=8.0,
        seed=9,
    )
    design = tmp_path / "d1.yaml"
    shutil.copy(ROOT / "designs" / "design1_scott_russell.yaml", design)
    assert main(["evaluate", str(design), "--json"]) == 0
    before = json.loads(capsys.readouterr().out)
    assert (
        main(
            [
                "identify",
                str(path),
                "--update",
                str(design),
                "--report",
                str(tmp_path / "rep"),
                "--json",
            ]
        )
        == 0
    )
    capsys.readouterr()
    text = design.read_text()
    cal = yaml.safe_load(text)["calibration"]
    assert cal["torque_constant"]["torque_constant"] == pytest.approx(1.27, rel=0.05)
    # the design's provenance comments and its layout survive the update
    original = (ROOT / "designs" / "design1_scott_russell.yaml").read_text()
    for line in original.splitlines():
        if line.strip().startswith("#") or "# §" in line:
            assert line in text, line
    assert text.index("parts:") < text.index("geometry:") < text.index("calibration:")
    assert main(["evaluate", str(design), "--json"]) == 0
    after = json.loads(capsys.readouterr().out)
    ratio = np.array(after["envelope"]["force_max_N"]) / np.array(before["envelope"]["force_max_N"])
    np.testing.assert_allclose(ratio, cal["torque_constant"]["torque_constant"], rtol=1e-9)
    for f in (
        "residuals.html",
        "candidates.csv",
        "parameters.csv",
        "report.md",
        "identification.json",
    ):
        assert (tmp_path / "rep" / f).stat().st_size > 0
    # the report opens on a machine without a network: plotly is inside it, not fetched
    html = (tmp_path / "rep" / "residuals.html").read_text()
    assert 'src="https://cdn.plot.ly' not in html and "<script" in html


@pytest.mark.slow
def test_identification_doc_is_current():
    from designspace.reporting.identification_report import identification_markdown

    assert (ROOT / "docs" / "identification.md").read_text() == identification_markdown(), (
        "regenerate with: designspace identify-report --write-doc docs/identification.md"
    )


def test_torque_constant_with_coulomb_on_a_slow_sine(tmp_path):
    eff = {"torque_constant": {"torque_constant": 1.27}, "coulomb": {"coulomb_Nm": 0.115}}
    js = _identify(
        write_experiment(
            tmp_path / "kc.csv", PAPER_DESIGN1_RIG, eff, frequency_Hz=0.1, duration_s=20.0, seed=10
        )
    )
    added = {e["effect"]: e["params"] for e in js["effects_added"]}
    assert set(added) == {"torque_constant", "coulomb"}
    assert added["torque_constant"]["torque_constant"] == pytest.approx(1.27, rel=0.02)
    assert added["coulomb"]["total_coulomb_Nm"] == pytest.approx(
        0.19, rel=0.05
    )  # delivered torque, scaled by K_m


def test_coulomb_on_a_speed_step_adds_nothing_else(tmp_path):
    js = _identify(
        write_experiment(
            tmp_path / "cs.csv",
            PAPER_DESIGN1_RIG,
            {"coulomb": {"coulomb_Nm": 0.115}},
            experiment="speed_step",
            duration_s=8.0,
            seed=11,
        )
    )
    assert [e["effect"] for e in js["effects_added"]] == ["coulomb"]


def test_a_saved_model_validates_on_another_log(tmp_path, capsys):
    """Fit on one log, apply to another of the same rig (other seed and frequency), no refitting."""
    effects = {"coulomb": {"coulomb_Nm": 0.115}, "viscous": {"viscous_Nm_s_rad": 0.003}}
    fit = write_experiment(
        tmp_path / "fit.csv", PAPER_DESIGN1_RIG, effects, duration_s=20.0, seed=1
    )
    val = write_experiment(
        tmp_path / "val.csv", PAPER_DESIGN1_RIG, effects, duration_s=10.0, seed=7, frequency_Hz=0.1
    )
    model = tmp_path / "m.yaml"
    assert main(["identify", str(fit), "--save-model", str(model)]) == 0
    saved = yaml.safe_load(model.read_text())
    assert [e["effect"] for e in saved["effects"]] == ["coulomb", "viscous"]
    capsys.readouterr()
    pred = tmp_path / "p.csv"
    assert (
        main(["validate", str(val), "--model", str(model), "--json", "--predictions", str(pred)])
        == 0
    )
    js = json.loads(capsys.readouterr().out)
    assert set(js["before"]) == set(js["after"]) == {"torque_rms_Nm", "position_rms_m"}
    assert js["after"]["torque_rms_Nm"] < 0.5 * js["before"]["torque_rms_Nm"]
    assert js["masked_samples"] == 0
    # the verdict against this log's own noise floor: the fitted model is within the noise where
    # the identification compares, the declared one (no friction) far above it
    torque = js["against_noise_after"]["torque_rms_Nm"]
    assert torque["ratio"] <= 1.5 and js["verdict"]["torque_rms_Nm"].startswith("within the noise")
    assert js["against_noise_before"]["torque_rms_Nm"]["ratio"] > 10
    assert js["against_noise_before"]["torque_rms_Nm"]["noise_floor"] == torque["noise_floor"] > 0
    p = pd.read_csv(pred)
    assert len(p) == len(pd.read_csv(val)) and not p.isna().any().any()
    assert list(p.columns) == ["time_s", "seat_position_pred_m", "torque_ref_pred_Nm"]


def test_validate_refuses_a_model_of_another_mechanism(tmp_path, capsys):
    fit = write_experiment(
        tmp_path / "fit.csv",
        PAPER_DESIGN1_RIG,
        {"coulomb": {"coulomb_Nm": 0.1}},
        duration_s=10.0,
        seed=1,
    )
    model = tmp_path / "m.yaml"
    assert main(["identify", str(fit), "--save-model", str(model)]) == 0
    data = yaml.safe_load(model.read_text())
    data["mechanism"] = "kempe"
    model.write_text(yaml.safe_dump(data))
    capsys.readouterr()
    assert (
        main(
            ["validate", str(fit), "--model", str(model), "--predictions", str(tmp_path / "p.csv")]
        )
        == 2
    )
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "mechanism" in err[0]
    assert not (tmp_path / "p.csv").exists()
    data["mechanism"], data["effects"][0]["coefficients"] = "scott_russell", ["x"]
    model.write_text(yaml.safe_dump(data))
    assert main(["validate", str(fit), "--model", str(model)]) == 2
    assert "effects[0].coefficients" in capsys.readouterr().err


def test_a_candidate_whose_columns_overflow_is_skipped_not_a_crash(tmp_path):
    """Stress case 376 (seed 2026): a linear axis with a Stribeck curve whose speed is far below
    the log's; a candidate's held-out error overflowed and the selection raised."""
    from designspace.identify.simulation.stress import draw_cases, simulate_case

    (case,) = [c for c in draw_cases(360, 2026) if c.index == 376]
    js = _identify(simulate_case(case, tmp_path / "c.csv"))
    assert isinstance(js["effects_added"], list)
