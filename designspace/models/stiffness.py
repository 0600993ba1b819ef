"""Drivetrain stiffness and the two-mass natural frequencies (paper §3.3.1, Eq. 12)."""

from __future__ import annotations

import math

from . import _math as m


def series_stiffness_N_m(*stiffnesses_N_m):
    """Springs in series: ``1 / sum(1/k_i)`` [N/m]."""
    return 1 / sum(1 / k for k in stiffnesses_N_m)


def drivetrain_stiffness_N_m(bearing_N_m, nut_N_m, screw_N_m, extra_compliance_m_N=0.0):
    """Support bearing, nut and screw in series, plus further compliance ``sum(1/k)`` (joints,
    levers) [N/m]."""
    return 1 / (1 / series_stiffness_N_m(bearing_N_m, nut_N_m, screw_N_m) + extra_compliance_m_N)


def screw_axial_stiffness_N_m(core_diameter_m, effective_length_m, youngs_modulus_Pa=210e9):
    """Axially loaded screw between nut and bearing: ``E pi d_core^2 / (4 L_eff)`` [N/m]."""
    return youngs_modulus_Pa * math.pi * core_diameter_m**2 / (4 * effective_length_m)


def two_mass_frequencies_Hz(k1_N_m, m1_kg, k2_N_m, m2_kg):
    """Eq. 12: constrained two-mass system, ``f = sqrt((B -/+ sqrt(B^2 - C)) / 2) / 2pi`` [Hz].

    ``B = k1/m1 + (k2/m2)(1 + m2/m1)``, ``C = 4 k1 k2 / (m1 m2)``. Returns (low, high).
    """
    B = k1_N_m / m1_kg + (k2_N_m / m2_kg) * (1 + m2_kg / m1_kg)
    C = 4 * k1_N_m * k2_N_m / (m1_kg * m2_kg)
    root = m.sqrt(B**2 - C)
    w2_high = (B + root) / 2
    # the low root as C / (4 w2_high): the same value without the cancellation in B - root
    low = m.sqrt(C / (4 * w2_high)) / (2 * math.pi)
    high = m.sqrt(w2_high) / (2 * math.pi)
    return low, high
