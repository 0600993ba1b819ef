"""Road inputs: ISO 8608 roughness classes, cosine bumps, and stochastic profiles with bumps and
potholes."""

from __future__ import annotations

import math

import numpy as np
from scipy import signal

from ..errors import ParameterError

N0_CYCLES_M = 0.1  # ISO 8608 reference spatial frequency [cycles/m]
# ISO 8608 geometric-mean displacement PSD G_d(n0) for waviness w = 2 [m^3]
ISO8608_GD_N0 = {
    "A": 16e-6,
    "B": 64e-6,
    "C": 256e-6,
    "D": 1024e-6,
    "E": 4096e-6,
    "F": 16384e-6,
    "G": 65536e-6,
    "H": 262144e-6,
}


def iso8608_gd(road_class: str) -> float:
    try:
        return ISO8608_GD_N0[road_class.upper()]
    except (KeyError, AttributeError):
        raise ParameterError(
            f"unknown road class {road_class!r} (valid: {', '.join(ISO8608_GD_N0)})"
        ) from None


def road_velocity_intensity(road_class: str, speed_m_s: float) -> float:
    """Two-sided intensity ``W`` of the white road *velocity* (E[w(t) w(t+s)] = W delta(s)) [m^2/s].

    With ``G_d(n) = G_d(n0) (n/n0)^-2`` the temporal velocity PSD is white, one-sided
    ``(2 pi n0)^2 G_d(n0) v`` per Hz; the two-sided intensity is half of it.
    """
    if not speed_m_s > 0:
        raise ParameterError(f"speed_m_s must be positive (got {speed_m_s!r})")
    return 0.5 * (2 * math.pi * N0_CYCLES_M) ** 2 * iso8608_gd(road_class) * speed_m_s


def cosine_bump_profile(x_m, height_m: float, length_m: float, start_m: float = 0.0):
    """``h/2 (1 - cos(2 pi (x - x0)/l))`` on ``[x0, x0 + l]``, zero elsewhere [m]."""
    x = np.asarray(x_m, dtype=float) - start_m
    inside = (x >= 0) & (x <= length_m)
    return np.where(inside, 0.5 * height_m * (1 - np.cos(2 * np.pi * x / length_m)), 0.0)


def stochastic_profile(
    length_m: float,
    dx_m: float,
    road_class: str,
    seed: int = 0,
    n_min: float = 0.011,
    n_max: float = 2.83,
):
    """ISO 8608 profile by random-phase harmonic superposition over ``[n_min, n_max]`` cycles/m
    [m]."""
    gd = iso8608_gd(road_class)
    rng = np.random.default_rng(seed)
    x = np.arange(0.0, length_m, dx_m)
    dn = 1.0 / length_m
    n = np.arange(max(n_min, dn), n_max, dn)
    amp = np.sqrt(2 * gd * (n / N0_CYCLES_M) ** -2 * dn)
    phase = rng.uniform(0, 2 * np.pi, n.size)
    if not (n.size and x.size):
        return x, np.zeros_like(x)
    # the sum of the harmonics as a chirp z-transform: with n_i = n_0 + i dn and x_j = j dx,
    # z_j = Re(exp(2 pi i n_0 x_j) sum_i a_i exp(i phi_i) w^(i j)), w = exp(2 pi i dn dx)
    # (Bluestein's algorithm: FFTs instead of one cosine per harmonic and sample)
    c = amp * np.exp(1j * phase)
    w = np.exp(2j * np.pi * dn * dx_m)
    return x, (np.exp(2j * np.pi * n[0] * x) * signal.czt(c, x.size, w, 1.0)).real


def add_events(x_m, z_m, events):
    """Add cosine bumps (positive height) and potholes (negative height): ``[(start_m, length_m,
    height_m), ...]``."""
    z = np.array(z_m, dtype=float)
    for start, length, height in events:
        z += cosine_bump_profile(x_m, height, length, start)
    return z
