"""designspace dashboard, first page: the bundled designs and their requirement checks.

Physics lives in the package; this page only collects inputs, calls the public API, caches and
plots.
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import plotly.graph_objects as go
import streamlit as st

from designspace.catalogs import load_catalogs
from designspace.design.evaluate import evaluate
from designspace.design.schema import load_design, load_requirements

ROOT = Path(__file__).resolve().parent.parent
DESIGNS = sorted((ROOT / "designs").glob("*.yaml"))

st.set_page_config(page_title="designspace", layout="wide")
st.title("designspace: active seat suspension designs")


@st.cache_resource
def _catalogs():
    return load_catalogs()


@st.cache_data
def _evaluate(path: str, mtime: float):
    ev = evaluate(load_design(path), load_requirements(None), _catalogs())
    return ev.to_json_dict()


summary = []
results = {}
with st.spinner("Evaluating the bundled designs"):
    for path in DESIGNS:
        res = _evaluate(str(path), path.stat().st_mtime)
        results[path.name] = res
        failed = [
            c["name"] for c in res["checks"] if not c["passed"] and c["severity"] == "required"
        ]
        summary.append(
            {
                "design file": path.name,
                "mechanism": res["mechanism"],
                "checks": len(res["checks"]),
                "failed": len(failed),
                "failed checks": "; ".join(failed),
            }
        )

st.subheader("Bundled designs")
st.dataframe(pd.DataFrame(summary), hide_index=True, use_container_width=True)

choice = st.selectbox("Design", list(results))
res = results[choice]
st.subheader(f"Requirement checks: {choice}")
checks = pd.DataFrame(res["checks"])[
    ["name", "value", "limit", "unit", "passed", "severity", "note"]
]
st.dataframe(checks, hide_index=True, use_container_width=True)

env = res["envelope"]
pos_mm = [1e3 * v for v in env["seat_position_m"]]
fig = go.Figure()
fig.add_scatter(x=pos_mm, y=env["force_max_N"], name="seat force at max torque")
fig.add_scatter(x=pos_mm, y=env["force_rated_N"], name="seat force at rated torque")
fig.add_hline(y=1000.0, line_dash="dash", annotation_text="requirement")
fig.update_layout(
    xaxis_title="seat position from centre [mm]",
    yaxis_title="seat force [N]",
    title="Force envelope (Eq. 9)",
)
st.plotly_chart(fig, use_container_width=True)
fig2 = go.Figure()
fig2.add_scatter(x=pos_mm, y=[a / 9.81 for a in env["accel_max_m_s2"]], name="at max torque")
fig2.add_scatter(x=pos_mm, y=[a / 9.81 for a in env["accel_rated_m_s2"]], name="at rated torque")
fig2.add_hline(y=1.0, line_dash="dash", annotation_text="1 g")
fig2.update_layout(
    xaxis_title="seat position from centre [mm]",
    yaxis_title="seat acceleration [g]",
    title="Acceleration envelope (Eq. 9)",
)
st.plotly_chart(fig2, use_container_width=True)
