"""Ride comfort and running safety: Wd weighting, EN 12299 statistics, Sperling, bogie instability."""

import math

import numpy as np
import pytest

from railsim.ride.comfort import (UIC518_LIMIT, bogie_instability, lateral_comfort, peak_and_rms, percentile95,
                            running_rms, sperling_weighting, sperling_wz, wd_filter, wd_gain)
from railsim.errors import RailsimInputError

FS = 200.0  # [Hz]


def sine(amplitude, frequency, duration, fs=FS):
    t = np.arange(round(duration * fs)) / fs
    return amplitude * np.sin(2 * np.pi * frequency * t)


def wd_reference(f):
    """ISO 2631-1 Annex A's Wd, written here in the normalised form 1 + s/w3 over 1 + s/(Q4 w4) + (s/w4)^2."""
    w1, w2, w3, w4, q4 = 2 * np.pi * 0.4, 2 * np.pi * 100.0, 2 * np.pi * 2.0, 2 * np.pi * 2.0, 0.63
    s = 2j * np.pi * np.asarray(f, dtype=float)
    high = s ** 2 / (s ** 2 + math.sqrt(2) * w1 * s + w1 ** 2)
    low = w2 ** 2 / (s ** 2 + math.sqrt(2) * w2 * s + w2 ** 2)
    transition = (1 + s / w3) / (1 + s / (q4 * w4) + (s / w4) ** 2)
    return np.abs(high * low * transition)


def steady_amplitude(y, frequency, fs, tail):
    """Amplitude of the sinusoid at ``frequency`` in the last ``tail`` seconds of y (least squares)."""
    t = np.arange(y.size) / fs
    last = t >= t[-1] - tail
    basis = np.column_stack([np.sin(2 * np.pi * frequency * t[last]), np.cos(2 * np.pi * frequency * t[last])])
    coeffs = np.linalg.lstsq(basis, y[last], rcond=None)[0]
    return float(np.hypot(*coeffs))


# ------------------------------------------------------------------ Wd weighting

def test_wd_gain_matches_the_transfer_function():
    f = np.array([0.1, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 50.0])
    # Same filter, written independently (normalised a-v transition): only rounding differs.
    np.testing.assert_allclose(wd_gain(f), wd_reference(f), rtol=1e-10, atol=0)


def test_wd_gain_shape():
    # Wd is flat (0 dB) between about 0.8 and 1.6 Hz, where the band limiting and the transition meet.
    np.testing.assert_allclose(wd_gain([0.8, 1.0, 1.25, 1.6]), 1.0, atol=0.05)
    # Above the 2 Hz transition Wd falls as f4^2 / (f3 f) = 2/f: about 0.25 at 8 Hz and 0.125 at 16 Hz.
    np.testing.assert_allclose(wd_gain([8.0, 16.0]), [0.25, 0.125], rtol=0.02)
    # The 0.4 Hz high pass removes the mean: no gain at 0 Hz.
    assert wd_gain(0.0) == 0.0
    # Array in, array out, same shape.
    assert wd_gain(np.ones((2, 3))).shape == (2, 3)


@pytest.mark.parametrize("fs", [FS, 50.0])
def test_wd_filter_gain_on_sinusoids_equals_wd_gain(fs):
    for f in (0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 20.0):
        y = wd_filter(sine(1.0, f, 60.0, fs), fs)
        # Steady state (the 0.4 Hz high pass has settled after 20 s): the digital filter is Wd within 1 %.
        assert steady_amplitude(y, f, fs, tail=40.0) == pytest.approx(float(wd_gain(f)), rel=0.01), f


def test_wd_filter_keeps_the_length():
    # One output sample per input sample, whatever the internal rate, down to a single sample.
    for n in (1, 2, 999):
        assert wd_filter(np.ones(n), 37.0).shape == (n,)


# ------------------------------------------------------------------ EN 12299 statistics

def test_running_rms_of_a_sinusoid():
    x = sine(0.8, 2.0, 23.7)  # 4 full 5 s windows and a partial one
    rms = running_rms(x, FS, 5.0)
    # floor(n / (window fs)) windows; the partial window at the end is dropped.
    assert rms.shape == (4,)
    # A whole number of periods per window: the RMS of a sinusoid is A / sqrt(2).
    np.testing.assert_allclose(rms, 0.8 / math.sqrt(2), rtol=1e-12)


def test_percentile95():
    # 0..100: the 95th percentile falls on the value 95.
    assert percentile95(np.arange(101)) == 95.0
    # Linear interpolation: position 0.95 * 3 = 2.85 lies between 3 and 4.
    assert percentile95([4.0, 1.0, 3.0, 2.0]) == pytest.approx(3.85, rel=1e-12)


def test_lateral_comfort():
    a, f = 0.5, 1.0
    result = lateral_comfort(sine(a, f, 32.0), FS)
    # The documented keys, no more.
    assert set(result) == {"wd_rms_5s", "wd_rms_p95", "n_mv_lateral"}
    # 32 s of record: six full 5 s windows.
    assert len(result["wd_rms_5s"]) == 6
    # After the start transient each window holds Wd(f) A / sqrt(2).
    np.testing.assert_allclose(result["wd_rms_5s"][1:], float(wd_gain(f)) * a / math.sqrt(2), rtol=1e-3)
    # p95 is the 95th percentile of the 5 s values, and N_MV's lateral term is 6 times it.
    assert result["wd_rms_p95"] == percentile95(result["wd_rms_5s"])
    assert result["n_mv_lateral"] == 6 * result["wd_rms_p95"]


def test_peak_and_rms():
    result = peak_and_rms([1.0, -3.0, 2.0])
    # Peak is the largest magnitude, of either sign.
    assert result["peak"] == 3.0
    # RMS = sqrt((1 + 9 + 4) / 3).
    assert result["rms"] == pytest.approx(math.sqrt(14 / 3), rel=1e-15)


def test_uic518_limit():
    # The paper's carbody lateral acceleration limit [m/s^2].
    assert UIC518_LIMIT == 2.5


# ------------------------------------------------------------------ Sperling

def sperling_closed_form(amplitude, f, direction):
    return (100 * amplitude * float(sperling_weighting(f, direction))) ** 0.3


@pytest.mark.parametrize("amplitude, f, direction", [(0.3, 1.5, "lateral"), (1.2, 6.0, "vertical")])
def test_sperling_wz_of_a_sinusoid(amplitude, f, direction):
    x = sine(amplitude, f, 20.0)  # 30 and 120 whole periods: one spectral line, no leakage
    # A single line: Wz = (100 A B(f))^0.3.
    assert sperling_wz(x, FS, direction) == pytest.approx(sperling_closed_form(amplitude, f, direction), rel=1e-9)


def test_sperling_wz_rises_as_amplitude_to_the_0_3():
    x = sine(0.2, 3.0, 10.0)
    # Wz ~ (A^3)^(1/10): doubling A multiplies Wz by 2^0.3.
    assert sperling_wz(2 * x, FS) / sperling_wz(x, FS) == pytest.approx(2 ** 0.3, rel=1e-12)


def test_sperling_weighting():
    f = np.array([0.5, 2.0, 5.0, 10.0])
    vertical = 0.588 * np.sqrt((1.911 * f ** 2 + (0.25 * f ** 2) ** 2)
                               / ((1 - 0.277 * f ** 2) ** 2 + (1.563 * f - 0.0368 * f ** 3) ** 2))
    # The vertical weighting is the stated rational function.
    np.testing.assert_allclose(sperling_weighting(f, "vertical"), vertical, rtol=1e-14)
    # The lateral weighting is 1.25 times the vertical.
    np.testing.assert_allclose(sperling_weighting(f, "lateral"), 1.25 * vertical, rtol=1e-14)


def test_sperling_band_excludes_lines():
    x = sine(1.0, 40.0, 10.0)
    # A 40 Hz component lies outside the default 0.5-30 Hz band and adds nothing.
    inside = sine(0.1, 2.0, 10.0)
    assert sperling_wz(x + inside, FS) == pytest.approx(sperling_wz(inside, FS), rel=1e-9)


# ------------------------------------------------------------------ bogie-frame instability

BOGIE = dict(fs=FS, speed=50.0, frequency=6.0, bogie_mass=2300.0)  # windows of 100 m / 50 m/s = 2 s


def test_instability_limit():
    result = bogie_instability(sine(1.0, 6.0, 30.0), **BOGIE)
    # (12 - m/5) / 2 with m = 2.3 t.
    assert result["limit"] == pytest.approx((12 - 0.46) / 2, rel=1e-12)
    # The band is the hunting frequency +- 2 Hz.
    assert result["band_hz"] == [4.0, 8.0]
    # 30 s of samples span 30 - 1/fs s: 2 s windows every 10 m / 50 m/s = 0.2 s fit while they start
    # by 28 - 1/fs s, at 0, 0.2, ..., 27.8 s: 140 windows.
    assert len(result["sliding_rms"]) == 140


def test_hunting_above_the_limit_is_flagged():
    rms = 7.0  # above the 5.77 m/s^2 limit
    result = bogie_instability(sine(rms * math.sqrt(2), 6.0, 30.0), **BOGIE)
    # In band the sinusoid passes: the sliding RMS is its RMS (within the band pass's end effects).
    assert result["max_sliding_rms"] == pytest.approx(rms, rel=0.03)
    # Above the limit: not ok.
    assert result["ok"] is False


def test_hunting_below_the_limit_is_not_flagged():
    result = bogie_instability(sine(4.0 * math.sqrt(2), 6.0, 30.0), **BOGIE)
    # RMS 4 m/s^2 < 5.77 m/s^2.
    assert result["ok"] is True
    assert result["max_sliding_rms"] == pytest.approx(4.0, rel=0.03)


def test_out_of_band_acceleration_is_not_flagged():
    result = bogie_instability(sine(50.0, 0.5, 30.0), **BOGIE)
    # 0.5 Hz is far below the 4-8 Hz band: even a 35 m/s^2 RMS is filtered out.
    assert result["ok"] is True
    assert result["max_sliding_rms"] < 0.1 * result["limit"]


# ------------------------------------------------------------------ bad input

@pytest.mark.parametrize("changes, match", [
    (dict(speed=0.0), "speed = 0 m/s"),
    (dict(speed=-10.0), "speed = -10 m/s"),
    (dict(frequency=1.5), "frequency = 1.5 Hz"),
    (dict(bogie_mass=0.0), "bogie_mass = 0 kg"),
    (dict(bogie_mass=-2300.0), "bogie_mass = -2300 kg"),
    (dict(bogie_mass=2.3), "mass in kg"),
    (dict(fs=15.0), "Nyquist"),
])
def test_bogie_instability_bad_input(changes, match):
    # Each bad value is named in the message, with what was expected.
    with pytest.raises(RailsimInputError, match=match):
        bogie_instability(sine(1.0, 6.0, 30.0), **{**BOGIE, **changes})


def test_bogie_instability_record_shorter_than_a_window():
    # 1 s of record, windows of 100 m at 50 m/s = 2 s: the message names both durations.
    with pytest.raises(RailsimInputError, match=r"1 s long.*100 m at 50 m/s \(2 s\)"):
        bogie_instability(sine(1.0, 6.0, 1.0), **BOGIE)


def test_running_rms_record_shorter_than_a_window():
    # 3 s of record against a 5 s window: both durations named.
    with pytest.raises(RailsimInputError, match=r"3 s long.*one window of 5 s"):
        running_rms(np.zeros(600), FS, 5.0)
    # lateral_comfort needs one 5 s window too.
    with pytest.raises(RailsimInputError, match="shorter than one window"):
        lateral_comfort(np.zeros(600), FS)


@pytest.mark.parametrize("call, match", [
    (lambda: wd_filter(np.zeros(10), 0.0), "fs = 0 Hz"),
    (lambda: wd_filter([0.0, float("nan")], FS), r"acc\[1\] = nan"),
    (lambda: wd_filter(np.zeros((2, 5)), FS), r"shape \(2, 5\)"),
    (lambda: percentile95([]), r"shape \(0,\)"),
    (lambda: sperling_weighting(1.0, "diagonal"), "direction = 'diagonal'"),
    (lambda: sperling_wz(np.zeros(10), FS, band=(5.0, 1.0)), r"band = \(5, 1\) Hz"),
    (lambda: sperling_wz(np.zeros(4), FS, band=(0.5, 30.0)), "no spectral line"),
    (lambda: running_rms(np.zeros(10), FS, window=0.0), "window = 0 s"),
    (lambda: bogie_instability(np.zeros(10), FS, 50.0, 6.0, 2300.0, window_length=0.1), "less than one sample"),
])
def test_bad_input(call, match):
    # Bad input is a RailsimInputError that names the value.
    with pytest.raises(RailsimInputError, match=match):
        call()


@pytest.mark.parametrize("direction, table", [
    ("vertical", lambda f: 0.325 * f * f if f < 5.9 else 400 / f ** 2),
    ("lateral", lambda f: 0.8 * f * f if f < 5.4 else 650 / f ** 2),
])
@pytest.mark.parametrize("f", [1.0, 2.0, 5.0, 8.0, 12.0])
def test_sperling_wz_matches_the_tabulated_correction_factor(direction, table, f):
    """Sperling's own form 0.896 (a^3 F / f)^(1/10), F his piecewise table, agrees with the
    continuous weighting within 3 % (measured at most 2.4 %); a factor-1.25 slip would be 7 %."""
    amplitude = 0.5  # [m/s^2]
    tabulated = 0.896 * ((100 * amplitude) ** 3 * table(f) / f) ** 0.1
    assert sperling_closed_form(amplitude, f, direction) == pytest.approx(tabulated, rel=0.03)


def test_sperling_refuses_a_band_past_nyquist():
    """At 50 Hz sampling the lines stop at 25 Hz: Wz over (0.5, 30) Hz would silently miss
    25-30 Hz, so it is refused with the rate needed (60 Hz)."""
    with pytest.raises(RailsimInputError, match="sample faster than 60 Hz"):
        sperling_wz(sine(0.3, 1.5, 10.0, fs=50.0), 50.0)


def test_cli_comfort_refuses_a_rate_too_low_for_its_assessment(run_cli):
    result = run_cli("comfort", "--duration", "8", "--sample-rate", "50")
    assert result.exit_code == 2
    assert "--sample-rate 50 Hz" in result.stderr and "more than 60 Hz" in result.stderr
