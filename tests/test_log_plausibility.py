"""Logs that pass the format checks but cannot be right: each ends in a one-line error (exit 2)
naming the quantity and the likely cause, or in a named warning; nothing is written."""

import json
import math
import shutil

import numpy as np
import pandas as pd
import pytest
import yaml

from designspace.cli import main
from designspace.identify.simulation.virtual_rig import PAPER_DESIGN1_RIG, write_experiment


@pytest.fixture(scope="module")
def source(tmp_path_factory):
    d = tmp_path_factory.mktemp("src")
    small = write_experiment(
        d / "small.csv",
        PAPER_DESIGN1_RIG,
        {"coulomb": {"coulomb_Nm": 0.1}},
        amplitude_rad=0.2,  # a small-amplitude log: range checks alone cannot see the units
        frequency_Hz=0.2,
        duration_s=10.0,
        seed=1,
    )
    return small


def _variant(tmp_path, source, edit_csv=None, edit_meta=None):
    df = pd.read_csv(source)
    meta = yaml.safe_load(source.with_suffix(".yaml").read_text())
    if edit_csv:
        edit_csv(df)
    if edit_meta:
        edit_meta(meta)
    out = tmp_path / "log.csv"
    df.to_csv(out, index=False, float_format="%.10g")
    out.with_suffix(".yaml").write_text(yaml.safe_dump(meta))
    return out


def _set(col, fn):
    def edit(df):
        df[col] = fn(df[col])

    return edit


CASES = {
    "time in milliseconds": (_set("time_s", lambda x: x * 1000), None, "milliseconds"),
    "time at half the sample period": (
        _set("time_s", lambda x: x * 0.5),
        None,
        "twice the real sample period",
    ),
    "angle in degrees": (
        lambda df: df.__setitem__("motor_angle_rad", np.degrees(df["motor_angle_rad"])),
        None,
        "motor_angle_rad looks like degrees",
    ),
    "speed in rpm": (
        _set("motor_speed_rad_s", lambda x: x * 60 / (2 * math.pi)),
        None,
        "rpm",
    ),
    "seat position in mm": (
        _set("seat_position_m", lambda x: x * 1000),
        None,
        "mm instead of m",  # the range check sees it first on this log
    ),
    "dead seat encoder": (_set("seat_position_m", lambda x: 0 * x), None, "dead seat encoder"),
    "dead torque channel": (_set("torque_ref_Nm", lambda x: 0 * x + 0.2), None, "dead channel"),
    "wrong mechanism": (
        None,
        lambda m: m["declared"].__setitem__("mechanism", "kempe"),
        "the wrong mechanism or lever length",
    ),
    "locked while moving": (
        None,
        lambda m: m.__setitem__("experiment", "locked"),
        "experiment: locked, but the seat moves",
    ),
    "a still axis": (
        _set("motor_angle_rad", lambda x: 0 * x),
        None,
        "does not move",
    ),
}


@pytest.mark.parametrize("name", list(CASES))
def test_an_implausible_log_is_a_one_line_error(tmp_path, capsys, source, name):
    edit_csv, edit_meta, expect = CASES[name]
    log = _variant(tmp_path, source, edit_csv, edit_meta)
    model = tmp_path / "model.yaml"
    code = main(["identify", str(log), "--json", "--save-model", str(model)])
    cap = capsys.readouterr()
    err = cap.err.strip()
    assert code == 2, cap.out[:300]
    assert expect in err and "\n" not in err and "Traceback" not in err
    assert not model.exists() and cap.out == ""


def test_a_torque_in_the_wrong_unit_is_a_named_warning(tmp_path, capsys, source):
    log = _variant(tmp_path, source, _set("torque_ref_Nm", lambda x: x * 1000))
    assert main(["identify", str(log), "--json"]) == 0
    cap = capsys.readouterr()
    js = json.loads(cap.out)
    assert len(js["warnings"]) == 1 and "times as much as the declared model" in js["warnings"][0]
    assert "designspace: warning:" in cap.err


def test_the_original_log_passes_every_check(tmp_path, capsys, source):
    shutil.copy(source, tmp_path / "ok.csv")
    shutil.copy(source.with_suffix(".yaml"), tmp_path / "ok.yaml")
    assert main(["identify", str(tmp_path / "ok.csv"), "--json"]) == 0
    js = json.loads(capsys.readouterr().out)
    assert js["warnings"] == [] and [e["effect"] for e in js["effects_added"]] == ["coulomb"]
