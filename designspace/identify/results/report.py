"""What identification reports: the contract JSON (``../shared/rig-log-format.md``), under the
names of the log's mechanism (a linear axis reports force in N where the loop computes a torque)."""

from __future__ import annotations

from ...models.mechanisms import Mechanism, get_mechanism
from .diagnosis import Diagnosis


def contract_names(mechanism):
    """The contract's names for a mechanism's channels, RMS keys and parameters (linear axes
    report force in N where the loop computes a "torque")."""
    mech = mechanism if isinstance(mechanism, Mechanism) else get_mechanism(mechanism)
    chan = {k: v[0] for k, v in mech.channel_names.items()}
    keys = {f"{k}_rms_Nm": v[1] for k, v in mech.channel_names.items()}

    def param(name):
        for old, new in mech.param_suffixes:
            if name.endswith(old):
                return None if new is None else name[: -len(old)] + new
        return name

    def params(d):
        out = {}
        for k, v in d.items():
            n = param(k)
            if n is not None:
                out[n] = v
        return out

    return chan, keys, params


def contract_json(diag: Diagnosis) -> dict:
    """The contract JSON of a diagnosis (``../shared/rig-log-format.md``).

    Parameters
    ----------
    diag : Diagnosis
        What :func:`~designspace.identify.methods.loop.identify_logs` found.

    Returns
    -------
    dict
        ``log``, ``experiment``, ``channels``, ``before``/``after`` RMS errors (torque [N m] or a
        linear axis's force [N], position [m]), ``effects_added`` (parameters and uncertainties
        under the mechanism's contract names, SI), ``candidates``, ``unexplained_residual``,
        ``residual_note``, ``warnings`` and ``selection``; beyond the contract, ``noise_floor``
        (each channel's floor as the sensors set it, measured from the log), ``sensors``
        (measured and declared), ``weak_evidence`` (candidates not taken, with their evidence)
        and ``priors_corrected`` (declared quantities the data replace).
    """
    logs = [c.log for c in diag.contexts]
    chan, keys, params = contract_names(diag.contexts[0].mechanism)
    channels = sorted(
        {ch for c in diag.contexts for ch in c.channels}, key=["torque", "position"].index
    )
    # only the channels the log has (a rotary axis has no position channel)
    before = {keys.get(k, k): v for k, v in diag.before.items() if v is not None}
    after = {keys.get(k, k): v for k, v in diag.after.items() if v is not None}
    return {
        "log": logs[0].csv_path.name if len(logs) == 1 else [lg.csv_path.name for lg in logs],
        "experiment": logs[0].experiment if len(logs) == 1 else [lg.experiment for lg in logs],
        "channels": [chan.get(ch, ch) for ch in channels],
        "before": before,
        "after": after,
        "effects_added": [
            {
                "effect": e.effect,
                "params": params(e.params),
                "uncertainty": params(e.uncertainty),
                "evidence": e.evidence,
                "error_drop": float(e.error_drop),
                "ambiguous_with": list(e.ambiguous_with),
            }
            for e in diag.effects_added
        ],
        "candidates": diag.candidates,
        "unexplained_residual": bool(diag.unexplained),
        "residual_note": diag.residual_note,
        "warnings": list(diag.warnings),
        "selection": diag.selection,
        "noise_floor": {keys.get(k, k): v for k, v in diag.floor.items()},
        "sensors": {"measured": dict(logs[0].sensors), "declared": dict(logs[0].declared_sensors)},
        "weak_evidence": list(diag.weak_evidence),
        "priors_corrected": priors_corrected(diag, params),
    }


def priors_corrected(diag: Diagnosis, params) -> list[dict]:
    """The declared quantities (a mass, an inertia, a gain) that an added effect's fit replaces:
    each with the value the sidecar declared, the value the data give, and the evidence."""
    log = diag.contexts[0].log
    out = []
    for e in diag.effects_added:
        for name, value in params(e.params).items():
            declared = log.declared_values.get(name)
            if declared is None or not isinstance(value, (int, float)):
                continue
            out.append(
                {
                    "prior": name,
                    "declared": float(declared),
                    "identified": float(value),
                    "effect": e.effect,
                    "evidence": e.evidence,
                }
            )
    return out
