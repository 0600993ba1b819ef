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
from designspace.cli import main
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


@pytest.mark.parametrize("command", ["evaluate", "export"])
def test_a_few_aliases_that_expand_to_millions_are_refused(tmp_path, command):
    """Under the alias count (63 aliases) but 9^8 = 43 million values expanded, in a design's
    calibration block: refused by the expanded size, quickly, nothing written."""
    names = [f"l{i}" for i in range(8)]
    lines = [f"{names[0]}: &{names[0]} [x, x, x, x, x, x, x, x, x]"]
    for prev, cur in zip(names, names[1:]):
        lines.append(f"{cur}: &{cur} [" + ", ".join([f"*{prev}"] * 9) + "]")
    bomb = "\n".join(lines) + "\n"
    text = DESIGN1.read_text()
    assert "\ncalibration:" not in text
    p = _design(tmp_path, text + "calibration:\n  " + bomb.replace("\n", "\n  "))
    args = [command, str(p)] + (["-o", str(tmp_path / "out.yaml")] if command == "export" else [])
    t0 = time.time()
    one_line_error(run(*args, cwd=tmp_path), "once its aliases are expanded")
    assert time.time() - t0 < 30
    assert not (tmp_path / "out.yaml").exists()


def test_a_speed_in_rpm_in_a_rad_s_column_is_caught_by_its_range(tmp_path):
    dst = tmp_path / "catalogs"
    shutil.copytree(ROOT / "catalogs", dst)
    path = dst / "servomotors.csv"
    text = path.read_text()
    assert ",314.15927,471.2389," in text
    path.write_text(text.replace(",314.15927,471.2389,", ",314.15927,3000,", 1))
    with pytest.raises(CatalogError, match=r"row 2 column max_speed_rad_s: 3000 outside .* rpm"):
        load_catalogs(dst)
    res = run("--catalogs", str(dst), "catalog", cwd=tmp_path)
    one_line_error(res, "servomotors.csv row 2 column max_speed_rad_s")


def test_a_boolean_is_not_a_spring_count(tmp_path):
    text = DESIGN1.read_text().replace("  count: 4", "  count: true")
    one_line_error(run("evaluate", str(_design(tmp_path, text)), cwd=tmp_path), "spring.count")


@pytest.mark.parametrize("key", ["torque_constant", "K_m"])
@pytest.mark.parametrize("km", [-1, 0, ".nan", "true"])
def test_calibrated_torque_constant_must_be_physical(tmp_path, km, key):
    """The torque constant's one name, and its old one (still read), both range-checked."""
    text = DESIGN1.read_text() + f"calibration:\n  torque_constant: {{{key}: {km}}}\n"
    one_line_error(
        run("evaluate", str(_design(tmp_path, text)), cwd=tmp_path),
        f"calibration.torque_constant.{key}",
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


@pytest.mark.parametrize("target,expect", [
    ("{tmp}", "is a folder"),
    ("{tmp}/missing/x.yaml", "does not exist"),
    ("{tmp}/afile/x.yaml", "is a file, not a folder"),
    ("/dev/null", "not a regular file"),
])  # fmt: skip
def test_outputs_are_checked_before_any_work(tmp_path, target, expect):
    (tmp_path / "afile").write_text("x")
    out = target.format(tmp=tmp_path)
    one_line_error(run("export", str(DESIGN1), "-o", out, cwd=tmp_path), expect)
    one_line_error(run("reproduce", "--write-doc", out, cwd=tmp_path), expect)
    assert not (tmp_path / "missing").exists()
    assert Path("/dev/null").is_char_device()


def test_a_read_only_design_is_not_replaced(tmp_path):
    p = tmp_path / "ro.yaml"
    p.write_text(DESIGN1.read_text())
    p.chmod(0o444)
    before = p.read_bytes()
    one_line_error(run("export", str(p), "-o", str(p), cwd=tmp_path), "read-only")
    assert p.read_bytes() == before and (p.stat().st_mode & 0o777) == 0o444


def test_a_replaced_file_keeps_its_mode(tmp_path):
    p = tmp_path / "m.yaml"
    p.write_text(DESIGN1.read_text())
    p.chmod(0o600)
    assert run("export", str(p), "-o", str(p), cwd=tmp_path).returncode == 0
    assert (p.stat().st_mode & 0o777) == 0o600


@pytest.mark.parametrize("args,expect", [
    (["rig", "out.yaml"], "NAME.csv"),
    (["rig", "o.csv", "--duration-s", "-1"], "--duration-s"),
    (["rig", "o.csv", "--duration-s", "nan"], "--duration-s"),
    (["rig", "o.csv", "--frequency-Hz", "0"], "--frequency-Hz"),
])  # fmt: skip
def test_rig_refuses_bad_outputs_and_durations(tmp_path, args, expect):
    one_line_error(run(*args, cwd=tmp_path), expect)
    assert not list(tmp_path.iterdir())


def test_a_compressed_log_named_csv_is_refused(tmp_path):
    import gzip

    from designspace.identify.simulation.virtual_rig import write_experiment

    log = write_experiment(tmp_path / "g.csv", None, None, duration_s=1.0)
    (tmp_path / "z.csv").write_bytes(gzip.compress(log.read_bytes()))
    (tmp_path / "z.yaml").write_text((tmp_path / "g.yaml").read_text())
    one_line_error(run("identify", "z.csv", cwd=tmp_path), "not a UTF-8 text file")


def test_concurrent_updates_queue_on_the_folder_lock(tmp_path):
    """An update waits while another holds the lock, then applies on top of the other's result."""
    import fcntl
    import os

    from designspace.identify.simulation.cases import standard_cases
    from designspace.identify.simulation.virtual_rig import write_experiment

    design = tmp_path / "d.yaml"
    design.write_text(DESIGN1.read_text())
    effects, exp, kw = standard_cases()["coulomb"][:3]
    write_experiment(tmp_path / "c.csv", None, effects, experiment=exp, seed=1, **kw)
    fd = os.open(tmp_path, os.O_RDONLY)
    fcntl.flock(fd, fcntl.LOCK_EX)  # another update in progress
    try:
        cmd = [sys.executable, "-m", "designspace.cli", "identify", "c.csv", "--update", "d.yaml"]
        proc = subprocess.Popen(cmd, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        time.sleep(25)  # identification done; the update must be waiting for the lock
        assert proc.poll() is None and "calibration" not in design.read_text()
        text = design.read_text() + "calibration:\n  torque_constant: {K_m: 1.1}\n"
        design.write_text(text)  # what the other update wrote
    finally:
        fcntl.flock(fd, fcntl.LOCK_UN)
        os.close(fd)
    assert proc.wait(timeout=120) == 0, proc.stderr.read()
    cal = yaml.safe_load(design.read_text())["calibration"]
    assert cal["torque_constant"] == {"K_m": 1.1} and "coulomb" in cal  # neither update lost


def test_a_log_too_large_for_memory_is_refused_before_reading(tmp_path, capsys):
    """A 10-million-row log is refused from its size alone, with how to split it."""
    from designspace.identify.simulation.virtual_rig import PAPER_DESIGN1_RIG, write_experiment

    log = write_experiment(tmp_path / "big.csv", PAPER_DESIGN1_RIG, None, duration_s=1.0)
    line = log.read_text().splitlines()[1]
    with open(log, "r+b") as fh:  # a sparse file as long as 10 million such rows
        fh.truncate(10_000_000 * (len(line) + 1))
    code = main(["identify", str(log), "--json"])
    err = capsys.readouterr().err.strip()
    assert code == 2 and "\n" not in err
    assert "rows" in err and "split it into files" in err and "big.csv" in err


def test_a_full_disk_on_stdout_is_a_one_line_error():
    with open("/dev/full", "w") as full:
        res = subprocess.run(
            [sys.executable, "-m", "designspace.cli", "evaluate", str(DESIGN1), "--json"],
            stdout=full,
            stderr=subprocess.PIPE,
            text=True,
            timeout=120,
        )
    assert res.returncode == 2
    assert (
        res.stderr.strip() == "designspace: error: cannot write the output: No space left on device"
    )


def test_an_error_quotes_only_a_short_excerpt_of_a_huge_input(tmp_path, capsys):
    from designspace.identify.simulation.virtual_rig import PAPER_DESIGN1_RIG, write_experiment

    log = write_experiment(tmp_path / "h.csv", PAPER_DESIGN1_RIG, None, duration_s=1.0)
    side = log.with_suffix(".yaml")
    meta = yaml.safe_load(side.read_text())
    meta["experiment"] = "x" * 2_000_000
    side.write_text(yaml.safe_dump(meta))
    assert main(["identify", str(log)]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and len(err) < 450
    assert "field experiment" in err and "not one of" in err


@pytest.mark.parametrize(
    "text,expect",
    [
        ("", "empty"),
        ("x: " + "[" * 500 + "]" * 500 + "\n", "nested deeper than 40 levels"),
        ("a: &a [*a]\n", "a: unknown field (valid: schema_version"),
    ],
)
def test_empty_deep_and_recursive_requirements_are_one_line_errors(tmp_path, capsys, text, expect):
    req = tmp_path / "r.yaml"
    req.write_text(text)
    assert main(["evaluate", str(DESIGN1), "--requirements", str(req), "--json"]) == 2
    err = capsys.readouterr().err.strip()
    assert expect in err and "r.yaml" in err and "\n" not in err


@pytest.mark.parametrize(
    "text,expect",
    [
        ("colomb: {coulomb_Nm: 0.1}\n", "effect 'colomb' is not one the virtual rig can inject"),
        ("- coulomb\n- viscous\n", "expected a mapping of effect name -> parameters"),
        ("coulomb: {coulomb_Nm: abc}\n", "effect coulomb"),
        ("coulomb: {coulomb_N: 1}\n", "unknown parameter 'coulomb_N' (valid: coulomb_Nm)"),
        ("coulomb: {coulomb_Nm: .nan}\n", "coulomb_Nm: nan is not a number"),
        ("coulomb: {coulomb_Nm: true}\n", "coulomb_Nm: True is not a number"),
        ("presliding: {form: lugr}\n", "form 'lugr' is not one of dahl, lugre, maxwell"),
        ("coulomb: 3\n", "effect coulomb: expected a mapping of its parameters"),
    ],
)
def test_rig_effects_files_are_checked(tmp_path, text, expect):
    """What the rig cannot inject is one line naming the file, exit 2, and no log written."""
    (tmp_path / "eff.yaml").write_text(text)
    res = run("rig", "out.csv", "--effects", "eff.yaml", "--duration-s", "1", cwd=tmp_path)
    one_line_error(res, expect)
    assert "eff.yaml" in res.stderr
    assert not (tmp_path / "out.csv").exists() and not (tmp_path / "out.yaml").exists()


@pytest.mark.parametrize("duration", ["0", "-1", "nan", "0.5"])
def test_requirements_from_a_road_too_short_is_refused(tmp_path, duration):
    res = run("requirements", "--from-ride", "--duration-s", duration, cwd=tmp_path)
    one_line_error(res, "--duration-s")


def test_update_of_a_design_that_is_a_list_is_refused(tmp_path):
    from designspace.identify.simulation.virtual_rig import write_experiment

    write_experiment(tmp_path / "log.csv", duration_s=4.0)
    design = tmp_path / "d.yaml"
    design.write_text("- a\n- b\n")
    res = run("identify", "log.csv", "--update", "d.yaml", cwd=tmp_path)
    one_line_error(res, "d.yaml: expected a mapping at the top level")
    assert design.read_text() == "- a\n- b\n"


@pytest.mark.parametrize("value", [".nan", ".inf"])
def test_a_design_number_must_be_finite(tmp_path, value):
    text = DESIGN1.read_text() + f"stiffness:\n  extra_series_N_m: [{value}]\n"
    if "stiffness:" in DESIGN1.read_text():
        data = yaml.safe_load(DESIGN1.read_text())
        data["stiffness"]["extra_series_N_m"] = [float(value.replace(".", ""))]
        text = yaml.safe_dump(data)
    one_line_error(
        run("evaluate", str(_design(tmp_path, text)), cwd=tmp_path),
        "stiffness.extra_series_N_m.0: Input should be a finite number",
    )


def test_a_calibration_does_not_cross_mechanisms(tmp_path):
    """An axis log's or another mechanism's calibration is refused for a seat design, naming
    both mechanisms; a design file carrying such a calibration does not evaluate."""
    from designspace.identify.simulation.virtual_rig import LINEAR_AXIS_RIG, write_experiment

    design = tmp_path / "d.yaml"
    design.write_text(DESIGN1.read_text())
    write_experiment(
        tmp_path / "axis.csv", LINEAR_AXIS_RIG, {"coulomb": {"coulomb_Nm": 20.0}}, duration_s=4.0
    )
    res = run("identify", "axis.csv", "--update", "d.yaml", cwd=tmp_path)
    one_line_error(res, "calibration applies to a design of its own mechanism only")
    assert DESIGN1.read_text() == design.read_text()
    data = yaml.safe_load(DESIGN1.read_text())
    data["calibration"] = {
        "coulomb": {"total_coulomb_Nm": 0.2},
        "provenance": {"mechanism": "another", "logs": ["x.csv"]},
    }
    design.write_text(yaml.safe_dump(data))
    one_line_error(run("evaluate", "d.yaml", cwd=tmp_path), "calibration.provenance.mechanism")


@pytest.mark.parametrize(
    "body,expect",
    [
        ("", "(top level): expected a mapping with families"),
        ("- a\n", "(top level): expected a mapping with families"),
        ("schema_version: 1\n", "families: missing or not a mapping"),
        (
            "families: {servomotors: {file: servomotors.csv, columns: {rated_power_W: "
            "{unit: W, min: abc, max: 3}}}}\n",
            "families.servomotors.columns.rated_power_W.min: 'abc' is not a finite number",
        ),
        (
            "families: {servomotors: {file: servomotors.csv, columns: {rated_power_W: "
            "{unit: W, min: 3, max: 1}}}}\n",
            "min 3 is not below max 1",
        ),
        ("families: {servomotors: {columns: {}}}\n", "families.servomotors.file"),
    ],
)
def test_a_broken_catalogue_schema_is_one_line(tmp_path, body, expect):
    cats = tmp_path / "cats"
    shutil.copytree(ROOT / "catalogs", cats)
    (cats / "schema.yaml").write_text(body)
    one_line_error(run("--catalogs", str(cats), "catalog", cwd=tmp_path), expect)


def test_an_unknown_name_is_refused_with_the_nearest_and_the_valid_ones(tmp_path):
    text = DESIGN1.read_text().replace("  lever_length_m:", "  lever_lenght_m:", 1)
    res = run("evaluate", str(_design(tmp_path, text)), cwd=tmp_path)
    one_line_error(res, "geometry.lever_lenght_m: unknown field (did you mean lever_length_m?")
    assert "seat_height_low_m" in res.stderr  # the valid names are listed
    req = tmp_path / "r.yaml"
    req.write_text("stroke_m: 0.08\nduty_cycle: {road_clas: C}\n")
    res = run("evaluate", str(DESIGN1), "--requirements", str(req), cwd=tmp_path)
    one_line_error(res, "duty_cycle.road_clas: unknown field (did you mean road_class?")


def test_a_calibration_of_another_mechanism_is_refused_naming_the_file(tmp_path):
    text = DESIGN1.read_text() + (
        "calibration:\n  provenance: {mechanism: kempe}\n  coulomb: {coulomb_Nm: 0.1}\n"
    )
    res = run("evaluate", str(_design(tmp_path, text)), cwd=tmp_path)
    one_line_error(res, "d.yaml: calibration.provenance.mechanism")


def test_an_effect_parameter_that_is_text_is_named(tmp_path):
    eff = tmp_path / "eff.yaml"
    eff.write_text("coulomb:\n  coulomb_Nm: abc\n")
    res = run("rig", "o.csv", "--experiment", "slow_sine", "--effects", str(eff), cwd=tmp_path)
    one_line_error(res, "eff.yaml: effect coulomb: parameter coulomb_Nm: 'abc' is not a number")
    assert not (tmp_path / "o.csv").exists()
