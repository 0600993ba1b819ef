"""Carrier-mechanism kinematics: Scott-Russell (Design 1) and Kempe (Design 2).

Notation (paper §3.1.1, §4.1, §6.3): seat joint height ``y`` [m] above the lower joint, lever
angle ``phi`` [rad] from the horizontal, spindle-nut position ``x`` [m] measured from the
lever's seat-side guide. The *transmission ratio* is ``r = |v_act / v_seat| = F_seat / F_act``
(power balance): ``tan(phi)`` for Scott-Russell, exactly 1 for Kempe with diamond levers.

All functions broadcast over numpy arrays and accept CasADi symbols.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from . import _math as m
from .errors import ParameterError


# ----------------------------------------------------------------------------- Scott-Russell
def scott_russell_angle(seat_height_m, lever_length_m):
    """Lever angle ``phi = asin(y / L_sr)`` (Eq. 3) [rad]."""
    return m.asin(seat_height_m / lever_length_m)


def scott_russell_nut_position(seat_height_m, lever_length_m):
    """Nut distance from the seat-side guide ``x = sqrt(L_sr^2 - y^2)`` (Eq. 3-4) [m]."""
    return m.sqrt(lever_length_m**2 - seat_height_m**2)


def scott_russell_ratio(seat_height_m, lever_length_m):
    """Transmission ratio ``|dx/dy| = y / x = tan(phi)`` (Eq. 5-6) [1]."""
    return seat_height_m / scott_russell_nut_position(seat_height_m, lever_length_m)


def scott_russell_nut_motion(seat_height_m, seat_speed_m_s, seat_accel_m_s2, lever_length_m):
    """Exact nut position, speed and acceleration for a given seat motion [m, m/s, m/s^2].

    ``x = sqrt(L^2 - y^2)``, ``x' = -y y'/x``, ``x'' = -(y'^2 + y y'')/x - y^2 y'^2 / x^3``.
    The nut moves towards the guide (x falls) as the seat rises.
    """
    y, yd, ydd = seat_height_m, seat_speed_m_s, seat_accel_m_s2
    x = scott_russell_nut_position(y, lever_length_m)
    xd = -y * yd / x
    xdd = -(yd**2 + y * ydd) / x - y**2 * yd**2 / x**3
    return x, xd, xdd


def scott_russell_seat_motion(carrier_travel_m, carrier_speed_m_s, carrier_accel_m_s2, lever_length_m):
    """Seat height, speed and acceleration from the carrier travel (Eq. 21-23) [m, m/s, m/s^2].

    ``x_H`` is the carrier (H-frame) travel measured from the position where the lever is
    horizontal, so ``x = L - x_H`` and ``z = sqrt(2 L x_H - x_H^2)``.
    """
    L, xh, xhd, xhdd = lever_length_m, carrier_travel_m, carrier_speed_m_s, carrier_accel_m_s2
    z = m.sqrt(2 * L * xh - xh**2)
    zd = (L - xh) * xhd / z
    zdd = ((L - xh) * xhdd - xhd**2) / z - ((L - xh) * xhd) ** 2 / z**3
    return z, zd, zdd


def scott_russell_footprint_m(seat_height_low_m, lever_length_m):
    """Length that the dual mechanism occupies: two levers at their flattest, ``2 x_low`` [m]."""
    return 2 * scott_russell_nut_position(seat_height_low_m, lever_length_m)


# ----------------------------------------------------------------------------- Kempe
def kempe_angle(seat_height_m, lever_length_m):
    """Lever angle of the Kempe outer ``L_k/2`` levers: ``y = 2 (L_k/2) sin(phi)`` (§4.1) [rad]."""
    return m.asin(seat_height_m / lever_length_m)


def kempe_nut_position(seat_height_m, lever_length_m):
    """Nut position: the diamond levers make the motor-nut joint distance equal ``y`` (§4.1) [m]."""
    return seat_height_m + 0 * lever_length_m


def kempe_ratio(seat_height_m, lever_length_m):
    """Transmission ratio: ``F_act = F tan(phi) = F_seat tan(phi)^-1 tan(phi) = F_seat`` -> 1 [1]."""
    return 1 + 0 * (seat_height_m + lever_length_m)


def kempe_nut_motion(seat_height_m, seat_speed_m_s, seat_accel_m_s2, lever_length_m):
    """Nut motion equals seat motion (constant ratio 1) [m, m/s, m/s^2]."""
    return kempe_nut_position(seat_height_m, lever_length_m), seat_speed_m_s + 0 * seat_height_m, seat_accel_m_s2 + 0 * seat_height_m


def kempe_footprint_m(seat_height_low_m, lever_length_m):
    """Length of the dual Kempe set: two outer ``L_k`` spans at the flattest angle, ``2 L_k cos(phi_low)`` [m]."""
    return 2 * lever_length_m * m.cos(kempe_angle(seat_height_low_m, lever_length_m))


# ----------------------------------------------------------------------------- registry
@dataclass(frozen=True)
class Mechanism:
    name: str
    label: str
    angle: Callable
    nut_position: Callable
    ratio: Callable
    nut_motion: Callable
    footprint: Callable


MECHANISMS: dict[str, Mechanism] = {
    "scott_russell": Mechanism(
        "scott_russell", "Scott-Russell (Design 1)", scott_russell_angle, scott_russell_nut_position,
        scott_russell_ratio, scott_russell_nut_motion, scott_russell_footprint_m,
    ),
    "kempe": Mechanism(
        "kempe", "Kempe with diamond levers (Design 2)", kempe_angle, kempe_nut_position,
        kempe_ratio, kempe_nut_motion, kempe_footprint_m,
    ),
}


def get_mechanism(name: str) -> Mechanism:
    try:
        return MECHANISMS[name]
    except KeyError:
        raise ParameterError(f"unknown mechanism {name!r} (valid: {', '.join(MECHANISMS)})") from None
