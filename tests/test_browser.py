"""End-to-end in headless Chromium (Debian's ``chromium``, driven by Playwright with its executable
path: Playwright never downloads a browser): each page opens without a browser error, a changed
input changes the result, and a design picked on the Search page downloads as a design file that
``evaluate`` reads. Screenshots go to ``docs/screenshots/``."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from conftest import make_study, serve_dashboard

pytestmark = pytest.mark.slow
ROOT = Path(__file__).resolve().parent.parent
SHOTS = ROOT / "docs" / "screenshots"
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run"]
ARGS += ["--disable-background-networking", "--disable-component-update", "--disable-sync"]


def _need_browser():
    try:
        import playwright  # noqa: F401
    except ImportError:
        pytest.fail("playwright is not installed") if os.environ.get("CI") else pytest.skip(
            "no playwright"
        )
    if CHROMIUM is None:
        pytest.fail("chromium is not installed") if os.environ.get("CI") else pytest.skip(
            "no chromium"
        )


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    _need_browser()
    d = tmp_path_factory.mktemp("browser")
    url = make_study(d, "browser")
    with serve_dashboard({"DESIGNSPACE_STORAGE": url}) as base:
        yield base, d


@pytest.fixture(scope="module")
def browser():
    _need_browser()
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        yield b
        b.close()


def _page(browser, errors):
    page = browser.new_page(viewport={"width": 1400, "height": 1800}, accept_downloads=True)
    page.on("pageerror", lambda e: errors.append(str(e)))
    return page


def _wait_idle(page, timeout_ms=120_000, plots=0):
    page.wait_for_selector("[data-testid='stApp']", timeout=timeout_ms)
    if plots:
        enough = f"() => document.querySelectorAll('.js-plotly-plot').length >= {plots}"
        page.wait_for_function(enough, timeout=timeout_ms)
    running = "() => !document.querySelector('[data-testid=\"stStatusWidget\"]')"
    page.wait_for_function(running, timeout=timeout_ms)
    page.wait_for_timeout(1500)


def _upload_page(browser, base, errors):
    """The identification page with its upload fields shown: the page and its two file inputs
    (the log's CSV, its sidecar)."""
    page = _page(browser, errors)
    page.goto(base + "/Identification")
    page.wait_for_selector("text=Identification from rig logs", timeout=120_000)
    _wait_idle(page)
    page.get_by_text("upload CSV + YAML").click()
    _wait_idle(page)
    return page, page.locator("input[type='file']")


def _upload(page, inputs, index, path):
    """Put ``path`` in file field ``index`` and wait until the field shows it and the rerun it
    starts has finished, so that the next upload does not land on a field being redrawn."""
    inputs.nth(index).set_input_files(str(path))
    field = page.locator("[data-testid='stFileUploader']").nth(index)
    field.get_by_text(Path(path).name).first.wait_for(timeout=60_000)
    _wait_idle(page)


def test_home_and_explorer_pages(server, browser):
    base, _ = server
    errors = []
    page = _page(browser, errors)
    page.goto(base + "/")
    page.wait_for_selector("text=Requirement checks", timeout=120_000)
    _wait_idle(page, plots=1)
    SHOTS.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(SHOTS / "home.png"), full_page=True)
    # another design: its own checks
    page.locator("[data-testid='stMain'] [data-testid='stSelectbox']").first.click()
    page.locator("[role='option']").filter(has_text="design2_kempe.yaml").click()
    page.wait_for_selector("text=Requirement checks: design2_kempe.yaml", timeout=60_000)
    page.goto(base + "/Design_explorer")
    page.wait_for_selector("text=checks,", timeout=120_000)
    _wait_idle(page, plots=1)
    before = page.locator("[data-testid='stAlert']").first.inner_text()
    page.screenshot(path=str(SHOTS / "design_explorer.png"), full_page=True)
    assert before
    # one step of the lever slider redraws the envelopes for the new design, in place: the
    # chart's element is the one drawn before (a chart built anew costs three times as much)
    chart = page.locator(".js-plotly-plot").first.inner_html()
    page.evaluate("() => { document.querySelector('.js-plotly-plot').dataset.drawnBefore = '1'; }")
    page.locator(
        "[data-testid='stSidebar'] [data-testid='stSlider'] input[type='range']"
    ).first.focus()
    page.keyboard.press("ArrowRight")
    page.wait_for_function(  # the chart may be absent for a moment while it is replaced
        "(old) => document.querySelector('.js-plotly-plot') && "
        "document.querySelector('.js-plotly-plot').innerHTML !== old",
        arg=chart,
        timeout=60_000,
    )
    assert page.evaluate("() => document.querySelector('.js-plotly-plot').dataset.drawnBefore")
    _wait_idle(page)
    # the download holds the design as the slider left it
    lever_mm = float(
        page.locator(
            "[data-testid='stSidebar'] [data-testid='stSliderThumbValue']"
        ).first.inner_text()
    )
    with page.expect_download() as dl:
        page.get_by_text("Download design (YAML, with provenance)").click()
    saved = yaml.safe_load(Path(dl.value.path()).read_text())
    assert saved["name"].endswith("_edited")
    assert saved["geometry"]["lever_length_m"] == pytest.approx(lever_mm / 1e3)
    assert not errors, errors


def test_search_page_pick_and_download(server, browser, tmp_path):
    base, _ = server
    errors = []
    page = _page(browser, errors)
    page.goto(base + "/Search")
    page.wait_for_selector("text=Pareto front of browser", timeout=120_000)
    _wait_idle(page, plots=3)
    page.screenshot(path=str(SHOTS / "search.png"), full_page=True)

    def download(name):
        with page.expect_download() as dl:
            page.get_by_text("Download this design").click()
        path = tmp_path / name
        dl.value.save_as(path)
        return path, yaml.safe_load(path.read_text())

    _, first = download("first.yaml")
    # click a point of the front (a real mouse: move onto it, then press): that design is
    # picked, evaluated and downloadable
    front = page.locator(".js-plotly-plot").first
    # the joint front's trace (behind it: infeasible and dominated trials, drawn faintly)
    k = front.evaluate("(gd) => gd._fullData.findIndex(t => t.name.endsWith('joint front'))")
    assert k >= 2, "the front is drawn in front of the infeasible and dominated trials"
    points = front.locator(".scatterlayer .trace").nth(k).locator(".point")
    assert points.count() >= 2
    trials = front.evaluate(f"(gd) => Array.from(gd._fullData[{k}].customdata).map(Number)")
    i = next(j for j, t in enumerate(trials) if t != first["provenance"]["trial"])
    front.scroll_into_view_if_needed()
    page.wait_for_timeout(300)
    box = points.nth(i).bounding_box()
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(x - 15, y - 15)
    page.mouse.move(x, y, steps=5)
    page.wait_for_timeout(300)
    page.mouse.down()
    page.mouse.up()
    chosen = trials[i]
    page.wait_for_function(
        "(v) => document.querySelector('input[aria-label^=\"Design (trial\"]').value"
        ".startsWith(v + ' ')",
        arg=str(chosen),
        timeout=60_000,
    )
    _wait_idle(page)
    path, data = download("picked.yaml")
    assert data["provenance"]["study"] == "browser" and data["provenance"]["trial"] == chosen
    assert first["provenance"]["trial"] != chosen
    cmd = [sys.executable, "-m", "designspace.cli", "evaluate", str(path), "--strict"]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    assert not errors, errors


def test_ride_page_changes_with_the_road(server, browser):
    base, _ = server
    errors = []
    page = _page(browser, errors)
    page.goto(base + "/Ride_comfort")
    page.wait_for_selector("text=Ride comfort", timeout=120_000)
    _wait_idle(page, plots=2)
    page.screenshot(path=str(SHOTS / "ride_comfort.png"), full_page=True)
    text_before = page.locator("[data-testid='stMain']").inner_text()
    page.locator("[data-testid='stSidebar'] [data-testid='stSelectbox']").first.click()
    page.locator("[role='option']").filter(has_text="E").first.click()
    _wait_idle(page, plots=2)
    assert page.locator("[data-testid='stMain']").inner_text() != text_before
    assert not errors, errors


def test_identification_upload_and_fitted_model_download(server, browser, tmp_path):
    """Upload a log pair, download the fitted model, and apply it with ``validate``."""
    from designspace.identify.simulation.virtual_rig import PAPER_DESIGN1_RIG, write_experiment

    def run(name, frequency_Hz, seed):  # a run of the same rig: 0.1 N m of Coulomb friction
        effects = {"coulomb": {"coulomb_Nm": 0.1}}
        return write_experiment(
            tmp_path / name,
            PAPER_DESIGN1_RIG,
            effects,
            duration_s=10.0,
            frequency_Hz=frequency_Hz,
            seed=seed,
        )

    log = run("uploaded_run.csv", 0.1, 3)
    errors = []
    page, inputs = _upload_page(browser, server[0], errors)
    _upload(page, inputs, 0, log)
    _upload(page, inputs, 1, log.with_suffix(".yaml"))
    page.wait_for_selector("text=Effects added", timeout=120_000)
    _wait_idle(page, plots=1)
    page.screenshot(path=str(SHOTS / "identification.png"), full_page=True)
    with page.expect_download() as dl:
        page.get_by_text("Fitted model (YAML, for validate)").click()
    model = tmp_path / "model.yaml"
    dl.value.save_as(model)
    assert yaml.safe_load(model.read_text())["effects"][0]["effect"] == "coulomb"
    cmd = [sys.executable, "-m", "designspace.cli", "validate", str(log), "--model", str(model)]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert res.returncode == 0 and "fitted model" in res.stdout, res.stderr
    # a second run of the same rig validates the fitted model with a verdict against its own
    # noise floor (fields 2 and 3: the validation's CSV and sidecar)
    second = run("second_run.csv", 0.15, 8)
    _upload(page, inputs, 2, second)
    _upload(page, inputs, 3, second.with_suffix(".yaml"))
    page.wait_for_selector("text=noise floor of", timeout=120_000)
    text = page.locator("[data-testid='stMain']").inner_text()
    assert "torque: the fitted model leaves" in text and ": within the noise" in text, text[-2000:]
    # a broken upload is named by its file name and the page keeps working
    bad = tmp_path / "broken.csv"
    bad.write_bytes(b"\x1f\x8b\x08\x00 not text")
    _upload(page, inputs, 0, bad)
    page.wait_for_selector("text=broken.csv", timeout=60_000)
    _wait_idle(page)
    assert "Traceback" not in page.locator("[data-testid='stMain']").inner_text()
    assert not errors, errors


def test_identification_bad_uploads_are_named(server, browser, tmp_path):
    """A CSV without a required column and an invalid YAML sidecar: a message naming the
    uploaded file, no traceback, and the page still identifies a good pair afterwards."""
    from designspace.identify.simulation.virtual_rig import PAPER_DESIGN1_RIG, write_experiment

    good = write_experiment(
        tmp_path / "good_run.csv",
        PAPER_DESIGN1_RIG,
        {"coulomb": {"coulomb_Nm": 0.1}},
        duration_s=6.0,
    )
    lines = good.read_text().splitlines()
    header = lines[0].split(",")
    drop = header.index("torque_ref_Nm")
    cut = tmp_path / "no_torque.csv"
    cut.write_text(
        "\n".join(",".join(c for j, c in enumerate(r.split(",")) if j != drop) for r in lines)
    )
    bad_yaml = tmp_path / "broken_sidecar.yaml"
    bad_yaml.write_text("experiment: [slow_sine\ndeclared: {\n")
    errors = []
    page, inputs = _upload_page(browser, server[0], errors)
    main = page.locator("[data-testid='stMain']")
    _upload(page, inputs, 0, cut)
    _upload(page, inputs, 1, good.with_suffix(".yaml"))
    page.wait_for_selector("[data-testid='stAlert'] >> text=no_torque.csv", timeout=60_000)
    _wait_idle(page)
    assert "torque_ref_Nm" in main.inner_text() and "Traceback" not in main.inner_text()
    _upload(page, inputs, 0, good)
    _upload(page, inputs, 1, bad_yaml)
    page.wait_for_selector("[data-testid='stAlert'] >> text=broken_sidecar.yaml", timeout=60_000)
    _wait_idle(page)
    assert "Traceback" not in main.inner_text()
    _upload(page, inputs, 1, good.with_suffix(".yaml"))  # the page keeps working
    page.wait_for_selector("text=Effects added", timeout=120_000)
    assert not errors, errors


def _new_study_form(page, name: str, trials: int, seed: int | None = None):
    """The Search page's new-study form opened and filled (name, trials, seed); the sidebar."""
    side = page.locator("[data-testid='stSidebar']")
    side.get_by_text("Start a new study").click()
    for label, value in (("Study name", name), ("Trials", trials), ("Seed", seed)):
        if value is not None:
            field = side.get_by_label(label)
            field.fill(str(value))
            field.press("Enter")
            _wait_idle(page)
    return side


def test_search_requirements_that_no_design_meets(server, browser, tmp_path):
    """Requirements no design meets: the study runs, and the page says that nothing is feasible
    for the uploaded file's requirements and what binds, instead of drawing an empty front; an
    invalid requirements file is named and nothing is started."""
    base, _ = server
    impossible = tmp_path / "impossible.yaml"
    impossible.write_text("seat_force_N: 90000\nseat_accel_m_s2: 150\n")
    invalid = tmp_path / "not_yaml.yaml"
    invalid.write_text("seat_force_N: [1000\n")
    errors = []
    page = _page(browser, errors)
    page.goto(base + "/Search")
    page.wait_for_selector("text=Pareto front of browser", timeout=120_000)
    _wait_idle(page, plots=3)
    side = _new_study_form(page, "zz-impossible", 10)
    side.locator("input[type='file']").set_input_files(str(invalid))
    _wait_idle(page)
    side.get_by_role("button", name="Start study").click()
    page.wait_for_selector("[data-testid='stAlert'] >> text=not_yaml.yaml", timeout=60_000)
    side.locator("input[type='file']").set_input_files(str(impossible))
    _wait_idle(page)
    side.get_by_role("button", name="Start study").click()
    page.wait_for_selector("text=study zz-impossible started", timeout=60_000)
    stored = ROOT / ".designspace" / "requirements" / "zz-impossible.yaml"
    try:
        main = page.locator("[data-testid='stMain']")
        for _ in range(60):  # the study runs in the background: look again until it is done
            page.wait_for_timeout(3000)
            page.reload()
            page.wait_for_selector("text=Design-space search", timeout=60_000)
            _wait_idle(page)
            if "none of 10 trials" in main.inner_text():
                break
        text = main.inner_text()
        assert "No feasible design yet for the requirements of impossible.yaml" in text
        assert "none of 10 trials meets every required check; binding:" in text
        assert "Traceback" not in text
    finally:
        stored.unlink(missing_ok=True)
    assert not errors, errors


def test_search_follows_a_study_it_starts_to_its_end(server, browser, tmp_path):
    """A study started on the Search page is opened at once and followed without a reload: its
    count of the target rises while trials run (the panel's timer) until the page says it has
    finished. Screenshots: the running study, both mechanisms' fronts, all objectives at once.
    (Runs last: it leaves the newest study in the server's storage.) The study is long enough
    for several of the panel's 2 s refreshes on a fast machine: 30 trials finished between two
    of them, and only counts of 0 and 20 were seen."""
    import re

    trials = 120

    base, _ = server
    relaxed = tmp_path / "relaxed.yaml"  # Scott-Russell designs are feasible at 30:1
    relaxed.write_text("source: relaxed inertia ratio (30:1)\ninertia_ratio_max: 30\n")
    errors = []
    page = _page(browser, errors)
    page.goto(base + "/Search")
    page.wait_for_selector("text=Pareto front of", timeout=120_000)
    _wait_idle(page, plots=1)  # the newest study may have no feasible design (one chart)
    side = _new_study_form(page, "zz-followed", trials, seed=3)
    side.locator("input[type='file']").set_input_files(str(relaxed))
    _wait_idle(page)
    side.get_by_role("button", name="Start study").click()
    main = page.locator("[data-testid='stMain']")
    stored = ROOT / ".designspace" / "requirements" / "zz-followed.yaml"
    try:
        seen, shot = [], False
        for _ in range(2400):
            text = main.inner_text()
            m = re.search(rf"trials done\s+(\d+) of {trials}", text)
            if m and "Pareto front of zz-followed" in text:
                seen.append(int(m.group(1)))
                if not shot and 0 < seen[-1] < trials and "Running:" in text:
                    page.screenshot(path=str(SHOTS / "search_running.png"), full_page=True)
                    shot = True
            if f"Finished: {trials} of {trials} trials done" in text:
                break
            page.wait_for_timeout(250)
        else:
            raise AssertionError(f"not followed to its end; counts seen: {sorted(set(seen))}")
        assert seen == sorted(seen) and len(set(seen)) >= 3, sorted(set(seen))
        assert shot, "no running state was shown"
        _wait_idle(page, plots=3)
        front = page.locator(".js-plotly-plot").first
        names = front.evaluate("(gd) => gd._fullData.map(t => t.name)")
        assert any(n.startswith("scott_russell") for n in names), names
        assert any(n.startswith("kempe") for n in names), names
        titles = front.evaluate(
            "(gd) => [gd._fullLayout.xaxis.title.text, gd._fullLayout.yaxis.title.text]"
        )
        assert all(t.endswith("is better") for t in titles), titles
        page.screenshot(path=str(SHOTS / "search_fronts.png"), full_page=True)
        page.locator("[data-testid='stButtonGroup'] button").filter(
            has_text="All objectives at once"
        ).first.click()
        page.wait_for_function(
            "() => Array.from(document.querySelectorAll('.js-plotly-plot'))"
            ".some(gd => gd._fullLayout && gd._fullLayout.scene)",
            timeout=60_000,
        )
        page.wait_for_timeout(1500)
        page.locator(".js-plotly-plot").nth(1).screenshot(path=str(SHOTS / "search_3d.png"))
    finally:
        stored.unlink(missing_ok=True)
        (ROOT / ".designspace" / "logs" / "zz-followed.log").unlink(missing_ok=True)
    assert not errors, errors


def test_explorer_charts_follow_the_lever_in_the_browser(server, browser):
    """The lever slider's step is drawn by the browser itself, from the frames the server sent
    with the charts: with every message to the server held back, both charts still move to
    the new lever length, and what they show is what the server draws at that length."""
    import re

    base, _ = server
    errors = []
    page = _page(browser, errors)
    held = {"on": False, "count": 0}

    def route(ws):
        srv = ws.connect_to_server()

        def to_server(message):
            if held["on"]:
                held["count"] += 1  # the slider's new value, never delivered
            else:
                srv.send(message)

        ws.on_message(to_server)

    page.route_web_socket(re.compile(r".*/_stcore/stream"), route)
    page.goto(base + "/Design_explorer")
    page.wait_for_selector("text=checks,", timeout=120_000)
    _wait_idle(page, plots=2)
    charts = "[...document.querySelectorAll('div.ds-live-chart')]"
    ys = f"() => {charts}.map((d) => d.data.map((t) => Array.from(t.y || [])))"
    before = page.evaluate(ys)
    slider = page.locator("[data-testid='stSidebar'] [data-testid='stSlider'] input[type='range']")
    lever_mm = float(slider.first.get_attribute("value"))
    held["on"] = True
    slider.first.focus()
    page.keyboard.press("ArrowRight")
    page.wait_for_function(
        f"(old) => {charts}.every((d, i) => JSON.stringify(d.data.map((t) => "
        "Array.from(t.y || []))) !== JSON.stringify(old[i]))",
        arg=before,
        timeout=10_000,
    )
    moved = page.evaluate(ys)
    assert held["count"] >= 1  # the server was asked, and never heard it
    # every chart still shows what the server drew last (the old lever length)
    drawn = page.evaluate(f"() => {charts}.map((d) => parseFloat(d.dataset.current))")
    assert drawn == [pytest.approx(lever_mm)] * 2
    # what the server draws at the new length (the page's defaults: the first bundled design,
    # compared with the second, under the paper's Table 1), by the functions it calls
    from designspace.catalogs import load_catalogs
    from designspace.design.evaluate import evaluate
    from designspace.design.schema import load_design
    from designspace.reporting.figures import envelopes_spec
    from designspace.reporting.side_view import side_view_spec

    cats = load_catalogs()
    first, second = sorted((ROOT / "designs").glob("*.yaml"))[:2]
    d = load_design(first)
    geometry = d.geometry.model_copy(update={"lever_length_m": (lever_mm + 1.0) / 1e3})
    d = d.model_copy(update={"geometry": geometry, "name": d.name + "_edited"})
    ev, other = evaluate(d, None, cats), evaluate(load_design(second), None, cats)
    specs = [
        envelopes_spec(ev.envelope, ev.requirements, d.name, {other.design.name: other.envelope}),
        side_view_spec(d, ev.requirements),
    ]
    server_drawn = [[list(map(float, t["y"])) for t in s["data"]] for s in specs]
    for got, want in zip(moved, server_drawn):
        assert len(got) == len(want)
        for a, b in zip(got, want):  # the frames' six digits of each curve's largest value
            assert a == pytest.approx(b, rel=0, abs=1e-5 * max(map(abs, b), default=1.0))
    assert not errors, errors
