"""Property-based fuzzing of the input promise (README): for every generated design file,
requirements file, catalogue row and rig log, the command exits 0 with valid output, or exits 2
with one line naming the file; never a traceback, never another exit code, never a changed input
or a half-written output. Seeded (derandomized) and bounded, so that `make test` stays fast and
repeatable."""

from __future__ import annotations

import hashlib
import json
import math
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from designspace.catalogs.loader import DEFAULT_DIR, load_catalogs
from designspace.cli import main
from designspace.errors import DesignspaceError
from designspace.identify.simulation.virtual_rig import PAPER_DESIGN1_RIG, write_experiment

ROOT = Path(__file__).resolve().parent.parent
DESIGN = ROOT / "designs" / "design1_scott_russell.yaml"
FUZZ = settings(
    max_examples=40,
    derandomize=True,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)

# values a hostile or careless user puts where a number, name or mapping belongs
junk = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-(10**12), max_value=10**12),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=12),
    st.sampled_from(["7_1", "1e999", "-0", "0x10", ".nan", "1,5", "NaN", "inf", "", "~"]),
    st.lists(st.integers(), max_size=3),
    st.dictionaries(st.text(max_size=5), st.integers(), max_size=2),
)


def _paths(d, prefix=()):
    """Every (path, value) of a nested mapping."""
    if isinstance(d, dict):
        for k, v in d.items():
            yield prefix + (k,), v
            yield from _paths(v, prefix + (k,))


def _set(d, path, value):
    for k in path[:-1]:
        d = d[k]
    d[path[-1]] = value


def _delete(d, path):
    for k in path[:-1]:
        d = d[k]
    del d[path[-1]]


@st.composite
def mutated_mapping(draw, base: dict):
    data = json.loads(json.dumps(base))
    paths = [p for p, _ in _paths(data)]
    for _ in range(draw(st.integers(1, 3))):
        paths = [p for p, _ in _paths(data)]
        if not paths:
            break
        path = draw(st.sampled_from(paths))
        if draw(st.booleans()):
            _set(data, path, draw(junk))
        else:
            _delete(data, path)
    return data


def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _strict_json(text: str):
    def refuse(name):
        raise ValueError(f"{name} is not JSON")

    return json.loads(text, parse_constant=refuse)


def _assert_promise(code, out, err, named: str):
    """Exit 0 with valid JSON, or exit 2 with one line naming ``named``."""
    assert code in (0, 2), (code, err[-500:])
    assert "Traceback" not in err
    if code == 0:
        _strict_json(out)
    else:
        line = err.strip()
        assert "\n" not in line, line
        assert line.startswith("designspace: error: "), line
        assert named in line, line
        assert len(line) < 600, "an error quotes at most a short excerpt of the input"


DESIGN_BASE = yaml.safe_load(DESIGN.read_text())


@FUZZ
@given(data=mutated_mapping(DESIGN_BASE))
def test_fuzzed_design_files(tmp_path, capsys, data):
    path = tmp_path / "fuzz_design.yaml"
    path.write_text(yaml.safe_dump(data, allow_unicode=True))
    before = _digest(path)
    out_file = tmp_path / "exported.yaml"
    if out_file.exists():
        out_file.unlink()
    code = main(["evaluate", str(path), "--json"])
    cap = capsys.readouterr()
    _assert_promise(code, cap.out, cap.err, "fuzz_design.yaml")
    code2 = main(["export", str(path), "-o", str(out_file)])
    cap2 = capsys.readouterr()
    assert code2 in (0, 2) and "Traceback" not in cap2.err
    if code2 == 2:
        assert not out_file.exists(), "nothing half-written"
        assert "fuzz_design.yaml" in cap2.err and "\n" not in cap2.err.strip()
    else:
        assert yaml.safe_load(out_file.read_text()), "an export that succeeded wrote the design"
    assert _digest(path) == before
    assert not list(tmp_path.glob("*.tmp*")), "temporary files cleaned up"


REQ_BASE = {
    "schema_version": 1,
    "stroke_m": 0.08,
    "seat_speed_m_s": 0.5,
    "seat_accel_m_s2": 9.81,
    "seat_force_N": 1000.0,
    "spring_static_load_N": 2000.0,
    "spring_stiffness_N_m": 10000.0,
    "bandwidth_Hz": 30.0,
}


@FUZZ
@given(data=mutated_mapping(REQ_BASE))
def test_fuzzed_requirements(tmp_path, capsys, data):
    path = tmp_path / "fuzz_req.yaml"
    path.write_text(yaml.safe_dump(data, allow_unicode=True))
    before = _digest(path)
    code = main(["evaluate", str(DESIGN), "--requirements", str(path), "--json"])
    cap = capsys.readouterr()
    _assert_promise(code, cap.out, cap.err, "fuzz_req.yaml")
    assert _digest(path) == before


CATALOGUE = "servomotors.csv"


@FUZZ
@given(
    row=st.integers(0, 3),
    col=st.integers(0, 12),
    cell=st.one_of(
        st.sampled_from(["7_1", "1e999", "nan", "", "-1", "abc", "1,5", "0x1F", "TRUE", "inf"]),
        st.text(
            alphabet=st.characters(blacklist_categories=("Cs",), blacklist_characters=',"\n\r'),
            max_size=8,
        ),
    ),
)
def test_fuzzed_catalogue_cells(tmp_path, row, col, cell):
    cat = tmp_path / "catalogs"
    if cat.exists():
        shutil.rmtree(cat)
    shutil.copytree(DEFAULT_DIR, cat)
    df = pd.read_csv(cat / CATALOGUE, dtype=str, keep_default_na=False)
    c = df.columns[col % len(df.columns)]
    df.loc[row % len(df), c] = cell
    df.to_csv(cat / CATALOGUE, index=False)
    try:
        load_catalogs(cat)
    except DesignspaceError as exc:
        msg = str(exc)
        assert "\n" not in msg and CATALOGUE in msg, msg
        return
    # accepted: a numeric column took the cell only if it is a plain decimal within range
    spec = SCHEMA["families"]["servomotors"]["columns"].get(c)
    if spec is not None and cell.strip():
        v = float(cell)  # refused spellings never get here: they raise in the loader
        assert math.isfinite(v) and spec["min"] <= v <= spec["max"], (c, cell)
        assert "_" not in cell and "," not in cell and not cell.lower().startswith("0x")
    if spec is not None and spec.get("required") and not cell.strip():
        pytest.fail(f"a required cell {c} left empty was accepted")


SCHEMA = yaml.safe_load((DEFAULT_DIR / "schema.yaml").read_text())


@pytest.fixture(scope="module")
def small_log(tmp_path_factory):
    d = tmp_path_factory.mktemp("fuzzlog")
    return write_experiment(
        d / "base.csv", PAPER_DESIGN1_RIG, {"coulomb": {"coulomb_Nm": 0.1}}, duration_s=3.0, seed=2
    )


COLUMNS = ["time_s", "motor_angle_rad", "motor_speed_rad_s", "torque_ref_Nm", "seat_position_m"]


@settings(
    max_examples=30,
    derandomize=True,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(
    kind=st.sampled_from(["cell", "drop_rows", "drop_column", "scale", "sidecar", "truncate"]),
    column=st.sampled_from(COLUMNS),
    row=st.integers(0, 5999),
    value=st.one_of(
        st.sampled_from(["nan", "inf", "", "abc", "1e999", "7_1", "-", "0"]),
        st.floats(allow_nan=False, allow_infinity=False, width=32).map(repr),
    ),
    factor=st.sampled_from([0.0, -1.0, 1e-3, 1e3, 57.29577951308232, 2.0]),
    meta=mutated_mapping(
        {
            "experiment": "slow_sine",
            "declared": {k: v for k, v in PAPER_DESIGN1_RIG.items()},
            "excitation": {"kind": "sine", "frequency_Hz": 0.05},
        }
    ),
)
def test_fuzzed_rig_logs(tmp_path, capsys, small_log, kind, column, row, value, factor, meta):
    csv = tmp_path / "fuzz_log.csv"
    side = csv.with_suffix(".yaml")
    lines = small_log.read_text().splitlines()
    header = lines[0].split(",")
    body = lines[1:]
    sidecar = yaml.safe_load(small_log.with_suffix(".yaml").read_text())
    if kind == "cell":
        r = row % len(body)
        cells = body[r].split(",")
        cells[header.index(column)] = value
        body[r] = ",".join(cells)
    elif kind == "drop_rows":
        body = body[: row % 40]
    elif kind == "drop_column":
        j = header.index(column)
        header = header[:j] + header[j + 1 :]
        body = [",".join(c for i, c in enumerate(b.split(",")) if i != j) for b in body]
    elif kind == "scale":
        j = header.index(column)
        arr = np.array([[float(x) for x in b.split(",")] for b in body])
        arr[:, j] *= factor
        body = [",".join(f"{v:.10g}" for v in r) for r in arr]
    elif kind == "sidecar":
        sidecar = {**sidecar, **meta}
    elif kind == "truncate":
        body = body[: row % len(body)] + [body[row % len(body)][:3]]
    csv.write_text("\n".join([",".join(header)] + body) + "\n")
    side.write_text(yaml.safe_dump(sidecar))
    before = (_digest(csv), _digest(side))
    model = tmp_path / "fuzz_model.yaml"
    if model.exists():
        model.unlink()
    code = main(["identify", str(csv), "--json", "--save-model", str(model)])
    cap = capsys.readouterr()
    _assert_promise(code, cap.out, cap.err, "fuzz_log")
    if code == 2:
        assert not model.exists()
    else:
        js = _strict_json(cap.out)
        for e in js["effects_added"]:
            assert all(
                math.isfinite(v) for v in e["params"].values() if isinstance(v, (int, float))
            )
    assert (_digest(csv), _digest(side)) == before
