"""Docstring meta-test (in the manner of python-control's): every public entry point documents each
of its parameters in a numpydoc ``Parameters`` section and has a ``Returns`` section with units."""

import inspect
import re

import pytest

from designspace.design.evaluate import envelope, evaluate, resolve
from designspace.identify.logs import read_log
from designspace.identify.selection import identify_logs
from designspace.ride.tradeoff import comfort_tradeoff

ENTRY_POINTS = [evaluate, envelope, resolve, comfort_tradeoff, identify_logs, read_log]


def _section(doc: str, title: str) -> str:
    m = re.search(
        rf"^\s*{title}\n\s*-+\n(.*?)(?:\n\s*\n\s*[A-Z][a-z]+\n\s*-+\n|\Z)", doc, re.S | re.M
    )
    return m.group(1) if m else ""


@pytest.mark.parametrize("fn", ENTRY_POINTS, ids=lambda f: f.__name__)
def test_every_parameter_is_documented(fn):
    doc = inspect.getdoc(fn)
    params = _section(doc, "Parameters")
    assert params, f"{fn.__name__}: no Parameters section"
    documented = set(re.findall(r"^(\w+) :", params, re.M))
    names = set(inspect.signature(fn).parameters)
    assert names == documented, (
        f"{fn.__name__}: undocumented {names - documented}, stale {documented - names}"
    )


@pytest.mark.parametrize("fn", ENTRY_POINTS, ids=lambda f: f.__name__)
def test_returns_are_documented_with_units(fn):
    returns = _section(inspect.getdoc(fn), "Returns")
    assert returns, f"{fn.__name__}: no Returns section"
    assert re.search(r"\[[^\]]+\]", returns), f"{fn.__name__}: Returns names no unit"


def test_the_meta_test_catches_an_undocumented_parameter():
    def f(a, b_m):
        """Something.

        Parameters
        ----------
        a : float
            A length [m].

        Returns
        -------
        float
            Its double [m].
        """

    params = _section(inspect.getdoc(f), "Parameters")
    assert (
        set(re.findall(r"^(\w+) :", params, re.M)) == {"a"} != set(inspect.signature(f).parameters)
    )
