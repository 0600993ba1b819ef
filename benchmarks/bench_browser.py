"""Dashboard speed measured in a real browser (headless Chromium through Playwright): each page's
first load (navigation until its charts are drawn and the app is idle) and the design explorer's
re-render after one step of the lever slider (key press until the chart shows the new design),
beside the same step on a page that holds nothing but a slider and its value as text (what
Streamlit itself costs in this browser: the floor under any page). Prints min and median over
several runs; writes benchmarks/results/browser.json.

    python benchmarks/bench_browser.py [--runs 5]
"""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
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


def _slider_step(page):
    """One ArrowRight on the lever slider; time until the envelope chart is redrawn and the app
    is idle again."""
    plot_before = page.locator(".js-plotly-plot").first.inner_html()
    handle = page.locator(
        "[data-testid='stSidebar'] [data-testid='stSlider'] input[type='range']"
    ).first
    handle.focus()
    t0 = time.perf_counter()
    page.keyboard.press("ArrowRight")
    page.wait_for_function(
        "(old) => document.querySelector('.js-plotly-plot').innerHTML !== old",
        arg=plot_before,
        timeout=60_000,
    )
    page.wait_for_function(IDLE, timeout=60_000)
    return time.perf_counter() - t0


FLOOR_PAGE = """import streamlit as st
v = st.sidebar.slider("Lever length [mm]", 100.0, 400.0, 200.0, 1.0)
st.markdown(f"**value {v}**")
"""


def _floor_steps(chromium: str, folder: Path, runs: int) -> list[float]:
    """The slider step on a page with only a slider and a text (Streamlit's own round trip)."""
    from conftest import serve_dashboard
    from playwright.sync_api import sync_playwright

    script = folder / "floor.py"
    script.write_text(FLOOR_PAGE)
    out = []
    with serve_dashboard(script=script, timeout_s=120) as base, sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=chromium, args=["--no-sandbox"])
        page = b.new_page(viewport={"width": 1400, "height": 1800})
        page.goto(base)
        page.wait_for_selector("text=value", timeout=120_000)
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
    args = ap.parse_args()
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None:
        raise SystemExit("chromium is not installed")
    from playwright.sync_api import sync_playwright

    sys.path.insert(0, str(ROOT / "tests"))
    from conftest import make_study, serve_dashboard

    tmp = Path(tempfile.mkdtemp(prefix="designspace-bench-"))
    url = make_study(tmp, "bench")
    env_extra = {"DESIGNSPACE_STORAGE": url}
    first, warm, slider = {}, {p: [] for p in PAGES}, []
    for run in range(args.runs):
        # a new server each run: nothing cached, a true first load
        with serve_dashboard(env_extra, timeout_s=180) as base, sync_playwright() as pw:
            b = pw.chromium.launch(executable_path=chromium, args=["--no-sandbox"])
            page = b.new_page(viewport={"width": 1400, "height": 1800})
            for path, (text, plots) in PAGES.items():
                first.setdefault(path, []).append(_load(page, base + path, text, plots))
            for path, (text, plots) in PAGES.items():
                warm[path].append(_load(page, base + path, text, plots))
            _load(page, base + "/Design_explorer", *PAGES["/Design_explorer"])
            for _ in range(3):
                slider.append(_slider_step(page))
            b.close()
        print(f"run {run + 1}/{args.runs} done", file=sys.stderr)

    def stats(v):
        return {"min_s": min(v), "median_s": statistics.median(v), "runs": len(v)}

    out = {
        "first_load_new_server": {p: stats(v) for p, v in first.items()},
        "load_again": {p: stats(v) for p, v in warm.items()},
        "explorer_slider_step": stats(slider),
        "streamlit_floor_slider_step": stats(_floor_steps(chromium, tmp, args.runs)),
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
