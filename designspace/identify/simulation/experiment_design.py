"""Experiment design: which excitation would separate effects that a log cannot tell apart.

When the loop reports an effect as ``ambiguous_with`` another explanation (say a payload and a
spring preload on a slow single sine, where ``m y''`` is ``-m omega^2 y``), the two signatures are
nearly collinear on that log. For each experiment of a menu (speed steps at several speeds, sines
at several frequencies, a multi-sine, a chirp) the virtual rig simulates the log's declared
hardware; on the simulated motion the effect's signature, scaled by the fitted coefficient, is
projected onto the alternative's signature and the other accepted effects'. What is left (the
distinguishing signal, RMS) is compared with the noise that the original fit left; the experiment
with the largest ratio is suggested, as a ``designspace rig`` command, if the ratio is at least
:data:`SEPARATION_RATIO`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..data.contract import RigLog
from ..model.effects import EFFECTS
from ..model.nominal import nominal_context, valid_mask
from ..results.diagnosis import Diagnosis

SEPARATION_RATIO = 3.0  # distinguishing signal at least 3 x the noise the fit left

# name -> (experiment, simulation options, rig command-line options)
MENU = {
    "speed steps 10 rad/s": ("speed_step", {"speed_rad_s": 10.0, "duration_s": 8.0}),
    "speed steps 31.4 rad/s": ("speed_step", {"speed_rad_s": 31.4, "duration_s": 8.0}),
    "sine 0.05 Hz": ("slow_sine", {"frequency_Hz": 0.05, "duration_s": 20.0}),
    "sine 0.5 Hz": ("slow_sine", {"frequency_Hz": 0.5, "duration_s": 10.0}),
    "sine 1.5 Hz": ("slow_sine", {"frequency_Hz": 1.5, "duration_s": 10.0}),
    "multi-sine from 0.2 Hz": (
        "slow_sine",
        {"frequency_Hz": 0.2, "duration_s": 20.0, "waveform": "multisine"},
    ),
    "chirp 0.1 to 1 Hz": (
        "slow_sine",
        {"frequency_Hz": 0.1, "duration_s": 20.0, "waveform": "chirp"},
    ),
}


@dataclass
class Suggestion:
    effect: str
    alternative: str
    scores: dict[str, float]  # experiment -> distinguishing signal / noise
    best: str | None
    command: str | None

    def sentence(self) -> str:
        if self.best is None:
            top = max(self.scores.values(), default=0.0)
            return (
                f"{self.effect} and {self.alternative}: no experiment of the menu separates "
                f"them (best distinguishing signal {top:.1f} x the noise); on this mechanism "
                "they may be the same term"
            )
        return (
            f"{self.effect} and {self.alternative}: run {self.best} (distinguishing signal "
            f"{self.scores[self.best]:.1f} x the noise the fit left), then identify both logs "
            f"together: {self.command}"
        )


def _columns(ctx, parts):
    cols = []
    for name, nl in parts:
        eff = EFFECTS[name]
        cols.append(np.asarray(eff.columns(ctx, nl), float))
    return np.column_stack(cols) if cols else np.zeros((len(ctx.t), 0))


def _separation(ctx, effect, nl, coef, alternative, others, noise) -> float:
    m = valid_mask(ctx, EFFECTS[effect].channel)
    X = np.asarray(EFFECTS[effect].columns(ctx, nl), float)
    coef = np.ravel(coef)
    sig = X[:, 0] if EFFECTS[effect].fixed or coef.size == 0 else X @ coef
    # the channel's own smoothing, as the identification smooths its columns
    smooth = ctx.smooth_torque if EFFECTS[effect].channel == "torque" else ctx.smooth
    sig = smooth(sig)
    A = _columns(ctx, alternative + others)
    if A.shape[1]:
        A = np.column_stack([smooth(A[:, j]) for j in range(A.shape[1])])
        beta, *_ = np.linalg.lstsq(A[m], sig[m], rcond=None)
        left = sig[m] - A[m] @ beta
    else:
        left = sig[m]
    return float(np.sqrt(np.mean(left**2)) / max(noise, 1e-300))


def suggest(
    log: RigLog, diag: Diagnosis, menu: dict | None = None, seed: int = 0
) -> list[Suggestion]:
    """One suggestion per ambiguity that the diagnosis of ``log`` reports.

    Parameters
    ----------
    log : RigLog
        The log the diagnosis came from.
    diag : Diagnosis
        Its diagnosis, with the effects reported as ambiguous.
    menu : dict, optional
        The experiments to choose from (default :data:`MENU`: experiment -> options in SI).
    seed : int
        The virtual rig's seed for the simulated separation.

    Returns
    -------
    list of Suggestion
        For each ambiguity, the experiment that tells the alternatives apart best and by how much
        (the distinguishing signal over the noise the fit left [1]), with the ``rig`` command.
    """
    from .rig_physics import OutOfTravel
    from .virtual_rig import simulate_experiment

    if diag.contexts[0].mechanism.axis_log:
        return []
    menu = MENU if menu is None else menu
    pending = [(e, alt) for e in diag.effects_added for alt in e.ambiguous_with]
    if not pending:
        return []
    noise = {
        "torque": diag.after.get("torque_rms_Nm") or 0.0,
        "position": diag.after.get("position_rms_m") or 0.0,
    }
    contexts = {}
    for name, (exp, opts) in menu.items():
        try:
            data = simulate_experiment(
                log.declared.as_dict(), None, experiment=exp, seed=seed, **opts
            )
        except OutOfTravel:
            continue  # too large a motion for this hardware: not a candidate
        sim = RigLog(Path(f"{name}.csv"), exp, name, {}, log.declared, data)
        contexts[name] = nominal_context(sim)
    out = []
    for e, alt in pending:
        alt_parts = [(a, _nl_of(a, diag)) for a in alt.split("+")]
        others = [(o.effect, o.nl) for o in diag.effects_added if o.effect != e.effect]
        ch = EFFECTS[e.effect].channel
        scores = {
            name: _separation(ctx, e.effect, e.nl, e.coef, alt_parts, others, noise[ch])
            for name, ctx in contexts.items()
        }
        best = max(scores, key=scores.get) if scores else None
        if best is not None and scores[best] < SEPARATION_RATIO:
            best = None
        out.append(
            Suggestion(
                e.effect, alt, scores, best, None if best is None else rig_command(best, log)
            )
        )
    return out


def _nl_of(name: str, diag: Diagnosis):
    """The nonlinear parameter of an alternative: its grid's middle value, and its shapes' (the
    separation barely depends on them)."""
    eff = EFFECTS[name]
    grid = eff.grid(diag.contexts[0])
    if not grid:
        return None
    middle = grid[len(grid) // 2]
    return middle if eff.shapes is None else (middle, eff.shapes[len(eff.shapes) // 2])


def rig_command(name: str, log: RigLog, output: str = "NEW.csv") -> str:
    exp, opts = MENU[name]
    parts = ["designspace", "rig", output, "--like", str(log.csv_path), "--experiment", exp]
    for k, flag in (
        ("frequency_Hz", "--frequency-Hz"),
        ("duration_s", "--duration-s"),
        ("speed_rad_s", "--speed-rad-s"),
        ("waveform", "--waveform"),
    ):
        if k in opts:
            parts += [flag, f"{opts[k]:g}" if isinstance(opts[k], float) else str(opts[k])]
    return " ".join(parts)


def suggestion_lines(suggestions: Sequence[Suggestion]) -> list[str]:
    if not suggestions:
        return ["no ambiguity in this log: no further experiment is needed to tell effects apart"]
    return [s.sentence() for s in suggestions]
