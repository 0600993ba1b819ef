"""The exchange step's screen: the held-out squared error of any set of effects from the folds'
Gram matrices, against the rows refitted (Problem.cv_sse), on a log of the virtual rig."""

import itertools

import pytest

from designspace.identify.data.logs import read_log
from designspace.identify.methods.base import assemble
from designspace.identify.model.effects import EFFECTS
from designspace.identify.model.nominal import nominal_context
from designspace.identify.model.problem import HeldOutGram, Problem
from designspace.identify.simulation.virtual_rig import write_experiment


def test_the_gram_screen_is_the_held_out_error(tmp_path):
    log = read_log(
        write_experiment(
            tmp_path / "g.csv",
            effects={"coulomb": {"coulomb_Nm": 0.1}, "delay": {"delay_s": 0.002}},
            experiment="slow_sine",
            duration_s=8.0,
        )
    )
    prob = Problem([nominal_context(log)], "torque")
    pool = [
        (EFFECTS["coulomb"], None),
        (EFFECTS["viscous"], None),
        (EFFECTS["delay"], 0.002),  # a fixed effect: its column enters with coefficient 1
        (EFFECTS["offset"], None),
        (EFFECTS["cogging"], 8.0),  # two columns
    ]
    gram = HeldOutGram(prob, [(prob.columns(*t), t[0].fixed) for t in pool])
    for size in range(len(pool) + 1):
        for chosen in itertools.combinations(range(len(pool)), size):
            direct = prob.cv_sse(*assemble(prob, [pool[i] for i in chosen]))
            assert gram.sse(chosen) == pytest.approx(direct, rel=1e-8, abs=1e-12)
