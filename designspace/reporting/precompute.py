"""What the dashboard's pages compute on a first visit, memoised in the process, and computed once
before the server takes visitors (:func:`warm`, called by ``app/serve.py``, ``make run``'s entry).

The pages call these functions (inside their own ``st.cache_*`` wrappers, which hand each session
its own copy); the defaults here are the pages' widget defaults, so the first visit of the ride
page and of the identification page finds its results already computed.
"""

from __future__ import annotations

import functools
import hashlib
import subprocess
import sys
import threading
from collections import OrderedDict
from typing import Any

from .examples import (  # noqa: F401  (EXAMPLE_DEFAULT: the pages' default case)
    EXAMPLE_DEFAULT,
    cached_example,
    missing_examples,
    simulate_example,
)

# the ride page's widget defaults (its road, speed, sweep size, rear input; its bump)
RIDE_DEFAULTS = {"road": "C", "speed_m_s": 15.0, "n_q": 20, "correlation": "delay"}
BUMP_DEFAULTS = {"height_m": 0.10, "frequency_Hz": 10.0, "q_reading": "per_g2"}


@functools.lru_cache(maxsize=32)
def ride_sweep(road: str, speed_m_s: float, n_q: int, correlation: str):
    """The comfort-stroke sweep (PAS, FAS, FASr) and its summary for one road and speed."""
    from ..ride.model import ride_parameters
    from ..ride.tradeoff import comfort_tradeoff, default_q_grid, tradeoff_summary

    p = ride_parameters(speed_m_s=speed_m_s)
    df = comfort_tradeoff(p, road, default_q_grid(n_q), correlation=correlation)
    return df, tradeoff_summary(df, p, road)


def _three_seats(speed_m_s: float, q_reading: str, road_input) -> dict:
    """PAS (the paper's passive damping), FAS and FASr (the paper's q, read as ``q_reading``)
    driven over ``road_input(params) -> (t, front, rear)``."""
    from ..ride.control import PAPER_Q, controller_gain, q_from_paper
    from ..ride.model import ride_parameters
    from ..ride.scenarios import simulate
    from ..ride.tradeoff import PAPER_SEAT_DAMPING_N_S_M

    p = ride_parameters(speed_m_s=speed_m_s)
    t, front, rear = road_input(p)  # the road depends on the speed and the wheelbase only
    sims = {}
    for ctrl, q in (("PAS", None), ("FAS", PAPER_Q["FAS"]), ("FASr", PAPER_Q["FASr"])):
        pp = p.with_(seat_damping_N_s_m=PAPER_SEAT_DAMPING_N_S_M[0]) if ctrl == "PAS" else p
        K = controller_gain(pp, ctrl, None if q is None else q_from_paper(q, q_reading))
        sims[ctrl] = simulate(pp, K, t, front, rear)
    return sims


@functools.lru_cache(maxsize=32)
def ride_bump(speed_m_s: float, height_m: float, frequency_Hz: float, q_reading: str):
    """Time responses of the three seats to a cosine bump, at the paper's q values."""
    from ..ride.scenarios import bump_scenario

    return _three_seats(
        speed_m_s, q_reading, lambda p: bump_scenario(p, height_m, frequency_Hz=frequency_Hz)
    )


@functools.lru_cache(maxsize=16)
def ride_road(speed_m_s: float, road: str, q_reading: str, duration_s: float = 10.0, seed: int = 0):
    """Time responses of the three seats on an ISO 8608 road of class ``road`` (with the
    scenario's bump and pothole), at the paper's q values."""
    from ..ride.scenarios import stochastic_scenario

    return _three_seats(
        speed_m_s, q_reading, lambda p: stochastic_scenario(p, road, duration_s, seed=seed)
    )


@functools.lru_cache(maxsize=32)
def virtual_rig_example(case: str):
    """A virtual-rig log of one standard case (``"(none)"``: no effect), from the disk cache of
    :mod:`.examples` or simulated (:func:`simulate_example`) and kept there."""
    return cached_example(case, simulate_example)


def default_q(controller: str, q_reading: str) -> float:
    """The ride page's default q for a controller: the paper's, read as ``q_reading``, to the
    four digits the page's field shows [1/s^4]."""
    from ..ride.control import PAPER_Q, q_from_paper

    return float(f"{q_from_paper(PAPER_Q[controller], q_reading):.4g}")


def own_ride_defaults() -> tuple:
    """The arguments of :func:`own_ride` for the ride page's first visit: the first bundled
    design, the full-state controller at the paper's q (read per g^2), the page's road, speed
    and bump, the design's own friction, nothing fed forward."""
    import json

    from ..design.paper import DESIGNS_DIR
    from ..design.schema import load_design

    first = sorted(DESIGNS_DIR.glob("*.yaml"))[0]
    design = json.dumps(load_design(first).model_dump(mode="json"), sort_keys=True)
    q = default_q("FAS", BUMP_DEFAULTS["q_reading"])
    road, speed = RIDE_DEFAULTS["road"], RIDE_DEFAULTS["speed_m_s"]
    height, freq = BUMP_DEFAULTS["height_m"], BUMP_DEFAULTS["frequency_Hz"]
    return design, "FAS", q, road, speed, height, freq, None, 0.0


@functools.lru_cache(maxsize=32)
def own_ride(design_json: str, controller, q, road, speed, height, freq, friction, comp):
    """A design's own ride and the ideal actuator's (:mod:`designspace.ride.own_ride`) on the
    ride page's road (20 s) and bump: ``(own, ideal)``."""
    import json

    from ..design.evaluate import resolve
    from ..design.schema import design_from_dict
    from ..ride.own_ride import ComfortSetting, design_comfort, ideal_comfort

    design = design_from_dict(json.loads(design_json), "the chosen design")
    setting = ComfortSetting(controller, q, road, speed, 20.0, 0, height, freq, comp)
    return design_comfort(resolve(design), setting, friction), ideal_comfort(setting)


def log_key(log) -> str:
    """A log's content as a key: its columns, declared model and experiment (not its path)."""
    h = hashlib.sha256()
    for k in sorted(log.data):
        h.update(k.encode())
        h.update(log.data[k].tobytes())
    h.update(repr(log.declared).encode() + log.experiment.encode())
    return h.hexdigest()


_IDENTIFIED: OrderedDict = OrderedDict()
_IDENTIFIED_MAX = 8
_LOCK = threading.Lock()


def identified(log):
    """The identification of one log (:func:`designspace.identify.methods.loop.identify_logs`),
    memoised on the log's content; the last eight are kept."""
    from ..identify.methods.loop import identify_logs

    key = log_key(log)
    with _LOCK:
        if key in _IDENTIFIED:
            _IDENTIFIED.move_to_end(key)
            return _IDENTIFIED[key]
    diag = identify_logs([log])
    with _LOCK:
        _IDENTIFIED[key] = diag
        while len(_IDENTIFIED) > _IDENTIFIED_MAX:
            _IDENTIFIED.popitem(last=False)
    return diag


_STUDIES: dict[tuple[str, str], Any] = {}
_STORAGES: dict[str, Any] = {}
WARM_STUDIES = 5  # the newest studies of the default storage read before a first visit


def storage(url: str):
    """The study storage at ``url``, opened once per process (opening one imports SQLAlchemy
    and Alembic and checks the schema)."""
    from ..search import jobs

    with _LOCK:
        if url in _STORAGES:
            return _STORAGES[url]
    opened = jobs.open_storage(url)
    with _LOCK:
        return _STORAGES.setdefault(url, opened)


def study(url: str, name: str):
    """A study, kept for the life of the process: Optuna's storage cache then holds its finished
    trials, and a refresh reads only the trials that are new or were running."""
    from ..search import jobs

    with _LOCK:
        if (url, name) in _STUDIES:
            return _STUDIES[(url, name)]
    loaded = jobs.load_study(storage(url), name)
    with _LOCK:
        return _STUDIES.setdefault((url, name), loaded)


def study_stamp(url: str, name: str) -> tuple:
    """What a view of a study depends on: its trials' number, how many have finished, and
    whether its run has ended."""
    s = study(url, name)
    trials = s.get_trials(deepcopy=False)
    finished = sum(t.state.is_finished() for t in trials)
    return (len(trials), finished, str(s.user_attrs.get("finished")))


@functools.lru_cache(maxsize=16)
def study_views(url: str, name: str, stamp: tuple) -> dict:
    """Every view of the whole study (:mod:`.study_views`: progress, trial table, history, front
    layers) at one ``stamp`` of it."""
    from . import study_views as views

    s = study(url, name)
    return {
        "progress": views.progress(s),
        "trials": views.trials_frame(s),
        "history": views.history_frame(s),
        "layers": views.front_layers(s),
    }


def warm_studies(url: str, n: int = WARM_STUDIES) -> None:
    """Read the ``n`` newest studies of a storage and compute their views (a first visit of the
    Search page then only draws them)."""
    from ..search import jobs

    for entry in jobs.list_studies(url, storage)[:n]:
        study_views(url, entry["study"], study_stamp(url, entry["study"]))


def warm(progress=None) -> None:
    """Import what the pages import and compute their first-visit results (the ride sweep and
    bump at the page defaults, the default identification example). ``progress(text)`` is told
    each stage."""
    say = progress or (lambda _text: None)
    say("importing the models and plotly")
    import plotly.graph_objects  # noqa: F401

    from ..catalogs import load_catalogs
    from ..design import evaluate  # noqa: F401
    from ..search import jobs  # noqa: F401

    load_catalogs()
    say("computing the ride page's sweep and bump")
    ride_sweep(**RIDE_DEFAULTS)
    ride_bump(RIDE_DEFAULTS["speed_m_s"], **BUMP_DEFAULTS)
    say("simulating the first bundled design's own ride")
    own_ride(*own_ride_defaults())
    import pandas  # noqa: F401
    import pyarrow  # noqa: F401  (Streamlit's tables)

    say("identifying the default virtual-rig example")
    identified(virtual_rig_example(EXAMPLE_DEFAULT))
    if missing_examples():  # simulated in a process of their own, at low priority
        say("simulating the other virtual-rig examples in the background")
        subprocess.Popen(
            [sys.executable, "-m", "designspace.reporting.examples"],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            start_new_session=True,
        )
    # before the server answers, not in a thread beside it: a thread reading a 1 000-trial study
    # (2.2 s) held the interpreter while the first visit's page ran, 0.45 s later on Home
    say("reading the newest studies")
    _warm_quietly(jobs.storage_url(None))


def _warm_quietly(url: str) -> None:
    """:func:`warm_studies`, whose failure (a storage that went away) only costs the page the
    time it would have saved."""
    try:
        warm_studies(url)
    except Exception:  # noqa: BLE001  (the page reads the study again and names the problem)
        pass
