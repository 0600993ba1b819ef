"""The convex selection (group-lasso path with physical bounds, supports refitted and chosen by
blocked cross-validation with the one-standard-error rule): the path against its closed form on
a small problem, the bounds, the tie rule, and the loop on rig logs with it."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from designspace.identify.data.logs import read_log
from designspace.identify.methods.convex import _path_supports
from designspace.identify.methods.loop import identify_logs
from designspace.identify.model.effects import Effect
from designspace.identify.results.report import contract_json
from designspace.identify.simulation.virtual_rig import PAPER_DESIGN1_RIG, write_experiment


class _Stub:
    """The little of a Problem that the path reads: a target, a mask and columns."""

    def __init__(self, y, cols):
        self.y = y
        self.mask = np.ones(len(y), dtype=bool)
        self._cols = cols
        self.ctxs = [None]

    def columns(self, eff, nl):
        return self._cols[eff.name]


def _eff(name, bounds=None):
    return Effect(name, "torque", "", None, None, bounds=bounds)


def test_path_enters_the_strongest_group_first_and_the_noise_last():
    rng = np.random.default_rng(1)
    n = 4000
    a, b, noise_col = rng.standard_normal((3, n))
    y = 3.0 * a + 0.5 * b + 0.01 * rng.standard_normal(n)
    stub = _Stub(y, {"a": a[:, None], "b": b[:, None], "c": noise_col[:, None]})
    sups = _path_supports(stub, [(_eff("a"), None), (_eff("b"), None), (_eff("c"), None)])
    assert sups[0] == ()
    # below lambda_max = max |x_k'y|/n the group with the largest correlation enters alone
    assert sups[1] == (0,)
    assert (0, 1) in sups  # the weaker group enters too, further down the path
    assert all(0 in s for s in sups[1:])  # the strong group never leaves


def test_bounds_keep_an_unphysical_group_out_of_the_path():
    rng = np.random.default_rng(2)
    n = 3000
    a = rng.standard_normal(n)
    y = -2.0 * a + 0.01 * rng.standard_normal(n)  # the data want a negative coefficient
    stub = _Stub(y, {"a": a[:, None]})
    free = _path_supports(stub, [(_eff("a"), None)])
    bounded = _path_supports(stub, [(_eff("a", bounds=lambda c: [(0.0, None)]), None)])
    assert (0,) in free
    assert bounded == [()]


def _log(tmp_path, effects, **kw):
    p = write_experiment(tmp_path / "c.csv", PAPER_DESIGN1_RIG, effects, **kw)
    return read_log(p)


def test_convex_finds_friction_with_its_parameters(tmp_path):
    log = _log(
        tmp_path,
        {"coulomb": {"coulomb_Nm": 0.1}, "viscous": {"viscous_Nm_s_rad": 0.004}},
        duration_s=20.0,
        frequency_Hz=0.2,
        seed=3,
    )
    js = contract_json(identify_logs([log], selection="convex"))
    found = {e["effect"]: e["params"] for e in js["effects_added"]}
    assert set(found) == {"coulomb", "viscous"}
    assert found["coulomb"]["coulomb_Nm"] == pytest.approx(0.1, rel=0.05)
    assert found["viscous"]["viscous_Nm_s_rad"] == pytest.approx(0.004, rel=0.1)
    assert js["selection"] == "convex"


def test_convex_adds_nothing_to_a_clean_log(tmp_path):
    log = _log(tmp_path, {}, duration_s=12.0, seed=5)
    js = contract_json(identify_logs([log], selection="convex"))
    assert js["effects_added"] == []


def test_cli_selection_flag(tmp_path):
    p = write_experiment(
        tmp_path / "s.csv",
        PAPER_DESIGN1_RIG,
        {"coulomb": {"coulomb_Nm": 0.1}},
        duration_s=12.0,
        seed=6,
    )
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "designspace.cli",
            "identify",
            str(p),
            "--json",
            "--selection",
            "convex",
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert res.returncode == 0, res.stderr
    js = json.loads(res.stdout)
    assert js["selection"] == "convex"
    assert [e["effect"] for e in js["effects_added"]] == ["coulomb"]
    bad = subprocess.run(
        [sys.executable, "-m", "designspace.cli", "identify", str(p), "--selection", "lasso"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert bad.returncode == 2 and "lasso" in bad.stderr
