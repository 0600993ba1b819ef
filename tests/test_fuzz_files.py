"""The input promise (README) fuzzed on the files that round two added to it: a design's
calibration block, the virtual rig's effect files, fitted models and catalogue schemas. Each
generated file gives exit 0 with valid output or exit 2 with one line naming the file, never a
traceback, never a changed input, nothing half-written. Seeded and bounded (``FUZZ``)."""

from __future__ import annotations

import json
import shutil

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_fuzz import DESIGN_BASE, FUZZ, _assert_promise, _digest, mutated_mapping

from designspace.catalogs.loader import DEFAULT_DIR
from designspace.cli import main
from designspace.identify.simulation.virtual_rig import PAPER_DESIGN1_RIG, write_experiment

SLOW = settings(
    max_examples=20,
    derandomize=True,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)

CALIBRATION_BASE = {
    "coulomb": {"coulomb_Nm": 0.115, "total_coulomb_Nm": 0.19},
    "torque_constant": {"torque_constant": 1.02},
    "provenance": {
        "source": "designspace identify",
        "mechanism": "scott_russell",
        "logs": ["rig.csv"],
        "date": "2026-12-18T00:00:00Z",
    },
}


@FUZZ
@given(cal=mutated_mapping(CALIBRATION_BASE), where=st.sampled_from(["calibration", "swap"]))
def test_fuzzed_calibration_blocks(tmp_path, capsys, cal, where):
    data = json.loads(json.dumps(DESIGN_BASE))
    data["calibration"] = cal
    if where == "swap":  # a calibration of one mechanism in a design of the other
        data["calibration"].setdefault("provenance", {})
        if isinstance(data["calibration"]["provenance"], dict):
            data["calibration"]["provenance"]["mechanism"] = "kempe"
    path = tmp_path / "fuzz_calibrated.yaml"
    path.write_text(yaml.safe_dump(data, allow_unicode=True))
    before = _digest(path)
    code = main(["evaluate", str(path), "--json"])
    cap = capsys.readouterr()
    _assert_promise(code, cap.out, cap.err, "fuzz_calibrated.yaml")
    if code == 0:
        out = json.loads(cap.out)
        # a design that evaluates has physical figures: the calibration stayed in its range
        assert out["figures"]["seat_force_max_lowest_N"] is None or (
            out["figures"]["seat_force_max_lowest_N"] > 0
        )
    out_file = tmp_path / "exported.yaml"
    out_file.unlink(missing_ok=True)
    code2 = main(["export", str(path), "-o", str(out_file)])
    cap2 = capsys.readouterr()
    assert code2 in (0, 2) and "Traceback" not in cap2.err
    assert code2 == 0 or not out_file.exists()
    assert _digest(path) == before


EFFECTS_BASE = {"coulomb": {"coulomb_Nm": 0.1}, "viscous": {"viscous_Nm_s_rad": 0.003}}


@SLOW
@given(effects=mutated_mapping(EFFECTS_BASE), top=st.sampled_from(["mapping", "list", "text"]))
def test_fuzzed_effect_files(tmp_path, capsys, effects, top):
    path = tmp_path / "fuzz_effects.yaml"
    doc = {"mapping": effects, "list": list(effects), "text": "coulomb"}[top]
    path.write_text(yaml.safe_dump(doc))
    log = tmp_path / "out.csv"
    for f in (log, log.with_suffix(".yaml")):
        f.unlink(missing_ok=True)
    code = main(
        ["rig", str(log), "--experiment", "slow_sine", "--duration-s", "2", "--effects", str(path)]
    )
    cap = capsys.readouterr()
    assert code in (0, 2) and "Traceback" not in cap.err, cap.err[-500:]
    if code == 2:
        line = cap.err.strip()
        assert "\n" not in line and "fuzz_effects.yaml" in line, line
        assert not log.exists() and not log.with_suffix(".yaml").exists(), "nothing half-written"
    else:
        assert log.exists() and log.with_suffix(".yaml").exists()


@pytest.fixture(scope="module")
def fitted(tmp_path_factory):
    d = tmp_path_factory.mktemp("fuzzmodel")
    log = write_experiment(
        d / "fit.csv", PAPER_DESIGN1_RIG, {"coulomb": {"coulomb_Nm": 0.1}}, duration_s=3.0, seed=4
    )
    model = d / "model.yaml"
    assert main(["identify", str(log), "--save-model", str(model)]) == 0
    return log, yaml.safe_load(model.read_text())


@SLOW
@given(data=st.data())
def test_fuzzed_fitted_models(tmp_path, capsys, fitted, data):
    log, base = fitted
    model = data.draw(mutated_mapping(base))
    path = tmp_path / "fuzz_model.yaml"
    path.write_text(yaml.safe_dump(model, allow_unicode=True))
    before = _digest(path)
    code = main(["validate", str(log), "--model", str(path), "--json"])
    cap = capsys.readouterr()
    _assert_promise(code, cap.out, cap.err, "fuzz_model.yaml")
    assert _digest(path) == before


SCHEMA_BASE = yaml.safe_load((DEFAULT_DIR / "schema.yaml").read_text())


@FUZZ
@given(schema=mutated_mapping(SCHEMA_BASE))
def test_fuzzed_catalogue_schemas(tmp_path, capsys, schema):
    dst = tmp_path / "cats"
    if dst.exists():
        shutil.rmtree(dst)
    shutil.copytree(DEFAULT_DIR, dst)
    (dst / "schema.yaml").write_text(yaml.safe_dump(schema, allow_unicode=True))
    code = main(["--catalogs", str(dst), "catalog", "--json"])
    cap = capsys.readouterr()
    _assert_promise(code, cap.out, cap.err, "cats/")  # the schema, or a file it declares
