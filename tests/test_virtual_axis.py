"""The virtual rig's linear axis and its forms other than the library's: an axis log in the
linear-axis contract (position, force, a declared moving mass) that the loop reads as any axis
log, and presliding as LuGre or Maxwell-slip, and a drive that ramps across the sample."""

from __future__ import annotations

import numpy as np
import pytest

from designspace.identify.data.logs import read_log
from designspace.identify.methods.loop import identify_logs
from designspace.identify.results.report import contract_json
from designspace.identify.simulation.rig_physics import SAMPLE_S
from designspace.identify.simulation.virtual_rig import (
    LINEAR_AXIS_RIG,
    PAPER_DESIGN1_RIG,
    simulate_experiment,
    write_experiment,
)


def _found(path):
    js = contract_json(identify_logs([read_log(path)]))
    return {e["effect"]: e["params"] for e in js["effects_added"]}, js


def test_axis_log_follows_the_linear_axis_contract(tmp_path):
    p = write_experiment(
        tmp_path / "axis.csv", LINEAR_AXIS_RIG, {}, duration_s=4.0, frequency_Hz=0.5
    )
    header = p.read_text().splitlines()[0].split(",")
    assert header == ["time_s", "axis_position_m", "force_N", "axis_position_ref_m"]
    log = read_log(p)
    assert log.declared.mechanism == "linear_axis"
    assert log.declared.seat_mass_kg == LINEAR_AXIS_RIG["moving_mass_kg"]
    # the sine's amplitude is the axis's (0.1 m), not a seat stroke
    assert 0.08 < np.max(np.abs(log.data["motor_angle_rad"])) < 0.12


def test_axis_friction_found_in_newtons(tmp_path):
    effects = {"coulomb": {"coulomb_Nm": 15.0}, "viscous": {"viscous_Nm_s_rad": 150.0}}
    p = write_experiment(
        tmp_path / "cv.csv",
        LINEAR_AXIS_RIG,
        effects,
        duration_s=10.0,
        frequency_Hz=0.3,
        waveform="multisine",
        torque_noise_Nm=0.5,
        speed_noise_rad_s=5e-4,
    )
    found, js = _found(p)
    assert set(found) == {"coulomb", "viscous"}
    assert found["coulomb"]["total_coulomb_N"] == pytest.approx(15.0, rel=0.05)
    assert found["viscous"]["viscous_N_s_m"] == pytest.approx(150.0, rel=0.05)
    assert js["after"]["force_rms_N"] < 0.1 * js["before"]["force_rms_N"]


def test_axis_mass_and_a_slow_stribeck_curve(tmp_path):
    p = write_experiment(
        tmp_path / "m.csv",
        LINEAR_AXIS_RIG,
        {"inertia": {"inertia_extra_kg_m2": 12.0}},
        experiment="speed_step",
        duration_s=8.0,
        speed_noise_rad_s=5e-4,
    )
    found, _ = _found(p)
    assert set(found) == {"inertia"}
    assert found["inertia"]["moving_mass_kg"] == pytest.approx(102.0, rel=0.05)
    # a Stribeck speed of 10 mm/s, inside the grid that the axis's 1 m per rad gives
    p = write_experiment(
        tmp_path / "s.csv",
        LINEAR_AXIS_RIG,
        {
            "coulomb": {"coulomb_Nm": 10.0},
            "stribeck": {"static_extra_Nm": 8.0, "stribeck_speed_rad_s": 0.01},
        },
        duration_s=10.0,
        frequency_Hz=0.2,
        speed_noise_rad_s=5e-4,
    )
    found, _ = _found(p)
    assert set(found) == {"coulomb", "stribeck"}
    assert found["stribeck"]["stribeck_speed_rad_s"] == pytest.approx(0.01, rel=0.2)


@pytest.mark.parametrize("form", ["lugre", "maxwell"])
def test_presliding_in_other_forms_is_found_as_presliding(tmp_path, form):
    sigma0 = 30.0  # N m/rad
    extra = {"sigma1_Nm_s_rad": 0.15} if form == "lugre" else {}
    p = write_experiment(
        tmp_path / f"{form}.csv",
        PAPER_DESIGN1_RIG,
        {"presliding": {"sigma0_Nm_rad": sigma0, "form": form, **extra}},
        experiment="presliding",
        duration_s=40.0,
        frequency_Hz=0.05,
        amplitude_rad=np.radians(2.0),
    )
    found, _ = _found(p)
    assert set(found) == {"presliding"}


def test_maxwell_slip_stiffens_less_as_elements_let_go():
    """Closed form: four elements of a quarter of sigma0 each, slipping at 10-40 % of Fc: from a
    reversal the force rises with slope sigma0 until the first slips at 0.4 Fc/sigma0, and
    reaches the full Coulomb level at 1.6 Fc/sigma0. Seen in the torque a slow sine needs."""
    common = dict(
        experiment="presliding",
        duration_s=40.0,
        frequency_Hz=0.05,
        amplitude_rad=np.radians(2.0),
        speed_noise_rad_s=0.0,
    )
    dahl = simulate_experiment(PAPER_DESIGN1_RIG, {"presliding": {"sigma0_Nm_rad": 30.0}}, **common)
    mx = simulate_experiment(
        PAPER_DESIGN1_RIG, {"presliding": {"sigma0_Nm_rad": 30.0, "form": "maxwell"}}, **common
    )
    # the same Coulomb level far from the reversals, another shape near them
    t = dahl["time_s"]
    far = (t > 10) & (np.abs(np.cos(2 * np.pi * 0.05 * t)) > 0.9)
    assert np.median(np.abs(mx["torque_ref_Nm"][far])) == pytest.approx(
        np.median(np.abs(dahl["torque_ref_Nm"][far])), rel=0.05
    )
    assert np.max(np.abs(mx["torque_ref_Nm"] - dahl["torque_ref_Nm"])) > 0.005


def test_ramped_hold_adds_about_half_a_sample_of_delay(tmp_path):
    d = 1.5e-3
    found = {}
    for hold in ("zoh", "ramp"):
        p = write_experiment(
            tmp_path / f"{hold}.csv",
            PAPER_DESIGN1_RIG,
            {"delay": {"delay_s": d, "hold": hold}},
            experiment="speed_step",
            duration_s=8.0,
        )
        f, _ = _found(p)
        assert set(f) == {"delay"}
        found[hold] = f["delay"]["delay_s"]
    assert found["zoh"] == pytest.approx(d, abs=0.1e-3)
    assert 0.15 * SAMPLE_S < found["ramp"] - found["zoh"] < 0.8 * SAMPLE_S


def test_a_delay_found_early_is_sought_again_and_delays_every_effect(tmp_path):
    """Speed steps of a heavier axis with Coulomb friction and a drive that ramps across the
    sample: the delay enters before the Coulomb level, and without a second look at it (and with
    the delay applied to the nominal model's torque only) the fit left transients that the Coulomb
    level along the travel took. The delay found must also predict: ``validate`` on the same log
    gives identify's error."""
    from designspace.identify.results.validation import model_dict, validate_log

    effects = {
        "coulomb": {"coulomb_Nm": 16.0},
        "inertia": {"inertia_extra_kg_m2": 13.0},
        "delay": {"delay_s": 1.2e-3, "hold": "ramp"},
    }
    p = write_experiment(
        tmp_path / "steps.csv",
        LINEAR_AXIS_RIG,
        effects,
        experiment="speed_step",
        duration_s=8.0,
        speed_noise_rad_s=2e-4,
        seed=5,
    )
    found, _ = _found(p)
    assert set(found) == set(effects), sorted(found)
    assert found["coulomb"]["total_coulomb_N"] == pytest.approx(16.0, rel=0.03)
    assert found["inertia"]["inertia_extra_kg"] == pytest.approx(13.0, rel=0.03)
    # about half a sample more than the injected dead time: the ramp's own lag
    assert 1.2e-3 < found["delay"]["delay_s"] < 1.2e-3 + 0.8 * SAMPLE_S
    log = read_log(p)
    model = model_dict(identify_logs([log]))
    without = dict(model, effects=[e for e in model["effects"] if e["effect"] != "delay"])
    key = "force_rms_N"
    v = validate_log(log, model)
    after = v["relative_error_filtered_after"][key]
    before = v["relative_error_filtered_before"][key]
    after_without = validate_log(log, without)["relative_error_filtered_after"][key]
    assert after < 0.1 * before
    assert after < 0.7 * after_without, (after, after_without)


def test_a_line_between_two_bins_is_flagged_a_falling_spectrum_is_not(tmp_path):
    """A 50.2 Hz pickup (between two bins of the residual's spectrum) small beside the friction is
    flagged as a periodic component; the clean log of the same experiment is not flagged."""
    kw = dict(duration_s=20.0, frequency_Hz=0.2, torque_noise_Nm=0.002, seed=2)
    coulomb = {"coulomb": {"coulomb_Nm": 0.1}}
    clean = write_experiment(tmp_path / "clean.csv", PAPER_DESIGN1_RIG, coulomb, **kw)
    line = dict(coulomb, pickup={"frequency_Hz": 50.2, "amplitude_Nm": 0.015})
    hum = write_experiment(tmp_path / "hum.csv", PAPER_DESIGN1_RIG, line, **kw)
    _, js_clean = _found(clean)
    found, js_hum = _found(hum)
    assert not js_clean["unexplained_residual"], js_clean["residual_note"]
    assert js_hum["unexplained_residual"] and "50." in js_hum["residual_note"]
    assert set(found) == {"coulomb"}


def _free_rig(delay_s: float = 0.0):
    """Design 2's kinematics (a constant ratio) with nothing but inertia: no gravity, spring,
    friction or preload, so a held torque gives a constant acceleration ``K tau / M``."""
    from designspace.identify.model.plant import declared_plant
    from designspace.identify.simulation.rig_physics import Body, Kinematics, Substeps
    from designspace.identify.simulation.stress import RIGS
    from designspace.models.mechanisms import KEMPE

    declared = RIGS[KEMPE.name]
    plant = declared_plant(declared, 0.0)
    plant.gravity_m_s2 = plant.spring_stiffness_N_m = plant.spring_preload_N = 0.0
    plant.coulomb_Nm, plant.delay_s = 0.0, delay_s
    kin = Kinematics(declared, plant.lever_length_m)
    body = Body(plant, kin, locked=False)
    _, yp, _ = kin.derivs(0.0)
    mass = plant.drive_inertia_kg_m2 + plant.carrier_mass_kg * kin.k**2 + plant.seat_mass_kg * yp**2
    return Substeps(plant, kin, body, 8), plant.torque_constant / mass


def test_the_rig_integrates_a_held_torque_exactly():
    """From rest under a held torque the motor angle is ``alpha t^2 / 2`` at every sample (the
    drive holds its torque across the sample, and the integration holds the acceleration across
    each substep; the semi-implicit step led by half a substep, ``alpha t dt / 2``). Within
    1e-6: the kinematics' numerical derivative is good to about 1e-7; the semi-implicit step
    is 6e-4 off at the last sample."""
    steps, gain = _free_rig()
    tau, th, w = 0.05, 0.0, 0.0
    for n in range(1, 101):
        th, w, _ = steps.run(n * SAMPLE_S, th, w, tau)
        t = n * SAMPLE_S
        assert th == pytest.approx(0.5 * gain * tau * t**2, rel=1e-6)
        assert w == pytest.approx(gain * tau * t, rel=1e-6)


@pytest.mark.parametrize("delay_substeps", [0.3, 2.7, 16.0])
def test_a_dead_time_between_substeps_delays_the_torque_by_its_own_length(delay_substeps):
    """A delay that is no multiple of the integration step: the speed a held torque builds is
    ``alpha (t - d)`` once the torque has arrived, for the delay itself, not the nearest
    substep's."""
    d = delay_substeps * SAMPLE_S / 8
    steps, gain = _free_rig(d)
    tau, th, w = 0.5, 0.0, 0.0
    for n in range(1, 41):
        th, w, _ = steps.run(n * SAMPLE_S, th, w, tau)
        t = n * SAMPLE_S
        if t > d + SAMPLE_S / 8:
            # within 1e-6 (the kinematics' numerical derivative); the nearest whole substep
            # would be 1e-3 off
            assert w == pytest.approx(gain * tau * (t - d), rel=1e-6)


def test_delays_are_sought_from_a_twentieth_of_the_logs_sample_period():
    """The delay grid is in the log's own sample periods: from a twentieth of one, in steps of
    at most a third up to two, then to 6 ms; the first point is the grid's edge, so a delay at
    half a sample has grid points on both sides."""
    from types import SimpleNamespace

    from designspace.identify.model.effects import EFFECTS

    for dt in (5e-4, 1e-3, 1e-4):
        grid = np.array(EFFECTS["delay"].grid(SimpleNamespace(dt=dt)))
        assert grid[0] == pytest.approx(0.05 * dt) and grid[-1] == pytest.approx(6e-3)
        assert np.all(np.diff(grid) > 0)
        fine = grid[grid <= 2 * dt * (1 + 1e-9)]
        assert fine[-1] == pytest.approx(2 * dt) and np.all(fine[1:] / fine[:-1] < 1.34)
        assert np.count_nonzero(grid < 0.5 * dt) >= 2


@pytest.mark.parametrize(
    "index, samples",
    [(100187, 0.19), (100318, 0.53)],
    ids=["kempe-a-fifth-of-a-sample", "rotor-half-a-sample"],
)
def test_a_delay_at_about_twice_the_noise_is_found_from_a_fraction_of_a_sample(
    tmp_path, index, samples
):
    """The effect-to-noise study's speed-step delays, sized by simulation to about twice (Kempe)
    and three times (the rotor) the RMS the sensors' noise puts into the logged torque, sidecars
    silent on their sensors. Sought from half a sample, the first lay below the grid and the
    second had its optimum on the grid's first point, refused as an edge: neither was found."""
    from designspace.identify.simulation.effect_to_noise import calibrate, draw_ratio_cases
    from designspace.identify.simulation.stress import simulate_case

    (case,) = [c for c in draw_ratio_cases(2026, 2, 100000) if c.index == index]
    case = calibrate(case)
    want = case.effects["delay"]["delay_s"]
    assert set(case.effects) == {"delay"} and case.study["effect_to_noise"] > 1.5
    assert want / SAMPLE_S == pytest.approx(samples, abs=0.01)
    found, _ = _found(simulate_case(case, tmp_path / "c.csv"))
    assert set(found) == {"delay"}
    assert found["delay"]["delay_s"] == pytest.approx(want, rel=0.05)
