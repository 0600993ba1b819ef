"""Fitted models and their validation on logs they were not fitted on
(``../shared/rig-log-format.md``, "Fitted models and validation on another log").

``identify --save-model`` writes the declared quantities plus every effect added, with the
parameters under the contract's names and the coefficients and nonlinear parameter that the effect's
columns take (:mod:`..model.effects`), so that :func:`predict` applies it to another log without
refitting. Validation compares the declared model and the fitted model on every sample of the log:
nothing is masked; the errors are given on the raw samples and, as published benchmarks compare,
after the identification's zero-phase smoothing filter.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from ... import __version__
from ...errors import LogError
from ...files import dump_yaml, read_yaml
from ..data.contract import RigLog
from ..data.plausibility import model_warnings
from ..model.effects import EFFECTS, delay_samples, shift_samples
from ..model.nominal import noise_floor, nominal_context, valid_mask
from ..model.problem import nl_key
from .diagnosis import Diagnosis
from .report import contract_names

MODEL_KIND = "designspace fitted model"
# how many times the acceleration behind a prediction may pass the smoothing filter: each pass
# squares the sidelobes through which an encoder's quantisation, amplified by 1/dt^2 in the second
# difference, leaks into the torque, and each pass also takes off real acceleration the torque
# follows. Which wins depends on the encoder and the sample rate: the fitting logs decide.
ACCEL_PASSES = (0, 1, 2, 3)
UNFILTERED = {"raw": 0, "filtered": 0}


def model_dict(diag: Diagnosis) -> dict[str, Any]:
    """The fitted model of a diagnosis, as a YAML-ready mapping.

    Parameters
    ----------
    diag : Diagnosis
        What the identification found.

    Returns
    -------
    dict
        ``kind``, ``fitted_on``, ``time_window_s`` [s], ``mechanism``, ``declared`` (SI) and each
        effect's ``params`` (the contract's names, SI), ``nonlinear`` parameter (SI) and
        ``coefficients``.
    """
    logs = [c.log for c in diag.contexts]
    _, _, params = contract_names(diag.contexts[0].mechanism)
    model = {
        "schema_version": 1,
        "kind": MODEL_KIND,
        "designspace": __version__,
        "fitted_on": [lg.csv_path.name for lg in logs],
        "time_window_s": [None if lg.window_s is None else list(lg.window_s) for lg in logs],
        "mechanism": diag.contexts[0].mechanism.name,
        "declared": logs[0].declared.as_dict(),
        "effects": [
            {
                "effect": e.effect,
                "params": params(e.params),
                "nonlinear": _nl_json(e.nl),
                "coefficients": [float(v) for v in np.ravel(e.coef)],
            }
            for e in diag.effects_added
        ],
    }
    model["acceleration_filter_passes"] = acceleration_passes(logs, model)
    return model


def _finite(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _nl_json(nl):
    """A nonlinear parameter as a model file holds it: null, a number, or ``[value, shape]``."""
    key = nl_key(nl)
    return list(key) if isinstance(key, tuple) else key


def acceleration_passes(logs: list[RigLog], model: dict[str, Any]) -> dict[str, int]:
    """How many smoothing passes the acceleration behind the model's torque prediction takes, for
    each comparison: the count, of :data:`ACCEL_PASSES`, whose prediction leaves the least torque
    error on the fitting logs, on the raw samples (``raw``) and after the smoothing filter
    (``filtered``). A comparison on raw samples counts a prediction's noise in full, a filtered one
    filters it anyway, so the two may want different estimates. The coefficients stay as fitted:
    this chooses only how the acceleration is estimated from the encoder.

    Parameters
    ----------
    logs : list of RigLog
        The logs the model was fitted on.
    model : dict
        The fitted model (:func:`model_dict` without this key).

    Returns
    -------
    dict of str to int
        ``raw`` and ``filtered`` passes [1] (0 where no log has a torque channel).
    """
    err = {"raw": np.zeros(len(ACCEL_PASSES)), "filtered": np.zeros(len(ACCEL_PASSES))}
    for log in logs:
        ctx = nominal_context(log)
        if "torque" not in ctx.channels:
            continue
        meas = np.asarray(log.data["torque_ref_Nm"], float)
        for i, passes in enumerate(ACCEL_PASSES):
            pred = predict(log, model, accel_passes=passes)["torque_ref_pred_Nm"]
            err["raw"][i] += float(np.sum((meas - pred) ** 2))
            err["filtered"][i] += float(np.sum((ctx.smooth(meas) - ctx.smooth(pred)) ** 2))
    return {k: ACCEL_PASSES[int(np.argmin(v))] for k, v in err.items()}


def model_yaml(diag: Diagnosis) -> str:
    """The fitted model of a diagnosis as YAML text (what ``identify --save-model`` writes).

    Parameters
    ----------
    diag : Diagnosis
        What the identification found.

    Returns
    -------
    str
        :func:`model_dict` as YAML (values in SI) [text].
    """
    return "# designspace fitted model (SI units)\n" + dump_yaml(model_dict(diag))


def load_model(path: str | Path) -> dict[str, Any]:
    """Read and check a fitted-model file; every problem is one line naming the field.

    Parameters
    ----------
    path : str or Path
        A file written by ``identify --save-model`` (or by hand in that format).

    Returns
    -------
    dict
        The model: ``mechanism``, ``declared`` (SI), ``effects`` with their ``coefficients`` (in the
        columns' units: torque [N m] per column unit) and ``nonlinear`` parameters (SI).
    """
    data = read_yaml(path, LogError)
    where = str(path)
    if not isinstance(data, dict) or data.get("kind") != MODEL_KIND:
        raise LogError(f"{where}: not a fitted model (kind: {MODEL_KIND!r} expected)")
    effects = data.get("effects")
    if not isinstance(effects, list):
        raise LogError(f"{where}: field effects is missing or not a list")
    for i, e in enumerate(effects):
        name = e.get("effect") if isinstance(e, dict) else None
        if name not in EFFECTS:
            raise LogError(
                f"{where}: field effects[{i}].effect: {name!r} is not an effect of the library"
            )
        coef = e.get("coefficients")
        if not isinstance(coef, list) or not all(_finite(v) for v in coef):
            raise LogError(
                f"{where}: field effects[{i}].coefficients: not a list of finite numbers"
            )
        nl = e.get("nonlinear")
        eff = EFFECTS[name]
        if eff.shapes is not None and _finite(nl) and eff.shape_default is not None:
            # a file written before the effect had a shape: its value with the default shape
            nl = e["nonlinear"] = [nl, eff.shape_default]
        values = nl if eff.shapes is not None and isinstance(nl, list) else [nl]
        want = eff.n_nonlinear
        if want and not (len(values) == want and all(_finite(v) for v in values)):
            what = "a finite number" if want == 1 else f"a list of {want} finite numbers"
            raise LogError(f"{where}: field effects[{i}].nonlinear: {nl!r} is not {what}")
    if not isinstance(data.get("mechanism"), str):
        raise LogError(f"{where}: field mechanism is missing")
    passes = data.get("acceleration_filter_passes", UNFILTERED)  # older files: unfiltered
    if not isinstance(passes, dict) or set(passes) != set(UNFILTERED):
        raise LogError(f"{where}: field acceleration_filter_passes: a mapping of raw and filtered")
    for k, v in passes.items():
        if isinstance(v, bool) or v not in ACCEL_PASSES:
            raise LogError(
                f"{where}: field acceleration_filter_passes.{k}: {v!r} is not one of "
                f"{', '.join(map(str, ACCEL_PASSES))}"
            )
    return data


def predict(
    log: RigLog, model: dict[str, Any] | None, accel_passes: int | None = None
) -> dict[str, np.ndarray]:
    """Each channel's prediction on every sample: the declared model (``model=None``) or the fitted
    one.

    Parameters
    ----------
    log : RigLog
        The log to predict (SI columns).
    model : dict or None
        A fitted model (:func:`load_model`, :func:`model_dict`); None: the declared model alone.
        Its ``acceleration_filter_passes`` (:func:`acceleration_passes`) says how the acceleration
        is estimated from the encoder.
    accel_passes : int, optional
        Smoothing passes of the acceleration; None: the model's for the raw comparison (0 for the
        declared model alone).

    Returns
    -------
    dict of str to ndarray
        ``torque_ref_pred_Nm`` [N m] (when the log has the torque channel; on the timing of the
        logged column) and ``seat_position_pred_m`` [m].
    """
    effects = (model or {}).get("effects", [])
    lever = next((e["nonlinear"] for e in effects if EFFECTS[e["effect"]].sets_kinematics), None)
    if accel_passes is None:
        accel_passes = (model or {}).get("acceleration_filter_passes", UNFILTERED)["raw"]
    ctx = nominal_context(log, lever, int(accel_passes))
    out = {"seat_position_pred_m": np.array(ctx.z_pred_raw, dtype=float)}
    if "torque" in ctx.channels:
        out["torque_ref_pred_Nm"] = np.array(ctx.tau_pred_raw, dtype=float)
    delays = []
    for e in effects:
        eff = EFFECTS[e["effect"]]
        if eff.sets_kinematics:
            continue  # already in the kinematics of the context
        key = "torque_ref_pred_Nm" if eff.channel == "torque" else "seat_position_pred_m"
        if key not in out:
            continue
        if eff.delays_prediction:
            delays.append((key, float(e["nonlinear"])))
            continue
        X = np.asarray(eff.columns(ctx, nl_key(e["nonlinear"])), dtype=float)
        if eff.fixed:
            out[key] = out[key] + X[:, 0]
        else:
            out[key] = out[key] + X @ np.asarray(e["coefficients"], dtype=float)
    for key, delay_s in delays:  # a dead time delays the whole prediction
        out[key] = delay_samples(out[key], delay_s / ctx.dt)  # as the fit stated it
    if "torque_ref_pred_Nm" in out:
        # the model predicts the torque that acts at each sample, which is the logged reference
        # held over the sample before (the zero-order hold): the logged column is the prediction
        # half a sample on
        out["torque_ref_pred_Nm"] = shift_samples(out["torque_ref_pred_Nm"], 0.5)
    return out


WITHIN_NOISE = 1.5  # an error up to this many times the noise floor is "within the noise"
UNINFORMATIVE = 1e-3  # a declared model's error below this share of the floor: no information


def noise_verdict(ratio: float | None) -> str:
    """A validation error against the log's noise floor, in words."""
    if ratio is None or not math.isfinite(ratio):
        return "no noise floor to compare with"
    if ratio <= WITHIN_NOISE:
        return f"within the noise ({ratio:.2g} times the noise floor)"
    return f"{ratio:.3g} times the noise floor"


def _against_floor(ctx, measured, pred, keys) -> dict[str, dict[str, float | None]]:
    """Each channel's error where the identification compares it (its valid samples: moving,
    away from the filter edges), the torque (force) smoothed as the identification smooths it,
    against the noise floor the log's own sensors show (:func:`..model.nominal.noise_floor`)."""
    out = {}
    for k, channel in (("torque_ref_pred_Nm", "torque"), ("seat_position_pred_m", "position")):
        if k not in measured or channel not in ctx.channels:
            continue
        mask = valid_mask(ctx, channel)
        res = measured[k] - pred[k]
        res = ctx.smooth_torque(res) if channel == "torque" else res
        err = float(np.sqrt(np.mean(res[mask] ** 2))) if mask.any() else None
        floor = float(noise_floor(ctx, channel))
        ratio = err / floor if err is not None and floor > 0 else None
        out[keys[k]] = {"rms": err, "noise_floor": floor, "ratio": ratio}
    return out


def validate_log(log: RigLog, model: dict[str, Any], where: str = "model") -> dict[str, Any]:
    """The declared and the fitted model's error on every sample of ``log``, under the same keys
    as ``identify`` reports for the log's mechanism.

    ``before``/``after`` are RMS errors and ``relative_error_*`` the ratio ``||measured -
    predicted|| / ||measured||``, on the raw samples; ``relative_error_filtered_*`` is the same
    ratio after measured and predicted signals pass the identification's one smoothing filter
    (a zero-phase low-pass, as published benchmarks filter before they compare). Nothing is
    masked either way.

    Parameters
    ----------
    log : RigLog
        A log the model was not fitted on (of the model's mechanism).
    model : dict
        A fitted model (:func:`load_model`, :func:`model_dict`).
    where : str
        What an error names (the model's file).

    Returns
    -------
    dict
        ``before``/``after`` RMS errors (torque [N m] or force [N], position [m]), the relative
        errors [1], the sample counts, ``against_noise_*`` (per channel, where the
        identification compares: the RMS error, the log's noise floor and their ratio), the
        ``verdict`` in words ("within the noise" up to :data:`WITHIN_NOISE` times the floor),
        warnings and the predictions (time [s], torque [N m] or force [N], position [m]).
    """
    if model["mechanism"] != log.declared.mechanism:
        raise LogError(
            f"{where}: field mechanism: the model is of {model['mechanism']!r}, the log "
            f"{log.csv_path.name} declares {log.declared.mechanism!r}"
        )
    ctx = nominal_context(log)
    _, rms_key, _ = contract_names(ctx.mechanism)
    pred_name = ctx.mechanism.prediction_names
    measured = {}
    if "position" in ctx.channels:
        measured["seat_position_pred_m"] = np.asarray(log.data["seat_position_m"], float)
    if "torque" in ctx.channels:
        measured["torque_ref_pred_Nm"] = np.asarray(log.data["torque_ref_Nm"], float)
    keys = {
        "torque_ref_pred_Nm": rms_key.get("torque_rms_Nm", "torque_rms_Nm"),
        "seat_position_pred_m": "position_rms_m",
    }
    # per comparison, the declared and the fitted model estimate the acceleration alike (one
    # prediction per pass count: the raw and the filtered comparison often share it)
    passes = model.get("acceleration_filter_passes", UNFILTERED)
    preds: dict[int, tuple] = {}
    for n in {passes["raw"], passes["filtered"]}:
        preds[n] = (predict(log, None, accel_passes=n), predict(log, model, accel_passes=n))
    (before_p, after_p), (before_f, after_f) = preds[passes["raw"]], preds[passes["filtered"]]

    def rms(pred):
        return {keys[k]: float(np.sqrt(np.mean((measured[k] - pred[k]) ** 2))) for k in measured}

    def rel(pred, f=lambda x: x):
        out = {}
        for k in measured:
            m = f(measured[k])
            out[keys[k]] = float(np.linalg.norm(m - f(pred[k])) / max(np.linalg.norm(m), 1e-300))
        return out

    order = [keys[k] for k in ("torque_ref_pred_Nm", "seat_position_pred_m") if k in measured]
    before, after = rms(before_p), rms(after_p)
    before_noise = _against_floor(ctx, measured, before_f, keys)
    after_noise = _against_floor(ctx, measured, after_f, keys)
    window = None if log.window_s is None else [float(v) for v in log.window_s]
    renamed = {
        "torque_ref_pred_Nm": pred_name.get("torque"),
        "seat_position_pred_m": pred_name.get("position"),
    }
    return {
        "log": log.csv_path.name,
        "time_window_s": window,
        "model_fitted_on": model.get("fitted_on"),
        "model_time_window_s": model.get("time_window_s"),
        "acceleration_filter_passes": passes,
        "experiment": log.experiment,
        "before": {k: before.get(k) for k in order},
        "after": {k: after.get(k) for k in order},
        "relative_error_before": rel(before_p),
        "relative_error_after": rel(after_p),
        "relative_error_filtered_before": rel(before_f, ctx.smooth),
        "relative_error_filtered_after": rel(after_f, ctx.smooth),
        "samples": int(log.n),
        "masked_samples": 0,
        # the verdict: the error where the identification compares, against the noise floor
        "against_noise_before": before_noise,
        "against_noise_after": after_noise,
        # a channel the declared model already matches to round-off is the model's input (a
        # position-controlled axis): it carries no information, and gets no verdict
        "verdict": {
            k: noise_verdict(v["ratio"])
            for k, v in after_noise.items()
            if before_noise[k]["ratio"] is None or before_noise[k]["ratio"] >= UNINFORMATIVE
        },
        "warnings": list(log.warnings) + model_warnings(ctx),
        "predictions": {
            "time_s": np.asarray(log.data["time_s"], float),
            **{renamed[k]: v for k, v in after_p.items() if k in measured},
        },
    }
