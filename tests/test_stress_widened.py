"""The widened stress test: sidecars that omit, declare or misdeclare their sensors, rotary-axis
cases, delays of 0.5 to 5 sample periods, and the effect-to-noise study's sizing and scoring."""

import math
import re
from dataclasses import replace

import numpy as np
import pytest
import yaml

from designspace.identify.data.contract import SENSOR_FIELDS
from designspace.identify.data.logs import read_log
from designspace.identify.model.effects import EFFECTS, scaled
from designspace.identify.simulation.effect_to_noise import (
    RATIO_TOL,
    SAMPLES,
    calibrate,
    draw_ratio_cases,
    logged_torque,
)
from designspace.identify.simulation.rig_physics import SAMPLE_S
from designspace.identify.simulation.stress import (
    SENSOR_VARIANTS,
    WRONG_FACTOR,
    Case,
    draw_cases,
    sensor_block,
    simulate_case,
)
from designspace.identify.simulation.stress_score import Outcome, effect_to_noise, score
from designspace.identify.simulation.virtual_rig import (
    AXIS_RUNS,
    ENCODER_COUNTS,
    LINEAR_RESOLUTION_M,
)
from designspace.models.mechanisms import KEMPE, LINEAR_AXIS, ROTARY_AXIS, SCOTT_RUSSELL


def test_the_draw_has_rotary_cases_every_sensor_variant_and_delays_of_half_to_five_samples():
    cases = draw_cases(360, 2026)
    rotary = [c for c in cases if c.mechanism == ROTARY_AXIS.name]
    assert len(rotary) == 36 and {c.experiment for c in rotary} == {"slow_sine", "speed_step"}
    # the rotor draws the effects that apply to a rotor, in its own units (N m, kg m^2)
    assert {e for c in rotary for e in c.effects} >= {"coulomb", "viscous", "inertia", "cogging"}
    assert all(c.effects["coulomb"]["coulomb_Nm"] < 1.0 for c in rotary if "coulomb" in c.effects)
    variants = [c.sensors for c in cases]
    assert set(variants) == set(SENSOR_VARIANTS)
    assert min(variants.count(v) for v in SENSOR_VARIANTS) > len(cases) / 4
    delays = [c.effects["delay"]["delay_s"] / SAMPLE_S for c in cases if "delay" in c.effects]
    assert len(delays) > 20 and 0.5 <= min(delays) < 1.0 and 3.0 < max(delays) <= 5.0
    # the seat and axis cases are the ones drawn without rotary cases (their own seeds)
    before = draw_cases(360, 2026, n_rotary=0)
    assert len(before) == 432
    assert [(c.mechanism, c.effects, c.options) for c in before] == [
        (c.mechanism, c.effects, c.options) for c in cases[:432]
    ]


def test_a_sensor_block_is_the_rigs_own_or_ten_times_off_within_the_contract():
    base = Case(3, SCOTT_RUSSELL.name, "speed_step", {}, {"torque_noise_Nm": 0.005})
    assert sensor_block(base) is None
    right = sensor_block(replace(base, sensors="declared"))
    assert right == {
        "encoder_counts_per_rev": ENCODER_COUNTS,
        "seat_position_resolution_m": LINEAR_RESOLUTION_M,
        "torque_noise_rms": 0.005,
    }
    wrong = sensor_block(replace(base, sensors="wrong"))
    for key, v in wrong.items():
        ratio = v / right[key]
        assert ratio == pytest.approx(WRONG_FACTOR) or ratio == pytest.approx(1 / WRONG_FACTOR)
        lo, hi = SENSOR_FIELDS[key]
        assert lo <= v <= hi
    # a linear axis's 5e-8 m quantum is 1.26e8 counts: ten times more is past the contract's
    # range, so it is declared ten times fewer, whichever way the case's draw went
    counts = AXIS_RUNS[LINEAR_AXIS.name]["encoder_counts"]
    for axis in [c for c in draw_cases(40, 5) if c.mechanism == LINEAR_AXIS.name][:6]:
        block = sensor_block(replace(axis, sensors="wrong"))
        assert block["encoder_counts_per_rev"] == pytest.approx(counts / WRONG_FACTOR)


@pytest.mark.parametrize("variant", ["declared", "wrong"])
def test_a_declared_block_reaches_the_sidecar_and_a_wrong_one_is_warned_of(tmp_path, variant):
    case = Case(
        1,
        SCOTT_RUSSELL.name,
        "speed_step",
        {},
        {"duration_s": 3.0, "torque_noise_Nm": 0.005, "seed": 4},
        sensors=variant,
    )
    path = simulate_case(case, tmp_path / "c.csv")
    side = yaml.safe_load(path.with_suffix(".yaml").read_text())
    assert side["sensors"] == sensor_block(case)
    warned = [w for w in read_log(path).warnings if "field sensors." in w]
    if variant == "wrong":
        # each figure the data show is named with both values (the linear encoder is not
        # measured on a log this short and still)
        assert any("encoder_counts_per_rev" in w and "the data show" in w for w in warned)
        assert any("torque_noise_rms" in w for w in warned)
    else:
        assert not [w for w in warned if "encoder_counts_per_rev" in w]


def test_scaled_moves_a_parameter_from_where_the_effect_has_no_trace():
    size = scaled("torque_constant", null_from="torque_constant")
    assert size({"torque_constant": 1.3}, 0.5, {"torque_constant": 1.0}) == {
        "torque_constant": pytest.approx(1.15)
    }
    assert scaled("coulomb_Nm")({"coulomb_Nm": 0.2, "x": 1}, 0.25, {}) == {
        "coulomb_Nm": pytest.approx(0.05),
        "x": 1,
    }


def test_the_ratio_study_covers_every_sized_effect_on_every_rig():
    cases = draw_ratio_cases(2026, reps=1)
    assert {c.mechanism for c in cases} == {"scott_russell", "kempe", "linear_axis", "rotary_axis"}
    sized = {n for n, e in EFFECTS.items() if e.stress is not None and e.stress.size is not None}
    assert {e for c in cases for e in c.effects} == sized
    assert all(c.options["duration_s"] == pytest.approx(SAMPLES * SAMPLE_S) for c in cases)
    assert all(c.options["torque_noise_Nm"] > 0 for c in cases)  # a drive's current is noisy
    assert all(c.sensors == "omitted" for c in cases)


@pytest.mark.parametrize("effect", ["coulomb", "inertia"])
def test_an_effect_is_sized_to_its_target_ratio_of_the_noise(effect):
    case = next(
        c
        for c in draw_ratio_cases(2026, reps=1)
        if c.mechanism == SCOTT_RUSSELL.name
        and effect in c.effects
        and c.study["target_ratio"] == 1.5
    )
    sized = calibrate(case)
    # measured again, independently of the calibration's own loop
    without = logged_torque(sized, {})
    noise = np.sqrt(np.mean((without - logged_torque(sized, {}, noise=False)) ** 2))
    trace = np.sqrt(np.mean((logged_torque(sized, sized.effects) - without) ** 2))
    assert sized.study["noise_rms"] == pytest.approx(noise)
    assert trace / noise == pytest.approx(sized.study["effect_to_noise"])
    assert abs(trace / noise / 1.5 - 1) <= RATIO_TOL
    assert math.isfinite(sized.study["effect_to_noise"])


def _ratio_outcome(effect, ratio, reached, found, mech="kempe"):
    study = {"target_ratio": ratio, "effect_to_noise": reached}
    case = Case(0, mech, "speed_step", {effect: {}}, {}, study=study)
    return Outcome(case, set(found), {}, False, "", 0.0)


def test_effect_to_noise_scoring_counts_found_exact_false_positives_and_off_target():
    outs = [
        _ratio_outcome("coulomb", 0.5, 0.52, []),
        _ratio_outcome("coulomb", 1.5, 1.49, ["coulomb"]),
        _ratio_outcome("coulomb", 1.5, 1.55, ["coulomb", "offset"]),
        _ratio_outcome("inertia", 3.0, 2.9, ["inertia"]),
        _ratio_outcome("inertia", 3.0, 0.0, []),  # never reached its target: left out
    ]
    t = effect_to_noise(outs)
    assert t["off_target"] == 1
    assert t["by_ratio"][1.5] == {
        "n": 2,
        "found": 1.0,
        "exact": 0.5,
        "with_false_positive": 0.5,
    }
    assert t["by_ratio"][0.5]["found"] == 0.0
    assert t["found_at_1_5_or_more"] == {"n": 3, "share": 1.0}
    assert t["by_effect"]["inertia"][3.0]["n"] == 1
    # the main score's sensor and delay tables
    s = score(outs)
    assert s["by_sensors"]["omitted"]["n"] == 5
    assert s["delay_by_samples"]["0.5-1"]["n"] == 0


def _fitted_inertia_change(log) -> float:
    """The relative change to the declared inertia that a fit of the inertia's column alone
    makes on a log's torque channel (the samples the loop keeps)."""
    from designspace.identify.model.effects import EFFECTS
    from designspace.identify.model.nominal import nominal_context
    from designspace.identify.model.problem import Problem

    c = nominal_context(log)
    prob = Problem([c], "torque")
    eff = EFFECTS["inertia"]
    coef = prob.fit(prob.columns(eff, None), np.zeros_like(prob.y))
    return float(eff.prior_change(eff.to_params(coef, None, c), c))


def test_a_clean_speed_step_with_nothing_injected_shows_no_inertia_change(tmp_path):
    """Stress case 150 (seed 2026): a Kempe speed step with nothing injected and a noise-free
    torque channel. The loop used to see an inertia 0.5 % above the declared one: the
    sample-wise friction sign put the Coulomb step up to half a sample off at each reversal,
    where a speed step's acceleration peaks. With the sign placed between samples
    (``nominal.reversal_sign``) nothing is found and the inertia fitted is within a tenth of a
    per cent of the declared one, with the abrupt reversals kept (``nominal.abrupt_reversals``)."""
    from designspace.identify.methods.loop import identify_logs
    from designspace.identify.results.report import contract_json

    case = draw_cases(360, 2026)[150]
    assert case.mechanism == "kempe" and case.experiment == "speed_step" and not case.effects
    case = replace(case, options={**case.options, "torque_noise_Nm": 0.0}, sensors="omitted")
    log = read_log(simulate_case(case, tmp_path / "c.csv"))
    js = contract_json(identify_logs([log]))
    assert js["effects_added"] == []
    assert abs(_fitted_inertia_change(log)) < 0.001


def test_an_inertia_one_per_cent_off_the_declared_one_is_corrected_with_its_evidence(tmp_path):
    """An inertia 1 % above the declared one on the same clean Kempe speed step: the data
    contradict the declaration (it used to be refused as within a 2 % tolerance, and its
    signature then went to a Stribeck curve on the Scott-Russell rig), so the loop corrects it."""
    from designspace.identify.methods.loop import identify_logs
    from designspace.identify.model.nominal import nominal_context, reflected_inertia_kg_m2
    from designspace.identify.results.report import contract_json

    case = draw_cases(360, 2026)[150]
    case = replace(case, options={**case.options, "torque_noise_Nm": 0.0}, sensors="omitted")
    j = reflected_inertia_kg_m2(nominal_context(read_log(simulate_case(case, tmp_path / "a.csv"))))
    case = replace(case, effects={"inertia": {"inertia_extra_kg_m2": 0.01 * j}})
    js = contract_json(identify_logs([read_log(simulate_case(case, tmp_path / "b.csv"))]))
    assert [e["effect"] for e in js["effects_added"]] == ["inertia"]
    extra = js["effects_added"][0]["params"]["inertia_extra_kg_m2"]
    assert extra == pytest.approx(0.01 * j, rel=0.1)
    # the correction is stated with the evidence
    said = re.search(
        r"corrects the declared value by ([+-][0-9.]+)%", js["effects_added"][0]["evidence"]
    )
    assert float(said.group(1)) == pytest.approx(1.0, abs=0.15)


def test_a_speed_steps_abrupt_reversals_are_kept_and_a_sines_slow_ones_left_out(tmp_path):
    """The torque channel leaves standstill out, not a speed step's reversal that passes zero
    within a sample: there its acceleration (the inertia's signature) peaks."""
    from designspace.identify.model.nominal import nominal_context, valid_mask

    step = draw_cases(360, 2026)[150]
    sine = replace(step, experiment="slow_sine", options={"duration_s": 10.0, "seed": 3})
    for case, kept in ((step, True), (sine, False)):
        c = nominal_context(read_log(simulate_case(case, tmp_path / f"{case.experiment}.csv")))
        m = valid_mask(c, "torque")
        crossings = np.flatnonzero(np.diff(np.sign(c.w_f)) != 0)
        crossings = crossings[(crossings > 2 * int(1 / c.dt)) & (crossings < len(c.t) - 100)]
        assert len(crossings) >= 2
        assert all(m[i] == kept for i in crossings), case.experiment


def test_the_same_log_gets_the_same_answer_whatever_its_sidecar_says_of_the_sensors(tmp_path):
    """The data's sensor figures are used, so omitting the block, declaring it or declaring it
    ten times off changes the warnings, never the effects found or their parameters."""
    from designspace.identify.methods.loop import identify_logs
    from designspace.identify.results.report import contract_json

    base = Case(
        2,
        SCOTT_RUSSELL.name,
        "slow_sine",
        {"coulomb": {"coulomb_Nm": 0.1}, "viscous": {"viscous_Nm_s_rad": 0.004}},
        {"duration_s": 8.0, "frequency_Hz": 0.4, "torque_noise_Nm": 0.005, "seed": 9},
    )
    answers = []
    for v in SENSOR_VARIANTS:
        path = simulate_case(replace(base, sensors=v), tmp_path / f"{v}.csv")
        js = contract_json(identify_logs([read_log(path)]))
        answers.append({e["effect"]: e["params"] for e in js["effects_added"]})
    assert set(answers[0]) == {"coulomb", "viscous"}
    assert answers[1] == answers[0] and answers[2] == answers[0]


def test_the_information_criterion_of_a_column_that_overflows_is_no_evidence():
    """A candidate whose column overflows on a log (a held-out error of inf) is no evidence and no
    crash: a rotor's speed-step case raised a math domain error in the criterion's logarithm."""
    from types import SimpleNamespace

    from designspace.identify.methods.base import _criterion

    prob = SimpleNamespace(n_eval=10_000, correlation_samples=41.0)
    assert _criterion(prob, 1.0, math.inf, 1) == 0.0
    assert _criterion(prob, math.inf, 1.0, 1) == 0.0
    assert _criterion(prob, 2.0, 1.0, 1) > 0


def test_the_torque_channels_smoothing_does_not_cross_a_standstill():
    """The common filter run within each stretch of motion and each standstill apart equals the
    filter run on each stretch by itself (at a stretch's ends its polynomial over the stretch's
    own first or last window); stretches shorter than the window stay raw."""
    from designspace.identify.model.nominal import SG_WINDOW, _sg, piecewise_sg, still_runs

    rng = np.random.default_rng(4)
    n, dt = 6000, 5e-4
    x = np.cumsum(rng.standard_normal(n))
    still = np.zeros(n, bool)
    for a in rng.integers(0, n, 25):
        still[a : a + rng.integers(3, 150)] = True
    got = piecewise_sg(x, dt, still_runs(still))
    edges = np.flatnonzero(np.diff(still.astype(int))) + 1
    for lo, hi in zip(np.r_[0, edges], np.r_[edges, n]):
        want = _sg(x[lo:hi], dt) if hi - lo >= SG_WINDOW else x[lo:hi]
        assert np.allclose(got[lo:hi], want, rtol=0, atol=1e-9 * np.max(np.abs(x)))


def test_a_sines_torque_channel_starts_at_the_stick_band_not_half_a_window_beyond(tmp_path):
    """Smoothed apart from the standstill, the motion's samples are valid from two samples past
    the standstill's edge: on a Kempe sine the valid speeds start within a few samples' change of
    the threshold, not the half window (20 samples, 2 rad/s on this sine) beyond it."""
    from designspace.identify.model.nominal import REVERSAL_SHARE, nominal_context, valid_mask

    case = Case(0, KEMPE.name, "slow_sine", {}, {"duration_s": 10.0, "frequency_Hz": 0.48})
    c = nominal_context(read_log(simulate_case(case, tmp_path / "k.csv")))
    m = valid_mask(c, "torque")
    slow = REVERSAL_SHARE * float(np.max(np.abs(c.w_f)))
    lowest = float(np.min(np.abs(c.w_f[m])))
    rise_per_sample = float(np.max(np.abs(np.diff(c.w_f))))
    assert slow < lowest <= slow + 3 * rise_per_sample


def test_each_stroke_is_left_out_around_its_reversals_by_its_own_peak_speed():
    """Strokes of 1, 10 and 100 rad/s: each sample's peak is its stroke's or a neighbour's,
    whichever is larger, and noise about zero (below the band) cuts no stroke."""
    from designspace.identify.model.nominal import stroke_peaks

    rng = np.random.default_rng(3)
    t = np.linspace(0, 1, 400, endpoint=False)
    arches = [a * np.sin(np.pi * t) * (-1) ** k for k, a in enumerate([1.0, 10.0, 100.0, 1.0])]
    w = np.concatenate(arches)
    zero = np.abs(w) < 0.05
    w[zero] += 0.01 * rng.standard_normal(np.count_nonzero(zero))  # sign flips about zero
    got = stroke_peaks(w, 0.05)
    want = np.repeat([10.0, 100.0, 100.0, 100.0], 400)
    inside = ~zero  # the band's samples belong to the stroke before them
    assert np.allclose(got[inside], want[inside], rtol=1e-3)
    assert set(np.round(np.unique(got[inside]), 1)) == {10.0, 100.0}


def test_a_chirps_slow_strokes_keep_the_speeds_a_stribeck_curve_falls_through(tmp_path):
    """The main draw's Scott-Russell chirp (0.38 Hz up, peak motor speed 271 rad/s at its fast
    end) with a Stribeck curve of 1.1 rad/s: 2 % of the whole log's peak left out every speed
    below 5.6 rad/s; by each stroke's own peak the valid speeds reach down to about the curve's
    speed at the slow strokes."""
    from designspace.identify.model.nominal import nominal_context, valid_mask

    case = draw_cases(360, 2026)[204]
    assert case.options["waveform"] == "chirp" and set(case.effects) == {"stribeck"}
    c = nominal_context(read_log(simulate_case(case, tmp_path / "c.csv")))
    w = np.abs(c.w_f)
    assert 0.02 * w.max() > 5.0
    assert np.min(w[valid_mask(c, "torque")]) < 1.5


def test_a_stribeck_curve_at_one_and_a_half_times_the_noise_on_a_sine_is_found(tmp_path):
    """The effect-to-noise study's Scott-Russell case the half-window widening hid (its curve
    lived in the 2 rad/s the widening left out): a Stribeck curve sized by simulation to 1.5
    times the noise, on a slow sine, the sidecar silent on its sensors."""
    from designspace.identify.methods.loop import identify_logs
    from designspace.identify.simulation.effect_to_noise import calibrate

    opts = {
        "duration_s": 5.0,
        "frequency_Hz": 0.66,
        "speed_noise_rad_s": 0.005,
        "torque_noise_Nm": 0.005,
        "seed": 5,
    }
    effect = {"stribeck": {"static_extra_Nm": 0.04, "stribeck_speed_rad_s": 2.0}}
    case = calibrate(
        Case(0, SCOTT_RUSSELL.name, "slow_sine", effect, opts, study={"target_ratio": 1.5})
    )
    assert case.study["effect_to_noise"] == pytest.approx(1.5, rel=0.1)
    diag = identify_logs([read_log(simulate_case(case, tmp_path / "s.csv"))])
    assert [f.effect for f in diag.effects_added] == ["stribeck"]


@pytest.mark.parametrize("index", [365, 422])
def test_a_narrow_stribeck_curve_between_a_speed_steps_samples_is_not_taken(tmp_path, index):
    """The main draw's linear-axis speed steps with a Coulomb level (and, in the second, a delay)
    and no Stribeck curve, sidecars silent on their sensors: a curve whose whole fall lies between
    the two samples of each abrupt reversal had been taken beside the Coulomb level, with a static
    level 17 to 52 times it. The valid samples must resolve a curve's fall."""
    from designspace.identify.methods.loop import identify_logs
    from designspace.identify.model.nominal import nominal_context
    from designspace.identify.model.problem import Problem
    from designspace.identify.model.stribeck import STRIBECK_BAND, stribeck_resolved

    case = draw_cases(360, 2026)[index]
    assert case.mechanism == LINEAR_AXIS.name and case.experiment == "speed_step"
    assert "coulomb" in case.effects and "stribeck" not in case.effects
    log = read_log(simulate_case(case, tmp_path / "c.csv"))
    diag = identify_logs([log])
    assert {f.effect for f in diag.effects_added} == set(case.effects)
    # the guard is what refuses it: the fall of a 1 mm/s curve has under a window of samples,
    # while a curve of 20 mm/s (the slow sines' size) is resolved
    prob = Problem([nominal_context(log)], "torque")
    w = np.abs(prob.ctxs[0].w_f[prob.mask])
    assert np.count_nonzero((w > STRIBECK_BAND[0] * 1e-3) & (w < STRIBECK_BAND[1] * 1e-3)) < 20
    assert not stribeck_resolved(prob, (1e-3, 2.0)) and stribeck_resolved(prob, (0.02, 2.0))
