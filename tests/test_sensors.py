"""The sensors as the data show them: the position quantum from the signal's own steps, the torque
channel's noise from its spectrum, a declared ``sensors:`` block checked against both and never
needed."""

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from designspace.errors import LogError
from designspace.identify.data.contract import DEFAULT_ENCODER_COUNTS as ENCODER_COUNTS
from designspace.identify.data.logs import read_log
from designspace.identify.data.sensors import incoherent_noise_rms, position_quantum
from designspace.identify.model.nominal import noise_floor, nominal_context
from designspace.identify.simulation.virtual_rig import PAPER_DESIGN1_RIG, write_experiment

ROOT = Path(__file__).resolve().parent.parent
EMPS = ROOT / "examples" / "emps" / "emps_estimation.csv"


def test_the_quantum_of_a_quantised_signal_is_its_step():
    t = np.arange(20000) * 1e-3
    for q in (5e-8, 2 * math.pi / 4096, 1e-3):
        x = np.round(0.3 * np.sin(2 * math.pi * 0.2 * t) / q) * q
        assert position_quantum(x) == pytest.approx(q, rel=1e-6)


def test_a_signal_without_steps_has_no_quantum():
    rng = np.random.default_rng(1)
    t = np.arange(20000) * 1e-3
    assert position_quantum(np.sin(t) + 1e-6 * rng.standard_normal(t.size)) is None
    assert position_quantum(np.zeros(100)) is None


def test_white_torque_noise_is_measured_apart_from_the_motion(tmp_path):
    """Noise added to the logged torque of a closed-loop run is found within 20 %, beside a
    motion that explains the rest of the torque; without it the figure is a small fraction."""
    found = {}
    for noise in (0.0, 0.02):
        p = write_experiment(
            tmp_path / f"n{noise}.csv",
            PAPER_DESIGN1_RIG,
            None,
            duration_s=10.0,
            torque_noise_Nm=noise,
            seed=3,
        )
        log = read_log(p)
        d = log.data
        found[noise] = incoherent_noise_rms(
            d["torque_ref_Nm"], d["motor_angle_rad"], log.dt_s, 100.0
        )
    assert found[0.02] == pytest.approx(0.02, rel=0.2)
    assert found[0.0] < 0.1 * 0.02


def _with_sensors(log_path: Path, sensors):
    side = log_path.with_suffix(".yaml")
    meta = yaml.safe_load(side.read_text())
    meta.pop("sensors", None)
    if sensors is not None:
        meta["sensors"] = sensors
    side.write_text(yaml.safe_dump(meta))
    return read_log(log_path)


def test_a_declared_block_is_checked_and_never_needed(tmp_path):
    """The floor is the same with no block, a right block or a block ten times wrong; a wrong
    block is warned of, naming both figures; a right one is not."""
    p = write_experiment(tmp_path / "g.csv", PAPER_DESIGN1_RIG, None, duration_s=4.0, seed=8)
    # the rig's own encoders
    truth = {"encoder_counts_per_rev": ENCODER_COUNTS, "seat_position_resolution_m": 2e-6}
    floors, warned = {}, {}
    for name, block in (
        ("none", None),
        ("right", truth),
        ("wrong", {k: 10 * v for k, v in truth.items()}),
    ):
        log = _with_sensors(p, block)
        c = nominal_context(log)
        floors[name] = (noise_floor(c, "torque"), noise_floor(c, "position"))
        warned[name] = [w for w in log.warnings if "sensors." in w]
    assert floors["none"] == floors["right"] == floors["wrong"]
    assert warned["none"] == [] and warned["right"] == []
    assert len(warned["wrong"]) == 2
    assert all("declared" in w and "the data show" in w for w in warned["wrong"])
    with pytest.raises(LogError, match="sensors.encoder_counts_per_rev"):
        _with_sensors(p, {"encoder_counts_per_rev": -3})


def test_emps_needs_no_sensors_block():
    """The bundled EMPS sidecar declares no sensors; the quantum the loop uses is qm's step."""
    if not EMPS.exists():
        pytest.skip("no EMPS log")
    assert "sensors" not in yaml.safe_load(EMPS.with_suffix(".yaml").read_text())
    log = read_log(EMPS)
    assert 2 * math.pi / log.sensors["encoder_counts_per_rev"] == pytest.approx(5e-8, rel=1e-6)
    assert 0 < log.sensors["torque_noise_rms"] < 1.0  # N: the force channel's white floor
