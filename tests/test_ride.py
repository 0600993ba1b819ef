"""Ride model against physics and independent methods (paper §2, Appendix A)."""

import json
import math

import numpy as np
import pytest
import yaml

from designspace.cli import main
from designspace.design.schema import load_requirements
from designspace.models.comfort import weighted_series, weighting_gain
from designspace.models.road import road_velocity_intensity
from designspace.reporting import figures
from designspace.ride import control, covariance, scenarios, tradeoff
from designspace.ride import model as ride


@pytest.fixture(scope="module")
def params():
    return ride.ride_parameters()


@pytest.fixture(scope="module")
def model(params):
    return ride.ride_model(params)


@pytest.fixture(scope="module")
def sweep(params):
    return tradeoff.comfort_tradeoff(params, "C")


W_C = road_velocity_intensity("C", 15.0)


def test_every_closed_loop_in_the_default_sweep_is_stable(sweep):
    assert (
        len(sweep[sweep.controller == "FAS"]) == 60 and len(sweep[sweep.controller == "FASr"]) == 60
    )
    assert sweep["stable"].all()


def test_default_sweep_spans_stiff_to_three_times_passive(sweep):
    pas_b1e3 = covariance.rms_frequency_domain(
        ride.ride_model(ride.ride_parameters(seat_damping_N_s_m=1e3)), np.zeros((1, 10)), W_C
    )
    fas = sweep[sweep.controller == "FAS"]
    assert fas["rms_stroke_m"].min() < pas_b1e3["stroke"]  # stiffer than the passive seat
    assert fas["rms_stroke_m"].max() > 3 * pas_b1e3["stroke"]


@pytest.mark.parametrize("q", [1e3, 10.0, 0.1])
def test_frequency_domain_matches_lyapunov_without_delay(model, q):
    K = control.lqr_gain(model, q)
    for corr in ("same", "none"):
        fd = covariance.rms_frequency_domain(model, K, W_C, corr)
        ly = covariance.rms_lyapunov(model, K, W_C, corr)
        for k in ("seat_accel", "stroke", "actuator_force", "stroke_velocity"):
            assert fd[k] == pytest.approx(ly[k], rel=5e-3), (corr, k)


def test_delay_changes_the_answer(model):
    K = control.lqr_gain(model, 10.0)
    d = covariance.rms_frequency_domain(model, K, W_C, "delay")["seat_accel"]
    s = covariance.rms_frequency_domain(model, K, W_C, "same")["seat_accel"]
    n = covariance.rms_frequency_domain(model, K, W_C, "none")["seat_accel"]
    assert len({round(d, 6), round(s, 6), round(n, 6)}) == 3


def _monte_carlo(params, K, W, duration_s=1500.0, seed=42):
    model = ride.ride_model(params)
    steps_per_delay = 37
    dt = params.delay_s / steps_per_delay
    Acl = model.A - model.B @ K
    Phi, Gam = ride.discretise(Acl, model.G, dt)
    n = int(duration_s / dt)
    rng = np.random.default_rng(seed)
    wf = rng.normal(0.0, math.sqrt(W / dt), n + steps_per_delay)
    wr = wf[:-steps_per_delay]  # rear = front delayed by exactly tau
    wf = wf[steps_per_delay:]
    X = np.empty((n, 10))
    x = np.zeros(10)
    for k in range(n):
        X[k] = x
        x = Phi @ x + Gam[:, 0] * wf[k] + Gam[:, 1] * wr[k]
    X = X[int(20 / dt) :]  # drop the start-up transient
    acc = X @ (model.C_acc - model.D_acc * K[0])
    return {
        "seat_accel": acc.std(),
        "stroke": X[:, ride.I_ZSS].std(),
        "actuator_force": (X @ K[0]).std(),
    }


@pytest.mark.parametrize("controller,q", [("FAS", 50.0), ("FASr", 500.0), ("PAS", None)])
def test_covariance_matches_seeded_monte_carlo(params, controller, q):
    p = params.with_(seat_damping_N_s_m=1e3) if controller == "PAS" else params
    K = control.controller_gain(p, controller, q)
    cov = covariance.rms_frequency_domain(ride.ride_model(p), K, W_C, "delay")
    mc = _monte_carlo(p, K, W_C)
    for k in ("seat_accel", "stroke"):
        assert mc[k] == pytest.approx(cov[k], rel=0.05), k


def test_fas_cost_never_above_fasr(model):
    F0 = None
    for q in np.geomspace(1e-2, 1e5, 15):
        Kr = control.reduced_gain(model, q, F0)
        F0 = Kr[0, [ride.I_ZSS, ride.I_VSEAT]]
        assert control.design_cost(model, control.lqr_gain(model, q), q) <= control.design_cost(
            model, Kr, q
        ) * (1 + 1e-6)


def test_fasr_gradient_optimum_beats_neighbours(model):
    from designspace.ride.control import _output_matrix_reduced

    Cy = _output_matrix_reduced()
    k_ss = model.params.seat_stiffness_N_m
    k_max, c_max = control.fasr_gain_bounds(model.params)
    checked = 0
    for q in (0.3, 30.0, 3e3):
        K = control.reduced_gain(model, q)
        F = K[0, [ride.I_ZSS, ride.I_VSEAT]]
        J0 = control.design_cost(model, K, q)
        for a, b in ((1.02, 1), (0.98, 1), (1, 1.02), (1, 0.98)):
            net, damp = (F[0] + k_ss) * a, F[1] * b
            if not (0.02 * k_ss <= net <= k_ss + k_max and 1.0 <= damp <= c_max):
                continue  # the neighbour lies outside the feasible box
            checked += 1
            assert J0 <= control.design_cost(model, np.array([[net - k_ss, damp]]) @ Cy, q) * (
                1 + 1e-9
            )
    assert checked >= 8


def test_fasr_gain_is_the_best_on_a_grid_over_its_box_without_a_warm_start(model):
    """The cost has several basins (a soft seat at low q; the stiffest, most damped gains the
    sampling allows at high q): the gain found from no warm start is no worse than the best point
    of a 24 x 24 grid over the box (from the isolated-seat guess alone it was 61 % worse at
    q = 1e5)."""
    from designspace.ride.control import _output_matrix_reduced

    Cy = _output_matrix_reduced()
    k_ss = model.params.seat_stiffness_N_m
    (n_lo, n_hi), (c_lo, c_hi) = control.fasr_gain_box(model.params)
    for q in (1e-2, 1.0, 3e3, 1e5):
        control.reduced_gain.cache_clear()
        found = control.design_cost(model, control.reduced_gain(model, q), q)
        grid = min(
            control.design_cost(model, np.array([[n - k_ss, c]]) @ Cy, q)
            for n in np.geomspace(n_lo, n_hi, 24)
            for c in np.geomspace(c_lo, c_hi, 24)
        )
        assert found <= grid * (1 + 1e-6), q


def test_fasr_gains_solved_together_equal_each_solved_alone(model):
    qs = [0.1, 30.0, 5e4]
    control.reduced_gain.cache_clear()
    together = control.reduced_gains(model, qs)
    control.reduced_gain.cache_clear()
    for q, K in zip(qs, together):
        np.testing.assert_allclose(control.reduced_gain(model, q), K, rtol=1e-6)


def test_passive_transmissibility_tends_to_one(params):
    model = ride.ride_model(params.with_(seat_damping_N_s_m=1e3))
    Acl, C = covariance._closed_loop(model, np.zeros((1, 10)))
    omega = np.array([1e-3, 1e-2])
    H = covariance._responses(Acl, C, model.G, omega)
    acc = H[covariance.OUTPUTS.index("seat_accel")]
    # road displacement z_r = w / (j w): seat displacement / road displacement = H_acc / (j w)
    T = (acc[0] + acc[1] * np.exp(-1j * omega * params.delay_s)) / (1j * omega)
    np.testing.assert_allclose(np.abs(T), 1.0, rtol=1e-4)


def test_ample_stroke_gives_large_comfort_gain(sweep, params):
    s = tradeoff.tradeoff_summary(sweep, params, "C")
    red = [r["reduction"] for r in s["fas_reduction_vs_best_passive"]]
    assert red == sorted(red) and red[-1] > 0.7
    assert s["fasr_over_fas_at_equal_stroke"]["median"] < 1.5


def test_iso2631_weightings_match_table_factors():
    # ISO 2631-1:1997 Table 3 (Wk) and the Wf table, one-third-octave centre frequencies
    f = np.array([0.5, 1.0, 2.0, 4.0, 6.3, 8.0, 16.0])
    np.testing.assert_allclose(
        weighting_gain("Wk", 2 * np.pi * f),
        [0.418, 0.482, 0.531, 0.967, 1.054, 1.036, 0.768],
        atol=2e-3,
    )
    np.testing.assert_allclose(
        weighting_gain("Wf", 2 * np.pi * np.array([0.1, 0.16, 0.25])),
        [0.695, 1.006, 0.854],
        atol=3e-3,
    )


def test_time_domain_weighting_matches_frequency_response():
    dt, f = 1e-3, 5.0
    t = np.arange(0, 20, dt)
    y = weighted_series("Wk", np.sin(2 * np.pi * f * t), dt)
    amp = np.sqrt(2) * y[len(t) // 2 :].std()
    assert amp == pytest.approx(weighting_gain("Wk", 2 * np.pi * f), rel=0.01)


def test_bump_simulation_panels(params):
    K = control.controller_gain(params, "FAS", 100.0)
    t, fr, rr = scenarios.bump_scenario(params)
    df = scenarios.simulate(params, K, t, fr, rr)
    for col in (
        "heave_accel_m_s2",
        "pitch_accel_rad_s2",
        "seat_accel_m_s2",
        "stroke_m",
        "actuator_force_N",
        "stroke_velocity_m_s",
        "ground_velocity_front_m_s",
        "road_front_m",
    ):
        assert col in df and np.isfinite(df[col]).all()
    # the rear wheel meets the bump one wheelbase later
    lag = t[np.argmax(rr > 1e-4)] - t[np.argmax(fr > 1e-4)]
    assert lag == pytest.approx(params.delay_s, abs=2e-3)
    assert abs(df["stroke_m"].iloc[-1]) < 0.2 * df["stroke_m"].abs().max()  # it settles
    fig = figures.scenario_figure({"FAS": df})
    assert len(fig.data) == 8
    # lengths in mm as everywhere in the app: the stroke panel's peak is the stroke's, times 1e3
    assert max(abs(v) for v in fig.data[3].y) == pytest.approx(1e3 * df["stroke_m"].abs().max())
    assert "[mm]" in fig.layout.annotations[3].text


def test_comfort_cli_json(capsys):
    assert (
        main(["comfort", "--json", "--n-q", "6", "--passive-damping", "500", "1000", "2000"]) == 0
    )
    out = json.loads(capsys.readouterr().out)
    pts = out["tradeoff"]
    assert {p["controller"] for p in pts} == {"PAS", "FAS", "FASr"}
    for p in pts:
        assert {
            "controller",
            "q",
            "seat_damping_N_s_m",
            "rms_stroke_m",
            "rms_seat_accel_m_s2",
        } <= set(p)
        assert (p["q"] is None) == (p["controller"] == "PAS")


def test_requirements_from_ride_round_trip(tmp_path):
    out = tmp_path / "req.yaml"
    assert main(["requirements", "--from-ride", "--duration-s", "5", "-o", str(out)]) == 0
    req = load_requirements(out)
    assert req.seat_force_rms_N is not None and 0 < req.seat_force_rms_N <= req.seat_force_N
    assert "ride: FAS" in req.source
    data = yaml.safe_load(out.read_text())
    assert data["stroke_m"] == pytest.approx(req.stroke_m)
    assert main(["evaluate", "designs/design1_scott_russell.yaml", "--requirements", str(out)]) == 0


@pytest.mark.parametrize(
    "args,expect",
    [
        (["comfort", "--seat-mass-kg", "-1"], "seat_mass_kg"),
        (["comfort", "--speed-m-s", "0"], "speed_m_s"),
        (["comfort", "--road-class", "Z"], "unknown road class 'Z'"),
        (["comfort", "--q", "0", "1"], "--q values must be positive"),
        (["requirements", "--from-ride", "--q", "-3"], "q must be positive"),
    ],
)
def test_bad_ride_input_one_line(capsys, args, expect):
    assert main(args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and expect in err[0], err


@pytest.mark.slow
def test_ride_report_is_current():
    from pathlib import Path

    from designspace.reporting.ride_report import ride_report_markdown

    doc = Path(__file__).resolve().parent.parent / "docs" / "ride.md"
    assert doc.read_text() == ride_report_markdown(), (
        "regenerate with: designspace ride-report --write-doc docs/ride.md"
    )


@pytest.mark.parametrize("q", [1e-1, 1e2, 1e4])
def test_lqr_gain_matches_python_control_dlqr(model, q):
    """FAS against an independent Riccati solver: python-control's dlqr with the cross term."""
    import control as ct

    Ad, Bd = ride.discrete_plant(model)
    Q, N, R = control._cost_matrices(model, q)
    K_ref, _, _ = ct.dlqr(Ad, Bd, Q, R, N)
    np.testing.assert_allclose(
        control.lqr_gain(model, q), K_ref, rtol=1e-6, atol=1e-9 * np.abs(K_ref).max()
    )


@pytest.mark.parametrize("controller", ["PAS", "FAS", "FASr"])
@pytest.mark.parametrize("correlation", covariance.CORRELATIONS)
def test_exact_covariance_matches_the_frequency_integral(params, controller, correlation):
    """The stationary covariance with the wheelbase delay and the ISO weightings as state spaces
    against the frequency-domain integral on its grid (an independent method; the grid ends at
    2e4 rad/s, which is the 1e-4 left), and against the Lyapunov equation where there is no delay
    (to 1e-7: modes against Schur forms)."""
    q = {"PAS": None, "FAS": 1e4, "FASr": 5e4}[controller]
    K = control.controller_gain(params, controller, q)
    m = ride.ride_model(params)
    omega = covariance.frequency_grid()
    grid = covariance.rms_frequency_domain(
        m, K, W_C, correlation, omega, {k: weighting_gain(k, omega) for k in ("Wk", "Wf")}
    )
    exact = covariance.rms_covariance(m, K, W_C, correlation, {"Wk": "Wk", "Wf": "Wf"})
    for k, v in grid.items():
        assert exact[k] == pytest.approx(v, rel=2e-4), k
    if correlation != "delay":
        for k, v in covariance.rms_lyapunov(m, K, W_C, correlation).items():
            assert exact[k] == pytest.approx(v, rel=1e-7), k


def test_weighting_state_space_has_the_weighting_gain():
    from designspace.models.comfort import weighting_ss

    omega = np.geomspace(0.01, 5000.0, 200)
    for name in ("Wk", "Wf"):
        A, B, C, D = weighting_ss(name)
        H = [(C @ np.linalg.solve(1j * w * np.eye(len(A)) - A, B) + D)[0, 0] for w in omega]
        np.testing.assert_allclose(np.abs(H), weighting_gain(name, omega), rtol=1e-9)


def test_modal_lyapunov_pair_matches_bartels_stewart(model):
    import scipy.linalg as sla

    K = control.controller_gain(model.params, "FASr", 5e4)
    A = model.A - model.B @ K
    lam, vec = np.linalg.eig(A)
    V, Q = model.G @ model.G.T, np.eye(10) + np.diag(np.arange(10.0))
    P, L = control._lyapunov_pair(A[None], lam[None], vec[None], V, Q[None])  # a stack of one
    P, L = P[0], L[0]
    np.testing.assert_allclose(P, sla.solve_continuous_lyapunov(A, -V), rtol=1e-7, atol=1e-14)
    np.testing.assert_allclose(L, sla.solve_continuous_lyapunov(A.T, -Q), rtol=1e-7, atol=1e-10)


def test_gains_are_kept_per_model_and_weight_and_are_the_same_at_any_speed():
    """A gain is computed once per model, weight and warm start: the cached one equals a fresh
    one, a caller cannot change the kept one, and the speed (the road's delay and intensity
    only) changes no gain."""
    slow, fast = ride.ride_parameters(speed_m_s=8.0), ride.ride_parameters(speed_m_s=30.0)
    control.reduced_gain.cache_clear()
    fresh = control.reduced_gain(ride.ride_model(slow), 5e4)
    kept = control.reduced_gain(ride.ride_model(fast), 5e4)
    np.testing.assert_array_equal(kept, fresh)
    kept[0, 0] = 1e9
    assert control.reduced_gain(ride.ride_model(slow), 5e4)[0, 0] == fresh[0, 0]
    other = ride.ride_parameters(seat_mass_kg=120.0)
    assert not np.allclose(control.reduced_gain(ride.ride_model(other), 5e4), fresh)
    control.lqr_gain.cache_clear()
    np.testing.assert_array_equal(
        control.lqr_gain(ride.ride_model(slow), 1e4), control.lqr_gain(ride.ride_model(fast), 1e4)
    )


@pytest.mark.parametrize("length_m, dx_m", [(300.0, 0.015), (307.55, 0.015), (123.4, 0.0137)])
def test_road_profile_is_the_sum_of_its_harmonics(length_m, dx_m):
    """The ISO 8608 profile (a chirp z-transform) against its definition, one cosine per
    harmonic and sample, with the same random phases."""
    from designspace.models import road

    x, z = road.stochastic_profile(length_m, dx_m, "C", seed=3)
    rng = np.random.default_rng(3)
    dn = 1.0 / length_m
    n = np.arange(max(0.011, dn), 2.83, dn)
    amp = np.sqrt(2 * road.iso8608_gd("C") * (n / road.N0_CYCLES_M) ** -2 * dn)
    phase = rng.uniform(0, 2 * np.pi, n.size)
    direct = sum(a * np.cos(2 * np.pi * f * x + p) for a, f, p in zip(amp, n, phase))
    np.testing.assert_allclose(z, direct, atol=1e-9 * np.max(np.abs(direct)))
