"""Levers as beams and struts: rectangular sections, nominal stress, Euler buckling, mass, and the
lightest section of a given shape that carries a lever's loads.

A lever is a solid rectangular bar of in-plane depth ``width_m`` (the bending height in the
mechanism's plane) and out-of-plane ``thickness_m``, pinned at its joints. Beam theory gives the
nominal stress ``|N|/A + |M|/W`` with ``W = t w^2 / 6`` and the Euler load of a pinned-pinned strut
``pi^2 E I_min / L^2`` with ``I_min = min(t w^3, w t^3) / 12``. It knows no notch: the stress
around a joint's bore, which an FEA shows, is this nominal stress times a stress-concentration
factor (about 2 to 3 for a pin hole in a bar, Peterson's charts), so an FEA peak exceeds the beam
figure by that much for the same section.
"""

from __future__ import annotations

import math

import numpy as np

from . import _math as m


def section_area_m2(width_m, thickness_m):
    """``A = w t`` [m^2]."""
    return width_m * thickness_m


def section_modulus_m3(width_m, thickness_m):
    """In-plane bending section modulus ``W = t w^2 / 6`` [m^3]."""
    return thickness_m * width_m**2 / 6


def weak_axis_inertia_m4(width_m, thickness_m):
    """The smaller second moment of area ``min(t w^3, w t^3) / 12`` [m^4] (buckling)."""
    return m.fmin(thickness_m * width_m**3, width_m * thickness_m**3) / 12


def nominal_stress_Pa(axial_N, moment_Nm, width_m, thickness_m):
    """Beam theory's largest nominal stress ``|N|/A + |M|/W`` [Pa]."""
    return m.fabs(axial_N) / section_area_m2(width_m, thickness_m) + m.fabs(
        moment_Nm
    ) / section_modulus_m3(width_m, thickness_m)


def inplane_inertia_m4(width_m, thickness_m):
    """The second moment of area for bending in the mechanism's plane ``t w^3 / 12`` [m^4]."""
    return thickness_m * width_m**3 / 12


def members_compliance_m_N(members: list[dict], sections: dict) -> object:
    """The levers' compliance [m/N] at the load whose member forces ``members`` give per newton
    (:meth:`Mechanism.lever_members` under a unit actuator force), by virtual work: twice the
    strain energy ``sum count (N^2 L / (E A) + M^2 L / (3 E I))``.

    The bending term takes the moment falling linearly from its largest value ``M`` to zero over
    each half of the member (the Scott-Russell long lever, bent about its middle joint by the
    force at its seat end). A member without a section (``sections`` has no entry) adds nothing:
    its stress check already fails for want of data.

    Parameters
    ----------
    members : list of dict
        ``name``, ``length_m``, ``axial_N``, ``moment_Nm`` and ``count`` per member, per newton.
    sections : dict
        ``name -> (width_m, thickness_m, youngs_modulus_Pa)``.
    """
    c = 0.0
    for mem in members:
        if mem["name"] not in sections:
            continue
        w, t, E = sections[mem["name"]]
        L = mem["length_m"]
        axial = mem["axial_N"] ** 2 * L / (E * section_area_m2(w, t))
        bending = mem["moment_Nm"] ** 2 * L / (3 * E * inplane_inertia_m4(w, t))
        c = c + mem["count"] * (axial + bending)
    return c


def euler_load_N(youngs_modulus_Pa, width_m, thickness_m, length_m):
    """Euler buckling load of a pinned-pinned strut ``pi^2 E I_min / L^2`` [N]."""
    return math.pi**2 * youngs_modulus_Pa * weak_axis_inertia_m4(width_m, thickness_m) / length_m**2


def lever_mass_kg(density_kg_m3, width_m, thickness_m, length_m, count=1):
    """Mass of ``count`` bars [kg] (joint bosses not counted)."""
    return count * density_kg_m3 * section_area_m2(width_m, thickness_m) * length_m


def sized_scale(
    axial_N,
    moment_Nm,
    compression_N,
    length_m,
    width_m,
    thickness_m,
    yield_Pa,
    youngs_modulus_Pa,
    safety_factor,
    min_thickness_m,
):
    """The smallest factor ``s`` by which a section's width and thickness are both scaled so that
    the bar carries its loads: nominal stress within ``yield / safety_factor``, compression within
    ``Euler load / safety_factor``, thickness at least ``min_thickness_m``.

    The stress condition ``sigma_a s^3 - (|N|/A0) s - |M|/W0 >= 0`` has one positive root (the
    cubic's other roots are negative or complex for positive coefficients); buckling scales with
    ``s^4``. Works on numbers and numpy arrays (a batch of load cases).

    Parameters
    ----------
    axial_N, moment_Nm, compression_N : float or array
        Axial force, bending moment and the compressive force for buckling [N, N m, N].
    length_m : float or array
        Pin-to-pin length [m].
    width_m, thickness_m : float
        The shape to scale (its aspect ratio is kept) [m].
    yield_Pa, youngs_modulus_Pa : float
        The material.
    safety_factor : float
        On yield and on the Euler load [1].
    min_thickness_m : float
        Manufacturing minimum [m].

    Returns
    -------
    float or array
        The scale factor [1].
    """
    sig_a = yield_Pa / safety_factor
    a0 = section_area_m2(width_m, thickness_m)
    w0 = section_modulus_m3(width_m, thickness_m)
    p = np.abs(np.asarray(axial_N, float)) / a0 / sig_a
    q = np.abs(np.asarray(moment_Nm, float)) / w0 / sig_a
    # s^3 - p s - q = 0: the real root by the cubic's trigonometric/hyperbolic form
    s_stress = _positive_cubic_root(p, q)
    i0 = weak_axis_inertia_m4(width_m, thickness_m)
    need = safety_factor * np.abs(np.asarray(compression_N, float)) * np.asarray(length_m) ** 2
    s_buckle = (need / (math.pi**2 * youngs_modulus_Pa * i0)) ** 0.25
    return np.maximum(np.maximum(s_stress, s_buckle), min_thickness_m / thickness_m)


def _positive_cubic_root(p, q):
    """The largest real root of ``s^3 - p s - q = 0`` for ``p, q >= 0`` (numpy, elementwise)."""
    p, q = np.broadcast_arrays(np.asarray(p, float), np.asarray(q, float))
    out = np.empty_like(p)
    disc = (q / 2) ** 2 - (p / 3) ** 3
    one = disc >= 0  # one real root (Cardano)
    r = np.sqrt(np.where(one, disc, 0.0))
    out[one] = (np.cbrt(q / 2 + r) + np.cbrt(q / 2 - r))[one]
    three = ~one  # three real roots: the largest, by the trigonometric form
    if np.any(three):
        pp, qq = p[three], q[three]
        rad = 2 * np.sqrt(pp / 3)
        arg = np.clip(3 * qq / (pp * rad), -1.0, 1.0)
        out[three] = rad * np.cos(np.arccos(arg) / 3)
    return out if out.ndim else float(out)


def _member(name, length_m, axial_N, moment_Nm, joint_load_N, count) -> dict:
    return {
        "name": name,
        "length_m": length_m,
        "axial_N": axial_N,
        "moment_Nm": moment_Nm,
        # the actuator pushes both ways: an axial force is a compression in one of them
        "compression_N": axial_N,
        "joint_load_N": joint_load_N,
        "count": count,
    }


def beam_and_strut_members(lever_length_m, loads: dict) -> list[dict]:
    """A long lever and a short one (the Scott-Russell, per side of its dual arrangement): the
    long lever (length ``L``) is a beam
    pinned at the carrier and the seat with the short lever's joint at its middle, so ``F1`` (across
    it at the seat end) bends it about that joint, ``M = F1 L / 2``, while ``F2`` acts along it;
    the short lever (``L/2``) is a pinned strut carrying Eq. 16's force.

    Parameters
    ----------
    lever_length_m : float or array
        ``L`` [m].
    loads : dict
        ``lever_load_F1_N``, ``lever_load_F2_N`` and ``short_lever_force_N`` (Eq. 14-16) [N].

    Returns
    -------
    list of dict
        ``name``, ``length_m``, ``axial_N``, ``moment_Nm``, ``compression_N``, ``joint_load_N``,
        ``count``.
    """
    f1, f2 = loads["lever_load_F1_N"], loads["lever_load_F2_N"]
    fs = loads["short_lever_force_N"]
    end = m.sqrt(f1**2 + f2**2)
    return [
        _member("long", lever_length_m, f2, f1 * lever_length_m / 2, m.fmax(end, fs), 2),
        _member("short", lever_length_m / 2, fs, 0.0 * fs, fs, 2),
    ]


def strut_set_members(lever_length_m, lever_force_N) -> list[dict]:
    """Diamond levers and outer levers, all two-force struts (the Kempe linkage): the diamond
    levers (``L/2``, four) and the outer Kempe levers (``L`` and ``L/2``, two each)
    as pinned two-force struts carrying Eq. 17's lever force, the load the paper gives its FEA of
    all of them (§4.4).

    Parameters
    ----------
    lever_length_m : float or array
        ``L_k`` [m].
    lever_force_N : float or array
        Eq. 17 [N].

    Returns
    -------
    list of dict
        As :func:`beam_and_strut_members`.
    """
    f, L = lever_force_N, lever_length_m
    return [
        _member("diamond", L / 2, f, 0.0 * f, f, 4),
        _member("outer_upper", L, f, 0.0 * f, f, 2),
        _member("outer_lower", L / 2, f, 0.0 * f, f, 2),
    ]


def joint_bearing_life_h(dynamic_load_N, joint_load_N, turn_rate_rad_s, weight_s):
    """ISO 281 basic rating life of a ball bearing that oscillates, in operating hours [h]:
    ``L10 = (C / P)^3 10^6`` revolutions, with ``P`` the cubic mean of the joint load weighted by
    the angle the joint turns through (each sample's ``|turn rate| x weight``), and the
    revolutions per hour from the total angle turned over the samples' time.

    An oscillating bearing turns through the same angle back and forth: ISO 281 counts it as
    revolutions by that angle over 2 pi. Below an amplitude of a few degrees (about twice the
    angle between balls) the formula no longer holds: the balls do not roll over each other's
    tracks and the raceways wear by false brinelling, which this life does not cover.

    Parameters
    ----------
    dynamic_load_N : float or array
        The bearing's basic dynamic load rating ``C`` [N] (an array of shape (N, 1): a batch).
    joint_load_N, turn_rate_rad_s : array
        Per sample (the last axis), the joint's radial load [N] and its turning rate [rad/s].
    weight_s : array
        The time each sample stands for [s].

    Returns
    -------
    float or array
        Hours (infinite for a joint that never turns or never carries a load).
    """
    w = np.asarray(weight_s, float)
    turn = np.abs(np.asarray(turn_rate_rad_s, float)) * w
    load = np.abs(np.asarray(joint_load_N, float))
    total = np.sum(turn, axis=-1, keepdims=turn.ndim > 1)
    cubed = np.sum(load**3 * turn, axis=-1, keepdims=turn.ndim > 1)
    with np.errstate(divide="ignore", invalid="ignore"):
        mean_load = np.where(total > 0, cubed / np.where(total > 0, total, 1.0), 0.0) ** (1 / 3)
        per_h = total / (2 * math.pi) / float(np.sum(w)) * 3600
        hours = (np.asarray(dynamic_load_N, float) / mean_load) ** 3 * 1e6 / per_h
    hours = np.where((total > 0) & (mean_load > 0), hours, math.inf)
    return float(hours) if np.ndim(hours) == 0 else hours
