"""Designed track geometry: horizontal curvature and cant along the track distance s.

Conventions
-----------
- ``s`` [m] is the distance along the track.
- Frame: x forward, y left, z up.
- Curvature ``kappa`` [1/m] is positive in a curve to the LEFT (its centre on the +y side).
- Cant (superelevation) [m] is signed like the curvature: positive raises the RIGHT rail (the
  outer rail of a left-hand curve), negative the left one. It is the height difference over the
  reference gauge ``gauge`` [m], the distance between the rails' contact points (1.5 m for
  standard gauge), and the track's cant angle is ``theta = asin(cant / gauge)``, signed like it.
- A curve is balanced at the speed v with ``v**2 kappa = g sin(theta)``, g = 9.81 m/s^2; the cant
  deficiency ``gauge v**2 kappa / g - cant`` (times sign(kappa)) is positive above that speed.

A `DesignedTrack` holds breakpoints (s, curvature, cant): both quantities are linear in s between
breakpoints and constant (the end values) beyond the ends. A step (a transition of zero length)
is a breakpoint given twice, at the same s with different values: the first pair holds up to s,
the second from s on (the values are right-continuous). Otherwise s increases strictly.

The centreline's heading and lateral offset (`DesignedTrack.heading`, `DesignedTrack.lateral_offset`)
integrate the piecewise-linear curvature exactly, at small angles (y'' = kappa).

Kernels get ``arrays()`` and evaluate with `designed_at`; a time run carries the design in its
wheelsets' placement (`design_rows`) and fills every body's inputs with `designed_inputs`.
"""

import reprlib
from dataclasses import dataclass, field

import numba
import numpy as np

import railsim.numba_cache  # noqa: F401  (before the kernels: caches them by source digest)
from railsim import checks
from railsim.errors import RailsimInputError
from railsim.inputs.track import _numbered_lines, _quote

G = 9.81  # [m/s^2]
DEFAULT_GAUGE = 1.5  # [m] between the contact points of standard gauge (1435 mm)
MAX_GAUGE = 3.0  # [m] no gauge is wider; a larger value is a unit mistake (mm for m)
MIN_RADIUS = 50.0  # [m]
MAX_CANT = 0.200  # [m]
CSV_HEADER = ("s_m", "curvature_1pm", "cant_mm")
DIRECTIONS = ("left", "right")


# --------------------------------------------------------------------------------------------
# Evaluation (numba)
# --------------------------------------------------------------------------------------------

@numba.njit(cache=True)
def designed_at(s_breaks, curvature, cant, s):
    """Curvature [1/m] and cant [m] at one s [m], from `DesignedTrack.arrays`.

    Binary search for the segment s_breaks[lo] <= s < s_breaks[hi]; the end values beyond the
    ends; right-continuous at a step. NaN for a NaN s.
    """
    n = s_breaks.shape[0]
    if s != s:
        return np.nan, np.nan
    if s < s_breaks[0]:
        return curvature[0], cant[0]
    if s >= s_breaks[n - 1]:
        return curvature[n - 1], cant[n - 1]
    lo, hi = 0, n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if s_breaks[mid] <= s:
            lo = mid
        else:
            hi = mid
    t = (s - s_breaks[lo]) / (s_breaks[hi] - s_breaks[lo])
    return (curvature[lo] + t * (curvature[hi] - curvature[lo]),
            cant[lo] + t * (cant[hi] - cant[lo]))


@numba.njit(cache=True)
def designed_inputs(places, n_wheelsets, n_bodies, s, curvature_inputs, cant_inputs, u):
    """u[curvature_inputs[j]] and u[cant_inputs[j]]: the curvature [1/m] and cant ratio cant / gauge
    [1] under moving body j at s + x_j [m], from the rows of `design_rows` that
    ``railsim.inputs.track.placement`` appended to the wheelsets' ``places`` (rows beyond the first
    ``n_wheelsets``: call it only where there are some). Called, not inlined: the time loops test
    for the rows and compile one call, not a copy in every stage."""
    first = n_wheelsets + n_bodies
    breaks, curvature, ratio = places[first:, 0], places[first:, 1], places[first:, 2]
    for j in range(n_bodies):
        kappa, cant = designed_at(breaks, curvature, ratio, s + places[n_wheelsets + j, 0])
        u[curvature_inputs[j]] = kappa
        u[cant_inputs[j]] = cant


def design_rows(track, body_positions):
    """The rows a run's ``placement`` carries for a designed track (`designed_inputs`).

    Parameters
    ----------
    track : DesignedTrack
    body_positions : array_like, shape (b,)
        Each moving body's x along the vehicle [m] (the generated ``body_positions``); the
        vehicle's x = 0 is at s.

    Returns
    -------
    ndarray, shape (b + k, 3)
        Each body's x in the first column, then each breakpoint's s [m], curvature [1/m] and cant
        ratio cant / gauge [1] (straight track has none: ``railsim.time.records.STRAIGHT``).
    """
    bodies = np.zeros((len(body_positions), 3))
    bodies[:, 0] = body_positions
    return np.vstack([bodies, np.column_stack([track.s, track.curvature, track.cant / track.gauge])])


# --------------------------------------------------------------------------------------------
# Checks
# --------------------------------------------------------------------------------------------

def _breakpoints(where, name, values):
    array = checks.numeric_array(values, name, "a 1-D array of numbers")
    if array.ndim != 1:
        raise RailsimInputError(f"{where}: {name} has shape {array.shape}; expected a 1-D array", name)
    return array


def _check_gauge(where, gauge):
    gauge = checks.positive(gauge, "gauge", "m", where, kind="a length")
    if gauge > MAX_GAUGE:
        raise RailsimInputError(f"{where}: gauge = {gauge:g} m; expected at most {MAX_GAUGE:g} m "
                                "(in metres: 1.5 for standard gauge)", "gauge")
    return gauge


def _check_breakpoints(where, s, curvature, cant, gauge, lines=None):
    """Refuse non-finite, unsorted or duplicated breakpoints, a radius < MIN_RADIUS and a cant
    beyond MAX_CANT or the gauge; naming the file's ``lines`` if given, else the index."""
    def at(i):
        return f"{where}, line {lines[i]}" if lines is not None else f"{where}, breakpoint {i}"

    if not s.size == curvature.size == cant.size:
        raise RailsimInputError(f"{where}: s, curvature and cant have {s.size}, {curvature.size} and "
                                f"{cant.size} values; expected one of each per breakpoint")
    if s.size < 2:
        raise RailsimInputError(f"{where} has {s.size} breakpoint{'s' if s.size != 1 else ''}; expected "
                                "at least 2 (s, curvature, cant)")
    for name, values in (("s", s), ("curvature", curvature), ("cant", cant)):
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            i = int(bad[0])
            raise RailsimInputError(f"{at(i)}: {name} is {values[i]}; expected a finite number", name)
    step = np.diff(s)
    for i in range(s.size - 1):
        if step[i] < 0:
            raise RailsimInputError(f"{at(i + 1)}: s = {s[i + 1]:g} m comes after s = {s[i]:g} m; "
                                    "expected increasing s: sort the breakpoints by s", "s")
        if step[i] == 0 and curvature[i] == curvature[i + 1] and cant[i] == cant[i + 1]:
            raise RailsimInputError(f"{at(i + 1)}: s = {s[i]:g} m repeats with the same values (a duplicate); "
                                    "expected increasing s: remove the duplicate", "s")
        if step[i] == 0 and i > 0 and step[i - 1] == 0:
            raise RailsimInputError(f"{at(i + 1)}: s = {s[i]:g} m is given a third time; expected it at "
                                    "most twice (a step: the values before and after)", "s")
    i = int(np.argmax(np.abs(curvature)))
    if abs(curvature[i]) > 1.0 / MIN_RADIUS:
        raise RailsimInputError(f"{at(i)}: curvature = {curvature[i]:g} 1/m is a radius of "
                                f"{1 / abs(curvature[i]):.4g} m; expected a radius >= {MIN_RADIUS:g} m "
                                f"(|curvature| <= {1 / MIN_RADIUS:g} 1/m)", "curvature")
    i = int(np.argmax(np.abs(cant)))
    if abs(cant[i]) >= gauge:
        raise RailsimInputError(f"{at(i)}: cant = {cant[i]:g} m ({cant[i] * 1e3:g} mm) is not below the "
                                f"gauge {gauge:g} m; expected |cant| < gauge", "cant")
    if abs(cant[i]) > MAX_CANT:
        raise RailsimInputError(f"{at(i)}: cant = {cant[i]:g} m ({cant[i] * 1e3:g} mm); expected "
                                f"|cant| <= {MAX_CANT:g} m ({MAX_CANT * 1e3:g} mm)", "cant")


def _length(where, name, value):
    value = checks.number(value, name, "m", where)
    if value < 0:
        raise RailsimInputError(f"{where}: {name} = {value:g} m; expected a length >= 0 m", name)
    return value


# --------------------------------------------------------------------------------------------
# The designed track
# --------------------------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class DesignedTrack:
    """Curvature and cant along the track, linear between breakpoints.

    Parameters
    ----------
    s : array_like, shape (k,)
        Breakpoints [m], increasing; one given twice is a step (see the module docstring).
    curvature : array_like, shape (k,)
        Horizontal curvature [1/m], positive to the left; |curvature| <= 1/50 m.
    cant : array_like, shape (k,)
        Cant [m], signed like the curvature; |cant| <= 0.2 m.
    gauge : float, optional
        Reference gauge of the cant [m].

    Raises
    ------
    RailsimInputError
        For any value out of the conventions above.
    """

    s: np.ndarray
    curvature: np.ndarray
    cant: np.ndarray
    gauge: float = DEFAULT_GAUGE
    _heading: np.ndarray = field(init=False, repr=False)  # at each breakpoint
    _offset: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        where = "designed track"
        gauge = _check_gauge(where, self.gauge)
        s, curvature, cant = (_breakpoints(where, name, getattr(self, name))
                              for name in ("s", "curvature", "cant"))
        _check_breakpoints(where, s, curvature, cant, gauge)
        h, k = np.diff(s), curvature
        heading = np.concatenate([[0.0], np.cumsum(h * (k[:-1] + k[1:]) / 2)])
        offset = np.concatenate([[0.0], np.cumsum(heading[:-1] * h + h * h * (2 * k[:-1] + k[1:]) / 6)])
        for name, value in (("s", s), ("curvature", curvature), ("cant", cant), ("_heading", heading),
                            ("_offset", offset)):
            value = np.ascontiguousarray(value, dtype=float)
            value.setflags(write=False)
            object.__setattr__(self, name, value)
        object.__setattr__(self, "gauge", gauge)

    @property
    def length(self):
        """s[-1] - s[0] [m]."""
        return float(self.s[-1] - self.s[0])

    def describe(self):
        """JSON-ready description (result metadata): the breakpoints, cant in mm."""
        return {"s_m": self.s.tolist(), "curvature_1pm": self.curvature.tolist(),
                "cant_mm": (self.cant * 1e3).tolist(), "gauge_m": self.gauge}

    def arrays(self):
        """(s, curvature, cant): contiguous float64 copies, shape (k,), for `designed_at`."""
        return tuple(np.array(a, dtype=np.float64, order="C") for a in (self.s, self.curvature, self.cant))

    def _locate(self, s):
        """For each s: the breakpoint j its segment starts from, u = s - s[j] and the slopes there
        (0 beyond the ends)."""
        x = checks.numeric_array(s, "s")
        n = self.s.size
        i = np.searchsorted(self.s, x, side="right") - 1  # s[i] <= x < s[i+1]; -1 before the start
        inside = (i >= 0) & (i < n - 1)
        j = np.clip(i, 0, n - 1)
        nxt = np.minimum(j + 1, n - 1)
        h = np.where(inside, self.s[nxt] - self.s[j], 1.0)  # > 0 inside, steps included
        dk = np.where(inside, (self.curvature[nxt] - self.curvature[j]) / h, 0.0)
        dc = np.where(inside, (self.cant[nxt] - self.cant[j]) / h, 0.0)
        return j, x - self.s[j], dk, dc

    def at(self, s):
        """Curvature and cant at s.

        Parameters
        ----------
        s : float or array_like
            Distance along the track [m].

        Returns
        -------
        curvature : ndarray
            [1/m], shape of s.
        cant : ndarray
            [m], shape of s.
        """
        j, u, dk, dc = self._locate(s)
        return (self.curvature[j] + dk * u)[()], (self.cant[j] + dc * u)[()]

    def cant_angle(self, s):
        """theta = asin(cant / gauge) [rad] at s (float or array_like [m]), shape of s."""
        return np.arcsin(self.at(s)[1] / self.gauge)

    def heading(self, s):
        """Heading angle of the centreline [rad] at s, the integral of the curvature from s[0].

        Parameters
        ----------
        s : float or array_like
            Distance along the track [m].

        Returns
        -------
        ndarray
            [rad], shape of s; positive turned to the left.
        """
        j, u, dk, _ = self._locate(s)
        return (self._heading[j] + self.curvature[j] * u + dk * u ** 2 / 2)[()]

    def lateral_offset(self, s):
        """Lateral offset of the centreline [m] from the straight tangent at s[0], at small angles.

        The double integral of the curvature (exact for the piecewise-linear curvature: cubic in s).

        Parameters
        ----------
        s : float or array_like
            Distance along the track [m].

        Returns
        -------
        ndarray
            [m], shape of s; positive to the left (+y).
        """
        j, u, dk, _ = self._locate(s)
        return (self._offset[j] + self._heading[j] * u + self.curvature[j] * u ** 2 / 2
                + dk * u ** 3 / 6)[()]

    def balance_speed(self, s):
        """Speed v [m/s] that balances the cant, v**2 kappa = g sin(theta), at s [m].

        Returns
        -------
        ndarray
            [m/s], shape of s; 0 in an uncanted curve, NaN on a straight or where the cant leans
            away from the curve's centre (no balance speed).
        """
        kappa, cant = self.at(s)
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = G * (cant / self.gauge) / kappa
        return np.sqrt(np.where((kappa != 0) & (ratio >= 0), ratio, np.nan))[()]

    def cant_deficiency(self, s, speed):
        """Cant deficiency [m] at s [m] and speed [m/s]: sign(kappa) (gauge speed**2 kappa / g - cant).

        Positive above the balance speed, in either curve direction; 0 on a straight.

        Parameters
        ----------
        s : float or array_like
            Distance along the track [m].
        speed : float or array_like
            Speed >= 0 [m/s], broadcast with s.

        Returns
        -------
        ndarray
            [m], shape of s and speed broadcast.
        """
        v = checks.numeric_array(speed, "speed", "a speed >= 0 m/s or an array of them")
        if not np.all(np.isfinite(v) & (v >= 0)):
            raise RailsimInputError(f"speed = {reprlib.repr(speed)}; expected finite speeds >= 0 m/s", "speed")
        kappa, cant = self.at(s)
        return (np.sign(kappa) * (self.gauge * v ** 2 * kappa / G - cant))[()]

    # ----------------------------------------------------------------------------------------
    # Constructors
    # ----------------------------------------------------------------------------------------

    @classmethod
    def curve(cls, radius, cant=0.0, transition=0.0, curve_length=0.0, straight_before=50.0,
              straight_after=50.0, direction="left", gauge=DEFAULT_GAUGE):
        """A straight, a clothoid transition, a circular arc, a transition out and a straight.

        Along each transition the curvature and cant are linear in s (a clothoid); a transition of
        0 is a step at its place.

        Parameters
        ----------
        radius : float
            Radius of the arc [m], >= 50.
        cant : float, optional
            Cant in the arc [m], 0 to 0.2; raises the outer rail.
        transition : float, optional
            Length of each transition [m], >= 0.
        curve_length : float, optional
            Length of the arc [m], >= 0; it or ``transition`` > 0.
        straight_before, straight_after : float, optional
            Lengths of the straights [m], >= 0. The track starts at s = 0.
        direction : {"left", "right"}, optional
            Side of the curve's centre; "right" negates curvature and cant.
        gauge : float, optional
            Reference gauge of the cant [m].

        Returns
        -------
        DesignedTrack
        """
        where = "curve"
        radius = checks.number(radius, "radius", "m", where)
        if radius < MIN_RADIUS:
            side = " (direction='right' sets the side)" if radius < 0 else ""
            raise RailsimInputError(f"{where}: radius = {radius:g} m; expected a radius >= {MIN_RADIUS:g} m"
                                    f"{side}", "radius")
        cant = checks.number(cant, "cant", "m", where)
        if not 0 <= cant <= MAX_CANT:
            raise RailsimInputError(f"{where}: cant = {cant:g} m ({cant * 1e3:g} mm); expected 0 to "
                                    f"{MAX_CANT:g} m, in metres (150 mm is 0.15); direction sets the side",
                                    "cant")
        lengths = {name: _length(where, name, value) for name, value in (
            ("transition", transition), ("curve_length", curve_length),
            ("straight_before", straight_before), ("straight_after", straight_after))}
        if lengths["transition"] == 0 and lengths["curve_length"] == 0:
            raise RailsimInputError(f"{where}: transition = 0 m and curve_length = 0 m leave no curve; "
                                    "expected curve_length > 0 m (the arc) or transition > 0 m",
                                    "curve_length")
        if direction not in DIRECTIONS:
            raise RailsimInputError(f"{where}: direction = {direction!r}; expected 'left' or 'right'",
                                    "direction")
        sign = 1.0 if direction == "left" else -1.0
        a = lengths["straight_before"]
        b = a + lengths["transition"]
        c = b + lengths["curve_length"]
        d = c + lengths["transition"]
        e = d + lengths["straight_after"]
        k, h = sign / radius, sign * cant
        points = [(0.0, 0.0, 0.0), (a, 0.0, 0.0), (b, k, h), (c, k, h), (d, 0.0, 0.0), (e, 0.0, 0.0)]
        # Zero lengths: of equal s keep the first and last point, one if their values agree too.
        kept = [p for i, p in enumerate(points)
                if not (0 < i < len(points) - 1 and points[i - 1][0] == p[0] == points[i + 1][0])]
        kept = [p for i, p in enumerate(kept) if i == 0 or p != kept[i - 1]]
        s, kappa, superelevation = np.array(kept).T
        return cls(s, kappa, superelevation, gauge)

    @classmethod
    def from_csv(cls, path, gauge=DEFAULT_GAUGE):
        """Read breakpoints from a CSV file.

        The header is ``s_m,curvature_1pm,cant_mm``: s [m], curvature [1/m], cant [mm]; one
        breakpoint a row, linear between rows (a step: two rows of the same s). Blank lines and
        lines starting with ``#`` are skipped.

        Parameters
        ----------
        path : str or Path
        gauge : float, optional
            Reference gauge of the cant [m].

        Returns
        -------
        DesignedTrack
        """
        path = str(path)
        where = f"geometry file '{path}'"
        expected = f"expected a CSV file with the header {','.join(CSV_HEADER)}"
        rows, lines, header = [], [], False
        for number, raw in _numbered_lines(path, where, expected):
            line = raw.strip()
            if not line or line.startswith("#"):
                continue
            fields = [f.strip() for f in line.split(",")]
            if not header:
                if tuple(fields) != CSV_HEADER:
                    raise RailsimInputError(f"{where}, line {number}: header {_quote(line)}; {expected}")
                header = True
                continue
            if len(fields) != len(CSV_HEADER) or "" in fields:
                raise RailsimInputError(f"{where}, line {number}: {_quote(line)} is missing values; expected "
                                        f"{len(CSV_HEADER)} numbers: {', '.join(CSV_HEADER)}")
            try:
                values = [float(f) for f in fields]
            except ValueError:
                raise RailsimInputError(f"{where}, line {number}: {_quote(line)} is not numeric; expected "
                                        f"{len(CSV_HEADER)} numbers: {', '.join(CSV_HEADER)}") from None
            rows.append(values)
            lines.append(number)
        if not header:
            raise RailsimInputError(f"{where} is empty; {expected}")
        gauge = _check_gauge(where, gauge)
        data = np.array(rows, dtype=float).reshape(-1, 3)
        s, curvature, cant = data[:, 0], data[:, 1], data[:, 2] / 1e3
        _check_breakpoints(where, s, curvature, cant, gauge, lines)
        return cls(s, curvature, cant, gauge)
