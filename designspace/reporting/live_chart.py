"""A plotly chart that a rerun updates in place (``Plotly.react`` on the same element).

``st.plotly_chart`` gives every new figure a new element id (the figure's JSON is hashed into
it), so the browser tears the chart down and builds it again on each slider step: about three
times the cost of updating it. :func:`live_chart` mounts a small Streamlit component (components
v2, keyed by the caller, so it stays mounted across reruns) that draws the figure with the
plotly.js of the installed plotly package, served from the app's ``static`` folder, and hands
each new figure to ``Plotly.react``. Where static serving is off (``streamlit run`` without
``server.enableStaticServing``) it falls back to ``st.plotly_chart``.

A chart that follows a slider can also carry its frames over the slider's values
(:func:`figure_frames`, :func:`frames_text`, :func:`slider_frames`): the component watches the
slider (by its label) and, when its value changes, moves the traces to that value's frame at
once, before the server has answered; the rerun that follows sends the same figure and draws
nothing. Every axis keeps one range over all frames (:func:`axis_ranges`), so that a frame is
switched by moving the traces alone (``Plotly.animate`` without a redraw); a frame that changes
anything but the traces' points (a legend's name) is drawn anew.
"""

from __future__ import annotations

import math
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np

STATIC_DIR = Path(__file__).resolve().parents[2] / "app" / "static"
PLOTLY_JS = "plotly.min.js"
STATIC_URL = f"/app/static/{PLOTLY_JS}"

_JS = """
export default function(component) {
  const { data, parentElement } = component;
  let div = parentElement.querySelector("div.ds-live-chart");
  if (!div) {
    div = document.createElement("div");
    div.className = "ds-live-chart";
    div.style.width = "100%";
    parentElement.appendChild(div);
  }
  div.style.height = data.height + "px";
  const st = parentElement.__dsChart || (parentElement.__dsChart = {});
  st.height = data.height;
  st.config = data.config;
  const fr = data.frames;
  if (!fr) { st.frames = null; st.framesId = null; }
  else if (st.framesId !== fr.id) { st.frames = JSON.parse(fr.text); st.framesId = fr.id; }
  if (fr) st.follow = fr.follow;
  const indexOf = (v) => st.frames ? st.frames.values.findIndex((x) => Math.abs(x - v) < 1e-6) : -1;
  const current = fr ? indexOf(fr.current) : -1;
  // with frames, every axis keeps one range over all of them (the frames' own), so that a
  // frame can be switched by moving the traces alone
  const ranges = (layout) => {
    if (!st.frames) return layout;
    const out = { ...layout };
    for (const [ax, r] of Object.entries(st.frames.ranges)) {
      out[ax] = { ...(out[ax] || {}), range: r, autorange: false };
    }
    return out;
  };
  const show = (fig) => window.Plotly.react(
    div, fig.data, { ...ranges(fig.layout), autosize: true, height: st.height }, st.config);
  // frame k: the reference figure with the values that differ between frames put in
  const frame = (k) => {
    const f = st.frames, vals = f.frames[k];
    const out = { data: f.ref.data.map((t) => ({ ...t })), layout: { ...f.ref.layout } };
    f.data_props.forEach(([j, prop], i) => { out.data[j][prop] = vals[i]; });
    f.layout_props.forEach((prop, i) => { out.layout[prop] = vals[f.data_props.length + i]; });
    return out;
  };
  // to frame k: the traces moved alone where only their points differ from the frame shown
  // (no axis or legend to redraw), else drawn anew
  const switchTo = (k) => {
    const f = st.frames, vals = f.frames[k];
    const was = st.shown && st.shown.startsWith(st.framesId + "#")
      ? parseInt(st.shown.split("#")[1], 10) : -1;
    const n = f.data_props.length;
    const same = (i) => JSON.stringify(vals[i]) === JSON.stringify(f.frames[was][i]);
    const pointsOnly = was >= 0 && f.layout_props.every((_, i) => same(n + i))
      && f.data_props.every(([, prop], i) => prop === "x" || prop === "y" || same(i));
    st.shown = st.framesId + "#" + k;
    if (!pointsOnly) { show(frame(k)); return; }
    const byTrace = new Map();
    f.data_props.forEach(([j, prop], i) => {
      if (prop !== "x" && prop !== "y") return;
      if (!byTrace.has(j)) byTrace.set(j, {});
      byTrace.get(j)[prop] = vals[i];
    });
    window.Plotly.animate(
      div,
      { data: [...byTrace.values()], traces: [...byTrace.keys()] },
      { transition: { duration: 0 }, frame: { duration: 0, redraw: false }, mode: "immediate" });
  };
  // the value the server drew last (a test or benchmark waits for it)
  div.dataset.current = fr ? String(fr.current) : "";
  const draw = () => {
    // the browser already shows this frame (it switched when the slider moved): nothing to draw
    if (current >= 0 && st.shown === st.framesId + "#" + current && div.data) return;
    show(JSON.parse(data.figure));
    st.shown = current >= 0 ? st.framesId + "#" + current : null;
  };
  if (fr && !st.observer) {
    // follow the slider: switch to its value's frame at once, before the server answers
    st.observer = new MutationObserver((records) => {
      if (!document.contains(div)) { st.observer.disconnect(); st.observer = null; return; }
      if (!st.frames || !window.Plotly) return;
      for (const r of records) {
        const t = r.target;
        if (t.type !== "range" || t.getAttribute("aria-label") !== st.follow) continue;
        const k = indexOf(parseFloat(t.getAttribute("value")));
        if (k < 0 || st.shown === st.framesId + "#" + k) continue;
        // before the next paint, after the slider's own work (it sends the value to the server)
        st.pending = k;
        if (!st.raf) {
          st.raf = requestAnimationFrame(() => { st.raf = 0; switchTo(st.pending); });
        }
      }
    });
    const watch = { subtree: true, attributes: true, attributeFilter: ["value"] };
    st.observer.observe(document.body, watch);
  }
  if (window.Plotly) { draw(); return; }
  if (!window.__dsPlotly) {
    window.__dsPlotly = new Promise((resolve, reject) => {
      const s = document.createElement("script");
      s.src = data.src;
      s.onload = resolve;
      s.onerror = reject;
      document.head.appendChild(s);
    });
  }
  window.__dsPlotly.then(draw);
}
"""

_component = None


def plotly_js_served() -> bool:
    """Whether the app serves the installed plotly's ``plotly.min.js`` from its static folder:
    static serving on and the file there (copied from the plotly package when it is missing or
    from another plotly version; written to a temporary file and renamed)."""
    import plotly
    import streamlit as st

    if not st.get_option("server.enableStaticServing"):
        return False
    source = Path(plotly.__file__).parent / "package_data" / PLOTLY_JS
    target = STATIC_DIR / PLOTLY_JS
    try:
        if target.exists() and target.stat().st_size == source.stat().st_size:
            return True
        STATIC_DIR.mkdir(exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=STATIC_DIR, suffix=".tmp")
        os.fchmod(fd, 0o644)
        os.close(fd)
        shutil.copyfile(source, tmp)
        os.replace(tmp, target)
        return True
    except OSError:  # a read-only checkout: the ordinary chart
        return False


def live_chart(fig, key: str, height: int = 450, frames: dict | None = None) -> None:
    """Draw ``fig`` (a plotly Figure, or a figure record of ``data`` and ``layout`` that may
    hold numpy arrays) under ``key``, updated in place on later reruns.

    ``frames`` (:func:`slider_frames`) lets the browser switch the chart itself when the slider
    it follows moves: the frame of the slider's new value is drawn at once, and the rerun that
    follows, which sends the same figure, draws nothing."""
    import streamlit as st

    if not plotly_js_served():
        if isinstance(fig, dict):
            import plotly.graph_objects as go

            fig = go.Figure(fig)
        st.plotly_chart(fig, width="stretch", key=key)
        return
    global _component
    if _component is None:
        _component = st.components.v2.component(
            "designspace_live_chart", js=_JS, isolate_styles=False
        )
    import plotly.io as pio
    from plotly.io.json import to_json_plotly

    # a record goes to JSON as it is; a Figure through its dictionary (a deep copy)
    text = to_json_plotly(fig) if isinstance(fig, dict) else pio.to_json(fig, validate=False)
    _component(
        data={
            "figure": text,
            "config": {"responsive": True, "displaylogo": False},
            "height": height,
            "src": STATIC_URL,
            "frames": frames,
        },
        key=key,
    )


FRAME_DIGITS = 6  # a frame's numbers: to this many digits of the largest of its curve


def _plain(v):
    """A property's value as JSON's types (arrays as lists, a non-finite number as None, as
    plotly writes it)."""
    if isinstance(v, np.ndarray):
        v = v.tolist()
    if isinstance(v, float):
        return v if math.isfinite(v) else None
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    if isinstance(v, dict):
        return {k: _plain(x) for k, x in v.items()}
    return v


def _stacked(values: list) -> np.ndarray | None:
    """One property's values over the frames as one float array (frames x points) when they
    are sequences of numbers of one length (None as NaN), else None."""
    if not isinstance(values[0], (list, tuple, np.ndarray)):
        return None
    try:
        arr = np.array(values, dtype=float)
    except (TypeError, ValueError):  # text, or sequences of different lengths
        return None
    return arr if arr.ndim == 2 else None


def _varies(arr: np.ndarray) -> bool:
    same = (arr == arr[0]) | (np.isnan(arr) & np.isnan(arr[0]))
    return not bool(np.all(same))


def _rounded_rows(arr: np.ndarray) -> list:
    """Each frame's points to :data:`FRAME_DIGITS` digits of the largest, NaN as None."""
    finite = np.isfinite(arr)
    scale = float(np.max(np.abs(arr[finite]))) if finite.any() else 0.0
    decimals = FRAME_DIGITS - 1 - math.floor(math.log10(scale)) if scale > 0 else 0
    out = np.round(arr, decimals)
    if finite.all():
        return out.tolist()
    return np.where(finite, out, None).tolist()


def figure_frames(specs: list[dict], values: list[float]) -> dict | None:
    """The frames of a chart over a slider's ``values``: ``specs[k]`` is the figure record drawn
    at ``values[k]``. Returns the first record (``ref``), one range per axis over all records
    (:func:`axis_ranges`) and, per value, only what differs between the records (top-level
    properties of a trace, and of the layout), curves to :data:`FRAME_DIGITS` digits of their
    largest value; None when the records do not share one trace structure (a frame could not
    be made from the reference)."""
    if not specs or len(specs) != len(values):
        return None
    ref = specs[0]
    n = len(ref["data"])
    if any(len(s["data"]) != n or s["layout"].keys() != ref["layout"].keys() for s in specs):
        return None
    if any(s["data"][j].keys() != ref["data"][j].keys() for s in specs for j in range(n)):
        return None
    columns: list[list] = []  # per varying property, its value in each frame
    data_props = []
    for j in range(n):
        for prop, first in ref["data"][j].items():
            vals = [s["data"][j][prop] for s in specs]
            arr = _stacked(vals)
            if arr is not None:
                if _varies(arr):
                    data_props.append([j, prop])
                    columns.append(_rounded_rows(arr))
            elif any(v != first for v in vals):
                data_props.append([j, prop])
                columns.append([_plain(v) for v in vals])
    layout_props = []
    for prop, first in ref["layout"].items():
        vals = [s["layout"][prop] for s in specs]
        if any(v != first for v in vals):
            layout_props.append(prop)
            columns.append([_plain(v) for v in vals])
    return {
        "values": [float(v) for v in values],
        "ranges": axis_ranges(specs),
        "ref": _plain(ref),
        "data_props": data_props,
        "layout_props": layout_props,
        "frames": [list(row) for row in zip(*columns)] if columns else [[] for _ in specs],
    }


RANGE_PAD = 0.05  # of an axis' span, each side


def axis_ranges(specs: list[dict]) -> dict[str, list[float]]:
    """Each axis' range over every record in ``specs`` (layout key, e.g. ``yaxis2``, to ``[lo,
    hi]``): the finite points of the traces drawn on it and the shapes referring to it, with
    :data:`RANGE_PAD` of the span each side. What plotly's autorange would pick for all frames
    at once, so that one range serves every frame."""
    lo: dict[str, float] = {}
    hi: dict[str, float] = {}

    def take(axis: str, values) -> None:
        v = np.asarray(values, dtype=float).ravel()
        v = v[np.isfinite(v)]
        if v.size:
            lo[axis] = min(lo.get(axis, np.inf), float(v.min()))
            hi[axis] = max(hi.get(axis, -np.inf), float(v.max()))

    def key(ref: str) -> str:  # "x2" -> "xaxis2"
        return ref[0] + "axis" + ref[1:]

    for j, trace in enumerate(specs[0]["data"]):
        for c in ("x", "y"):
            if trace.get(c) is None:
                continue
            axis = key(trace.get(c + "axis", c))
            vals = [s["data"][j][c] for s in specs]
            arr = _stacked(vals)
            for part in [arr] if arr is not None else vals:
                take(axis, np.asarray(part, dtype=float) if part is not None else [])
    for spec in specs:
        for sh in spec["layout"].get("shapes", []):
            for c in ("x", "y"):
                ref = sh.get(c + "ref", c).split(" ")[0]
                if ref != "paper" and not sh.get(c + "ref", "").endswith("domain"):
                    take(key(ref), [sh.get(c + "0"), sh.get(c + "1")])
    out = {}
    for axis in lo:
        span = hi[axis] - lo[axis] or max(abs(hi[axis]), 1.0)
        out[axis] = [lo[axis] - RANGE_PAD * span, hi[axis] + RANGE_PAD * span]
    return out


def frame_record(frames: dict, k: int) -> dict:
    """Frame ``k`` as a figure record, built as the browser builds it (the tests' view)."""
    out = {
        "data": [dict(t) for t in frames["ref"]["data"]],
        "layout": dict(frames["ref"]["layout"]),
    }
    vals = frames["frames"][k]
    for i, (j, prop) in enumerate(frames["data_props"]):
        out["data"][j][prop] = vals[i]
    for i, prop in enumerate(frames["layout_props"]):
        out["layout"][prop] = vals[len(frames["data_props"]) + i]
    return out


def frames_text(frames: dict | None) -> dict | None:
    """:func:`figure_frames`' record as JSON text with an id (the browser parses it once per id;
    a page caches this)."""
    if frames is None:
        return None
    import hashlib
    import json

    text = json.dumps(frames, separators=(",", ":"))  # plain types only (figure_frames)
    return {"id": hashlib.sha1(text.encode()).hexdigest()[:16], "text": text}


def slider_frames(text: dict | None, follow: str, current: float) -> dict | None:
    """:func:`live_chart`'s ``frames``: :func:`frames_text`' record, the label of the slider to
    follow and its current value."""
    if text is None:
        return None
    return {**text, "follow": follow, "current": float(current)}
