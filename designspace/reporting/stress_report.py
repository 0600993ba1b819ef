"""The stress test's document sections beyond the confusion table: the sidecar's sensors, the
delays by sample periods and the effect-to-noise study, with its figure (plotly). The benchmark
``benchmarks/bench_stress.py`` runs the cases and calls these."""

from __future__ import annotations

from pathlib import Path

from ..identify.simulation.effect_to_noise import RATIOS, SAMPLES
from ..identify.simulation.rig_physics import SAMPLE_S


def figure_name(selection: str = "greedy") -> str:
    """The effect-to-noise figure's file name for a selection method's run."""
    return "stress_effect_to_noise" + ("" if selection == "greedy" else f"_{selection}") + ".png"


def pct(v) -> str:
    """A share as a percentage with one decimal, ``-`` for none."""
    return "-" if v is None else f"{v:.1%}"


SENSOR_WORDS = {
    "omitted": "no `sensors:` block",
    "declared": "the rig's own figures",
    "wrong": "each figure 10 times off",
}


def sensor_lines(s) -> list[str]:
    """Exact sets, warnings and false positives by what the sidecar says of its sensors."""
    lines = [
        "",
        "## The sidecar's sensors",
        "",
        "The loop measures its noise floor from the log (the encoder's quantum from its steps, "
        "the torque channel's noise from its spectrum); a declared figure is compared with "
        "what the data show and warned of when they differ by more than a factor of two. The "
        "rig's own figures declare the torque sensor's added noise: on speed steps the speed "
        "loop turns the speed sensor's noise into torque noise several times larger, and the "
        "data's larger figure is rightly warned of. The data's figures are used whatever the "
        "sidecar says, so the three rows differ only by their cases (drawn apart; the same log "
        "under the three sidecars gets the same answer, a test).",
        "",
        "| sidecar | cases | exact sets | exact sets, identifiable cases | warned of a sensor | "
        "highest false-positive rate of an effect |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for v, r in s.get("by_sensors", {}).items():
        lines.append(
            f"| {SENSOR_WORDS.get(v, v)} | {r['n']} | {pct(r['exact'])} | "
            f"{pct(r['identifiable_exact'])} of {r['identifiable_n']} | {pct(r['warned'])} | "
            f"{pct(r['highest_false_positive_rate'])} |"
        )
    return lines


def delay_lines(s) -> list[str]:
    """The delay's recall by its length in sample periods."""
    lines = [
        "",
        f"## Delays by their length (sample period {SAMPLE_S * 1e3:g} ms)",
        "",
        "| delay [sample periods] | cases | found |",
        "|---|---:|---:|",
    ]
    for k, r in s.get("delay_by_samples", {}).items():
        lines.append(f"| {k} | {r['n']} | {pct(r['share'])} |")
    return lines


def ratio_lines(t, selection: str = "greedy") -> list[str]:
    """The effect-to-noise study: found, exact and false positives by ratio, per effect and per
    mechanism, and its figure."""
    ratios = list(t["by_ratio"])
    strong = t["found_at_1_5_or_more"]
    lines = [
        "",
        "## Effect-to-noise ratio",
        "",
        f"{t['cases']} single-effect cases (`designspace.identify.simulation.effect_to_noise`): "
        "each effect that can be sized, on each rig and experiment it is drawn in, at "
        + ", ".join(f"{r:g}" for r in RATIOS)
        + f" times the noise, {SAMPLES} samples each, the sidecar silent on its sensors. The "
        "noise is the RMS of what the sensors' noise puts into the logged torque (force); the "
        "effect's trace is the RMS of what it changes in the same log; its size is set by "
        f"simulation to the target within 10 %. {t['off_target']} cases could not be brought "
        f"within 25 % of their target and are left out; crashes: {t['errors']}.",
        "",
        f"- effects at 1.5 times the noise or more found in **{pct(strong['share'])}** of "
        f"{strong['n']} cases",
        "",
        "| ratio | cases | found | exact set | with a false positive | ratio reached |",
        "|---:|---:|---:|---:|---:|---|",
    ]
    for r in ratios:
        row, (lo, hi) = t["by_ratio"][r], t["measured_ratio"][r]
        reach = "-" if lo is None else f"{lo:.2f}-{hi:.2f}"
        lines.append(
            f"| {float(r):g} | {row['n']} | {pct(row['found'])} | {pct(row['exact'])} | "
            f"{pct(row['with_false_positive'])} | {reach} |"
        )
    for title, key in (("effect", "by_effect"), ("mechanism", "by_mechanism")):
        lines += [
            "",
            f"Found, by {title} and ratio (cases):",
            "",
            f"| {title} | " + " | ".join(f"{float(r):g}" for r in ratios) + " |",
            "|---|" + "---:|" * len(ratios),
        ]
        for name, by in t[key].items():
            cells = [f"{pct(by[r]['found'])} ({by[r]['n']})" for r in ratios]
            lines.append(f"| {name} | " + " | ".join(cells) + " |")
    figure = figure_name(selection)
    lines += ["", f"![Share found against the effect-to-noise ratio](figures/{figure})"]
    return lines


def ratio_figure(t):
    """The share of cases that found their effect against the effect-to-noise ratio, per effect
    and over all (plotly)."""
    import plotly.graph_objects as go

    fig = go.Figure()
    for name, by in t["by_effect"].items():
        xs = [float(r) for r in by if by[r]["n"]]
        fig.add_scatter(
            x=xs, y=[by[r]["found"] for r in by if by[r]["n"]], name=name, mode="lines+markers"
        )
    by = t["by_ratio"]
    fig.add_scatter(
        x=[float(r) for r in by],
        y=[by[r]["found"] for r in by],
        name="all effects",
        mode="lines+markers",
        line={"width": 5, "color": "black"},
    )
    fig.update_layout(
        title="Effects found against their size over the noise",
        xaxis_title="effect's trace over the noise, both RMS [-]",
        yaxis_title="share of cases that found the effect [-]",
        yaxis_range=[0, 1.05],
        width=900,
        height=520,
    )
    return fig


def write_figure(t, folder: Path, selection: str = "greedy") -> Path:
    """The effect-to-noise figure as a PNG in ``folder`` (through a temporary file)."""
    folder.mkdir(exist_ok=True)
    path = folder / figure_name(selection)
    tmp = folder / f".{path.name}.tmp.png"
    ratio_figure(t).write_image(str(tmp))
    tmp.replace(path)
    return path
