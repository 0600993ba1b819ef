"""The in-place chart's plotly.js: served from the app's static folder only where static serving
is on, copied whole from the installed plotly package (the browser test checks the in-place
redraw itself)."""

from __future__ import annotations

from pathlib import Path

import plotly
import pytest
from streamlit import config

from designspace.reporting import live_chart

SOURCE = Path(plotly.__file__).parent / "package_data" / live_chart.PLOTLY_JS


@pytest.fixture
def static_serving():
    before = config.get_option("server.enableStaticServing")
    yield lambda on: config.set_option("server.enableStaticServing", on)
    config.set_option("server.enableStaticServing", before)


def test_no_static_serving_means_the_ordinary_chart(tmp_path, monkeypatch, static_serving):
    monkeypatch.setattr(live_chart, "STATIC_DIR", tmp_path / "static")
    static_serving(False)
    assert live_chart.plotly_js_served() is False
    assert not (tmp_path / "static").exists()


def test_plotly_js_copied_whole_and_replaced_when_it_differs(tmp_path, monkeypatch, static_serving):
    static = tmp_path / "static"
    monkeypatch.setattr(live_chart, "STATIC_DIR", static)
    static_serving(True)
    assert live_chart.plotly_js_served() is True
    target = static / live_chart.PLOTLY_JS
    assert target.read_bytes() == SOURCE.read_bytes()
    target.write_text("another plotly version")  # a stale copy is replaced
    assert live_chart.plotly_js_served() is True
    assert target.stat().st_size == SOURCE.stat().st_size
    assert [p.name for p in static.iterdir()] == [live_chart.PLOTLY_JS]  # no temporary left
