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
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ...models.mechanisms import KEMPE, LINEAR_AXIS, SCOTT_RUSSELL, get_mechanism
from ..model.effects import EFFECTS, log_uniform
from .virtual_rig import LINEAR_AXIS_RIG, PAPER_DESIGN1_RIG, rig_drive, rig_plant

RIGS = {
    SCOTT_RUSSELL.name: dict(PAPER_DESIGN1_RIG),
    # Design 2's mechanism on the same rig: the nut drives the seat at a ratio of one
    KEMPE.name: {**PAPER_DESIGN1_RIG, "mechanism": KEMPE.name, "lever_length_m": 0.370},
    # an EMPS-like carriage on a screw, logged as a linear axis (position, force)
    LINEAR_AXIS.name: dict(LINEAR_AXIS_RIG),
}
SEAT_RIGS = (SCOTT_RUSSELL.name, KEMPE.name)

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


def pool(experiment: str, mechanism: str) -> list[str]:
    """The effects a case of ``experiment`` on ``mechanism`` may draw, in the library's order."""
    mech = get_mechanism(mechanism)
    out = []
    for e in EFFECTS.values():
        s = e.stress
        if s is None:
            continue
        on = s.axis_experiments if mech.axis_log else s.seat_experiments
        draw = s.axis if mech.axis_log else s.seat
        if experiment in on and draw is not None and (s.drawn_on or e.applies)(mech):
            out.append(e.name)
    return out


def _draw(name: str, rng, mechanism: str) -> dict:
    s = EFFECTS[name].stress
    return (s.axis if get_mechanism(mechanism).axis_log else s.seat)(rng)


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


def draw_cases(n: int = 300, seed: int = 2026, n_axis: int | None = None) -> list[Case]:
    """``n`` seeded cases on the two seat mechanisms, then ``n_axis`` (a fifth of ``n`` by
    default) on the linear axis, drawn from their own seeded stream so that adding axis cases
    leaves the seat cases as they were (see the module docstring)."""
    cases = _draw_seat_cases(n, seed)
    n_axis = n // 5 if n_axis is None else n_axis
    return cases + _draw_axis_cases(n_axis, seed + 1, start=len(cases))


def _draw_axis_cases(n: int, seed: int, start: int) -> list[Case]:
    """Cases on the EMPS-like linear axis: sine-type and speed-step experiments, 0 to 3
    effects, noise, drifts and 50 Hz lines in the axis's units."""
    rng = np.random.default_rng(seed)
    cases = []
    for i in range(n):
        exp = str(rng.choice(list(AXIS_EXPERIMENTS), p=[0.6, 0.4]))
        names = pool(exp, LINEAR_AXIS.name)
        k = int(rng.choice([0, 1, 2, 3], p=[0.15, 0.4, 0.3, 0.15]))
        chosen = list(rng.choice(names, size=min(k, len(names)), replace=False))
        effects = {str(e): _draw(str(e), rng, LINEAR_AXIS.name) for e in chosen}
        opts: dict[str, Any] = dict(AXIS_EXPERIMENTS[exp])
        if exp == "slow_sine":
            opts["frequency_Hz"] = log_uniform(rng, 0.1, 0.5)
            opts["waveform"] = str(rng.choice(["sine", "sine", "multisine", "chirp"]))
        opts["speed_noise_rad_s"] = float(rng.choice([2e-4, 5e-4, 1e-3]))  # m/s
        opts["torque_noise_Nm"] = float(rng.choice([0.0, 0.0, 0.2, 0.5]))  # N
        opts["seed"] = int(rng.integers(0, 2**31))
        disturbances: dict[str, dict[str, float]] = {}
        u = rng.random()
        if u < 0.12:
            sign = float(rng.choice([-1, 1]))
            disturbances["drift"] = {"torque_Nm_per_s": sign * log_uniform(rng, 0.3, 0.9)}  # N/s
        elif u < 0.18:
            disturbances["pickup"] = {
                "frequency_Hz": 50.0,
                "amplitude_Nm": log_uniform(rng, 1.0, 3.0),
            }
        _other_forms(effects, np.random.default_rng([seed, 7, i]), LINEAR_AXIS.name)
        cases.append(
            Case(
                start + i, LINEAR_AXIS.name, exp, effects, opts, disturbances, _alternative(effects)
            )
        )
    return cases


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
        effects = {str(e): _draw(str(e), rng, mech) for e in chosen}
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
        **case.options,
    )
