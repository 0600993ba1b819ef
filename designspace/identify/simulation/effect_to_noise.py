"""How small an effect the loop still finds: single-effect cases whose size is set against the log's
noise, at 0.5 to 3 times its RMS, over 10 000 samples.

Each case is one effect of the library (those whose :class:`~..model.effects.StressDraw` says how
to scale them, ``size``) on one rig (either seat mechanism, the linear axis, the rotor), in one
of the experiments it is drawn in, with noise in both the speed and the torque channel
(:data:`LEVELS`) and a sidecar that says nothing of the sensors. Its size is set by
simulation, not by formula:

- the **noise** is the RMS of what the sensors' noise puts into the logged torque (force): the
  log without the effect less the same log without noise (the speed loop turns the speed noise
  into torque, as on a real drive);
- the effect's **trace** is the RMS of the logged torque with the effect less the same log
  (the same noise) without it;
- the size is scaled (the effect's ``size``) until the trace is the target ratio of the noise,
  within 10 %, in at most three simulations; the ratio reached is the one reported, and a case
  that did not reach its target within 25 % (an effect too coarse to be made that small) is
  counted apart.

:func:`~.stress_score.effect_to_noise` scores the loop's answers by ratio.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

from ...models.mechanisms import KEMPE, LINEAR_AXIS, ROTARY_AXIS, SCOTT_RUSSELL
from ..model.effects import EFFECTS, log_uniform
from .rig_physics import SAMPLE_S
from .stress import RIGS, Case, draw_effect, pool
from .virtual_rig import simulate_rig

RATIOS = (0.5, 1.0, 1.5, 2.0, 3.0)  # the effect's trace over the noise, both RMS
SAMPLES = 10_000  # each log's length
EXPERIMENTS = ("slow_sine", "speed_step")
RATIO_TOL = 0.10  # the ratio reached, relative to the target
MAX_SIMULATIONS = 3  # of the effect's size, per case
# the sensors' noise (speed in rad/s or m/s, torque in N m or N): a drive's current is never
# noise-free, and without noise of its own the torque channel's "noise" would be the simulator's
# round-off, far below what the loop's model can resolve
LEVELS = {
    SCOTT_RUSSELL.name: {"speed_noise": (0.002, 0.005, 0.01), "torque_noise": (0.002, 0.005, 0.01)},
    KEMPE.name: {"speed_noise": (0.002, 0.005, 0.01), "torque_noise": (0.002, 0.005, 0.01)},
    LINEAR_AXIS.name: {"speed_noise": (2e-4, 5e-4, 1e-3), "torque_noise": (0.2, 0.5, 1.0)},
    ROTARY_AXIS.name: {"speed_noise": (0.002, 0.005, 0.01), "torque_noise": (0.005, 0.01, 0.02)},
}


def sized_effects(mechanism: str) -> list[tuple[str, str]]:
    """(effect, experiment) pairs of the study on a mechanism: each effect that can be sized, in
    each of the study's experiments it is drawn in."""
    return [
        (e, x)
        for x in EXPERIMENTS
        for e in pool(x, mechanism)
        if EFFECTS[e].stress.size is not None
    ]


def draw_ratio_cases(seed: int = 2026, reps: int = 2, start: int = 0) -> list[Case]:
    """``reps`` cases per mechanism, sized effect and experiment, and ratio, seeded; their sizes
    are set when they are run (:func:`calibrate`)."""
    rng = np.random.default_rng([seed, 17])
    cases = []
    for mech in RIGS:
        levels = LEVELS[mech]
        for effect, exp in sized_effects(mech):
            for ratio in RATIOS:
                for _ in range(reps):
                    opts: dict[str, Any] = {"duration_s": SAMPLES * SAMPLE_S}
                    if exp == "slow_sine":
                        # a few periods within the log
                        opts["frequency_Hz"] = log_uniform(rng, 0.4, 1.0)
                    opts["speed_noise_rad_s"] = float(rng.choice(levels["speed_noise"]))
                    opts["torque_noise_Nm"] = float(rng.choice(levels["torque_noise"]))
                    opts["seed"] = int(rng.integers(0, 2**31))
                    params = draw_effect(effect, rng, mech)
                    # the Gaussian (a Stribeck draw may carry another exponent): the question
                    # here is the size, not the shape
                    params.pop("exponent", None)
                    cases.append(
                        Case(
                            start + len(cases),
                            mech,
                            exp,
                            {effect: params},
                            opts,
                            study={"target_ratio": ratio},
                        )
                    )
    return cases


def logged_torque(case: Case, effects, noise: bool = True) -> np.ndarray:
    """The torque (force) column a case's log would carry with ``effects`` injected, as
    :func:`~.virtual_rig.write_experiment` simulates it; without the sensors' noise when
    ``noise`` is false."""
    opts = dict(case.options)
    if not noise:
        opts.update(speed_noise_rad_s=0.0, torque_noise_Nm=0.0)
    data, _ = simulate_rig(RIGS[case.mechanism], effects, case.experiment, **opts)
    return data["torque_ref_Nm"]


def _rms(x) -> float:
    return float(np.sqrt(np.mean(np.square(x))))


def _trace(case, name, params, without) -> float:
    return _rms(logged_torque(case, {name: params}) - without)


def calibrate(case: Case) -> Case:
    """The case with its effect sized to its target ratio (see the module docstring); its
    ``study`` gains the ratio reached (``effect_to_noise``) and the noise (``noise_rms``)."""
    ((name, params),) = case.effects.items()
    size = EFFECTS[name].stress.size
    rig = RIGS[case.mechanism]
    without = logged_torque(case, {})
    noise = _rms(without - logged_torque(case, {}, noise=False))
    target = float(case.study["target_ratio"])
    p, ratio = dict(params), _trace(case, name, params, without) / noise if noise > 0 else 0.0
    for _ in range(MAX_SIMULATIONS - 1):
        if ratio <= 0 or abs(ratio / target - 1.0) <= RATIO_TOL:
            break
        q = size(p, target / ratio, rig)
        r = _trace(case, name, q, without) / noise
        if r <= 0:  # too small to leave any trace (a delay well under a sample): keep the last
            break
        p, ratio = q, r
    study = {**case.study, "effect_to_noise": ratio, "noise_rms": noise}
    return replace(case, effects={name: p}, study=study)
