"""The true plant that the virtual rig simulates, as the effects see it.

The rig (:mod:`designspace.identify.simulation.virtual_rig`) starts from the declared hardware and
lets every injected effect change it through the effect's own ``rig`` term
(:attr:`~.effects.Effect.rig`): a quantity of the plant (an inertia, a torque gain, a lever length,
a drivetrain stiffness) or a term added to the friction level or to the load torque. The rig's
equations know the quantities and the kinds of term, never an effect.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol

SAMPLE_S = 0.5e-3  # the virtual rig's sample period [s] (its logs are at 2 kHz)


class RigKinematics(Protocol):
    """What a term may ask of the rig's kinematics: the seat height and its first two derivatives
    with respect to the motor angle, ``derivs(th) -> (y [m], y' [m/rad], y'' [m/rad^2])``."""

    def derivs(self, th: float) -> tuple[float, float, float]: ...


# a friction-level term: built once from the kinematics, then called each substep with the motor
# angle th [rad], speed w [rad/s] and the ratio y' [m/rad]; returns a Coulomb level [N m]
FrictionTerm = Callable[[RigKinematics], Callable[[float, float, float], float]]
# a load term: built once, then called each substep with the time t [s], the motor angle th [rad]
# and speed w [rad/s]; returns a torque the drive must overcome [N m]
LoadTerm = Callable[[RigKinematics], Callable[[float, float, float], float]]


@dataclass
class Plant:
    """Every physical quantity of the simulated rig (SI, motor side: torques [N m], angles
    [rad]); a linear axis runs through the same quantities with its position as the angle and its
    force as the torque."""

    drive_inertia_kg_m2: float
    torque_constant: float  # delivered torque per reference torque (the true K_m)
    seat_mass_kg: float
    carrier_mass_kg: float
    spring_stiffness_N_m: float
    spring_preload_N: float
    lever_length_m: float
    coulomb_Nm: float
    gravity_m_s2: float
    viscous_Nm_s_rad: float = 0.0
    presliding_stiffness_Nm_rad: float = 2.0e4  # the drivetrain's Dahl stiffness sigma0
    friction_form: str = "dahl"  # the presliding state model: dahl | lugre | maxwell
    bristle_damping_Nm_s_rad: float = 0.0  # LuGre's sigma1
    delay_s: float = 0.0  # dead time of the delivered torque
    hold: str = "zoh"  # the drive holds each reference over the sample (zoh) or ramps to it
    drivetrain_stiffness_N_m: float = 1e13  # nut-to-seat stiffness along the carrier
    backlash_m: float = 0.0  # nut-to-seat gap
    friction_terms: list[FrictionTerm] = field(default_factory=list)
    load_terms: list[LoadTerm] = field(default_factory=list)


FRICTION_FORMS = ("dahl", "lugre", "maxwell")
HOLDS = ("zoh", "ramp")


def declared_plant(declared: Mapping[str, Any], default_sigma0_Nm_rad: float) -> Plant:
    """The plant as declared (no effect injected): the rig's starting point."""
    return Plant(
        drive_inertia_kg_m2=float(declared["drive_inertia_kg_m2"]),
        torque_constant=float(declared["torque_constant"]),
        seat_mass_kg=float(declared["seat_mass_kg"]),
        carrier_mass_kg=float(declared["carrier_mass_kg"]),
        spring_stiffness_N_m=float(declared["spring_stiffness_N_m"]),
        spring_preload_N=float(declared["spring_preload_N"]),
        lever_length_m=float(declared["lever_length_m"]),
        coulomb_Nm=float(declared["coulomb_friction_Nm"]),
        gravity_m_s2=float(declared["gravity_m_s2"]),
        presliding_stiffness_Nm_rad=float(default_sigma0_Nm_rad),
    )
