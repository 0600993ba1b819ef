"""designspace dashboard, first page: the bundled designs and their requirement checks.

Physics lives in the package; this page only collects inputs, calls the public API, caches and
plots.
"""

from __future__ import annotations

from pathlib import Path

import streamlit as st

from designspace.catalogs import load_catalogs
from designspace.design.evaluate import evaluate
from designspace.design.schema import load_design, load_requirements
from designspace.reporting.figures import checks_table, envelopes_figure
from designspace.reporting.format import markdown_table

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
# no spinner: the two evaluations take tens of milliseconds
for path in DESIGNS:
    res = _evaluate(str(path), path.stat().st_mtime)
    results[path.name] = res
    failed = [c["name"] for c in res["checks"] if not c["passed"] and c["severity"] == "required"]
    summary.append(
        {
            "design file": path.name,
            "mechanism": res["mechanism"],
            "checks": len(res["checks"]),
            "failed": len(failed),
            "failed checks": "; ".join(failed) or "-",
        }
    )

# tables as Markdown: this overview is read, not sorted; the explorer has the table widget
st.subheader("Bundled designs")
st.markdown(markdown_table(summary))

choice = st.selectbox("Design", list(results))
res = results[choice]
st.subheader(f"Requirement checks: {choice}")
checks = checks_table(res["checks"])  # failed required checks first, units a person reads
st.markdown(markdown_table(checks.rename(columns={"passed": "passes"})))

req = load_requirements(None)
st.plotly_chart(envelopes_figure(res["envelope"], req), width="stretch", key="envelopes")
