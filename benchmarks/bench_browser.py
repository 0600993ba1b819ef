"""Dashboard speed measured in a real browser (headless Chromium through Playwright): each page's
first load (navigation until its charts are drawn and the app is idle) and the design explorer's
re-render after one step of the lever slider (key press until both charts show the new design,
which the browser switches itself from precomputed frames, and until the server's answer, checks
included, is drawn),
beside the same step on a page that holds nothing but a slider and its value as text (what
Streamlit itself costs in this browser: the floor under any page). Prints min and median over
several runs. First loads are on a new server with the browser's cache filled by an earlier
visit (a returning user) and with an empty one (a first visit ever), each beside Streamlit's own
floor: a page of one table and one chart. Also: the ride page's road class changed and its
sweep-size slider stepped, three identification examples picked, and a study of 1 000 trials
opened on the Search page. Writes benchmarks/results/browser.json.

    python benchmarks/bench_browser.py [--runs 5] [--study-trials 1000]
"""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PAGES = {  # path -> (text that appears when it is drawn, plots it draws)
    "/": ("Requirement checks", 1),
    "/Design_explorer": ("checks,", 1),
    "/Ride_comfort": ("Ride comfort", 2),
    "/Identification": ("Candidates (held-out score)", 1),
    "/Search": ("Pareto front", 3),
}
IDLE = "() => !document.querySelector('[data-testid=\"stStatusWidget\"]')"


def _load(page, url, text, plots):
    t0 = time.perf_counter()
    page.goto(url)
    page.wait_for_selector(f"text={text}", timeout=180_000)
    page.wait_for_function(
        f"() => document.querySelectorAll('.js-plotly-plot').length >= {plots}", timeout=180_000
    )
    page.wait_for_function(IDLE, timeout=180_000)
    return time.perf_counter() - t0


CHARTS = "[...document.querySelectorAll('.js-plotly-plot')]"


def _slider_step(page) -> tuple[float, float]:
    """One ArrowRight on the lever slider: the time until every chart is redrawn (the browser
    switches them itself), and until the server's answer to the new value is drawn (both charts
    hold the value it drew, the checks above them came first) and the app is idle."""
    before = page.evaluate(f"() => {CHARTS}.map((c) => c.innerHTML)")
    handle = page.locator(
        "[data-testid='stSidebar'] [data-testid='stSlider'] input[type='range']"
    ).first
    handle.focus()
    value = float(handle.get_attribute("value"))
    t0 = time.perf_counter()
    page.keyboard.press("ArrowRight")
    page.wait_for_function(  # a chart may be absent for a moment while it is replaced
        f"(old) => {CHARTS}.length === old.length && "
        f"{CHARTS}.every((c, i) => c.innerHTML !== old[i])",
        arg=before,
        timeout=60_000,
    )
    t_chart = time.perf_counter() - t0
    page.wait_for_function(
        "(v) => [...document.querySelectorAll('div.ds-live-chart')].every("
        "(d) => Math.abs(parseFloat(d.dataset.current) - v) < 1e-6)",
        arg=value + 1.0,
        timeout=60_000,
    )
    page.wait_for_function(IDLE, timeout=60_000)
    return t_chart, time.perf_counter() - t0


def _chart_change(page, act, timeout_ms: int = 120_000) -> float:
    """``act()``, then the time until the page's first chart is redrawn and the app is idle."""
    before = page.locator(".js-plotly-plot").first.inner_html()
    t0 = time.perf_counter()
    act()
    page.wait_for_function(
        "(old) => document.querySelector('.js-plotly-plot') && "
        "document.querySelector('.js-plotly-plot').innerHTML !== old",
        arg=before,
        timeout=timeout_ms,
    )
    page.wait_for_function(IDLE, timeout=timeout_ms)
    return time.perf_counter() - t0


def _choose(page, label: str, option: str, where: str = "[data-testid='stSidebar']"):
    """Pick ``option`` in the select box labelled ``label``."""
    box = page.locator(f"{where} [data-testid='stSelectbox']").filter(has_text=label).first
    box.click()
    page.get_by_role("option", name=option, exact=True).click()


def _ride_changes(page, base: str) -> dict[str, list[float]]:
    """The ride page: the road class changed (C to D and back, each a new sweep the first time)
    and single steps of the sweep-size slider (each a new sweep)."""
    _load(page, base + "/Ride_comfort", *PAGES["/Ride_comfort"])
    out = {"road_class_change": [], "sweep_points_step": []}
    for road in ("D", "B", "C"):
        out["road_class_change"].append(
            _chart_change(page, lambda r=road: _choose(page, "ISO 8608 road class", r))
        )
    slider = page.locator("[data-testid='stMain'] [data-testid='stSlider']").filter(
        has_text="Points in the q sweep"
    )
    for _ in range(5):
        handle = slider.locator("input[type='range']").first
        handle.focus()
        out["sweep_points_step"].append(
            _chart_change(page, lambda: page.keyboard.press("ArrowRight"))
        )
    return out


def _identification_examples(page, base: str) -> list[float]:
    """The identification page: every virtual-rig example picked in turn (read from the disk
    cache and identified)."""
    from designspace.identify.simulation.cases import standard_cases

    _load(page, base + "/Identification", *PAGES["/Identification"])
    out = []
    for case in standard_cases():
        out.append(
            _chart_change(
                page,
                lambda c=case: _choose(
                    page, "Effect injected on the virtual rig", c, "[data-testid='stMain']"
                ),
            )
        )
    return out


def _open_study(page, base: str, name: str, other: str) -> list[float]:
    """The Search page: the study ``name`` opened from the ``Open study`` box (from ``other``),
    until its front is drawn and the app is idle."""
    _load(page, base + "/Search", *PAGES["/Search"])
    out = []
    for _ in range(2):
        _choose(page, "Open study", other)
        page.wait_for_selector(f"text=Pareto front of {other}", timeout=180_000)
        page.wait_for_function(IDLE, timeout=180_000)
        t0 = time.perf_counter()
        _choose(page, "Open study", name)
        page.wait_for_selector(f"text=Pareto front of {name}", timeout=180_000)
        page.wait_for_function(IDLE, timeout=180_000)
        out.append(time.perf_counter() - t0)
    return out


FLOOR_CHART_PAGE = """import pandas as pd
import plotly.graph_objects as go
import streamlit as st
st.markdown("**floor value**")
st.dataframe(pd.DataFrame({"a": [1.0, 2.0]}))
st.plotly_chart(go.Figure(go.Scatter(x=[1, 2], y=[3, 4])))
"""


def _free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


FLOOR_PAGE = """import streamlit as st
v = st.sidebar.slider("Lever length [mm]", 100.0, 400.0, 200.0, 1.0)
st.markdown(f"**value {v}**")
"""


FLOOR_SLIDER_CHART_PAGE = """import plotly.graph_objects as go
import streamlit as st
v = st.sidebar.slider("Lever length [mm]", 100.0, 400.0, 200.0, 1.0)
st.markdown(f"**value {v}**")
x = [i / 40 for i in range(41)]
fig = go.Figure([go.Scatter(x=x, y=[v * (1 + k * xi) for xi in x]) for k in range(4)])
st.plotly_chart(fig, key="chart")
"""


def _floor_steps(chromium: str, folder: Path, runs: int, page_text: str = "") -> list[float]:
    """The slider step on a page with only a slider and a text (Streamlit's own round trip), or
    another such page (``page_text``: a slider, the text and a chart that follows the slider)."""
    from conftest import serve_dashboard
    from playwright.sync_api import sync_playwright

    script = folder / "floor.py"
    script.write_text(page_text or FLOOR_PAGE)
    out = []
    with serve_dashboard(script=script, timeout_s=120) as base, sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=chromium, args=["--no-sandbox"])
        page = b.new_page(viewport={"width": 1400, "height": 1800})
        page.goto(base)
        page.wait_for_selector("text=value", timeout=120_000)
        page.wait_for_function(IDLE, timeout=120_000)
        page.wait_for_timeout(1000)
        for _ in range(3 * runs):
            before = page.locator("strong").first.inner_text()
            page.locator("[data-testid='stSidebar'] input[type='range']").first.focus()
            t0 = time.perf_counter()
            page.keyboard.press("ArrowRight")
            page.wait_for_function(
                "(old) => document.querySelector('strong').innerText !== old", arg=before
            )
            page.wait_for_function(IDLE, timeout=60_000)
            out.append(time.perf_counter() - t0)
            page.wait_for_timeout(300)
        b.close()
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--study-trials", type=int, default=1000, help="trials of the large study")
    args = ap.parse_args()
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None:
        raise SystemExit("chromium is not installed")
    from playwright.sync_api import sync_playwright

    sys.path.insert(0, str(ROOT / "tests"))
    from conftest import make_study, serve_dashboard

    # the virtual-rig examples' disk cache filled first: a server would fill it in the
    # background, on the cores the measurements use
    subprocess.run([sys.executable, "-m", "designspace.reporting.examples"], check=True)
    tmp = Path(tempfile.mkdtemp(prefix="designspace-bench-"))
    url = make_study(tmp, "bench")
    # a study of args.study_trials trials in the same storage (two workers)
    cmd = [sys.executable, "-m", "designspace.cli", "optimize", "--storage", url, "--study"]
    cmd += ["big", "--trials", str(args.study_trials), "--workers", "2", "--seed", "5"]
    print(f"making a {args.study_trials}-trial study", file=sys.stderr)
    subprocess.run(cmd, check=True, capture_output=True, timeout=3600)
    env_extra = {"DESIGNSPACE_STORAGE": url}
    first, cold, warm, slider, slider_page = {}, {}, {p: [] for p in PAGES}, [], []
    ride: dict[str, list[float]] = {"road_class_change": [], "sweep_points_step": []}
    examples, study_open = [], []
    floor_script = tmp / "floor_chart.py"
    floor_script.write_text(FLOOR_CHART_PAGE)
    floor_first: dict[str, list[float]] = {"cold_browser": [], "warm_browser": []}
    port = _free_port()  # one address for every server: the browser's cache applies to each
    with sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=chromium, args=["--no-sandbox"])
        ctx = b.new_context(viewport={"width": 1400, "height": 1800})
        with serve_dashboard(env_extra, timeout_s=180, port=port) as base:
            page = ctx.new_page()  # a first visit of every page fills the browser's cache
            for path, (text, plots) in PAGES.items():
                _load(page, base + path, text, plots)
            page.close()
        for run in range(args.runs):
            # a new server each run: nothing computed yet, a true first load (the browser has
            # Streamlit's and plotly's scripts in its cache, as a returning user's has)
            with serve_dashboard(env_extra, timeout_s=180, port=port) as base:
                page = ctx.new_page()
                for path, (text, plots) in PAGES.items():
                    first.setdefault(path, []).append(_load(page, base + path, text, plots))
                for path, (text, plots) in PAGES.items():
                    warm[path].append(_load(page, base + path, text, plots))
                _load(page, base + "/Design_explorer", *PAGES["/Design_explorer"])
                for _ in range(3):
                    chart_s, page_s = _slider_step(page)
                    slider.append(chart_s)
                    slider_page.append(page_s)
                for k, v in _ride_changes(page, base).items():
                    ride[k] += v
                examples += _identification_examples(page, base)
                study_open += _open_study(page, base, "big", "bench")
                page.close()
            # the same on a browser that has nothing cached (a first visit ever)
            with serve_dashboard(env_extra, timeout_s=180, port=port) as base:
                fresh = b.new_context(viewport={"width": 1400, "height": 1800}).new_page()
                for path, (text, plots) in PAGES.items():
                    cold.setdefault(path, []).append(_load(fresh, base + path, text, plots))
                fresh.context.close()
            # Streamlit's own floor for a page with a table and a chart, both ways
            with serve_dashboard(script=floor_script, timeout_s=120, port=port) as base:
                fresh = b.new_context(viewport={"width": 1400, "height": 1800}).new_page()
                floor_first["cold_browser"].append(_load(fresh, base, "floor value", 1))
                fresh.context.close()
                page = ctx.new_page()
                floor_first["warm_browser"].append(_load(page, base, "floor value", 1))
                page.close()
            print(f"run {run + 1}/{args.runs} done", file=sys.stderr)
        b.close()

    def stats(v):
        return {"min_s": min(v), "median_s": statistics.median(v), "runs": len(v)}

    out = {
        "first_load_new_server": {p: stats(v) for p, v in first.items()},
        "first_load_new_server_new_browser": {p: stats(v) for p, v in cold.items()},
        "streamlit_floor_first_load_table_and_chart": {k: stats(v) for k, v in floor_first.items()},
        "load_again": {p: stats(v) for p, v in warm.items()},
        "explorer_slider_step": stats(slider),
        "explorer_slider_step_server_answer_drawn": stats(slider_page),
        "streamlit_floor_slider_step": stats(_floor_steps(chromium, tmp, args.runs)),
        "streamlit_floor_slider_step_with_a_chart": stats(
            _floor_steps(chromium, tmp, args.runs, FLOOR_SLIDER_CHART_PAGE)
        ),
        **{f"ride_{k}": stats(v) for k, v in ride.items()},
        "identification_example": stats(examples),
        f"open_a_{args.study_trials}_trial_study": stats(study_open),
    }
    res = ROOT / "benchmarks" / "results" / "browser.json"
    res.parent.mkdir(exist_ok=True)
    res.write_text(json.dumps(out, indent=1) + "\n")
    for k, v in out.items():
        if "min_s" in v:
            print(f"{k}: min {v['min_s']:.3f} s, median {v['median_s']:.3f} s")
        else:
            for p, s in v.items():
                print(f"{k} {p}: min {s['min_s']:.2f} s, median {s['median_s']:.2f} s")
    shutil.rmtree(tmp, ignore_errors=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
