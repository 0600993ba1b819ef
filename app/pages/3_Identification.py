"""Identification: read a rig log (CSV + YAML sidecar) or make a virtual-rig one, and see what the
model lacks."""

from __future__ import annotations

import tempfile
from pathlib import Path

import pandas as pd
import streamlit as st

from designspace.errors import DesignspaceError
from designspace.identify.logs import read_log
from designspace.identify.results import contract_json
from designspace.identify.selection import identify_logs
from designspace.identify.virtual_rig import PAPER_DESIGN1_RIG, STANDARD_CASES, write_experiment
from designspace.reporting.figures import residual_figure

st.set_page_config(page_title="Identification", layout="wide")
st.title("Identification from rig logs")

tmp = Path(tempfile.mkdtemp(prefix="designspace-"))


@st.cache_resource
def _example(case: str) -> Path:
    """A virtual-rig log for one standard case, written once per session of the server."""
    effects, exp, kw = (
        ({}, "slow_sine", {"duration_s": 20.0}) if case == "(none)" else STANDARD_CASES[case][:3]
    )
    out = Path(tempfile.mkdtemp(prefix="designspace-rig-")) / f"{case.strip('()')}.csv"
    return write_experiment(out, PAPER_DESIGN1_RIG, effects, experiment=exp, **kw)


source = st.radio("Log", ["virtual-rig example", "upload CSV + YAML"], horizontal=True)
path = None
if source == "upload CSV + YAML":
    up_csv = st.file_uploader("NAME.csv", type=["csv"])
    up_yaml = st.file_uploader("NAME.yaml", type=["yaml", "yml"])
    if up_csv and up_yaml:
        path = tmp / "uploaded.csv"
        path.write_bytes(up_csv.getvalue())
        path.with_suffix(".yaml").write_bytes(up_yaml.getvalue())
else:
    case = st.selectbox("Effect injected on the virtual rig", ["(none)"] + list(STANDARD_CASES))
    with st.spinner("Simulating the rig"):
        path = _example(case)

if path is not None:
    try:
        with st.spinner("Identifying"):
            diag = identify_logs([read_log(path)])
    except DesignspaceError as exc:
        st.error(str(exc))
        st.stop()
    js = contract_json(diag)
    c1, c2 = st.columns(2)
    c1.metric(
        "torque RMS error",
        f"{js['after']['torque_rms_Nm'] or 0:.3g} N m",
        delta=None
        if js["before"]["torque_rms_Nm"] is None
        else f"{(js['after']['torque_rms_Nm'] or 0) - js['before']['torque_rms_Nm']:.3g}",
    )
    c2.metric(
        "position RMS error",
        f"{js['after']['position_rms_m'] or 0:.3g} m",
        delta=f"{(js['after']['position_rms_m'] or 0) - (js['before']['position_rms_m'] or 0):.3g}",
    )
    if js["effects_added"]:
        st.dataframe(
            pd.DataFrame(
                [
                    {
                        "effect": e["effect"],
                        **{f"{k}": v for k, v in e["params"].items()},
                        "error drop": e["error_drop"],
                    }
                    for e in js["effects_added"]
                ]
            ),
            hide_index=True,
            use_container_width=True,
        )
    else:
        st.info("No effect added: the declared model explains the log.")
    if js["unexplained_residual"]:
        st.warning(js["residual_note"])
    st.plotly_chart(residual_figure(diag), use_container_width=True)
    st.subheader("Candidates (held-out score)")
    st.dataframe(pd.DataFrame(js["candidates"]), hide_index=True, use_container_width=True)
