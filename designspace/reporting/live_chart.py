"""A plotly chart that a rerun updates in place (``Plotly.react`` on the same element).

``st.plotly_chart`` gives every new figure a new element id (the figure's JSON is hashed into
it), so the browser tears the chart down and builds it again on each slider step: about three
times the cost of updating it. :func:`live_chart` mounts a small Streamlit component (components
v2, keyed by the caller, so it stays mounted across reruns) that draws the figure with the
plotly.js of the installed plotly package, served from the app's ``static`` folder, and hands
each new figure to ``Plotly.react``. Where static serving is off (``streamlit run`` without
``server.enableStaticServing``) it falls back to ``st.plotly_chart``.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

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
  const fig = JSON.parse(data.figure);
  fig.layout = { ...fig.layout, autosize: true, height: data.height };
  const draw = () => window.Plotly.react(div, fig.data, fig.layout, data.config);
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


def live_chart(fig, key: str, height: int = 450) -> None:
    """Draw ``fig`` (a plotly Figure, or a figure record of ``data`` and ``layout`` that may
    hold numpy arrays) under ``key``, updated in place on later reruns."""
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
        },
        key=key,
    )
