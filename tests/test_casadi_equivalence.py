"""The optimiser's path (CasADi symbols) and the evaluator's path (numpy) run the same equations."""

import casadi as ca
import numpy as np
import pytest

from designspace.design.evaluate import envelope, resolve

SYMBOLIC = [
    "lever_length_m",
    "seat_height_low_m",
    "seat_height_high_m",
    "lead_m",
    "efficiency",
    "max_torque_Nm",
    "rated_torque_Nm",
    "motor_inertia_kg_m2",
    "coupling_inertia_kg_m2",
    "screw_inertia_kg_m2",
    "seat_mass_kg",
    "carrier_mass_kg",
    "spring_rate_N_m",
    "bearing_stiffness_N_m",
    "nut_stiffness_N_m",
    "screw_core_diameter_m",
    "screw_free_length_min_m",
    "extra_compliance_m_N",
]
OUTPUTS = [
    "lever_angle_rad",
    "nut_position_m",
    "force_max_N",
    "force_rated_N",
    "accel_max_m_s2",
    "motor_torque_required_Nm",
    "motor_speed_required_rad_s",
    "nut_accel_required_m_s2",
    "drivetrain_stiffness_N_m",
    "frequency_low_Hz",
    "frequency_high_Hz",
]


@pytest.mark.parametrize("which", ["design1", "design2"])
def test_numpy_and_casadi_envelopes_agree(which, request, catalogs):
    base = resolve(request.getfixturevalue(which), catalogs).as_dict()
    syms = {k: ca.SX.sym(k) for k in SYMBOLIC}
    sym_p = {**base, **syms}
    env = envelope(sym_p)
    fn = ca.Function("env", [syms[k] for k in SYMBOLIC], [env[o] for o in OUTPUTS])
    rng = np.random.default_rng(11)
    for _ in range(25):
        p = dict(base)
        for k in SYMBOLIC:
            p[k] = base[k] * rng.uniform(0.85, 1.15)
        p["lever_length_m"] = max(p["lever_length_m"], 1.05 * p["seat_height_high_m"])
        ref = envelope(p)
        out = fn(*[p[k] for k in SYMBOLIC])
        for i, (name, val) in enumerate(zip(OUTPUTS, out)):
            np.testing.assert_allclose(
                np.asarray(val).ravel(),
                np.asarray(ref[name]).ravel(),
                rtol=1e-12,
                atol=0,
                err_msg=f"{name} {i}",
            )


def test_casadi_gradient_matches_finite_difference(design1, catalogs):
    """The optimiser will use CasADi's derivatives: check one against central differences."""
    base = resolve(design1, catalogs).as_dict()
    L = ca.SX.sym("L")
    env = envelope({**base, "lever_length_m": L})
    f = ca.Function("f", [L], [ca.mmin(env["force_max_N"])])
    df = ca.Function("df", [L], [ca.gradient(ca.mmin(env["force_max_N"]), L)])
    h = 1e-6
    fd = (float(f(0.27 + h)) - float(f(0.27 - h))) / (2 * h)
    assert float(df(0.27)) == pytest.approx(fd, rel=1e-5)


def test_batch_envelope_equals_single_evaluations(design1, catalogs):
    base = resolve(design1, catalogs).as_dict()
    Ls = np.array([0.24, 0.26, 0.3])[:, None]
    batch = envelope({**base, "lever_length_m": Ls})
    for i, L in enumerate(Ls.ravel()):
        single = envelope({**base, "lever_length_m": float(L)})
        np.testing.assert_allclose(batch["force_max_N"][i], single["force_max_N"], rtol=1e-14)
