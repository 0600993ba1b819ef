"""Dashboard: the first page renders the bundled designs, and `make run`'s command serves it."""

import json
import re
import urllib.request
from pathlib import Path

import pandas as pd
import pytest
from conftest import make_study, serve_dashboard
from streamlit.testing.v1 import AppTest

ROOT = Path(__file__).resolve().parent.parent


def _markdown_tables(at) -> list[pd.DataFrame]:
    """The Markdown tables a page wrote, read back (cells as text, "\\|" unescaped)."""
    out = []
    for md in at.markdown:
        lines = [ln for ln in md.value.splitlines() if ln.startswith("|")]
        if len(lines) < 2 or not set(lines[1]) <= set("|-"):
            continue
        rows = [
            [c.strip().replace("\\|", "|") for c in re.split(r"(?<!\\)\|", ln)[1:-1]]
            for ln in lines
        ]
        out.append(pd.DataFrame(rows[2:], columns=rows[0]))
    return out


def test_home_page_lists_designs_and_checks():
    at = AppTest.from_file(str(ROOT / "app" / "Home.py"), default_timeout=60).run()
    assert not at.exception, at.exception
    table, checks = _markdown_tables(at)
    assert set(table["design file"]) == {p.name for p in (ROOT / "designs").glob("*.yaml")}
    assert "spindle load factor C_dyn / F_act,req" in set(checks["check"])
    # failed required checks first; stresses in MPa, lengths in mm, ratios without "1"
    assert set(checks["passes"]) <= {"yes", "**no**"}
    failed = list((checks["passes"] == "**no**") & (checks["severity"] == "required"))
    assert failed == sorted(failed, reverse=True)
    assert not {"Pa", "m", "1"} & set(checks["unit"]) and "MPa" in set(checks["unit"])
    # the failed counts agree with the checks table
    first = table.set_index("design file").loc[at.selectbox[0].value]
    assert int(first["failed"]) == sum(failed)
    other = [o for o in at.selectbox[0].options if o != at.selectbox[0].value][0]
    at.selectbox[0].set_value(other).run()  # another design: its own checks
    assert not at.exception, at.exception
    assert at.subheader[1].value.endswith(other)
    assert not _markdown_tables(at)[1]["value"].equals(checks["value"])


@pytest.mark.slow
def test_streamlit_serves_the_page():
    with serve_dashboard(timeout_s=60) as base:
        with urllib.request.urlopen(f"{base}/", timeout=5) as page:
            body = page.read().decode()
    assert "<html" in body.lower()


def test_design_explorer_page():
    at = AppTest.from_file(
        str(ROOT / "app" / "pages" / "1_Design_explorer.py"), default_timeout=60
    ).run()
    assert not at.exception, at.exception
    # by default the other bundled design is drawn alongside, checks side by side
    both = at.dataframe[0].value
    # an unchanged design keeps its name
    assert {"design1_scott_russell", "design2_kempe"} <= set(both.columns)
    compare = next(s for s in at.sidebar.selectbox if s.label == "Compare with")
    compare.set_value("nothing").run()
    assert not at.exception, at.exception
    table = at.dataframe[0].value
    assert "spring stress at largest deflection (Eq. 11 with q)" in set(table["check"])
    assert not table["passed"].iloc[0]  # the failed check comes first, and the banner names it
    assert table["check"].iloc[0] in at.warning[0].value
    lever = at.sidebar.slider[0]
    assert lever.min > 160.0  # only lever lengths above the highest seat joint (160 mm) are offered

    def footprint():
        t = at.dataframe[0].value
        return float(t.loc[t["check"] == "installation length (both mechanisms)", "value"].iloc[0])

    before = footprint()
    lever.set_value(300.0).run()  # a longer lever changes the evaluation, and the name says so
    assert not at.exception, at.exception
    assert footprint() > before
    compare.set_value("design2_kempe.yaml").run()
    assert {"design1_scott_russell_edited", "design2_kempe"} <= set(at.dataframe[0].value.columns)


def test_explorer_comparison_gives_each_design_its_own_limits():
    """Side by side, each design's value and verdict sit beside its own limit (a speed or torque
    limit is the design's own motor's), matched by check name."""
    from designspace.catalogs import load_catalogs
    from designspace.design.evaluate import evaluate
    from designspace.design.schema import load_design
    from designspace.reporting.format import display, fmt

    at = AppTest.from_file(
        str(ROOT / "app" / "pages" / "1_Design_explorer.py"), default_timeout=60
    ).run()
    both = at.dataframe[0].value.set_index("check")
    cats = load_catalogs()
    limits = {}
    for name in ("design1_scott_russell", "design2_kempe"):
        ev = evaluate(load_design(ROOT / "designs" / f"{name}.yaml"), None, cats)
        for c in ev.checks:
            limit, _ = display(c.as_dict()["limit"], c.unit)
            shown = " to ".join(map(fmt, limit)) if isinstance(limit, list) else fmt(limit)
            assert both.loc[c.name, f"{name} limit"] == shown, (name, c.name)
            assert both.loc[c.name, f"{name} passed"] == bool(c.passed), (name, c.name)
            limits.setdefault(c.name, set()).add(shown)
    assert any(len(v) == 2 for v in limits.values())  # the designs' own limits do differ


def test_ride_page():
    at = AppTest.from_file(str(ROOT / "app" / "pages" / "2_Ride_comfort.py"), default_timeout=120)
    at.run()
    assert not at.exception, at.exception
    summary = json.loads(at.json[0].value)
    assert summary["road_class"] == "C"
    # glossary tooltips: what q, FAS, FASr and PAS mean, where the reader meets them
    q_slider = next(w for w in at.slider if w.label == "Points in the q sweep")
    assert "LQR weight" in q_slider.help and "reduced-state" in q_slider.help
    at.sidebar.selectbox[0].set_value("D").run()  # a rougher road: larger RMS responses
    assert not at.exception, at.exception
    rougher = json.loads(at.json[0].value)
    assert rougher["road_class"] == "D"
    assert rougher["best_passive"]["rms_stroke_m"] > summary["best_passive"]["rms_stroke_m"]


def test_ride_page_shows_a_designs_own_ride_against_the_ideal_actuator():
    from designspace.design.evaluate import resolve
    from designspace.design.schema import load_design
    from designspace.ride.own_ride import comfort_setting, design_comfort

    at = AppTest.from_file(str(ROOT / "app" / "pages" / "2_Ride_comfort.py"), default_timeout=120)
    at.run()
    assert not at.exception, at.exception
    own = next(d.value for d in at.dataframe if "ideal actuator" in d.value.columns)
    design_box = next(s for s in at.selectbox if s.label == "Design")
    name = design_box.value
    assert name in own.columns
    # the page's figure is the model's (the same road, controller and q)
    design = load_design(ROOT / "designs" / name)
    expected = design_comfort(resolve(design), comfort_setting()).figures["wk_rms_m_s2"]
    wk = own.set_index("figure").loc["Wk-weighted RMS seat acceleration (road)"]
    assert float(wk[name]) == pytest.approx(expected, rel=1e-3)
    assert float(wk["ideal actuator"]) < float(wk[name]) * 1.05
    # Design 1 under the reduced-state controller at the paper's q: its drivetrain mode makes the
    # sampled loop unstable, and the page says so
    at.radio(key="own_ctrl").set_value("FASr").run()
    assert not at.exception, at.exception
    if name.startswith("design1"):
        assert any("unstable" in e.value for e in at.error)
    # a design picked on the Search page is offered and chosen
    picked = load_design(ROOT / "designs" / "design2_kempe.yaml").model_dump(mode="json")
    at.session_state["compare_design"] = {"label": "study s trial 7", "design": picked}
    at.run()
    assert not at.exception, at.exception
    assert next(s for s in at.selectbox if s.label == "Design").value == "study s trial 7"
    own = next(d.value for d in at.dataframe if "ideal actuator" in d.value.columns)
    assert "study s trial 7" in own.columns


def test_ride_requirements_go_to_the_explorer():
    """The ride page derives requirements from its bump (the CLI's function); one click puts them
    in the session, and the explorer then checks against them, and can return to Table 1."""
    from designspace.catalogs import load_catalogs
    from designspace.design.evaluate import evaluate
    from designspace.design.schema import load_design, requirements_from_dict
    from designspace.reporting.figures import failed_checks
    from designspace.search import jobs

    at = AppTest.from_file(str(ROOT / "app" / "pages" / "2_Ride_comfort.py"), default_timeout=120)
    at.run()
    table = next(d.value for d in at.dataframe if "paper's Table 1" in d.value.columns)
    assert (
        len(table) == 5
        and table["derived (peak x 1.25)"].str.endswith(("mm", "m/s", "m/s^2", "N")).all()
    )
    at.button[0].click().run()
    assert not at.exception, at.exception
    req = at.session_state["requirements"]
    assert req["source"].startswith("ride page: FASr")
    seat = next(r for r in at.radio if r.label == "For the seat")
    seat.set_value("FAS").run()
    assert not at.exception, at.exception
    at.button[0].click().run()
    assert at.session_state["requirements"]["source"].startswith("ride page: FAS ")
    # the stochastic road instead of the bump: other responses, other requirements
    bump_table = next(d.value for d in at.dataframe if "paper's Table 1" in d.value.columns)
    road = next(r for r in at.radio if r.label == "Road input")
    road.set_value("road").run()
    assert not at.exception, at.exception
    road_table = next(d.value for d in at.dataframe if "paper's Table 1" in d.value.columns)
    assert not road_table.equals(bump_table)
    at.button[0].click().run()
    assert "ISO 8608 class C road" in at.session_state["requirements"]["source"]
    req = at.session_state["requirements"]

    ex = AppTest.from_file(str(ROOT / "app" / "pages" / "1_Design_explorer.py"), default_timeout=60)
    ex.session_state["requirements"] = req
    ex.run()
    assert not ex.exception, ex.exception
    assert req["source"] in ex.info[0].value
    design = load_design(ROOT / "designs" / "design1_scott_russell.yaml")
    ride = requirements_from_dict(req)  # with the ride's duty cycle, as the search sizes a drive
    expected = failed_checks(evaluate(design, ride, load_catalogs(), duty=jobs.duty_for(ride)))
    banner = (ex.warning or ex.success)[0].value
    assert f"{len(expected)} required check(s) failed" in banner
    assert all(name in banner for name in expected)
    ex.button[0].click().run()  # back to the paper's Table 1
    assert "requirements" not in ex.session_state and not ex.info


def test_identification_page_with_a_virtual_rig_log():
    at = AppTest.from_file(
        str(ROOT / "app" / "pages" / "3_Identification.py"), default_timeout=120
    ).run()
    assert not at.exception, at.exception
    at.selectbox[0].set_value("coulomb").run()
    assert not at.exception, at.exception
    assert "coulomb" in set(at.dataframe[0].value["effect"])
    labels = [b.label for b in at.get("download_button")]
    assert {
        "Identification report (JSON)",
        "Parameters (CSV)",
        "Calibrated design (YAML)",
        "Fitted model (YAML, for validate)",
    } <= set(labels)
    # the error fell: the metric's delta is negative and shown as good (inverse colours)
    torque = next(m for m in at.metric if m.label.startswith("torque"))
    assert torque.value.endswith("N m") and "declared model" in torque.label
    assert torque.delta.startswith("-")


def test_identification_page_with_the_emps_real_log():
    if not (ROOT / "examples" / "emps" / "emps_estimation.csv").exists():
        pytest.skip("the EMPS log is not beside the checkout (../shared/data/emps/)")
    at = AppTest.from_file(
        str(ROOT / "app" / "pages" / "3_Identification.py"), default_timeout=120
    ).run()
    at.radio[0].set_value("EMPS real log (a ball-screw axis)").run()
    assert not at.exception, at.exception
    effects = set(at.dataframe[0].value["effect"])
    assert {"coulomb", "viscous", "inertia", "viscous_asymmetry"} <= effects
    force = next(m for m in at.metric if m.label.startswith("force"))
    assert force.value.endswith(" N") and force.delta.startswith("-")
    # an axis's calibration is in its own units: no seat design is offered, and the page says why
    assert "Calibrated design (YAML)" not in [b.label for b in at.get("download_button")]
    assert any("applies to a design of that mechanism only" in i.value for i in at.info)


def test_an_upload_is_named_in_errors_and_leaves_no_temp_folder(tmp_path):
    import glob
    import tempfile

    from designspace.errors import LogError
    from designspace.identify.data.logs import read_log_bytes
    from designspace.identify.simulation.virtual_rig import write_experiment

    pattern = str(Path(tempfile.gettempdir()) / "designspace-upload-*")
    before = set(glob.glob(pattern))
    log = write_experiment(tmp_path / "mine.csv", None, None, duration_s=1.0)
    good = read_log_bytes(
        "run 7.csv", log.read_bytes(), "run 7.yaml", log.with_suffix(".yaml").read_bytes()
    )
    assert good.n > 100
    with pytest.raises(LogError) as err:  # a compressed or binary file named .csv
        read_log_bytes(
            "run 7.csv",
            b"\x1f\x8b\x08\x00\xff\xfe binary",
            "run 7.yaml",
            log.with_suffix(".yaml").read_bytes(),
        )
    assert str(err.value).startswith("run 7.csv:") and "designspace-upload-" not in str(err.value)
    assert set(glob.glob(pattern)) == before


def test_a_sidecar_with_another_name_is_said():
    from designspace.identify.data.logs import sidecar_mismatch

    assert sidecar_mismatch("run 7.csv", "run 7.yaml") is None
    warning = sidecar_mismatch("run 7.csv", "run 8.yaml")
    assert "run 8.yaml" in warning and "run 7.csv" in warning
    page = (ROOT / "app" / "pages" / "3_Identification.py").read_text()
    assert page.count("sidecar_mismatch(") >= 2  # both uploads of the page say so


@pytest.fixture(scope="module")
def small_study(tmp_path_factory):
    return make_study(tmp_path_factory.mktemp("appstudy"), "app")


def _checks(at):
    """The picked design's checks table of the Search page."""
    return next(d.value for d in at.dataframe if "check" in d.value.columns)


def test_search_page_shows_the_front_and_a_picked_design(small_study, monkeypatch):
    monkeypatch.setenv("DESIGNSPACE_STORAGE", small_study)
    at = AppTest.from_file(str(ROOT / "app" / "pages" / "4_Search.py"), default_timeout=120).run()
    assert not at.exception, at.exception
    design_box = next(s for s in at.selectbox if s.label.startswith("Design"))
    first = _checks(at).copy()
    assert len(design_box.options) >= 2
    design_box.select_index(len(design_box.options) - 1).run()  # another design: another evaluation
    assert not at.exception, at.exception
    assert not _checks(at)["value"].equals(first["value"])
    assert any("Download this design" in b.label for b in at.get("download_button"))


def test_search_margin_filter_at_every_value_never_crashes(small_study, monkeypatch):
    """The filter keeps the designs whose smallest margin reaches it (a margin within rounding of
    zero counts as zero), and an empty selection says so instead of raising."""
    from designspace.catalogs import load_catalogs
    from designspace.reporting.search_report import front_rows
    from designspace.search import jobs

    monkeypatch.setenv("DESIGNSPACE_STORAGE", small_study)
    study = jobs.load_study(jobs.open_storage(small_study), "app")
    cats = load_catalogs()
    # the page offers every design on a front: each mechanism's own front holds the joint
    # front's designs of that mechanism
    rows = [
        r
        for m in study.user_attrs["settings"]["mechanisms"]
        for r in front_rows(study, cats, mechanism=m)
    ]
    at = AppTest.from_file(str(ROOT / "app" / "pages" / "4_Search.py"), default_timeout=120).run()
    slider = next(s for s in at.slider if s.label.startswith("Smallest margin"))
    for value in (0.0, 0.01, 0.05, 0.2, 0.5):
        slider.set_value(value).run()
        assert not at.exception, (value, at.exception)
        expected = sum(round(min(r["margins"].values()), 9) >= value for r in rows)
        if expected == 0:
            assert any("No front design keeps" in i.value for i in at.info)
        else:
            design_box = next(s for s in at.selectbox if s.label.startswith("Design"))
            assert len(design_box.options) == expected
        slider = next(s for s in at.slider if s.label.startswith("Smallest margin"))


def test_search_page_shows_the_whole_study(small_study, monkeypatch):
    """Counts of the target, the state, a table of every trial, the history and the importances
    (on demand), all from the study."""
    from designspace.search import jobs

    monkeypatch.setenv("DESIGNSPACE_STORAGE", small_study)
    study = jobs.load_study(jobs.open_storage(small_study), "app")
    at = AppTest.from_file(str(ROOT / "app" / "pages" / "4_Search.py"), default_timeout=120).run()
    assert not at.exception, at.exception
    metrics = {m.label: m.value for m in at.metric}
    assert metrics["trials done"] == "40 of 40" and metrics["running"] == "0"
    assert any(s.value.startswith("Finished: 40 of 40 trials done") for s in at.success)
    assert any(c.value.startswith("Hypervolume: the volume") for c in at.caption)
    charts = len(at.get("plotly_chart"))
    view = next(w for w in at.get("button_group") if w.label == "The whole study")
    view.set_value("Every trial").run()  # one view at a time
    assert not at.exception, at.exception
    table = next(d.value for d in at.dataframe if "state" in d.value.columns)
    assert sorted(table["trial"]) == sorted(t.number for t in study.trials)
    assert set(table["state"]) == {"complete"}
    searched = table["found by"] == "search"  # the polish adds its trials without a duration
    assert searched.sum() == 40 and table.loc[searched, "duration [s]"].notna().all()
    infeasible = table[~table["feasible"]]
    assert len(infeasible) and (infeasible["binding check"] != "").all()
    assert len(at.get("plotly_chart")) == charts - 1  # the history chart gave way to the table
    view = next(w for w in at.get("button_group") if w.label == "The whole study")
    view.set_value("Parameter importances").run()
    assert not at.exception, at.exception
    assert len(at.get("plotly_chart")) == charts


def test_search_page_follows_a_study_it_starts(tmp_path, monkeypatch):
    """A study started from the page is opened as soon as it exists and followed to its end
    (counts of the target, then finished), in an empty storage."""
    import time

    url = f"sqlite:///{tmp_path / 'new.db'}"
    monkeypatch.setenv("DESIGNSPACE_STORAGE", url)
    at = AppTest.from_file(str(ROOT / "app" / "pages" / "4_Search.py"), default_timeout=120).run()
    assert any("No study in this storage yet" in i.value for i in at.info)
    at.sidebar.text_input(key="new_study_name").set_value("followed").run()
    next(n for n in at.sidebar.number_input if n.label == "Trials").set_value(10).run()
    method = next(s for s in at.sidebar.selectbox if s.label == "Search method")
    assert method.value == "nlp"  # the default
    method.set_value("tpe").run()
    next(b for b in at.sidebar.button if b.label == "Start study").click().run()
    assert not at.exception, at.exception
    seen = set()
    for _ in range(120):
        time.sleep(1.0)
        at.run()
        assert not at.exception, at.exception
        assert not any("No study in this storage yet" in i.value for i in at.info)
        metrics = {m.label: m.value for m in at.metric}
        if metrics:
            seen.add(metrics["trials done"])
        if any(s.value.startswith("Finished: 10 of 10") for s in at.success):
            break
    else:
        raise AssertionError(f"the study was not followed to its end: {sorted(seen)}")
    assert next(s for s in at.sidebar.selectbox if s.label == "Open study").value == "followed"
    assert all(v.endswith(" of 10") for v in seen)
    import optuna  # the study ran the method chosen on the page

    settings = optuna.load_study(study_name="followed", storage=url).user_attrs["settings"]
    assert settings["method"] == "tpe"


def test_explorer_compares_with_a_search_result(small_study, monkeypatch):
    """The Search page sends its picked design to the explorer, which draws it against the
    edited design with the checks side by side."""
    monkeypatch.setenv("DESIGNSPACE_STORAGE", small_study)
    at = AppTest.from_file(str(ROOT / "app" / "pages" / "4_Search.py"), default_timeout=120).run()
    send = next(b for b in at.button if b.label == "Compare it in the design explorer")
    send.click().run()
    assert not at.exception, at.exception
    picked = at.session_state["compare_design"]
    ex = AppTest.from_file(str(ROOT / "app" / "pages" / "1_Design_explorer.py"), default_timeout=60)
    ex.session_state["compare_design"] = picked
    ex.run()
    assert not ex.exception, ex.exception
    compare = next(s for s in ex.sidebar.selectbox if s.label == "Compare with")
    assert compare.value == f"search result: {picked['label']}"
    both = ex.dataframe[0].value
    name = picked["design"]["name"]
    assert name in set(both.columns)
    mine = next(c for c in both.columns if c.startswith("design1") and " " not in c)
    held = both[both[name] != ""]  # every check the search result has is shown with its value
    assert len(held) >= 20 and held[f"{name} limit"].ne("").all()
    assert both[(both[mine] != "") & (both[name] != "")].shape[0] >= 20


def test_the_dashboard_sends_no_usage_statistics(monkeypatch):
    """Streamlit's usage statistics are off: in the repository's config (``streamlit run`` from
    it) and on ``make run``'s command line (app/serve.py), whatever the folder it starts from."""
    import subprocess
    import sys

    code = (
        "from streamlit import config; config.get_config_options(force_reparse=True); "
        "print(config.get_option('browser.gatherUsageStats'))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120
    )
    assert out.stdout.strip() == "False", out.stderr
    sys.path.insert(0, str(ROOT / "app"))
    import serve
    from streamlit.web import cli

    seen = {}
    monkeypatch.setattr(serve, "HOME", ROOT / "app" / "Home.py")
    monkeypatch.setattr("designspace.reporting.precompute.warm", lambda say: None)
    monkeypatch.setattr(cli, "main", lambda: seen.setdefault("argv", list(sys.argv)))
    monkeypatch.setattr(sys, "argv", list(sys.argv))
    serve.main(["--server.port", "1"])
    argv = seen["argv"]
    assert argv[argv.index("--browser.gatherUsageStats") + 1] == "false"
