"""Nuisance terms: what no physics of the library explains but a fit must not hand to a physical
effect (a slow trend in time). Such a term may take its share of the fit; it is reported as an
unexplained residual, never as an effect, and never saved in a model."""

from __future__ import annotations

import numpy as np

from .effects import Effect, register_effect, stack


def _time_drift_columns(c, nl):
    from numpy.polynomial import legendre

    t = np.asarray(c.t, float)
    u = 2 * (t - t[0]) / (t[-1] - t[0]) - 1 if t[-1] > t[0] else 0 * t
    return stack(*(legendre.legval(u, np.eye(k + 1)[k]) for k in (0, 1, 2)))


def _time_drift_params(p, nl, c):
    t = np.asarray(c.t, float)
    u = np.linspace(-1, 1, 201)
    trend = p[0] + p[1] * u + p[2] * 0.5 * (3 * u**2 - 1)
    return {"change_over_log_Nm": float(trend[-1] - trend[0]), "duration_s": float(t[-1] - t[0])}


register_effect(
    Effect(
        "time_drift",
        "torque",
        "a slow trend in time over the log",
        _time_drift_columns,
        _time_drift_params,
        nuisance=True,
        units={"change_over_log_Nm": "N m", "duration_s": "s"},
        describe=lambda p, unit: f"{p['change_over_log_Nm']:+.3g} {unit} over the log",
    )
)
