"""Ride comfort: the comfort-stroke trade-off (covariance analysis) and time responses to a bump."""

from __future__ import annotations

import json
from pathlib import Path

import streamlit as st

from designspace.design.schema import load_requirements
from designspace.errors import DesignspaceError
from designspace.reporting import precompute
from designspace.reporting.figures import scenario_figure, tradeoff_figure
from designspace.reporting.glossary import tip
from designspace.reporting.ride_figures import own_ride_figure, own_ride_frame
from designspace.ride.model import ride_parameters
from designspace.ride.scenarios import REQUIREMENT_RESERVE, requirements_from_simulations

RIDE, BUMP = precompute.RIDE_DEFAULTS, precompute.BUMP_DEFAULTS
ROOT = Path(__file__).resolve().parents[2]


@st.cache_data(max_entries=8)
def _bundled_design(path: str) -> dict:
    from designspace.design.schema import load_design

    return load_design(path).model_dump(mode="json")


st.set_page_config(page_title="Ride comfort", layout="wide")
st.title("Ride comfort: half-car + seat with LQR")
_p0 = ride_parameters()
st.caption(
    f"The seat of the paper's Appendix A: seat and driver {_p0.seat_mass_kg:g} kg on a "
    f"{_p0.seat_stiffness_N_m / 1e3:g} "
    f"kN/m spring, {_p0.seat_distance_m:g} m behind the centre of gravity of a half car "
    f"({_p0.body_mass_kg:g} kg, {_p0.front_distance_m + _p0.rear_distance_m:g} m wheelbase)."
)
with st.expander("The three seats compared"):
    st.markdown(
        "- **PAS** (passive): spring and damper only; the sweep varies the seat damping.\n"
        "- **FAS** (full-state active): a discrete LQR on all ten states that minimises the seat "
        "acceleration "
        "squared plus *q* times the stroke squared; lower *q* allows more stroke for more "
        "comfort.\n"
        "- **FASr** (reduced-state active): two gains on the stroke and the seat velocity only "
        "(what a seat "
        "can measure), tuned for the same cost.\n"
        "- *q* [1/s^4]: the weight on the stroke; the paper prints q = 1e4 (FAS) and 5e4 (FASr), "
        "which this "
        "model reads either as printed (SI) or as q / g^2."
    )
MEASURES = {
    "rms_seat_accel_m_s2": "RMS seat acceleration, unweighted [m/s^2]",
    "rms_seat_accel_wk_m_s2": "RMS seat acceleration, ISO 2631 Wk (comfort) [m/s^2]",
    "rms_seat_accel_wf_m_s2": "RMS seat acceleration, ISO 2631 Wf (motion sickness) [m/s^2]",
    "msdv_1h_m_s15": "motion-sickness dose value over one hour [m/s^1.5]",
}
sb = st.sidebar
road = sb.selectbox("ISO 8608 road class", list("ABCDE"), index="ABCDE".index(RIDE["road"]))
speed = sb.slider("Speed [m/s]", 5.0, 40.0, RIDE["speed_m_s"], 1.0)
REAR = {
    "delay": "the front profile, delayed by wheelbase / speed (exact)",
    "none": "an independent profile (uncorrelated)",
    "same": "the front profile at the same instant (delay ignored)",
}


@st.cache_data
def _sweep(road, speed, n_q, corr):
    """A copy per session of the process-wide sweep (computed before the server starts for the
    defaults)."""
    return precompute.ride_sweep(road, speed, n_q, corr)


@st.fragment
def _tradeoff(road: str, speed: float) -> None:
    """The comfort-stroke trade-off with the controls only it reads: changing one reruns this
    section alone, not the time responses and the design's ride below."""
    st.subheader("Comfort against stroke")
    t1, t2, t3 = st.columns(3)
    n_q = t1.slider(
        "Points in the q sweep", 6, 60, RIDE["n_q"], help=tip("q", "FAS", "FASr", "PAS")
    )
    corr = t2.selectbox(
        "Rear road input",
        list(REAR),
        index=list(REAR).index(RIDE["correlation"]),
        format_func=REAR.get,
    )
    measure = t3.selectbox("Comfort measure", list(MEASURES), format_func=MEASURES.get)
    with st.spinner("Covariance sweep"):
        df, summary = _sweep(road, speed, n_q, corr)
    fig = tradeoff_figure(df, measure)
    fig.update_layout(yaxis_title=MEASURES[measure])
    if measure == "rms_seat_accel_m_s2":  # the paper's operating points, both readings of q
        for reading, r in summary["paper_q_readings"].items():
            for ctrl, key in (("FAS", "FAS_q1e4"), ("FASr", "FASr_q5e4")):
                fig.add_scatter(
                    x=[r[f"{key}_rms_stroke_m"] * 1e3],
                    y=[r[f"{key}_rms_seat_accel_m_s2"]],
                    mode="markers+text",
                    text=[f"paper {ctrl} ({reading})"],
                    textposition="top right",
                    marker={"symbol": "x", "size": 12, "color": "black"},
                    showlegend=False,
                )
    st.plotly_chart(fig, width="stretch")
    bp = summary.get("best_passive", {})
    if bp:
        rows = [
            {
                "quantity": "best passive seat: damping",
                "value": f"{bp['seat_damping_N_s_m']:.0f} N s/m",
            },
            {
                "quantity": "best passive seat: RMS seat acceleration",
                "value": f"{bp['rms_seat_accel_m_s2']:.3f} m/s^2",
            },
            {
                "quantity": "best passive seat: RMS stroke",
                "value": f"{bp['rms_stroke_m'] * 1e3:.1f} mm",
            },
        ]
        s90 = summary.get("fas_rms_stroke_for_90pct_reduction_m")
        rows.append(
            {
                "quantity": "RMS stroke at which FAS is 90 % better than the best passive seat",
                "value": f"{s90 * 1e3:.1f} mm" if s90 else "not reached in the sweep",
            }
        )
        st.dataframe(rows, hide_index=True, width="stretch")
    with st.expander("All figures of the sweep (JSON)"):
        st.json(summary, expanded=False)


_tradeoff(road, speed)

st.subheader("Time responses")
INPUTS = {
    "bump": "a cosine bump",
    "road": f"the ISO 8608 class {road} road at {speed:g} m/s (10 s, with a bump and a pothole)",
}
road_input = st.radio("Road input", list(INPUTS), format_func=INPUTS.get, horizontal=True)
c1, c2, c3 = st.columns(3)
height = (
    c1.slider(
        "Bump height [cm]",
        1.0,
        15.0,
        BUMP["height_m"] * 100,
        0.5,
        disabled=road_input != "bump",
    )
    / 100
)
freq = c2.slider(
    "Bump frequency [Hz]", 0.5, 15.0, BUMP["frequency_Hz"], 0.5, disabled=road_input != "bump"
)
Q_READING = {"per_g2": "q / g^2 (weights per g squared)", "si": "as printed (SI, 1/s^4)"}
scaling = c3.selectbox(
    "Read the paper's q as",
    list(Q_READING),
    index=list(Q_READING).index(BUMP["q_reading"]),
    format_func=Q_READING.get,
    help=tip("q"),
)


# the time responses are kept process-wide and only read here: no copy per session
_bump, _road = precompute.ride_bump, precompute.ride_road


with st.spinner("Simulating"):
    sims = (
        _bump(speed, height, freq, scaling) if road_input == "bump" else _road(speed, road, scaling)
    )
st.plotly_chart(scenario_figure(sims), width="stretch")

st.subheader("Actuator requirements from these responses")
ctrl = st.radio(
    "For the seat", ["FASr", "FAS"], horizontal=True, help=tip("FAS", "FASr"), key="req_ctrl"
)
derived, peaks = requirements_from_simulations(
    {ctrl: sims[ctrl]},
    REQUIREMENT_RESERVE,
    source=(
        f"ride page: {ctrl} on a {height * 100:g} cm, {freq:g} Hz bump at {speed:g} m/s"
        if road_input == "bump"
        else f"ride page: {ctrl} on an ISO 8608 class {road} road at {speed:g} m/s"
    )
    + f" (q read as {scaling})",
)
table1 = load_requirements(None)


def _value(v, scale, unit):
    return "-" if v is None else f"{v * scale:.4g} {unit}"


REQ_ROWS = [  # field, label, unit, scale
    ("stroke_m", "stroke (peak to peak)", "mm", 1e3),
    ("seat_speed_m_s", "seat speed", "m/s", 1.0),
    ("seat_accel_m_s2", "seat acceleration", "m/s^2", 1.0),
    ("seat_force_N", "seat force", "N", 1.0),
    ("seat_force_rms_N", "RMS seat force", "N", 1.0),
]
st.dataframe(
    [
        {
            "requirement": label,
            f"derived (peak x {REQUIREMENT_RESERVE:g})": _value(getattr(derived, f), k, unit),
            "paper's Table 1": _value(getattr(table1, f), k, unit),
        }
        for f, label, unit, k in REQ_ROWS
    ],
    hide_index=True,
    width="stretch",
)
st.caption(
    "`designspace requirements --from-ride` derives them from several bumps and a stochastic "
    "road as well (docs/ride.md)."
)
if st.button("Use these requirements in the explorer and the search", type="primary"):
    st.session_state["requirements"] = derived.model_dump(mode="json")
    st.success(
        "The design explorer now checks designs against these requirements, and a new study on "
        "the search page uses them (each page can return to the paper's Table 1)."
    )

st.subheader("A design's own ride")
st.caption(
    "The same seat with a design's actuator between seat and body: its reflected mass, its "
    "drivetrain's first mode, its motor's torque-speed limit through the mechanism over the "
    "stroke, and its friction, sampled at 1 kHz; against the ideal actuator on the same road "
    "(the sidebar's class and speed, 20 s) and the bump above. `designspace ride DESIGN` gives the "
    "same figures."
)
_designs = {f.name: f for f in sorted((ROOT / "designs").glob("*.yaml"))}
_picked = st.session_state.get("compare_design")
_choices = list(_designs) + ([_picked["label"]] if _picked else [])
r1, r2, r3 = st.columns(3)
which_design = r1.selectbox(
    "Design",
    _choices,
    index=len(_choices) - 1 if _picked else 0,
    help="a bundled design, or the one picked on the Search page",
)
own_ctrl = r2.radio("Controller", ["FAS", "FASr"], horizontal=True, key="own_ctrl")
own_q = r3.number_input(
    "q [1/s^4]",
    min_value=1e-3,
    max_value=1e7,
    value=precompute.default_q(own_ctrl, scaling),
    format="%.4g",
    help="the weight on the stroke; the default is the paper's, read as chosen above",
)
r4, r5 = st.columns(2)
friction = r4.number_input(
    "Coulomb friction at the motor [N m] (blank: the design's calibration, else 0)",
    min_value=0.0,
    max_value=10.0,
    value=None,
    format="%.3f",
)
comp = r5.slider("Friction fed forward [%]", 0, 100, 0, 10) / 100


_own_ride = precompute.own_ride  # kept process-wide (the last 32), only read here


design_data = (
    _picked["design"]
    if _picked and which_design == _picked["label"]
    else _bundled_design(str(_designs[which_design]))
)
try:
    with st.spinner("Simulating the design's ride and the ideal actuator's"):
        own, ideal_ride = _own_ride(
            json.dumps(design_data, sort_keys=True),
            own_ctrl,
            float(own_q),
            road,
            speed,
            height,
            freq,
            friction,
            comp,
        )
except DesignspaceError as exc:
    st.error(f"{which_design}: {exc}")
    st.stop()
radius = own.figures["loop_spectral_radius"]
if radius >= 1:
    st.error(
        f"With this controller the sampled loop of this design is unstable (spectral radius "
        f"{radius:.3f}): its drivetrain mode at {own.figures['drivetrain_frequency_Hz']:.0f} Hz "
        "is within the controller's reach; only the motor's limits bound the motion. Lower q or "
        "choose the full-state controller."
    )
st.dataframe(own_ride_frame(own, ideal_ride, which_design), hide_index=True, width="stretch")
which_run = st.radio(
    "Show",
    ["road", "bump"],
    horizontal=True,
    key="own_run",
    format_func={"road": "the ISO 8608 road", "bump": "the bump"}.get,
)
st.plotly_chart(own_ride_figure(own, ideal_ride, which_run, which_design), width="stretch")
