"""The design seen from the side, to scale (the explorer's drawing): the installation envelope,
the levers as bars of their section's in-plane depth at the central seat height, a spring's coil
(outer diameter) with its arm to the seat, and the seat's travel."""

from __future__ import annotations

import math

import numpy as np
import plotly.graph_objects as go

from ..design.schema import Design, Requirements
from ..models.mechanisms import get_mechanism


def _bar(x0, y0, x1, y1, depth_m):
    """A lever as a rectangle of its in-plane depth between its joints [m]."""
    dx, dy = x1 - x0, y1 - y0
    n = math.hypot(dx, dy) or 1.0
    ox, oy = -dy / n * depth_m / 2, dx / n * depth_m / 2
    xs = [x0 + ox, x1 + ox, x1 - ox, x0 - ox, x0 + ox]
    ys = [y0 + oy, y1 + oy, y1 - oy, y0 - oy, y0 + oy]
    return xs, ys


def _lever_lines(design: Design, y: float) -> list[tuple[str, tuple, float]]:
    """(name, (x0, y0, x1, y1), in-plane depth) of each lever at seat height ``y`` [m]."""
    depth = {lv.name: lv.width_m for lv in design.levers}
    mech = get_mechanism(design.mechanism)
    return [
        (name, ends, depth.get(name, 0.01))
        for name, ends in mech.side_view(y, design.geometry.lever_length_m)
    ]


def side_view_spec(design: Design, requirements: Requirements) -> dict:
    """The side view of ``design`` at its central seat height, to scale [mm], as a plotly figure
    record (``data`` and ``layout``; built without plotly's per-property validation, which costs
    more than the drawing on an explorer step: :func:`side_view_figure` validates it).

    Parameters
    ----------
    design : Design
        The design.
    requirements : Requirements
        Its installation envelope.

    Returns
    -------
    dict
        Envelope, levers, spring and seat travel, equal axis scales.
    """
    g, sp, r = design.geometry, design.spring, requirements
    y_c = 0.5 * (g.seat_height_low_m + g.seat_height_high_m)
    mm = 1e3
    box_x = [-0.5 * r.installation_length_m, 0.5 * r.installation_length_m]
    data = [
        {
            "type": "scatter",
            "x": np.array([box_x[0], box_x[1], box_x[1], box_x[0], box_x[0]]) * mm,
            "y": np.array([0, 0, r.installation_height_m, r.installation_height_m, 0]) * mm,
            "mode": "lines",
            "line": {"dash": "dot", "color": "grey"},
            "name": "installation envelope",
        }
    ]
    for name, (x0, y0, x1, y1), depth in _lever_lines(design, y_c):
        xs, ys = _bar(x0, y0, x1, y1, depth)
        data.append(
            {
                "type": "scatter",
                "x": np.array(xs) * mm,
                "y": np.array(ys) * mm,
                "fill": "toself",
                "mode": "lines",
                "name": name,
            }
        )
    # a spring: its coil on the base behind the seat joint, its arm reaching the seat joint
    # (where the arm is shorter than the coil's height to the seat, the coil is drawn at the
    # seat height)
    R = 0.5 * (sp.coil_diameter_m + sp.wire_diameter_m)
    rise = y_c - R
    cy = R if abs(rise) < sp.arm_length_m else y_c
    cx = -math.sqrt(max(sp.arm_length_m**2 - (y_c - cy) ** 2, 0.0))
    t = np.linspace(0, 2 * math.pi, 73)
    data += [
        {
            "type": "scatter",
            "x": (cx + R * np.cos(t)) * mm,
            "y": (cy + R * np.sin(t)) * mm,
            "mode": "lines",
            "name": "spring coil (outer diameter)",
        },
        {
            "type": "scatter",
            "x": np.array([cx, 0.0]) * mm,
            "y": np.array([cy, y_c]) * mm,
            "mode": "lines",
            "line": {"width": 4},
            "name": "spring arm",
        },
        {
            "type": "scatter",
            "x": [0, 0],
            "y": np.array([g.seat_height_low_m, g.seat_height_high_m]) * mm,
            "mode": "lines+markers",
            "line": {"width": 6, "color": "black"},
            "name": "seat joint travel",
        },
    ]
    layout = {
        "title": {"text": f"{design.name}: side view at the central seat height, to scale"},
        "xaxis": {"title": {"text": "length [mm]"}},
        "yaxis": {"title": {"text": "height [mm]"}, "scaleanchor": "x", "scaleratio": 1},
        "height": 420,
        "margin": {"t": 50, "b": 40},
    }
    return {"data": data, "layout": layout}


def side_view_figure(design: Design, requirements: Requirements) -> go.Figure:
    """:func:`side_view_spec` as a plotly Figure, every property validated."""
    return go.Figure(side_view_spec(design, requirements))
