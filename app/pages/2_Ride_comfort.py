"""Ride comfort: the comfort-stroke trade-off (covariance analysis) and time responses to a bump."""

from __future__ import annotations

import streamlit as st

from designspace.reporting.figures import scenario_figure, tradeoff_figure
from designspace.ride.control import PAPER_Q, controller_gain, q_from_paper
from designspace.ride.model import ride_parameters
from designspace.ride.scenarios import bump_scenario, simulate
from designspace.ride.tradeoff import (
    PAPER_SEAT_DAMPING_N_S_M,
    comfort_tradeoff,
    default_q_grid,
    tradeoff_summary,
)

st.set_page_config(page_title="Ride comfort", layout="wide")
st.title("Ride comfort: half-car + seat with LQR")
sb = st.sidebar
road = sb.selectbox("ISO 8608 road class", list("ABCDE"), index=2)
speed = sb.slider("Speed [m/s]", 5.0, 40.0, 15.0, 1.0)
n_q = sb.slider("q values", 6, 60, 20)
corr = sb.selectbox(
    "Rear road input",
    ["delay", "none", "same"],
    help="delayed copy (exact), uncorrelated, or delay ignored",
)
measure = sb.selectbox(
    "Comfort measure",
    ["rms_seat_accel_m_s2", "rms_seat_accel_wk_m_s2", "rms_seat_accel_wf_m_s2", "msdv_1h_m_s15"],
)


@st.cache_data
def _sweep(road, speed, n_q, corr):
    p = ride_parameters(speed_m_s=speed)
    df = comfort_tradeoff(p, road, default_q_grid(n_q), correlation=corr)
    return df, tradeoff_summary(df, p, road)


with st.spinner("Covariance sweep"):
    df, summary = _sweep(road, speed, n_q, corr)
st.plotly_chart(tradeoff_figure(df, measure), use_container_width=True)
st.json(summary, expanded=False)

st.subheader("Cosine bump")
c1, c2, c3 = st.columns(3)
height = c1.slider("Bump height [cm]", 1.0, 15.0, 10.0, 0.5) / 100
freq = c2.slider("Bump frequency [Hz]", 0.5, 15.0, 10.0, 0.5)
scaling = c3.selectbox("Read the paper's q as", ["per_g2", "si"])
p = ride_parameters(speed_m_s=speed)
sims = {}
with st.spinner("Simulating"):
    for ctrl, q in (("PAS", None), ("FAS", PAPER_Q["FAS"]), ("FASr", PAPER_Q["FASr"])):
        pp = p.with_(seat_damping_N_s_m=PAPER_SEAT_DAMPING_N_S_M[0]) if ctrl == "PAS" else p
        K = controller_gain(pp, ctrl, None if q is None else q_from_paper(q, scaling))
        t, fr, rr = bump_scenario(pp, height, frequency_Hz=freq)
        sims[ctrl] = simulate(pp, K, t, fr, rr)
st.plotly_chart(scenario_figure(sims), use_container_width=True)
