"""The comfort-stroke trade-off (paper Figure 3): PAS over the seat damping, FAS and FASr over q,
and a summary of the paper's claims in this model's numbers."""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from ..models.comfort import msdv_m_s15
from ..models.road import road_velocity_intensity
from .control import (
    PAPER_Q,
    fasr_bound_active,
    lqr_gain,
    q_from_paper,
    reduced_gain,
    reduced_gains,
)
from .covariance import closed_loop_stable, rms_covariance
from .model import I_VSEAT, I_ZSS, RideParameters, ride_model

PAPER_SEAT_DAMPING_N_S_M = (1e3, 1e5)
"""The passive seat damper of Appendix A: 1e3 N s/m (the likely value) and 1e5 N s/m (as
printed)."""


def default_q_grid(n: int = 60) -> np.ndarray:
    """From a seat stiffer than the passive one (q = 1e5) down to q = 1e-2 (over 3x the passive
    stroke)."""
    return np.geomspace(1e5, 1e-2, n)


def comfort_tradeoff(
    params: RideParameters | None = None,
    road_class: str = "C",
    q_values=None,
    passive_damping_N_s_m=None,
    correlation: str = "delay",
    controllers=("PAS", "FAS", "FASr"),
    progress=None,
):
    """The comfort-stroke trade-off: PAS over the seat damping, FAS and FASr over q (Figure 3).

    Parameters
    ----------
    params : RideParameters, optional
        Half-car + seat parameters; Appendix A when omitted.
    road_class : str
        ISO 8608 road class, ``"A"`` to ``"H"``.
    q_values : array_like, optional
        LQR weights on the stroke [1/s^4]; :func:`default_q_grid` when omitted.
    passive_damping_N_s_m : array_like, optional
        Passive seat dampings for PAS [N s/m]; 31 values from 1e2 to 1e5 when omitted.
    correlation : {"delay", "none", "same"}
        Rear road input: the front input delayed by the wheelbase (exact), uncorrelated, or the
        same (delay ignored).
    controllers : tuple of str
        Which of ``"PAS"``, ``"FAS"``, ``"FASr"`` to sweep.
    progress : callable, optional
        ``progress(done, total)``, called after each point.

    Returns
    -------
    pandas.DataFrame
        One row per point: ``controller``, ``q`` [1/s^4], ``seat_damping_N_s_m`` [N s/m],
        ``rms_stroke_m`` [m], ``rms_seat_accel_m_s2`` and its ISO 2631 Wk and Wf weighted forms
        [m/s^2], ``msdv_1h_m_s15`` [m/s^1.5], ``rms_stroke_velocity_m_s`` [m/s],
        ``rms_actuator_force_N`` [N], ``rms_heave_accel_m_s2`` [m/s^2], ``stable`` and
        ``gain_bound_active``.
    """
    import pandas as pd

    params = params or RideParameters()
    W = road_velocity_intensity(road_class, params.speed_m_s)
    q_values = default_q_grid() if q_values is None else np.asarray(q_values, dtype=float)
    if np.any(~(q_values > 0)):
        raise ParameterError("q values must be positive")
    b_values = (
        np.geomspace(1e2, 1e5, 31)
        if passive_damping_N_s_m is None
        else np.asarray(passive_damping_N_s_m, float)
    )
    wts = {"rms_seat_accel_wk_m_s2": "Wk", "rms_seat_accel_wf_m_s2": "Wf"}
    rows = []
    total = (len(b_values) if "PAS" in controllers else 0) + len(q_values) * (
        ("FAS" in controllers) + ("FASr" in controllers)
    )
    done = 0

    def record(ctrl, q, b, K, model, bound=False):
        nonlocal done
        r = rms_covariance(model, K, W, correlation, wts)
        rows.append(
            {
                "controller": ctrl,
                "q": q,
                "seat_damping_N_s_m": b,
                "rms_stroke_m": r["stroke"],
                "rms_seat_accel_m_s2": r["seat_accel"],
                "rms_seat_accel_wk_m_s2": r["rms_seat_accel_wk_m_s2"],
                "rms_seat_accel_wf_m_s2": r["rms_seat_accel_wf_m_s2"],
                "msdv_1h_m_s15": msdv_m_s15(r["rms_seat_accel_wf_m_s2"], 3600.0),
                "rms_stroke_velocity_m_s": r["stroke_velocity"],
                "rms_actuator_force_N": r["actuator_force"],
                "rms_heave_accel_m_s2": r["heave_accel"],
                "stable": closed_loop_stable(model, K) if ctrl != "PAS" else True,
                "gain_bound_active": bound,
            }
        )
        done += 1
        if progress:
            progress(done, total)

    if "PAS" in controllers:
        for b in b_values:
            mp = ride_model(params.with_(seat_damping_N_s_m=float(b)))
            record("PAS", None, float(b), np.zeros((1, 10)), mp)
    model = ride_model(params)
    if "FAS" in controllers:
        for q in q_values:
            record("FAS", float(q), None, lqr_gain(model, float(q)), model)
    if "FASr" in controllers:
        for q, K in zip(q_values, reduced_gains(model, q_values)):  # solved together
            F = K[0, [I_ZSS, I_VSEAT]]
            record("FASr", float(q), None, K, model, fasr_bound_active(params, F))
    return pd.DataFrame(rows)


def _interp_by_stroke(df, ctrl, strokes, col="rms_seat_accel_m_s2"):
    d = df[df["controller"] == ctrl].sort_values("rms_stroke_m")
    return np.interp(strokes, d["rms_stroke_m"], d[col], left=np.nan, right=np.nan)


def tradeoff_summary(df, params: RideParameters, road_class: str) -> dict:
    """The paper's claims, in this model's numbers."""
    pas = df[df["controller"] == "PAS"]
    fas = df[df["controller"] == "FAS"]
    out: dict = {"road_class": road_class, "speed_m_s": params.speed_m_s}
    if len(pas):
        best = pas.loc[pas["rms_seat_accel_m_s2"].idxmin()]
        out["best_passive"] = {
            "seat_damping_N_s_m": float(best["seat_damping_N_s_m"]),
            "rms_seat_accel_m_s2": float(best["rms_seat_accel_m_s2"]),
            "rms_stroke_m": float(best["rms_stroke_m"]),
        }
        for b in PAPER_SEAT_DAMPING_N_S_M:
            mp = ride_model(params.with_(seat_damping_N_s_m=b))
            r = rms_covariance(
                mp, np.zeros((1, 10)), road_velocity_intensity(road_class, params.speed_m_s)
            )
            out[f"passive_b_{b:.0e}"] = {
                "rms_seat_accel_m_s2": r["seat_accel"],
                "rms_stroke_m": r["stroke"],
            }
    if len(fas) and len(pas):
        strokes = np.array([1.0, 2.0, 3.0]) * out["best_passive"]["rms_stroke_m"]
        acc = _interp_by_stroke(df, "FAS", strokes)
        out["fas_reduction_vs_best_passive"] = [
            {
                "rms_stroke_m": float(s),
                "reduction": float(1 - a / out["best_passive"]["rms_seat_accel_m_s2"]),
            }
            for s, a in zip(strokes, acc)
            if np.isfinite(a)
        ]
        d = fas.sort_values("rms_stroke_m")
        red = 1 - d["rms_seat_accel_m_s2"].to_numpy() / out["best_passive"]["rms_seat_accel_m_s2"]
        out["fas_rms_stroke_for_90pct_reduction_m"] = (
            float(np.interp(0.9, red, d["rms_stroke_m"].to_numpy())) if red.max() >= 0.9 else None
        )
    if len(fas) and len(df[df["controller"] == "FASr"]):
        s = np.sort(fas["rms_stroke_m"].to_numpy())
        ratio = _interp_by_stroke(df, "FASr", s) / _interp_by_stroke(df, "FAS", s)
        ok = np.isfinite(ratio)
        out["fasr_over_fas_at_equal_stroke"] = {
            "median": float(np.median(ratio[ok])),
            "max": float(np.max(ratio[ok])),
            "max_at_rms_stroke_m": float(s[ok][np.argmax(ratio[ok])]),
            "stroke_range_m": [float(s[ok].min()), float(s[ok].max())],
        }
    model = ride_model(params)
    W = road_velocity_intensity(road_class, params.speed_m_s)
    readings = {}
    for scaling in ("si", "per_g2"):
        r_fas = rms_covariance(model, lqr_gain(model, q_from_paper(PAPER_Q["FAS"], scaling)), W)
        r_fasr = rms_covariance(
            model, reduced_gain(model, q_from_paper(PAPER_Q["FASr"], scaling)), W
        )
        readings[scaling] = {
            "FAS_q1e4_rms_stroke_m": r_fas["stroke"],
            "FASr_q5e4_rms_stroke_m": r_fasr["stroke"],
            "FAS_q1e4_rms_seat_accel_m_s2": r_fas["seat_accel"],
            "FASr_q5e4_rms_seat_accel_m_s2": r_fasr["seat_accel"],
        }
    out["paper_q_readings"] = readings
    return out
