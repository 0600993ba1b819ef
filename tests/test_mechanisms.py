"""Kinematics against closed-form physics: power balance, finite differences, round trips."""

import numpy as np
import pytest

from designspace.errors import ParameterError
from designspace.models import mechanisms as M

rng = np.random.default_rng(7)


@pytest.mark.parametrize("name", list(M.MECHANISMS))
def test_power_balance_over_stroke(name):
    """F_act v_act = F_seat v_seat at every point (the ratio is defined by power balance)."""
    mech = M.get_mechanism(name)
    L = 0.26 if name == "scott_russell" else 0.152
    y = np.linspace(0.3 * L, 0.95 * L, 101)
    v_seat = 0.5
    f_seat = 1000.0
    _, xd, _ = mech.nut_motion(y, v_seat, 0.0, L)
    f_act = f_seat / mech.ratio(y, L)
    np.testing.assert_allclose(f_act * np.abs(xd), f_seat * v_seat, rtol=1e-12)


@pytest.mark.parametrize("name", list(M.MECHANISMS))
def test_ratio_matches_finite_difference(name):
    mech = M.get_mechanism(name)
    L = 0.3
    y = np.linspace(0.05, 0.27, 50)
    h = 1e-7
    fd = np.abs(mech.nut_position(y + h, L) - mech.nut_position(y - h, L)) / (2 * h)
    np.testing.assert_allclose(mech.ratio(y, L), fd, rtol=1e-6)


def test_scott_russell_ratio_is_tan_phi():
    y = np.linspace(0.08, 0.16, 41)
    np.testing.assert_allclose(
        M.SCOTT_RUSSELL.ratio(y, 0.26), np.tan(M.SCOTT_RUSSELL.angle(y, 0.26)), rtol=1e-14
    )


def test_kempe_ratio_is_one_everywhere():
    y = np.linspace(0.01, 0.15, 200)
    for L in (0.152, 0.2, 1.0):
        np.testing.assert_array_equal(M.KEMPE.ratio(y, L), np.ones_like(y))
        _, xd, xdd = M.KEMPE.nut_motion(y, 0.37, -4.0, L)
        np.testing.assert_array_equal(xd, 0.37)
        np.testing.assert_array_equal(xdd, -4.0)


def test_nut_acceleration_matches_finite_difference_of_a_trajectory():
    """Exact x'' against a numerical second derivative of x(y(t)) for y(t) = y0 + A sin(w t)."""
    L, y0, A, w = 0.26, 0.12, 0.035, 9.0
    t = np.linspace(0.0, 1.0, 20001)
    y = y0 + A * np.sin(w * t)
    yd = A * w * np.cos(w * t)
    ydd = -A * w**2 * np.sin(w * t)
    x, xd, xdd = M.SCOTT_RUSSELL.nut_motion(y, yd, ydd, L)
    dt = t[1] - t[0]
    np.testing.assert_allclose(np.gradient(x, dt)[5:-5], xd[5:-5], atol=1e-6)
    np.testing.assert_allclose(np.gradient(np.gradient(x, dt), dt)[10:-10], xdd[10:-10], atol=1e-4)


def test_eq21_23_round_trip():
    """Seat motion from carrier travel (Eq. 21-23) inverts the nut motion from seat motion."""
    L = 0.26
    y = rng.uniform(0.08, 0.16, 200)
    yd = rng.uniform(-0.5, 0.5, 200)
    ydd = rng.uniform(-10, 10, 200)
    x, xd, xdd = M.SCOTT_RUSSELL.nut_motion(y, yd, ydd, L)
    z, zd, zdd = M.SCOTT_RUSSELL.seat_motion_from_carrier(L - x, -xd, -xdd, L)
    np.testing.assert_allclose(z, y, rtol=1e-12)
    np.testing.assert_allclose(zd, yd, atol=1e-12)
    np.testing.assert_allclose(zdd, ydd, atol=1e-9)


def test_unknown_mechanism_lists_valid_names():
    with pytest.raises(ParameterError, match="scott_russell, kempe"):
        M.get_mechanism("scissor")
