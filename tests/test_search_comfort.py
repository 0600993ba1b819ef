"""The comfort objective in the search: each design's own ride as an objective, its duty cycle in
the checks, and a study on it through the command line."""

import json
import subprocess
import sys

import pytest

from designspace.catalogs import load_catalogs
from designspace.design.drive_checks import DUTY_STROKE_CHECK
from designspace.design.schema import Requirements
from designspace.ride.own_ride import comfort_setting, ideal_comfort
from designspace.search.problem import OBJECTIVE_SETS, Problem, objective_names, to_minimization
from designspace.search.space import DesignSpace


@pytest.fixture(scope="module")
def spaces():
    cats = load_catalogs()
    req = Requirements(inertia_ratio_max=40)
    space = DesignSpace(cats, req)
    return space, Problem(space), Problem(space, objectives=OBJECTIVE_SETS["comfort"])


@pytest.mark.parametrize("mechanism", ["scott_russell", "kempe"])
def test_comfort_objective_is_the_designs_own_ride_and_bounded_by_the_ideal(spaces, mechanism):
    space, drive, comfort = spaces
    pt = space.paper_point(mechanism)
    a, b = drive.evaluate(pt), comfort.evaluate(pt)
    assert set(b.objectives) == set(OBJECTIVE_SETS["comfort"])
    assert objective_names(b.objectives) == OBJECTIVE_SETS["comfort"]
    # the shared objectives are the same numbers whichever set asks
    for k in ("cost_index", "moving_mass_kg"):
        assert b.objectives[k] == a.objectives[k]
    ideal = ideal_comfort(comfort_setting(space.requirements)).figures["wk_rms_m_s2"]
    assert b.objectives["comfort_wk_m_s2"] >= ideal * 0.995
    assert b.extra["ride"]["wk_rms_m_s2"] == b.objectives["comfort_wk_m_s2"]
    assert to_minimization(b.objectives).shape == (3,)


def test_own_duty_checks_are_merged_as_the_worse_of_both(spaces):
    space, drive, comfort = spaces
    pt = space.paper_point("scott_russell")
    a, b = drive.evaluate(pt), comfort.evaluate(pt)
    assert set(a.constraints) <= set(b.constraints)
    for k, g in a.constraints.items():
        assert b.constraints[k] >= g - 1e-12
    # the own duty is a time series: it adds the thermal and life checks Table 1's corner points
    # cannot give
    extra = set(b.constraints) - set(a.constraints)
    assert any("thermal" in k for k in extra) and any("L10" in k for k in extra)
    assert DUTY_STROKE_CHECK not in extra  # the controller's stroke is reported, not a constraint


def _optimize(cwd, *args):
    cmd = [sys.executable, "-m", "designspace.cli", "optimize", "--requirements", "r.yaml"]
    cmd += ["--trials", "25", "--mechanism", "kempe", *args]
    return subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=900)


def test_a_comfort_study_from_the_command_line(tmp_path):
    (tmp_path / "r.yaml").write_text("inertia_ratio_max: 40\n")
    res = _optimize(tmp_path, "--objectives", "comfort", "--json")
    out = json.loads(res.stdout)
    rows = out.get("front") or out.get("least_violation")
    assert rows, res.stderr
    assert set(rows[0]["objectives"]) == set(OBJECTIVE_SETS["comfort"])
    bound = out["summary"]["comfort_bound_wk_m_s2"]
    assert out["summary"]["objectives"] == list(OBJECTIVE_SETS["comfort"])
    assert all(r["objectives"]["comfort_wk_m_s2"] >= 0.995 * bound for r in rows)
    # the study records its objective set: a resume with another set is refused
    res2 = _optimize(tmp_path, "--study", "designspace-nlp-seed0-comfort")
    assert res2.returncode == 2 and "objectives" in res2.stderr
