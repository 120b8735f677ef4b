"""The stability criterion on straight track: sliding rms of band-passed sum Y and bogie-frame acceleration.

EN 14363's criterion as its public descriptions give it: each wheelset's sum Y, band-pass
filtered about the hunting frequency f0 (f0 - 2 Hz to f0 + 2 Hz), its rms over 100 m of track
every 10 m, against half of Prud'homme's limit (the normal method); the simplified method holds
the rms of the bogie frame's lateral acceleration, band-passed the same way, to half of
(12 - m/5) m/s^2. The band-pass is a Butterworth filter of order 4 (each edge), run forward and
backward (zero phase, as the forces' low-pass in `railsim.acceptance.statistics`), over each straight
stretch on its own, so that a curve's quasi-static forces do not ring into it. f0 is the peak of
the sum of the wheelsets' sum Y spectra on the straight track, unless given.
"""

import numpy as np
from scipy import signal

from railsim.acceptance.statistics import ORDER, at, integral

WINDOW = 100.0  # the sliding rms's length [m]
STEP = 10.0  # between its windows [m]
HALF_BAND = 2.0  # the band-pass: f0 -/+ this [Hz]
LOWEST_EDGE = 0.2  # the band's lower edge is at least this [Hz] (f0 below 2.2 Hz)
SEARCH = (0.5, 15.0)  # where the spectrum's peak is sought [Hz]
RESOLUTION = 0.01  # of the zero-padded spectrum [Hz]
QUIET = 1.0  # sum Y whose rms about its mean is below this [N] has no oscillation to find f0 in


def straight_stretches(s, curvature):
    """The stretches of straight track at least `WINDOW` long, and the length of the longest.

    Parameters
    ----------
    s : ndarray, shape (k,)
        Distance [m].
    curvature : dict of str to ndarray, shape (k,)
        The designed curvature under each body [1/m]; empty: the whole run is straight.

    Returns
    -------
    list of slice, float
    """
    straight = np.ones(s.size, bool)
    for kappa in curvature.values():
        straight &= kappa == 0.0
    edges = np.flatnonzero(np.diff(np.concatenate([[0], straight.astype(np.int8), [0]])))
    stretches = [slice(a, b) for a, b in zip(edges[0::2], edges[1::2]) if b - a >= 2]
    lengths = [s[part][-1] - s[part][0] for part in stretches]
    return [p for p, n in zip(stretches, lengths) if n >= WINDOW], max(lengths, default=0.0)


def hunting_frequency(values, sample_rate):
    """The frequency of the peak of the summed spectra of ``values`` (shape (k, n)) in `SEARCH` [Hz];
    None where they carry no oscillation (rms about the mean below `QUIET`)."""
    centred = values - values.mean(axis=0)
    if np.sqrt(np.mean(centred ** 2)) < QUIET:
        return None
    nfft = max(int(2 ** np.ceil(np.log2(sample_rate / RESOLUTION))), values.shape[0])
    freqs, power = signal.periodogram(centred, fs=sample_rate, nfft=nfft, axis=0, detrend="linear")
    power = power.reshape(power.shape[0], -1).sum(axis=1)
    inside = (freqs >= SEARCH[0]) & (freqs <= min(SEARCH[1], 0.45 * sample_rate))
    return float(freqs[inside][np.argmax(power[inside])])


def band(f0, half=HALF_BAND):
    """The band-pass's edges (f0 - half, f0 + half) [Hz], the lower one at least `LOWEST_EDGE`."""
    return max(f0 - half, LOWEST_EDGE), f0 + half


def bandpass(values, sample_rate, f0, half=HALF_BAND):
    """``values`` (shape (k, ...)) band-pass filtered about f0 [Hz] along axis 0, zero phase.

    A Butterworth band-pass of order `ORDER` on each edge (`band`, ``half`` [Hz] either side of
    f0), forward and backward, the ends extended by three periods of the lower edge (odd
    extension) so that the filter has rung in before the signal starts.
    """
    edges = band(f0, half)
    sos = signal.butter(ORDER, edges, btype="bandpass", fs=sample_rate, output="sos")
    padlen = min(values.shape[0] - 1, int(np.ceil(3 * sample_rate / edges[0])))
    return signal.sosfiltfilt(sos, values, axis=0, padlen=padlen)


def sliding_rms(s, values, window=WINDOW, step=STEP):
    """The rms of ``values`` (shape (k, ...)) over windows of ``window`` metres, one every ``step``.

    Each is sqrt(integral of values^2 over the window / window), trapezoidal in s; the first
    window starts at s[0].

    Returns
    -------
    starts : ndarray, shape (w,)
        Each window's start [m].
    rms : ndarray, shape (w, ...)
    """
    count = int(np.floor((s[-1] - s[0] - window) / step + 1e-9)) + 1
    starts = s[0] + step * np.arange(max(count, 0))
    running = integral(s, values ** 2)
    energy = at(s, running, starts + window) - at(s, running, starts)
    return starts, np.sqrt(np.maximum(energy, 0.0) / window)
