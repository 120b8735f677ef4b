"""Track inputs: the lateral alignment deviation eta under each wheelset (paper Eq. 2-4).

Every track is a deviation profile eta(X) [m] of the position X [m] along the
track, and one offset per wheelset such that wheelset i sees

    eta_i(t) = deviation(s(t) + offsets[i]),

with s(t) the travelled distance (s = v t at constant speed). The offsets come
from the wheelsets' positions x_i along the car, leading wheelset first (the
generated model's ``wheelset_positions``, ``railsim.layout.wheelset_positions``;
x_i = l+a, l-a, -l+a, -l-a for Table 1's car, docs/model.md).

=========  ===================================================  =====================
kind       profile eta(X)                                       offsets[i]
=========  ===================================================  =====================
none       0                                                    0
periodic   eta0 cos(2 pi X / L)              (Eq. 2)            x_i
bump       (h/2)(1 - cos(2 pi X / Delta)) on [0, Delta], else 0 -s0 - d_i,
           (Eq. 3-4 as docs/model.md reads them)                     d_i = x_1 - x_i
psd        random, from an alignment spectrum, sampled          x_i - x_1
file       measured, from a CSV file, resampled                 x_i - x_1
=========  ===================================================  =====================

For the random and measured tracks the leading wheelset is at X = s and the
others meet the same point later. Those two are sampled on a uniform grid
and interpolated with a cubic (Catmull-Rom) between the samples; outside the
sampled range their deviation is 0, so a run should start with every
wheelset on the record (``extent``) to avoid a step at the start. A run that
would take the leading wheelset past the record's end is refused
(``check_run_length``): the track would silently turn perfect there.

The time integrator runs inside numba: it gets ``kind``, ``coeffs`` and
``samples`` (plain float64 arrays, see ``arrays()``) and ``offsets(positions)``,
and calls ``wheelset_inputs`` with the wheelsets' ``placement`` (once a run), which also carries the
designed track's rows (``railsim.inputs.geometry``).
"""

import difflib
import math
from dataclasses import dataclass, field
from typing import ClassVar

import numba
import numpy as np

import railsim.numba_cache  # noqa: F401  (before the kernels: caches them by source digest)
from railsim import checks
from railsim.errors import RailsimInputError

TRACK_NONE = 0
TRACK_PERIODIC = 1
TRACK_BUMP = 2
TRACK_RANDOM = 3
TRACK_MEASURED = 4

MAX_DEVIATION = 0.1  # [m] no alignment deviation is larger; a bigger value is a unit mistake (mm for m)
DEFAULT_BAND = (3.0, 150.0)  # [m] wavelengths, EN 13848-1 ranges D1-D3 (see RandomTrack)
DEFAULT_TRACK_LENGTH = 1000.0  # [m]
DEFAULT_DX = 0.25  # [m] the usual sampling step of track recording cars
MIN_SAMPLES_PER_WAVELENGTH = 8  # cubic interpolation within 1 % on the shortest wave
MAX_SAMPLES = 10_000_000
GAP_FACTOR = 10.0  # a spacing above this many median spacings is a gap in a measured record
MIN_POINTS = 4


# --------------------------------------------------------------------------------------------
# Evaluation (numba): the integrator calls these from its own njit time loop.
# --------------------------------------------------------------------------------------------

@numba.njit(cache=True)
def _sampled(x0, dx, samples, X):
    """Catmull-Rom cubic through uniform samples; ends by quadratic extrapolation; 0 outside."""
    n = samples.shape[0]
    u = (X - x0) / dx
    if not (u >= 0.0 and u <= n - 1):
        return 0.0
    i = int(math.floor(u))
    if i > n - 2:
        i = n - 2
    t = u - i
    y1 = samples[i]
    y2 = samples[i + 1]
    if i >= 1:
        y0 = samples[i - 1]
    else:
        y0 = 3.0 * samples[0] - 3.0 * samples[1] + samples[2]
    if i + 2 <= n - 1:
        y3 = samples[i + 2]
    else:
        y3 = 3.0 * samples[n - 1] - 3.0 * samples[n - 2] + samples[n - 3]
    return 0.5 * (2.0 * y1 + (y2 - y0) * t + (2.0 * y0 - 5.0 * y1 + 4.0 * y2 - y3) * t * t
                  + (3.0 * y1 - y0 - 3.0 * y2 + y3) * t * t * t)


@numba.njit(cache=True, inline="always")
def track_deviation(kind, coeffs, samples, X):
    """The track's lateral deviation eta [m] at one position X [m].

    Parameters
    ----------
    kind : int
        ``TRACK_NONE``, ``TRACK_PERIODIC``, ``TRACK_BUMP``, ``TRACK_RANDOM`` or ``TRACK_MEASURED``.
    coeffs : ndarray of float64, shape (2,)
        periodic: [eta0 m, L m]; bump: [h m, Delta m]; random, measured: [x0 m, dx m]
        (first sample's position and the sampling step); none: unused.
    samples : ndarray of float64, shape (n,)
        Deviations [m] at x0 + k dx for the sampled kinds (n >= 4); may be empty otherwise.
    X : float
        Position along the track [m].

    Returns
    -------
    float
        eta(X) [m]; 0 outside a bump or outside the sampled range.
    """
    if kind == TRACK_PERIODIC:
        return coeffs[0] * math.cos(2.0 * math.pi * X / coeffs[1])
    if kind == TRACK_BUMP:
        if X >= 0.0 and X <= coeffs[1]:
            return 0.5 * coeffs[0] * (1.0 - math.cos(2.0 * math.pi * X / coeffs[1]))
        return 0.0
    if kind == TRACK_RANDOM or kind == TRACK_MEASURED:
        return _sampled(coeffs[0], coeffs[1], samples, X)
    return 0.0


# cos_sin: cos and sin at the nearest of PHASE_POINTS phases k DELTA (a table) turned by the rest
# |r| <= DELTA / 2 = 0.049 rad, whose cos and sin are Taylor polynomials (to r^8 and r^7: the first
# terms left out, r^10 / 10! and r^9 / 9!, are below 5e-18). 2 pi / PHASE_POINTS = DELTA_HI + DELTA_LO
# to about 1e-27 rad, DELTA_HI with 27 significant bits, so k DELTA_HI is exact for |k| < 2^26 (|theta|
# < PHASE_LIMIT; beyond, the library's cos and sin).
PHASE_POINTS = 64
DELTA = 2.0 * math.pi / PHASE_POINTS
DELTA_HI = math.ldexp(math.floor(math.ldexp(DELTA, 30)), -30)
PI_LO = 1.2246467991473532e-16  # pi - math.pi: the bits of pi beyond the double
DELTA_LO = (2.0 * math.pi - PHASE_POINTS * DELTA_HI + 2.0 * PI_LO) / PHASE_POINTS
PHASE_LIMIT = 2.0 ** 26 * DELTA_HI
PER_DELTA = PHASE_POINTS / (2.0 * math.pi)
SIN_TAYLOR = (-1.0 / 6.0, 1.0 / 120.0, -1.0 / 5040.0)  # of r^3, r^5, r^7
COS_TAYLOR = (-0.5, 1.0 / 24.0, -1.0 / 720.0, 1.0 / 40320.0)  # of r^2, r^4, r^6, r^8


def _phase_table():
    """cos and sin of 2 pi k / PHASE_POINTS, shape (PHASE_POINTS, 2): the library's at the nearest double
    a_k, turned by the rest e_k (a first-order term: e_k is below 1e-15 rad)."""
    table = np.empty((PHASE_POINTS, 2))
    for k in range(PHASE_POINTS):
        a = k * DELTA_HI + k * DELTA_LO
        e = (k * DELTA_HI - a) + k * DELTA_LO
        table[k] = math.cos(a) - math.sin(a) * e, math.sin(a) + math.cos(a) * e
    return table


PHASE_TABLE = _phase_table()


@numba.njit(cache=True, inline="always")
def cos_sin(theta):
    """(cos theta, sin theta) within an ulp of the C library's, for theta [rad] in any range (the
    table and polynomials above: 16 ns against the library's 79 in an njit loop)."""
    if not abs(theta) < PHASE_LIMIT:
        return math.cos(theta), math.sin(theta)
    k = np.floor(theta * PER_DELTA + 0.5)  # a float (math.floor gives an int)
    r = (theta - k * DELTA_HI) - k * DELTA_LO
    # The polynomials in r^2 by pairs of terms (Estrin's scheme): a shorter chain than Horner's.
    r2 = r * r
    r4 = r2 * r2
    sin_r = r + r * r2 * ((SIN_TAYLOR[0] + r2 * SIN_TAYLOR[1]) + r4 * SIN_TAYLOR[2])
    cos_r = 1.0 + r2 * ((COS_TAYLOR[0] + r2 * COS_TAYLOR[1]) + r4 * (COS_TAYLOR[2] + r2 * COS_TAYLOR[3]))
    i = int(k) & (PHASE_POINTS - 1)
    c, s = PHASE_TABLE[i, 0], PHASE_TABLE[i, 1]
    return c * cos_r - s * sin_r, s * cos_r + c * sin_r


@numba.njit(cache=True)
def placement(kind, coeffs, offsets, design):
    """Each wheelset's place on the track for ``wheelset_inputs``, shape (w + d, 4): its offset [m]
    and, on the periodic track, cos and sin of its phase 2 pi offset / L and the wavenumber
    2 pi / L [rad/m] (0 otherwise); then the d rows of the designed track's ``design``
    (``railsim.inputs.geometry.design_rows``, in the first three columns; none on straight track)."""
    out = np.zeros((offsets.size + design.shape[0], 4))
    for r in range(design.shape[0]):
        for c in range(3):
            out[offsets.size + r, c] = design[r, c]
    for i in range(offsets.size):
        out[i, 0] = offsets[i]
        if kind == TRACK_PERIODIC:
            phase = 2.0 * math.pi * offsets[i] / coeffs[1]
            out[i, 1] = math.cos(phase)
            out[i, 2] = math.sin(phase)
            out[i, 3] = 2.0 * math.pi / coeffs[1]
    return out


@numba.njit(cache=True, inline="always")
def wheelset_inputs(kind, coeffs, samples, places, s, indices, u):
    """u[indices[i]] = eta(s + offset_i) for each wheelset i (``places`` from ``placement``).

    On the periodic track the wheelsets' cosines come from one cosine and sine at s by the
    angle-sum formula (``cos_sin`` once for any number of wheelsets, not the library's cos each).
    """
    if kind == TRACK_PERIODIC:
        c, sn = cos_sin(s * places[0, 3])
        c, sn = coeffs[0] * c, coeffs[0] * sn
        for i in range(indices.size):
            u[indices[i]] = c * places[i, 1] - sn * places[i, 2]
    else:
        for i in range(indices.size):
            u[indices[i]] = track_deviation(kind, coeffs, samples, s + places[i, 0])


@numba.njit(cache=True)
def wheelset_deviations(kind, coeffs, samples, offsets, s, out):
    """Fill ``out[0:w]`` with eta_i = eta(s + offsets[i]) for the w wheelsets, as the integrator
    computes them (``placement``, then ``wheelset_inputs`` at every evaluation).

    Parameters
    ----------
    kind, coeffs, samples
        As for ``track_deviation``.
    offsets : ndarray of float64, shape (w,)
        From the track's ``offsets(positions)`` [m].
    s : float
        Distance travelled [m] (s = v t at constant speed).
    out : ndarray of float64, shape (>= w,)
        Receives the deviations [m].
    """
    wheelset_inputs(kind, coeffs, samples, placement(kind, coeffs, offsets, np.zeros((0, 3))), s,
                    np.arange(offsets.size), out)


def _sampled_numpy(x0, dx, samples, X):
    """``_sampled`` vectorised, the same arithmetic in the same order."""
    X = np.asarray(X, dtype=float)
    n = samples.shape[0]
    u = (X - x0) / dx
    inside = (u >= 0.0) & (u <= n - 1)
    uu = np.where(inside, u, 0.0)
    i = np.minimum(np.floor(uu).astype(np.int64), n - 2)
    t = uu - i
    y1, y2 = samples[i], samples[i + 1]
    y0 = np.where(i >= 1, samples[np.maximum(i - 1, 0)], 3.0 * samples[0] - 3.0 * samples[1] + samples[2])
    y3 = np.where(i + 2 <= n - 1, samples[np.minimum(i + 2, n - 1)],
                  3.0 * samples[n - 1] - 3.0 * samples[n - 2] + samples[n - 3])
    value = 0.5 * (2.0 * y1 + (y2 - y0) * t + (2.0 * y0 - 5.0 * y1 + 4.0 * y2 - y3) * t * t
                   + (3.0 * y1 - y0 - 3.0 * y2 + y3) * t * t * t)
    return np.where(inside, value, 0.0)


# --------------------------------------------------------------------------------------------
# Input checks
# --------------------------------------------------------------------------------------------

def _length(where, name, value):
    return checks.positive(value, name, "m", where, kind="a length")


def _deviation(where, name, value):
    value = checks.number(value, name, "m", where)
    if abs(value) > MAX_DEVIATION:
        raise RailsimInputError(f"{where}: {name} = {value:g} m; expected |{name}| <= {MAX_DEVIATION:g} m "
                                f"(deviations are in metres: 5 mm is 0.005)")
    return value


def _wheelset_positions(positions):
    """The wheelsets' positions x_i along the car [m] as a float array (w,), leading first.

    Raises
    ------
    RailsimInputError
        Unless a non-empty 1-D array of finite numbers whose first (the leading wheelset) is the
        largest.
    """
    x = np.asarray(positions, dtype=float)
    if x.ndim != 1 or x.size == 0 or not np.all(np.isfinite(x)):
        raise RailsimInputError(f"track offsets: wheelset positions {positions!r}; expected a non-empty "
                                "list of finite positions along the car [m], leading wheelset first")
    if x[0] < x.max():
        raise RailsimInputError(f"track offsets: wheelset positions {x.tolist()} m; expected the leading "
                                "wheelset (the largest x) first")
    return x


class _Track:
    """What every track has: evaluation in Python and the arrays for numba."""

    kind: ClassVar[int]
    name: ClassVar[str]

    def arrays(self):
        """``(kind, coeffs, samples)``: the arguments of ``track_deviation``."""
        return self.kind, self.coeffs, self.samples

    def deviation(self, X):
        """eta(X) [m], vectorised; the same values as ``track_deviation``.

        Parameters
        ----------
        X : float or array_like
            Positions along the track [m].

        Returns
        -------
        float or ndarray, shape of X
        """
        value = self._profile(np.asarray(X, dtype=float))
        return float(value) if np.ndim(value) == 0 else value

    def wheelset_deviations(self, s, positions):
        """eta_i(s) [m] for the w wheelsets, shape ``np.shape(s) + (w,)``.

        Parameters
        ----------
        s : float or array_like
            Distance travelled [m].
        positions : array_like, shape (w,)
            The wheelsets' x along the car [m], leading first (``railsim.layout.wheelset_positions``).
        """
        s = np.asarray(s, dtype=float)
        return self._profile(s[..., None] + self.offsets(positions))

    def extent(self):
        """(first, last) position [m] where the profile is defined (infinite for periodic)."""
        return (-math.inf, math.inf)

    def check_run_length(self, distance):
        """Raise RailsimInputError if a run of ``distance`` [m] leaves the track's record.

        The analytic tracks are defined everywhere (a bump is 0 off it by definition). The
        leading wheelset reaches the end first, so where the others sit does not matter.
        """


# --------------------------------------------------------------------------------------------
# Analytic tracks
# --------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class FlatTrack(_Track):
    """An ideal straight track: eta = 0 under every wheelset."""

    kind: ClassVar[int] = TRACK_NONE
    name: ClassVar[str] = "none"
    coeffs: np.ndarray = field(init=False, repr=False, compare=False)
    samples: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        object.__setattr__(self, "coeffs", np.zeros(2))
        object.__setattr__(self, "samples", np.zeros(0))

    def offsets(self, positions):
        """Shape (w,), all 0 [m], for the wheelsets at ``positions`` (leading first) [m]."""
        return np.zeros(_wheelset_positions(positions).size)

    def _profile(self, X):
        return np.zeros_like(X)

    def describe(self):
        """JSON-ready description for result metadata."""
        return {"kind": self.name}


@dataclass(frozen=True)
class PeriodicTrack(_Track):
    """Periodic alignment (paper Eq. 2): eta_i(t) = eta0 cos(2 pi (v t + x_i) / L).

    Parameters
    ----------
    amplitude : float
        eta0 [m], |eta0| <= 0.1 m.
    wavelength : float
        L [m], > 0.
    """

    kind: ClassVar[int] = TRACK_PERIODIC
    name: ClassVar[str] = "periodic"
    amplitude: float
    wavelength: float
    coeffs: np.ndarray = field(init=False, repr=False, compare=False)
    samples: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        where = "periodic track"
        object.__setattr__(self, "amplitude", _deviation(where, "amplitude", self.amplitude))
        object.__setattr__(self, "wavelength", _length(where, "wavelength", self.wavelength))
        object.__setattr__(self, "coeffs", np.array([self.amplitude, self.wavelength]))
        object.__setattr__(self, "samples", np.zeros(0))

    def offsets(self, positions):
        """x_i [m], shape (w,): the wheelsets' ``positions`` along the car (leading first), Eq. 2."""
        return _wheelset_positions(positions).copy()

    def _profile(self, X):
        return self.amplitude * np.cos(2.0 * np.pi * X / self.wavelength)

    def describe(self):
        """JSON-ready description for result metadata."""
        return {"kind": self.name, "equation": "eta_i = eta0 cos(2 pi (v t + x_i) / L) (Eq. 2)",
                "amplitude_m": self.amplitude, "wavelength_m": self.wavelength}


@dataclass(frozen=True)
class BumpTrack(_Track):
    """A single 1 - cos lateral bump (paper Eq. 3-4 as docs/model.md reads them).

    eta_i(t) = (h/2)[1 - cos(2 pi (v t - s0 - d_i)/Delta)] while 0 <= v t - s0 - d_i <= Delta,
    else 0, with d_i = (l + a) - x_i the distance of wheelset i behind the leading one.

    Parameters
    ----------
    height : float
        h [m], the peak deviation, |h| <= 0.1 m (negative: to the right).
    length : float
        Delta [m], > 0.
    distance : float, default 0
        s0 [m], >= 0: how far ahead of the leading wheelset the bump starts at s = 0.
    """

    kind: ClassVar[int] = TRACK_BUMP
    name: ClassVar[str] = "bump"
    height: float
    length: float
    distance: float = 0.0
    coeffs: np.ndarray = field(init=False, repr=False, compare=False)
    samples: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        where = "bump track"
        object.__setattr__(self, "height", _deviation(where, "height", self.height))
        object.__setattr__(self, "length", _length(where, "length", self.length))
        distance = checks.number(self.distance, "distance", "m", where)
        if distance < 0:
            raise RailsimInputError(f"{where}: distance = {distance:g} m; expected a distance >= 0 m "
                                    "ahead of the leading wheelset")
        object.__setattr__(self, "distance", distance)
        object.__setattr__(self, "coeffs", np.array([self.height, self.length]))
        object.__setattr__(self, "samples", np.zeros(0))

    def offsets(self, positions):
        """-s0 - d_i with d_i = x_1 - x_i [m], shape (w,), for the wheelsets at ``positions``
        (leading first) [m]."""
        x = _wheelset_positions(positions)
        return -self.distance - (x[0] - x)

    def _profile(self, X):
        inside = (X >= 0.0) & (X <= self.length)
        return np.where(inside, 0.5 * self.height * (1.0 - np.cos(2.0 * np.pi * X / self.length)), 0.0)

    def extent(self):
        """(0, Delta) [m]: the bump; 0 elsewhere."""
        return (0.0, self.length)

    def describe(self):
        """JSON-ready description for result metadata."""
        return {"kind": self.name,
                "equation": "eta_i = (h/2)(1 - cos(2 pi (v t - s0 - d_i)/Delta)) on [0, Delta] (Eq. 3-4, docs/model.md)",
                "height_m": self.height, "length_m": self.length, "distance_m": self.distance}


# --------------------------------------------------------------------------------------------
# Alignment spectra
# --------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class AlignmentSpectrum:
    """A one-sided lateral alignment spectrum S(Omega) [m^2/(rad/m)] of Omega [rad/m].

    ``form = "erri"`` (ERRI B176 / ORE B176):
        S = A Omega_c^2 / ((Omega^2 + Omega_r^2)(Omega^2 + Omega_c^2))
    ``form = "fra"`` (US FRA track classes):
        S = k A Omega_c^2 / (Omega^2 (Omega^2 + Omega_c^2))

    One-sided: the variance is the integral of S over Omega from 0 to infinity
    (over the band, for a band-limited track). In cycles/m, S_f = 2 pi S.

    Attributes
    ----------
    name, title, source : str
    form : str
        ``"erri"`` or ``"fra"``.
    A : float
        Roughness coefficient in SI [m^2 rad/m] (FRA: the cm^2 rad/m value x 1e-4).
    omega_c, omega_r : float
        Corner wavenumbers [rad/m] (omega_r only for ``"erri"``).
    k : float
        The FRA safety factor (0.25; 1 for ``"erri"``).
    """

    name: str
    title: str
    form: str
    A: float
    omega_c: float
    omega_r: float = 0.0
    k: float = 1.0
    source: str = ""

    def density(self, omega):
        """S(Omega) [m^2/(rad/m)], vectorised over Omega [rad/m] (> 0)."""
        w2 = np.square(np.asarray(omega, dtype=float))
        c2 = self.omega_c ** 2
        if self.form == "erri":
            return self.A * c2 / ((w2 + self.omega_r ** 2) * (w2 + c2))
        return self.k * self.A * c2 / (w2 * (w2 + c2))

    def _primitive(self, omega):
        """An antiderivative of S (partial fractions), vectorised."""
        w = np.asarray(omega, dtype=float)
        c, r = self.omega_c, self.omega_r
        if self.form == "erri":
            return self.A * c * c / (c * c - r * r) * (np.arctan(w / r) / r - np.arctan(w / c) / c)
        return self.k * self.A * (-1.0 / w - np.arctan(w / c) / c)

    def variance(self, omega_lo, omega_hi):
        """The integral of S from omega_lo to omega_hi [rad/m] (0 < lo <= hi): variance [m^2]."""
        return float(self._primitive(omega_hi) - self._primitive(omega_lo))

    def describe(self):
        """JSON-ready: the formula, constants and source."""
        formula = ("S = A Omega_c^2 / ((Omega^2 + Omega_r^2)(Omega^2 + Omega_c^2))" if self.form == "erri"
                   else "S = k A Omega_c^2 / (Omega^2 (Omega^2 + Omega_c^2))")
        out = {"name": self.name, "title": self.title, "formula": formula,
               "convention": "one-sided, m^2/(rad/m), Omega in rad/m",
               "A_m2_rad_per_m": self.A, "omega_c_rad_per_m": self.omega_c}
        if self.form == "erri":
            out["omega_r_rad_per_m"] = self.omega_r
        else:
            out["k"] = self.k
        out["source"] = self.source
        return out


_ERRI_SOURCE = (
    "ERRI B176 (ORE B176) lateral alignment: Omega_c = 0.8246 rad/m, Omega_r = 0.0206 rad/m, "
    "A_a = 2.119e-7 m rad (low level), 6.125e-7 m rad (high level); the vertical level uses "
    "A_v = 4.032e-7 / 1.080e-6 m rad, not used here. Cross-check: the GENSYS TRC_IPSD manual's "
    "tabulated 'ORE B176 high level' PSD_LAT, in m^2/(1/m), equals 2 pi x this S with A_a = 6.125e-7 "
    "to 4 digits at 5, 10, 50 and 314 m wavelength.")
_FRA_SOURCE = (
    "US FRA track classes (Hamid & Yang 1981; Garg & Dukkipati, Dynamics of Railway Vehicle Systems, "
    "1984): S = k A_a Omega_c^2/(Omega^2 (Omega^2 + Omega_c^2)) in cm^2/(rad/m) with A_a in cm^2 rad/m, "
    "k = 0.25, Omega_c = 0.8245 rad/m; alignment A_a for classes 1-6 = 3.3634, 1.2107, 0.4128, "
    "0.3027, 0.0762, 0.0339 cm^2 rad/m, converted here to m^2 rad/m (x 1e-4). Class 1 is the "
    "roughest, class 6 the smoothest; the fit is stated for wavelengths 1.524 m to 304.8 m.")

_FRA_A_CM2 = {1: 3.3634, 2: 1.2107, 3: 0.4128, 4: 0.3027, 5: 0.0762, 6: 0.0339}  # cm^2 rad/m

SPECTRA = {
    "erri-low": AlignmentSpectrum("erri-low", "ERRI B176 alignment, low level", "erri", 2.119e-7,
                                  0.8246, 0.0206, source=_ERRI_SOURCE),
    "erri-high": AlignmentSpectrum("erri-high", "ERRI B176 alignment, high level", "erri", 6.125e-7,
                                   0.8246, 0.0206, source=_ERRI_SOURCE),
    **{f"fra-{c}": AlignmentSpectrum(f"fra-{c}", f"FRA class {c} alignment", "fra", a * 1e-4, 0.8245,
                                     k=0.25, source=_FRA_SOURCE)
       for c, a in _FRA_A_CM2.items()},
}


def alignment_spectrum(name):
    """The ``AlignmentSpectrum`` called ``name`` (``"erri-low"``, ``"erri-high"``, ``"fra-1"``..``"fra-6"``)."""
    if name not in SPECTRA:
        close = difflib.get_close_matches(str(name), list(SPECTRA), n=2, cutoff=0.5)
        hint = f"; did you mean {' or '.join(close)}?" if close else ""
        raise RailsimInputError(f"unknown spectrum {name!r}; expected one of {', '.join(SPECTRA)}{hint}")
    return SPECTRA[name]


# --------------------------------------------------------------------------------------------
# Sampled tracks
# --------------------------------------------------------------------------------------------

class _SampledTrack(_Track):
    def offsets(self, positions):
        """x_i - x_1 [m], shape (w,): the leading wheelset is at X = s; ``positions`` leading first [m]."""
        x = _wheelset_positions(positions)
        return x - x[0]

    def _profile(self, X):
        return _sampled_numpy(self.coeffs[0], self.coeffs[1], self.samples, X)

    def extent(self):
        """(first, last) sample position [m]; the deviation is 0 outside."""
        x0, dx = self.coeffs
        return (float(x0), float(x0 + (self.samples.size - 1) * dx))

    def check_run_length(self, distance):
        """Raise RailsimInputError if the leading wheelset would run past the record's end.

        Parameters
        ----------
        distance : float
            Distance the vehicle travels over the run [m]. The leading wheelset, at X = s, is
            the first to reach the end whatever the others' positions.
        """
        reach = float(distance)
        first, last = self.extent()
        if reach > last:
            raise RailsimInputError(
                f"{self._record_name()} covers {first:g} to {last:g} m, but the run takes the leading "
                f"wheelset to {reach:.6g} m; beyond the record the track would be perfect (0): "
                f"{self._longer_hint(reach)}, or shorten the run")


def _band(where, band):
    if isinstance(band, str):
        parts = band.replace(":", ",").split(",")
        try:
            band = tuple(float(p) for p in parts)
        except ValueError:
            raise RailsimInputError(f"{where}: band = {band!r}; expected two wavelengths in m, "
                                    "e.g. '3,150'") from None
    try:
        lo, hi = band
    except (TypeError, ValueError):
        raise RailsimInputError(f"{where}: band = {band!r}; expected (shortest, longest) wavelength "
                                "in m, e.g. (3, 150)") from None
    lo = _length(where, "band's shortest wavelength", lo)
    hi = _length(where, "band's longest wavelength", hi)
    if not lo < hi:
        raise RailsimInputError(f"{where}: band = ({lo:g}, {hi:g}) m; expected shortest < longest "
                                "wavelength, e.g. (3, 150)")
    return (lo, hi)


@dataclass(frozen=True)
class RandomTrack(_SampledTrack):
    """A random alignment synthesised from a standard spectrum, sampled at X = k dx, k = 0..n-1.

    Synthesis (random phases, deterministic amplitudes; Shinozuka & Jan 1972):
    on the frequency grid Omega_k = k dOmega of the sampled record (dOmega =
    2 pi / (n dx)), harmonic k gets the variance sigma_k^2 = integral of S over
    [Omega_k - dOmega/2, Omega_k + dOmega/2] clipped to the band (0 outside),
    the amplitude sqrt(2 sigma_k^2) and a phase uniform in [0, 2 pi) drawn from
    ``numpy.random.default_rng(seed)``; the samples are the inverse FFT. Over
    the n samples the harmonics are exactly orthogonal, so the samples' mean
    square equals the spectrum's integral over the band (up to rounding).

    Parameters
    ----------
    spectrum : str
        ``"erri-low"``, ``"erri-high"``, ``"fra-1"`` .. ``"fra-6"`` (see ``SPECTRA``).
    seed : int, default 0
        >= 0; the same seed (and options) gives the same track.
    band : (float, float), default (3, 150)
        Shortest and longest wavelength [m]. The default spans EN 13848-1's
        wavelength ranges D1 (3-25 m), D2 (25-70 m) and D3 (70-150 m; 200 m
        for alignment): 3 m is well below the hunting wavelength
        2 pi sqrt(r0 e / lam) ~ 9.6 m of Table 1, 150 m reaches the carbody's
        lowest lateral modes (~0.5 Hz) up to ~270 km/h (lambda = v / f).
    track_length : float, default 1000
        [m], at least the longest wavelength; the record covers [0, >= track_length].
    dx : float, default 0.25
        Sampling step [m], at most a 1/8 of the shortest wavelength.
    """

    kind: ClassVar[int] = TRACK_RANDOM
    name: ClassVar[str] = "psd"
    spectrum: str
    seed: int = 0
    band: tuple = DEFAULT_BAND
    track_length: float = DEFAULT_TRACK_LENGTH
    dx: float = DEFAULT_DX
    coeffs: np.ndarray = field(init=False, repr=False, compare=False)
    samples: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        where = "random track"
        spec = alignment_spectrum(self.spectrum)
        seed = self.seed
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise RailsimInputError(f"{where}: seed = {seed!r}; expected an integer >= 0")
        band = _band(where, self.band)
        length = _length(where, "track_length", self.track_length)
        dx = _length(where, "dx", self.dx)
        if band[0] < MIN_SAMPLES_PER_WAVELENGTH * dx:
            raise RailsimInputError(
                f"{where}: dx = {dx:g} m is too coarse for the shortest wavelength {band[0]:g} m; expected "
                f"dx <= {band[0] / MIN_SAMPLES_PER_WAVELENGTH:g} m ({MIN_SAMPLES_PER_WAVELENGTH} samples "
                "per wavelength)")
        if length < band[1]:
            raise RailsimInputError(f"{where}: track_length = {length:g} m is shorter than the longest "
                                    f"wavelength {band[1]:g} m; expected track_length >= {band[1]:g} m")
        n = int(math.ceil(length / dx - 1e-9)) + 1
        if n > MAX_SAMPLES:
            raise RailsimInputError(f"{where}: track_length / dx = {length:g} / {dx:g} gives {n} samples; "
                                    f"expected at most {MAX_SAMPLES}: shorten the track or raise dx")
        for name, value in (("seed", int(seed)), ("band", band), ("track_length", length), ("dx", dx)):
            object.__setattr__(self, name, value)
        object.__setattr__(self, "coeffs", np.array([0.0, dx]))
        object.__setattr__(self, "samples", _synthesise(spec, int(seed), band, n, dx))

    def _record_name(self):
        return f"the random track ({self.track_length:g} m synthesised)"

    def _longer_hint(self, reach):
        return f"synthesise a track length of at least {math.ceil(reach):g} m"

    @property
    def omega_band(self):
        """(Omega_lo, Omega_hi) = 2 pi / (longest, shortest wavelength) [rad/m]."""
        return (2.0 * np.pi / self.band[1], 2.0 * np.pi / self.band[0])

    def target_variance(self):
        """The spectrum's integral over the band [m^2]: the variance the track has."""
        return alignment_spectrum(self.spectrum).variance(*self.omega_band)

    def describe(self):
        """JSON-ready description for result metadata."""
        return {"kind": self.name, "spectrum": alignment_spectrum(self.spectrum).describe(),
                "seed": self.seed, "band_m": list(self.band),
                "band_rad_per_m": list(self.omega_band), "track_length_m": self.track_length,
                "dx_m": self.dx, "n_samples": int(self.samples.size), "extent_m": list(self.extent()),
                "synthesis": "random phases, amplitudes sqrt(2 S dOmega) integrated per FFT bin",
                "target_variance_m2": self.target_variance(),
                "rms_m": float(np.sqrt(np.mean(self.samples ** 2)))}


def _synthesise(spec, seed, band, n, dx):
    """n samples of a random-phase track with spectrum ``spec`` over ``band``, ndarray (n,)."""
    d_omega = 2.0 * np.pi / (n * dx)
    omega = np.arange(n // 2 + 1) * d_omega
    w_lo, w_hi = 2.0 * np.pi / band[1], 2.0 * np.pi / band[0]
    lo = np.clip(omega - d_omega / 2, w_lo, w_hi)
    hi = np.clip(omega + d_omega / 2, w_lo, w_hi)
    var = np.zeros_like(omega)
    used = hi > lo
    var[used] = spec._primitive(hi[used]) - spec._primitive(lo[used])
    phase = np.random.default_rng(seed).uniform(0.0, 2.0 * np.pi, omega.size)
    coefficients = 0.5 * n * np.sqrt(2.0 * var) * np.exp(1j * phase)
    return np.ascontiguousarray(np.fft.irfft(coefficients, n=n))


@dataclass(frozen=True)
class MeasuredTrack(_SampledTrack):
    """A measured alignment from a CSV file: position [m], lateral deviation [m].

    One header line is allowed; blank lines and lines starting with ``#`` are
    skipped; fields are separated by commas (or semicolons, or whitespace).
    The record is refused if it has fewer than 4 points, a value that is not a
    number or not finite, a deviation above 0.1 m (a unit mistake), positions
    that are not strictly increasing, or a gap (a spacing more than 10 x the
    median spacing). It is resampled by linear interpolation on a uniform grid
    from its first position with step ``dx`` (no anti-alias filter: a step
    coarser than the file's spacing keeps only what linear interpolation keeps).

    Parameters
    ----------
    path : str or Path
    dx : float, optional
        Resampling step [m]; the median spacing of the file by default.
    """

    kind: ClassVar[int] = TRACK_MEASURED
    name: ClassVar[str] = "file"
    path: str
    dx: float = None
    coeffs: np.ndarray = field(init=False, repr=False, compare=False)
    samples: np.ndarray = field(init=False, repr=False, compare=False)
    n_points: int = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        path = str(self.path)
        where = f"track file '{path}'"
        position, deviation, lines = _read_csv(path, where)
        _check_record(position, deviation, lines, where)
        spacing = np.diff(position)
        dx = float(np.median(spacing)) if self.dx is None else _length(where, "dx", self.dx)
        span = position[-1] - position[0]
        n = int(math.floor(span / dx + 1e-9)) + 1
        if n < MIN_POINTS:
            raise RailsimInputError(f"{where}: dx = {dx:g} m leaves {n} samples over the record's {span:g} m; "
                                    f"expected dx <= {span / (MIN_POINTS - 1):g} m")
        if n > MAX_SAMPLES:
            raise RailsimInputError(f"{where}: dx = {dx:g} m gives {n} samples; expected at most "
                                    f"{MAX_SAMPLES}: raise dx")
        grid = position[0] + np.arange(n) * dx
        object.__setattr__(self, "path", path)
        object.__setattr__(self, "dx", dx)
        object.__setattr__(self, "n_points", int(position.size))
        object.__setattr__(self, "coeffs", np.array([position[0], dx]))
        object.__setattr__(self, "samples", np.ascontiguousarray(np.interp(grid, position, deviation)))

    def _record_name(self):
        return f"track file '{self.path}'"

    def _longer_hint(self, reach):
        return f"use a record that reaches {math.ceil(reach):g} m"

    def describe(self):
        """JSON-ready description for result metadata."""
        return {"kind": self.name, "path": self.path, "n_points": self.n_points, "dx_m": self.dx,
                "n_samples": int(self.samples.size), "extent_m": list(self.extent()),
                "resampling": "linear interpolation on a uniform grid",
                "rms_m": float(np.sqrt(np.mean(self.samples ** 2))),
                "max_abs_m": float(np.max(np.abs(self.samples)))}


MAX_LINE_CHARS = 1000  # a longer line of a track file is refused unread
QUOTE_CHARS = 40  # at most this much of a bad line is quoted in a message


def _quote(line):
    """``repr`` of the start of a line, at most ``QUOTE_CHARS`` characters of it."""
    return repr(line) if len(line) <= QUOTE_CHARS else f"{line[:QUOTE_CHARS]!r}... ({len(line)} characters)"


def _numbered_lines(path, where, expected):
    """(number, text) of each line of a text file, refusing a line longer than ``MAX_LINE_CHARS``
    before reading it whole."""
    try:
        with open(path, encoding="utf-8-sig") as handle:
            number = 0
            while True:
                raw = handle.readline(MAX_LINE_CHARS + 1)
                if not raw:
                    return
                number += 1
                if len(raw) > MAX_LINE_CHARS and not raw.endswith("\n"):
                    raise RailsimInputError(
                        f"{where}, line {number}: longer than {MAX_LINE_CHARS} characters (it starts "
                        f"{raw[:QUOTE_CHARS]!r}); {expected}, one point a line")
                yield number, raw.rstrip("\r\n")
    except FileNotFoundError:
        raise RailsimInputError(f"{where} does not exist; {expected}") from None
    except IsADirectoryError:
        raise RailsimInputError(f"{where} is a directory; {expected}") from None
    except UnicodeDecodeError:
        raise RailsimInputError(f"{where} is not a text file (not UTF-8); {expected}") from None
    except OSError as exc:
        raise RailsimInputError(f"{where} cannot be read ({exc.strerror or exc}); {expected}") from None


def _read_csv(path, where):
    """Positions, deviations (ndarrays) and the line number of each point."""
    expected = "expected a CSV file of position [m], lateral deviation [m]"
    rows, lines, seen_content = [], [], False
    for number, raw in _numbered_lines(path, where, expected):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        separator = "," if "," in line else (";" if ";" in line else None)
        fields = [f.strip() for f in line.split(separator)]
        while fields and fields[-1] == "":
            fields.pop()
        try:
            values = [float(f) for f in fields]
        except ValueError:
            values = None
        first, seen_content = not seen_content, True
        if values is None:
            if first:
                continue  # the header line
            raise RailsimInputError(f"{where}, line {number}: {_quote(line)} is not numeric; expected two "
                                    "numbers: position [m], lateral deviation [m]")
        if len(values) != 2:
            columns = f"{len(values)} column{'s' if len(values) != 1 else ''}"
            raise RailsimInputError(f"{where}, line {number}: {columns} in {_quote(line)}; expected 2: "
                                    "position [m], lateral deviation [m]")
        for name, value in zip(("position", "lateral deviation"), values):
            if not math.isfinite(value):
                raise RailsimInputError(f"{where}, line {number}: {name} is {value}; expected a finite "
                                        "number (fill or remove the missing value)")
        rows.append(values)
        lines.append(number)
    if len(rows) < MIN_POINTS:
        raise RailsimInputError(f"{where} has {len(rows)} data point{'s' if len(rows) != 1 else ''}; expected at "
                                f"least {MIN_POINTS} (position [m], lateral deviation [m]) to interpolate")
    data = np.array(rows, dtype=float)
    return data[:, 0], data[:, 1], lines


def _check_record(position, deviation, lines, where):
    """Refuse an unsorted, duplicated, gapped or implausibly large record (naming the lines)."""
    spacing = np.diff(position)
    bad = np.flatnonzero(spacing <= 0)
    if bad.size:
        i = int(bad[0])
        if spacing[i] == 0:
            raise RailsimInputError(
                f"{where}, line {lines[i + 1]}: position {position[i + 1]:g} m repeats line {lines[i]} "
                f"(duplicate); expected strictly increasing positions: remove the duplicate")
        raise RailsimInputError(
            f"{where}, line {lines[i + 1]}: position {position[i + 1]:g} m comes after {position[i]:g} m "
            f"(line {lines[i]}); expected strictly increasing positions: sort the file by position")
    median = float(np.median(spacing))
    gaps = np.flatnonzero(spacing > GAP_FACTOR * median)
    if gaps.size:
        i = int(gaps[0])
        more = f" ({gaps.size} gaps in all)" if gaps.size > 1 else ""
        raise RailsimInputError(
            f"{where}: gap of {spacing[i]:g} m between {position[i]:g} m (line {lines[i]}) and "
            f"{position[i + 1]:g} m (line {lines[i + 1]}){more}; expected spacings <= {GAP_FACTOR:g} x the "
            f"median spacing {median:g} m: fill the gap or split the record")
    big = np.flatnonzero(np.abs(deviation) > MAX_DEVIATION)
    if big.size:
        i = int(big[0])
        raise RailsimInputError(
            f"{where}, line {lines[i]}: lateral deviation {deviation[i]:g} m; expected |deviation| <= "
            f"{MAX_DEVIATION:g} m in metres (a file in mm must be divided by 1000)")


# --------------------------------------------------------------------------------------------
# Factory for the command line
# --------------------------------------------------------------------------------------------

TRACK_KINDS = {
    "none": (FlatTrack, (), ()),
    "periodic": (PeriodicTrack, ("amplitude", "wavelength"), ("amplitude", "wavelength")),
    "bump": (BumpTrack, ("height", "length", "distance"), ("height", "length")),
    "psd": (RandomTrack, ("spectrum", "seed", "band", "track_length", "dx"), ("spectrum",)),
    "file": (MeasuredTrack, ("path", "dx"), ("path",)),
}
_OPTION_UNITS = {"amplitude": "m", "wavelength": "m", "height": "m", "length": "m", "distance": "m",
                 "spectrum": ", ".join(SPECTRA), "seed": "integer", "band": "m,m", "track_length": "m",
                 "dx": "m", "path": "CSV file"}


def make_track(kind, **options):
    """Build a track from a kind name and plain options (the CLI's ``--track`` and its options).

    Parameters
    ----------
    kind : str
        ``"none"``, ``"periodic"``, ``"bump"``, ``"psd"`` or ``"file"``.
    **options
        periodic: amplitude [m], wavelength [m] (both required);
        bump: height [m], length [m] (required), distance [m] (default 0);
        psd: spectrum (required), seed, band (``(min, max)`` or ``"min,max"`` [m]),
        track_length [m], dx [m]; file: path (required), dx [m].
        Options given as None are ignored (not given).

    Returns
    -------
    FlatTrack, PeriodicTrack, BumpTrack, RandomTrack or MeasuredTrack

    Raises
    ------
    RailsimInputError
        An unknown kind or option, an option of another kind, a missing
        required option or an invalid value.
    """
    if not isinstance(kind, str) or kind not in TRACK_KINDS:
        raise RailsimInputError(f"unknown track kind {kind!r}; expected one of {', '.join(TRACK_KINDS)}", "kind")
    cls, allowed, required = TRACK_KINDS[kind]
    given = {name: value for name, value in options.items() if value is not None}
    for name in given:
        if name not in _OPTION_UNITS:
            close = difflib.get_close_matches(name, list(_OPTION_UNITS), n=2, cutoff=0.5)
            hint = f"; did you mean {' or '.join(close)}?" if close else ""
            raise RailsimInputError(f"unknown track option {name!r}; the options are "
                                    f"{', '.join(_OPTION_UNITS)}{hint}")
        if name not in allowed:
            takes = f"takes {', '.join(allowed)}" if allowed else "takes no options"
            raise RailsimInputError(f"option {name!r} does not apply to a {kind} track; a {kind} track {takes}")
    missing = [name for name in required if name not in given]
    if missing:
        need = " and ".join(f"{name} ({_OPTION_UNITS[name]})" for name in required)
        raise RailsimInputError(f"a {kind} track needs {need}; missing {', '.join(missing)}")
    return cls(**given)
