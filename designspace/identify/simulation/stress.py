"""A stress test that the loop was not written for: seeded random cases for the virtual rig.

Each case draws a mechanism (Scott-Russell or Kempe on the rig, or an EMPS-like linear axis), an
experiment and its excitation (sine, multi-sine or chirp for the sine-type experiments), 0 to 3
effects of the library with parameters across realistic ranges, some in forms other than the
library's, noise levels, and now and then something that no effect explains (a slow drift in
time, a 50 Hz line). Every effect-specific part is the effect's own (``Effect.stress``,
:class:`~..model.effects.StressDraw`): its draws on the seat rig and on an axis, the experiments
that may draw it, its other forms and what else counts as finding it; this module knows the
experiments, the rigs and the disturbances. :func:`~.stress_score.score` compares what the loop
reports with what was injected: per-effect recall and precision, exact effect sets, parameter
errors, and whether what nothing explains was flagged.

The benchmark ``benchmarks/bench_stress.py`` runs the cases and writes the figures.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from ...models.mechanisms import KEMPE, LINEAR_AXIS, ROTARY_AXIS, SCOTT_RUSSELL, get_mechanism
from ..data.contract import SENSOR_FIELDS
from ..model.effects import EFFECTS, log_uniform
from .virtual_rig import (
    AXIS_RUNS,
    ENCODER_COUNTS,
    LINEAR_AXIS_RIG,
    LINEAR_RESOLUTION_M,
    PAPER_DESIGN1_RIG,
    ROTARY_AXIS_RIG,
    rig_drive,
    rig_plant,
)

RIGS = {
    SCOTT_RUSSELL.name: dict(PAPER_DESIGN1_RIG),
    # Design 2's mechanism on the same rig: the nut drives the seat at a ratio of one
    KEMPE.name: {**PAPER_DESIGN1_RIG, "mechanism": KEMPE.name, "lever_length_m": 0.370},
    # an EMPS-like carriage on a screw, logged as a linear axis (position, force)
    LINEAR_AXIS.name: dict(LINEAR_AXIS_RIG),
    # a direct-drive servo rotor with its load, logged as a rotary axis (angle, torque)
    ROTARY_AXIS.name: dict(ROTARY_AXIS_RIG),
}
SEAT_RIGS = (SCOTT_RUSSELL.name, KEMPE.name)

# what a case's sidecar says of its sensors: nothing (as the contract allows), the rig's own
# figures, or each of them wrong by a factor of ten (the loop measures them and must warn)
SENSOR_VARIANTS = ("omitted", "declared", "wrong")
WRONG_FACTOR = 10.0

# an axis's noise and disturbance levels, in its units (a linear axis: m/s and N; a rotor: rad/s
# and N m)
AXIS_LEVELS = {
    LINEAR_AXIS.name: {
        "speed_noise": (2e-4, 5e-4, 1e-3),
        "torque_noise": (0.0, 0.0, 0.2, 0.5),
        "drift": (0.3, 0.9),
        "pickup": (1.0, 3.0),
    },
    ROTARY_AXIS.name: {
        "speed_noise": (0.002, 0.005, 0.01),
        "torque_noise": (0.0, 0.0, 0.005, 0.02),
        "drift": (0.003, 0.01),
        "pickup": (0.02, 0.06),
    },
}

# experiment -> simulation options drawn per case (the effects each can identify are the effects'
# own: ``Effect.stress``)
EXPERIMENTS = {
    "slow_sine": {"duration_s": 20.0, "frequency_Hz": (0.1, 0.5)},
    "speed_step": {"duration_s": 8.0},
    "spring": {"duration_s": 10.0, "frequency_Hz": 0.5},
    "locked": {"duration_s": 20.0},
    "presliding": {"duration_s": 40.0, "frequency_Hz": 0.05, "amplitude_rad": math.radians(2.0)},
}
EXPERIMENT_WEIGHTS = {
    "slow_sine": 0.45,
    "speed_step": 0.3,
    "spring": 0.08,
    "locked": 0.1,
    "presliding": 0.07,
}
# a linear axis's experiments: steps at one speed cannot tell viscous from Coulomb friction (the
# speed is +v or -v), so, as on the seat rig, viscous friction is left to the sine-type ones
AXIS_EXPERIMENTS = {"slow_sine": {"duration_s": 20.0}, "speed_step": {"duration_s": 8.0}}


def draw_of(stress, mech):
    """An effect's draw on a mechanism's rig: a seat rig's, a linear axis's or a rotor's."""
    if not mech.axis_log:
        return stress.seat
    return stress.rotor if mech.motor_angle_logged else stress.axis


def pool(experiment: str, mechanism: str) -> list[str]:
    """The effects a case of ``experiment`` on ``mechanism`` may draw, in the library's order."""
    mech = get_mechanism(mechanism)
    out = []
    for e in EFFECTS.values():
        s = e.stress
        if s is None:
            continue
        on = s.axis_experiments if mech.axis_log else s.seat_experiments
        if experiment in on and draw_of(s, mech) is not None and (s.drawn_on or e.applies)(mech):
            out.append(e.name)
    return out


def draw_effect(name: str, rng, mechanism: str) -> dict:
    """Parameters of effect ``name`` drawn for a case on ``mechanism``'s rig."""
    return draw_of(EFFECTS[name].stress, get_mechanism(mechanism))(rng)


@dataclass(frozen=True)
class Case:
    """One drawn case: what the virtual rig is asked to simulate and what the loop should find."""

    index: int
    mechanism: str
    experiment: str
    effects: Mapping[str, Mapping[str, float]]
    options: Mapping[str, Any]
    disturbances: Mapping[str, Mapping[str, float]] = field(default_factory=dict)  # no effect's
    alternative_forms: tuple[str, ...] = ()  # effects injected in another form than the library's
    sensors: str = "omitted"  # what the sidecar says of the sensors (SENSOR_VARIANTS)
    # the effect-to-noise study's figures (:mod:`.effect_to_noise`): target and measured ratio
    study: Mapping[str, float] = field(default_factory=dict)

    @property
    def expected(self) -> set[str]:
        return set(self.effects)

    @property
    def equivalent_sets(self) -> list[set[str]]:
        """The effect sets that count as the right answer: the injected set, and every set the
        injected effects' ``answers`` allow in its place (a joint friction of another shape
        answered by the library's position-dependent terms, a Stribeck curve below the Coulomb
        level by no Stribeck term, ...)."""
        out = [self.expected]
        for name in EFFECTS:
            s = EFFECTS[name].stress if name in self.effects else None
            alts = s.answers(self.effects[name]) if s is not None and s.answers else []
            if alts:
                out = [o - set(rm) | set(add) for o in out for rm, add in alts]
                out = [o for i, o in enumerate(out) if o not in out[:i]]
        return out

    @property
    def required(self) -> set[str]:
        """The injected effects that every right answer holds (what recall is counted on)."""
        return set.intersection(*self.equivalent_sets)

    def accepts(self, found) -> bool:
        return set(found) in self.equivalent_sets

    @property
    def allowed(self) -> set[str]:
        """Every effect that is part of a right answer (not a false positive when found)."""
        return set().union(*self.equivalent_sets)

    @property
    def unexplained(self) -> tuple[str, ...]:
        """The injected disturbances that no effect of the library explains."""
        return tuple(self.disturbances)


def draw_cases(
    n: int = 300, seed: int = 2026, n_axis: int | None = None, n_rotary: int | None = None
) -> list[Case]:
    """``n`` seeded cases on the two seat mechanisms, then ``n_axis`` (a fifth of ``n`` by
    default) on the linear axis and ``n_rotary`` (a tenth) on the rotary axis, each set drawn
    from its own seeded stream so that adding cases leaves the others as they were (see the
    module docstring). Each case's sidecar omits, declares or misdeclares its sensors, drawn
    from a stream of its own."""
    cases = _draw_seat_cases(n, seed)
    n_axis = n // 5 if n_axis is None else n_axis
    n_rotary = n // 10 if n_rotary is None else n_rotary
    cases += _draw_axis_cases(n_axis, seed + 1, len(cases), LINEAR_AXIS.name)
    cases += _draw_axis_cases(n_rotary, seed + 2, len(cases), ROTARY_AXIS.name)
    return [
        replace(c, sensors=str(np.random.default_rng([seed, 11, c.index]).choice(SENSOR_VARIANTS)))
        for c in cases
    ]


def _draw_axis_cases(n: int, seed: int, start: int, mechanism: str) -> list[Case]:
    """Cases on an axis (the EMPS-like linear axis or the servo rotor): sine-type and
    speed-step experiments, 0 to 3 effects, noise, drifts and 50 Hz lines in the axis's
    units."""
    rng = np.random.default_rng(seed)
    levels = AXIS_LEVELS[mechanism]
    cases = []
    for i in range(n):
        exp = str(rng.choice(list(AXIS_EXPERIMENTS), p=[0.6, 0.4]))
        names = pool(exp, mechanism)
        k = int(rng.choice([0, 1, 2, 3], p=[0.15, 0.4, 0.3, 0.15]))
        chosen = list(rng.choice(names, size=min(k, len(names)), replace=False))
        effects = {str(e): draw_effect(str(e), rng, mechanism) for e in chosen}
        opts: dict[str, Any] = dict(AXIS_EXPERIMENTS[exp])
        if exp == "slow_sine":
            opts["frequency_Hz"] = log_uniform(rng, 0.1, 0.5)
            opts["waveform"] = str(rng.choice(["sine", "sine", "multisine", "chirp"]))
        opts["speed_noise_rad_s"] = float(rng.choice(levels["speed_noise"]))
        opts["torque_noise_Nm"] = float(rng.choice(levels["torque_noise"]))
        opts["seed"] = int(rng.integers(0, 2**31))
        disturbances: dict[str, dict[str, float]] = {}
        u = rng.random()
        if u < 0.12:
            sign = float(rng.choice([-1, 1]))
            disturbances["drift"] = {"torque_Nm_per_s": sign * log_uniform(rng, *levels["drift"])}
        elif u < 0.18:
            disturbances["pickup"] = {
                "frequency_Hz": 50.0,
                "amplitude_Nm": log_uniform(rng, *levels["pickup"]),
            }
        _other_forms(effects, np.random.default_rng([seed, 7, i]), mechanism)
        cases.append(
            Case(start + i, mechanism, exp, effects, opts, disturbances, _alternative(effects))
        )
    return cases


def sensor_block(case: Case) -> dict[str, float] | None:
    """The ``sensors:`` block of a case's sidecar: None (omitted), the rig's own figures
    (encoder counts, the seat's linear encoder, the torque channel's added noise where there is
    any), or each of them a factor of ten off (up or down, from the case's own stream, kept
    within the contract's ranges)."""
    if case.sensors == "omitted":
        return None
    mech = get_mechanism(case.mechanism)
    counts = AXIS_RUNS[mech.name]["encoder_counts"] if mech.axis_log else ENCODER_COUNTS
    block = {"encoder_counts_per_rev": float(case.options.get("encoder_counts", counts))}
    if not mech.axis_log:
        block["seat_position_resolution_m"] = LINEAR_RESOLUTION_M
    if case.options.get("torque_noise_Nm", 0.0) > 0:
        block["torque_noise_rms"] = float(case.options["torque_noise_Nm"])
    if case.sensors == "wrong":
        rng = np.random.default_rng([case.index, 13])
        for key, v in block.items():
            lo, hi = SENSOR_FIELDS[key]
            f = WRONG_FACTOR if rng.random() < 0.5 else 1.0 / WRONG_FACTOR
            block[key] = v * f if lo <= v * f <= hi else v / f
    return block


def _other_forms(effects: dict, rng, mechanism: str) -> None:
    """Put some effects into forms other than the library's, each by its own ``other_form``
    (from the case's own stream, so that the draws of the others stay as they were), given the
    rig with every drawn effect injected (a Stribeck level below the Coulomb level needs it)."""
    forms = [n for n in EFFECTS if n in effects and EFFECTS[n].stress.other_form is not None]
    if not forms:
        return
    plant, _ = rig_plant(rig_drive(RIGS[mechanism]), effects)
    for name in forms:
        EFFECTS[name].stress.other_form(effects[name], rng, plant)


def _alternative(effects: Mapping[str, Mapping[str, Any]]) -> tuple[str, ...]:
    """The effects injected in another form than the library's (no parameter to compare)."""
    out = []
    for e, p in effects.items():
        s = EFFECTS[e].stress
        if s is not None and s.in_other_form is not None and s.in_other_form(p):
            out.append(e)
    return tuple(out)


def _draw_seat_cases(n: int, seed: int) -> list[Case]:
    rng = np.random.default_rng(seed)
    names = list(EXPERIMENT_WEIGHTS)
    weights = np.array([EXPERIMENT_WEIGHTS[k] for k in names])
    cases = []
    for i in range(n):
        mech = str(rng.choice(list(SEAT_RIGS)))
        exp = str(rng.choice(names, p=weights / weights.sum()))
        candidates = pool(exp, mech)
        k = int(rng.choice([0, 1, 2, 3], p=[0.15, 0.4, 0.3, 0.15]))
        chosen = (
            list(rng.choice(candidates, size=min(k, len(candidates)), replace=False))
            if candidates
            else []
        )
        effects = {str(e): draw_effect(str(e), rng, mech) for e in chosen}
        opts: dict[str, Any] = {}
        for key, v in EXPERIMENTS[exp].items():
            opts[key] = log_uniform(rng, *v) if isinstance(v, tuple) else v
        if exp == "slow_sine":
            opts["waveform"] = str(rng.choice(["sine", "sine", "multisine", "chirp"]))
        opts["speed_noise_rad_s"] = float(rng.choice([0.002, 0.005, 0.01]))
        opts["torque_noise_Nm"] = float(rng.choice([0.0, 0.0, 0.002, 0.005]))
        opts["seed"] = int(rng.integers(0, 2**31))
        disturbances: dict[str, dict[str, float]] = {}
        u = rng.random()
        if exp in ("slow_sine", "speed_step") and u < 0.12:
            sign = float(rng.choice([-1, 1]))
            disturbances["drift"] = {"torque_Nm_per_s": sign * log_uniform(rng, 0.002, 0.006)}
        elif exp in ("slow_sine", "speed_step") and u < 0.18:
            disturbances["pickup"] = {
                "frequency_Hz": 50.0,
                "amplitude_Nm": log_uniform(rng, 0.01, 0.03),
            }
        _other_forms(effects, np.random.default_rng([seed, 7, i]), mech)
        cases.append(Case(i, mech, exp, effects, opts, disturbances, _alternative(effects)))
    return cases


def simulate_case(case: Case, path) -> Any:
    """Write the case's log (CSV and sidecar) at ``path``; returns the CSV path."""
    from .virtual_rig import write_experiment

    return write_experiment(
        path,
        RIGS[case.mechanism],
        {**case.effects, **case.disturbances},
        experiment=case.experiment,
        description=f"stress case {case.index}",
        sensors=sensor_block(case),
        **case.options,
    )
