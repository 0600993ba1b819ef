"""Nominal prediction of a rig log from its measured motion with the declared model.

The torque reference is predicted by inverse dynamics of the declared mechanism (exact kinematics
from the mechanism object, with its velocity terms; position-dependent reflected inertia; gravity;
declared springs and Coulomb friction; torque constant), the seat position from the motor angle.
Every prediction and measured signal passes one identical smoothing filter, so linear model terms
match whatever the filter does; on the torque channel the filter runs within each stretch of motion
and each standstill apart (:func:`piecewise_sg`), so that no smoothed sample of a motion holds a
standstill's indeterminate friction. Sensor resolutions and noise are those the data show
(:mod:`..data.sensors`).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace

import numpy as np
from scipy import signal

from ...models.drive import nut_travel_per_motor_angle_m
from ...models.mechanisms import Mechanism, get_mechanism
from ..data.contract import DEFAULT_ENCODER_COUNTS, DEFAULT_POSITION_RESOLUTION_M, RigLog

SG_WINDOW = 41  # Savitzky-Golay window [samples]: 20 ms at 2 kHz
SG_ORDER = 3
# the torque channel passes the filter twice where the encoder's quantum, twice differentiated,
# would otherwise outweigh its own noise (:func:`torque_passes`)
REVERSAL_SHARE = 0.02  # around reversals, speeds below this share of the stroke's peak are left out


def _sg(x, dt, deriv=0, window=SG_WINDOW):
    w = min(window, (len(x) // 2) * 2 - 1)
    return signal.savgol_filter(x, w, SG_ORDER, deriv=deriv, delta=dt, mode="interp")


def seat_kinematics(
    mechanism: Mechanism, lever_length_m: float, central_height_m: float, lead_m: float, th, w, a
):
    """Seat height, speed, acceleration and dy/dth from the motor motion (positive angle raises the
    seat)."""
    return mechanism.seat_from_motor(th, w, a, lever_length_m, central_height_m, lead_m)


@dataclass
class Context:
    """Everything the effect signatures need, for one log.

    Model terms are built from central-difference kinematics; every prediction, every effect column
    and the measured signals then pass one identical smoothing filter (:func:`smooth`), so linear
    terms match exactly whatever the filter is.
    """

    log: RigLog
    # resolved once from the log's declaration: what the effects and the methods ask, never the
    # raw log again
    mechanism: Mechanism
    nut_travel_m_per_rad: float  # nut travel per motor angle (1 m per rad on a linear axis)
    lead_m: float
    t: np.ndarray
    th: np.ndarray
    w: np.ndarray
    a: np.ndarray
    w_f: np.ndarray  # smoothed speed: standstill detection and reversal directions
    y: np.ndarray
    ydd: np.ndarray
    dydth: np.ndarray
    z_meas: np.ndarray  # smoothed
    z_pred: np.ndarray  # smoothed
    z_pred_raw: np.ndarray
    tau_meas: np.ndarray  # smoothed, aligned with the zero-order hold
    tau_pred: np.ndarray  # smoothed reference torque the nominal model predicts
    tau_pred_raw: np.ndarray
    nut_force: np.ndarray  # nut force from the measured torque [N] (raw)
    sgn: np.ndarray
    channels: tuple[str, ...]
    dt: float
    lever_length_m: float
    encoder_counts: float = DEFAULT_ENCODER_COUNTS  # rotary encoder counts per revolution
    position_resolution_m: float = (
        DEFAULT_POSITION_RESOLUTION_M  # seat-position (linear encoder) resolution [m]
    )
    tau_meas_raw: np.ndarray | None = None  # logged reference, aligned with the hold (unsmoothed)
    torque_noise_rms: float = 0.0  # the torque channel's white noise the data show [its unit]
    # the torque channel's standstill (before any widening, :func:`torque_still`; None on a log
    # without a torque channel): its smoothing does not cross it; and its runs (:func:`still_runs`)
    still: np.ndarray | None = None
    still_runs: tuple | None = None
    torque_passes: int = 1  # how many times the torque channel passes the filter (1 or 2)

    @property
    def r_tau(self):
        return self.tau_meas - self.tau_pred

    @property
    def r_z(self):
        return self.z_meas - self.z_pred

    def smooth(self, x):
        return _sg(x, self.dt)

    def smooth_torque(self, x):
        """The torque channel's smoothing: the common filter, run within each stretch of motion
        and each standstill apart, so that no smoothed sample of a motion holds a standstill's."""
        for _ in range(self.torque_passes):
            x = _sg(x, self.dt) if self.still is None else piecewise_sg(x, self.dt, self.still_runs)
        return x

    def correlation_samples(self, channel: str) -> float:
        """A smoothed residual's correlation length [samples]: the filter window, stretched on
        the torque channel by how much a second pass narrows the white noise's band (a log's
        independent samples are its valid samples over this)."""
        passes = self.torque_passes if channel == "torque" else 1
        one = float(np.linalg.norm(_passes_coeffs(1)))
        return SG_WINDOW * (one / float(np.linalg.norm(_passes_coeffs(passes)))) ** 2


def nominal_context(
    log: RigLog, lever_length_m: float | None = None, accel_passes: int = 0
) -> Context:
    """Kinematics, smoothed signals and the nominal predictions of one log (see the module
    docstring).

    Parameters
    ----------
    log : RigLog
        The log (SI columns).
    lever_length_m : float, optional
        A lever length [m] other than the declared one (an identified kinematic error).
    accel_passes : int
        How many times the acceleration passes the smoothing filter before the model sees it: 0
        (the identification: every column is smoothed after the model) or more (a prediction that
        is read on the raw samples, :func:`..results.validation.predict`).

    Returns
    -------
    Context
        The motor angle [rad], speed [rad/s] and acceleration [rad/s^2], the seat kinematics
        (height [m], ratio [m/rad]), the declared model's torque [N m] and seat position [m], and
        the residuals the effects explain.
    """
    d = log.declared
    dt = log.dt_s
    t = log.data["time_s"]
    th_raw = log.data["motor_angle_rad"]
    # central differences: an unfiltered speed and acceleration (the common smoothing comes after
    # the model)
    th = th_raw
    w = np.gradient(th_raw, dt)
    a = np.concatenate([[0.0], (th_raw[2:] - 2 * th_raw[1:-1] + th_raw[:-2]) / dt**2, [0.0]])
    a[0], a[-1] = a[1], a[-2]
    for _ in range(accel_passes):
        a = _sg(a, dt)
    w_f = _sg(w, dt)
    L = d.lever_length_m if lever_length_m is None else lever_length_m
    mech, lead = get_mechanism(d.mechanism), d.screw_lead_m
    y, _, ydd, dydth = seat_kinematics(mech, L, d.central_height_m, lead, th, w, a)
    zero = np.zeros(1)
    y0 = seat_kinematics(mech, L, d.central_height_m, lead, zero, zero, zero)[0][0]
    k = nut_travel_per_motor_angle_m(lead)
    z = y - y0
    # the logged reference acts over the following sample (zero-order hold): align it with centred
    # derivatives
    tq = log.data["torque_ref_Nm"]
    tq_aligned = np.concatenate([[tq[0]], 0.5 * (tq[1:] + tq[:-1])])
    counts = log.sensors.get("encoder_counts_per_rev", DEFAULT_ENCODER_COUNTS)
    noise = float(log.sensors.get("torque_noise_rms", 0.0))
    resolution = log.sensors.get("seat_position_resolution_m", DEFAULT_POSITION_RESOLUTION_M)
    sgn = reversal_sign(
        np.tanh(w_f / (0.2 * stick_speed_rad_s(dt, counts))), w, a, dt, 2 * math.pi / counts
    )  # a sign, saturated wherever the torque channel is used
    spring_up = d.spring_preload_N - d.spring_stiffness_N_m * z
    f_seat = d.seat_mass_kg * (ydd + d.gravity_m_s2) - spring_up
    tau_need = (
        (d.drive_inertia_kg_m2 + d.carrier_mass_kg * k**2) * a
        + f_seat * dydth
        + d.coulomb_friction_Nm * sgn
        + (d.viscous_Nm_s_rad * w if d.viscous_Nm_s_rad else 0.0)
        + (d.unbalance_torque_Nm * np.sin(th / d.gear_ratio) if d.unbalance_torque_Nm else 0.0)
    )
    tau_pred_raw = tau_need / d.torque_constant
    passes = torque_passes(dt, counts, _reflected_inertia(d, k, dydth) / d.torque_constant, noise)
    locked = log.experiment == "locked"
    nut_force = (
        d.torque_constant * tq_aligned - d.drive_inertia_kg_m2 * a - d.coulomb_friction_Nm * sgn
    ) / k - d.carrier_mass_kg * k * a
    ctx = Context(
        log,
        mech,
        k,
        lead,
        t,
        th,
        w,
        a,
        w_f,
        y,
        ydd,
        dydth,
        _sg(log.data["seat_position_m"], dt),
        _sg(z, dt),
        z,
        tq_aligned,  # smoothed below, once the standstill is known
        tau_pred_raw,
        tau_pred_raw,
        nut_force,
        sgn,
        ("position",) if locked else tuple(mech.log_channels),
        dt,
        L,
        counts,
        resolution,
        tq_aligned,
        noise,
        torque_passes=passes,
    )
    if "torque" in ctx.channels:
        still = torque_still(ctx)
        ctx = replace(ctx, still=still, still_runs=still_runs(still))
    return replace(
        ctx, tau_meas=ctx.smooth_torque(tq_aligned), tau_pred=ctx.smooth_torque(tau_pred_raw)
    )


def _edge_coefficients() -> tuple[np.ndarray, np.ndarray]:
    """The filter's rows for the first and the last half window of a run (its polynomial fitted
    over the run's first or last window, as the filter's own ``interp`` mode does at a log's
    ends)."""
    h = SG_WINDOW // 2
    rows = [signal.savgol_coeffs(SG_WINDOW, SG_ORDER, pos=p, use="dot") for p in range(SG_WINDOW)]
    return np.array(rows[:h]), np.array(rows[h + 1 :])


EDGE_START, EDGE_END = _edge_coefficients()


def still_runs(still: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The runs of equal ``still``: the first sample of each run at least a filter window long
    (not the log's first), the start of the last window of each (not at the log's end), and the
    samples of the runs shorter than the window."""
    n, w = len(still), SG_WINDOW
    edges = np.flatnonzero(np.diff(still.astype(np.int8))) + 1
    lo = np.concatenate([[0], edges])
    hi = np.concatenate([edges, [n]])
    length = hi - lo
    long = length >= w
    short = np.flatnonzero(np.repeat(~long, length))
    return lo[long & (lo > 0)], hi[long & (hi < n)] - w, short


def piecewise_sg(x: np.ndarray, dt: float, runs) -> np.ndarray:
    """:func:`_sg` within each run of a standstill mask, its :func:`still_runs` ``runs`` (runs
    shorter than the window stay raw): the common filter everywhere its window stays inside a
    run, and at each run's ends the polynomial over the run's own first or last window."""
    x = np.asarray(x, dtype=float)
    out = _sg(x, dt)
    if len(x) < SG_WINDOW:
        return out
    starts, ends, short = runs
    h, win = SG_WINDOW // 2, np.arange(SG_WINDOW)
    if short.size:
        out[short] = x[short]
    if starts.size:
        out[starts[:, None] + np.arange(h)] = x[starts[:, None] + win] @ EDGE_START.T
    if ends.size:
        out[ends[:, None] + np.arange(h + 1, SG_WINDOW)] = x[ends[:, None] + win] @ EDGE_END.T
    return out


def torque_still(c: Context) -> np.ndarray:
    """Where the torque channel's motion stands still: the smoothed speed within the stick band
    (one encoder count per filter window; on a presliding test only that, the zone the test is
    for), elsewhere also below ``REVERSAL_SHARE`` of its stroke's peak (:func:`stroke_peaks`)
    around reversals, where the friction flips below the encoder's resolution (stick-slip), except
    at abrupt reversals (:func:`abrupt_reversals`)."""
    if c.log.experiment == "presliding":
        slow = stick_speed_rad_s(c.dt, c.encoder_counts)
        return ~(np.abs(c.w_f) > slow)
    stick = 3 * stick_speed_rad_s(c.dt, c.encoder_counts)
    slow = np.maximum(stick, REVERSAL_SHARE * stroke_peaks(c.w_f, stick))
    moving = np.abs(c.w_f) > slow
    moving |= abrupt_reversals(c, ~moving, slow)
    return ~moving


def stroke_peaks(w: np.ndarray, slow: float) -> np.ndarray:
    """Each sample's stroke's peak speed, or a neighbouring stroke's where that is larger: a
    stroke runs from one reversal to the next, its sign held through the band below ``slow`` so
    that noise about zero cuts no stroke. A chirp's or a multi-sine's strokes differ: a share of
    the whole log's peak (a chirp's fast end, 270 rad/s on a seat rig) left out all the speeds a
    Stribeck curve falls through at the slow strokes' reversals."""
    w = np.asarray(w, dtype=float)
    sign = np.where(np.abs(w) > slow, np.sign(w), 0.0)
    last = np.where(sign != 0, np.arange(len(w)), 0)
    np.maximum.accumulate(last, out=last)
    held = sign[last]
    change = held[1:] != held[:-1]
    run = np.concatenate([[0], np.cumsum(change)])
    # each stroke's peak: the strokes are contiguous runs
    peak = np.maximum.reduceat(np.abs(w), np.concatenate([[0], np.flatnonzero(change) + 1]))
    wide = peak.copy()
    wide[1:] = np.maximum(wide[1:], peak[:-1])
    wide[:-1] = np.maximum(wide[:-1], peak[1:])
    return wide[run]


REVERSAL_CLEAR = 4.0  # a crossing is placed where the speed's change over a sample is this many
# times what one encoder count does to the acceleration estimate (a fast, clear reversal)


def fast_crossing(w, a, dt: float, quantum_rad: float):
    """Where the speed crosses zero at a fast, clear reversal: the acceleration clearly above what
    one encoder count does to it, and the crossing of the local line ``w + a tau`` within half a
    filter window. Returns the mask and the crossing's distance [samples] from each sample."""
    with np.errstate(divide="ignore", invalid="ignore"):
        u0 = -w / (a * dt)  # the crossing, in samples from this one
    clear = np.abs(a) * dt > REVERSAL_CLEAR * quantum_rad / dt
    return clear & np.isfinite(u0) & (np.abs(u0) < 0.5 * SG_WINDOW), u0


def reversal_sign(sgn, w, a, dt: float, quantum_rad: float) -> np.ndarray:
    """The friction's sign where the speed crosses zero between samples at a fast reversal
    (:func:`fast_crossing`): the sign of the local line ``w + a tau`` (the centred-difference
    speed and acceleration), averaged over ``tau`` in ``[-dt, dt]`` with the triangular weight of
    the centred second difference the acceleration comes from (the logged torque acts over the
    same two samples). A sample-wise sign puts the friction's step up to half a sample off, which
    the data read as inertia (a speed step's reversal is where the acceleration peaks). Elsewhere,
    ``sgn`` as given."""
    near, u0 = fast_crossing(w, a, dt, quantum_rad)
    out = np.array(sgn, dtype=float)
    # within half a filter window of a fast crossing the smoothed speed's zero is not the
    # speed's: the centred-difference speed's sign instead
    out[near] = np.sign(w[near])
    cross = near & (np.abs(u0) < 1.0)
    u = u0[cross]
    # the triangular weight (1 - |u|) beyond the crossing, and the sign there
    beyond = np.where(u >= 0, 0.5 * (1 - u) ** 2, 1 - 0.5 * (1 + u) ** 2)
    out[cross] = np.sign(a[cross]) * (2 * beyond - 1)
    return out


def stick_speed_rad_s(dt: float, encoder_counts: float = DEFAULT_ENCODER_COUNTS) -> float:
    """Below about one encoder count per filter window the motor is standing still [rad/s]."""
    return 1.2 * (2 * math.pi / encoder_counts) / (SG_WINDOW * dt)


STILL_MARGIN = 2  # samples beside a standstill left out: the central differences reach across


def valid_mask(c: Context, channel: str = "position"):
    """Drop the filter edges and the first second (ramp-in and start-up transients); on the torque
    channel also drop standstill (:func:`torque_still`), where friction is indeterminate
    (stiction) and no inverse-dynamics model applies, ``STILL_MARGIN`` samples on each side of it,
    and the stretches too short to smooth (the torque channel is smoothed within each stretch,
    :func:`piecewise_sg`)."""
    m = np.ones(len(c.t), dtype=bool)
    m[: max(SG_WINDOW, int(1.0 / c.dt))] = False
    m[-SG_WINDOW * (c.torque_passes if channel == "torque" else 1) :] = False
    if channel == "torque" and c.still is not None:
        beside = np.convolve(c.still, np.ones(2 * STILL_MARGIN + 1), mode="same") > 0
        m &= ~beside
        m[c.still_runs[2]] = False
    return m


ABRUPT_LOW_SAMPLES = 2  # at most this many samples of the raw speed within the stick band


def abrupt_reversals(c: Context, still: np.ndarray, slow: float) -> np.ndarray:
    """The stretches of ``still`` (smoothed speed below ``slow``) that are abrupt reversals, not
    standstill: the speed crosses zero at a fast, clear reversal (:func:`fast_crossing`) and the
    centred-difference speed spends at most ``ABRUPT_LOW_SAMPLES`` samples below ``slow``. There
    the friction's sign is placed between the samples (:func:`reversal_sign`), and a speed step's
    acceleration, the inertia's whole signature, peaks. A reversal that lingers (a sine's, or a
    real drive's 7 to 13 samples on the EMPS log, where the friction passes through presliding)
    stays left out."""
    if not still.any():
        return np.zeros_like(still)
    run = np.cumsum(still & ~np.concatenate([[False], still[:-1]]))  # each stretch's label
    run[~still] = 0
    fast = fast_crossing(c.w, c.a, c.dt, 2 * math.pi / c.encoder_counts)[0]
    n = run.max() + 1
    has_fast = np.bincount(run, weights=fast & still, minlength=n) > 0
    low = np.bincount(run, weights=(np.abs(c.w) < slow) & still, minlength=n)
    keep = has_fast & (low <= ABRUPT_LOW_SAMPLES)
    keep[0] = False  # label 0: not still
    return keep[run]


def reflected_inertia_kg_m2(c: Context) -> float:
    """The declared inertia the motor feels [kg m^2] (an axis's moving mass [kg]): the drive's,
    the carrier's and the seat's through the median of the squared ratio."""
    return _reflected_inertia(c.log.declared, c.nut_travel_m_per_rad, c.dydth)


def _reflected_inertia(d, k: float, dydth) -> float:
    return (
        d.drive_inertia_kg_m2
        + d.carrier_mass_kg * k**2
        + d.seat_mass_kg * float(np.median(dydth**2))
    )


@functools.lru_cache(maxsize=4)
def _passes_coeffs(passes: int) -> np.ndarray:
    """The smoothing filter's coefficients, passed ``passes`` times."""
    h = np.ones(1)
    for _ in range(passes):
        h = np.convolve(h, signal.savgol_coeffs(SG_WINDOW, SG_ORDER))
    return h


def _floor_parts(dt: float, counts: float, j_per_gain: float, noise: float, passes: int):
    """The torque floor's two parts after ``passes`` of the smoothing filter: the encoder's
    quantum twice differentiated times the reflected inertia over the torque constant, and the
    torque channel's own white noise."""
    h = _passes_coeffs(passes)
    h2 = np.convolve(np.array([1.0, -2.0, 1.0]) / dt**2, h)
    q = 2 * math.pi / counts
    quantised = j_per_gain * q / math.sqrt(12) * float(np.linalg.norm(h2))
    return quantised, noise * float(np.linalg.norm(h))


def torque_passes(dt: float, counts: float, j_per_gain: float, noise: float) -> int:
    """How many times the torque channel passes the smoothing filter: twice where, after one
    pass, the encoder's quantum twice differentiated (inverse dynamics carries the measured
    acceleration) would outweigh the torque channel's own noise, else once. One pass leaves the
    differentiated quantum in the filter's side lobes, where the second difference is largest; a
    second pass takes it down 18-fold and the torque's own noise by a tenth, and keeps the band
    (a light rotor on a 17-bit encoder: the quantum in its residual, 15 times its torque's noise,
    falls to about that noise). Measured and predicted torques and every torque column pass the
    same filter, so linear terms still match exactly; the floor the loop judges against stays
    the one pass's (:func:`noise_floor`)."""
    quantised, own = _floor_parts(dt, counts, j_per_gain, noise, 1)
    return 2 if quantised > own else 1


def quantum_taken_out(c: Context) -> float:
    """The RMS of the encoder's differentiated quantum that the torque's second filter pass takes
    out of the residual (0 where it takes one pass, :func:`torque_passes`): counted back in,
    in quadrature, wherever a residual is judged or reported against the floor, so that both are
    in the one pass's terms."""
    if c.torque_passes == 1:
        return 0.0
    one, more = _torque_floor_parts(c, 1)[0], _torque_floor_parts(c, c.torque_passes)[0]
    return math.sqrt(max(one**2 - more**2, 0.0))


def _torque_floor_parts(c: Context, passes: int) -> tuple[float, float]:
    """:func:`_floor_parts` of a log's torque channel."""
    j_per_gain = reflected_inertia_kg_m2(c) / c.log.declared.torque_constant
    return _floor_parts(c.dt, c.encoder_counts, j_per_gain, c.torque_noise_rms, passes)


def residual_floor(c: Context, channel: str) -> float:
    """The floor the sensors leave in the residual as the identification smooths it (the torque's
    own passes, :func:`torque_passes`): what tells two explanations apart on this log, where
    :func:`noise_floor` is what an effect must stand out of."""
    if channel == "position" or c.torque_passes == 1:
        return noise_floor(c, channel)
    return math.hypot(*_torque_floor_parts(c, c.torque_passes))


def noise_floor(c: Context, channel: str) -> float:
    """Residual RMS that the sensors alone leave after the filters, from what the data show of
    them (:mod:`..data.sensors`): encoder quantisation through the acceleration filter times the
    reflected inertia, and the torque channel's own noise through the smoothing (torque), or
    linear-encoder quantisation (position).

    On the torque channel it is the floor one pass of the filter leaves, also where the torque
    takes two (:func:`torque_passes`): the resolution the loop judges at. The second pass takes
    the differentiated quantum out of the residual, not the torque's own noise where that is
    coloured (a speed loop's), which the white level measured above the motion's band cannot
    show; judged against the second pass's white floor, an exact fit of a rotor's Coulomb level
    left 4.3 times it."""
    if channel == "position":
        # the quantisation error of a slow motion stays on one level for many samples: the
        # smoothing does not average it down, so the floor is the quantum's own RMS
        return c.position_resolution_m / math.sqrt(12)
    return math.hypot(*_torque_floor_parts(c, 1))
