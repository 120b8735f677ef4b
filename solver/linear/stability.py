"""Linear stability: modes, the linear critical speed and the root locus.

The centred running position is asymptotically stable at speed v when every
eigenvalue of the state matrix A(v) (Eq. 16-17) has a negative real part; the
linear critical speed is the lowest speed at which the largest real part
crosses zero (a Hopf point: a complex pair, the hunting mode).
"""

import reprlib
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from railsim import checks
from railsim.checks import parameter_set, positive
from railsim.errors import RailsimInputError
from railsim.linear.matrices import filled, state_matrix
from railsim.parameters import check_speed
from railsim.units import KMH
from railsim.layout import DEFAULT_VEHICLE, bodies, body_of_coordinate, coordinates, generated

DOMINANT_SHARE = 0.8  # the dominant bodies hold at least this share of a mode's kinetic energy
MAX_SPEEDS = 100_000  # speeds of a scan at most, an eigenvalue problem each
EIGENVALUE_SECONDS = 1e-4  # compute time of one eigenvalue problem, about (for the messages) [s]
# The finest tolerance of a critical speed [m/s]: the largest real part is rounded to about 1e-11 1/s
# (1e-13 of eigenvalues of ~100 1/s) and changes by ~0.1 1/s per m/s, so the crossing is known to ~1e-10 m/s.
MIN_TOLERANCE = 1e-9


def check_speeds(speeds, name="speeds"):
    """Speeds [m/s] given as an array_like: ndarray (s,) of numbers that ``check_speed`` accepts,
    at most MAX_SPEEDS of them."""
    values = checks.numeric_array(speeds, name, "a sequence of speeds in m/s")
    if values.ndim != 1:
        raise RailsimInputError(f"{name} = {reprlib.repr(speeds)}: expected a sequence of speeds in m/s", name)
    if values.size > MAX_SPEEDS:
        raise RailsimInputError(f"{name}: {values.size} speeds, an eigenvalue problem each (about "
                                f"{checks.duration_text(values.size * EIGENVALUE_SECONDS)}); expected at most {MAX_SPEEDS}",
                                name)
    for v in values:
        check_speed(v, name)
    return values


@dataclass(frozen=True)
class Mode:
    """One eigenvalue of A (one per complex-conjugate pair) and its shape.

    Attributes
    ----------
    eigenvalue : complex
        [1/s]; for a pair, the one with positive imaginary part.
    frequency_hz : float
        abs(Im) / 2 pi.
    damping_ratio : float
        -Re / abs(eigenvalue) (negative: unstable).
    shape : ndarray of complex, shape (n,)
        Displacement part of the eigenvector (internal coordinates left out), largest entry 1.
    energy_shares : dict of str to float
        Each body's share of the mode's kinetic energy, sum(M_kk abs(x_k)^2) per body.
    dominant_bodies : tuple of str
        The fewest bodies holding ``DOMINANT_SHARE`` of that energy, largest first.
    """

    eigenvalue: complex
    frequency_hz: float
    damping_ratio: float
    shape: np.ndarray
    energy_shares: dict
    dominant_bodies: tuple

    def to_dict(self):
        """JSON-ready summary (no shape vector)."""
        return {
            "real": self.eigenvalue.real, "imag": self.eigenvalue.imag,
            "frequency_hz": self.frequency_hz, "damping_ratio": self.damping_ratio,
            "dominant_bodies": list(self.dominant_bodies),
            "energy_shares": {body: round(share, 4) for body, share in self.energy_shares.items()},
        }


def _mass_diagonal(p, vehicle):
    n = len(coordinates(vehicle))
    return np.diag(filled(generated(vehicle).mass_matrix, (n, n), p)).copy()


def _energy_shares(shape, mass_diagonal, vehicle):
    energy = mass_diagonal * np.abs(shape) ** 2
    owner = body_of_coordinate(vehicle)
    shares = {body: 0.0 for body in bodies(vehicle)}
    for k, body in enumerate(owner):
        shares[body] += energy[k]
    total = sum(shares.values())  # 0 only for a mode of the internal coordinates alone
    return {body: share / total if total > 0 else 0.0 for body, share in shares.items()}


def _dominant(shares):
    ranked = sorted(shares.items(), key=lambda item: -item[1])
    chosen, held = [], 0.0
    for body, share in ranked:
        chosen.append(body)
        held += share
        if held >= DOMINANT_SHARE:
            break
    return tuple(chosen)


def _mode(eigenvalue, vector, mass_diagonal, vehicle):
    n = len(mass_diagonal)
    largest = vector[:n][np.argmax(np.abs(vector[:n]))]
    shape = vector[:n] / largest if largest != 0 else vector[:n]
    shares = _energy_shares(shape, mass_diagonal, vehicle)
    magnitude = abs(eigenvalue)
    return Mode(complex(eigenvalue), abs(eigenvalue.imag) / (2 * np.pi),
                -eigenvalue.real / magnitude if magnitude > 0 else 0.0, shape, shares, _dominant(shares))


def modes(params, speed):
    """All modes at ``speed`` [m/s], least damped first.

    Parameters
    ----------
    params : ParameterSet
    speed : float

    Returns
    -------
    list of Mode
        One per real eigenvalue and one per complex pair (Im > 0), sorted by
        real part, largest first.
    """
    parameter_set(params)
    speed = check_speed(speed)
    p, vehicle = params.vector(), params.vehicle
    values, vectors = np.linalg.eig(state_matrix(speed, p, vehicle))
    mass_diagonal = _mass_diagonal(p, vehicle)
    keep = values.imag >= 0
    result = [_mode(values[k], vectors[:, k], mass_diagonal, vehicle) for k in np.flatnonzero(keep)]
    return sorted(result, key=lambda m: -m.eigenvalue.real)


def max_real_part(p, speed, vehicle=DEFAULT_VEHICLE):
    """Largest real part of the eigenvalues of A(speed) [1/s] of ``vehicle`` for a parameter vector."""
    return float(np.linalg.eigvals(state_matrix(speed, p, vehicle)).real.max())


@dataclass(frozen=True)
class CriticalSpeed:
    """Outcome of a linear critical-speed search.

    Attributes
    ----------
    found : bool
        True only when the centred motion is stable at ``vmin`` and loses
        stability inside the range.
    speed : float or None
        [m/s], refined to ``tolerance``; None unless found.
    vmin, vmax : float
        Searched range [m/s].
    mode : Mode or None
        The mode that crosses, at the critical speed; the least damped mode
        at ``vmin`` when already unstable there.
    unstable_at_vmin : bool
        True if already unstable at the bottom of the range: the critical
        speed lies below ``vmin``, if anywhere.
    """

    found: bool
    speed: float | None
    vmin: float
    vmax: float
    mode: Mode | None = None
    unstable_at_vmin: bool = False

    @property
    def speed_kmh(self):
        """``speed`` in km/h, or None."""
        return None if self.speed is None else self.speed * KMH

    @property
    def outcome(self):
        """The result in one sentence."""
        if self.found:
            return f"linear critical speed {self.speed_kmh:.2f} km/h ({self.speed:.3f} m/s)"
        if self.unstable_at_vmin:
            return (f"the centred motion is already unstable at {self.vmin * KMH:g} km/h, the bottom of the "
                    f"range (least damped mode {self.mode.eigenvalue.real:+.4g} 1/s, "
                    f"{self.mode.frequency_hz:.3g} Hz): the critical speed, if any, lies below it")
        return (f"stable up to {self.vmax * KMH:g} km/h: the centred motion is stable from {self.vmin * KMH:g} "
                f"to {self.vmax * KMH:g} km/h, no linear instability in the range")

    def to_dict(self):
        """The JSON of ``railsim critical-speed --linear --json``."""
        result = {
            "linear_critical_speed_kmh": self.speed_kmh,
            "linear_critical_speed_ms": self.speed,
            "frequency_hz": self.mode.frequency_hz if self.found else None,
            "dominant_bodies": list(self.mode.dominant_bodies) if self.found else [],
            "found": self.found,
            "unstable_at_vmin": self.unstable_at_vmin,
            "outcome": self.outcome,
            "search_range_kmh": [self.vmin * KMH, self.vmax * KMH],
        }
        if self.mode:
            result["mode"] = self.mode.to_dict()
        return result


def linear_critical_speed(params, vmin=5 / KMH, vmax=600 / KMH, step=10 / KMH, tolerance=0.01 / KMH):
    """The lowest speed in [vmin, vmax] at which the centred motion loses stability.

    The largest real part of the eigenvalues is scanned on a grid of ``step``
    and the first sign change refined by Brent's method to ``tolerance``.
    Already unstable at ``vmin`` is no critical speed: the result is then not
    found, with ``unstable_at_vmin`` set.

    Parameters
    ----------
    params : ParameterSet
    vmin, vmax, step, tolerance : float
        [m/s]; defaults 5 to 600 km/h in steps of 10 km/h, refined to 0.01 km/h.

    Returns
    -------
    CriticalSpeed

    Raises
    ------
    RailsimInputError
        Naming the argument at fault; a scan of more than MAX_SPEEDS speeds is refused before it starts.
    """
    parameter_set(params)
    vmin, vmax = check_speed(vmin, "vmin"), check_speed(vmax, "vmax")
    if not vmax > vmin:
        raise RailsimInputError(f"speed range {vmin * KMH:g} to {vmax * KMH:g} km/h: expected vmax > vmin", "vmax")
    step, tolerance = positive(step, "step", "m/s"), positive(tolerance, "tolerance", "m/s")
    if tolerance < MIN_TOLERANCE:
        raise RailsimInputError(f"tolerance = {tolerance:.3g} m/s: finer than the eigenvalues resolve the crossing; "
                                f"expected at least {MIN_TOLERANCE:g} m/s", "tolerance")
    count = (vmax - vmin) / step
    if count > MAX_SPEEDS:
        raise RailsimInputError(
            f"step = {step:.3g} m/s ({step * KMH:.3g} km/h): the scan from {vmin * KMH:g} to {vmax * KMH:g} km/h "
            f"takes {count:.3g} speeds, an eigenvalue problem each (about {checks.duration_text(count * EIGENVALUE_SECONDS)}); "
            f"at most {MAX_SPEEDS}: give a step of at least {(vmax - vmin) / MAX_SPEEDS:.3g} m/s", "step")
    p, vehicle = params.vector(), params.vehicle
    grid = np.append(np.arange(vmin, vmax, step), vmax)
    if max_real_part(p, grid[0], vehicle) >= 0:
        return CriticalSpeed(False, None, vmin, vmax, modes(params, grid[0])[0], unstable_at_vmin=True)
    for low, high in zip(grid[:-1], grid[1:]):
        if max_real_part(p, high, vehicle) >= 0:
            speed = brentq(lambda v: max_real_part(p, v, vehicle), low, high, xtol=tolerance / 4)
            return CriticalSpeed(True, float(speed), vmin, vmax, modes(params, speed)[0])
    return CriticalSpeed(False, None, vmin, vmax)


def root_locus(params, speeds):
    """Eigenvalues over a range of speeds, for a root-locus plot.

    Parameters
    ----------
    params : ParameterSet
    speeds : array_like, shape (s,)
        [m/s], each > 0; at most MAX_SPEEDS.

    Returns
    -------
    eigenvalues : ndarray of complex, shape (s, n_x)
        n_x = 2n + n_z states (n_z internal coordinates, usually 0).
    dominant_body : ndarray of int, shape (s, n_x)
        Index into ``list(bodies())`` of the body holding most of each mode's energy.
    """
    parameter_set(params)
    speeds = check_speeds(speeds)
    p, vehicle = params.vector(), params.vehicle
    mass_diagonal = _mass_diagonal(p, vehicle)
    names = list(bodies(vehicle))
    n, n_x = len(coordinates(vehicle)), generated(vehicle).N_STATES
    eigenvalues = np.empty((len(speeds), n_x), dtype=complex)
    dominant = np.empty((len(speeds), n_x), dtype=int)
    for s, v in enumerate(speeds):
        values, vectors = np.linalg.eig(state_matrix(v, p, vehicle))
        eigenvalues[s] = values
        for k in range(n_x):
            shares = _energy_shares(vectors[:n, k], mass_diagonal, vehicle)
            dominant[s, k] = names.index(max(shares, key=shares.get))
    return eigenvalues, dominant

