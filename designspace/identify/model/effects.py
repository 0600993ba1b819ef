"""The effect library: every effect of the rig-log contract as a model term with a signature.

An effect contributes columns that are linear in its parameters (``columns(context, nl)``), with at
most one nonlinear parameter ``nl`` found by search on a grid (Stribeck speed, Dahl sigma0, cogging
order, delay, backlash force scale, lever length), and at most one shape beside it on a grid of its
own (a Stribeck curve's exponent): ``nl`` is then the pair ``(value, shape)``.
``params(coef, nl, context)`` turns the fitted
coefficients into the parameters under the contract's names. Effects are registered in
:data:`EFFECTS` by the library's modules (:mod:`.friction`, :mod:`.drivetrain`, :mod:`.position`) or
by anyone's code through :func:`register_effect`; the methods (:mod:`..methods`) know nothing of any
single effect.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy import fft

from .nominal import Context


@dataclass(frozen=True)
class StandardCase:
    """An effect's standard test on the virtual rig: what is injected (``effects``, names and
    parameters as the log contract reports them), the experiment and its options, and each
    parameter the identification must recover: ``(parameter, injected value, relative
    tolerance)`` (a tolerance of 0 asks for the exact value, as for an integer order)."""

    effects: Mapping[str, Mapping[str, Any]]
    experiment: str
    options: Mapping[str, Any]
    expect: tuple[tuple[str, float, float], ...]


def log_uniform(rng, lo: float, hi: float) -> float:
    """A draw between ``lo`` and ``hi``, uniform in the logarithm."""
    return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))


@dataclass(frozen=True)
class StressDraw:
    """How the stress test draws an effect (:mod:`designspace.identify.simulation.stress`).

    Attributes
    ----------
    seat, axis, rotor : callable, optional
        ``draw(rng) -> parameters`` on the seat rig, on a linear axis (in its units: N, N
        s/m, kg, m/s) and on a rotary axis (a servo rotor of about 0.01 kg m^2 run at up to 30
        rad/s, in N m, N m s/rad, kg m^2); None: never drawn there.
    seat_experiments, axis_experiments : tuple of str
        The experiments whose cases may draw it (an axis's serve a rotary axis too).
    drawn_on : callable, optional
        ``drawn_on(mechanism) -> bool``: the mechanisms it is drawn on (default: those it
        applies to).
    other_form : callable, optional
        ``other_form(parameters, rng, plant)`` may put the drawn parameters into a form other
        than the library's (the plant is the rig with every drawn effect injected).
    in_other_form : callable, optional
        Whether parameters are in such a form (no parameter is then compared).
    answers : callable, optional
        ``answers(parameters) -> [(removed, added), ...]``: other effect sets that count as the
        right answer, as the effects removed from and added to the injected set.
    compare : callable, optional
        ``compare(parameters, rig) -> reported parameters`` to compare with what the loop
        reports (default: the injected parameters themselves).
    comparable : callable, optional
        ``comparable(reported, rig) -> reported`` with what ``compare`` adds (a change from the
        declared value, say).
    size : callable, optional
        ``size(parameters, s, rig) -> parameters`` with the effect ``s`` times as large (its trace
        in the torque grows about in proportion; :func:`scaled`): the effect-to-noise study sets
        each effect's size against the log's noise with it. None: not in that study.
    """

    seat: Callable[[Any], dict] | None = None
    axis: Callable[[Any], dict] | None = None
    seat_experiments: tuple[str, ...] = ()
    axis_experiments: tuple[str, ...] = ()
    drawn_on: Callable[[Any], bool] | None = None
    other_form: Callable[[dict, Any, Any], None] | None = None
    in_other_form: Callable[[Mapping[str, Any]], bool] | None = None
    answers: Callable[[Mapping[str, Any]], Sequence[tuple[set, set]]] | None = None
    compare: Callable[[Mapping[str, Any], Mapping[str, Any]], dict] | None = None
    comparable: Callable[[dict, Mapping[str, Any]], dict] | None = None
    rotor: Callable[[Any], dict] | None = None
    size: Callable[[Mapping[str, Any], float, Mapping[str, Any]], dict] | None = None


def scaled(*names: str, null_from: str | None = None) -> Callable:
    """A :attr:`StressDraw.size`: the named parameters moved to ``s`` times their distance from
    the value at which the effect leaves no trace (0, or the rig's declared ``null_from``)."""

    def size(params: Mapping[str, Any], s: float, rig: Mapping[str, Any]) -> dict:
        null = float(rig[null_from]) if null_from else 0.0
        return {**params, **{n: null + s * (float(params[n]) - null) for n in names}}

    return size


@dataclass(frozen=True)
class Effect:
    """One model term: its columns, its parameters and how it may be searched and accepted."""

    name: str
    channel: str  # torque | position
    signature: str  # what the residual correlates with
    columns: Callable[[Context, float | None], np.ndarray]
    to_params: Callable[[np.ndarray, float | None, Context], dict]
    # grid of the nonlinear parameter
    nonlinear: Sequence[float] | Callable[[Context], Sequence[float]] | None = None
    # grid of a shape searched jointly with it (a Stribeck curve's exponent): ``nl`` is then the
    # pair (value, shape). The shape's range is physical, so an optimum on its edge is accepted;
    # it is refined between its neighbours, as the value is with ``refine``
    shapes: Sequence[float] | None = None
    # the shape taken unless another earns its parameter on the training blocks (the Gaussian's
    # exponent of 2); None: the best shape on the grid
    shape_default: float | None = None
    refine: bool = (
        False  # refine the best grid value between its neighbours (bounded scalar search)
    )
    experiments: tuple[str, ...] | None = (
        None  # where the effect is identifiable (None: everywhere)
    )
    valid: Callable[[dict], bool] | None = None  # physical plausibility of the fitted parameters
    # an effect that corrects a declared prior (an inertia, a mass, a gain): the relative change
    # its fitted parameters make to it (stated with the evidence when the effect is taken: the
    # evidence, not a fixed tolerance, decides whether the data contradict the declaration)
    prior_change: Callable[[dict, Context], float] | None = None
    fixed: bool = (
        False  # the column enters with coefficient 1: the nonlinear parameter carries the size
    )
    edge_ok: bool = (
        False  # the nonlinear parameter is a nuisance (order, smoothing): grid edge accepted
    )
    prescreen: Callable | None = (
        None  # (problem, base X, base fixed, grid, rows) -> grid values to fit
    )
    # (problem, nonlinear value) -> whether the logs resolve the value chosen (an optimum they
    # do not resolve is refused, as one on the grid's edge is)
    resolved: Callable | None = None
    # a nuisance term with no physics behind it: it may take its share of the fit (so that no
    # physical effect is invented to explain it) but is reported as unexplained residual, never
    # as an effect, and never saved in a model
    nuisance: bool = False
    # physical bounds on the coefficients of the columns, [(low, high)] with None for no bound,
    # from the declared model (the convex selection constrains its path with them)
    bounds: Callable[[Context], Sequence[tuple[float | None, float | None]]] | None = None
    # a dead time: the nonlinear parameter [s] delays the whole predicted torque (the identification
    # compares the logged reference moved back by it; a prediction is moved forward by it)
    delays_prediction: bool = False
    # a basis in another quantity that the library does not model (a Context -> columns): when
    # the effect adds nothing beyond it, the log cannot tell them apart and the effect is not
    # reported (``base.confounded``)
    confounders: Callable[[Context], np.ndarray] | None = None
    # the effect is a function of the position alone, the same in both directions of motion (a
    # cogging torque): where its columns split by the direction of motion explain materially more,
    # with evidence, the residual is not this effect (a line periodic in time that one speed
    # aliases into the angle, a mismatch at the reversals) and it is not reported
    same_both_ways: bool = False
    # the effect scales the whole delivered torque (a torque constant): the other torque-channel
    # coefficients are in reference units and are rescaled by it when reported
    rescales_torque: bool = False
    # the nonlinear parameter is a length of the kinematics (the lever): an accepted value rebuilds
    # the nominal model of the other channel, and a prediction is made with it
    sets_kinematics: bool = False
    # the unit of every parameter ``to_params`` reports ("1" for a ratio, "" for a count)
    units: Mapping[str, str] = field(default_factory=dict)
    # the effect's term on the virtual rig: ``rig(parameters, plant)`` changes the plant's
    # quantities or adds a friction or load term (:mod:`.plant`); None: the rig cannot inject it
    rig: Callable[[Mapping[str, Any], Any], None] | None = None
    rig_params: tuple[str, ...] = ()  # the parameters its rig term reads (others are refused)
    # the standard test: injected on the rig, found by the identification (the conformance test)
    case: StandardCase | None = None
    # whether the effect can apply to a mechanism (None: to every one); a mechanism whose logs
    # cannot show it is never offered it
    applies_to: Callable[[Any], bool] | None = None
    # the design parameters an identified effect calibrates (:mod:`designspace.calibration`):
    # design parameter -> the reported parameter that gives it
    calibrates: Mapping[str, str] = field(default_factory=dict)
    # how the stress test draws it, in which forms, and what counts as finding it
    stress: StressDraw | None = None
    # a nuisance term's size in words, ``describe(parameters, unit) -> text`` (its note says so)
    describe: Callable[[Mapping[str, Any], str], str] | None = None

    def grid(self, c: Context) -> Sequence[float]:
        return tuple(self.nonlinear(c)) if callable(self.nonlinear) else tuple(self.nonlinear or ())

    @property
    def n_nonlinear(self) -> int:
        """How many nonlinear parameters the effect has: none, its value, or the value and a
        shape."""
        return 0 if self.nonlinear is None else 1 + (self.shapes is not None)

    def shape_fitted(self, nl) -> bool:
        """Whether ``nl`` carries a shape the data chose (not the default shape, held)."""
        return self.shapes is not None and nl is not None and nl[1] != self.shape_default

    def fitted_nonlinear(self, nl) -> int:
        """How many nonlinear parameters the data chose at ``nl``: a default shape held is not
        one."""
        return 0 if self.nonlinear is None else 1 + self.shape_fitted(nl)

    def applies(self, mechanism) -> bool:
        """Whether the effect can apply to ``mechanism`` (a :class:`Mechanism`)."""
        return self.applies_to is None or bool(self.applies_to(mechanism))


EFFECTS: dict[str, Effect] = {}


def on_seat_rig(mechanism) -> bool:
    """The mechanism has a motor and a seat with its encoder (not a bare linear axis): what an
    effect of the drive or of the seat's kinematics needs to apply."""
    return not mechanism.axis_log


def register_effect(effect: Effect) -> Effect:
    """Add ``effect`` to the library (the loop, the virtual rig, validation and the design's
    calibration then know it); a second effect of the same name replaces the first.

    Parameters
    ----------
    effect : Effect
        The complete plug-in: its columns, parameters with their units, bounds, rig term,
        standard case and calibration (``docs/extending.md``).

    Returns
    -------
    Effect
        The same effect (so that a definition can register itself) [no unit].

    Raises
    ------
    ValueError
        A shape without a nonlinear parameter beside it, or on a fixed effect; an effect the
        same both ways that is fixed (its columns are split by the direction of motion).
    """
    if effect.shapes is not None and (effect.nonlinear is None or effect.fixed):
        raise ValueError(
            f"effect {effect.name}: a shape is searched beside a nonlinear parameter of an "
            "effect with coefficients (give nonlinear, not fixed)"
        )
    if effect.same_both_ways and effect.fixed:
        raise ValueError(
            f"effect {effect.name}: same_both_ways splits an effect's columns by the direction "
            "of motion; a fixed effect has no coefficients to split"
        )
    EFFECTS[effect.name] = effect
    return effect


# ----------------------------------------------------------------------------- helpers
def declared_torque_constant(c: Context) -> float:
    return c.log.declared.torque_constant


def stack(*cols):
    return np.column_stack(cols)


def nut_travel(c: Context) -> float:
    return c.nut_travel_m_per_rad


def declared_coulomb(c: Context) -> float:
    return c.log.declared.coulomb_friction_Nm


def shift_samples(x, n):
    """``x(t + n dt)`` by linear interpolation (edge values held)."""
    idx = np.arange(len(x), dtype=float) + n
    return np.interp(idx, np.arange(len(x)), x)


DELAY_PAD = 256  # samples of mirrored signal each side of a fractional shift (its edges)


def delay_samples(x, n):
    """``x(t + n dt)`` for a shift of ``n`` samples (either sign, any fraction), by an all-pass
    phase shift of the signal's spectrum (the edges mirrored so that the transform's wrap-around
    stays outside the log).

    An interpolation between two samples is a low-pass (at half a sample it keeps half of white
    noise's power), so a fitted "delay" could lower a noisy residual by averaging it; a
    centred-difference step is a high-pass that inflates it. The all-pass shift changes no
    frequency's amplitude, so the same residual results whether the measured side or the
    prediction is moved."""
    x = np.asarray(x, dtype=float)
    shift = float(n)
    if shift == 0.0 or len(x) < 2:
        return x.copy()

    pad = min(DELAY_PAD + int(np.ceil(abs(shift))), len(x) - 1)
    size = fft.next_fast_len(len(x) + 2 * pad, real=True)
    tail = size - len(x) - pad  # the end mirrored as far as the fast length reaches
    ext = np.concatenate([x[pad:0:-1], x, np.resize(x[-2::-1], tail)])
    omega = 2 * np.pi * np.fft.rfftfreq(size)  # rad per sample
    moved = fft.irfft(fft.rfft(ext) * np.exp(1j * omega * shift), size)
    return moved[pad : pad + len(x)]


def not_below_declared(declared):
    """One column whose coefficient may not take the declared total below zero."""
    return lambda c: [(-declared(c), None)]


def positive(c):
    return [(0.0, None)]


def hat_basis(v, n=8):
    """Piecewise-linear hat functions over the range of ``v`` (any smooth shape of dependence on
    it; they sum to one)."""
    knots = np.linspace(float(np.min(v)), float(np.max(v)), n)
    step = knots[1] - knots[0] if n > 1 and knots[1] > knots[0] else 1.0
    return np.column_stack([np.clip(1 - np.abs(v - k) / step, 0, None) for k in knots])
