"""Bad input that used to give a wrong number or a traceback: strict numbers in catalogues,
duplicate YAML keys, alias bombs, booleans for counts, calibrations outside their physical range,
and JSON that stays JSON when a value is not finite."""

import io
import json
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from designspace.catalogs import load_catalogs
from designspace.errors import CatalogError
from designspace.files import write_json

ROOT = Path(__file__).resolve().parent.parent
DESIGN1 = ROOT / "designs" / "design1_scott_russell.yaml"


def run(*args, cwd):
    cmd = [sys.executable, "-m", "designspace.cli", *args]
    return subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=120)


def one_line_error(res, expect):
    lines = res.stderr.strip().splitlines()
    assert res.returncode == 2 and len(lines) == 1 and expect in lines[0], (
        res.returncode,
        res.stderr,
    )


@pytest.mark.parametrize("cell", ["7_1", "0x7", "7,1", "1e", "nan", "inf"])
def test_catalogue_numbers_are_plain_decimals(tmp_path, cell):
    dst = tmp_path / "catalogs"
    shutil.copytree(ROOT / "catalogs", dst)
    path = dst / "servomotors.csv"
    text = path.read_text()
    path.write_text(text.replace("750,2.4,7.1,", f'750,2.4,"{cell}",', 1))
    with pytest.raises(CatalogError, match=r"servomotors.csv row 2 column max_torque_Nm"):
        load_catalogs(dst)


def _design(tmp_path, text):
    p = tmp_path / "d.yaml"
    p.write_text(text)
    return p


def test_duplicate_yaml_keys_are_refused(tmp_path):
    text = DESIGN1.read_text().replace(
        "mechanism: scott_russell", "mechanism: scott_russell\nmechanism: kempe"
    )
    one_line_error(
        run("evaluate", str(_design(tmp_path, text)), cwd=tmp_path), "duplicate key 'mechanism'"
    )


def test_a_yaml_alias_bomb_is_refused_quickly(tmp_path):
    names = [f"l{i}" for i in range(21)]
    lines = [f"{names[0]}: &{names[0]} [x, x, x, x, x, x, x, x, x]"]
    for prev, cur in zip(names, names[1:]):  # 9^20 elements if expanded
        lines.append(f"{cur}: &{cur} [" + ", ".join([f"*{prev}"] * 9) + "]")
    bomb = "\n".join(lines) + "\n"
    p = _design(tmp_path, DESIGN1.read_text() + "calibration:\n  " + bomb.replace("\n", "\n  "))
    t0 = time.time()
    one_line_error(run("evaluate", str(p), cwd=tmp_path), "aliases")
    assert time.time() - t0 < 60


def test_a_boolean_is_not_a_spring_count(tmp_path):
    text = DESIGN1.read_text().replace("  count: 4", "  count: true")
    one_line_error(run("evaluate", str(_design(tmp_path, text)), cwd=tmp_path), "spring.count")


@pytest.mark.parametrize("km", [-1, 0, ".nan", "true"])
def test_calibrated_torque_constant_must_be_physical(tmp_path, km):
    text = DESIGN1.read_text() + f"calibration:\n  torque_constant: {{K_m: {km}}}\n"
    one_line_error(
        run("evaluate", str(_design(tmp_path, text)), cwd=tmp_path),
        "calibration.torque_constant.K_m",
    )


def test_json_output_is_always_json(capsys):
    buf = io.StringIO()
    write_json({"a": float("nan"), "b": [1.0, float("inf")], "c": "x"}, buf)
    assert json.loads(buf.getvalue()) == {"a": None, "b": [1.0, None], "c": "x"}
    assert "a, b[1]" in capsys.readouterr().err


def test_export_of_a_valid_design_still_round_trips(tmp_path):
    res = run("export", str(DESIGN1), "-o", "e.yaml", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert yaml.safe_load((tmp_path / "e.yaml").read_text())["spring"]["count"] == 4
    assert run("evaluate", "e.yaml", cwd=tmp_path).returncode == 0
