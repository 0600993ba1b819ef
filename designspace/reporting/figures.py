"""Plotly figures shared by the CLI and the dashboard (no physics here: inputs are computed
results)."""

from __future__ import annotations

import numpy as np

from ..constants import GRAVITY_M_S2


def tradeoff_figure(df, measure: str = "rms_seat_accel_m_s2"):
    """Plotly figure like the paper's Figure 3: RMS seat acceleration against RMS stroke."""
    import plotly.graph_objects as go

    fig = go.Figure()
    for ctrl, style in (("PAS", "dot"), ("FAS", "solid"), ("FASr", "dash")):
        d = df[df["controller"] == ctrl].sort_values("rms_stroke_m")
        if len(d):
            label = d["seat_damping_N_s_m"] if ctrl == "PAS" else d["q"]
            fig.add_scatter(
                x=d["rms_stroke_m"] * 1e3,
                y=d[measure],
                mode="lines+markers",
                name=ctrl,
                line={"dash": style},
                text=[f"{'b_ss' if ctrl == 'PAS' else 'q'} = {v:.3g}" for v in label],
            )
    fig.update_layout(
        xaxis_title="RMS seat stroke [mm]",
        yaxis_title=measure.replace("_", " "),
        title="Comfort against stroke (covariance analysis)",
    )
    return fig


def scenario_figure(sims: dict):
    """The eight panels of the paper's Figures 4-5 for several controllers (``{name:
    DataFrame}``)."""
    from plotly.subplots import make_subplots

    panels = [
        ("heave_accel_m_s2", "(a) heave acceleration [m/s^2]"),
        ("pitch_accel_rad_s2", "(b) pitch acceleration [rad/s^2]"),
        ("seat_accel_m_s2", "(c) seat acceleration [m/s^2]"),
        ("stroke_m", "(d) suspension stroke [m]"),
        ("actuator_force_N", "(e) actuator force [N]"),
        ("stroke_velocity_m_s", "(f) suspension velocity [m/s]"),
        ("ground_velocity_front_m_s", "(g) ground velocity, front [m/s]"),
        ("road_front_m", "(h) road profile [m]"),
    ]
    fig = make_subplots(rows=4, cols=2, subplot_titles=[p[1] for p in panels])
    for j, (name, df) in enumerate(sims.items()):
        for i, (col, _) in enumerate(panels):
            fig.add_scatter(
                x=df["time_s"],
                y=df[col],
                name=name,
                legendgroup=name,
                showlegend=(i == 0),
                row=i // 2 + 1,
                col=i % 2 + 1,
                line={"color": ["#444", "#1f77b4", "#d62728"][j % 3]},
            )
    fig.update_xaxes(title_text="time [s]", row=4)
    fig.update_layout(height=1000, title="Time responses")
    return fig


def residual_figure(diag):
    """Plotly figure of each channel's residual before and after the added effects (decimated)."""
    from plotly.subplots import make_subplots

    channels = list(diag.residuals_after)
    fig = make_subplots(
        rows=max(1, len(channels)), cols=1, subplot_titles=[f"{ch} residual" for ch in channels]
    )
    for i, ch in enumerate(channels, start=1):
        prob, after = diag.residuals_after[ch]
        t = np.concatenate([c.t for c in prob.ctxs])
        step = max(1, len(t) // 20000)
        m = prob.mask
        fig.add_scatter(
            x=t[m][::step], y=prob.y[m][::step], name=f"{ch} before", mode="lines", row=i, col=1
        )
        fig.add_scatter(
            x=t[m][::step], y=after[m][::step], name=f"{ch} after", mode="lines", row=i, col=1
        )
        fig.update_yaxes(title_text="N m" if ch == "torque" else "m", row=i, col=1)
    fig.update_layout(
        height=380 * max(1, len(channels)),
        title="Residual (measured - model) before and after the added effects",
    )
    return fig


# ----------------------------------------------------------------------------- design envelopes
_ENVELOPE_PANELS = {
    # name: (title, y-axis title, [(envelope key, trace label)], requirement attribute, scale)
    "force": (
        "Seat force (Eq. 9)",
        "seat force [N]",
        [("force_max_N", "max torque"), ("force_rated_N", "rated torque")],
        "seat_force_N",
        1.0,
    ),
    "accel": (
        "Seat acceleration (Eq. 9)",
        "seat acceleration [g]",
        [("accel_max_m_s2", "max torque"), ("accel_rated_m_s2", "rated torque")],
        "seat_accel_m_s2",
        1 / GRAVITY_M_S2,
    ),
    "frequency": (
        "Drivetrain mode (Eq. 12)",
        "frequency [Hz]",
        [("frequency_high_Hz", "drivetrain mode")],
        "bandwidth_Hz",
        1.0,
    ),
}


def envelope_figure(
    panel: str,
    envelope: dict,
    requirements,
    name: str | None = None,
    others: dict | None = None,
):
    """One envelope over the stroke (force, acceleration or drivetrain mode) and its requirement.

    ``envelope`` is :func:`designspace.design.evaluate.envelope` output (or its JSON form);
    ``requirements`` a :class:`~designspace.design.schema.Requirements`; ``others`` maps the
    names of designs to compare with to their envelopes (drawn dashed, same colours per trace).
    """
    import plotly.graph_objects as go

    title, y_title, traces, req_attr, scale = _ENVELOPE_PANELS[panel]
    fig = go.Figure()
    colours = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd")
    for dash, (nm, env) in zip(
        ("solid", "dash", "dot", "dashdot"), [(name, envelope), *(others or {}).items()]
    ):
        pos_mm = np.asarray(env["seat_position_m"], dtype=float) * 1e3
        for (key, label), colour in zip(traces, colours):
            y = np.asarray(env[key], dtype=float) * scale
            fig.add_scatter(
                x=pos_mm,
                y=y,
                name=label if nm is None else f"{nm}: {label}",
                line={"dash": dash, "color": colour},
            )
    fig.add_hline(
        y=getattr(requirements, req_attr) * scale, line_dash="dash", annotation_text="requirement"
    )
    fig.update_layout(
        title=title, xaxis_title="seat position from centre [mm]", yaxis_title=y_title
    )
    return fig


def envelopes_figure(envelope: dict, requirements, name: str | None = None, others=None):
    """The three envelope panels (force, acceleration, drivetrain mode) side by side in one
    figure: one chart to redraw when a slider moves, instead of three."""
    from plotly.subplots import make_subplots

    panels = ("force", "accel", "frequency")
    fig = make_subplots(rows=1, cols=3, subplot_titles=[_ENVELOPE_PANELS[p][0] for p in panels])
    for col, panel in enumerate(panels, start=1):
        single = envelope_figure(panel, envelope, requirements, name=name, others=others)
        for tr in single.data:
            tr.legendgroup = tr.name
            tr.showlegend = col == 1 or panel == "frequency"
            fig.add_trace(tr, row=1, col=col)
        req = _ENVELOPE_PANELS[panel]
        fig.add_hline(
            y=getattr(requirements, req[3]) * req[4],
            line_dash="dash",
            annotation_text="requirement",
            row=1,
            col=col,
        )
        fig.update_xaxes(title_text="seat position from centre [mm]", row=1, col=col)
        fig.update_yaxes(title_text=req[1], row=1, col=col)
    fig.update_layout(
        height=480,
        margin={"l": 60, "r": 20, "t": 60, "b": 130},
        legend={"orientation": "h", "y": -0.28, "x": 0},
    )
    return fig


def compare_checks_frame(evaluations: dict):
    """Several evaluations' checks side by side: one row per check, value and pass per design,
    the checks that any design fails first."""
    import pandas as pd

    from .format import fmt

    names = list(evaluations)
    first = evaluations[names[0]]
    rows = []
    for i, c in enumerate(first.checks):
        row = {"check": c.name, "unit": c.unit, "limit": fmt(c.as_dict()["limit"])}
        failed = False
        for n in names:
            other = evaluations[n].checks[i] if i < len(evaluations[n].checks) else None
            ok = other is not None and other.name == c.name
            row[n] = f"{fmt(other.value)} {'pass' if other.passed else 'FAIL'}" if ok else "-"
            failed |= ok and not other.passed and other.severity == "required"
        row["_k"] = not failed
        rows.append(row)
    df = pd.DataFrame(rows)
    return df.sort_values("_k", kind="stable").drop(columns="_k").reset_index(drop=True)


def checks_frame(evaluation):
    """An evaluation's checks as a table for people: numbers formatted, failed required checks
    first."""
    import pandas as pd

    from .format import fmt

    rows = [
        {
            "check": c.name,
            "value": fmt(c.value),
            "limit": fmt(c.as_dict()["limit"]),
            "unit": c.unit,
            "passed": bool(c.passed),
            "severity": c.severity,
            "note": c.note,
        }
        for c in evaluation.checks
    ]
    df = pd.DataFrame(rows)
    key = [(p, s != "required") for p, s in zip(df["passed"], df["severity"])]
    return (
        df.assign(_k=key).sort_values("_k", kind="stable").drop(columns="_k").reset_index(drop=True)
    )


def failed_checks(evaluation) -> list[str]:
    """Names of the required checks an evaluation fails (for a banner)."""
    return [c.name for c in evaluation.checks if not c.passed and c.severity == "required"]
