"""Measured-data loop: rig logs in, missing effects found, calibrations out.

The package is laid out in rooms, one role each, importing only downwards in this order:

- :mod:`.data`: the rig-log contract, its readers and writers, and the plausibility checks;
- :mod:`.model`: the nominal prediction from the measured motion, the effect library (each effect
  a complete plug-in) and the regression problem of one channel;
- :mod:`.results`: the diagnosis, the contract JSON, fitted models and their validation, the
  design's calibration;
- :mod:`.methods`: the selection methods on one shared base (greedy, convex), the residual's
  structure, the loop that runs them, and an independent IDIM-LS reference fit;
- :mod:`.simulation`: the virtual rig, its standard cases, the stress generator and the design of
  the next experiment.

This face exports the public functions; each is loaded on first use (``cvxpy`` and ``pandas`` are
not imported until a log is read or a convex selection runs). May import: :mod:`designspace.models`
(mechanisms), :mod:`designspace.design` (a log may declare a design file),
:mod:`designspace.catalogs`, the base modules.
"""

from __future__ import annotations

import importlib

# public name -> the module that defines it
_FACE = {
    "read_log": "data.logs",
    "read_log_bytes": "data.logs",
    "write_log": "data.logs",
    "RigLog": "data.contract",
    "Declared": "data.contract",
    "time_window": "data.window",
    "parse_time_window": "data.window",
    "check_log": "data.plausibility",
    "EFFECTS": "model.effects",
    "Effect": "model.effects",
    "register_effect": "model.effects",
    "nominal_context": "model.nominal",
    "Diagnosis": "results.diagnosis",
    "contract_json": "results.report",
    "calibrated": "results.calibration",
    "update_design": "results.calibration",
    "model_dict": "results.validation",
    "model_yaml": "results.validation",
    "load_model": "results.validation",
    "predict": "results.validation",
    "validate_log": "results.validation",
    "SELECTIONS": "methods.loop",
    "diagnose": "methods.loop",
    "identify_logs": "methods.loop",
    "idim_ls": "methods.reference",
    "simulate_experiment": "simulation.virtual_rig",
    "write_experiment": "simulation.virtual_rig",
    "standard_cases": "simulation.cases",
    "suggest": "simulation.experiment_design",
}
__all__ = sorted(_FACE)


def __getattr__(name: str):
    if name not in _FACE:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{_FACE[name]}"), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))
