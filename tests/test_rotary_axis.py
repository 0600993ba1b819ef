"""A rotary axis (``rotary_axis``) through the mechanism extension point: a log from an
independent simulator of a direct-drive servo (1 kHz, a trapezoidal speed profile, repeated runs),
written with foreign column names and a sidecar that states only the mechanism, an inertia prior
(17 % low) and the column map. The loop's model, fitted on one run and applied to the repeats
without refitting, is compared with a plain four-term least-squares fit (inertia, viscous,
Coulomb friction, offset) made on the same run."""

import json
import math

import numpy as np
import pytest
import yaml
from scipy import signal

from designspace.cli import main
from designspace.identify.data.logs import read_log
from designspace.models.mechanisms import get_mechanism

TRUE = {"J": 0.012, "Fv": 0.004, "Fc": 0.15, "offset": 0.03}  # kg m^2, N m s/rad, N m, N m
COUNTS = 65536  # encoder counts per revolution
KT = 0.8  # the drive's torque per logged ampere [N m/A]


def _speed_profile(t):
    """Trapezoids: 0.25 s up to 50 rad/s, 1 s at speed, 0.25 s down, 0.5 s still, then back."""
    period, ramp, hold, top = 4.0, 0.25, 1.0, 50.0  # and 0.5 s still
    u = t % period
    half = period / 2
    sign = np.where(u < half, 1.0, -1.0)
    v = u % half
    shape = np.clip(np.minimum(v / ramp, (2 * ramp + hold - v) / ramp), 0.0, 1.0)
    shape[v > 2 * ramp + hold] = 0.0
    return sign * top * shape


def _simulate(seed, duration_s=12.0, dt=1e-3, sub=10, extra=None):
    """An independent servo simulation: a PI speed loop on a rigid rotor with viscous and
    smoothed Coulomb friction and a torque offset; the angle quantised by the encoder, the logged
    current noisy."""
    rng = np.random.default_rng(seed)
    n = int(duration_s / dt)
    t = np.arange(n) * dt
    w_ref = _speed_profile(t)
    th = w = integ = 0.0
    q = 2 * math.pi / COUNTS
    counts, amps = np.empty(n), np.empty(n)
    th_prev = 0.0
    for i in range(n):
        th_meas = round(th / q) * q
        w_meas = (th_meas - th_prev) / dt if i else 0.0
        th_prev = th_meas
        err = w_ref[i] - w_meas
        integ += err * dt
        tau = float(np.clip(0.08 * err + 2.0 * integ, -6.0, 6.0))
        counts[i] = round(th / q)
        amps[i] = tau / KT + 0.002 * rng.standard_normal()
        for _ in range(sub):
            fr = TRUE["Fv"] * w + TRUE["Fc"] * math.tanh(w / 0.05) + TRUE["offset"]
            if extra is not None:
                fr += extra(t[i], th, w)
            w += (tau - fr) / TRUE["J"] * (dt / sub)
            th += w * (dt / sub)
    return t, counts, amps


def _write(path, seed, extra=None):
    t, counts, amps = _simulate(seed, extra=extra)
    rows = ["stamp,enc,iq"] + [f"{a:.6f},{int(b)},{c:.6f}" for a, b, c in zip(t, counts, amps)]
    path.write_text("\n".join(rows) + "\n")
    side = {
        "experiment": "free",
        "columns": {
            "time_s": {"from": "stamp"},
            "motor_angle_rad": {"from": "enc", "scale": 2 * math.pi / COUNTS},
            "torque_ref_Nm": {"from": "iq", "scale": KT},
        },
        "declared": {"mechanism": "rotary_axis", "inertia_kg_m2": 0.01},
    }
    path.with_suffix(".yaml").write_text(yaml.safe_dump(side))
    return path


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    d = tmp_path_factory.mktemp("rotary")
    return [_write(d / f"run{i}.csv", seed=i) for i in range(3)]


def _derivs(theta, dt):
    return (
        signal.savgol_filter(theta, 41, 3, deriv=1, delta=dt),
        signal.savgol_filter(theta, 41, 3, deriv=2, delta=dt),
    )


def _rel(meas, pred, smooth=True):
    """||measured - predicted|| / ||measured|| on every sample, both smoothed (or raw)."""
    f = (lambda x: signal.savgol_filter(x, 41, 3, mode="interp")) if smooth else (lambda x: x)
    m, p = f(meas), f(pred)
    return float(np.linalg.norm(m - p) / np.linalg.norm(m))


def test_the_rotary_axis_is_a_mechanism_and_reads_a_foreign_log(runs):
    mech = get_mechanism("rotary_axis")
    assert mech.log_channels == ("torque",) and mech.axis_log
    log = read_log(runs[0])
    assert log.declared.seat_mass_kg == 0.01  # the inertia prior, as the ratio-1 drive's mass
    # the encoder's quantum found from the angle itself
    assert log.sensors["encoder_counts_per_rev"] == pytest.approx(COUNTS, rel=1e-6)
    assert log.data["torque_ref_Nm"][5] == pytest.approx(
        float(runs[0].read_text().splitlines()[6].split(",")[2]) * KT
    )


def test_fitted_on_one_run_it_predicts_the_repeats_as_well_as_a_plain_fit(runs, tmp_path, capsys):
    model = tmp_path / "m.yaml"
    assert main(["identify", str(runs[0]), "--save-model", str(model), "--json"]) == 0
    js = json.loads(capsys.readouterr().out)
    added = {e["effect"]: e["params"] for e in js["effects_added"]}
    # the inertia prior, 17 % low, is corrected, with its evidence
    assert added["inertia"]["inertia_kg_m2"] == pytest.approx(TRUE["J"], rel=0.05)
    prior = [p for p in js["priors_corrected"] if p["prior"] == "inertia_kg_m2"]
    assert prior and prior[0]["declared"] == 0.01 and prior[0]["evidence"]
    assert {"coulomb", "viscous"} <= set(added)
    assert "position_rms_m" not in js["after"]  # a rotary axis has no position channel
    # the plain four-term least-squares fit on the same run
    log0 = read_log(runs[0])
    dt = log0.dt_s
    w, a = _derivs(log0.data["motor_angle_rad"], dt)
    X = np.column_stack([a, w, np.sign(w), np.ones_like(w)])
    coef, *_ = np.linalg.lstsq(X[1000:-100], log0.data["torque_ref_Nm"][1000:-100], rcond=None)
    for run in runs[1:]:
        pred = tmp_path / "pred.csv"
        args = ["validate", str(run), "--model", str(model), "--predictions", str(pred), "--json"]
        assert main(args) == 0
        res = json.loads(capsys.readouterr().out)
        log = read_log(run)
        tau = log.data["torque_ref_Nm"]
        loop = np.genfromtxt(pred, delimiter=",", names=True)["torque_ref_pred_Nm"]
        w, a = _derivs(log.data["motor_angle_rad"], dt)
        plain = np.column_stack([a, w, np.sign(w), np.ones_like(w)]) @ coef
        # on every sample, as validate compares: raw, and with both signals smoothed
        raw = _rel(tau, loop, smooth=False)
        assert res["relative_error_after"]["torque_rms_Nm"] == pytest.approx(raw, rel=1e-9)
        assert raw <= _rel(tau, plain, smooth=False), (raw, _rel(tau, plain, smooth=False))
        filtered = res["relative_error_filtered_after"]["torque_rms_Nm"]
        assert filtered <= _rel(tau, plain), (filtered, _rel(tau, plain))
    # the acceleration's smoothing was chosen on the fitting run (a 16-bit encoder at 1 kHz: the
    # raw second difference alone leaves 51 % raw relative error, three times the declared model's)
    assert yaml.safe_load(model.read_text())["acceleration_filter_passes"]["raw"] >= 1


def _never_silent(js):
    """The final residual is within twice the measured floor, or the report says it is not."""
    floor, left = js["noise_floor"]["torque_rms_Nm"], js["after"]["torque_rms_Nm"]
    explained = js["effects_added"] and left <= 0.1 * js["before"]["torque_rms_Nm"]
    if left > 2 * floor and not explained:
        assert js["unexplained_residual"] is True and "times the floor" in js["residual_note"]
    return left / floor


def test_an_effect_outside_the_library_is_never_silent(tmp_path, capsys):
    """A load torque that beats at 7.3 Hz in time (no effect of the library has it)."""
    log = _write(
        tmp_path / "beat.csv", 5, extra=lambda t, th, w: 0.05 * math.sin(2 * math.pi * 7.3 * t)
    )
    assert main(["identify", str(log), "--json"]) == 0
    js = json.loads(capsys.readouterr().out)
    assert _never_silent(js) > 2  # the beat is far above the floor ...
    assert js["unexplained_residual"] is True  # ... and said to be unexplained


def test_emps_with_a_wrong_declared_mass_is_corrected_or_flagged(tmp_path, capsys):
    """EMPS declared at 150 kg (the truth is about 95 kg): the prior is corrected, with its
    evidence, and the report is never silent about what is left."""
    import shutil
    from pathlib import Path

    src = Path(__file__).resolve().parent.parent / "examples" / "emps" / "emps_estimation.csv"
    if not src.exists():
        pytest.skip("no EMPS log")
    csv = tmp_path / "e.csv"
    shutil.copy(src, csv)
    meta = yaml.safe_load(src.with_suffix(".yaml").read_text())
    meta["declared"]["moving_mass_kg"] = 150.0
    csv.with_suffix(".yaml").write_text(yaml.safe_dump(meta))
    assert main(["identify", str(csv), "--json"]) == 0
    js = json.loads(capsys.readouterr().out)
    fixed = {p["prior"]: p for p in js["priors_corrected"]}
    assert fixed["moving_mass_kg"]["declared"] == 150.0
    assert fixed["moving_mass_kg"]["identified"] == pytest.approx(95.0, rel=0.03)
    floor, left = js["noise_floor"]["force_rms_N"], js["after"]["force_rms_N"]
    before = js["before"]["force_rms_N"]
    # within twice the floor, or explained by the effects added (all but a tenth), or flagged
    assert left <= 2 * floor or left <= 0.1 * before or js["unexplained_residual"] is True


def test_the_second_filter_pass_takes_the_differentiated_quantum_down_as_the_floor_says():
    """The quantum's part of the torque floor after one and two passes of the smoothing filter
    (``nominal._floor_parts``) against uniform quantisation noise, twice differenced and passed
    through scipy's own Savitzky-Golay filter once and twice; and a light rotor on a 17-bit
    encoder takes the second pass unless its torque channel's own noise outweighs the quantum."""
    from designspace.identify.model.nominal import SG_ORDER, SG_WINDOW, _floor_parts, torque_passes

    dt, counts = 5e-4, 2.0**17
    q = 2 * math.pi / counts
    e = np.random.default_rng(3).uniform(-q / 2, q / 2, 200_000)
    acc = np.diff(e, 2) / dt**2
    once = signal.savgol_filter(acc, SG_WINDOW, SG_ORDER)
    twice = signal.savgol_filter(once, SG_WINDOW, SG_ORDER)
    for got, passes in ((once, 1), (twice, 2)):
        want = _floor_parts(dt, counts, 1.0, 0.0, passes)[0]
        assert float(np.sqrt(np.mean(got[1000:-1000] ** 2))) == pytest.approx(want, rel=0.03)
    assert _floor_parts(dt, counts, 1.0, 0.0, 1)[0] > 15 * _floor_parts(dt, counts, 1.0, 0.0, 2)[0]
    # the stress test's rotor (0.01 kg m^2, 17 bits, 2 kHz): the quantum's part 0.041 N m after
    # one pass; 0.01 N m of torque noise (0.0023 N m after it): two passes; 0.5 N m: one
    assert torque_passes(dt, counts, 0.01, 0.01) == 2
    assert torque_passes(dt, counts, 0.01, 0.5) == 1


def test_a_rotor_coulomb_level_at_one_and_a_half_times_the_noise_is_found(tmp_path):
    """The effect-to-noise study's rotor case: a Coulomb level sized by simulation to 1.5 times
    the RMS the sensors' noise puts into the logged torque, a 0.59 Hz sine, a sidecar silent on its
    sensors. With one pass of the filter the encoder's quantum, twice differentiated, made the
    floor 15 times the torque's own noise and the level was refused as immaterial."""
    from designspace.identify.methods.loop import identify_logs
    from designspace.identify.simulation.effect_to_noise import calibrate, draw_ratio_cases
    from designspace.identify.simulation.stress import simulate_case

    (case,) = [c for c in draw_ratio_cases(2026, 2, 100000) if c.index == 100255]
    case = calibrate(case)
    assert case.mechanism == "rotary_axis" and set(case.effects) == {"coulomb"}
    assert case.study["effect_to_noise"] == pytest.approx(1.5, rel=0.1)
    diag = identify_logs([read_log(simulate_case(case, tmp_path / "c.csv"))])
    found = {f.effect: f.params for f in diag.effects_added}
    assert set(found) == {"coulomb"}
    want = case.effects["coulomb"]["coulomb_Nm"]
    assert found["coulomb"]["coulomb_Nm"] == pytest.approx(want, rel=0.05)


def test_a_rotors_stribeck_curve_is_sought_at_a_motors_speeds(tmp_path):
    """A rotary axis's angle is a motor's: its Stribeck speeds are sought from 0.3 to 30 rad/s, as
    a seat rig's motor's, where a linear axis's are 0.5 to 48 mm/s. Read as the same ratio-1
    drive as a linear axis, the rotor had been given the linear axis's grid in rad/s (0.5 to 48
    mrad/s), below every rotor curve of the stress test (0.5 to 3 rad/s), and none was found.
    The main draw's rotor chirp with a Stribeck curve of 2.6 rad/s beside viscous friction, its
    sidecar silent on the sensors: found, each parameter within 5 %."""
    from dataclasses import replace
    from types import SimpleNamespace

    from designspace.identify.methods.loop import identify_logs
    from designspace.identify.model.effects import EFFECTS
    from designspace.identify.simulation.stress import draw_cases, simulate_case
    from designspace.models.mechanisms import LINEAR_AXIS, ROTARY_AXIS

    grid = EFFECTS["stribeck"].grid
    rotor = grid(SimpleNamespace(mechanism=ROTARY_AXIS, nut_travel_m_per_rad=1.0))
    axis = grid(SimpleNamespace(mechanism=LINEAR_AXIS, nut_travel_m_per_rad=1.0))
    assert rotor[0] == pytest.approx(0.3) and rotor[-1] == pytest.approx(30.0)
    assert axis[0] == pytest.approx(4.8e-4, rel=0.01) and axis[-1] == pytest.approx(0.048, rel=0.01)

    case = replace(draw_cases(360, 2026)[461], sensors="omitted")
    assert case.mechanism == ROTARY_AXIS.name and set(case.effects) == {"stribeck", "viscous"}
    diag = identify_logs([read_log(simulate_case(case, tmp_path / "r.csv"))])
    found = {f.effect: f.params for f in diag.effects_added}
    assert set(found) == {"stribeck", "viscous"}
    for name, value in case.effects["stribeck"].items():
        assert found["stribeck"][name] == pytest.approx(value, rel=0.05)
