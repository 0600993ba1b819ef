"""CLI behaviour and bad input: one-line errors naming the place, non-zero exit, nothing written."""

import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from designspace.cli import main

ROOT = Path(__file__).resolve().parent.parent
D1 = ROOT / "designs" / "design1_scott_russell.yaml"


def run(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "designspace.cli", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd,
    )


def test_evaluate_prints_table():
    res = run("evaluate", D1)
    assert res.returncode == 0, res.stderr
    assert "spindle load factor" in res.stdout and "FAIL" in res.stdout and "pass" in res.stdout


def test_evaluate_json_contract(capsys):
    assert main(["evaluate", str(D1), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert {"checks", "envelope", "natural_frequencies_Hz"} <= set(out)
    for c in out["checks"]:
        assert {"name", "value", "limit", "unit", "passed"} <= set(c)
    env = out["envelope"]
    for k in (
        "seat_position_m",
        "lever_angle_rad",
        "nut_position_m",
        "force_max_N",
        "force_rated_N",
        "accel_max_m_s2",
    ):
        assert len(env[k]) == 41
    assert len(out["natural_frequencies_Hz"]) == 41 and len(out["natural_frequencies_Hz"][0]) == 2


def test_strict_exit_code_on_failed_check():
    assert (
        main(["evaluate", str(D1), "--strict"]) == 1
    )  # Design 1 misses 1 g at the lowest position


def test_requirements_file_changes_the_verdict(tmp_path, capsys):
    req = tmp_path / "req.yaml"
    req.write_text(yaml.safe_dump({"seat_accel_m_s2": 7.0}))
    assert main(["evaluate", str(D1), "--requirements", str(req), "--json"]) == 0
    checks = {c["name"]: c for c in json.loads(capsys.readouterr().out)["checks"]}
    assert checks["seat acceleration at max torque, lowest over stroke (Eq. 9)"]["passed"]


def _design_with(tmp_path, edit):
    data = yaml.safe_load(D1.read_text())
    edit(data)
    path = tmp_path / "d.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.mark.parametrize(
    "edit,expect",
    [
        (lambda d: d["geometry"].pop("lever_length_m"), "geometry.lever_length_m: Field required"),
        (
            lambda d: d["geometry"].__setitem__("lever_length_m", -0.26),
            "geometry.lever_length_m: Input should be greater than 0",
        ),
        (
            lambda d: d["geometry"].__setitem__("lever_length_m", 0.15),
            "lever_length_m (0.15) is too short for the stroke",
        ),
        (
            lambda d: d["parts"].__setitem__("motor", "acme_9000"),
            "parts.motor: unknown servomotors id 'acme_9000'",
        ),
        (
            lambda d: d["joints"][0].__setitem__("bearing", "x"),
            "parts.joints[0].bearing: unknown bearings id",
        ),
        (
            lambda d: d.__setitem__("mechanism", "scissor"),
            "mechanism: unknown mechanism 'scissor' (valid: scott_russell, kempe",
        ),
        (lambda d: d["masses"].__setitem__("seat_mass_kg", "heavy"), "masses.seat_mass_kg"),
        (lambda d: d.__setitem__("colour", "red"), "colour: unknown field (valid: schema_version"),
    ],
)
def test_bad_design_gives_one_line_error(tmp_path, edit, expect):
    res = run("evaluate", _design_with(tmp_path, edit))
    assert res.returncode == 2
    assert res.stdout == ""
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and expect in lines[0], res.stderr


def test_bad_requirements_value(tmp_path):
    req = tmp_path / "r.yaml"
    req.write_text("seat_force_N: -5\n")
    res = run("evaluate", D1, "--requirements", req)
    assert res.returncode == 2 and "seat_force_N: Input should be greater than 0" in res.stderr


def test_bad_catalogue_writes_nothing(tmp_path, catalog_copy):
    path = catalog_copy / "bearings.csv"
    path.write_text(path.read_text().replace("0.039,", "-0.039,", 1))
    out = tmp_path / "repro.md"
    res = run("--catalogs", catalog_copy, "reproduce", "--write-doc", out)
    assert res.returncode == 2
    assert "bearings.csv row" in res.stderr and "column mass_kg" in res.stderr
    assert not out.exists()
    assert list(tmp_path.glob(".repro.md*")) == []


def test_invalid_yaml_names_line(tmp_path):
    p = tmp_path / "bad.yaml"
    p.write_text("name: x\ngeometry: [unclosed\n")
    res = run("evaluate", p)
    assert res.returncode == 2 and "bad.yaml line" in res.stderr


def test_catalog_command(capsys):
    assert main(["catalog", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["servomotors"]["rows"] >= 8


def test_export_round_trip(tmp_path):
    from designspace.design.schema import load_design

    out = tmp_path / "chosen.yaml"
    assert main(["export", str(D1), "-o", str(out), "--seed", "7"]) == 0
    back = load_design(out)
    orig = load_design(D1)
    assert back.model_dump(exclude={"provenance"}) == orig.model_dump(exclude={"provenance"})
    prov = back.provenance
    assert prov["seed"] == 7 and set(prov["catalog_sha256"]) >= {"servomotors", "ball_screws"}
    assert prov["checks_passed"] is False and prov["failed_checks"]
    assert main(["evaluate", str(out)]) == 0
