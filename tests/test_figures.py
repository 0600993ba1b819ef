"""The envelope figures are built as plain plotly specs (no per-property validation, for speed):
here every spec is validated in full, and the traces carry the evaluation's numbers."""

from __future__ import annotations

import math
import re

import numpy as np
import plotly.graph_objects as go
import pytest

from designspace.catalogs import load_catalogs
from designspace.design.evaluate import evaluate
from designspace.design.paper import DESIGNS_DIR
from designspace.design.schema import load_design
from designspace.reporting.figures import envelope_figure, envelopes_figure


@pytest.fixture(scope="module")
def evaluations():
    cats = load_catalogs()
    return [
        evaluate(load_design(DESIGNS_DIR / f), None, cats)
        for f in ("design1_scott_russell.yaml", "design2_kempe.yaml")
    ]


def test_envelope_specs_are_valid_plotly(evaluations):
    e1, e2 = evaluations
    for fig in [
        envelopes_figure(e1.envelope, e1.requirements),
        envelopes_figure(e1.envelope, e1.requirements, name="one", others={"two": e2.envelope}),
        *(
            envelope_figure(p, e1.envelope, e1.requirements)
            for p in ("force", "accel", "frequency")
        ),
    ]:
        go.Figure(fig.to_dict())  # raises on any invalid property


def test_envelope_traces_carry_the_evaluation(evaluations):
    e1, e2 = evaluations
    fig = envelopes_figure(e1.envelope, e1.requirements, name="one", others={"two": e2.envelope})
    d = go.Figure(fig.to_dict())
    by_name = {(t.name, t.xaxis): t for t in d.data}
    # the acceleration panel (second axes) in m/s^2 as in the checks, the positions in mm
    acc = by_name[("one: max torque", "x2")]
    np.testing.assert_allclose(acc.y, np.asarray(e1.envelope["accel_max_m_s2"]))
    assert d.layout.yaxis2.title.text == "seat acceleration [m/s^2]"
    np.testing.assert_allclose(acc.x, np.asarray(e1.envelope["seat_position_m"]) * 1e3)
    other = by_name[("two: max torque", "x")]
    assert other.line.dash == "dash"
    np.testing.assert_allclose(other.y, e2.envelope["force_max_N"])
    # one requirement line per panel at the requirement's value
    ys = sorted(s.y0 for s in d.layout.shapes)
    req = e1.requirements
    expected = sorted([req.seat_force_N, req.seat_accel_m_s2, req.bandwidth_Hz])
    np.testing.assert_allclose(ys, expected)
    # three panels side by side, not overlapping
    doms = [d.layout[k].domain for k in ("xaxis", "xaxis2", "xaxis3")]
    assert all(a[1] < b[0] for a, b in zip(doms, doms[1:]))


def test_parallel_coordinates_scale_each_axis_to_its_range():
    import pandas as pd

    from designspace.reporting.figures import parallel_coordinates_figure

    df = pd.DataFrame({"trial": [3, 7, 9], "mass": [10.0, 20.0, 15.0], "lever_m": [0.2, 0.3, 0.1]})
    fig = parallel_coordinates_figure(
        df, [("mass", "mass [kg]", 1.0), ("lever_m", "lever [mm]", 1e3)], colour_by="mass"
    )
    d = go.Figure(fig.to_dict())  # a valid plotly spec
    assert [t.name for t in d.data] == ["trial 3", "trial 7", "trial 9"]
    np.testing.assert_allclose([t.y for t in d.data], [[0, 0.5], [1, 1], [0.5, 0]])
    assert d.data[0].customdata[1] == "200"  # the axis in the scaled unit (mm)
    texts = {a.text for a in d.layout.annotations}
    assert {"10", "20", "100", "300"} <= texts  # each axis's range at its ends
    assert d.data[0].line.color != d.data[1].line.color  # coloured by the column


def test_display_points_keep_every_peak():
    from designspace.reporting.figures import display_points

    t = np.linspace(0, 10, 20001)
    y = np.sin(2 * np.pi * 3 * t) * np.exp(-0.2 * t)
    y[12345] = 5.0  # a one-sample spike
    xs, ys = display_points(t, y, 1000)
    assert len(xs) <= 1002 and np.all(np.diff(xs) > 0)
    assert ys.max() == 5.0 and ys.min() == y.min()
    # short series are drawn as they are
    xs, ys = display_points(t[:50], y[:50], 1000)
    np.testing.assert_array_equal(ys, y[:50])


def test_residual_figure_names_channels_as_the_log_s_mechanism_does():
    from designspace.identify.methods.loop import identify_logs
    from designspace.reporting.figures import residual_figure
    from designspace.reporting.precompute import virtual_rig_example

    fig = residual_figure(identify_logs([virtual_rig_example("(none)")]))
    titles = {a.text for a in fig.layout.annotations}
    axes = {fig.layout[k].title.text for k in fig.layout if k.startswith("yaxis")}
    assert "torque residual" in titles and "torque residual [N m]" in axes
    assert all("[N m]" not in a for a in axes if a.startswith("position"))


def test_a_linear_axis_residual_is_a_force_in_newtons():
    from pathlib import Path

    from designspace.identify.data.logs import read_log
    from designspace.identify.methods.loop import identify_logs
    from designspace.reporting.figures import residual_figure

    log = Path(__file__).resolve().parent.parent / "examples" / "emps" / "emps_estimation.csv"
    if not log.exists():
        pytest.skip("the EMPS log (../shared/data/emps/) is not here")
    fig = residual_figure(identify_logs([read_log(log)]))
    assert [a.text for a in fig.layout.annotations] == ["force residual"]
    assert fig.layout.yaxis.title.text == "force residual [N]"
    assert {t.name for t in fig.data} == {"force before", "force after"}


def test_side_view_is_valid_and_to_scale():
    """The side view's record validates as plotly, and its drawing is to scale: the installation
    box is the requirements' length and height, the Scott-Russell long lever spans the lever
    length from the nut (on the base) to the seat joint at the central seat height [mm]."""
    from designspace.reporting.side_view import side_view_figure, side_view_spec

    design = load_design(DESIGNS_DIR / "design1_scott_russell.yaml")
    req = evaluate(design, None, load_catalogs()).requirements
    spec = side_view_spec(design, req)
    fig = side_view_figure(design, req)  # validated: raises on any invalid property
    assert [t.name for t in fig.data] == [t["name"] for t in spec["data"]]
    by_name = {t.name: t for t in fig.data}
    box = by_name["installation envelope"]
    assert np.ptp(box.x) == pytest.approx(req.installation_length_m * 1e3)
    assert np.ptp(box.y) == pytest.approx(req.installation_height_m * 1e3)
    g = design.geometry
    y_c_mm = 0.5e3 * (g.seat_height_low_m + g.seat_height_high_m)
    bar = by_name["long"]  # a rectangle of the lever's depth: its middle line is the lever
    mid_x = 0.5 * (np.asarray(bar.x[:2]) + np.asarray(bar.x[2:4][::-1]))
    mid_y = 0.5 * (np.asarray(bar.y[:2]) + np.asarray(bar.y[2:4][::-1]))
    assert math.hypot(*np.diff(mid_x), *np.diff(mid_y)) == pytest.approx(g.lever_length_m * 1e3)
    assert sorted(mid_y) == pytest.approx([0.0, y_c_mm])
    assert fig.layout.yaxis.scaleanchor == "x"


def test_markdown_table_escapes_cells():
    """A cell's "|" and line break cannot break the table: every row keeps its column count,
    and the cells read back as written (booleans as yes / **no**, floats to 4 digits)."""
    from designspace.reporting.format import markdown_table

    rows = [
        {"name": "a | b", "value": 1.234567, "passes": True},
        {"name": "two\nlines", "value": None, "passes": False},
    ]
    lines = markdown_table(rows).splitlines()
    assert len(lines) == 4
    cells = [re.split(r"(?<!\\)\|", ln)[1:-1] for ln in lines]
    assert {len(c) for c in cells} == {3}
    assert [c.strip() for c in cells[2]] == ["a \\| b", "1.235", "yes"]
    assert [c.strip() for c in cells[3]] == ["two lines", "-", "**no**"]
    assert markdown_table([]) == ""  # nothing to show: no table, no crash


@pytest.fixture(scope="module")
def lever_frames():
    """design1's charts at every 5 mm of lever length from 200 to 400 mm, compared with design2,
    and the frames made from them."""
    from designspace.reporting.lever_sweep import lever_sweep
    from designspace.reporting.live_chart import figure_frames

    cats = load_catalogs()
    d1 = load_design(DESIGNS_DIR / "design1_scott_russell.yaml")
    e2 = evaluate(load_design(DESIGNS_DIR / "design2_kempe.yaml"), None, cats)
    req = evaluate(d1, None, cats).requirements
    levers_mm = np.arange(200.0, 401.0, 5.0)
    names = [f"one at {v:g}" for v in levers_mm]
    envs, sides = lever_sweep(d1, req, cats, levers_mm / 1e3, names, {"two": e2.envelope})
    return d1, req, levers_mm, envs, sides, figure_frames(envs, list(levers_mm))


def test_lever_sweep_draws_what_evaluate_gives(lever_frames):
    """Each lever length's envelopes (one batched call) are the ones evaluate() gives for that
    design, drawn by the same record builder."""
    from designspace.reporting.figures import envelopes_spec

    d1, req, levers_mm, envs, _, _ = lever_frames
    cats = load_catalogs()
    for k in (0, len(levers_mm) // 2, len(levers_mm) - 1):
        geometry = d1.geometry.model_copy(update={"lever_length_m": levers_mm[k] / 1e3})
        ev = evaluate(d1.model_copy(update={"geometry": geometry}), None, cats)
        e2 = evaluate(load_design(DESIGNS_DIR / "design2_kempe.yaml"), None, cats)
        want = envelopes_spec(ev.envelope, req, f"one at {levers_mm[k]:g}", {"two": e2.envelope})
        for got, exp in zip(envs[k]["data"], want["data"]):
            assert got["name"] == exp["name"]
            np.testing.assert_allclose(got["y"], exp["y"], rtol=1e-12)


def test_frames_rebuild_every_record(lever_frames):
    """A frame put back into the reference is the record it was made from (each curve to the
    frames' six digits of its largest value); only what differs between lever lengths is
    carried per frame: the edited design's curves and names, never the compared design's or
    the axes' titles."""
    from designspace.reporting.live_chart import FRAME_DIGITS, _plain, frame_record

    _, _, levers_mm, envs, _, fr = lever_frames
    assert fr["values"] == list(levers_mm)
    moving = {(j, p) for j, p in fr["data_props"]}
    names = [t["name"] for t in envs[0]["data"]]
    assert {names[j] for j, _ in moving} == {n for n in names if n.startswith("one at")}
    assert {p for _, p in moving} == {"y", "name", "legendgroup"} and fr["layout_props"] == []
    for k in range(len(levers_mm)):
        got, want = frame_record(fr, k), _plain(envs[k])
        for j, (a, b) in enumerate(zip(got["data"], want["data"])):
            assert a.keys() == b.keys() and a["name"] == b["name"]
            scale = max(abs(np.asarray([e["data"][j]["y"] for e in envs], float)).max(), 1e-300)
            tol = 0.5 * 10.0 ** (math.floor(math.log10(scale)) + 1 - FRAME_DIGITS)
            np.testing.assert_allclose(a["y"], b["y"], rtol=0, atol=tol * (1 + 1e-9))
        assert got["layout"] == want["layout"]


def test_frames_axis_ranges_hold_every_frame(lever_frames):
    """One range per axis serves every frame: each frame's curves and each requirement line lie
    inside it, with room to spare."""
    _, req, _, envs, sides, fr = lever_frames
    from designspace.reporting.live_chart import axis_ranges

    for specs, ranges in ((envs, fr["ranges"]), (sides, axis_ranges(sides))):
        for spec in specs:
            for t in spec["data"]:
                for c in ("x", "y"):
                    lo, hi = ranges[c + "axis" + t.get(c + "axis", c)[1:]]
                    v = np.asarray(t[c], dtype=float)
                    assert lo < v.min() and v.max() < hi
    lo, hi = fr["ranges"]["yaxis"]  # the force panel holds the force requirement
    assert lo < req.seat_force_N < hi


def test_frames_refuse_records_of_another_shape(lever_frames):
    """Records with a different set of traces cannot be frames of one chart: none are made."""
    from designspace.reporting.live_chart import figure_frames

    _, _, levers_mm, envs, _, _ = lever_frames
    fewer = {**envs[1], "data": envs[1]["data"][:-1]}
    assert figure_frames([envs[0], fewer], [levers_mm[0], levers_mm[1]]) is None
    assert figure_frames(envs[:2], [levers_mm[0]]) is None
