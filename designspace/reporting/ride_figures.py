"""A design's own ride, drawn and tabled: its figures beside the ideal actuator's, and the time
responses of both (:mod:`designspace.ride.own_ride`)."""

from __future__ import annotations

import numpy as np

from .figures import display_points

OWN_RIDE_ROWS = (  # figure key, label, unit shown, factor from SI
    ("wk_rms_m_s2", "Wk-weighted RMS seat acceleration (road)", "m/s^2", 1.0),
    ("rms_stroke_m", "RMS stroke (road)", "mm", 1e3),
    ("peak_stroke_m", "peak stroke (road and bump)", "mm", 1e3),
    ("stroke_half_m", "stroke available (half)", "mm", 1e3),
    ("saturation_s", "time in saturation", "s", 1.0),
    ("saturation_fraction", "time in saturation", "%", 100.0),
    ("torque_rms_Nm", "RMS motor torque", "N m", 1.0),
    ("torque_peak_Nm", "peak motor torque", "N m", 1.0),
    ("motor_speed_peak_rad_s", "peak motor speed", "rpm", 60 / (2 * np.pi)),
    ("bump_peak_seat_accel_m_s2", "peak seat acceleration (bump)", "m/s^2", 1.0),
    ("actuator_mass_kg", "actuator mass on the stroke", "kg", 1.0),
    ("drivetrain_frequency_Hz", "drivetrain mode (seat held)", "Hz", 1.0),
    ("friction_torque_Nm", "Coulomb friction at the motor", "N m", 1.0),
    ("loop_spectral_radius", "sampled loop's spectral radius (1 or more: unstable)", "-", 1.0),
)


def own_ride_frame(own, ideal, label: str = "design"):
    """The figures of a design's own ride and the ideal actuator's, side by side (display units;
    ``-`` where a figure has no meaning for the ideal actuator)."""
    import pandas as pd

    def show(v, f):
        return "-" if not np.isfinite(v) else f"{v * f:.4g}"

    return pd.DataFrame(
        [
            {
                "figure": text,
                label: show(own.figures[k], f),
                "ideal actuator": show(ideal.figures[k], f),
                "unit": unit,
            }
            for k, text, unit, f in OWN_RIDE_ROWS
        ]
    )


def own_ride_figure(own, ideal, which: str = "road", label: str = "design"):
    """A design's own ride against the ideal actuator's on the same road (``which``: ``"road"`` or
    ``"bump"``): seat acceleration, stroke, and the design's motor force with its limit, all
    referred to the seat (:class:`~designspace.ride.own_ride.Comfort`)."""
    from plotly.subplots import make_subplots

    runs = {label: getattr(own, which), "ideal actuator": getattr(ideal, which)}
    fig = make_subplots(
        rows=3,
        cols=1,
        shared_xaxes=True,
        subplot_titles=[
            "seat acceleration [m/s^2]",
            "suspension stroke [mm]",
            f"{label}: motor force and its limit, at the seat [N]",
        ],
    )
    colours = {label: "#d62728", "ideal actuator": "#444"}
    for name, run in runs.items():
        for row, y in ((1, run.seat_accel_m_s2), (2, 1e3 * run.stroke_m)):
            xs, ys = display_points(run.time_s, y)
            fig.add_scatter(
                x=xs,
                y=ys,
                name=name,
                legendgroup=name,
                showlegend=row == 1,
                row=row,
                col=1,
                line={"color": colours[name]},
            )
    run = runs[label]
    for name, y, dash in (
        ("command", run.command_N, "dot"),
        ("delivered", run.force_N, None),
        ("limit", run.limit_N, "dash"),
        ("limit", -run.limit_N, "dash"),
    ):
        xs, ys = display_points(run.time_s, y)
        fig.add_scatter(
            x=xs,
            y=ys,
            name=name,
            showlegend=name != "limit" or y is run.limit_N,
            row=3,
            col=1,
            line={
                "dash": dash,
                "color": {"command": "#999", "delivered": "#d62728"}.get(name, "#2ca02c"),
            },
        )
    fig.update_xaxes(title_text="time [s]", row=3)
    fig.update_layout(height=800, title=f"Own ride on the {which}")
    return fig
