"""Design explorer: change a bundled design's parts and geometry and see every requirement check."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import streamlit as st

from designspace.catalogs import load_catalogs
from designspace.design.evaluate import evaluate
from designspace.design.export import export_dict, export_text
from designspace.design.schema import design_from_dict, load_design, requirements_from_dict
from designspace.errors import DesignspaceError
from designspace.files import parse_yaml_bytes
from designspace.models.mechanisms import get_mechanism
from designspace.reporting.figures import (
    checks_frame,
    compare_checks_frame,
    envelopes_spec,
    failed_checks,
)
from designspace.reporting.lever_sweep import lever_sweep
from designspace.reporting.live_chart import figure_frames, frames_text, live_chart, slider_frames
from designspace.reporting.side_view import side_view_spec
from designspace.search import jobs

ROOT = Path(__file__).resolve().parents[2]
st.set_page_config(page_title="Design explorer", layout="wide")
st.title("Design explorer")


@st.cache_resource
def _catalogs():
    return load_catalogs()


@st.cache_data(max_entries=16)
def _bundled(name: str, mtime_ns: int) -> dict:
    """A bundled design's values (cached on the file's name and modification time)."""
    return load_design(ROOT / "designs" / name).model_dump(mode="json")


cats = _catalogs()
files = sorted((ROOT / "designs").glob("*.yaml"))
base_name = st.sidebar.selectbox("Start from", [f.name for f in files])
base = _bundled(base_name, (ROOT / "designs" / base_name).stat().st_mtime_ns)

sb = st.sidebar
g, sp, parts = base["geometry"], base["spring"], base["parts"]
motors = list(cats["servomotors"].parts)
screws = list(cats["ball_screws"].parts)
parts["motor"] = sb.selectbox("Servomotor", motors, index=motors.index(parts["motor"]))
parts["ball_screw"] = sb.selectbox("Ball screw", screws, index=screws.index(parts["ball_screw"]))
# the lever must reach above the highest seat position: the slider starts there
lever_min_mm = float(
    np.ceil(get_mechanism(base["mechanism"]).lever_length_min_m(g["seat_height_high_m"]) * 1e3)
)
LEVER_LABEL = "Lever length [mm]"  # the charts follow this slider in the browser (live_chart)
g["lever_length_m"] = (
    sb.slider(
        LEVER_LABEL,
        lever_min_mm,
        400.0,
        max(g["lever_length_m"] * 1e3, lever_min_mm),
        1.0,
        help="from just above the highest seat joint height (the lever cannot pass vertical)",
    )
    / 1e3
)
wires = sorted({round(w["diameter_m"] * 1e3, 2) for w in cats["spring_wire"]})
sp["wire_diameter_m"] = (
    sb.select_slider("Spring wire [mm]", wires, value=round(sp["wire_diameter_m"] * 1e3, 2)) / 1e3
)
sp["active_coils"] = sb.slider("Active coils", 4.0, 40.0, float(sp["active_coils"]), 1.0)
sp["arm_length_m"] = sb.slider("Spring arm [mm]", 50.0, 200.0, sp["arm_length_m"] * 1e3, 1.0) / 1e3
base["masses"]["seat_mass_kg"] = sb.slider(
    "Seat mass m_sd [kg]", 50.0, 250.0, base["masses"]["seat_mass_kg"], 5.0
)


def _same(a, b) -> bool:
    """Whether two design records hold the same values (numbers to round-off: a slider's mm
    read back in m is not an edit)."""
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(map(_same, a, b))
    if isinstance(a, float | int) and isinstance(b, float | int) and not isinstance(a, bool):
        return math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12)
    return a == b


# "_edited" only when a value differs from the bundled file's
bundled = _bundled(base_name, (ROOT / "designs" / base_name).stat().st_mtime_ns)
bundled_name = bundled["name"]
# whether anything but the lever differs, and the name at any lever length (the charts' frames)
edited_apart_from_lever = not _same(
    {**base, "geometry": {**g, "lever_length_m": bundled["geometry"]["lever_length_m"]}}, bundled
)


# the lever length at which the design is its file's, unedited (None: edited at any length)
file_lever_m = None if edited_apart_from_lever else bundled["geometry"]["lever_length_m"]


def _name_at(name: str, lever_m: float, file_lever_m: float | None) -> str:
    """The design's name at a lever length: its file's, or with "_edited"."""
    same = file_lever_m is not None and math.isclose(
        lever_m, file_lever_m, rel_tol=1e-9, abs_tol=1e-12
    )
    return name if same else name + "_edited"


base["name"] = _name_at(bundled_name, g["lever_length_m"], file_lever_m)
UPLOAD = "a design file (upload)"
picked = st.session_state.get("compare_design")  # a search result sent from the Search page
search_option = [f"search result: {picked['label']}"] if picked else []
options = ["nothing"] + [f.name for f in files] + search_option + [UPLOAD]
default = (
    options.index(search_option[0])
    if search_option
    else options.index(next((f.name for f in files if f.name != base_name), base_name))
)
compare = sb.selectbox(
    "Compare with",
    options,
    index=default,
    help="draw another design (unchanged) dashed on the same charts, checks side by side: a "
    "bundled design, the design picked on the Search page, or a design file",
)
compare_upload = (
    sb.file_uploader("Design file to compare with", type=["yaml", "yml"])
    if compare == UPLOAD
    else None
)


@st.cache_data(max_entries=64)
def _evaluate(design_json: str, requirements_json: str | None = None):
    """Evaluation cached on the frozen design values (the JSON of the validated design) and the
    requirements (None: the paper's Table 1), with the requirements' ride duty cycle when they
    carry one (as the search sizes a drive)."""
    d = design_from_dict(json.loads(design_json), "edited design")
    req = (
        None
        if requirements_json is None
        else requirements_from_dict(json.loads(requirements_json), "the ride page's requirements")
    )
    return d, evaluate(d, req, cats, duty=None if req is None else jobs.duty_for(req))


ride_req = st.session_state.get("requirements")
req_json = None
if ride_req:
    req_json = json.dumps(ride_req, sort_keys=True)
    st.info(f"Requirements: {ride_req.get('source', 'from the ride page')}.")
    if st.button("Back to the paper's Table 1"):
        del st.session_state["requirements"]
        st.rerun()


@st.cache_data(max_entries=64)
def _export_yaml(design_json: str) -> str:
    """The design's YAML with provenance (cached as the evaluation is)."""
    d = design_from_dict(json.loads(design_json), "edited design")
    return export_text(export_dict(d, None, cats))


try:
    checked = design_from_dict(base, "edited design")
    # no spinner: an evaluation takes a few milliseconds, and a spinner starts a thread on
    # every slider step
    design, ev = _evaluate(checked.model_dump_json(), req_json)
    other = None
    ref = None
    if compare in search_option:
        ref = design_from_dict(picked["design"], picked["label"])
    elif compare == UPLOAD and compare_upload is not None:
        data = parse_yaml_bytes(compare_upload.getvalue(), compare_upload.name)
        ref = design_from_dict(data, compare_upload.name)
    elif compare not in ("nothing", UPLOAD):
        ref = design_from_dict(
            _bundled(compare, (ROOT / "designs" / compare).stat().st_mtime_ns), compare
        )
    if ref is not None:
        # (against the bundled name, so that the label stays as the lever moves)
        label = ref.name if ref.name != bundled_name else f"{ref.name} (compared)"
        other = (label, _evaluate(ref.model_dump_json(), req_json)[1])
except DesignspaceError as exc:
    st.error(str(exc).splitlines()[0])
    st.stop()

failed = failed_checks(ev)
(st.success if not failed else st.warning)(
    f"{len(ev.checks)} checks, {len(failed)} required check(s) failed"
    + (": " + "; ".join(failed) if failed else "")
)
if other is None:
    st.dataframe(checks_frame(ev), hide_index=True, width="stretch")
else:
    st.caption(
        f"Solid: {design.name}; dashed: {other[0]}. Each design's value, its own limit and its "
        "verdict, both under the requirements above."
    )
    found = (ref.provenance or {}).get("requirements")
    if found and found != other[1].requirements.model_dump(mode="json"):
        st.info(
            f"{other[0]} was found under other requirements ({found.get('source', 'its file')})"
            f"; it is checked here under {other[1].requirements.source}."
        )
    st.dataframe(
        compare_checks_frame({design.name: ev, other[0]: other[1]}),
        hide_index=True,
        width="stretch",
    )


@st.cache_data(max_entries=16, show_spinner=False)
def _lever_frames(
    design_json: str,
    requirements_json: str | None,
    lever_min_mm: float,
    file_lever_m: float | None,
    other_json: str | None,
    other_label: str | None,
) -> tuple[dict | None, dict | None]:
    """Both charts at every lever length of the slider (its grid: from ``lever_min_mm`` in 1 mm
    steps), as frames the browser switches between when the slider moves; cached on everything
    but the lever (``design_json`` is the design at any lever length)."""
    d, e = _evaluate(design_json, requirements_json)
    others = None
    if other_json is not None:
        others = {other_label: _evaluate(other_json, requirements_json)[1].envelope}
    levers_mm = lever_min_mm + np.arange(int(400.0 - lever_min_mm) + 1)
    if not len(levers_mm):  # no lever length on the slider's grid: no frames
        return None, None
    # the design's name at each lever length, built once per key rather than on every rerun
    names = [_name_at(d.name, v / 1e3, file_lever_m) for v in levers_mm]
    envs, sides = lever_sweep(d, e.requirements, cats, levers_mm / 1e3, names, others)
    return (
        frames_text(figure_frames(envs, list(levers_mm))),
        frames_text(figure_frames(sides, list(levers_mm))),
    )


others = None if other is None else {other[0]: other[1].envelope}
# the design at the slider's top, under its file's name: the same key at every lever length
at_any_lever = {**base, "name": bundled_name, "geometry": {**g, "lever_length_m": 0.4}}
env_frames, side_frames = _lever_frames(
    design_from_dict(at_any_lever, "edited design").model_dump_json(),
    req_json,
    lever_min_mm,
    file_lever_m,
    None if ref is None else ref.model_dump_json(),
    None if other is None else other[0],
)
lever_mm = g["lever_length_m"] * 1e3
# drawn in place on a slider step (a new st.plotly_chart would be built anew each time), and
# switched in the browser to the frame of the lever slider's new value before the server answers
live_chart(
    envelopes_spec(
        ev.envelope, ev.requirements, name=None if other is None else design.name, others=others
    ),
    key="envelopes",
    frames=slider_frames(env_frames, LEVER_LABEL, lever_mm),
)
live_chart(
    side_view_spec(design, ev.requirements),
    key="side_view",
    frames=slider_frames(side_frames, LEVER_LABEL, lever_mm),
)
st.download_button(
    "Download design (YAML, with provenance)",
    _export_yaml(checked.model_dump_json()),
    file_name=f"{design.name}.yaml",
    mime="application/x-yaml",
)
