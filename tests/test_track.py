"""Track inputs: Eq. 2-4 per wheelset, the spectrum synthesis, measured CSV files, numba = numpy."""

import json
import math

import numba
import numpy as np
import pytest
from scipy.integrate import quad
from scipy.signal import welch

from railsim.errors import RailsimInputError
from railsim.inputs.track import (SPECTRA, BumpTrack, FlatTrack, MeasuredTrack, PeriodicTrack, RandomTrack,
                          alignment_spectrum, cos_sin, make_track, track_deviation, wheelset_deviations)

L_HALF, A_HALF = 8.6, 1.28  # Table 1: l, a [m]
X_WHEELSETS = np.array([L_HALF + A_HALF, L_HALF - A_HALF, -L_HALF + A_HALF, -L_HALF - A_HALF])


def numba_deviation(track, X):
    """track_deviation (numba) at each X, for comparison with track.deviation (numpy)."""
    kind, coeffs, samples = track.arrays()
    return np.array([track_deviation(kind, coeffs, samples, float(x)) for x in np.ravel(X)])


def numba_wheelsets(track, s):
    kind, coeffs, samples = track.arrays()
    offsets = track.offsets(X_WHEELSETS)
    out = np.empty(4)
    wheelset_deviations(kind, coeffs, samples, offsets, float(s), out)
    return out


@pytest.fixture(scope="module")
def erri_low():
    return RandomTrack("erri-low", seed=7, track_length=2000.0)


def write(tmp_path, text, name="track.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


# ------------------------------------------------------------------ periodic and bump (Eq. 2-4)

def test_periodic_matches_eq2_for_each_wheelset():
    eta0, wavelength, v = 0.004, 23.0, 200 / 3.6
    track = PeriodicTrack(amplitude=eta0, wavelength=wavelength)
    for t in np.linspace(0.0, 3.0, 13):
        expected = eta0 * np.cos(2 * np.pi * (v * t + X_WHEELSETS) / wavelength)  # Eq. 2, docs/model.md's x_i
        # Same formula; only the rounding of s + x_i differs (phase error ~1e-14 rad at s ~ 170 m).
        np.testing.assert_allclose(track.wheelset_deviations(v * t, X_WHEELSETS), expected,
                                   rtol=0, atol=1e-12 * eta0)
        np.testing.assert_allclose(numba_wheelsets(track, v * t), expected, rtol=0, atol=1e-12 * eta0)


def test_bump_delays_match_model_md():
    h, delta, s0 = 0.006, 5.0, 12.0
    track = BumpTrack(height=h, length=delta, distance=s0)
    d = (L_HALF + A_HALF) - X_WHEELSETS  # distance of each wheelset behind the leading one
    np.testing.assert_allclose(d, [0, 2 * A_HALF, 2 * L_HALF, 2 * (L_HALF + A_HALF)], atol=1e-12)
    s = np.linspace(0.0, 60.0, 6001)
    arg = s[:, None] - s0 - d[None, :]
    expected = np.where((arg >= 0) & (arg <= delta), h / 2 * (1 - np.cos(2 * np.pi * arg / delta)), 0.0)
    # docs/model.md's formula term by term; differences are rounding only (|eta| <= 6 mm).
    np.testing.assert_allclose(track.wheelset_deviations(s, X_WHEELSETS), expected, rtol=0, atol=1e-15)
    for i in range(4):
        start = s0 + d[i]
        # Peak h half way through the bump, for each wheelset at its own delay (exact up to rounding).
        assert numba_wheelsets(track, start + delta / 2)[i] == pytest.approx(h, abs=1e-15)
        # Nothing just before wheelset i reaches the bump nor just after it has left (exactly 0).
        assert numba_wheelsets(track, start - 1e-6)[i] == 0.0
        assert numba_wheelsets(track, start + delta + 1e-6)[i] == 0.0


def test_flat_track_is_zero():
    track = make_track("none")
    assert np.all(track.wheelset_deviations(np.linspace(0, 100, 11), X_WHEELSETS) == 0.0)  # exact
    assert np.all(numba_wheelsets(track, 42.0) == 0.0)


# ------------------------------------------------------------------ numba and numpy agree

def _tracks(tmp_path):
    x = np.arange(0.0, 50.0, 0.5)
    path = write(tmp_path, "position,deviation\n" + "".join(f"{p},{0.002 * math.sin(p / 3)}\n" for p in x))
    return [FlatTrack(), PeriodicTrack(0.003, 17.0), BumpTrack(0.005, 4.0, 2.0),
            RandomTrack("fra-4", seed=3, track_length=300.0), MeasuredTrack(path, dx=0.3)]


def test_numba_and_numpy_evaluation_agree(tmp_path):
    rng = np.random.default_rng(0)
    for track in _tracks(tmp_path):
        lo, hi = track.extent()
        lo, hi = (max(lo, -100.0), min(hi, 400.0))
        X = np.concatenate([rng.uniform(lo - 5, hi + 5, 2000), [lo, hi, lo - 1e-9, hi + 1e-9]])
        if track.samples.size:
            X = np.concatenate([X, track.coeffs[0] + track.coeffs[1] * np.arange(track.samples.size)])
        scale = max(np.max(np.abs(track.samples), initial=0.0), abs(track.coeffs[0]), 1e-3)
        # The same arithmetic in the same order; only libm and numpy's cos may differ by a few ulp.
        np.testing.assert_allclose(numba_deviation(track, X), track.deviation(X), rtol=0, atol=1e-14 * scale,
                                   err_msg=track.name)


def test_wheelset_deviations_from_an_njit_loop():
    # The integrator's use: wheelset_deviations called inside its own njit time loop.
    @numba.njit
    def run(kind, coeffs, samples, offsets, v, times):
        out = np.empty((times.size, 4))
        for k in range(times.size):
            wheelset_deviations(kind, coeffs, samples, offsets, v * times[k], out[k])
        return out

    track = RandomTrack("erri-high", seed=1, track_length=400.0)
    times = np.linspace(0.0, 5.0, 101)
    got = run(*track.arrays(), track.offsets(X_WHEELSETS), 50.0, times)
    # Same arithmetic as numpy; see above.
    np.testing.assert_allclose(got, track.wheelset_deviations(50.0 * times, X_WHEELSETS),
                               rtol=0, atol=1e-14 * np.max(np.abs(track.samples)))


@pytest.mark.parametrize("scale", [1.0, 1e3, 1e6, 1e9])
def test_cos_sin_is_the_library_cos_and_sin_to_one_ulp(scale):
    # The periodic track's phase in the time loop (a table and Taylor polynomials) against the C
    # library's cos and sin, themselves within an ulp of the exact values: within 2.3e-16, an ulp of
    # 1, where the table and its reduction serve (|theta| < 6.6e6 rad; a 10 s run at 400 km/h on a
    # 0.1 m wavelength reaches 7e4) and beyond, where the library's own are used.
    @numba.njit
    def worst(theta):
        err = 0.0
        for t in theta:
            c, s = cos_sin(t)
            err = max(err, abs(c - math.cos(t)), abs(s - math.sin(t)))
        return err

    theta = np.random.default_rng(3).uniform(-scale, scale, 200_000)
    theta[:64] = np.arange(64) * (2 * math.pi / 64) - 1e-12   # the table's points and their edges
    assert worst(theta) <= 2.3e-16


def test_sampled_tracks_delay_each_wheelset_by_its_distance(erri_low):
    offsets = erri_low.offsets(X_WHEELSETS)
    np.testing.assert_allclose(offsets, X_WHEELSETS - (L_HALF + A_HALF), atol=1e-12)  # the brief's convention
    s = np.linspace(100.0, 900.0, 41)
    eta = erri_low.wheelset_deviations(s, X_WHEELSETS)
    d = -offsets
    for i in range(4):
        # Wheelset i at s + d_i is where the leading wheelset was at s: the same value up to the
        # rounding of s + d_i - d_i (1e-13 m in position, 1e-15 of the rms in value).
        later = erri_low.wheelset_deviations(s + d[i], X_WHEELSETS)[:, i]
        np.testing.assert_allclose(later, eta[:, 0], rtol=0, atol=1e-12 * np.std(erri_low.samples))


# ------------------------------------------------------------------ random: spectra and synthesis

@pytest.mark.parametrize("name", list(SPECTRA))
def test_analytic_band_integral_equals_quad(name):
    spec = alignment_spectrum(name)
    lo, hi = 2 * np.pi / 150.0, 2 * np.pi / 3.0
    reference, error = quad(spec.density, lo, hi, epsabs=0, epsrel=1e-12, limit=200)
    # The partial-fraction antiderivative against adaptive quadrature asked for 1e-12.
    assert spec.variance(lo, hi) == pytest.approx(reference, rel=1e-10)


@pytest.mark.parametrize("name", list(SPECTRA))
def test_synthesised_variance_equals_the_spectrum_integral(name):
    track = RandomTrack(name, seed=11, track_length=1500.0)
    lo, hi = track.omega_band
    target = quad(alignment_spectrum(name).density, lo, hi, epsabs=0, epsrel=1e-12, limit=200)[0]
    samples = track.samples
    # Deterministic amplitudes with random phases on the record's own FFT grid: over the n samples
    # the harmonics are exactly orthogonal, so the mean square is the band integral up to rounding
    # (1e-12) and quad's error (1e-12); 1e-9 leaves room for both.
    assert np.mean(samples ** 2) == pytest.approx(target, rel=1e-9)
    # No zero-frequency harmonic: the mean is 0 up to the rounding of n terms.
    assert abs(np.mean(samples)) < 1e-12 * np.sqrt(target)
    # Between the samples (the track the integrator sees): Catmull-Rom attenuates a wave of >= 12
    # samples per wavelength by < 0.3 %, and the shortest waves hold little variance: within 1 %.
    X = np.linspace(0.0, track.extent()[1], 10 * samples.size)
    assert np.mean(track.deviation(X) ** 2) == pytest.approx(target, rel=0.01)


def test_periodogram_follows_the_spectrum(erri_low):
    track, spec = erri_low, alignment_spectrum("erri-low")
    n, dx = track.samples.size, track.dx
    d_omega = 2 * np.pi / (n * dx)
    omega = np.arange(n // 2 + 1) * d_omega
    psd = dx * np.abs(np.fft.rfft(track.samples)) ** 2 / (np.pi * n)  # one-sided, m^2/(rad/m)
    lo, hi = track.omega_band
    # Nothing outside the band (a harmonic there has amplitude 0; FFT rounding is ~1e-16 of rms^2).
    outside = (omega + d_omega / 2 <= lo) | (omega - d_omega / 2 >= hi)
    assert np.max(psd[outside]) < 1e-20 * np.max(psd)
    # Whole-record periodogram, bin by bin: each bin holds the spectrum's integral over the bin
    # (the synthesis rule), so octave-band means match the spectrum's mean exactly up to rounding.
    edge = 2 * lo
    while 2 * edge <= hi:
        inside = (omega - d_omega / 2 >= edge) & (omega + d_omega / 2 <= 2 * edge)
        a, b = omega[inside][0] - d_omega / 2, omega[inside][-1] + d_omega / 2
        mean_s = quad(spec.density, a, b, epsrel=1e-12)[0] / (b - a)
        assert np.mean(psd[inside]) == pytest.approx(mean_s, rel=1e-8)
        edge *= 2
    # An independent estimator: Welch (Hann, 1024 m segments) over a longer record, in octave bands
    # away from the band edges. Its scatter (~10 averaged segments x >= 20 bins) and Hann leakage on
    # a falling spectrum stayed within a factor 1.13 over 20 seeds: allow 1.25.
    longer = RandomTrack("erri-low", seed=7, track_length=6000.0)
    f, p = welch(longer.samples, fs=1 / longer.dx, nperseg=4096, detrend=False)
    w, s_welch = 2 * np.pi * f, p / (2 * np.pi)  # per cycle/m -> per rad/m
    edge = 2 * lo
    while 2 * edge <= hi:
        band = (w >= edge) & (w < 2 * edge)
        ratio = np.mean(s_welch[band]) / (quad(spec.density, edge, 2 * edge)[0] / edge)
        assert 1 / 1.25 < ratio < 1.25, (edge, ratio)
        edge *= 2


def test_same_seed_same_track_other_seed_other_track():
    a = RandomTrack("erri-high", seed=5, track_length=800.0)
    b = RandomTrack("erri-high", seed=5, track_length=800.0)
    c = RandomTrack("erri-high", seed=6, track_length=800.0)
    assert np.array_equal(a.samples, b.samples)  # the same generator, bit for bit
    assert a == b and a != c
    # Independent phases: the two tracks are uncorrelated up to ~1/sqrt(number of harmonics that
    # matter); 0.5 is far above that scatter and far below the 1 of the same track.
    corr = np.corrcoef(a.samples, c.samples)[0, 1]
    assert abs(corr) < 0.5
    assert np.std(a.samples) == pytest.approx(np.std(c.samples), rel=1e-9)  # same variance (exact rule)


def test_levels_and_classes_are_ordered():
    lo, hi = 2 * np.pi / 150.0, 2 * np.pi / 3.0
    var = {name: spec.variance(lo, hi) for name, spec in SPECTRA.items()}
    # The two ERRI levels share their shape: the variance ratio is the ratio of A (6.125 / 2.119).
    assert var["erri-high"] > var["erri-low"]
    assert var["erri-high"] / var["erri-low"] == pytest.approx(6.125 / 2.119, rel=1e-12)
    # FRA: class 1 the roughest, class 6 the smoothest, every class smoother than the one before.
    fra = [var[f"fra-{c}"] for c in range(1, 7)]
    assert fra[5] < fra[0] and all(x > y for x, y in zip(fra, fra[1:]))
    # The synthesised tracks follow (their variance is the integral; see above).
    assert np.std(RandomTrack("fra-6").samples) < np.std(RandomTrack("fra-1").samples)


def test_cubic_interpolation_between_samples(erri_low):
    samples, dx = erri_low.samples, erri_low.dx
    # Through every sample exactly (t = 0 in the cubic; rounding of (X - x0)/dx only).
    grid = np.arange(samples.size) * dx
    np.testing.assert_allclose(erri_low.deviation(grid), samples, rtol=0, atol=1e-15)
    # Against the exact trigonometric polynomial of the samples (from their FFT) at mid-points:
    # the shortest wave (12 samples) is off by < 0.3 % of its amplitude; the whole track within
    # 0.5 % of its rms.
    n = samples.size
    coeff = np.fft.rfft(samples) * 2 / n
    mid = (np.arange(n - 1) + 0.5)[::7]
    k = np.arange(coeff.size)
    exact = np.real(np.exp(2j * np.pi * np.outer(mid, k) / n) @ coeff)
    err = erri_low.deviation(mid * dx) - exact
    assert np.sqrt(np.mean(err ** 2)) < 0.005 * np.std(samples)
    # Outside the record: 0.
    assert erri_low.deviation(-0.1) == 0.0 and erri_low.deviation(grid[-1] + 0.1) == 0.0


@pytest.mark.parametrize("kwargs, fragment", [
    ({"spectrum": "erri-medium"}, "unknown spectrum 'erri-medium'"),
    ({"spectrum": "fra-7"}, "expected one of erri-low, erri-high, fra-1"),
    ({"spectrum": "erri-low", "band": (150.0, 3.0)}, "expected shortest < longest"),
    ({"spectrum": "erri-low", "band": (0.0, 150.0)}, "expected a length > 0"),
    ({"spectrum": "erri-low", "band": (3.0,)}, "expected (shortest, longest)"),
    ({"spectrum": "erri-low", "dx": 0.5}, "too coarse for the shortest wavelength 3 m"),
    ({"spectrum": "erri-low", "track_length": 100.0}, "shorter than the longest wavelength 150 m"),
    ({"spectrum": "erri-low", "track_length": -1.0}, "track_length = -1 m"),
    ({"spectrum": "erri-low", "seed": -1}, "seed = -1; expected an integer >= 0"),
    ({"spectrum": "erri-low", "seed": 1.5}, "seed = 1.5"),
    ({"spectrum": "erri-low", "dx": math.nan}, "expected a finite number"),
])
def test_random_track_refuses_bad_options(kwargs, fragment):
    with pytest.raises(RailsimInputError) as info:
        RandomTrack(**kwargs)
    assert fragment in str(info.value)


# ------------------------------------------------------------------ analytic tracks: validation

@pytest.mark.parametrize("build, fragment", [
    (lambda: PeriodicTrack(math.nan, 20.0), "amplitude = nan; expected a finite number"),
    (lambda: PeriodicTrack(0.003, 0.0), "wavelength = 0 m; expected a length > 0"),
    (lambda: PeriodicTrack(0.003, -5.0), "wavelength = -5 m"),
    (lambda: PeriodicTrack(5.0, 20.0), "in metres: 5 mm is 0.005"),
    (lambda: PeriodicTrack("3mm", 20.0), "'3mm' is not a number"),
    (lambda: BumpTrack(0.005, -1.0), "length = -1 m; expected a length > 0"),
    (lambda: BumpTrack(0.005, 4.0, -2.0), "distance = -2 m; expected a distance >= 0"),
    (lambda: BumpTrack(math.inf, 4.0), "height = inf"),
])
def test_analytic_tracks_refuse_bad_values(build, fragment):
    with pytest.raises(RailsimInputError) as info:
        build()
    assert fragment in str(info.value)


# ------------------------------------------------------------------ measured CSV files

def test_measured_csv_round_trips(tmp_path):
    x = np.arange(10.0, 210.0, 0.5)
    eta = 0.003 * np.sin(2 * np.pi * x / 25.0)
    lines = ["# recorded 2024, left rail alignment", "position_m, deviation_m"]
    lines += [f"{float(p)!r}, {float(e)!r}" for p, e in zip(x, eta)]
    path = write(tmp_path, "\n".join(lines) + "\n\n")
    track = MeasuredTrack(path)
    # Default step = the file's spacing: the samples are the file's values (repr round-trips floats).
    assert track.dx == 0.5 and track.n_points == x.size
    np.testing.assert_array_equal(track.samples, eta)
    assert track.extent() == (10.0, x[-1])
    # Between the points the cubic follows the sine: at 50 points per wavelength its O((omega h)^3)
    # error is ~1e-4 of the amplitude, largest in the two end intervals (extrapolated end point).
    X = np.linspace(10.0, x[-1], 3001)
    np.testing.assert_allclose(track.deviation(X), 0.003 * np.sin(2 * np.pi * X / 25.0), rtol=0,
                               atol=5e-4 * 0.003)
    # Resampled to another step by linear interpolation: within the linear error h^2/8 |eta''| = 1e-5 m
    # at h = 0.5 m, far below the 3 mm amplitude.
    # The grid starts at the first position and stops at the last whole step (209.4 m of 209.5 m).
    fine = MeasuredTrack(path, dx=0.2)
    assert fine.dx == 0.2 and fine.samples.size == 998
    assert fine.extent() == (10.0, pytest.approx(209.4, abs=1e-9))
    X = X[X <= fine.extent()[1]]
    np.testing.assert_allclose(fine.deviation(X), 0.003 * np.sin(2 * np.pi * X / 25.0), rtol=0, atol=2e-5)
    # The first point is at X = s for the leading wheelset; metadata is JSON-ready.
    info = json.loads(json.dumps(track.describe()))
    assert info["kind"] == "file" and info["n_points"] == x.size and info["path"] == str(path)


@pytest.mark.parametrize("text", ["0;0.001\n1;0.002\n2;0.001\n3;0.0\n", "0 0.001\n1\t0.002\n2 0.001\n3 0\n"])
def test_measured_csv_other_separators(tmp_path, text):
    track = MeasuredTrack(write(tmp_path, text))
    np.testing.assert_array_equal(track.samples, [0.001, 0.002, 0.001, 0.0])  # exact values read


GOOD = [f"{i * 0.25},{0.001 * (i % 5)}" for i in range(40)]


def _with(index, line):
    rows = list(GOOD)
    rows[index] = line
    return "position,deviation\n" + "\n".join(rows) + "\n"


@pytest.mark.parametrize("text, fragments", [
    ("", ["has 0 data points; expected at least 4"]),
    ("position,deviation\n0,0\n1,0.001\n2,0\n", ["has 3 data points; expected at least 4"]),
    (_with(10, "2.5,abc"), ["line 12", "'2.5,abc' is not numeric"]),
    (_with(10, "2.5,0.001,7"), ["line 12", "3 columns", "expected 2"]),
    (_with(10, "2.5"), ["line 12", "1 column in '2.5'", "expected 2"]),
    (_with(10, "2.5,nan"), ["line 12", "lateral deviation is nan", "expected a finite number"]),
    (_with(10, "inf,0.001"), ["line 12", "position is inf"]),
    (_with(10, "1.0,0.001"), ["line 12", "position 1 m comes after 2.25 m (line 11)", "sort the file"]),
    (_with(10, "2.25,0.001"), ["line 12", "position 2.25 m repeats line 11", "duplicate"]),
    (_with(10, "2.5,3.2"), ["line 12", "lateral deviation 3.2 m", "divided by 1000"]),
])
def test_measured_csv_refused_with_the_right_message(tmp_path, text, fragments):
    with pytest.raises(RailsimInputError) as info:
        MeasuredTrack(write(tmp_path, text))
    for fragment in fragments:
        assert fragment in str(info.value), str(info.value)


def test_measured_csv_gap_is_located(tmp_path):
    positions = list(np.arange(0.0, 10.0, 0.25)) + list(np.arange(20.0, 30.0, 0.25))
    path = write(tmp_path, "".join(f"{p},0.001\n" for p in positions))
    with pytest.raises(RailsimInputError) as info:
        MeasuredTrack(path)
    message = str(info.value)
    # Where: between the last point before and the first after, with their lines, and the rule.
    assert "gap of 10.25 m between 9.75 m (line 40) and 20 m (line 41)" in message
    assert "10 x the median spacing 0.25 m" in message


def test_measured_csv_unreadable(tmp_path):
    cases = {tmp_path / "missing.csv": "does not exist",
             tmp_path: "is a directory"}
    binary = tmp_path / "binary.csv"
    binary.write_bytes(b"\xff\xfe\x00\x81garbage\x00")
    cases[binary] = "not a text file"
    for path, fragment in cases.items():
        with pytest.raises(RailsimInputError) as info:
            MeasuredTrack(path)
        assert fragment in str(info.value) and str(path) in str(info.value)


def test_measured_csv_refuses_a_too_coarse_step(tmp_path):
    path = write(tmp_path, "0,0\n1,0.001\n2,0\n3,0.001\n")
    with pytest.raises(RailsimInputError) as info:
        MeasuredTrack(path, dx=2.0)
    assert "leaves 2 samples" in str(info.value) and "expected dx <= 1 m" in str(info.value)


# ------------------------------------------------------------------ the factory (CLI)

def test_make_track_builds_each_kind(tmp_path):
    path = write(tmp_path, "0,0\n1,0.001\n2,0\n3,0.001\n")
    assert isinstance(make_track("periodic", amplitude=0.003, wavelength=20.0, spectrum=None), PeriodicTrack)
    assert make_track("bump", height=0.005, length=4.0).distance == 0.0  # the default s0
    random = make_track("psd", spectrum="fra-5", seed=2, band="5,100", track_length=500.0, dx=0.5)
    assert random.band == (5.0, 100.0) and random.seed == 2
    assert isinstance(make_track("file", path=str(path)), MeasuredTrack)
    tracks = (make_track("none"), make_track("periodic", amplitude=0.003, wavelength=20.0),
              make_track("bump", height=0.005, length=4.0), random, make_track("file", path=path))
    for track in tracks:
        assert json.loads(json.dumps(track.describe()))["kind"] == track.name  # JSON-ready metadata


@pytest.mark.parametrize("kind, options, fragments", [
    ("sine", {}, ["unknown track kind 'sine'", "none, periodic, bump, psd, file"]),
    ("periodic", {"amplitude": 0.003, "wavelenght": 20.0}, ["unknown track option 'wavelenght'",
                                                            "did you mean wavelength"]),
    ("bump", {"height": 0.005, "length": 4.0, "wavelength": 3.0},
     ["option 'wavelength' does not apply to a bump track", "height, length, distance"]),
    ("periodic", {"amplitude": 0.003}, ["needs amplitude (m) and wavelength (m)", "missing wavelength"]),
    ("psd", {}, ["needs spectrum", "missing spectrum"]),
    ("file", {"dx": 0.25}, ["needs path", "missing path"]),
    ("psd", {"spectrum": "erri-low", "band": "3-150"}, ["band = '3-150'", "e.g. '3,150'"]),
])
def test_make_track_refuses_bad_requests(kind, options, fragments):
    with pytest.raises(RailsimInputError) as info:
        make_track(kind, **options)
    for fragment in fragments:
        assert fragment in str(info.value), str(info.value)


# ------------------------------------------------------------------ bad lines are quoted short


@pytest.mark.parametrize("bad", ["2.5," + "x" * 900, "2.5," + "1" * 500 + ",7"])
def test_a_long_malformed_line_is_quoted_short(tmp_path, bad):
    """A malformed line under the length limit is named by its start only: the message stays a
    line long, whatever the line's length."""
    with pytest.raises(RailsimInputError) as info:
        MeasuredTrack(write(tmp_path, _with(10, bad)))
    message = str(info.value)
    assert "line 12" in message and repr(bad[:40]) in message and f"({len(bad)} characters)" in message
    assert len(message) < 300, len(message)


def test_a_huge_line_is_refused_unread(tmp_path):
    """A 20 MB line (a file without line breaks, a binary dump) is refused after its first
    MAX_LINE_CHARS characters, with a message of a line."""
    path = tmp_path / "huge.csv"
    with open(path, "w") as handle:
        handle.write("position,deviation\n0,0\n")
        handle.write("1," + "0" * 20_000_000 + "\n2,0\n3,0\n")
    with pytest.raises(RailsimInputError) as info:
        MeasuredTrack(path)
    message = str(info.value)
    assert "line 3" in message and "longer than 1000 characters" in message
    assert len(message) < 300, len(message)


# ------------------------------------------------------------------ a run must stay on the record


@pytest.mark.parametrize("kind", ["file", "psd"])
def test_run_past_the_end_of_a_sampled_track_is_refused(tmp_path, kind):
    """A 200 m record and a 10 s run at 150 km/h: the leading wheelset would reach
    41.667 m/s x 10 s = 416.667 m, past the record's end, where the track would silently be
    perfect. Refused with both lengths; a 4 s run (166.7 m) stays on the record and runs."""
    from railsim.parameters import load_parameter_set
    from railsim.time.simulate import SimulationOptions, simulate

    x = np.arange(0.0, 200.5, 0.5)
    if kind == "file":
        track = MeasuredTrack(write(tmp_path, "x,eta\n" + "\n".join(f"{p},{0.002 * np.sin(p / 3)}" for p in x)))
    else:
        track = RandomTrack("erri-low", seed=1, track_length=200.0)
    assert track.extent()[1] == pytest.approx(200.0, abs=0.25)
    params = load_parameter_set()
    with pytest.raises(RailsimInputError) as info:
        simulate(params, SimulationOptions(speed=150 / 3.6, duration=10.0), track)
    message = str(info.value)
    assert "416.667 m" in message and f"{track.extent()[1]:g} m" in message
    assert simulate(params, SimulationOptions(speed=150 / 3.6, duration=4.0, sample_rate=50), track).success


def test_analytic_tracks_have_no_end():
    """A bump is 0 off it by definition and a periodic track never ends: no run is refused."""
    for track in (BumpTrack(height=0.005, length=10.0), PeriodicTrack(amplitude=0.003, wavelength=20.0),
                  FlatTrack()):
        assert track.check_run_length(1e6) is None
