"""The measured-data loop's orchestration: each channel's problem, its selection, the final joint
fit with uncertainties and evidence, and what the residual still holds.

The position channel goes first (kinematics); an accepted lever length rebuilds the model for the
torque channel. Selection methods are registered in :data:`SELECTIONS`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ..data.contract import RigLog
from ..model.effects import EFFECTS
from ..model.nominal import nominal_context
from ..model.problem import Problem, with_columns
from ..results.diagnosis import Diagnosis, Fitted, clean
from .base import (
    ambiguities,
    assemble,
    drop_unphysical,
    jackknife,
    nl_derivatives,
    nl_jackknife,
    rms,
    stepped_nl,
)
from .convex import select_convex
from .greedy import select_greedy
from .residual import remains, structure

LEFT_FLOOR_RATIO = 2.0  # a final residual this far above the measured floor ...
LEFT_SHARE = 0.1  # ... is "explained" only where added effects took all but this share of it

SELECTIONS = {"greedy": select_greedy, "convex": select_convex}
DEFAULT_SELECTION = "greedy"


def _weak_words(name: str, ev, floor: float) -> list[str]:
    """A candidate not taken, listed with its evidence when it has some (none: nothing to
    list)."""
    return [f"{name} ({ev.words()})"] if ev.weak(floor) else []


def _prior_words(eff, params: dict, ctx) -> str:
    """What a taken effect does to a declared prior (an inertia, a mass, a gain), if any."""
    if eff.prior_change is None:
        return ""
    return f"; it corrects the declared value by {float(eff.prior_change(params, ctx)):+.1%}"


def diagnose_channel(ctxs, channel, names, diag, selection: str = DEFAULT_SELECTION):
    prob = Problem(ctxs, channel)
    if not prob.ctxs:
        return None
    key = "torque_rms_Nm" if channel == "torque" else "position_rms_m"
    # RMS errors in the one filter pass's terms, as the floor is (:meth:`Problem.judged`)
    diag.before[key] = prob.judged(rms(prob.y[prob.mask]))
    mech = prob.ctxs[0].mechanism
    channel_word = mech.channel_names.get(channel, (channel,))[0]
    pool = [EFFECTS[n] for n in names if EFFECTS[n].channel == channel and EFFECTS[n].applies(mech)]
    sel = SELECTIONS[selection](prob, pool)
    first_round, round_gain = sel.first_round, sel.round_gain
    last_gain, last_nl = sel.last_gain, sel.last_nl
    accepted = drop_unphysical(prob, sel.accepted)
    ambiguity = ambiguities(prob, accepted, [(EFFECTS[n], v) for n, v in last_nl.items()])
    base_X, base_fixed = assemble(prob, accepted)
    # final joint fit of the accepted effects, their parameters, uncertainty and error drop
    resid = prob.y - base_fixed
    coef = prob.fit(base_X, base_fixed)
    if coef.size:
        resid = resid - base_X @ coef
    spans, col = [], 0
    for eff, nl in accepted:
        w = 0 if eff.fixed else prob.columns(eff, nl).shape[1]
        spans.append((col, w))
        col += w
    # torque-channel coefficients are in reference units: a delivered torque is coefficient x
    # K_m(true)/K_m(declared)
    gain_col = next((lo for (eff, _), (lo, _) in zip(accepted, spans) if eff.rescales_torque), None)

    def delivered_ratio_of(cf):
        return 1.0 / (1.0 + cf[gain_col]) if gain_col is not None and cf.size else 1.0

    def params_of(eff, nl, cf, lo, w):
        scale = 1.0 if eff.rescales_torque or channel != "torque" else delivered_ratio_of(cf)
        return eff.to_params(cf[lo : lo + w] * scale if cf.size else cf, nl, prob.ctxs[0])

    sse_chain = prob.cv_sse(None, np.zeros_like(prob.y))
    X_so_far, fixed_so_far = None, np.zeros_like(prob.y)
    nuisance_notes: list[str] = []
    unit = "m" if channel == "position" else "N" if channel_word == "force" else "N m"
    for (eff, nl), (lo, w) in zip(accepted, spans):
        params = params_of(eff, nl, coef, lo, w)

        def params_at(nl_v, cf, lo=lo, w=w, eff=eff):
            return params_of(eff, nl_v, cf, lo, w)

        refit = _refit(prob, base_X, base_fixed, eff, nl, coef[lo : lo + w], params_at)
        unc = _uncertainty(
            prob, accepted, eff, nl, params, refit if w else None, lambda v: params_at(v, coef)
        )
        colv = prob.columns(eff, nl)
        if eff.fixed:
            fixed_so_far = fixed_so_far + colv[:, 0]
        else:
            X_so_far = with_columns(X_so_far, colv)
        sse_new = prob.cv_sse(X_so_far, fixed_so_far)
        drop = 1 - math.sqrt(sse_new / sse_chain) if sse_chain > 0 else 0.0
        sse_chain = sse_new
        if eff.nuisance:
            size = f", {eff.describe(params, unit)}" if eff.describe else ""
            nuisance_notes.append(
                f"the {channel_word} residual drifts in time ({eff.signature}{size}): no "
                f"physical effect explains it; it takes {drop:.0%} of the error"
            )
            continue
        diag.effects_added.append(
            Fitted(
                eff.name,
                nl,
                coef[lo : lo + w],
                clean(params),
                clean(unc),
                f"signature in the {channel_word} residual: {eff.signature}; on held-out blocks it "
                f"removed {round_gain.get(eff.name, 0):.0%} of the squared error left when it was "
                f"added ({first_round.get(eff.name, 0):.0%} on its own)"
                + _prior_words(eff, params, prob.ctxs[0]),
                drop,
                first_round.get(eff.name, 0.0),
                ambiguity.get(eff.name, []),
            )
        )
    weak = []
    for name, g in first_round.items():
        ev = sel.last_evidence.get(name)
        taken = any(e.name == name for e, _ in accepted)
        row = {
            "effect": name,
            "channel": channel,
            "score": float(g),
            "last_score": float(last_gain.get(name, g)),
            "accepted": taken,
        }
        if ev is not None:
            row.update(evidence_t=ev.t, evidence_p=ev.p, weak_evidence=ev.weak(prob.floor))
            if not taken:
                weak += _weak_words(name, ev, prob.floor)
        diag.candidates.append(row)
    diag.after[key] = prob.judged(rms(resid[prob.mask]))
    diag.floor[key] = prob.floor
    left = diag.after[key] or 0.0
    diag.residuals_after[channel] = (prob, resid)
    found = structure(prob, resid, channel, channel_word)
    explained = bool(accepted) and left <= LEFT_SHARE * (diag.before[key] or 0.0)
    if left > LEFT_FLOOR_RATIO * prob.floor and not explained:
        what = found or remains(prob, resid, channel_word)
        nuisance_notes.append(
            f"the model leaves a {channel_word} residual of {left:.3g} {unit}, "
            f"{left / prob.floor:.1f} times the floor the sensors set ({prob.floor:.3g} {unit}, "
            f"measured from the log)" + (f": {what}" if what else "")
        )
        found = ""
    # listed with their evidence, never dropped silently (they do not make the residual
    # unexplained: the floor decides that)
    diag.weak_evidence.extend(f"{channel_word}: {w}" for w in weak)
    note = "; ".join(nuisance_notes + ([found] if found else []))
    if note:
        diag.unexplained = True
        diag.residual_note = (diag.residual_note + "; " if diag.residual_note else "") + note
    return accepted


def _refit(prob, base_X, base_fixed, eff, nl, coef, params_at):
    """The jackknife's refit of an accepted effect's parameters on the samples ``keep``: its
    coefficients refitted with every accepted effect's, its nonlinear parameter held; a refined
    nonlinear parameter of an effect with coefficients (a Stribeck speed, its exponent) is refitted
    too, the model linearised about its value (held, it would have no spread, and the
    coefficients' spreads would miss its share). ``params_at(nl, coefficients)`` reports."""
    if not (eff.refine and not eff.fixed and nl is not None):
        return lambda keep: params_at(nl, prob.solve(base_X, prob.y - base_fixed, keep))
    J = nl_derivatives(prob, eff, nl, coef)
    XJ, k = with_columns(base_X, J), J.shape[1]

    def refit(keep):
        sol = prob.solve(XJ, prob.y - base_fixed, keep)
        return params_at(stepped_nl(nl, sol[-k:]), sol[:-k])

    return refit


def _uncertainty(prob, accepted, eff, nl, params, refit, at_nl) -> dict:
    """Jackknife uncertainties of an accepted effect's parameters: of its coefficients'
    parameters by refitting with each time block left out (``refit``), of a fixed effect's
    nonlinear parameter by re-optimising it, with every parameter that follows it (the same
    quantity in other units, ``at_nl``); a default shape held has none."""
    unc = jackknife(prob, refit) if refit is not None else {}
    if eff.shapes is not None and not eff.shape_fitted(nl):
        unc = {k: v for k, v in unc.items() if params.get(k) != nl[1]}  # held: no spread
    if eff.fixed and nl is not None:
        others = [a for a in accepted if a[0].name != eff.name]
        spread = nl_jackknife(prob, eff, float(nl), others)
        nl_name = next(
            k for k, v in params.items() if isinstance(v, float) and math.isclose(v, float(nl))
        )
        moved = at_nl(nl + spread)
        unc = {nl_name: spread}
        unc.update(
            (k, abs(moved[k] - v)) for k, v in params.items() if k != nl_name and moved[k] != v
        )
    return unc


def diagnose(
    logs: Sequence[RigLog],
    candidates: Sequence[str] | None = None,
    selection: str = DEFAULT_SELECTION,
) -> Diagnosis:
    """Position channel first (kinematics); an accepted lever length rebuilds the model for the
    torque channel.

    Parameters
    ----------
    logs : sequence of RigLog
        Logs of one rig, sharing one set of parameters.
    candidates : sequence of str, optional
        The effects to consider (registered names); every one by default.
    selection : str
        The selection method, a key of :data:`SELECTIONS`.

    Returns
    -------
    Diagnosis
        The effects added with their parameters (SI: torques [N m], lengths [m], ...), the RMS
        errors before and after per channel (torque [N m], position [m]) and what is left.
    """
    from ..data.plausibility import model_warnings

    ctxs = [nominal_context(lg) for lg in logs]
    diag = Diagnosis(ctxs)
    diag.warnings = [w for lg in logs for w in lg.warnings] + [
        w for c in ctxs for w in model_warnings(c)
    ]
    names = list(candidates or EFFECTS)
    if selection not in SELECTIONS:
        raise ValueError(f"selection {selection!r} is not one of {', '.join(SELECTIONS)}")
    diag.selection = selection
    accepted = diagnose_channel(ctxs, "position", names, diag, selection) or []
    lever = next((nl for e, nl in accepted if e.sets_kinematics), None)
    if lever is not None:
        ctxs = [nominal_context(lg, lever) for lg in logs]
        diag.contexts = ctxs
    diagnose_channel(ctxs, "torque", names, diag, selection)
    if not any("torque" in c.channels for c in ctxs):
        diag.before.setdefault("torque_rms_Nm", None)
        diag.after.setdefault("torque_rms_Nm", None)
    diag.before = {k: diag.before.get(k) for k in ("torque_rms_Nm", "position_rms_m")}
    diag.after = {k: diag.after.get(k) for k in ("torque_rms_Nm", "position_rms_m")}
    diag.candidates.sort(key=lambda d: -d["score"])
    return diag


def identify_logs(
    logs: Sequence[RigLog],
    effects: Sequence[str] | None = None,
    selection: str = DEFAULT_SELECTION,
) -> Diagnosis:
    """Find the effects that the declared model lacks, from one or more logs of one rig.

    Parameters
    ----------
    logs : sequence of RigLog
        Logs read by :func:`designspace.identify.data.logs.read_log`; several logs share one set of
        parameters.
    effects : sequence of str, optional
        The candidate effects (names in :data:`designspace.identify.model.effects.EFFECTS`); all of
        them by default.
    selection : str
        ``"greedy"`` (forward selection by held-out gain with parsimony ties and backward
        elimination, the default) or ``"convex"`` (a group-lasso path in cvxpy with physical
        bounds, its supports refitted and chosen by blocked cross-validation with the
        one-standard-error rule; :mod:`designspace.identify.methods.convex`).

    Returns
    -------
    Diagnosis
        The effects added with their parameters (under the contract's names, SI units: torques
        [N m], stiffnesses [N/m], lengths [m], delays [s]), jackknife uncertainties and evidence;
        every candidate's held-out score; the RMS error before and after per channel (torque
        [N m], position [m]); and whether a residual is left that no effect explains.
        :func:`designspace.identify.results.report.contract_json` turns it into the contract JSON.
    """
    return diagnose(list(logs), effects, selection)
