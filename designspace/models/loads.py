"""Lever loads (paper §3.4.2 Eq. 14-16, §4.4 Eq. 17) and the backlash estimate (§3.3.2)."""

from __future__ import annotations

from . import _math as m


def scott_russell_lever_loads_N(seat_force_max_N, actuator_force_max_N, lever_angle_min_rad):
    """Eq. 14-16: long-lever loads ``F1 = 0.5 F cos(phi)``, ``F2 = 0.5 F sin(phi)`` and the
    short-lever
    compression ``0.25 sqrt(F_act^2 + F_seat^2)`` [N]."""
    f1 = 0.5 * seat_force_max_N * m.cos(lever_angle_min_rad)
    f2 = 0.5 * seat_force_max_N * m.sin(lever_angle_min_rad)
    f_short = 0.25 * m.sqrt(actuator_force_max_N**2 + seat_force_max_N**2)
    return f1, f2, f_short


def kempe_lever_force_N(actuator_force_max_N, lever_angle_min_rad):
    """Eq. 17: ``F_lev = F_act / (2 sin(phi_min))`` [N]."""
    return actuator_force_max_N / (2 * m.sin(lever_angle_min_rad))


def backlash_m(clearances_m):
    """Worst-case lost motion: radial clearances of the joints in the power path, added [m]."""
    return sum(clearances_m)
