"""A cogging torque is a function of the motor angle alone, the same in both directions of motion.
On speed steps at one speed a 50 Hz line is a cogging order's frequency, and a cogging had been
reported for it; split by the direction of motion, the same columns explain far more than
together, and the cogging is refused."""

from dataclasses import replace

import numpy as np
import pytest

from designspace.identify.data.logs import read_log
from designspace.identify.methods.loop import identify_logs
from designspace.identify.model.effects import EFFECTS, register_effect
from designspace.identify.simulation.stress import draw_cases, simulate_case
from designspace.models.mechanisms import SCOTT_RUSSELL


def test_a_mains_line_on_speed_steps_is_no_cogging(tmp_path):
    """A fresh draw's (seed 2027) Scott-Russell speed steps with a Coulomb level and a 50 Hz
    line, the sidecar silent on the sensors: a cogging of order 10 had taken part of the line.
    Now the Coulomb level alone, and the line flagged as what nothing explains."""
    case = draw_cases(360, 2027)[172]
    assert case.mechanism == SCOTT_RUSSELL.name and case.experiment == "speed_step"
    assert set(case.effects) == {"coulomb"} and case.unexplained == ("pickup",)
    assert case.sensors == "omitted"
    diag = identify_logs([read_log(simulate_case(case, tmp_path / "s.csv"))])
    assert [f.effect for f in diag.effects_added] == ["coulomb"]
    assert diag.unexplained
    assert "periodic component at 4" in diag.residual_note  # the line, at about 50 Hz


def test_a_fixed_effect_cannot_be_the_same_both_ways():
    """Splitting by the direction of motion needs coefficients: refused when registered."""
    bad = replace(
        EFFECTS["cogging"],
        name="fixed_cogging",
        fixed=True,
        columns=lambda c, nl: np.zeros((len(c.th), 1)),
    )
    with pytest.raises(ValueError, match="fixed_cogging: same_both_ways"):
        register_effect(bad)
    assert "fixed_cogging" not in EFFECTS


def test_a_cogging_beside_an_unexplained_curve_is_kept(tmp_path):
    """The fresh draw's Scott-Russell multi-sine with a Coulomb level, a cogging of order 11 and
    a Stribeck curve of exponent 0.5. When the cogging is tried the curve is not yet explained,
    and the cogging's columns split by the direction of motion take a material part of it (0.17
    of the held-out error), far less than the cogging's own 0.88: it is no direction's signature,
    and all three are found."""
    case = draw_cases(360, 2027)[98]
    assert set(case.effects) == {"coulomb", "cogging", "stribeck"}
    diag = identify_logs([read_log(simulate_case(case, tmp_path / "s.csv"))])
    found = {f.effect: f.params for f in diag.effects_added}
    assert set(found) == set(case.effects)
    assert found["cogging"]["periods_per_rev"] == 11
