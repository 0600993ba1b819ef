"""Identification: read a rig log (CSV + YAML sidecar) or make a virtual-rig one, see what the model
lacks, and download the report, the parameters and a calibrated design."""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

import pandas as pd
import streamlit as st

from designspace.design.paper import DESIGNS_DIR
from designspace.errors import DesignspaceError
from designspace.files import dump_yaml, json_safe, read_yaml
from designspace.identify.logs import read_log, read_log_bytes
from designspace.identify.results import calibrated, contract_json
from designspace.identify.selection import identify_logs
from designspace.identify.virtual_rig import PAPER_DESIGN1_RIG, STANDARD_CASES, write_experiment
from designspace.reporting.figures import residual_figure
from designspace.reporting.format import fmt

st.set_page_config(page_title="Identification", layout="wide")
st.title("Identification from rig logs")


@st.cache_resource
def _example(case: str):
    """A virtual-rig log of one standard case, read into memory (its files are not kept)."""
    effects, exp, kw = (
        ({}, "slow_sine", {"duration_s": 20.0}) if case == "(none)" else STANDARD_CASES[case][:3]
    )
    with tempfile.TemporaryDirectory(prefix="designspace-rig-") as d:
        path = write_experiment(
            Path(d) / f"{case.strip('()')}.csv", PAPER_DESIGN1_RIG, effects, experiment=exp, **kw
        )
        return read_log(path)


source = st.radio("Log", ["virtual-rig example", "upload CSV + YAML"], horizontal=True)
log = None
try:
    if source == "upload CSV + YAML":
        up_csv = st.file_uploader("NAME.csv", type=["csv"])
        up_yaml = st.file_uploader("NAME.yaml", type=["yaml", "yml"])
        if up_csv and up_yaml:
            log = read_log_bytes(up_csv.name, up_csv.getvalue(), up_yaml.name, up_yaml.getvalue())
    else:
        case = st.selectbox("Effect injected on the virtual rig", ["(none)"] + list(STANDARD_CASES))
        with st.spinner("Simulating the rig"):
            log = _example(case)
    if log is not None:
        with st.spinner("Identifying"):
            diag = identify_logs([log])
except DesignspaceError as exc:
    st.error(str(exc))
    st.stop()

if log is None:
    st.info("Upload a log (NAME.csv and its sidecar NAME.yaml, ../shared/rig-log-format.md).")
    st.stop()

js = contract_json(diag)
units = {"torque_rms_Nm": "N m", "position_rms_m": "m"}
cols = st.columns(len(units))
for col, (key, unit) in zip(cols, units.items()):
    before, after = js["before"][key], js["after"][key]
    if before is None:
        col.metric(key.replace("_", " "), "not measured")
        continue
    col.metric(
        f"{key.split('_')[0]} RMS error, after (before: {fmt(before)} {unit})",
        f"{fmt(after)} {unit}",
        delta=f"{fmt(after - before)} {unit}",
        delta_color="inverse",
    )
if js["effects_added"]:
    st.subheader("Effects added")
    st.dataframe(
        pd.DataFrame(
            [
                {
                    "effect": e["effect"],
                    "parameters": ", ".join(f"{k} = {fmt(v)}" for k, v in e["params"].items()),
                    "error drop": f"{e['error_drop']:.0%}",
                    "evidence": e["evidence"],
                }
                for e in js["effects_added"]
            ]
        ),
        hide_index=True,
        width="stretch",
    )
else:
    st.info("No effect added: the declared model explains the log.")
if js["unexplained_residual"]:
    st.warning(js["residual_note"])
st.plotly_chart(residual_figure(diag), width="stretch")
st.subheader("Candidates (held-out score)")
st.dataframe(pd.DataFrame(js["candidates"]), hide_index=True, width="stretch")

st.subheader("Downloads")
c1, c2, c3 = st.columns(3)
c1.download_button(
    "Identification report (JSON)",
    json.dumps(json_safe(js), indent=1),
    file_name=f"{log.csv_path.stem}_identification.json",
    mime="application/json",
)
rows = [
    {"effect": e["effect"], "parameter": k, "value": v, "uncertainty": e["uncertainty"].get(k)}
    for e in js["effects_added"]
    for k, v in e["params"].items()
]
c2.download_button(
    "Parameters (CSV)",
    pd.DataFrame(rows, columns=["effect", "parameter", "value", "uncertainty"]).to_csv(index=False),
    file_name=f"{log.csv_path.stem}_parameters.csv",
    mime="text/csv",
)
designs = sorted(p.name for p in DESIGNS_DIR.glob("*.yaml"))
target = c3.selectbox("Design to calibrate", designs)
try:
    cal = calibrated(read_yaml(DESIGNS_DIR / target), diag, [log.csv_path.name], target)
    c3.download_button(
        "Calibrated design (YAML)",
        dump_yaml(cal),
        file_name=target.replace(".yaml", "_calibrated.yaml"),
        mime="application/x-yaml",
    )
except DesignspaceError as exc:
    c3.error(str(exc))
