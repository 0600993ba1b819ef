"""Docstring meta-test (in the manner of python-control's): every public function documents each
of its parameters in a numpydoc ``Parameters`` section and has a ``Returns`` section with units.

Public: every function a capability package's face exports (its ``__all__``), the calibration
contract's functions, and the design and ride entry points."""

import inspect
import re

import pytest

import designspace.calibration
import designspace.identify
from designspace.design.evaluate import envelope, evaluate, resolve
from designspace.ride.tradeoff import comfort_tradeoff


def _public_functions():
    out = [evaluate, envelope, resolve, comfort_tradeoff]
    for face in (designspace.identify, designspace.calibration):
        names = getattr(face, "__all__", None) or [
            n for n, v in vars(face).items() if inspect.isfunction(v) and not n.startswith("_")
        ]
        for n in names:
            f = getattr(face, n)
            if inspect.isfunction(f) and f not in out:
                out.append(f)
    return out


ENTRY_POINTS = _public_functions()


def _section(doc: str, title: str) -> str:
    m = re.search(
        rf"^\s*{title}\n\s*-+\n(.*?)(?:\n\s*\n\s*[A-Z][a-z]+\n\s*-+\n|\Z)", doc, re.S | re.M
    )
    return m.group(1) if m else ""


@pytest.mark.parametrize("fn", ENTRY_POINTS, ids=lambda f: f.__name__)
def test_every_parameter_is_documented(fn):
    doc = inspect.getdoc(fn)
    params = _section(doc, "Parameters")
    assert params or not inspect.signature(fn).parameters, f"{fn.__name__}: no Parameters section"
    # "a, b : float" documents a and b together
    documented = set(re.findall(r"\w+", " ".join(re.findall(r"^(\w+(?:, \w+)*) :", params, re.M))))
    names = set(inspect.signature(fn).parameters)
    if not names:
        return  # nothing to document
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
