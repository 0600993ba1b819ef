"""Plotly figures shared by the CLI and the dashboard (no physics here: inputs are computed
results)."""

from __future__ import annotations

import numpy as np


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


# the one place where plotted traces are thinned: lines by min-max decimation (every peak kept),
# clouds of points by an even stride
DISPLAY_POINTS = 600  # a time response is drawn with at most this many points per trace
SCATTER_POINTS = 6000  # a cloud of samples is drawn with at most this many points
RESIDUAL_POINTS = 4000  # a residual over a whole log, min-max decimated


def display_points(x, y, max_points: int = DISPLAY_POINTS):
    """``(x, y)`` thinned for drawing, keeping every bucket's minimum and maximum in time order,
    so that no peak of the response is lost (min-max decimation); short series pass unchanged."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    n = len(y)
    if n <= max_points:
        return x, y
    buckets = max(1, max_points // 2)
    edges = np.linspace(0, n, buckets + 1).astype(int)
    idx = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        if hi <= lo:
            continue
        seg = y[lo:hi]
        a, b = lo + int(np.argmin(seg)), lo + int(np.argmax(seg))
        idx.extend(sorted({a, b}))
    idx = np.asarray(sorted(set(idx + [0, n - 1])))
    return x[idx], y[idx]


def sample_points(x, y, max_points: int = SCATTER_POINTS):
    """``(x, y)`` thinned to at most ``max_points`` by an even stride (for a scatter of samples,
    where no single point matters); short series pass unchanged."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    step = max(1, -(-len(y) // max_points))
    return x[::step], y[::step]


def scenario_figure(sims: dict):
    """The eight panels of the paper's Figures 4-5 for several controllers (``{name:
    DataFrame}``)."""
    from plotly.subplots import make_subplots

    panels = [
        ("heave_accel_m_s2", "(a) heave acceleration [m/s^2]"),
        ("pitch_accel_rad_s2", "(b) pitch acceleration [rad/s^2]"),
        ("seat_accel_m_s2", "(c) seat acceleration [m/s^2]"),
        ("stroke_m", "(d) suspension stroke [mm]"),
        ("actuator_force_N", "(e) actuator force [N]"),
        ("stroke_velocity_m_s", "(f) suspension velocity [m/s]"),
        ("ground_velocity_front_m_s", "(g) ground velocity, front [m/s]"),
        ("road_front_m", "(h) road profile [mm]"),
    ]
    fig = make_subplots(rows=4, cols=2, subplot_titles=[p[1] for p in panels])
    for j, (name, df) in enumerate(sims.items()):
        for i, (col, _) in enumerate(panels):
            # lengths in mm, as everywhere in the app (the glossary's unit)
            scale = 1e3 if col.endswith("_m") else 1.0
            xs, ys = display_points(df["time_s"], scale * df[col])
            fig.add_scatter(
                x=xs,
                y=ys,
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
    """Plotly figure of each channel's residual before and after the added effects (decimated),
    named and in the unit of the log's mechanism (a linear axis's force in N, a seat's torque in
    N m); a channel whose residual is zero to round-off (nothing to see) is left out."""
    from plotly.subplots import make_subplots

    from ..identify.results.report import contract_names

    names, keys, _ = contract_names(diag.contexts[0].mechanism)
    units = {"_Nm": "N m", "_N": "N", "_m": "m"}

    def label(ch):
        # the loop's RMS keys (designspace.identify.methods.loop), renamed by the mechanism
        own = "torque_rms_Nm" if ch == "torque" else "position_rms_m"
        key = keys.get(own, own)
        unit = next((u for suffix, u in units.items() if key.endswith(suffix)), "")
        return names.get(ch, ch), unit

    def informative(ch):
        prob, after = diag.residuals_after[ch]
        scale = max(float(np.max(np.abs(prob.y[prob.mask]), initial=0.0)), 1e-300)
        return scale > 1e-12 * max(1.0, float(np.max(np.abs(after[prob.mask]), initial=0.0)))

    channels = [ch for ch in diag.residuals_after if informative(ch)] or list(diag.residuals_after)
    fig = make_subplots(
        rows=max(1, len(channels)),
        cols=1,
        subplot_titles=[f"{label(ch)[0]} residual" for ch in channels],
    )
    for i, ch in enumerate(channels, start=1):
        prob, after = diag.residuals_after[ch]
        t = np.concatenate([c.t for c in prob.ctxs])
        m = prob.mask
        name, unit = label(ch)
        for y, when in ((prob.y, "before"), (after, "after")):
            xs, ys = display_points(t[m], y[m], RESIDUAL_POINTS)
            fig.add_scatter(x=xs, y=ys, name=f"{name} {when}", mode="lines", row=i, col=1)
        fig.update_yaxes(title_text=f"{name} residual [{unit}]", row=i, col=1)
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
        "seat acceleration [m/s^2]",  # as in the checks and the ride page (the glossary's unit)
        [("accel_max_m_s2", "max torque"), ("accel_rated_m_s2", "rated torque")],
        "seat_accel_m_s2",
        1.0,
    ),
    "frequency": (
        "Drivetrain mode (Eq. 12)",
        "frequency [Hz]",
        [("frequency_high_Hz", "drivetrain mode")],
        "bandwidth_Hz",
        1.0,
    ),
}


_COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd")
_DASHES = ("solid", "dash", "dot", "dashdot")


def _envelope_traces(panel, envelope, name, others, axes: str = ""):
    """The traces of one envelope panel as plain plotly dicts (``axes``: "" or "2", "3", ... for
    a subplot's axes)."""
    _, _, traces, _, scale = _ENVELOPE_PANELS[panel]
    out = []
    for dash, (nm, env) in zip(_DASHES, [(name, envelope), *(others or {}).items()]):
        pos_mm = (np.asarray(env["seat_position_m"], dtype=float) * 1e3).tolist()
        for (key, label), colour in zip(traces, _COLOURS):
            out.append(
                {
                    "type": "scatter",
                    "mode": "lines",
                    "x": pos_mm,
                    "y": (np.asarray(env[key], dtype=float) * scale).tolist(),
                    "name": label if nm is None else f"{nm}: {label}",
                    "line": {"dash": dash, "color": colour},
                    "xaxis": "x" + axes,
                    "yaxis": "y" + axes,
                }
            )
    return out


def _requirement_line(panel, requirements, axes: str = ""):
    """The requirement as a dashed horizontal line across the panel, with its label."""
    _, _, _, req_attr, scale = _ENVELOPE_PANELS[panel]
    y = float(getattr(requirements, req_attr)) * scale
    xref = f"x{axes} domain"
    shape = {
        "type": "line",
        "xref": xref,
        "yref": "y" + axes,
        "x0": 0,
        "x1": 1,
        "y0": y,
        "y1": y,
        "line": {"dash": "dash", "color": "#444", "width": 1.5},
    }
    note = {
        "text": "requirement",
        "xref": xref,
        "yref": "y" + axes,
        "x": 1,
        "y": y,
        "xanchor": "right",
        "yanchor": "bottom",
        "showarrow": False,
    }
    return shape, note


def _figure(spec: dict):
    """A plotly Figure from a spec built here, without plotly's per-property validation (tens of
    milliseconds a chart: the explorer redraws on every slider step). The tests validate every
    such spec in full (``go.Figure(fig.to_dict())``)."""
    import plotly.graph_objects as go

    return go.Figure(spec, _validate=False)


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
    title, y_title, _, _, _ = _ENVELOPE_PANELS[panel]
    shape, note = _requirement_line(panel, requirements)
    return _figure(
        {
            "data": _envelope_traces(panel, envelope, name, others),
            "layout": {
                "title": {"text": title},
                "xaxis": {"title": {"text": "seat position from centre [mm]"}},
                "yaxis": {"title": {"text": y_title}},
                "shapes": [shape],
                "annotations": [note],
            },
        }
    )


def envelopes_figure(envelope: dict, requirements, name: str | None = None, others=None):
    """The three envelope panels (force, acceleration, drivetrain mode) side by side in one
    figure: one chart to redraw when a slider moves, instead of three."""
    return _figure(envelopes_spec(envelope, requirements, name, others))


def envelopes_spec(envelope: dict, requirements, name: str | None = None, others=None) -> dict:
    """:func:`envelopes_figure`'s record (``data`` and ``layout``), for a chart drawn in the
    browser without building a plotly Figure in Python (:func:`.live_chart.live_chart`)."""
    panels = ("force", "accel", "frequency")
    gap = 0.07
    width = (1 - gap * (len(panels) - 1)) / len(panels)
    data, shapes, notes, layout = [], [], [], {}
    for i, panel in enumerate(panels):
        axes = "" if i == 0 else str(i + 1)
        title, y_title = _ENVELOPE_PANELS[panel][:2]
        for tr in _envelope_traces(panel, envelope, name, others, axes):
            tr["legendgroup"] = tr["name"]
            tr["showlegend"] = i == 0 or panel == "frequency"
            data.append(tr)
        shape, note = _requirement_line(panel, requirements, axes)
        shapes.append(shape)
        notes.append(note)
        x0 = i * (width + gap)
        layout[f"xaxis{axes}"] = {
            "domain": [x0, x0 + width],
            "anchor": "y" + axes,
            "title": {"text": "seat position from centre [mm]"},
        }
        layout[f"yaxis{axes}"] = {"anchor": "x" + axes, "title": {"text": y_title}}
        notes.append(  # the panel's title above it
            {
                "text": title,
                "xref": "paper",
                "yref": "paper",
                "x": x0 + width / 2,
                "y": 1.0,
                "xanchor": "center",
                "yanchor": "bottom",
                "showarrow": False,
                "font": {"size": 16},
            }
        )
    layout.update(
        shapes=shapes,
        annotations=notes,
        height=480,
        margin={"l": 60, "r": 20, "t": 60, "b": 130},
        legend={"orientation": "h", "y": -0.28, "x": 0},
    )
    return {"data": data, "layout": layout}


def compare_checks_frame(evaluations: dict):
    """Several evaluations' checks side by side, matched by name: per design its value, its own
    limit and whether it passes (a check one design lacks is blank there), in the unit a person
    reads; the checks that any design fails first."""
    import pandas as pd

    from .format import display, display_unit, fmt, limit_text

    names = list(evaluations)
    by_name = {n: {c.name: c.as_dict() for c in evaluations[n].checks} for n in names}
    order = list(dict.fromkeys(k for n in names for k in by_name[n]))
    rows = []
    for check in order:
        unit = next(by_name[n][check]["unit"] for n in names if check in by_name[n])
        row = {"check": check, "unit": display_unit(unit)}
        failed = False
        for n in names:
            c = by_name[n].get(check)
            if c is None:
                row.update({n: "", f"{n} limit": "", f"{n} passed": None})
                continue
            value, _ = display(c["value"], unit)
            limit, _ = display(c["limit"], unit)
            row[n] = fmt(value)
            row[f"{n} limit"] = limit_text(limit)
            row[f"{n} passed"] = bool(c["passed"])
            failed |= not c["passed"] and c["severity"] == "required"
        row["_k"] = not failed
        rows.append(row)
    df = pd.DataFrame(rows)
    return df.sort_values("_k", kind="stable").drop(columns="_k").reset_index(drop=True)


def checks_frame(evaluation):
    """An evaluation's checks as a table for people (:func:`checks_table`)."""
    return checks_table([c.as_dict() for c in evaluation.checks])


def checks_table(checks):
    """Checks (``Check.as_dict()`` records) as a table for people: values and limits in the unit
    a person reads (stresses in MPa, lengths in mm), a range as "lo to hi", failed required
    checks first, then failed advisory ones."""
    import pandas as pd

    from .format import display, fmt, limit_text

    rows = []
    for c in checks:
        value, unit = display(c["value"], c["unit"])
        limit, _ = display(c["limit"], c["unit"])
        rows.append(
            {
                "check": c["name"],
                "value": fmt(value),
                "limit": limit_text(limit),
                "unit": unit,
                "passed": bool(c["passed"]),
                "severity": c["severity"],
                "note": c["note"],
            }
        )
    df = pd.DataFrame(rows)
    key = [(p, s != "required") for p, s in zip(df["passed"], df["severity"])]
    return (
        df.assign(_k=key).sort_values("_k", kind="stable").drop(columns="_k").reset_index(drop=True)
    )


def failed_checks(evaluation) -> list[str]:
    """Names of the required checks an evaluation fails (for a banner)."""
    return [c.name for c in evaluation.checks if not c.passed and c.severity == "required"]


def parallel_coordinates_figure(df, dimensions, colour_by: str, hover: str = "trial"):
    """Parallel coordinates drawn as SVG lines (plotly's ``parcoords`` draws through WebGL, which
    costs seconds in a browser without a GPU): one line per row of ``df``, each axis scaled to
    its column's range with the range written at both ends, lines coloured by ``colour_by``
    (Viridis) and the row's ``hover`` column shown on hover.

    ``dimensions`` is a list of ``(column, label, scale)``: the axis shows ``column * scale``.
    """
    from plotly.colors import sample_colorscale

    cols = [(c, label, s, np.asarray(df[c], dtype=float) * s) for c, label, s in dimensions]
    spans = [(float(np.nanmin(v)), float(np.nanmax(v))) for *_, v in cols]
    cv = np.asarray(df[colour_by], dtype=float)
    lo_c, hi_c = float(np.nanmin(cv)), float(np.nanmax(cv))
    where = (cv - lo_c) / (hi_c - lo_c) if hi_c > lo_c else np.zeros_like(cv)
    colours = sample_colorscale("Viridis", np.clip(np.nan_to_num(where), 0, 1).tolist())
    xs = list(range(len(cols)))
    data = []
    for i in range(len(df)):
        ys, raw = [], []
        for (_, _, _, v), (lo, hi) in zip(cols, spans):
            ys.append(float((v[i] - lo) / (hi - lo)) if hi > lo else 0.5)
            raw.append(f"{v[i]:.4g}")
        data.append(
            {
                "type": "scatter",
                "mode": "lines+markers",
                "x": xs,
                "y": ys,
                "line": {"color": colours[i], "width": 2},
                "marker": {"size": 5, "color": colours[i]},
                "customdata": raw,
                "name": f"{hover} {df[hover].iloc[i]}",
                "hovertemplate": "%{customdata}<extra>%{fullData.name}</extra>",
                "showlegend": False,
            }
        )
    notes = []
    for x, (_, _, _, _), (lo, hi) in zip(xs, cols, spans):
        for y, val, anchor in ((0, lo, "top"), (1, hi, "bottom")):
            notes.append(
                {
                    "x": x,
                    "y": y,
                    "text": f"{val:.4g}",
                    "showarrow": False,
                    "yanchor": anchor,
                    "font": {"size": 11},
                }
            )
    shapes = [
        {"type": "line", "x0": x, "x1": x, "y0": 0, "y1": 1, "line": {"color": "#888"}} for x in xs
    ]
    layout = {
        "xaxis": {
            "tickvals": xs,
            "ticktext": [label for _, label, _, _ in cols],
            "range": [-0.3, len(cols) - 0.7],
            "showgrid": False,
            "zeroline": False,
        },
        "yaxis": {"visible": False, "range": [-0.12, 1.12]},
        "shapes": shapes,
        "annotations": notes,
        "height": 420,
        "margin": {"l": 30, "r": 30, "t": 40, "b": 60},
        "title": {"text": f"The front on every objective (colour: {colour_by})"},
        "hovermode": "closest",
    }
    return _figure({"data": data, "layout": layout})
