"""Search: start a study in the background or open one, see the Pareto fronts, pick a design.

The page collects inputs and calls the library (``designspace.search``, ``designspace.reporting``).
"""

from __future__ import annotations

import time
from pathlib import Path

import plotly.graph_objects as go
import streamlit as st
import yaml

from designspace.catalogs import load_catalogs
from designspace.design.evaluate import evaluate
from designspace.design.schema import requirements_from_dict
from designspace.errors import DesignspaceError
from designspace.files import atomic_write_text, parse_yaml_bytes
from designspace.models.mechanisms import search_mechanisms
from designspace.reporting.figures import (
    checks_frame,
    envelopes_figure,
    failed_checks,
    parallel_coordinates_figure,
)
from designspace.reporting.search_report import front_frame, front_rows, trial_design, trial_export
from designspace.search import jobs
from designspace.search.problem import LABELS, OBJECTIVE_SETS, OBJECTIVES

ROOT = Path(__file__).resolve().parents[2]
st.set_page_config(page_title="Search", layout="wide")
st.title("Design-space search")
st.caption(
    "Optuna over the catalogues with CasADi/IPOPT for the geometry; studies live in a local file "
    "(default) or on a PostgreSQL server."
)


@st.cache_resource
def _catalogs():
    return load_catalogs()


cats = _catalogs()
sb = st.sidebar
url = sb.text_input(
    "Study storage",
    value=jobs.storage_url(None),
    help="sqlite:///FILE (local, the default) or postgresql://USER@HOST/DB",
)
try:
    studies = jobs.list_studies(url)
except DesignspaceError as exc:
    st.error(str(exc))
    st.stop()

with sb.expander("Start a new study", expanded=not studies):
    # the default name is made once per session: a default that changed on every rerun would
    # give the widget a new identity and throw away what the user typed
    if st.session_state.pop("study_started", False) or "new_study_name" not in st.session_state:
        st.session_state["new_study_name"] = f"study-{time.strftime('%Y%m%d-%H%M%S')}"
    name = st.text_input("Study name", key="new_study_name")
    # every mechanism the search offers, from the registry ("both": all of them together)
    offered = {m.name: m.label for m in search_mechanisms()}
    mech = st.selectbox(
        "Mechanisms",
        ["both", *offered],
        format_func=lambda m: "every mechanism together" if m == "both" else offered[m],
    )
    objective_set = st.radio(
        "Objectives",
        list(OBJECTIVE_SETS),
        format_func={
            "drive": "drive: moving mass, cost, acceleration margin",
            "comfort": "comfort: each design's own ride (Wk RMS), cost, moving mass",
        }.get,
        help="comfort simulates every design's seat with its actuator on the requirements' road "
        "(about 40 ms more per trial)",
    )
    trials = st.number_input("Trials", min_value=10, max_value=20000, value=300, step=50)
    seed = st.number_input("Seed", min_value=0, max_value=10**6, value=0)
    up = st.file_uploader("Requirements (YAML; default: the paper's Table 1)", type=["yaml", "yml"])
    ride_req = st.session_state.get("requirements")
    if ride_req and up is None:
        st.caption(f"Requirements: {ride_req.get('source', 'from the ride page')}.")
        if st.button("Use the paper's Table 1 instead"):
            del st.session_state["requirements"]
            st.rerun()
    if st.button("Start study", type="primary"):
        req_path = None
        try:
            data = None
            if up is not None:
                data = parse_yaml_bytes(up.getvalue(), up.name)
                requirements_from_dict(data, up.name)  # a one-line error naming the upload
                given = data.get("source") if isinstance(data, dict) else None
                data = {**data, "source": up.name + (f" ({given})" if given else "")}
            elif ride_req:
                data = requirements_from_dict(ride_req, "the ride page's requirements").model_dump(
                    mode="json", exclude_none=True
                )
            if data is not None:
                store = ROOT / ".designspace" / "requirements"
                store.mkdir(parents=True, exist_ok=True)
                req_path = store / f"{name}.yaml"
                atomic_write_text(req_path, yaml.safe_dump(data))
            jobs.launch(
                url,
                name,
                int(trials),
                seed=int(seed),
                mechanism=mech,
                requirements_path=req_path,
                objectives=objective_set,
            )
            st.session_state["study"] = name
            st.session_state["study_started"] = True  # a new default name on the next run
            st.success(f"study {name} started in the background")
        except DesignspaceError as exc:  # its message names the uploaded file, or the study
            st.error(str(exc).splitlines()[0])

names = [s["study"] for s in jobs.list_studies(url)]
if not names:
    st.info("No study in this storage yet: start one in the sidebar.")
    st.stop()
default = names.index(st.session_state["study"]) if st.session_state.get("study") in names else 0
study_name = sb.selectbox("Open study", names, index=default)


@st.fragment(run_every=2.0)
def progress_panel():
    study = jobs.load_study(jobs.open_storage(url), study_name)
    s = jobs.summary(study)
    c1, c2, c3, c4 = st.columns(4)
    c1.metric("trials complete", s["trials_complete"])
    c2.metric("running", s["trials_running"])
    c3.metric("feasible", s["feasible"])
    c4.metric("hypervolume", f"{s['hypervolume']:.4g}")


progress_panel()
study = jobs.load_study(jobs.open_storage(url), study_name)
searched = study.user_attrs.get("settings", {}).get("mechanisms", [])
front_of = st.radio(
    "Front",
    ["every mechanism together", *searched],
    horizontal=True,
    help="the joint front, or one mechanism's own front (its designs that no design of the "
    "same mechanism dominates)",
)
rows = front_rows(study, cats, mechanism=None if front_of not in searched else front_of)
if not rows:
    from designspace.reporting.search_report import infeasible_report

    source = study.user_attrs.get("settings", {}).get("requirements", {}).get("source")
    st.warning(
        "No feasible design yet"
        + (f" for the requirements of {source}" if source else "")
        + ". "
        + infeasible_report(study)["message"]
    )
    st.stop()

df = front_frame(rows)
min_margin = st.slider(
    "Smallest margin on every required check (filter)",
    0.0,
    0.5,
    0.0,
    0.01,
    help="keep designs whose every normalized check is at least this far inside its limit",
)
# a margin within rounding of zero is zero (a design on its limit is kept at 0.00)
keep = [round(min(r["margins"].values(), default=0.0), 9) >= min_margin for r in rows]
if not any(keep):
    worst = max(min(r["margins"].values(), default=0.0) for r in rows)
    st.info(
        f"No front design keeps a margin of {min_margin:.2f} on every required check (the "
        f"largest smallest margin on this front is {max(worst, 0.0):.3f}): lower the filter."
    )
    st.stop()
rows = [r for r, k in zip(rows, keep) if k]
df = df[keep]
names = jobs.study_objectives(study)  # the study's objective set
c1, c2 = st.columns(2)
x_obj = c1.selectbox("x axis", names, index=1, format_func=lambda k: LABELS[k])
y_obj = c2.selectbox(
    "y axis", names, index=2 if names == OBJECTIVES else 0, format_func=lambda k: LABELS[k]
)

problem = jobs.problem_for(study, cats)
paper = {
    f"paper {m}": problem.evaluate(problem.space.paper_point(m)).objectives
    for m in problem.space.mechanisms
}
fig = go.Figure()
for mech, d in df.groupby("mechanism"):
    fig.add_scatter(
        x=d[x_obj],
        y=d[y_obj],
        mode="markers",
        name=mech,
        customdata=d["trial"],
        text=[
            f"trial {t}: {m}, {s}, lever {1e3 * L:.0f} mm"
            for t, m, s, L in zip(d["trial"], d["motor"], d["ball_screw"], d["lever_length_m"])
        ],
        hovertemplate="%{text}<br>%{x:.3g}, %{y:.3g}<extra></extra>",
        marker={"size": 10},
    )
for label, obj in paper.items():
    fig.add_scatter(
        x=[obj[x_obj]],
        y=[obj[y_obj]],
        mode="markers+text",
        text=[label],
        name=label,
        textposition="top center",
        marker={"symbol": "x", "size": 14, "color": "black"},
    )
bound = study.user_attrs.get("comfort_bound_wk_m_s2")
if bound is not None and "comfort_wk_m_s2" in (x_obj, y_obj):
    line = {"line_dash": "dash", "annotation_text": "ideal actuator (the comfort bound)"}
    (fig.add_vline if x_obj == "comfort_wk_m_s2" else fig.add_hline)(bound, **line)
fig.update_layout(
    title=f"Pareto front of {study_name} ({len(df)} designs)",
    xaxis_title=LABELS[x_obj],
    yaxis_title=LABELS[y_obj],
    height=520,
)
event = st.plotly_chart(fig, width="stretch", on_select="rerun", key="front")
st.plotly_chart(
    parallel_coordinates_figure(
        df,
        [(k, LABELS[k], 1.0) for k in names]
        + [("lever_length_m", "lever [mm]", 1e3), ("seat_height_low_m", "lowest seat [mm]", 1e3)],
        colour_by="cost_index",
    ),
    width="stretch",
)

picked = None
try:
    pts = event.selection["points"] if event and event.selection else []
    if pts and "customdata" in pts[0]:
        picked = int(pts[0]["customdata"])
except (AttributeError, KeyError, TypeError):
    picked = None
trial_ids = [int(t) for t in df["trial"]]
choice = st.selectbox(
    "Design (trial number; or click a point of the front)",
    trial_ids,
    index=trial_ids.index(picked) if picked in trial_ids else 0,
)
trial = jobs.trial_by_number(study, choice)
space, design = trial_design(study, trial, cats, problem)
ev = evaluate(design, space.requirements, cats, duty=problem.duty)
failed = failed_checks(ev)
(st.success if not failed else st.error)(
    "every required check passes" if not failed else "failed: " + "; ".join(failed)
)
st.dataframe(checks_frame(ev), hide_index=True, width="stretch")
st.plotly_chart(envelopes_figure(ev.envelope, ev.requirements), width="stretch", key="envelopes")
exported = trial_export(study, trial, cats, problem)
if st.button("Compare it in the design explorer"):
    st.session_state["compare_design"] = {
        "label": f"{study_name} trial {choice}",
        "design": exported,
    }
    st.success("Open the Design explorer: this design is drawn against the one you edit there.")
st.download_button(
    "Download this design (YAML, with provenance)",
    yaml.safe_dump(exported, sort_keys=False),
    file_name=f"{study_name}_trial{choice}.yaml",
    mime="application/x-yaml",
)
