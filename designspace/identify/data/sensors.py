"""The sensors as the data show them: the position quantum from the encoder signal's own steps, and
the torque (force) channel's noise from its own spectrum above the motion's band.

A log's sidecar need not say anything about its sensors (``../shared/rig-log-format.md``): the
loop's noise floor is measured from the log itself. A declared ``sensors:`` block is compared with
what the data show, and a warning names both where they differ by more than a factor of two; the
measured figures are the ones used (a declaration can be wrong, the data are what they are).

- The **position quantum** of a quantised encoder is the smallest non-zero change between samples,
  provided that the changes are whole multiples of it (an unquantised signal, a filtered or
  interpolated one, has no such step; its white-noise level from the spectrum then stands in, as
  the quantum of equal noise, ``sqrt(12)`` times its RMS).
- The **channel noise** is the torque's spectral density that the motion does not explain (what
  is left after its multiple coherence with the measured acceleration, speed and direction of
  motion), at its low tenth over the band above the motion's (twice the frequency under which the
  position holds 99.9 % of its power, up to 0.45 of the sample rate), as white noise over the
  whole band. White sensor noise lies under everything else as a flat floor; what lies above it
  in places (the closed loop's own torque where the encoder cannot see the motion it causes, a
  pickup line) is not noise at every frequency, and the low tenth leaves it out.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
from scipy import signal

MOTION_POWER_SHARE = 0.999  # the motion's band holds this share of the position's power
INTEGER_TOL = 0.05  # a step within this of a whole multiple of the quantum counts as one
QUANTISED_SHARE = 0.95  # the share of steps that must be whole multiples of the quantum
MAX_MULTIPLE = 1e4  # steps up to this many quanta are checked (beyond, float rounding blurs them)
DISAGREE_FACTOR = 2.0  # a declared sensor further than this from the data's figure is warned of


def position_quantum(x: np.ndarray) -> float | None:
    """The step of a quantised position signal [its unit], or None when it shows no step.

    The smallest non-zero change between samples (or a whole fraction of it, down to a tenth, when
    the signal never moves by a single step), accepted only where at least ``QUANTISED_SHARE`` of
    the changes up to ``MAX_MULTIPLE`` such steps are whole multiples of it (within
    ``INTEGER_TOL``); changes below a billionth of the span are the CSV's rounding, not motion.
    """
    x = np.asarray(x, float)
    span = float(np.ptp(x)) if x.size else 0.0
    if span <= 0:
        return None
    d = np.abs(np.diff(x))
    nz = d[d > max(1e-9 * span, 16 * np.finfo(float).eps * float(np.max(np.abs(x))))]
    if nz.size < 20:
        return None
    smallest = float(np.min(nz))
    for m in range(1, 11):
        q = smallest / m
        k = nz[nz <= MAX_MULTIPLE * q] / q
        if k.size < 20:
            return None
        if np.mean(np.abs(k - np.round(k)) <= INTEGER_TOL) >= QUANTISED_SHARE:
            # refined over every step of a few quanta (the CSV's digits round each one)
            few = k <= 20.5
            return float(np.sum(k[few] * q) / np.sum(np.round(k[few])))
    return None


NOISE_SEGMENT = 1024  # Welch segment for the noise floor [samples]: many averages, bins of fs/1024


def _segments(n: int, nper: int | None) -> int:
    if nper is None:
        nper = int(min(n, max(64, 2 ** int(math.log2(max(n // 16, 64))))))
    return min(n, nper)


def _psd(x: np.ndarray, dt: float, nper: int | None = None):
    """Welch's spectral density; by default in segments of a sixteenth of the log (fine bins for
    the motion's band). The log's trend is removed once, each segment's mean in Welch (a line
    fitted per segment costs a least-squares solve for each of hundreds of segments on every
    read, and changes nothing above the motion's band)."""
    return signal.welch(
        signal.detrend(np.asarray(x, float)),
        fs=1.0 / dt,
        nperseg=_segments(len(x), nper),
        detrend="constant",
    )


def motion_band_Hz(x: np.ndarray, dt: float) -> float:
    """The frequency below which the position signal holds ``MOTION_POWER_SHARE`` of its power
    [Hz]: above it the channels carry what the motion does not explain."""
    f, p = _psd(np.asarray(x, float), dt)
    if p.sum() <= 0:
        return float(f[1]) if len(f) > 1 else 0.0
    c = np.cumsum(p) / p.sum()
    return float(f[min(int(np.searchsorted(c, MOTION_POWER_SHARE)), len(f) - 1)])


NOISE_QUANTILE = 0.1  # the white floor: this quantile of the spectral density over the noise band


def _floor_rms(f, p, above_Hz, dt) -> float | None:
    nyquist = 0.5 / dt
    band = (f > above_Hz) & (f < 0.9 * nyquist)
    if band.sum() < 8:
        return None
    return math.sqrt(float(np.quantile(p[band], NOISE_QUANTILE)) * nyquist)


def white_noise_rms(y: np.ndarray, dt: float, above_Hz: float) -> float | None:
    """The RMS of white noise at the channel's floor of spectral density above ``above_Hz``, over
    the whole band up to Nyquist [the channel's unit]; None where no band is left to measure."""
    f, p = _psd(np.asarray(y, float), dt, NOISE_SEGMENT)
    return _floor_rms(f, p, above_Hz, dt)


def _motion_inputs(angle: np.ndarray, dt: float) -> list[np.ndarray]:
    """What the motion explains of a torque: the angle's acceleration, its speed and the speed's
    direction (inertia, viscous and Coulomb friction), each without its trend."""
    th = np.asarray(angle, float)
    acc = np.concatenate([[0.0], th[2:] - 2 * th[1:-1] + th[:-2], [0.0]]) / dt**2
    w = np.gradient(th, dt)
    smooth = signal.savgol_filter(w, min(41, (len(w) // 2) * 2 - 1), 3) if len(w) > 5 else w
    direction = np.tanh(smooth / (0.05 * float(np.max(np.abs(smooth))) + 1e-300))
    return [signal.detrend(x) for x in (acc, w, direction) if float(np.ptp(x)) > 0]


def incoherent_noise_rms(
    torque: np.ndarray, angle: np.ndarray, dt: float, above_Hz: float
) -> float | None:
    """The torque channel's white noise: the floor of its spectral density that the motion does
    not explain (:func:`_motion_inputs`), by the multiple coherence of the torque with the motion
    [the torque's unit]."""
    y = signal.detrend(np.asarray(torque, float))
    nper = _segments(len(y), NOISE_SEGMENT)
    f, p = _psd(y, dt, NOISE_SEGMENT)
    inputs = _motion_inputs(angle, dt)
    if inputs:

        def csd(a, b):
            return signal.csd(a, b, fs=1.0 / dt, nperseg=nper, detrend="constant")[1]

        k = len(inputs)
        sxy = np.array([csd(x, y) for x in inputs])  # k x frequencies
        sxx = np.empty((len(f), k, k), complex)
        for i in range(k):
            for j in range(i, k):
                sxx[:, i, j] = csd(inputs[i], inputs[j])
                sxx[:, j, i] = np.conj(sxx[:, i, j])
        # the torque's density that the inputs explain, frequency by frequency
        explained = np.real(np.einsum("fi,fij,fj->f", sxy.T.conj(), np.linalg.pinv(sxx), sxy.T))
        p = np.clip(p - explained, 0.0, None)
    return _floor_rms(f, p, above_Hz, dt)


def noise_band_Hz(position: np.ndarray, dt: float) -> float:
    """Where the noise is measured [Hz]: above twice the motion's band, never above a quarter of
    the sample rate."""
    return min(2.0 * motion_band_Hz(position, dt), 0.25 / dt)


def measured_sensors(
    angle: np.ndarray, torque: np.ndarray, seat_position: np.ndarray | None, dt: float
) -> dict[str, float]:
    """What the data show of the sensors, in the ``sensors:`` block's terms.

    Parameters
    ----------
    angle : ndarray
        The motor angle [rad] (a linear axis's position [m], a rotary axis's angle [rad]).
    torque : ndarray
        The torque channel [N m] (a linear axis's force [N]).
    seat_position : ndarray or None
        The seat position [m], where the log has its own linear encoder.
    dt : float
        The sample period [s].

    Returns
    -------
    dict
        ``encoder_counts_per_rev`` (2 pi over the angle's quantum, or over the quantum of equal
        white noise), ``seat_position_resolution_m`` (likewise, where a seat position is given) and
        ``torque_noise_rms`` (the torque channel's white noise over the whole band, in its unit,
        :func:`incoherent_noise_rms`).
    """
    out: dict[str, float] = {}
    above = noise_band_Hz(angle, dt)
    q = _quantum_or_noise(angle, dt, above)
    if q is not None:
        out["encoder_counts_per_rev"] = 2 * math.pi / q
    if seat_position is not None:
        qz = _quantum_or_noise(seat_position, dt, noise_band_Hz(seat_position, dt))
        if qz is not None:
            out["seat_position_resolution_m"] = qz
    sigma = incoherent_noise_rms(torque, angle, dt, above)
    if sigma is not None:
        out["torque_noise_rms"] = sigma
    return out


def _quantum_or_noise(x, dt, above_Hz) -> float | None:
    q = position_quantum(x)
    if q is not None:
        return q
    sigma = white_noise_rms(x, dt, above_Hz)
    return None if not sigma else math.sqrt(12.0) * sigma


SENSOR_WORDS = {
    "encoder_counts_per_rev": "encoder counts per revolution",
    "seat_position_resolution_m": "seat position resolution [m]",
    "torque_noise_rms": "torque channel noise [RMS]",
}


def compare_sensors(
    declared: Mapping[str, float], measured: Mapping[str, float], label: str
) -> list[str]:
    """One warning per declared sensor figure that differs from the data's by more than
    ``DISAGREE_FACTOR``, naming both."""
    out = []
    for key, value in declared.items():
        seen = measured.get(key)
        if seen is None or value <= 0 or seen <= 0:
            continue
        if max(value / seen, seen / value) > DISAGREE_FACTOR:
            out.append(
                f"{label}: field sensors.{key}: declared {value:.4g}, the data show {seen:.4g} "
                f"({SENSOR_WORDS.get(key, key)}); the data's figure is used"
            )
    return out
