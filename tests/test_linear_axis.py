"""Linear axes and logs from elsewhere: the real EMPS log (../shared/data/emps/) through a column
map, against the benchmark's published IDIM-LS model, and bad column maps and declarations."""

import shutil
from pathlib import Path

import pytest
import yaml

from designspace.errors import LogError
from designspace.identify.logs import read_log
from designspace.identify.results import contract_json
from designspace.identify.selection import identify_logs

ROOT = Path(__file__).resolve().parent.parent
EMPS = ROOT / "examples" / "emps" / "emps_estimation.csv"
# the benchmark's reference model (IDIM-LS), ../shared/data/emps/README.md
REF = {"M": 95.1089, "Fv": 203.5034, "Fc": 20.3935, "offset": -3.1648}


@pytest.fixture(scope="module")
def emps():
    if not EMPS.exists():
        pytest.skip("the EMPS log is not beside the checkout (../shared/data/emps/)")
    return contract_json(identify_logs([read_log(EMPS)]))


def test_emps_is_read_through_its_column_map():
    log = read_log(EMPS)
    assert log.n == 24841 and log.declared.seat_mass_kg == 90.0
    assert log.data["torque_ref_Nm"][0] == pytest.approx(2.5386280888756465 * 35.15065188)


def test_emps_reference_terms_are_found(emps):
    added = {e["effect"]: e["params"] for e in emps["effects_added"]}
    assert set(added) >= {"coulomb", "viscous", "offset", "inertia"}
    assert emps["channels"][0] == "force" and "force_rms_N" in emps["after"]
    mass = 90.0 + added["inertia"]["inertia_extra_kg"]
    assert mass == pytest.approx(REF["M"], rel=0.03)
    # Coulomb and viscous friction are correlated; the loop leaves out the slow zones around the
    # reversals (stick-slip below the encoder's resolution) that IDIM-LS keeps, which moves their
    # split by about 4 % (docs: the difference explained), so 6 % here
    assert added["coulomb"]["coulomb_N"] == pytest.approx(REF["Fc"], rel=0.06)
    assert added["viscous"]["viscous_N_s_m"] == pytest.approx(REF["Fv"], rel=0.06)
    assert added["offset"]["offset_N"] == pytest.approx(REF["offset"], rel=0.10)
    assert emps["after"]["force_rms_N"] < 0.05 * emps["before"]["force_rms_N"]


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
