"""Identification: read a rig log (CSV + YAML sidecar) or make a virtual-rig one, see what the model
lacks, and download the report, the parameters and a calibrated design."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import streamlit as st

from designspace.design.paper import DESIGNS_DIR
from designspace.errors import DesignspaceError
from designspace.files import dump_yaml, json_safe, read_yaml
from designspace.identify.data.logs import read_log, read_log_bytes, sidecar_mismatch
from designspace.identify.results.calibration import calibrated
from designspace.identify.results.report import contract_json
from designspace.identify.results.validation import model_dict, model_yaml, validate_log
from designspace.identify.simulation.cases import standard_cases
from designspace.reporting import precompute
from designspace.reporting.figures import residual_figure
from designspace.reporting.format import fmt
from designspace.reporting.glossary import tip

st.set_page_config(page_title="Identification", layout="wide")
st.title("Identification from rig logs")


_example = precompute.virtual_rig_example  # process-wide, computed before the server starts


EMPS = Path(__file__).resolve().parents[2] / "examples" / "emps" / "emps_estimation.csv"
SOURCES = ["virtual-rig example", "EMPS real log (a ball-screw axis)", "upload CSV + YAML"]


_identify = precompute.identified  # one identification per log content, not per path


source = st.radio("Log", SOURCES, horizontal=True)
log = None
try:
    if source == "upload CSV + YAML":
        up_csv = st.file_uploader("NAME.csv", type=["csv"])
        up_yaml = st.file_uploader("NAME.yaml", type=["yaml", "yml"])
        if up_csv and up_yaml:
            mismatch = sidecar_mismatch(up_csv.name, up_yaml.name)
            if mismatch:
                st.warning(mismatch)
            log = read_log_bytes(up_csv.name, up_csv.getvalue(), up_yaml.name, up_yaml.getvalue())
    elif source == SOURCES[1]:
        st.caption(
            "The EMPS benchmark's estimation log (Janot, Gautier, Brunot 2019), read through the "
            "column map of examples/emps/emps_estimation.yaml; see docs/emps.md for the comparison "
            "with the published reference model."
        )
        log = read_log(EMPS)
    else:
        cases = [precompute.EXAMPLE_DEFAULT] + list(standard_cases())
        case = st.selectbox("Effect injected on the virtual rig", cases)
        with st.spinner("Simulating the rig"):
            log = _example(case)
    if log is not None:
        with st.spinner("Identifying"):
            diag = _identify(log)
except DesignspaceError as exc:
    st.error(str(exc))
    st.stop()

if log is None:
    st.info("Upload a log (NAME.csv and its sidecar NAME.yaml, ../shared/rig-log-format.md).")
    st.stop()

js = contract_json(diag)
UNITS = {"torque_rms_Nm": "N m", "force_rms_N": "N", "position_rms_m": "m"}
for w in js["warnings"]:
    st.warning(w.replace(str(log.csv_path), log.csv_path.name))
keys = [k for k in js["before"] if js["before"][k] is not None]
cols = st.columns(max(len(keys), 1))
for col, key in zip(cols, keys):
    unit = UNITS.get(key, "")
    before, after = js["before"][key], js["after"][key]
    word = key.split("_")[0]
    col.metric(
        f"{word} RMS error: declared model {fmt(before)} {unit}, fitted model",
        f"{fmt(after)} {unit}",
        delta=(
            f"{(after - before) / before:+.0%}"
            if before and abs(after - before) > 0.005 * before
            else None  # no change: no arrow
        ),
        delta_color="inverse",
        help="RMS of measured minus predicted on the samples the loop fits; a fall is good",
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
                    "equally good alternatives": " or ".join(e["ambiguous_with"]) or "none",
                    "evidence": e["evidence"],
                }
                for e in js["effects_added"]
            ]
        ),
        hide_index=True,
        width="stretch",
        column_config={
            "parameters": st.column_config.TextColumn(
                "parameters", help="SI units; " + tip("torque_constant")
            )
        },
    )
else:
    st.info("No effect added: the declared model explains the log.")
ambiguous = [e for e in js["effects_added"] if e["ambiguous_with"]]
if ambiguous:
    st.warning(
        "This log cannot tell some effects apart: "
        + "; ".join(f"{e['effect']} or {' or '.join(e['ambiguous_with'])}" for e in ambiguous)
        + ". `designspace rig --suggest LOG.csv` names an experiment that separates them."
    )
if js["unexplained_residual"]:
    st.warning(
        "Unexplained residual: " + js["residual_note"].replace(str(log.csv_path), log.csv_path.name)
    )
st.plotly_chart(residual_figure(diag), width="stretch")
st.subheader("Candidates (held-out score)")
st.dataframe(pd.DataFrame(js["candidates"]), hide_index=True, width="stretch")

st.subheader("Downloads")
c1, c2, c3, c4 = st.columns(4)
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
c4.download_button(
    "Fitted model (YAML, for validate)",
    model_yaml(diag),
    file_name=f"{log.csv_path.stem}_model.yaml",
    mime="application/x-yaml",
)
# a calibration applies to a design of the log's own mechanism only (its units are that
# mechanism's): only those designs are offered
mech = diag.contexts[0].mechanism
designs = sorted(
    p.name for p in DESIGNS_DIR.glob("*.yaml") if read_yaml(p).get("mechanism") == mech.name
)
if not designs:
    c3.info(
        f"No calibrated design: the log is of a {mech.label}, and no bundled design is one. A "
        "calibration carries its mechanism's units and applies to a design of that mechanism "
        "only."
    )
else:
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

st.subheader("Validate on a second log")
st.caption(
    "Apply the fitted model, without refitting, to another log of the same hardware: the error "
    "of the declared and of the fitted model on every sample (nothing masked)."
)
v_csv = st.file_uploader("second NAME.csv", type=["csv"], key="v_csv")
v_yaml = st.file_uploader("second NAME.yaml", type=["yaml", "yml"], key="v_yaml")
if v_csv and v_yaml:
    if sidecar_mismatch(v_csv.name, v_yaml.name):
        st.warning(sidecar_mismatch(v_csv.name, v_yaml.name))
    try:
        other = read_log_bytes(v_csv.name, v_csv.getvalue(), v_yaml.name, v_yaml.getvalue())
        res = validate_log(other, model_dict(diag), "fitted model")
    except DesignspaceError as exc:
        st.error(str(exc))
    else:
        res.pop("predictions")
        rows = [
            {
                "channel": k.split("_")[0],
                "declared model RMS": f"{fmt(b)} {UNITS.get(k, '')}",
                "fitted model RMS": f"{fmt(res['after'][k])} {UNITS.get(k, '')}",
                "relative error, declared": f"{res['relative_error_before'][k]:.2%}",
                "relative error, fitted": f"{res['relative_error_after'][k]:.2%}",
                "relative error, fitted (filtered)": (
                    f"{res['relative_error_filtered_after'][k]:.2%}"
                ),
            }
            for k, b in res["before"].items()
            if b is not None and (k in res["verdict"] or not res["verdict"])
        ]
        st.dataframe(pd.DataFrame(rows), hide_index=True, width="stretch")
        for k, verdict in res["verdict"].items():
            v = res["against_noise_after"][k]
            (st.success if verdict.startswith("within") else st.warning)(
                f"{k.split('_')[0]}: the fitted model leaves {fmt(v['rms'])} {UNITS.get(k, '')} "
                f"where the identification compares (moving, filtered as it filters), against "
                f"this log's noise floor of {fmt(v['noise_floor'])} {UNITS.get(k, '')}: "
                f"{verdict}."
            )
        for w in res["warnings"]:
            st.warning(w)
