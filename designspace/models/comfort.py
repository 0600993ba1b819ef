"""Comfort measures: ISO 2631-1:1997 Annex A frequency weightings Wk (vertical comfort) and Wf
(motion sickness), weighted RMS from a spectrum or a time series, and the motion-sickness dose
value."""

from __future__ import annotations

import functools
import math

import numpy as np
from scipy import signal

# ISO 2631-1:1997 Table A.2: f1, f2 band limits; f3, f4, Q4 a-v transition; f5, Q5, f6, Q6 upward
# step.
WEIGHTINGS = {
    "Wk": dict(f1=0.4, f2=100.0, f3=12.5, f4=12.5, Q4=0.63, f5=2.37, Q5=0.91, f6=3.35, Q6=0.91),
    "Wf": dict(
        f1=0.08, f2=0.63, f3=math.inf, f4=0.25, Q4=0.86, f5=0.0625, Q5=0.80, f6=0.1, Q6=0.80
    ),
}


def weighting_tf(name: str):
    """(num, den) polynomials in s of the full weighting ``H_h H_l H_t H_s`` [1]."""
    num, den = np.array([1.0]), np.array([1.0])
    for n_, d_ in _sections(name):
        num, den = np.polymul(num, n_), np.polymul(den, d_)
    return num, den


def _sections(name: str):
    """The weighting's four second-order factors ``H_h, H_l, H_t, H_s`` as (num, den) in s."""
    if name not in WEIGHTINGS:
        raise ValueError(f"unknown weighting {name!r} (valid: {', '.join(WEIGHTINGS)})")
    c = WEIGHTINGS[name]
    w = {k: 2 * math.pi * c[k] for k in ("f1", "f2", "f3", "f4", "f5", "f6")}
    k = (w["f5"] / w["f6"]) ** 2
    return [
        ([1, 0, 0], [1, math.sqrt(2) * w["f1"], w["f1"] ** 2]),
        ([w["f2"] ** 2], [1, math.sqrt(2) * w["f2"], w["f2"] ** 2]),
        (
            [1.0] if math.isinf(w["f3"]) else [1 / w["f3"], 1],
            [1 / w["f4"] ** 2, 1 / (c["Q4"] * w["f4"]), 1],
        ),
        (
            [k / w["f5"] ** 2, k / (c["Q5"] * w["f5"]), k],
            [1 / w["f6"] ** 2, 1 / (c["Q6"] * w["f6"]), 1],
        ),
    ]


@functools.cache
def weighting_ss(name: str):
    """The weighting as a state space ``(A, B, C, D)``, its four second-order factors in series
    (well conditioned where the eighth-order polynomial is not; read-only arrays, computed once)
    [1]."""
    A, B, C, D = np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.ones((1, 1))
    for num, den in _sections(name):
        a, b, c, d = signal.tf2ss(num, den)
        n0, n1 = A.shape[0], a.shape[0]
        # the section after the chain so far: its input is the chain's output C x + D u
        A = np.block([[A, np.zeros((n0, n1))], [b @ C, a]])
        B = np.vstack([B, b @ D])
        C = np.hstack([d @ C, c])
        D = d @ D
    for x in (A, B, C, D):
        x.flags.writeable = False
    return A, B, C, D


def weighting_gain(name: str, omega_rad_s) -> np.ndarray:
    """|W(j omega)| [1]."""
    num, den = weighting_tf(name)
    s = 1j * np.asarray(omega_rad_s, dtype=float)
    return np.abs(np.polyval(num, s) / np.polyval(den, s))


def weighted_series(name: str, accel_m_s2, dt_s: float) -> np.ndarray:
    """Time-domain weighting of an acceleration series (bilinear transform, run as second-order
    sections: the eighth-order polynomial form loses digits at a 0.4 Hz corner sampled at kHz
    rates) [m/s^2]."""
    num, den = weighting_tf(name)
    z, p, k = signal.tf2zpk(num, den)
    sos = signal.zpk2sos(*signal.bilinear_zpk(z, p, k, fs=1 / dt_s))
    return signal.sosfilt(sos, np.asarray(accel_m_s2, dtype=float))


def msdv_m_s15(accel_wf_rms_m_s2: float, exposure_s: float) -> float:
    """Motion-sickness dose value for a stationary exposure: ``a_wf,rms sqrt(T)`` [m/s^1.5] (ISO
    2631-1 Annex D)."""
    return accel_wf_rms_m_s2 * math.sqrt(exposure_s)
