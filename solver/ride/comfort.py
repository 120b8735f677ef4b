"""Ride comfort and running safety from acceleration time histories.

Figures of merit computed from uniformly sampled accelerations (sample rate
``fs`` [Hz], values in m/s^2):

- the Wd frequency weighting of ISO 2631-1:1997 (Annex A) and EN 12299, its
  5 s RMS values, their 95th percentile and the lateral term of EN 12299's
  mean comfort index N_MV;
- Sperling's ride index Wz from the spectrum of a record;
- the peak and RMS of a record;
- the bogie-frame instability criterion of UIC 518 / EN 14363 (simplified
  method: band-passed bogie-frame lateral acceleration, sliding RMS over
  100 m of track against a limit set by the bogie mass).

Pure signal processing: nothing here depends on the rest of railsim.
"""

import math

import numpy as np
from scipy import signal as sps

from railsim.checks import positive
from railsim.errors import RailsimInputError

UIC518_LIMIT = 2.5  # the paper's limit on the carbody lateral acceleration [m/s^2]

# Wd, ISO 2631-1:1997 Annex A (the same parameters in ISO 8041's table and EN 12299) [Hz].
WD_F1, WD_Q1 = 0.4, 1 / math.sqrt(2)  # band limiting, high pass
WD_F2, WD_Q2 = 100.0, 1 / math.sqrt(2)  # band limiting, low pass
WD_F3, WD_F4, WD_Q4 = 2.0, 2.0, 0.63  # acceleration-velocity transition
# No upward step for Wd (f5 = f6 = infinity) and gain factor k = 1.

WD_INTERNAL_RATE = 2000.0  # lowest rate the digital Wd filter runs at [Hz]
LOWPASS_FRACTION = 0.45  # the low-pass corner is kept below this fraction of the running rate
# The interpolating low pass: +-24 input samples, Kaiser beta 8 (ripple ~1e-4, flat to ~0.45 fs).
INTERPOLATION_HALF_LENGTH, INTERPOLATION_KAISER_BETA = 24, 8.0

EN12299_WINDOW = 5.0  # [s]
DIRECTIONS = ("lateral", "vertical")


# ------------------------------------------------------------------ input checks

SPERLING_BAND = (0.5, 30.0)  # [Hz] the lines Sperling's Wz combines

def _rate(fs, name="fs"):
    try:
        fs = float(fs)
    except (TypeError, ValueError):
        raise RailsimInputError(f"{name} = {fs!r} is not a number; expected a sample rate > 0 Hz") from None
    if not math.isfinite(fs) or fs <= 0:
        raise RailsimInputError(f"{name} = {fs:g} Hz; expected a sample rate > 0 Hz")
    return fs


def _record(values, name="acc"):
    """A 1-D finite float array with at least one sample."""
    try:
        x = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise RailsimInputError(f"{name} is not a sequence of numbers; expected a 1-D array "
                                "of samples in m/s^2") from None
    if x.ndim != 1 or x.size == 0:
        raise RailsimInputError(f"{name} has shape {x.shape}; expected a 1-D array with at least one sample "
                                "(one channel at a time)")
    if not np.all(np.isfinite(x)):
        bad = int(np.flatnonzero(~np.isfinite(x))[0])
        raise RailsimInputError(f"{name}[{bad}] = {x[bad]}; expected finite samples (drop or "
                                "interpolate the gaps first)")
    return x


def _direction(direction):
    if direction not in DIRECTIONS:
        raise RailsimInputError(f"direction = {direction!r}; expected one of {', '.join(DIRECTIONS)}")
    return direction


# ------------------------------------------------------------------ Wd weighting

def _wd_sections(f2=WD_F2):
    """The analog Wd filter as biquads in s.

    Returns
    -------
    list of (b, a, f0)
        Numerator and denominator coefficients in descending powers of s
        (each of length 3) and the section's corner frequency f0 [Hz].
    """
    w1, w2, w3, w4 = (2 * math.pi * f for f in (WD_F1, f2, WD_F3, WD_F4))
    return [
        ([1.0, 0.0, 0.0], [1.0, w1 / WD_Q1, w1 ** 2], WD_F1),  # high pass
        ([0.0, 0.0, w2 ** 2], [1.0, w2 / WD_Q2, w2 ** 2], f2),  # low pass
        ([0.0, w4 ** 2 / w3, w4 ** 2], [1.0, w4 / WD_Q4, w4 ** 2], WD_F4),  # a-v transition
    ]


def wd_gain(f):
    """Gain |H_Wd(j 2 pi f)| of the Wd frequency weighting.

    The weighting of ISO 2631-1:1997 Annex A (horizontal directions, also
    EN 12299's weighting for the X and Y axes), with the band limiting::

        H_Wd(s) = H_h(s) H_l(s) H_t(s)
        H_h(s) = s^2 / (s^2 + w1 s / Q1 + w1^2)                     high pass
        H_l(s) = w2^2 / (s^2 + w2 s / Q2 + w2^2)                    low pass
        H_t(s) = (w4^2 / w3) (s + w3) / (s^2 + w4 s / Q4 + w4^2)    a-v transition

    with w_i = 2 pi f_i, f1 = 0.4 Hz, f2 = 100 Hz, Q1 = Q2 = 1/sqrt(2),
    f3 = f4 = 2 Hz, Q4 = 0.63. Wd has no upward step (f5 = f6 = infinity)
    and gain factor k = 1.

    Parameters
    ----------
    f : array_like
        Frequencies [Hz].

    Returns
    -------
    ndarray, shape of ``f``
        The gain (dimensionless): about 1 from 0.8 to 1.6 Hz, falling as
        2/f above a few Hz.
    """
    f = np.asarray(f, dtype=float)
    s = 2j * math.pi * f
    h = np.ones_like(s)
    for b, a, _ in _wd_sections():
        h = h * np.polyval(b, s) / np.polyval(a, s)
    return np.abs(h)


def _wd_sos(rate):
    """The Wd filter as second-order sections at ``rate`` [Hz], shape (3, 6).

    Each analog biquad goes through the bilinear transform prewarped at its
    own corner frequency, so each corner lands where the standard puts it.
    """
    f2 = min(WD_F2, LOWPASS_FRACTION * rate)
    rows = []
    for b, a, f0 in _wd_sections(f2):
        w0 = 2 * math.pi * f0
        warped_rate = w0 / (2 * math.tan(w0 / (2 * rate)))  # maps f0 exactly onto itself
        bz, az = sps.bilinear(b, a, fs=warped_rate)
        rows.append(np.concatenate([bz, az]) / az[0])
    return np.array(rows)


def wd_filter(acc, fs):
    """The Wd-weighted acceleration (ISO 2631-1 / EN 12299).

    The analog weighting of :func:`wd_gain` turned digital by the bilinear
    transform, each biquad prewarped at its own corner, and applied as
    second-order sections (``scipy.signal.sosfilt``, causal, zero initial
    state: the 0.4 Hz high pass settles within about 2 s).

    The bilinear transform compresses the frequency axis towards the Nyquist
    frequency: at fs = 200 Hz it would bend the 1/f slope by 3 % at 20 Hz.
    The filter therefore runs at a multiple L fs >= 2 kHz of the sample rate
    (L a whole number): the record is interpolated by L
    (``scipy.signal.resample_poly`` with a Kaiser-windowed low pass flat to
    about 0.45 fs, odd reflection beyond the ends), filtered, and every L-th
    sample kept. The steady-state gain on sinusoids from 0.5 to 20 Hz is then
    within 0.05 % of :func:`wd_gain` for fs from 50 Hz to 4 kHz.

    Any fs > 0 is accepted. The 100 Hz low pass is clipped to 0.45 times the
    rate the filter runs at, which at L fs >= 2 kHz leaves it at 100 Hz; a
    record sampled below 200 Hz carries nothing above fs/2 in any case.

    Parameters
    ----------
    acc : array_like, shape (n,)
        Acceleration [m/s^2], uniformly sampled.
    fs : float
        Sample rate [Hz].

    Returns
    -------
    ndarray, shape (n,)
        Weighted acceleration [m/s^2].
    """
    x = _record(acc)
    fs = _rate(fs)
    factor = max(1, math.ceil(WD_INTERNAL_RATE / fs))
    if factor > 1 and x.size == 1:
        x = np.repeat(x, factor)  # nothing to interpolate (and the reflection needs two samples)
    elif factor > 1:
        taps = sps.firwin(2 * INTERPOLATION_HALF_LENGTH * factor + 1, 1 / factor,
                          window=("kaiser", INTERPOLATION_KAISER_BETA))
        x = sps.resample_poly(x, factor, 1, window=taps, padtype="antireflect")
    return sps.sosfilt(_wd_sos(factor * fs), x)[::factor]


# ------------------------------------------------------------------ EN 12299 statistics

def running_rms(signal, fs, window=EN12299_WINDOW):
    """RMS over consecutive, non-overlapping windows (EN 12299's 5 s values).

    Parameters
    ----------
    signal : array_like, shape (n,)
        Samples (any unit).
    fs : float
        Sample rate [Hz].
    window : float
        Window length [s]; window * fs is rounded to whole samples.

    Returns
    -------
    ndarray, shape (floor(n / (window fs)),)
        RMS of each full window, in the unit of ``signal``; a partial window
        at the end is dropped.

    Raises
    ------
    RailsimInputError
        If the record is shorter than one window.
    """
    x = _record(signal, "signal")
    fs = _rate(fs)
    window = positive(window, "window", "s")
    per_window = max(1, round(window * fs))
    count = x.size // per_window
    if count == 0:
        raise RailsimInputError(f"the record is {x.size / fs:g} s long ({x.size} samples at {fs:g} Hz), "
                                f"shorter than one window of {window:g} s; give a longer record or a "
                                "shorter window")
    blocks = x[:count * per_window].reshape(count, per_window)
    return np.sqrt(np.mean(blocks ** 2, axis=1))


def percentile95(values):
    """The 95th percentile (numpy's default linear interpolation).

    Parameters
    ----------
    values : array_like, shape (n,)

    Returns
    -------
    float
        In the unit of ``values``.
    """
    return float(np.percentile(_record(values, "values"), 95.0))


def lateral_comfort(acc, fs):
    """EN 12299 lateral comfort figures from a carbody lateral acceleration.

    The record is Wd-weighted (:func:`wd_filter`), cut into consecutive 5 s
    windows, and the 95th percentile of their RMS values taken. EN 12299's
    mean comfort index is N_MV = 6 sqrt(aXP95^2 + aYP95^2 + aZP95^2) (X and Y
    Wd-weighted, Z Wb-weighted, the standard asking for 5 min of records);
    ``n_mv_lateral`` = 6 aYP95 is its lateral term only, not N_MV.

    Parameters
    ----------
    acc : array_like, shape (n,)
        Carbody lateral acceleration [m/s^2], at least 5 s long.
    fs : float
        Sample rate [Hz].

    Returns
    -------
    dict
        ``wd_rms_5s`` (list of float): the 5 s Wd RMS values [m/s^2], the
        first including the filter's start transient; ``wd_rms_p95`` (float):
        their 95th percentile aYP95 [m/s^2]; ``n_mv_lateral`` (float):
        6 aYP95 (dimensionless).
    """
    fs = _rate(fs)
    rms = running_rms(wd_filter(acc, fs), fs, EN12299_WINDOW)
    p95 = percentile95(rms)
    return {"wd_rms_5s": [float(v) for v in rms], "wd_rms_p95": p95, "n_mv_lateral": 6.0 * p95}


# ------------------------------------------------------------------ Sperling

def sperling_weighting(f, direction="lateral"):
    """Sperling's frequency weighting F(f).

    Vertical::

        F_v(f) = 0.588 sqrt((1.911 f^2 + (0.25 f^2)^2)
                            / ((1 - 0.277 f^2)^2 + (1.563 f - 0.0368 f^3)^2))

    lateral F_h(f) = 1.25 F_v(f), with f in Hz: the rational weighting used
    in the railway literature for Sperling's ride index. The coefficients
    are those of this project's specification; they were not checked here
    against a primary source.

    Parameters
    ----------
    f : array_like
        Frequencies [Hz].
    direction : {"lateral", "vertical"}

    Returns
    -------
    ndarray, shape of ``f``
        The weighting (dimensionless).
    """
    _direction(direction)
    f = np.asarray(f, dtype=float)
    num = 1.911 * f ** 2 + (0.25 * f ** 2) ** 2
    den = (1 - 0.277 * f ** 2) ** 2 + (1.563 * f - 0.0368 * f ** 3) ** 2
    vertical = 0.588 * np.sqrt(num / den)
    return 1.25 * vertical if direction == "lateral" else vertical


def sperling_wz(acc, fs, direction="lateral", band=SPERLING_BAND):
    """Sperling's ride index Wz of a record, from its spectrum.

    Each line i of the real FFT of the whole record is a sinusoid of
    amplitude a_i [cm/s^2] at f_i [Hz]; with the weighting B of
    :func:`sperling_weighting` its index is Wz_i = (a_i B(f_i))^(3/10), and
    the record's index combines the lines within ``band``:
    Wz = (sum_i Wz_i^10)^(1/10). This is Sperling's 0.896 (a^3 F(f) / f)^(1/10)
    with his tabulated correction factor F replaced by the continuous
    weighting, B^3 = 0.896^10 F / f (within a few % over 1-20 Hz). A
    sinusoid of amplitude A [m/s^2] fitting a whole number of periods into
    the record gives (100 A B(f))^0.3. No window is applied: a component
    that does not fit the record leaks into the neighbouring lines.

    Parameters
    ----------
    acc : array_like, shape (n,)
        Acceleration [m/s^2].
    fs : float
        Sample rate [Hz].
    direction : {"lateral", "vertical"}
    band : (float, float)
        Lowest and highest frequency counted [Hz].

    Returns
    -------
    float
        Wz (dimensionless).
    """
    x = _record(acc)
    fs = _rate(fs)
    _direction(direction)
    try:
        lo, hi = (float(v) for v in band)
    except (TypeError, ValueError):
        raise RailsimInputError(f"band = {band!r}; expected (lowest, highest) frequency in Hz, "
                                "e.g. (0.5, 30)") from None
    if not (0 < lo < hi):
        raise RailsimInputError(f"band = ({lo:g}, {hi:g}) Hz; expected 0 < lowest < highest, e.g. (0.5, 30)")
    if hi >= fs / 2:
        raise RailsimInputError(f"band = ({lo:g}, {hi:g}) Hz reaches the Nyquist frequency {fs / 2:g} Hz "
                                f"(fs = {fs:g} Hz): the lines above it would be missing; sample faster "
                                f"than {2 * hi:g} Hz")
    n = x.size
    spectrum = np.fft.rfft(x)
    freqs = np.fft.rfftfreq(n, d=1 / fs)
    amplitude = 2 * np.abs(spectrum) / n
    if n % 2 == 0:
        amplitude[-1] /= 2  # the Nyquist line is not doubled
    inside = (freqs >= lo) & (freqs <= hi) & (freqs > 0)
    if not np.any(inside):
        raise RailsimInputError(f"no spectral line of the record falls in band = ({lo:g}, {hi:g}) Hz (line "
                                f"spacing {fs / n:g} Hz, Nyquist {fs / 2:g} Hz); give a longer record "
                                "or a wider band")
    a_cm = 100 * amplitude[inside]  # m/s^2 -> cm/s^2
    f_in = freqs[inside]
    total = np.sum((a_cm * sperling_weighting(f_in, direction)) ** 3)  # sum of Wz_i^10
    return float(total ** 0.1)


# ------------------------------------------------------------------ peak and RMS

def peak_and_rms(acc):
    """Peak and RMS of a record.

    Parameters
    ----------
    acc : array_like, shape (n,)
        Acceleration [m/s^2].

    Returns
    -------
    dict
        ``peak``: max |a| [m/s^2]; ``rms``: sqrt(mean(a^2)) [m/s^2].
    """
    x = _record(acc)
    return {"peak": float(np.max(np.abs(x))), "rms": float(np.sqrt(np.mean(x ** 2)))}


# ------------------------------------------------------------------ bogie-frame instability

def instability_limit(bogie_mass):
    """The EN 14363 / UIC 518 limit on the sliding RMS bogie-frame acceleration.

    s_lim = (12 - m / 5) / 2 m/s^2, m the bogie mass in tonnes (UIC 518,
    EN 14363:2005, instability criterion of the simplified method).

    Parameters
    ----------
    bogie_mass : float
        [kg].

    Returns
    -------
    float
        [m/s^2].
    """
    mass = positive(bogie_mass, "bogie_mass", "kg")
    if mass < 100:
        raise RailsimInputError(f"bogie_mass = {mass:g} kg is too light for a bogie; expected the mass in kg "
                                f"(e.g. 2300 for 2.3 t)")
    limit = (12 - mass / 1000 / 5) / 2
    if limit <= 0:
        raise RailsimInputError(f"bogie_mass = {mass:g} kg gives a limit of {limit:g} m/s^2; the criterion "
                                "holds for bogies below 60 t: check the mass (in kg)")
    return limit


def bogie_instability(acc, fs, speed, frequency, bogie_mass, window_length=100.0, step_length=10.0,
                      band_half_width=2.0):
    """The bogie-frame instability criterion of EN 14363 / UIC 518.

    The bogie-frame lateral acceleration is band-passed at ``frequency``
    +- ``band_half_width`` and its RMS taken over ``window_length`` metres
    of track every ``step_length`` metres (the record's distance at
    ``speed``), by the running-safety evaluation's own processing
    (`railsim.acceptance.stability.bandpass`, a zero-phase Butterworth
    band-pass of order 4 on each edge, and ``sliding_rms``, trapezoidal in
    distance), and the largest value compared with the limit
    (12 - m/5)/2 m/s^2, m the bogie mass in tonnes
    (:func:`instability_limit`). The defaults (100 m window, 10 m step,
    +-2 Hz band around the hunting frequency) are those of the criterion in
    UIC 518 and EN 14363:2005 (simplified measuring method). The first and
    last few tenths of a second carry the band pass's end effects.

    Parameters
    ----------
    acc : array_like, shape (n,)
        Bogie-frame lateral acceleration [m/s^2].
    fs : float
        Sample rate [Hz].
    speed : float
        Running speed [m/s].
    frequency : float
        Hunting (instability) frequency [Hz].
    bogie_mass : float
        [kg].
    window_length, step_length : float
        Sliding window and its step along the track [m].
    band_half_width : float
        [Hz].

    Returns
    -------
    dict
        ``sliding_rms`` (list of float) [m/s^2], ``max_sliding_rms`` [m/s^2],
        ``limit`` [m/s^2], ``ok`` (bool: max < limit) and ``band_hz``
        ([lo, hi] of the band pass) [Hz].
    """
    x = _record(acc)
    fs = _rate(fs)
    speed = positive(speed, "speed", "m/s")
    frequency = positive(frequency, "frequency", "Hz")
    half = positive(band_half_width, "band_half_width", "Hz")
    window_length = positive(window_length, "window_length", "m")
    step_length = positive(step_length, "step_length", "m")
    limit = instability_limit(bogie_mass)
    lo, hi = frequency - half, frequency + half
    if lo <= 0:
        raise RailsimInputError(f"frequency = {frequency:g} Hz with band_half_width = {half:g} Hz puts the "
                                f"band's low edge at {lo:g} Hz; expected frequency > band_half_width "
                                "(check the frequency or narrow the band)")
    if hi >= fs / 2:
        raise RailsimInputError(f"the band's high edge {hi:g} Hz is at or above the Nyquist frequency "
                                f"{fs / 2:g} Hz (fs = {fs:g} Hz); sample faster than {2 * hi:g} Hz or "
                                "check the frequency")
    if window_length / speed * fs < 1:
        raise RailsimInputError(f"window_length = {window_length:g} m at {speed:g} m/s lasts less than one "
                                f"sample at {fs:g} Hz; expected a window of 100 m or so")
    distance = np.arange(x.size) * (speed / fs)
    if distance[-1] < window_length:
        raise RailsimInputError(f"the record is {x.size / fs:g} s long, shorter than one window of "
                                f"{window_length:g} m at {speed:g} m/s ({window_length / speed:g} s); give a "
                                "longer record or a shorter window_length")
    from railsim.acceptance.stability import band, bandpass, sliding_rms  # scipy.signal on first use

    _, rms = sliding_rms(distance, bandpass(x, fs, frequency, half), window_length, step_length)
    peak = float(np.max(rms))
    return {"sliding_rms": [float(v) for v in rms], "max_sliding_rms": peak, "limit": limit,
            "ok": bool(peak < limit), "band_hz": list(band(frequency, half))}
