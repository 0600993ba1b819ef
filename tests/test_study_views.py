"""The whole-study views of the Search page (designspace.reporting.study_views) on small
in-memory studies whose answers are known: which trials are on which front, the hypervolume
history against the study's own figure, the importances of a parameter that alone sets an
objective, and the state of a study."""

import numpy as np
import optuna
import pytest

from designspace.reporting import study_views as views
from designspace.search import jobs
from designspace.search.problem import DIRECTIONS, OBJECTIVES

optuna.logging.set_verbosity(optuna.logging.WARNING)


def _trial(mech, mass, cost, margin, feasible=True, x=0.0, binding=()):
    return optuna.trial.create_trial(
        params={"x": x, "mechanism": mech},
        distributions={
            "x": optuna.distributions.FloatDistribution(0.0, 1.0),
            "mechanism": optuna.distributions.CategoricalDistribution(["a", "b"]),
        },
        values=[mass, cost, margin],
        user_attrs={
            "point": {"mechanism": mech},
            "objectives": {"moving_mass_kg": mass, "cost_index": cost, "accel_margin": margin},
            "feasible": feasible,
            "binding": list(binding),
        },
    )


def _study(trials, mechanisms=("a", "b")):
    s = optuna.create_study(directions=[DIRECTIONS[k] for k in OBJECTIVES])
    s.set_user_attr("settings", {"mechanisms": list(mechanisms), "objectives": list(OBJECTIVES)})
    s.add_trials(trials)
    return s


def test_front_layers_sort_every_trial_once():
    s = _study(
        [
            _trial("a", 10, 1.0, 2.0),  # joint front
            _trial("b", 12, 1.2, 1.5),  # dominated by the first: only b's own front
            _trial("b", 13, 1.3, 1.4),  # dominated by another b: dominated
            _trial("a", 5, 0.5, 3.0, feasible=False, binding=["suspension stroke"]),
            _trial("a", 20, 0.8, 1.0),  # joint front (cheapest feasible)
        ]
    )
    layers = views.front_layers(s)
    assert layers.joint_trials == {"a": [0, 4], "b": []}
    assert layers.own_trials == {"a": [], "b": [1]}
    assert len(layers.dominated) == 1 and layers.dominated[0].tolist() == [13, 1.3, 1.4]
    assert layers.infeasible.tolist() == [[5, 0.5, 3.0]]
    # the figures draw every layer behind the fronts, with the better direction on each axis
    fig = views.front_figure_2d(layers, "cost_index", "accel_margin")
    assert [t.name for t in fig.data][:2] == ["infeasible trials", "dominated feasible trials"]
    # the faint layers take no hover, so a click on a front design they overlap picks it (a
    # dominated trial with the same two objectives took the click in the browser test)
    for t in fig.data[:2]:
        assert t.hoverinfo == "skip" and t.hovertemplate is None
    assert all(t.hoverinfo != "skip" for t in fig.data[2:])
    assert fig.layout.xaxis.title.text.endswith("lower is better")
    assert fig.layout.yaxis.title.text.endswith("higher is better")
    fig3 = views.front_figure_3d(layers)
    assert fig3.layout.scene.zaxis.title.text.endswith("higher is better")


def test_every_joint_front_design_is_undominated_and_every_other_is_dominated():
    rng = np.random.default_rng(3)
    trials = [
        _trial(
            str(rng.choice(["a", "b"])),
            *rng.uniform([10, 1, 0.5], [100, 4, 3]).tolist(),
            feasible=bool(rng.random() > 0.3),
        )
        for _ in range(80)
    ]
    layers = views.front_layers(_study(trials))
    feasible = [t.values for t in trials if t.user_attrs["feasible"]]

    def dominated(v):  # by brute force: minimise mass and cost, maximise the margin
        return any(
            w[0] <= v[0] and w[1] <= v[1] and w[2] >= v[2] and list(w) != list(v) for w in feasible
        )

    on_joint = [r for F in layers.joint.values() for r in F]
    assert on_joint and not any(dominated(list(r)) for r in on_joint)
    assert all(dominated(list(r)) for r in layers.dominated)
    assert all(dominated(list(r)) for F in layers.own.values() for r in F)
    n = sum(map(len, layers.joint.values())) + sum(map(len, layers.own.values()))
    assert n + len(layers.dominated) + len(layers.infeasible) == len(trials)


def test_history_ends_at_the_studys_hypervolume_and_never_falls():
    rng = np.random.default_rng(5)
    trials = [_trial("a", *rng.uniform([10, 1, 0.5], [100, 4, 3]).tolist()) for _ in range(300)]
    s = _study(trials, ("a",))
    hist = views.history_frame(s)
    assert len(hist) <= views.HISTORY_POINTS and hist["trials"].iloc[-1] == 300
    assert hist["hypervolume"].iloc[-1] == pytest.approx(jobs.summary(s)["hypervolume"])
    assert np.all(np.diff(hist["hypervolume"]) >= 0)
    assert np.all(np.diff(hist["moving_mass_kg"]) <= 0)  # the best mass only falls
    assert np.all(np.diff(hist["accel_margin"]) >= 0)  # the best margin only rises
    best = min(t.values[0] for t in trials)
    assert hist["moving_mass_kg"].iloc[-1] == pytest.approx(best)


def test_importances_find_the_parameter_that_sets_an_objective():
    rng = np.random.default_rng(7)
    trials = []
    for _ in range(60):
        x = float(rng.uniform())
        trials.append(_trial(str(rng.choice(["a", "b"])), 10 + 90 * x, 2.0, 1.0, x=x))
    table = views.importances(_study(trials))
    mass = table[views.LABELS["moving_mass_kg"]]
    assert mass.idxmax() == "x" and mass["x"] > 0.9
    assert mass.sum() == pytest.approx(1.0)
    assert views.importances(_study(trials[:5])).empty  # too few trials: nothing claimed


def test_progress_and_the_trial_table_say_what_each_trial_did():
    s = _study([_trial("a", 10, 1.0, 2.0), _trial("b", 5, 1, 1, False, binding=["stroke"])])
    s.set_user_attr("target_trials", 4)
    s.enqueue_trial({"x": 0.5, "mechanism": "a"})
    running = s.ask()  # a worker is running a trial
    p = views.progress(s)
    assert p["state"] == "running" and p["trials_running"] == 1 and p["target"] == 4
    assert views.progress_line(p).startswith("Running: 2 of 4 trials done")
    s.tell(running, state=optuna.trial.TrialState.FAIL)
    assert views.progress(s)["state"] == "stopped"
    s.set_user_attr("finished", {"target_trials": 4, "at": "2026-12-21 10:00:00"})
    assert views.progress(s)["state"] == "finished"
    s.set_user_attr("target_trials", 8)  # a resume with a larger target: not finished yet
    assert views.progress(s)["state"] == "stopped"
    table = views.trials_frame(s)
    assert table["state"].tolist() == ["complete", "complete", "fail"]
    assert table["binding check"].tolist()[:2] == ["", "stroke"]
    assert table["failure"].iloc[2].startswith("ended without a result")
    assert "cost index at most 6" in views.hypervolume_sentence(OBJECTIVES)
