"""Headless optimisation jobs: studies in a local SQLite file or on a PostgreSQL server.

A study keeps its settings (method, seed, mechanisms, requirements) as study attributes, so any
number of worker processes, on one machine or many, can join it with only the storage URL and the
study name, and a rerun resumes it. Both storages are Optuna's RDB storage with heartbeats: a
worker that dies mid-trial stops beating, the next worker that starts a trial marks it failed, and
the failed trial is queued again with the same parameters (``RetryFailedTrialCallback``).
"""

from __future__ import annotations

import math
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import optuna

from .. import __version__
from ..catalogs import Catalogs, load_catalogs
from ..design.duty import DutyCycle
from ..design.schema import Requirements, requirements_from_dict
from ..errors import DesignspaceError, SearchError
from .optuna_search import (
    CONSTRAINT,
    DEFAULT_METHOD,
    METHODS,
    NOT_RUN,
    TrialObjective,
    directions,
    make_sampler,
    polish_study,
)
from .pareto import hypervolume, nondominated_mask
from .problem import OBJECTIVES, Problem, reference_vector, to_minimization
from .space import DesignSpace
from .storage import (  # noqa: F401  (the storage helpers are part of the jobs interface)
    DEFAULT_STORAGE,
    HEARTBEAT_S,
    _creation_lock,
    _safe,
    _sqlite_path,
    open_storage,
    quiet_optuna,
    storage_url,
)


def create_study(
    storage,
    name: str,
    method: str,
    seed: int,
    requirements: Requirements,
    mechanisms: tuple[str, ...],
    catalogs: Catalogs,
    objectives: tuple[str, ...] = OBJECTIVES,
) -> optuna.Study:
    """Create the study, or load it and check that its settings are the same (a resume)."""
    if method not in METHODS:
        raise SearchError(f"--method {method!r}: not one of {', '.join(METHODS)}")
    settings = {
        "method": method,
        "seed": seed,
        "mechanisms": list(mechanisms),
        "requirements": requirements.model_dump(mode="json"),
        "catalog_sha256": catalogs.hashes(),
        "objectives": list(objectives),
        "designspace": __version__,
        "created": time.strftime("%Y-%m-%dT%H:%M:%S"),
    }
    with _creation_lock(storage.url):
        study = optuna.create_study(
            storage=storage,
            study_name=name,
            directions=directions(objectives),
            load_if_exists=True,
        )
        old = study.user_attrs.get("settings")
        if old is None:
            study.set_user_attr("settings", settings)
            return study
    for key in ("method", "seed", "mechanisms", "requirements", "objectives"):
        if old.get(key) != settings[key]:
            raise SearchError(
                f"study {name!r} exists with another {key} ({old.get(key)!r}); "
                "use another --study name"
            )
    return study


def load_study(storage, name: str) -> optuna.Study:
    try:
        return optuna.load_study(study_name=name, storage=storage)
    except KeyError:
        names = [s.study_name for s in optuna.get_all_study_summaries(storage)]
        raise SearchError(
            f"--study {name!r}: no such study (have: {', '.join(names) or 'none'})"
        ) from None


def problem_for(study: optuna.Study, catalogs: Catalogs | None = None) -> Problem:
    """The problem a study was created for (its stored requirements and mechanisms)."""
    s = study.user_attrs["settings"]
    req = requirements_from_dict(s["requirements"], f"study {study.study_name}")
    cats = catalogs or load_catalogs()
    space = DesignSpace(cats, req, tuple(s["mechanisms"]))
    return Problem(space, duty_for(req), study_objectives(study))


def comfort_bound(req: Requirements) -> float:
    """The comfort objective's bound: the ideal actuator's Wk RMS on the requirements' ride, by
    the same time-domain run as a design's [m/s^2]."""
    from ..ride.own_ride import comfort_setting, ideal_comfort

    return ideal_comfort(comfort_setting(req)).figures["wk_rms_m_s2"]


def study_objectives(study: optuna.Study) -> tuple[str, ...]:
    """The objective set a study optimises (its settings; the ``drive`` set for older ones)."""
    return tuple(study.user_attrs.get("settings", {}).get("objectives", OBJECTIVES))


def duty_for(req: Requirements) -> DutyCycle | None:
    """The ride duty cycle when the requirements carry one, else None (the Table 1 corners)."""
    if req.duty_cycle is None:
        return None
    from ..ride.scenarios import duty_cycle

    return duty_cycle(req.duty_cycle)


def _n_complete(study: optuna.Study) -> int:
    """The study's complete search trials (the polish's neighbours not counted)."""
    done = study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))
    return sum(not t.user_attrs.get("polish") for t in done)


def worker(
    url: str,
    name: str,
    n_trials: int,
    seed: int,
    heartbeat_s: int | None = None,
    until_target: bool = False,
) -> int:
    """Join the study and run ``n_trials`` trials (``until_target``: stop at the study's target)."""
    storage = open_storage(url, heartbeat_s)
    study = load_study(storage, name)
    method = study.user_attrs["settings"]["method"]
    problem = problem_for(study)
    objective = TrialObjective(problem, method)
    study.sampler = make_sampler(method, seed)
    fn = _until_target(objective) if until_target else objective
    study.optimize(fn, n_trials=n_trials, catch=(DesignspaceError,))
    return n_trials


def _until_target(objective: Callable[[optuna.Trial], Any]) -> Callable[[optuna.Trial], Any]:
    """The objective, but a trial that starts when the study's earlier trials, complete or still
    running, already make its target is not run (pruned, and this worker stops): ``--trials N``
    means N complete trials in the study, however many runs work on it at once."""

    def guarded(trial: optuna.Trial):
        target = trial.study.user_attrs.get("target_trials")
        if target is not None:
            live = (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.RUNNING)
            ahead = sum(
                t.number < trial.number and not t.user_attrs.get("polish")
                for t in trial.study.get_trials(deepcopy=False, states=live)
            )
            if ahead >= target:
                trial.study.stop()
                trial.set_constraint(CONSTRAINT, NOT_RUN)  # no sampler counts it as feasible
                raise optuna.TrialPruned("the study has its target number of trials")
        return objective(trial)

    return guarded


def worker_command(
    url: str, name: str, n_trials: int, seed: int, heartbeat_s: int | None
) -> list[str]:
    """The command line of one worker (``designspace worker``), which any machine can also run."""
    cmd = [
        sys.executable,
        "-m",
        "designspace.cli",
        "worker",
        "--storage",
        url,
        "--study",
        name,
        "--trials",
        str(n_trials),
        "--seed",
        str(seed),
    ]
    if heartbeat_s:
        cmd += ["--heartbeat-s", str(heartbeat_s)]
    return cmd + ["--until-target"]


def run(
    url: str | None,
    name: str,
    total_trials: int,
    *,
    method: str = DEFAULT_METHOD,
    seed: int = 0,
    workers: int = 1,
    requirements: Requirements | None = None,
    mechanisms: tuple[str, ...] | None = None,
    catalogs: Catalogs | None = None,
    heartbeat_s: int | None = None,
    progress: Callable[[dict], None] | None = None,
    objectives: tuple[str, ...] = OBJECTIVES,
) -> dict:
    """Run (or resume) a study until it has ``total_trials`` complete trials, with ``workers``
    processes, on the objective set ``objectives``."""
    if total_trials <= 0:
        raise SearchError(f"--trials {total_trials}: must be a positive number of trials")
    if workers <= 0:
        raise SearchError(f"--workers {workers}: must be at least 1")
    url = storage_url(url)
    cats = catalogs or load_catalogs()
    req = requirements or Requirements()
    space = DesignSpace(cats, req, mechanisms)
    storage = open_storage(url, heartbeat_s, create=True)
    study = create_study(storage, name, method, seed, req, space.mechanisms, cats, objectives)
    if "comfort_wk_m_s2" in objectives and "comfort_bound_wk_m_s2" not in study.user_attrs:
        study.set_user_attr("comfort_bound_wk_m_s2", comfort_bound(req))
    with _creation_lock(url):
        # runs that work on one study at once draw apart (the same seed would repeat its samples)
        run_index = int(study.user_attrs.get("runs_started", 0))
        study.set_user_attr("runs_started", run_index + 1)
    for _ in range(3):  # a round whose trials failed (a worker killed) is topped up
        # the study's target: every worker, of this run or of another on the same study, stops
        # starting trials once the study has it (:func:`worker`)
        study.set_user_attr("target_trials", int(total_trials))
        optuna.storages.fail_stale_trials(study)
        if _n_complete(study) >= total_trials:
            break
        run_seed = seed + 1_000_000 * run_index
        _run_round(url, study, name, total_trials, run_seed, workers, heartbeat_s, progress)
    polish_study(study, Problem(space, duty_for(req), objectives))
    # the dashboard says "finished" from this (a later run with a larger target says it again)
    at = time.strftime("%Y-%m-%d %H:%M:%S")
    study.set_user_attr("finished", {"target_trials": int(total_trials), "at": at})
    out = summary(study, total_trials)
    if progress:
        progress(out)
    return out


def _run_round(url, study, name, total_trials, seed, workers, heartbeat_s, progress) -> None:
    remaining = max(total_trials - _n_complete(study), 0)
    shares = [remaining // workers + (1 if k < remaining % workers else 0) for k in range(workers)]
    shares = [s for s in shares if s > 0]
    n_before = len(study.trials)
    base_seed = seed + 1000 * n_before  # a resumed run draws new samples, reproducibly
    jobs = [(url, name, s, base_seed + k, heartbeat_s) for k, s in enumerate(shares)]
    if not jobs:
        return
    procs = [
        subprocess.Popen(worker_command(*j), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        for j in jobs
    ]
    try:
        while any(p.poll() is None for p in procs):
            if progress:
                progress(summary(study, total_trials))
            time.sleep(0.5)
    finally:
        for p in procs:
            if p.poll() is None:
                p.terminate()
            p.wait()
    bad = []
    for p in procs:
        err = p.stderr.read().decode(errors="replace").strip().splitlines()
        p.stderr.close()
        if p.returncode != 0:
            bad.append((p.returncode, err[-1] if err else ""))
    if bad:
        raise SearchError(
            f"study {name!r}: a worker ended with exit status {bad[0][0]}: {bad[0][1][:300]}"
        )


def feasible_front(
    study: optuna.Study, mechanism: str | None = None
) -> list[optuna.trial.FrozenTrial]:
    """The feasible, non-dominated complete trials of a study: all mechanisms together, or the
    front of one mechanism's own trials."""
    trials = [
        t
        for t in study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))
        if t.user_attrs.get("feasible")
        and (mechanism is None or t.user_attrs["point"]["mechanism"] == mechanism)
    ]
    if not trials:
        return []
    F = np.array([to_minimization(t.user_attrs["objectives"]) for t in trials])
    keep = nondominated_mask(F)
    return [t for t, k in zip(trials, keep) if k]


def summary(study: optuna.Study, target: int | None = None) -> dict:
    """A study's counts and hypervolume: ``trials_complete`` counts the search's trials (what
    ``--trials`` asks for), ``polish_trials`` the neighbours the polish added; the hypervolume is
    of every feasible design."""
    trials = study.get_trials(deepcopy=False)
    states = optuna.trial.TrialState
    done = [t for t in trials if t.state == states.COMPLETE]
    feas = [t for t in done if t.user_attrs.get("feasible")]
    F = (
        np.array([to_minimization(t.user_attrs["objectives"]) for t in feas])
        if feas
        else np.zeros((0, 3))
    )
    return {
        "study": study.study_name,
        "trials_complete": sum(not t.user_attrs.get("polish") for t in done),
        "polish_trials": sum(bool(t.user_attrs.get("polish")) for t in done),
        "target": target,
        "trials_failed": sum(t.state == states.FAIL for t in trials),
        "trials_running": sum(t.state == states.RUNNING for t in trials),
        "feasible": len(feas),
        "hypervolume": hypervolume(F, reference_vector(study_objectives(study))),
        "objectives": list(study_objectives(study)),
        "comfort_bound_wk_m_s2": study.user_attrs.get("comfort_bound_wk_m_s2"),
        # the polish's evaluations included (those of the neighbours it did not keep too)
        "model_evaluations": int(sum(t.user_attrs.get("model_evaluations", 0) for t in done))
        + int(study.user_attrs.get("polish_evaluations", 0)),
    }


def least_violation(study: optuna.Study, n: int = 5) -> list[optuna.trial.FrozenTrial]:
    done = [
        t
        for t in study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))
        if t.user_attrs.get("violation") is not None
    ]
    return sorted(done, key=lambda t: t.user_attrs["violation"])[:n]


def trial_by_number(study: optuna.Study, number: int) -> optuna.trial.FrozenTrial:
    for t in study.get_trials(deepcopy=False):
        if t.number == number:
            if t.state != optuna.trial.TrialState.COMPLETE or "point" not in t.user_attrs:
                raise SearchError(
                    f"--trial {number}: trial is {t.state.name.lower()}, not complete"
                )
            return t
    raise SearchError(
        f"--trial {number}: no such trial in study {study.study_name!r} ({len(study.trials)} "
        "trials)"
    )


def finite_or_none(v):
    return v if isinstance(v, (int, float)) and math.isfinite(v) else None


def list_studies(
    url: str | None = None, open_with: Callable[[str], Any] | None = None
) -> list[dict]:
    """The studies in a storage (newest first: name and, for studies that record it, when it was
    created); none where the storage file does not exist yet. ``open_with(url)``: how to open
    the storage (the dashboard keeps its storages open); :func:`open_storage` by default."""
    url = storage_url(url)
    path = _sqlite_path(url)
    if path is not None and not path.exists():
        return []
    storage = (open_with or open_storage)(url)
    # the studies' own records: nothing reads their trials (Optuna's study summaries, and even
    # its trial count, read every trial of every study); newest first, as the storage numbers
    # its studies when it creates them
    studies = sorted(
        storage.get_all_studies(),
        key=lambda s: storage.get_study_id_from_name(s.study_name),
        reverse=True,
    )
    return [
        {"study": s.study_name, "started": s.user_attrs.get("settings", {}).get("created", "")}
        for s in studies
    ]


def launch(
    url: str | None,
    name: str,
    total_trials: int,
    *,
    method: str = DEFAULT_METHOD,
    seed: int = 0,
    workers: int = 1,
    requirements_path: str | Path | None = None,
    mechanism: str = "both",
    log_path: str | Path | None = None,
    objectives: str = "drive",
) -> subprocess.Popen:
    """Start ``designspace optimize`` in the background (the dashboard's Search page);
    ``objectives``: the name of an objective set."""
    if total_trials <= 0:
        raise SearchError(f"trials {total_trials}: must be a positive number of trials")
    cmd = [
        sys.executable,
        "-m",
        "designspace.cli",
        "optimize",
        "--storage",
        storage_url(url),
        "--study",
        name,
        "--trials",
        str(total_trials),
        "--method",
        method,
        "--seed",
        str(seed),
        "--workers",
        str(workers),
        "--mechanism",
        mechanism,
        "--objectives",
        objectives,
    ]
    if requirements_path:
        cmd += ["--requirements", str(requirements_path)]
    out = open(log_path, "ab") if log_path else subprocess.DEVNULL
    try:
        return subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT, start_new_session=True)
    finally:
        if log_path:
            out.close()
