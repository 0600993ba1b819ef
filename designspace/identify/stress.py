"""A stress test that the loop was not written for: seeded random cases for the virtual rig.

Each case draws a mechanism (Scott-Russell or Kempe on the rig), an experiment and its excitation
(sine, multi-sine or chirp for the sine-type experiments), 0 to 3 effects of the library with
parameters across realistic ranges (log-uniform), some in forms other than the library's (a
Stribeck curve with an exponent from 0.5 to 2 where the library has 2), noise levels, and now and
then something that no effect explains (a slow drift in time, a 50 Hz line). :func:`score` compares
what the loop reports with what was injected: per-effect recall and precision, exact effect sets,
parameter errors, and whether what nothing explains was flagged.

The benchmark ``benchmarks/bench_stress.py`` runs the cases and writes the figures.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..models.mechanisms import KEMPE, LINEAR_AXIS, SCOTT_RUSSELL
from .virtual_rig import LINEAR_AXIS_RIG, PAPER_DESIGN1_RIG

RIGS = {
    SCOTT_RUSSELL.name: dict(PAPER_DESIGN1_RIG),
    # Design 2's mechanism on the same rig: the nut drives the seat at a ratio of one
    KEMPE.name: {**PAPER_DESIGN1_RIG, "mechanism": KEMPE.name, "lever_length_m": 0.370},
    # an EMPS-like carriage on a screw, logged as a linear axis (position, force)
    LINEAR_AXIS.name: dict(LINEAR_AXIS_RIG),
}
SEAT_RIGS = (SCOTT_RUSSELL.name, KEMPE.name)

W_PER_100RPM = 100 * 2 * math.pi / 60


def _lu(rng, lo, hi):
    return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))


# effect -> (draw parameters, [(reported parameter, injected value from the drawn parameters)])
def _coulomb(rng):
    return {"coulomb_Nm": _lu(rng, 0.04, 0.2)}


def _viscous(rng):
    return {"viscous_Nm_s_rad": _lu(rng, 0.015, 0.06) / W_PER_100RPM}


def _stribeck(rng):
    p = {"static_extra_Nm": _lu(rng, 0.06, 0.15), "stribeck_speed_rad_s": _lu(rng, 1.0, 4.0)}
    if rng.random() < 0.5:
        p["exponent"] = float(rng.choice([0.5, 1.0, 1.5]))  # not the library's form
    return p


def _position_friction(rng):
    return {"seat_friction_N": _lu(rng, 12.0, 35.0)}


def _cogging(rng):
    return {
        "amplitude_Nm": _lu(rng, 0.025, 0.06),
        "periods_per_rev": int(rng.integers(4, 17)),
        "phase_rad": float(rng.uniform(0, 2 * math.pi)),
    }


def _torque_constant(rng):
    return {"K_m": float(rng.choice([_lu(rng, 0.75, 0.9), _lu(rng, 1.12, 1.35)]))}


def _inertia(rng):
    return {"inertia_extra_kg_m2": _lu(rng, 0.4e-4, 1.0e-4)}


def _payload(rng):
    return {"seat_payload_kg": _lu(rng, 4.0, 12.0)}


def _spring(rng):
    return {"stiffness_N_m": _lu(rng, 6000.0, 14000.0), "preload_N": _lu(rng, 30.0, 80.0)}


def _lever_length(rng):
    return {"lever_length_m": 0.260 * (1 + float(rng.choice([-1, 1])) * _lu(rng, 0.012, 0.04))}


def _backlash(rng):
    return {"backlash_m": _lu(rng, 0.07e-3, 0.2e-3)}


def _compliance(rng):
    return {"stiffness_N_m": _lu(rng, 3.0e6, 8.0e6)}


def _delay(rng):
    return {"delay_s": _lu(rng, 0.8e-3, 2.5e-3)}


def _presliding(rng):
    return {"sigma0_Nm_rad": _lu(rng, 0.3, 0.8) * 180 / math.pi}


# a linear axis's effects, in its own units (N, N s/m, m/s, kg): the simulator's parameter names
# stay those of the drive (the axis's position is its angle, its force its torque)
def _axis_coulomb(rng):
    return {"coulomb_Nm": _lu(rng, 5.0, 30.0)}


def _axis_viscous(rng):
    return {"viscous_Nm_s_rad": _lu(rng, 50.0, 250.0)}


def _axis_stribeck(rng):
    p = {"static_extra_Nm": _lu(rng, 6.0, 20.0), "stribeck_speed_rad_s": _lu(rng, 0.004, 0.02)}
    if rng.random() < 0.5:
        p["exponent"] = float(rng.choice([0.5, 1.0, 1.5]))
    return p


def _axis_inertia(rng):
    return {"inertia_extra_kg_m2": _lu(rng, 6.0, 20.0)}


AXIS_DRAW = {
    "coulomb": _axis_coulomb,
    "viscous": _axis_viscous,
    "stribeck": _axis_stribeck,
    "inertia": _axis_inertia,
    "delay": _delay,
}
AXIS_EXPERIMENTS = {
    "slow_sine": (("coulomb", "viscous", "stribeck"), {"duration_s": 20.0}),
    # steps at one speed cannot tell viscous from Coulomb friction (the speed is +v or -v): as on
    # the seat rig, viscous friction is left to the sine-type experiments
    "speed_step": (("inertia", "delay", "coulomb"), {"duration_s": 8.0}),
}


DRAW = {
    "coulomb": _coulomb,
    "viscous": _viscous,
    "stribeck": _stribeck,
    "position_friction": _position_friction,
    "cogging": _cogging,
    "torque_constant": _torque_constant,
    "inertia": _inertia,
    "payload": _payload,
    "spring": _spring,
    "lever_length": _lever_length,
    "backlash": _backlash,
    "compliance": _compliance,
    "delay": _delay,
    "presliding": _presliding,
}

# experiment -> (effects it can identify, simulation options drawn per case)
EXPERIMENTS = {
    "slow_sine": (
        ("coulomb", "viscous", "stribeck", "position_friction", "cogging", "lever_length"),
        {"duration_s": 20.0, "frequency_Hz": (0.1, 0.5)},
    ),
    "speed_step": (
        ("torque_constant", "inertia", "payload", "delay", "coulomb"),
        {"duration_s": 8.0},
    ),
    "spring": (("spring",), {"duration_s": 10.0, "frequency_Hz": 0.5}),
    "locked": (("backlash", "compliance"), {"duration_s": 20.0}),
    "presliding": (
        ("presliding",),
        {"duration_s": 40.0, "frequency_Hz": 0.05, "amplitude_rad": math.radians(2.0)},
    ),
}
EXPERIMENT_WEIGHTS = {
    "slow_sine": 0.45,
    "speed_step": 0.3,
    "spring": 0.08,
    "locked": 0.1,
    "presliding": 0.07,
}
# what a mechanism's kinematics cannot show: a ratio of one makes a position-dependent friction a
# Coulomb level and leaves nothing for the lever length to change
NOT_ON = {KEMPE.name: ("position_friction", "lever_length")}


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
        """The effect sets that count as the right answer: the injected set; for a joint
        friction of another shape along the travel than the library's (|y'|^p), the library's
        two position-dependent terms, position friction and the Coulomb level along the travel,
        alone or together in its place; for a Stribeck curve below the Coulomb level, no
        Stribeck term, with or without a viscous term and a changed Coulomb level."""
        out = [self.expected]
        if self.effects.get("position_friction", {}).get("shape_exponent", 1.0) != 1.0:
            rest = self.expected - {"position_friction"}
            out += [self.expected | {"travel_friction"}, rest | {"travel_friction"}]
        if self.effects.get("stribeck", {}).get("static_extra_Nm", 0.0) < 0:
            # a static level below the Coulomb level: the library's Stribeck term only falls with
            # speed, so the right answer is the rest, with or without the library's terms for a
            # friction that rises with speed (a viscous term, a Coulomb level changed from the
            # declared one)
            rise = ({"viscous"}, {"coulomb"}, {"viscous", "coulomb"})
            out = [o - {"stribeck"} | r for o in out for r in (set(), *rise)]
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
        pool = list(AXIS_EXPERIMENTS[exp][0])
        k = int(rng.choice([0, 1, 2, 3], p=[0.15, 0.4, 0.3, 0.15]))
        chosen = list(rng.choice(pool, size=min(k, len(pool)), replace=False))
        effects = {str(e): AXIS_DRAW[str(e)](rng) for e in chosen}
        opts: dict[str, Any] = dict(AXIS_EXPERIMENTS[exp][1])
        if exp == "slow_sine":
            opts["frequency_Hz"] = _lu(rng, 0.1, 0.5)
            opts["waveform"] = str(rng.choice(["sine", "sine", "multisine", "chirp"]))
        opts["speed_noise_rad_s"] = float(rng.choice([2e-4, 5e-4, 1e-3]))  # m/s
        opts["torque_noise_Nm"] = float(rng.choice([0.0, 0.0, 0.2, 0.5]))  # N
        opts["seed"] = int(rng.integers(0, 2**31))
        disturbances: dict[str, dict[str, float]] = {}
        u = rng.random()
        if u < 0.12:
            sign = float(rng.choice([-1, 1]))
            disturbances["drift"] = {"torque_Nm_per_s": sign * _lu(rng, 0.3, 0.9)}  # N/s
        elif u < 0.18:
            disturbances["pickup"] = {"frequency_Hz": 50.0, "amplitude_Nm": _lu(rng, 1.0, 3.0)}
        _other_forms(effects, np.random.default_rng([seed, 7, i]), LINEAR_AXIS.name)
        cases.append(
            Case(
                start + i, LINEAR_AXIS.name, exp, effects, opts, disturbances, _alternative(effects)
            )
        )
    return cases


def _declared_coulomb(mechanism: str) -> float:
    rig = RIGS[mechanism]
    return float(rig.get("coulomb_friction_Nm", rig.get("coulomb_friction_N", 0.0)))


def _other_forms(effects: dict, rng, mechanism: str) -> None:
    """Put some effects into forms other than the library's (from the case's own stream, so that
    the draws of the others stay as they were): presliding as LuGre or as Maxwell-slip elements
    (two thirds of the presliding cases), a delay whose drive ramps across the sample instead of
    holding it (half the delay cases), a joint friction that follows the ratio to another power
    (half the position-friction cases), a Stribeck curve whose static level lies below the
    Coulomb level, 30 to 70 % of it (a third of the Stribeck cases where there is a Coulomb
    level to lie below)."""
    if "presliding" in effects:
        u = rng.random()
        if u < 1 / 3:
            # bristle damping near critical for the drive's inertia (about 2e-4 kg m^2)
            s0 = effects["presliding"]["sigma0_Nm_rad"]
            effects["presliding"].update(form="lugre", sigma1_Nm_s_rad=2 * math.sqrt(s0 * 2e-4))
        elif u < 2 / 3:
            effects["presliding"]["form"] = "maxwell"
    if "delay" in effects and rng.random() < 0.5:
        effects["delay"]["hold"] = "ramp"
    if "position_friction" in effects and rng.random() < 0.5:
        effects["position_friction"]["shape_exponent"] = float(rng.choice([0.5, 2.0, 3.0]))
    level = _declared_coulomb(mechanism) + effects.get("coulomb", {}).get("coulomb_Nm", 0.0)
    if "stribeck" in effects and rng.random() < 1 / 3 and level > 0:
        # the friction rises from its static level to the Coulomb level as the speed grows
        effects["stribeck"]["static_extra_Nm"] = -float(rng.uniform(0.3, 0.7)) * level


def _alternative(effects: Mapping[str, Mapping[str, Any]]) -> tuple[str, ...]:
    """The effects injected in another form than the library's (no parameter to compare)."""
    out = []
    for e, p in effects.items():
        if (
            (e == "stribeck" and (p.get("exponent", 2.0) != 2.0 or p["static_extra_Nm"] < 0))
            or (e == "presliding" and p.get("form", "dahl") != "dahl")
            or (e == "delay" and p.get("hold", "zoh") != "zoh")
            or (e == "position_friction" and p.get("shape_exponent", 1.0) != 1.0)
        ):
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
        pool = [e for e in EXPERIMENTS[exp][0] if e not in NOT_ON.get(mech, ())]
        k = int(rng.choice([0, 1, 2, 3], p=[0.15, 0.4, 0.3, 0.15]))
        chosen = list(rng.choice(pool, size=min(k, len(pool)), replace=False)) if pool else []
        effects = {str(e): DRAW[str(e)](rng) for e in chosen}
        opts: dict[str, Any] = {}
        for key, v in EXPERIMENTS[exp][1].items():
            opts[key] = _lu(rng, *v) if isinstance(v, tuple) else v
        if exp == "slow_sine":
            opts["waveform"] = str(rng.choice(["sine", "sine", "multisine", "chirp"]))
        opts["speed_noise_rad_s"] = float(rng.choice([0.002, 0.005, 0.01]))
        opts["torque_noise_Nm"] = float(rng.choice([0.0, 0.0, 0.002, 0.005]))
        opts["seed"] = int(rng.integers(0, 2**31))
        disturbances: dict[str, dict[str, float]] = {}
        u = rng.random()
        if exp in ("slow_sine", "speed_step") and u < 0.12:
            sign = float(rng.choice([-1, 1]))
            disturbances["drift"] = {"torque_Nm_per_s": sign * _lu(rng, 0.002, 0.006)}
        elif exp in ("slow_sine", "speed_step") and u < 0.18:
            disturbances["pickup"] = {"frequency_Hz": 50.0, "amplitude_Nm": _lu(rng, 0.01, 0.03)}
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


def expected_params(case: Case) -> dict[str, dict[str, float]]:
    """What the loop should report for each injected effect, under the contract's names; effects
    injected in another form than the library's have no parameter to compare."""
    from .results import contract_names

    rig = RIGS[case.mechanism]
    out: dict[str, dict[str, float]] = {}
    declared_coulomb = _declared_coulomb(case.mechanism)
    for e, p in case.effects.items():
        if e in case.alternative_forms:
            continue
        if e == "coulomb":
            out[e] = {"total_coulomb_Nm": declared_coulomb + p["coulomb_Nm"]}
        elif e == "presliding":
            out[e] = {"sigma0_Nm_deg": p["sigma0_Nm_rad"] * math.pi / 180}
        elif e == "cogging":
            out[e] = {"amplitude_Nm": p["amplitude_Nm"], "periods_per_rev": p["periods_per_rev"]}
        elif e == "lever_length":
            out[e] = {"lever_length_change_m": p["lever_length_m"] - rig["lever_length_m"]}
        else:
            out[e] = {k: v for k, v in p.items() if k != "phase_rad"}
    _, _, names = contract_names(case.mechanism)  # a linear axis reports N, N s/m, kg
    return {e: names(v) for e, v in out.items()}


@dataclass
class Outcome:
    case: Case
    found: set[str]
    params: dict[str, dict[str, float]]
    unexplained: bool
    note: str
    seconds: float
    error: str = ""
    param_errors: dict[str, float] = field(default_factory=dict)
    ambiguous: dict[str, list[str]] = field(default_factory=dict)  # effect -> alternatives
    truth_ambiguous: dict[str, list[str]] = field(default_factory=dict)  # of the injected set

    @property
    def exact(self) -> bool:
        return not self.error and self.case.accepts(self.found)

    @property
    def covered(self) -> bool:
        """The injected set is one of the explanations the loop reported as equivalent: each
        effect found replaced by itself or by one of its reported alternatives."""
        if self.error:
            return False
        if self.exact:
            return True
        options = [
            [{e}] + [set(a.split("+")) for a in self.ambiguous.get(e, [])] for e in self.found
        ]
        return (
            any(set().union(*combo) == self.case.expected for combo in itertools.product(*options))
            if options
            else not self.case.expected
        )


def judge(case: Case, js: Mapping[str, Any], seconds: float) -> Outcome:
    """Compare the loop's contract JSON with the case."""
    found = {e["effect"] for e in js["effects_added"]}
    params = {e["effect"]: dict(e["params"]) for e in js["effects_added"]}
    if "lever_length" in params and "lever_length_m" in params["lever_length"]:
        params["lever_length"]["lever_length_change_m"] = (
            params["lever_length"]["lever_length_m"] - RIGS[case.mechanism]["lever_length_m"]
        )
    out = Outcome(
        case, found, params, bool(js["unexplained_residual"]), js["residual_note"], seconds
    )
    out.ambiguous = {
        e["effect"]: list(e["ambiguous_with"])
        for e in js["effects_added"]
        if e.get("ambiguous_with")
    }
    if case.accepts(found):
        for e, want in expected_params(case).items():
            for k, v in want.items():
                got = params.get(e, {}).get(k)
                if got is not None and v != 0:
                    out.param_errors[f"{e}.{k}"] = abs(got - v) / abs(v)
    return out


def truth_ambiguities(case: Case, log) -> dict[str, list[str]]:
    """Whether the injected set itself is ambiguous on its log, independently of what the loop
    selected: the injected effects are fitted (each nonlinear parameter by its own grid search)
    and the same swap test as the loop's (:func:`~.selection._ambiguities`) asks whether another
    candidate explains the log as well. A case with an answer here is not identifiable from
    its log alone."""
    from ..models.mechanisms import get_mechanism
    from .effects import EFFECTS
    from .nominal import nominal_context
    from .selection import Problem, _ambiguities, _applies, _best_nl

    lever = case.effects.get("lever_length", {}).get("lever_length_m")
    ctxs = [nominal_context(log, lever)]
    excluded = set(get_mechanism(log.declared.mechanism).excluded_effects)
    out: dict[str, list[str]] = {}
    for channel in ("position", "torque"):
        prob = Problem(ctxs, channel)
        if not prob.ctxs:
            continue
        pool = [
            e
            for e in EFFECTS.values()
            if e.channel == channel
            and e.name not in excluded
            and not e.nuisance
            and _applies(e, prob)
        ]
        injected = [e for e in pool if e.name in case.effects]
        truth = _fit_truth(prob, injected, lever)
        if not truth or any(e.nonlinear is not None and nl is None for e, nl in truth):
            continue
        zero = np.zeros_like(prob.y)
        tried = [
            (e, lever if e.name == "lever_length" else _best_nl(prob, e, None, zero))
            for e in pool
            if e.name not in case.effects
        ]
        tried = [(e, nl) for e, nl in tried if e.nonlinear is None or nl is not None]
        out.update(_ambiguities(prob, truth, tried))
        out.update(_undetectable(prob, truth))
    return out


def _fit_truth(prob, injected, lever):
    """The injected effects with their nonlinear parameters found on the training blocks, each
    with the other injected effects fitted alongside, twice round (alone, a Stribeck speed sought
    while the Coulomb level is unexplained lands on the grid's edge, and the case could not be
    judged at all)."""
    from .selection import _assemble, _best_nl

    known: dict[str, float | None] = {}
    for _ in range(2):
        for eff in injected:
            if eff.nonlinear is None:
                continue
            if eff.name == "lever_length":
                known[eff.name] = lever
                continue
            others = [(e, known.get(e.name)) for e in injected if e.name != eff.name]
            others = [(e, v) for e, v in others if e.nonlinear is None or v is not None]
            known[eff.name] = _best_nl(prob, eff, *_assemble(prob, others))
    return [(e, known.get(e.name) if e.nonlinear is not None else None) for e in injected]


def _undetectable(prob, truth) -> dict[str, list[str]]:
    """Injected effects that the log cannot show: left out of the injected set, the held-out
    error grows by less than the loop's acceptance thresholds (``MIN_GAIN`` of the squared error,
    half the sensor floor in RMS), say a Stribeck curve that lives below the speeds the log keeps
    (standstill and reversals are left out)."""
    from .selection import MIN_GAIN, _assemble

    n = prob.n_eval
    full = prob.cv_sse(*_assemble(prob, truth))
    out = {}
    for i, (eff, _nl) in enumerate(truth):
        rest = truth[:i] + truth[i + 1 :]
        without = prob.cv_sse(*_assemble(prob, rest))
        gain = 1 - full / without if without > 0 else 0.0
        drop = math.sqrt(without / n) - math.sqrt(full / n)
        if gain < MIN_GAIN or drop < 0.5 * prob.floor:
            out[eff.name] = ["(undetectable on this log)"]
    return out


def score(outcomes: Sequence[Outcome]) -> dict[str, Any]:
    """Confusion table per effect, exact-set accuracy, parameter errors and the flags."""
    ok = [o for o in outcomes if not o.error]
    names = sorted({e for o in ok for e in o.case.expected | o.found})
    table = {}
    for e in names:
        tp = sum(1 for o in ok if e in o.case.required and e in o.found)
        fn = sum(1 for o in ok if e in o.case.required and e not in o.found)
        fp = sum(1 for o in ok if e not in o.case.allowed and e in o.found)
        negatives = sum(1 for o in ok if e not in o.case.allowed)
        table[e] = {
            "injected": tp + fn,
            "found": tp,
            "missed": fn,
            "false_positives": fp,
            "recall": tp / (tp + fn) if tp + fn else None,
            "precision": tp / (tp + fp) if tp + fp else None,
            "false_positive_rate": fp / negatives if negatives else None,
        }
    exact = [o for o in ok if o.exact]
    # parameters are compared where every injected effect is in the library's form: with one in
    # another form, how correlated terms share the curve is the model's choice, not the truth's
    # (a Coulomb level takes part of a |y'|^0.5 joint friction)
    compared = [o for o in exact if not o.case.alternative_forms]
    errs = [v for o in compared for v in o.param_errors.values()]
    within = sum(1 for o in compared if all(v <= 0.10 for v in o.param_errors.values()))
    ambiguous = [o for o in ok if o.ambiguous]
    identifiable = [o for o in ok if not o.truth_ambiguous]
    not_identifiable = [o for o in ok if o.truth_ambiguous]
    undetectable = [o for o in not_identifiable if _only_undetectable(o)]
    swap_ambiguous = [o for o in not_identifiable if not _only_undetectable(o)]
    disturbed = [o for o in ok if o.case.unexplained]
    clean = [o for o in ok if not o.case.unexplained]
    return {
        "cases": len(outcomes),
        "errors": len(outcomes) - len(ok),
        "exact_sets": len(exact),
        "exact_share": len(exact) / len(ok) if ok else None,
        "exact_share_standard_forms": _share(
            [o for o in ok if not o.case.alternative_forms], lambda o: o.exact
        ),
        "identifiable_exact": _share(identifiable, lambda o: o.exact),
        "identifiable_exact_or_reported_ambiguous": _share(identifiable, lambda o: o.covered),
        "not_identifiable_reported_ambiguous_or_exact": _share(
            not_identifiable, lambda o: bool(o.ambiguous) or o.exact
        ),
        "not_identifiable_covered": _share(not_identifiable, lambda o: o.covered),
        # of those, the cases where another candidate explains the log as well (the swap test):
        # the loop should say so, or find the injected set
        "ambiguous_truth_reported_ambiguous_or_exact": _share(
            swap_ambiguous, lambda o: bool(o.ambiguous) or o.exact
        ),
        # and those where an injected effect leaves no trace the log can show: the loop should
        # find the rest, and not invent something in its place
        "undetectable_rest_exact": _share(
            undetectable, lambda o: o.found in (o.case.expected - _hidden(o), o.case.expected)
        ),
        "exact_or_reported_ambiguous": _share(ok, lambda o: o.covered),
        "wrong_and_not_reported_ambiguous": _share(ok, lambda o: not o.covered),
        "ambiguity_reported": _share(ok, lambda o: bool(o.ambiguous)),
        "ambiguity_reported_when_exact": _share(ambiguous, lambda o: o.exact),
        "unambiguous_answers_exact": _share([o for o in ok if not o.ambiguous], lambda o: o.exact),
        "exact_with_params_within_10pct": within,
        "exact_sets_params_compared": len(compared),
        "param_error_median": float(np.median(errs)) if errs else None,
        "param_error_p90": float(np.quantile(errs, 0.9)) if errs else None,
        "flagged_when_disturbed": _share(disturbed, lambda o: o.unexplained),
        "flagged_when_clean": _share(clean, lambda o: o.unexplained),
        "per_effect": table,
        "by_experiment": {
            x: _share([o for o in ok if o.case.experiment == x], lambda o: o.exact)
            for x in EXPERIMENTS
        },
        "by_mechanism": {
            m: _share([o for o in ok if o.case.mechanism == m], lambda o: o.exact) for m in RIGS
        },
    }


def _hidden(o: Outcome) -> set[str]:
    return {e for e, v in o.truth_ambiguous.items() if v == ["(undetectable on this log)"]}


def _only_undetectable(o: Outcome) -> bool:
    return all(v == ["(undetectable on this log)"] for v in o.truth_ambiguous.values())


def _share(items, pred):
    return {
        "n": len(items),
        "share": (sum(1 for o in items if pred(o)) / len(items)) if items else None,
    }
