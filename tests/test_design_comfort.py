"""A design's own comfort: the seat with a real actuator (reflected mass, drivetrain mode, force
limit over the stroke, friction) against closed-form physics and the ideal-actuator covariance."""

import dataclasses
import math

import numpy as np
import pytest

from designspace.design.evaluate import evaluate, resolve
from designspace.design.paper import DESIGN1, DESIGN2
from designspace.design.schema import Requirements, load_design
from designspace.errors import ParameterError
from designspace.ride.actuator import ideal_actuator, plant_matrices, simulate_actuated
from designspace.ride.control import lqr_gain
from designspace.ride.model import RideParameters, ride_model
from designspace.ride.own_ride import (
    actuator_of,
    comfort_setting,
    design_comfort,
    ideal_comfort_covariance,
    seat_comfort,
)
from designspace.ride.scenarios import bump_scenario


def _frequencies_Hz(A):
    lam = np.linalg.eigvals(A)
    return np.sort(np.abs(lam[lam.imag > 0]) / (2 * math.pi))


def test_inerter_lowers_the_seat_mode_as_a_mass_on_the_stroke():
    # a body too heavy to move: the seat mode is sqrt(k_ss / (m_sd + b)) with b on the stroke
    p = RideParameters(body_mass_kg=1e9, pitch_inertia_kg_m2=1e12, seat_damping_N_s_m=0.0)
    for b in (0.0, 50.0, 300.0):
        f = _frequencies_Hz(ride_model(p.with_(actuator_mass_kg=b)).A)
        expected = math.sqrt(p.seat_stiffness_N_m / (p.seat_mass_kg + b)) / (2 * math.pi)
        assert np.min(np.abs(f - expected)) / expected < 1e-4


def _actuator(**kw):
    act = actuator_of(resolve(load_design(DESIGN1)))
    return dataclasses.replace(act, **kw)


def test_drivetrain_mode_is_the_two_mass_frequency_and_stiffening_makes_it_rigid():
    act = _actuator(damping_ratio=0.0)
    p = RideParameters(body_mass_kg=1e9, pitch_inertia_kg_m2=1e12)
    A, _, _ = plant_matrices(p, act)
    assert A.shape == (12, 12)
    # seat (m_sd) and actuator (m_a) on springs k_ss and k_d in series: the two-mass modes
    m1, m2, k1, k2 = p.seat_mass_kg, act.mass_kg, p.seat_stiffness_N_m, act.stiffness_N_m
    M = np.diag([m1, m2])
    Kmat = np.array([[k1 + k2, -k2], [-k2, k2]])
    w2 = np.linalg.eigvals(np.linalg.solve(M, Kmat))
    expected = np.sort(np.sqrt(w2.real)) / (2 * math.pi)
    f = _frequencies_Hz(A)
    for e in expected:
        assert np.min(np.abs(f - e)) / e < 1e-4
    # a very stiff drivetrain: the rigid model's modes stay (the drivetrain's leaves the band)
    stiff = dataclasses.replace(act, stiffness_N_m=act.stiffness_N_m * 1e6)
    rigid = dataclasses.replace(act, stiffness_N_m=math.inf)
    f_stiff, f_rigid = (
        _frequencies_Hz(plant_matrices(p, stiff)[0]),
        _frequencies_Hz(plant_matrices(p, rigid)[0]),
    )
    for e in f_rigid:
        assert np.min(np.abs(f_stiff - e)) / e < 1e-3


def test_force_never_exceeds_the_limit_and_a_weak_motor_saturates():
    setting = comfort_setting()
    weak = _actuator(max_torque_Nm=0.4, rated_torque_Nm=0.2)
    c = seat_comfort(weak, setting)
    for run in (c.road, c.bump):
        assert np.all(np.abs(run.force_N) <= run.limit_N + 1e-9)
    assert c.figures["saturation_fraction"] > 0.01
    strong = seat_comfort(_actuator(), setting)
    assert c.figures["bump_peak_seat_accel_m_s2"] > strong.figures["bump_peak_seat_accel_m_s2"]


def test_a_motor_past_its_maximum_speed_adds_nothing_in_the_direction_of_motion():
    slow = _actuator(rated_speed_rad_s=20.0, max_speed_rad_s=30.0)
    c = seat_comfort(slow, comfort_setting())
    run = c.bump
    over = np.abs(run.motor_speed_rad_s) > slow.max_speed_rad_s
    assert np.any(over)
    v = run.states[:, 11]  # the motor-side stroke velocity
    pushing = run.force_N * np.sign(v)
    assert np.all(pushing[over] <= 1e-9)


def test_fully_compensated_friction_rides_as_no_friction():
    setting = comfort_setting()
    rough = _actuator(friction_torque_Nm=0.3)
    smooth = seat_comfort(_actuator(friction_torque_Nm=0.0), setting)
    plain = seat_comfort(rough, setting)
    comp = seat_comfort(rough, dataclasses.replace(setting, friction_compensation=1.0))
    assert comp.figures["wk_rms_m_s2"] == pytest.approx(smooth.figures["wk_rms_m_s2"], rel=1e-9)
    # uncompensated Coulomb friction sticks the seat to the body: it rides worse
    assert plain.figures["wk_rms_m_s2"] > 1.5 * smooth.figures["wk_rms_m_s2"]


def test_comfort_converges_to_the_ideal_actuator_covariance():
    """As the limits widen and the reflected mass and friction go to zero, the design's comfort
    (time domain, with the limits and friction in the loop) approaches the ideal actuator's LQR
    covariance result on the stationary road."""
    setting = dataclasses.replace(comfort_setting(), duration_s=60.0)
    bound = ideal_comfort_covariance(setting)
    base = _actuator(friction_torque_Nm=0.2)
    errors = []
    for s in (1.0, 1e-2, 1e-6):
        act = dataclasses.replace(
            base,
            mass_kg=base.mass_kg * s,
            friction_torque_Nm=base.friction_torque_Nm * s,
            max_torque_Nm=base.max_torque_Nm / s,
            rated_torque_Nm=base.rated_torque_Nm / s,
            rated_speed_rad_s=base.rated_speed_rad_s / s,
            max_speed_rad_s=base.max_speed_rad_s / s,
        )
        errors.append(abs(seat_comfort(act, setting).figures["wk_rms_m_s2"] / bound - 1))
    assert errors[-1] < 0.02
    assert errors[0] > 5 * errors[-1]  # the real actuator was measurably apart


def test_ideal_actuator_matches_the_continuous_closed_loop_on_the_bump():
    from designspace.ride.scenarios import simulate

    p = RideParameters()
    K = lqr_gain(ride_model(p), 103.9)
    t, fr, rr = bump_scenario(p)
    ref = simulate(p, K, t, fr, rr)
    run = simulate_actuated(p, ideal_actuator(), K, t, fr, rr)
    peak = np.max(np.abs(ref["seat_accel_m_s2"]))
    # sampled (zero-order hold) against continuous feedback of the same gain: within 1 %
    assert np.max(np.abs(run.seat_accel_m_s2)) == pytest.approx(peak, rel=0.01)
    assert np.max(np.abs(run.stroke_m)) == pytest.approx(np.max(np.abs(ref["stroke_m"])), rel=0.01)


def test_design_duty_cycle_feeds_the_drive_checks():
    design = load_design(DESIGN2)
    c = design_comfort(resolve(design), comfort_setting())
    duty = c.duty_cycle()
    assert duty.time_series and duty.n == c.road.time_s.size + c.bump.time_s.size
    ev = evaluate(design, Requirements(), duty=duty)
    names = {ch.name for ch in ev.checks}
    assert any("rms" in n.lower() for n in names)
    # the delivered torque the loop reports is the force over the seat force per torque
    run = c.bump
    gain = c.actuator.force_per_torque(run.stroke_m)
    assert np.allclose(run.motor_torque_Nm * gain, run.force_N)


def test_bad_settings_are_refused():
    with pytest.raises(ParameterError, match="controller"):
        comfort_setting(controller="LQG")
    with pytest.raises(ParameterError, match="q"):
        comfort_setting(q=-1.0)
    with pytest.raises(ParameterError, match="friction_torque_Nm"):
        actuator_of(resolve(load_design(DESIGN1)), friction_torque_Nm=math.nan)


def test_design_ride_report_sections():
    """The generated document's sections run on the model and say what they found (the figures
    are the functions' own: the same calls as the tests above)."""
    from designspace.catalogs import load_catalogs
    from designspace.reporting.design_ride_report import calibration_section, study_section

    cats, req = load_catalogs(), Requirements()
    cal = "\n".join(calibration_section(cats, req))
    assert "before calibration" in cal and "after calibration" in cal and "coulomb" in cal
    study = "\n".join(study_section(cats, req, trials=12, seed=3))
    assert "## A study with the comfort objective" in study
    assert "Does a design the drive objectives rank lower ride better?" in study
    assert ("None does" in study) or ("such pairs" in study) or ("No feasible design" in study)
