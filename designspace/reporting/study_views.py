"""The whole of a study, as the Search page shows it: its progress against the target, every
trial in a table, the hypervolume and each objective's best against trials, Optuna's parameter
importances, and the layers of a front figure (the joint front, each mechanism's own front,
dominated and infeasible trials behind them) in two or three objectives at once.

Pure functions of a study (and the catalogues); the page caches them by the study's trial count.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np
import optuna

from ..search import jobs
from ..search.pareto import hypervolume, nondominated_mask
from ..search.problem import (
    DIRECTIONS,
    LABELS,
    REFERENCE_POINT,
    SHORT_LABELS,
    UNITS,
    reference_vector,
    to_minimization,
)

STATES = optuna.trial.TrialState
HISTORY_POINTS = 120  # the hypervolume history is computed at most at this many trial counts


def axis_title(name: str, short: bool = False) -> str:
    """An objective's axis title with the better direction on it."""
    better = "lower" if DIRECTIONS[name] == "minimize" else "higher"
    return f"{(SHORT_LABELS if short else LABELS)[name]}, {better} is better"


def progress(study: optuna.Study) -> dict[str, Any]:
    """Where a study stands: trials done of its target, running, failed, feasible, the
    hypervolume, and ``state``: ``running`` (a trial is running), ``finished`` (the run that set
    the target has ended, polish included) or ``stopped`` (neither: short of its target with no
    trial running)."""
    s = jobs.summary(study, study.user_attrs.get("target_trials"))
    done = study.user_attrs.get("finished") or {}
    target = s["target"]
    if s["trials_running"]:
        state = "running"
    elif done and (target is None or done.get("target_trials", 0) >= target):
        state = "finished"
    else:
        state = "stopped"
    return {**s, "state": state, "finished_at": done.get("at")}


def progress_line(p: dict[str, Any]) -> str:
    """One sentence for a study's state."""
    target = f" of {p['target']}" if p["target"] else ""
    counts = f"{p['trials_complete']}{target} trials done"
    if p["state"] == "running":
        return f"Running: {counts}, {p['trials_running']} running now."
    if p["state"] == "finished":
        return f"Finished: {counts} at {p['finished_at']}, and the local polish has run."
    return f"Not running: {counts}, and no worker is running a trial (resume it with optimize)."


def hypervolume_sentence(names: tuple[str, ...]) -> str:
    """What the study's hypervolume measures, in one line."""
    parts = []
    for k in names:
        unit = UNITS[k]
        word = "at most" if DIRECTIONS[k] == "minimize" else "at least"
        parts.append(f"{k.replace('_', ' ')} {word} {REFERENCE_POINT[k]:g} {unit}".rstrip())
    return (
        "Hypervolume: the volume of objective space that the feasible designs dominate, inside "
        f"the box of designs worth keeping ({', '.join(parts)}); larger is better, and it grows "
        "only when a trial finds a design that no earlier one dominates."
    )


def trials_frame(study: optuna.Study):
    """Every trial of a study, one row each: number, state, mechanism, motor, ball screw,
    feasible, duration [s], the binding (most violated) check, the failure or model error, and
    the objectives."""
    import pandas as pd

    names = jobs.study_objectives(study)
    rows = []
    for t in study.get_trials(deepcopy=False):
        a = t.user_attrs
        pt = a.get("point", {})
        obj = a.get("objectives", {})
        reason = a.get("error") or ""
        if t.state == STATES.FAIL and not reason:
            reason = "ended without a result (its worker stopped or raised)"
        rows.append(
            {
                "trial": t.number,
                "state": t.state.name.lower(),
                "found by": "polish" if a.get("polish") else "search",
                "mechanism": pt.get("mechanism", ""),
                "motor": pt.get("motor", ""),
                "ball screw": pt.get("ball_screw", ""),
                "feasible": bool(a.get("feasible", False)),
                "duration [s]": t.duration.total_seconds() if t.duration else None,
                "binding check": (a.get("binding") or [""])[0],
                "failure": reason,
                **{k: obj.get(k) for k in names},
            }
        )
    return pd.DataFrame(rows)


def _complete(study: optuna.Study) -> list[optuna.trial.FrozenTrial]:
    return [
        t
        for t in study.get_trials(deepcopy=False, states=(STATES.COMPLETE,))
        if "objectives" in t.user_attrs
    ]


def history_frame(study: optuna.Study):
    """The hypervolume and each objective's best feasible value after the first n complete
    trials, at up to :data:`HISTORY_POINTS` values of n (every change of the front included)."""
    import pandas as pd

    names = jobs.study_objectives(study)
    done = sorted(_complete(study), key=lambda t: t.number)
    if not done:
        return pd.DataFrame(columns=["trials", "hypervolume", *names])
    feasible = np.array([bool(t.user_attrs.get("feasible")) for t in done])
    F = np.array([to_minimization(t.user_attrs["objectives"], names) for t in done])
    ref = reference_vector(names)
    marks = np.unique(np.linspace(1, len(done), min(HISTORY_POINTS, len(done))).astype(int))
    rows = []
    front = np.empty((0, len(names)))
    last = 0
    for n in marks:
        new = F[last:n][feasible[last:n]]
        if len(new):
            front = np.vstack([front, new])
            front = front[nondominated_mask(front)]
        last = n
        best = front.min(axis=0) if len(front) else np.full(len(names), np.nan)
        signs = np.array([1.0 if DIRECTIONS[k] == "minimize" else -1.0 for k in names])
        rows.append(
            {
                "trials": int(n),
                "hypervolume": hypervolume(front, ref) if len(front) else 0.0,
                **dict(zip(names, best * signs)),
            }
        )
    return pd.DataFrame(rows)


def history_figure(hist, names: tuple[str, ...]):
    """The hypervolume and each objective's best against trials, one panel each."""
    from plotly.subplots import make_subplots

    panels = ["hypervolume", *names]
    titles = ["hypervolume (larger is better)", *[axis_title(k) for k in names]]
    fig = make_subplots(rows=1, cols=len(panels), subplot_titles=titles)
    for i, k in enumerate(panels, start=1):
        fig.add_scatter(
            x=hist["trials"], y=hist[k], mode="lines", line_shape="hv", name=k, row=1, col=i
        )
        fig.update_xaxes(title_text="complete trials", row=1, col=i)
    fig.update_annotations(font_size=11)
    fig.update_layout(height=330, showlegend=False, title="The study against trials")
    return fig


def importances(study: optuna.Study, min_trials: int = 20):
    """Optuna's parameter importances (its default evaluator, PED-ANOVA: which parameters set
    the best trials of each objective apart) over the complete search trials, as a DataFrame
    (parameter x objective, each column summing to 1); empty while fewer than ``min_trials``
    trials are complete."""
    import pandas as pd

    names = jobs.study_objectives(study)
    searched = [t for t in _complete(study) if t.params and not t.user_attrs.get("error")]
    if len(searched) < min_trials:
        return pd.DataFrame()
    sub = optuna.create_study(directions=[DIRECTIONS[k] for k in names])
    sub.add_trials(searched)
    out = {}
    for k in names:
        sign = 1.0 if DIRECTIONS[k] == "minimize" else -1.0  # the evaluator ranks low values
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # its reminder that it looks at low values
            out[LABELS[k]] = optuna.importance.get_param_importances(
                sub,
                target=lambda t, k=k, sign=sign: sign * t.user_attrs["objectives"][k],
                evaluator=optuna.importance.PedAnovaImportanceEvaluator(),
            )
    return pd.DataFrame(out).fillna(0.0).sort_values(LABELS[names[0]], ascending=False)


def importance_figure(table):
    """Parameter importances as grouped bars, one group per parameter."""
    import plotly.graph_objects as go

    fig = go.Figure()
    for col in table.columns:
        fig.add_bar(x=list(table.index), y=table[col], name=col)
    fig.update_layout(
        barmode="group",
        height=360,
        title="Parameter importances (Optuna's PED-ANOVA over the search's trials)",
        yaxis_title="share of the objective's variance [-]",
        legend={"orientation": "h", "y": -0.25},
    )
    return fig


@dataclass(frozen=True)
class FrontLayers:
    """A study's trials sorted for a front figure: objectives (the set's own signs) of the
    joint front's designs, of each mechanism's own front, of the dominated feasible trials and
    of the infeasible ones, with the trial numbers of the front designs."""

    names: tuple[str, ...]
    joint: dict[str, np.ndarray]  # mechanism -> rows on the joint front
    own: dict[str, np.ndarray]  # mechanism -> rows on its own front but not the joint one
    own_trials: dict[str, list[int]]
    joint_trials: dict[str, list[int]]
    dominated: np.ndarray
    infeasible: np.ndarray


def front_layers(study: optuna.Study) -> FrontLayers:
    """The layers of :class:`FrontLayers` from a study's complete trials."""
    names = jobs.study_objectives(study)
    done = _complete(study)
    mech = np.array([t.user_attrs["point"]["mechanism"] for t in done])
    feas = np.array([bool(t.user_attrs.get("feasible")) for t in done], dtype=bool)
    raw = np.array([[t.user_attrs["objectives"][k] for k in names] for t in done], dtype=float)
    raw = raw.reshape(len(done), len(names))
    F = np.array([to_minimization(t.user_attrs["objectives"], names) for t in done]).reshape(
        raw.shape
    )
    number = np.array([t.number for t in done], dtype=int)
    on_joint = np.zeros(len(done), dtype=bool)
    if feas.any():
        on_joint[np.flatnonzero(feas)[nondominated_mask(F[feas])]] = True
    joint, own, joint_trials, own_trials = {}, {}, {}, {}
    on_any = on_joint.copy()
    for m in study.user_attrs.get("settings", {}).get("mechanisms", sorted(set(mech))):
        idx = np.flatnonzero(feas & (mech == m))
        on_own = np.zeros(len(done), dtype=bool)
        if len(idx):
            on_own[idx[nondominated_mask(F[idx])]] = True
        only_own = on_own & ~on_joint
        on_any |= on_own
        joint[m] = raw[on_joint & (mech == m)]
        joint_trials[m] = number[on_joint & (mech == m)].tolist()
        own[m] = raw[only_own]
        own_trials[m] = number[only_own].tolist()
    finite = np.all(np.isfinite(raw), axis=1)
    return FrontLayers(
        names,
        joint,
        own,
        own_trials,
        joint_trials,
        raw[feas & ~on_any & finite],
        raw[~feas & finite],
    )


FAINT = {"color": "rgba(120,120,120,0.25)", "size": 5}
INFEASIBLE = {"color": "rgba(214,39,40,0.22)", "size": 5, "symbol": "x"}


MECHANISM_COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd")  # in the study's order


def _layer_traces(layers: FrontLayers, dims: tuple[str, ...]):
    """(kwargs of a trace) for each layer, back to front, in the objectives ``dims``."""
    ix = [layers.names.index(k) for k in dims]
    colour = {m: MECHANISM_COLOURS[i % 4] for i, m in enumerate(layers.joint)}

    def xyz(F):
        F = np.asarray(F).reshape(-1, len(layers.names))
        return dict(zip("xyz", (F[:, i] for i in ix)))

    # the faint layers are context: no hover, so that a click on a front design that one of
    # them overlaps (the same two objectives, another third) picks the front design
    out = [
        {
            "name": "infeasible trials",
            "marker": INFEASIBLE,
            "hoverinfo": "skip",
            **xyz(layers.infeasible),
        },
        {
            "name": "dominated feasible trials",
            "marker": FAINT,
            "hoverinfo": "skip",
            **xyz(layers.dominated),
        },
    ]
    for m, F in layers.own.items():
        if len(F):
            out.append(
                {
                    "name": f"{m}: its own front only",
                    "marker": {"size": 8, "symbol": "circle-open", "color": colour[m]},
                    "customdata": layers.own_trials[m],
                    **xyz(F),
                }
            )
    for m, F in layers.joint.items():
        if len(F):
            out.append(
                {
                    "name": f"{m}: on the joint front",
                    "marker": {"size": 10, "color": colour[m]},
                    "customdata": layers.joint_trials[m],
                    **xyz(F),
                }
            )
    return out


def add_marks(fig, marks: dict | None, x: str, y: str) -> None:
    """Designs to compare with (``marks``: label -> objectives, the paper's) as labelled black
    crosses on a two-objective figure."""
    for label, obj in (marks or {}).items():
        fig.add_scatter(
            x=[obj[x]],
            y=[obj[y]],
            mode="markers+text",
            text=[label],
            name=label,
            textposition="top center",
            marker={"symbol": "x", "size": 14, "color": "black"},
        )


def front_figure_2d(layers: FrontLayers, x: str, y: str, marks: dict | None = None, title=""):
    """Two objectives of the front with every layer; the better direction on each axis; paper
    designs (``marks``: label -> objectives) as crosses."""
    import plotly.graph_objects as go

    fig = go.Figure()
    for tr in _layer_traces(layers, (x, y)):
        data = tr.get("customdata")
        hover = (
            {}
            if tr.get("hoverinfo") == "skip"  # a hover template would bring the hover back
            else {
                "hovertemplate": ("trial %{customdata}<br>" if data is not None else "")
                + "%{x:.4g}, %{y:.4g}<extra>%{fullData.name}</extra>"
            }
        )
        fig.add_scatter(mode="markers", **hover, **tr)
    add_marks(fig, marks, x, y)
    fig.update_layout(title=title, xaxis_title=axis_title(x), yaxis_title=axis_title(y))
    fig.update_layout(height=520, legend={"orientation": "h", "y": -0.2})
    return fig


def front_figure_3d(layers: FrontLayers, marks: dict | None = None, title=""):
    """All three objectives at once (a 3-D scatter): the front designs, dominated and infeasible
    trials faint behind them, the better direction on each axis."""
    import plotly.graph_objects as go

    names = layers.names
    fig = go.Figure()
    for tr in _layer_traces(layers, names):
        marker = {**tr.pop("marker")}
        marker["size"] = max(3, marker.get("size", 6) - 4)
        fig.add_scatter3d(mode="markers", marker=marker, **tr)
    for label, obj in (marks or {}).items():
        fig.add_scatter3d(
            x=[obj[names[0]]],
            y=[obj[names[1]]],
            z=[obj[names[2]]],
            mode="markers+text",
            text=[label],
            name=label,
            marker={"symbol": "diamond", "size": 6, "color": "black"},
        )
    fig.update_layout(
        title=title,
        height=620,
        scene={
            **{f"{a}axis": {"title": {"text": axis_title(k, True)}} for a, k in zip("xyz", names)},
            "aspectmode": "cube",
            "camera": {"eye": {"x": 1.6, "y": 1.6, "z": 1.0}},
        },
        legend={"orientation": "h", "y": -0.05},
    )
    return fig
