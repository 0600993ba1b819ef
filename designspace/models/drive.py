"""Ball-screw drive: motor torque and speed, reflected inertia, the Eq. 9 envelopes, friction.

``lead_m`` is the spindle pitch ``P_h``; the spindle ratio is ``i = 2 pi / P_h`` [rad/m].
``ratio`` is the mechanism transmission ratio ``F_seat / F_act`` (``tan(phi)`` or 1).
"""

from __future__ import annotations

import math

from . import _math as m


def spindle_ratio_rad_m(lead_m):
    """``i = 2 pi / P_h`` [rad/m] (paper: ``i = 1/P_h`` in revolutions)."""
    return 2 * math.pi / lead_m


def nut_travel_per_motor_angle_m(lead_m):
    """``k = P_h / 2 pi``: nut travel per radian of motor angle, the inverse of the spindle ratio
    [m/rad]."""
    return lead_m / (2 * math.pi)


def motor_speed_rad_s(actuator_speed_m_s, lead_m):
    """Eq. 7: ``omega = i v_act`` [rad/s]."""
    return actuator_speed_m_s * spindle_ratio_rad_m(lead_m)


def motor_torque_Nm(actuator_force_N, lead_m, efficiency):
    """Eq. 8: ``M = F_act / (i eta)`` [N m] (motoring)."""
    return actuator_force_N / (spindle_ratio_rad_m(lead_m) * efficiency)


def actuator_force_N(motor_torque_Nm, lead_m, efficiency):
    """Inverse of Eq. 8: ``F_act = M i eta`` [N]."""
    return motor_torque_Nm * spindle_ratio_rad_m(lead_m) * efficiency


def drive_inertia_kg_m2(motor_inertia_kg_m2, coupling_inertia_kg_m2, screw_inertia_kg_m2):
    """``J_tot = J_mot + J_coup + J_spind`` at the motor shaft [kg m^2] (Eq. 9)."""
    return motor_inertia_kg_m2 + coupling_inertia_kg_m2 + screw_inertia_kg_m2


def actuator_side_mass_kg(carrier_mass_kg, drive_inertia_kg_m2, lead_m):
    """Mass equivalent at the nut: ``m_mech + J_tot i^2`` [kg]."""
    return carrier_mass_kg + drive_inertia_kg_m2 * spindle_ratio_rad_m(lead_m) ** 2


def reflected_mass_at_seat_kg(ratio, carrier_mass_kg, drive_inertia_kg_m2, lead_m):
    """Actuator-side inertia referred to the seat: ``(m_mech + J_tot i^2) r^2`` (bracket of Eq. 9)
    [kg]."""
    return actuator_side_mass_kg(carrier_mass_kg, drive_inertia_kg_m2, lead_m) * ratio**2


def motor_side_inertia_kg_m2(ratio, drive_inertia_kg_m2, lead_m, carrier_mass_kg, seat_mass_kg):
    """Eq. 20: ``J_m' = J_tot + (P_h/2pi)^2 (m_H + m_sd / r^2)`` [kg m^2]."""
    return drive_inertia_kg_m2 + nut_travel_per_motor_angle_m(lead_m) ** 2 * (
        carrier_mass_kg + seat_mass_kg / ratio**2
    )


def seat_force_at_torque(
    motor_torque_Nm, ratio, lead_m, efficiency, seat_mass_kg, carrier_mass_kg, drive_inertia_kg_m2
):
    """Eq. 9 with ``F_seat = m_sd a_seat``: seat force [N] and acceleration [m/s^2] at a motor
    torque.

    ``F_seat = M i eta r - (m_mech + J_tot i^2) r^2 a_seat`` and ``a_seat = F_seat / m_sd`` give
    ``F_seat = M i eta r / (1 + (m_mech + J_tot i^2) r^2 / m_sd)``.
    """
    static = actuator_force_N(motor_torque_Nm, lead_m, efficiency) * ratio
    m2 = reflected_mass_at_seat_kg(ratio, carrier_mass_kg, drive_inertia_kg_m2, lead_m)
    force = static / (1 + m2 / seat_mass_kg)
    return force, force / seat_mass_kg


def friction_torque_estimate_Nm(
    max_torque_Nm, efficiency_spindle, efficiency_guide, efficiency_bearing, bearings_in_path=3
):
    """Eq. 13: ``M_fric = M_max (1 - eta_spin eta_guide eta_bear^n)`` [N m] (printed with n = 3)."""
    return max_torque_Nm * (
        1 - efficiency_spindle * efficiency_guide * efficiency_bearing**bearings_in_path
    )


def equivalent_bandwidth_Hz(delay_s, lag_s):
    """Current loop as one first-order lag ``T_ei = T_d + T_t`` (§6.2.1): bandwidth ``1/(2 pi
    T_ei)`` [Hz]."""
    return 1 / (2 * math.pi * (delay_s + lag_s))


def locked_stiffness(
    motor_angle_pp_rad,
    torque_ref_amplitude_Nm,
    torque_constant,
    lead_m,
    lock_deflection_m,
    lever_angle_rad,
    ratio=None,
):
    """§6.5.2 locked-seat test: actuator travel, net deformation, force (peak to peak) and
    stiffness.

    ``dx = phi P/2pi``; ``dx_net = dx - dy / r`` (``r = tan(phi_lev)`` for Scott-Russell);
    ``F = 2 K_m M_ref i`` (peak to peak, no efficiency in a quasi-static test); ``k = F / dx_net``.
    Returns ``(dx_m, dx_net_m, force_N, stiffness_N_m)``.
    """
    r = math.tan(lever_angle_rad) if ratio is None else ratio
    dx = motor_angle_pp_rad * nut_travel_per_motor_angle_m(lead_m)
    dx_net = dx - lock_deflection_m / r
    force = 2 * torque_constant * torque_ref_amplitude_Nm * spindle_ratio_rad_m(lead_m)
    return dx, dx_net, force, force / dx_net


def motor_torque_limit_Nm(
    speed_rad_s, max_torque_Nm, rated_torque_Nm, rated_speed_rad_s, max_speed_rad_s
):
    """Intermittent torque-speed limit of a servomotor [N m].

    The peak torque up to the rated speed, then a straight line down to the rated torque at the
    maximum speed (and on below it past the maximum speed). An approximation: the catalogues give
    the four corner values, not the curves (``catalog-facts.md`` §1, §8).
    """
    # a motor whose max speed is its rated speed: a vertical drop there
    span = m.fmax(max_speed_rad_s - rated_speed_rad_s, 1e-3 + 0 * max_speed_rad_s)
    slope = (max_torque_Nm - rated_torque_Nm) / span
    return m.fmin(
        max_torque_Nm + 0 * speed_rad_s,
        max_torque_Nm - slope * (m.fabs(speed_rad_s) - rated_speed_rad_s),
    )


def motor_torque_for_seat_load_Nm(
    seat_force_N, ratio, nut_accel_m_s2, lead_m, efficiency, carrier_mass_kg, drive_inertia_kg_m2
):
    """Eq. 9 solved for the torque: ``M = (F_seat / r + (m_mech + J_tot i^2) x'') / (i eta)`` [N m].

    ``x''`` is the nut acceleration along the direction in which the nut moves when the seat
    rises; the efficiency divides in both power directions (conservative).
    """
    i = spindle_ratio_rad_m(lead_m)
    return (
        seat_force_N / ratio
        + actuator_side_mass_kg(carrier_mass_kg, drive_inertia_kg_m2, lead_m) * nut_accel_m_s2
    ) / (i * efficiency)
