"""Search: start a study in the background or open one, see the Pareto fronts, pick a design.

The page collects inputs and calls the library (``designspace.search``, ``designspace.reporting``).
"""

from __future__ import annotations

import time
from pathlib import Path

import streamlit as st
import yaml

from designspace.catalogs import load_catalogs
from designspace.design.evaluate import evaluate
from designspace.design.export import export_text
from designspace.design.schema import requirements_from_dict
from designspace.errors import DesignspaceError
from designspace.files import atomic_write_text, parse_yaml_bytes
from designspace.models.mechanisms import search_mechanisms
from designspace.reporting import precompute
from designspace.reporting import study_views as views
from designspace.reporting.figures import (
    checks_frame,
    envelopes_figure,
    failed_checks,
    parallel_coordinates_figure,
)
from designspace.reporting.search_report import (
    front_frame,
    front_rows,
    infeasible_report,
    trial_design,
    trial_export,
)
from designspace.search import jobs
from designspace.search.optuna_search import DEFAULT_METHOD, METHOD_LABELS
from designspace.search.problem import LABELS, OBJECTIVE_SETS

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


# the study, its stamp and its views are kept process-wide and only read here (no copy per
# session and refresh)
_study, _stamp, _views = precompute.study, precompute.study_stamp, precompute.study_views


@st.cache_data(max_entries=8, show_spinner="Optuna's parameter importances ...")
def _importances(url: str, name: str, stamp: tuple):
    return views.importances(_study(url, name))


@st.cache_data(max_entries=8, show_spinner=False)
def _rows(url: str, name: str, stamp: tuple):
    """The designs drawn on the front: the joint front's, then each mechanism's own front's
    that the joint front does not hold, each once, with the front it is on."""
    study, cats = _study(url, name), _catalogs()
    out = {r["trial"]: {**r, "front": "joint"} for r in front_rows(study, cats)}
    seen = {t for r in out.values() for t in r["trials"]}
    for m in study.user_attrs.get("settings", {}).get("mechanisms", []):
        for r in front_rows(study, cats, mechanism=m):
            if not seen & set(r["trials"]):
                out[r["trial"]] = {**r, "front": f"{m} only"}
                seen |= set(r["trials"])
    return list(out.values())


@st.cache_resource(max_entries=8)
def _problem(url: str, name: str):
    """The study's problem and the paper's designs' objectives under it."""
    problem = jobs.problem_for(_study(url, name), _catalogs())
    paper = {
        f"paper {m}": problem.evaluate(problem.space.paper_point(m)).objectives
        for m in problem.space.mechanisms
    }
    return problem, paper


cats = _catalogs()
sb = st.sidebar
url = sb.text_input(
    "Study storage",
    value=jobs.storage_url(None),
    help="sqlite:///FILE (local, the default) or postgresql://USER@HOST/DB",
)
try:
    studies = jobs.list_studies(url, precompute.storage)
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
    method = st.selectbox(
        "Search method",
        list(METHOD_LABELS),
        index=list(METHOD_LABELS).index(DEFAULT_METHOD),
        format_func=METHOD_LABELS.get,
        help="benchmarks/bench_search.py compares them on equal terms (README)",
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
            logs = ROOT / ".designspace" / "logs"
            logs.mkdir(parents=True, exist_ok=True)
            proc = jobs.launch(
                url,
                name,
                int(trials),
                method=method,
                seed=int(seed),
                mechanism=mech,
                requirements_path=req_path,
                objectives=objective_set,
                log_path=logs / f"{name}.log",
            )
            # the page follows the study it started (it opens it as soon as it exists)
            st.session_state["launched"] = {"name": name, "proc": proc, "log": logs / f"{name}.log"}
            st.session_state["study"] = name
            st.session_state["study_started"] = True  # a new default name on the next run
            st.success(f"study {name} started in the background")
        except DesignspaceError as exc:  # its message names the uploaded file, or the study
            st.error(str(exc).splitlines()[0])

names = [s["study"] for s in studies]
launched = st.session_state.get("launched")
if launched and launched["name"] not in names:
    names = [s["study"] for s in jobs.list_studies(url, precompute.storage)]


@st.fragment(run_every=1.0)
def wait_for_launch(launched: dict):
    """A study just started: wait until its worker has created it, then open it (or say why the
    worker ended first, from its log)."""
    if launched["name"] in [s["study"] for s in jobs.list_studies(url, precompute.storage)]:
        st.rerun(scope="app")
    code = launched["proc"].poll()
    if code:
        log = Path(launched["log"])
        lines = log.read_text(errors="replace").strip().splitlines() if log.exists() else []
        st.error(
            f"study {launched['name']}: the run ended (exit {code}): {lines[-1] if lines else ''}"
        )
        return
    st.info(f"Study {launched['name']} is starting: it opens here as soon as its first trial runs.")


if launched and launched["name"] not in names:
    wait_for_launch(launched)
    st.stop()
if not names:
    st.info("No study in this storage yet: start one in the sidebar.")
    st.stop()
default = names.index(st.session_state["study"]) if st.session_state.get("study") in names else 0
study_name = sb.selectbox("Open study", names, index=default)
study = _study(url, study_name)
objective_names = jobs.study_objectives(study)
c1, c2 = st.columns(2)
x_obj = c1.selectbox(
    "x axis", objective_names, index=1, format_func=lambda k: LABELS[k], key="x_axis"
)
y_obj = c2.selectbox(
    "y axis",
    objective_names,
    index=2 if "accel_margin" in objective_names else 0,
    format_func=lambda k: LABELS[k],
    key="y_axis",
)
live = views.progress(study)["state"] == "running" or (
    launched is not None and launched["name"] == study_name and launched["proc"].poll() is None
)


@st.fragment(run_every=2.0 if live else None)
def study_panel():
    """The study's counts and its front, refreshed every 2 s while trials run (this fragment
    alone reruns); a click on a front design picks it for the rest of the page."""
    stamp = _stamp(url, study_name)
    v = _views(url, study_name, stamp)
    p = v["progress"]
    c = st.columns(5)
    c[0].metric("trials done", f"{p['trials_complete']} of {p['target'] or '?'}")
    c[1].metric("running", p["trials_running"])
    c[2].metric("failed", p["trials_failed"])
    c[3].metric("feasible", p["feasible"])
    c[4].metric("hypervolume", f"{p['hypervolume']:.4g}")
    (st.success if p["state"] == "finished" else st.info)(views.progress_line(p))
    st.caption(views.hypervolume_sentence(objective_names))
    if live and p["state"] != "running" and stamp[0] == stamp[1]:
        st.rerun(scope="app")  # the run has ended: the whole page once more, without the timer
    _, paper = _problem(url, study_name)
    fig = views.front_figure_2d(
        v["layers"],
        x_obj,
        y_obj,
        paper,
        title=f"Pareto front of {study_name} ({sum(map(len, v['layers'].joint.values()))} "
        "trials on the joint front)",
    )
    bound = study.user_attrs.get("comfort_bound_wk_m_s2")
    if bound is not None and "comfort_wk_m_s2" in (x_obj, y_obj):
        line = {"line_dash": "dash", "annotation_text": "ideal actuator (the comfort bound)"}
        (fig.add_vline if x_obj == "comfort_wk_m_s2" else fig.add_hline)(bound, **line)
    event = st.plotly_chart(fig, width="stretch", on_select="rerun", key="front")
    try:
        pts = event.selection["points"] if event and event.selection else []
        picked = int(pts[0]["customdata"]) if pts and "customdata" in pts[0] else None
    except (AttributeError, KeyError, TypeError, ValueError):
        picked = None
    if picked is not None and picked != st.session_state.get("picked_trial"):
        st.session_state["picked_trial"] = picked
        st.rerun(scope="app")  # the picked design's checks below


study_panel()
if live:
    st.caption(
        "While the study runs, the counts and the front above refresh every 2 s; the views "
        "below are as of this page's last run and are drawn again when the study finishes."
    )
stamp = _stamp(url, study_name)
v = _views(url, study_name, stamp)
# one view of the whole study at a time: only the chosen one is computed and drawn
VIEWS = ["History", "All objectives at once", "Every trial", "Parameter importances"]
view = st.segmented_control("The whole study", VIEWS, default=VIEWS[0], key="study_view")
if view == "All objectives at once":
    if len(objective_names) == 3:
        st.plotly_chart(
            views.front_figure_3d(v["layers"], _problem(url, study_name)[1], "The whole front"),
            width="stretch",
            key="front3d",
        )
elif view == "History":
    st.plotly_chart(views.history_figure(v["history"], objective_names), width="stretch")
elif view == "Every trial":
    st.dataframe(v["trials"], hide_index=True, width="stretch", height=360)
elif view == "Parameter importances":
    imp = _importances(url, study_name, stamp)
    if imp.empty:
        st.info("Importances need at least 20 complete trials.")
    else:
        st.plotly_chart(views.importance_figure(imp), width="stretch")

rows = _rows(url, study_name, stamp)
if not rows:
    source = study.user_attrs.get("settings", {}).get("requirements", {}).get("source")
    report = infeasible_report(study)
    st.warning(
        "No feasible design yet"
        + (f" for the requirements of {source}" if source else "")
        + ". "
        + report["message"]
    )
    if report["least_violation"]:
        st.subheader("The least-violating designs")
        st.dataframe(
            [
                {
                    "trial": r["trial"],
                    "mechanism": r["mechanism"],
                    "motor": r["point"]["motor"],
                    "ball screw": r["point"]["ball_screw"],
                    "violation": r["violation"],
                    "binding checks": "; ".join(r["binding"]),
                }
                for r in report["least_violation"]
            ],
            hide_index=True,
            width="stretch",
        )
    st.stop()

df = front_frame(rows)
df.insert(2, "front", [r["front"] for r in rows])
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
problem, _ = _problem(url, study_name)
st.plotly_chart(
    parallel_coordinates_figure(
        df,
        [(k, LABELS[k], 1.0) for k in objective_names]
        + [("lever_length_m", "lever [mm]", 1e3), ("seat_height_low_m", "lowest seat [mm]", 1e3)],
        colour_by="cost_index",
    ),
    width="stretch",
)

picked = st.session_state.get("picked_trial")
picked = next((r["trial"] for r in rows if picked in r["trials"]), None)
trial_ids = [int(t) for t in df["trial"]]
choice = st.selectbox(
    "Design (trial number; or click a point of the front)",
    trial_ids,
    index=trial_ids.index(picked) if picked in trial_ids else 0,
    format_func=lambda t: f"{t} ({dict(zip(trial_ids, df['front']))[t]} front)",
)


@st.cache_data(max_entries=32, show_spinner=False)
def _picked(url: str, name: str, number: int):
    """A front design's evaluation and its export (cached on the study and trial)."""
    study, cats = _study(url, name), _catalogs()
    problem, _ = _problem(url, name)
    trial = jobs.trial_by_number(study, number)
    space, design = trial_design(study, trial, cats, problem)
    ev = evaluate(design, space.requirements, cats, duty=problem.duty)
    return ev, trial_export(study, trial, cats, problem)


ev, exported = _picked(url, study_name, choice)
failed = failed_checks(ev)
(st.success if not failed else st.error)(
    "every required check passes" if not failed else "failed: " + "; ".join(failed)
)
st.dataframe(checks_frame(ev), hide_index=True, width="stretch")
st.plotly_chart(envelopes_figure(ev.envelope, ev.requirements), width="stretch", key="envelopes")
if st.button("Compare it in the design explorer"):
    st.session_state["compare_design"] = {
        "label": f"{study_name} trial {choice}",
        "design": exported,
    }
    st.success("Open the Design explorer: this design is drawn against the one you edit there.")
st.download_button(
    "Download this design (YAML, with provenance)",
    export_text(exported),
    file_name=f"{study_name}_trial{choice}.yaml",
    mime="application/x-yaml",
)
