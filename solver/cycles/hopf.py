"""The Hopf bifurcation diagram of the vehicle: limit cycles against speed.

Path-following (``railsim.cycles.continuation``) starts at every Hopf point in the
speed range (the first is the linear critical speed) with the critical
eigenvector and frequency, and follows the branch of limit cycles on a
straight track; optionally also the branch through the cycle a simulation
settles on above them. The lowest speed of a stable cycle, at a fold of
cycles, is the nonlinear critical speed.

A laterally symmetric vehicle's vector field is odd (``mirror_symmetric``),
so the cycles born at its Hopf points are mirror symmetric, x(t + T/2) = -x(t),
and their branches are shot over half a period, at half the cost of each flow.
A simulated cycle's branch is shot over whole periods: a cycle found by a run
need not be symmetric (one running on one flange).
"""

import time
from dataclasses import dataclass, replace
from functools import cache

import numpy as np
from scipy.optimize import brentq

from railsim.cycles.continuation import Branch, ContinuationOptions, Flow, continue_from_hopf, continue_from_orbit
from railsim.errors import NumericalError, RailsimInputError
from railsim.time.status import STATUS_TEXT, SUCCESS
from railsim.linear.matrices import state_matrix
from railsim.kernels import kernels
from railsim.layout import DEFAULT_VEHICLE, generated, sidecar
from railsim.cycles.nonlinear import (HuntingNotFound, HuntingRun, end_state, last_amplitudes,
                                      settle_at_or_below)
from railsim.time.simulate import SimulationOptions, check_adhesion, simulate
from railsim import checks
from railsim.checks import callback, flag, number, parameter_set
from railsim.parameters import check_speed_range
from railsim.linear.stability import linear_critical_speed
from railsim.units import KMH
from railsim.warmup import CYCLE_JOBS, ensure_compiled

LINEAR_CEILING = 600 / KMH  # the linear critical speed is sought up to this, or the top of the range [m/s]
HOPF_START_AMPLITUDE = 1e-5  # wheelset displacement of the first orbit next to a Hopf point [m]
SEED_ABOVE_HOPF = 10 / KMH  # the hunting cycle is sought this far above the highest Hopf point [m/s]
# Orbits per branch at most; each branch runs to its first fold next to stable cycles below those of the
# branches before it. Table 1's second Hopf branch needs 101 (five folds, then the fold at 209.44 km/h
# that ends the lowest stable cycles); a simulated cycle's branch may run 90 km/h to its fold.
BRANCH_POINTS = 400
SEED_STEP = 10 / KMH  # where the simulated hunting is not periodic, the next try is this much slower [m/s]
SEED_TRIES = 12  # speeds tried for a periodic simulated cycle at most
SEED_RUN = 10.0  # length of each run that settles the simulated cycle at a speed tried [s]
HUNTING_THRESHOLD = 1e-3  # a run hunts when a wheelset moves more than this (or CYCLE_SHARE of its start) [m]
PERIODIC_SPREAD = 0.01  # a periodic run's times between crossings differ by less than this share
# Newton needs a start close to the cycle along its slowest Floquet direction too (the two bogies'
# relative phase, multiplier 0.998 for the car's small cycle on S1002/UIC60: a correction of
# drift / (1 - 0.998) leaves the range where the flow is near linear, about 0.01 in the norm):
# a run whose state returns to less than SETTLED_DRIFT of itself over a period is settled;
# until then, or SETTLE_LIMIT, runs of SETTLE_CHUNK go on while the drift falls by SETTLE_PROGRESS.
SETTLED_DRIFT = 1e-4  # in shooting's norm (1 mm, its rate at the hunting frequency, ...)
SETTLE_CHUNK = 50.0  # [s]
SETTLE_LIMIT = 500.0  # [s]
SETTLE_PROGRESS = 0.8
CYCLE_SHARE = 0.5  # the corrected cycle keeps at least this share of the simulated amplitude
PUSH = 3e-3  # a run near an unstable cycle is pushed off it this far (largest wheelset displacement) [m]
INTERNAL_SCALE = 1e-3  # typical size of an internal coordinate (a yaw damper's own stroke) for the norms [m]


@cache
def wheelset_y(vehicle=DEFAULT_VEHICLE):
    """State index of each wheelset's lateral displacement y_i, leading first, ndarray (n_wheelsets,)."""
    return generated(vehicle).WHEELSET_LATERAL


class VehicleShooting:
    """The vehicle on a straight track as a shooting problem (``continuation.Shooting``).

    Parameters
    ----------
    p : ndarray
        Generated parameter vector.
    period : float
        Period of the Hopf cycle [s], sets the scale of the velocities.
    rtol, atol : float
        Step-size control of the flow.
    wheelset : int
        0..n_wheelsets - 1: orbits start where this wheelset crosses the track
        centre (y_i = 0, away from the flanges); its lateral velocity there
        sets the size of the first orbit next to a Hopf point.
    y_limit : float
        A wheelset further than this from the track centre [m] ends a flow.
    max_steps : int
        Integration steps per flow at most.
    vehicle : str
        Whose flow (``railsim.kernels``); the sizes are its own.
    symmetric : bool
        Shoot over half a period for orbits of the mirror symmetry x(t + T/2) = -x(t): the map is
        x0 -> -x(T/2) (``mirror_symmetric``: the vehicle's vector field must be odd). A Hopf
        cycle of an odd vector field is such an orbit, and so is its branch of cycles; the
        half-period map's Jacobian H gives the orbit's monodromy matrix H^2 (``Flow.half_period``).
    """

    def __init__(self, p, period, wheelset, rtol=1e-7, atol=1e-10, y_limit=0.05, max_steps=200_000,
                 vehicle=DEFAULT_VEHICLE, symmetric=False):
        self.p, self.vehicle, self.symmetric = p, vehicle, symmetric
        self.shooting = kernels(vehicle).shooting
        self.phase_index = int(wheelset_y(vehicle)[wheelset])
        self.amplitude_index = generated(vehicle).N_COORDINATES + self.phase_index  # x = [q, q', z]
        self.rtol, self.atol, self.y_limit, self.max_steps = rtol, atol, y_limit, max_steps
        # the states' scale, the period, 1 m/s
        self.scale = np.concatenate([state_scale(period, vehicle), [period, 1.0]])

    def flow(self, x0, period, speed, variational):
        if not (period > 0 and speed > 0):
            return Flow(False, f"period {period:g} s, speed {speed:g} m/s", x0, x0, None, None,
                        np.zeros(wheelset_y(self.vehicle).size))
        x0, p = self.shooting.check_flow_arguments(x0, self.p)
        status, x_end, f_end, monodromy, sensitivity, amplitudes, _ = self.shooting.flow(
            x0, period / 2 if self.symmetric else period, speed, p, self.rtol, self.atol, variational,
            self.y_limit, self.max_steps)
        if self.symmetric:  # -x(T/2) and its derivatives; d/dT of x(T/2) is x'(T/2) / 2
            x_end, f_end, monodromy, sensitivity = -x_end, -0.5 * f_end, -monodromy, -sensitivity
        return Flow(status == SUCCESS, STATUS_TEXT[status], x_end, f_end,
                    monodromy if variational else None, sensitivity if variational else None, amplitudes,
                    self.symmetric)


def mirror_symmetric(p, vehicle=DEFAULT_VEHICLE, samples=8, tolerance=1e-9):
    """True if the vehicle's vector field on a straight track is odd, f(-x) = -f(x), as a laterally
    symmetric vehicle's is (every coordinate of the lateral model changes sign in the mirror).

    Checked at ``samples`` states of wheelset displacements up to 10 mm (past the flanges) and
    rates of that size at 5 Hz, at 50 m/s: abs(f(x) + f(-x)) within ``tolerance`` times abs(f(x))
    (contact tables of a symmetric profile pair are odd to the rounding of their geometry).

    Parameters
    ----------
    p : ndarray, shape (n_parameters,)
        Generated parameter vector of ``vehicle``.
    """
    model = generated(vehicle)
    scale = state_scale(0.2, vehicle) * 10
    states = np.random.default_rng(0).uniform(-1.0, 1.0, (samples, model.N_STATES)) * scale
    u = np.zeros(model.N_INPUTS)
    rates, mirrored = np.empty(model.N_STATES), np.empty(model.N_STATES)
    for x in states:
        model.rhs(0.0, x, 50.0, p, u, rates)
        model.rhs(0.0, -x, 50.0, p, u, mirrored)
        if not np.all(np.abs(rates + mirrored) <= tolerance * np.abs(rates) + 1e-300):
            return False
    return True


def state_scale(period, vehicle=DEFAULT_VEHICLE):
    """Shooting's scale of each state of ``vehicle``, ndarray (n_states,): 1 mm (or mrad) for the
    coordinates, its rate at the frequency 1 / ``period`` [s] for the velocities, INTERNAL_SCALE for
    the internal coordinates."""
    model = generated(vehicle)
    n = model.N_COORDINATES
    return np.concatenate([np.full(n, 1e-3), np.full(n, 2e-3 * np.pi / period),
                           np.full(model.N_STATES - 2 * n, INTERNAL_SCALE)])


def hopf_points(p, vmin, vmax, step=2 / KMH, tolerance=1e-4 / KMH, vehicle=DEFAULT_VEHICLE):
    """Speeds in [vmin, vmax] where a complex pair of A(v) crosses into the right half plane.

    ``p`` is the generated parameter vector of ``vehicle``.

    Returns
    -------
    list of float
        [m/s], increasing; the k-th is where the k-th pair's real part turns
        positive, refined by Brent's method to ``tolerance``.
    """
    def real_part(v, k):
        values = np.linalg.eigvals(state_matrix(v, p, vehicle))
        pairs = np.sort(values.real[values.imag > 0])[::-1]
        return pairs[k]

    def unstable_pairs(v):
        values = np.linalg.eigvals(state_matrix(v, p, vehicle))
        return int(np.sum(values.real[values.imag > 0] > 0))

    grid = np.append(np.arange(vmin, vmax, step), vmax)
    counts = [unstable_pairs(v) for v in grid]
    speeds = []
    for (low, high), (c_low, c_high) in zip(zip(grid[:-1], grid[1:]), zip(counts[:-1], counts[1:])):
        for k in range(c_low, c_high):
            speeds.append(float(brentq(real_part, low, high, args=(k,), xtol=tolerance)))
    return sorted(speeds)


def hopf_start(p, speed, amplitude, vehicle=DEFAULT_VEHICLE):
    """A small orbit next to the Hopf point at ``speed``, from the critical eigenvector.

    Parameters
    ----------
    p : ndarray, shape (n_parameters,)
        Generated parameter vector of ``vehicle``.
    speed : float
        A Hopf speed [m/s] (``hopf_points``).
    amplitude : float
        Lateral displacement amplitude of the wheelset that moves most in the mode [m].
    vehicle : str

    Returns
    -------
    x0 : ndarray, shape (n_states,)
        Re(c w), c chosen so that that wheelset crosses the centre (y = 0)
        moving outward with velocity omega * amplitude.
    period : float
        2 pi / omega [s].
    wheelset : int
        0..n_wheelsets - 1, the wheelset that moves most.
    """
    values, vectors = np.linalg.eig(state_matrix(speed, p, vehicle))
    candidates = np.flatnonzero(values.imag > 0)
    k = candidates[np.argmin(np.abs(values.real[candidates]))]
    lateral = wheelset_y(vehicle)
    wheelset = int(np.argmax(np.abs(vectors[lateral, k])))
    index = lateral[wheelset]
    w = vectors[:, k] * (-1j) * np.conj(vectors[index, k]) / abs(vectors[index, k]) ** 2
    x0 = amplitude * w.real
    x0[index] = 0.0
    return x0, 2 * np.pi / values[k].imag, wheelset


def crossing_times(result, wheelset, vehicle=DEFAULT_VEHICLE):
    """Times where ``wheelset`` crosses the track centre outward (y_i turns positive) [s].

    Parameters
    ----------
    result : SimulationResult
        Of ``vehicle``.
    wheelset : int
        0..n_wheelsets - 1.
    vehicle : str

    Returns
    -------
    indices : ndarray of int, shape (k,)
        The first sample after each crossing.
    times : ndarray, shape (k,)
        The crossings, interpolated linearly between samples [s].
    """
    y = result.q[:, wheelset_y(vehicle)[wheelset]]
    indices = np.flatnonzero((y[:-1] < 0) & (y[1:] >= 0)) + 1
    before, after = y[indices - 1], y[indices]
    dt = result.time[indices] - result.time[indices - 1]
    return indices, result.time[indices - 1] - before / (after - before) * dt


def _hermite_weights(f):
    """The cubic Hermite basis at ``f`` in [0, 1], the weights of (x0, dt x0', x1, dt x1'), and their
    derivatives with respect to f."""
    return ((1 + 2 * f) * (1 - f) ** 2, f * (1 - f) ** 2, f * f * (3 - 2 * f), f * f * (f - 1)), \
        (6 * f * (f - 1), (1 - f) * (1 - 3 * f), 6 * f * (1 - f), f * (3 * f - 2))


def crossing_state(result, index, fraction):
    """The state [q, q', z] a ``fraction`` (0..1) of the way from sample ``index - 1`` to ``index``:
    cubic Hermite in q and q' (with their recorded rates q' and q''), linear in z; ndarray (n_states,)."""
    k, f = index - 1, fraction
    dt = result.time[index] - result.time[k]
    (h00, h10, h01, h11), _ = _hermite_weights(f)

    def hermite(x, rate):
        return h00 * x[k] + h10 * dt * rate[k] + h01 * x[index] + h11 * dt * rate[index]

    return np.concatenate([hermite(result.q, result.qd), hermite(result.qd, result.qdd),
                           (1 - f) * result.internal[k] + f * result.internal[index]])


def _crossing_fraction(result, index, column):
    """Where q[:, column] crosses zero between samples ``index - 1`` and ``index``, as a fraction of
    the interval: the root of its cubic Hermite (``crossing_state``), by Newton from the chord's."""
    k = index - 1
    dt = result.time[index] - result.time[k]
    ends = np.array([result.q[k, column], dt * result.qd[k, column], result.q[index, column],
                     dt * result.qd[index, column]])
    f = -ends[0] / (ends[2] - ends[0])
    for _ in range(3):
        weights, slopes = _hermite_weights(f)
        slope = np.dot(slopes, ends)
        if slope != 0.0:
            f = min(1.0, max(0.0, f - np.dot(weights, ends) / slope))
    return f


def cycle_start(result, wheelset, spread=PERIODIC_SPREAD, count=6, vehicle=DEFAULT_VEHICLE):
    """A point of a simulated limit cycle where ``wheelset`` crosses the centre outward.

    Parameters
    ----------
    result : SimulationResult
        A run of ``vehicle`` settled on the cycle at constant speed, sampled finely (1 kHz or more).
    wheelset : int
        0..n_wheelsets - 1.
    spread : float
        The run is periodic when its last ``count`` times between crossings
        differ by less than this share of their mean.
    count : int
    vehicle : str

    Returns
    -------
    x0 : ndarray, shape (n_states,)
        The state at the last crossing (``crossing_state``), with y_i = 0.
    period : float
        The mean time between the last ``count`` crossings [s].
    drift : float
        How far the state at the last crossing is from the one a period before, in shooting's
        norm (``state_scale``): 0 on a closed cycle.

    Raises
    ------
    ValueError
        Fewer than ``count`` cycles in the run, or not periodic.
    """
    indices, times = crossing_times(result, wheelset, vehicle)
    if indices.size < count + 1:
        raise ValueError(f"fewer than {count} cycles in the run")
    periods = np.diff(times[-count - 1:])
    variation = (periods.max() - periods.min()) / periods.mean()
    if variation > spread:
        raise ValueError(f"not periodic: the times between crossings vary by {variation:.1%}")
    column = wheelset_y(vehicle)[wheelset]
    last, previous = (crossing_state(result, i, _crossing_fraction(result, i, column)) for i in indices[-2:][::-1])
    period = float(periods.mean())
    drift = float(np.linalg.norm((last - previous) / state_scale(period, vehicle)))
    last[column] = 0.0
    return last, period, drift


class NoBifurcation(NumericalError):
    """The speed range holds no Hopf point."""


@dataclass(frozen=True)
class DiagramBranch:
    """A branch of the diagram and where it came from.

    Attributes
    ----------
    label : str
        "hopf 1", "hopf 2", ... (from the k-th Hopf point) or "cycle" (from
        the hunting cycle a simulation settles on at the top speed).
    start_speed : float
        [m/s].
    branch : Branch
    """

    label: str
    start_speed: float
    branch: Branch


@dataclass
class HopfDiagram:
    """Limit cycles against speed: the branches, their folds and the critical speeds.

    Attributes
    ----------
    smoothing : float
        Flange smoothing width used for the path [m].
    speed_range : tuple of float
        [m/s].
    linear_critical_speed : float
        [m/s].
    hopf_speeds : list of float
        [m/s].
    branches : list of DiagramBranch
    brute : TimeDomainResult or None
        The brute-force runs overlaid on the diagram.
    hunting : HuntingRun or None
        The run settled on the hunting cycle at ``hunting_start`` (None if
        it does not hunt there, or no branch was seeded).
    compute_seconds : float
        Of the path-following.
    vehicle : str
        Whose cycles (the orbits' states are its ``x = [q, q', z]``).
    """

    smoothing: float
    speed_range: tuple
    linear_critical_speed: float
    hopf_speeds: list
    branches: list
    brute: object = None
    hunting: object = None
    compute_seconds: float = 0.0
    vehicle: str = DEFAULT_VEHICLE

    def plot(self, flange_clearance=None, title=""):
        """The cycles' amplitude against speed, stable and unstable, with the folds and the linear
        critical speed (paper Fig. 9); ``flange_clearance`` [m] draws the flange. Returns a Figure."""
        from railsim.report.plots import hopf_figure

        return hopf_figure(self, flange_clearance, title=title)

    @property
    def hunting_start(self):
        """Where the hunting cycle is sought: SEED_ABOVE_HOPF above the highest Hopf point,
        at most the top of the range [m/s]."""
        return min(self.speed_range[1], max(self.hopf_speeds) + SEED_ABOVE_HOPF)

    @property
    def seed_speed(self):
        """Where the hunting cycle was found (``hunting.speed``; lower than ``hunting_start`` where the
        cycle there leaves the model's range), else ``hunting_start`` [m/s]."""
        return self.hunting.speed if self.hunting is not None else self.hunting_start

    @property
    def nonlinear_critical_speed(self):
        """The lowest speed of a stable limit cycle on any branch [m/s], or None."""
        speeds = [b.branch.lowest_stable_speed() for b in self.branches]
        speeds = [s for s in speeds if s is not None]
        return min(speeds) if speeds else None

    def lowest_sustained_speed(self, min_amplitude):
        """The lowest speed of a stable cycle whose amplitude (the largest wheelset's) is at least
        ``min_amplitude`` [m], on the branches followed: (speed [m/s], branch label), or (None, None)."""
        found = [(b.branch.lowest_stable_speed(min_amplitude), b.label) for b in self.branches]
        found = [item for item in found if item[0] is not None]
        return min(found) if found else (None, None)

    def folds(self):
        """(label, Fold) for every fold of cycles, by speed."""
        found = [(b.label, fold) for b in self.branches for fold in b.branch.folds]
        return sorted(found, key=lambda item: item[1].orbit.speed)

    def rows(self):
        """The diagram as table rows (dicts), path orbits then brute-force runs."""
        rows = []
        for b in self.branches:
            for k, orbit in enumerate(b.branch.orbits):
                rows.append(_row("path", b.label, k, orbit.speed, orbit.amplitudes, orbit.period,
                                 orbit.stable, orbit.leading_multiplier))
        if self.brute is not None:
            for k, run in enumerate(self.brute.runs):
                rows.append(_row("brute", "brute force", k, run.speed, run.amplitudes, None,
                                 run.hunting, None))
        return rows

    def to_dict(self):
        """JSON-ready summary (no orbit states)."""
        nonlinear = self.nonlinear_critical_speed
        return {
            "method": "path",
            "linear_critical_speed_kmh": self.linear_critical_speed * KMH,
            "nonlinear_critical_speed_kmh": None if nonlinear is None else nonlinear * KMH,
            "hopf_speeds_kmh": [v * KMH for v in self.hopf_speeds],
            "flange_smoothing_m": self.smoothing,
            "speed_range_kmh": [v * KMH for v in self.speed_range],
            "folds": [{"branch": label, "speed_kmh": f.orbit.speed * KMH,
                       "amplitude_mm": f.orbit.amplitude * 1e3, "period_s": f.orbit.period,
                       "ends_stable_cycles": f.bounds_stable} for label, f in self.folds()],
            "branches": [{"label": b.label, "start_speed_kmh": b.start_speed * KMH,
                          "orbits": len(b.branch.orbits), "outcome": b.branch.outcome,
                          "message": b.branch.message,
                          "hopf_speed_kmh": None if b.branch.hopf_speed is None else b.branch.hopf_speed * KMH}
                         for b in self.branches],
            "compute_seconds": self.compute_seconds,
        }


def _row(method, branch, index, speed, amplitudes, period, stable, multiplier):
    row = {"method": method, "branch": branch, "index": index, "speed_kmh": speed * KMH,
           "amplitude_mm": float(np.max(amplitudes)) * 1e3}
    row.update({f"amplitude_y{i + 1}_mm": float(a) * 1e3 for i, a in enumerate(amplitudes)})
    row.update({"period_s": period, "frequency_hz": None if period is None else 1 / period,
                "stable": bool(stable), "leading_multiplier": multiplier})
    return row


def path_parameters(params, smoothing):
    """The parameter set for path-following: the flange corners rounded by the set's own
    ``flange_smoothing`` or, where that is 0, by ``smoothing`` [m]."""
    width = params["flange_smoothing"] or number(smoothing, "smoothing", "m")
    if not 0 < width < params["delta_fl"]:
        raise RailsimInputError(f"flange smoothing {width * 1e3:g} mm: expected a width > 0 and below the "
                                f"flange clearance delta_fl = {params['delta_fl'] * 1e3:g} mm, e.g. 0.1 mm",
                                "smoothing")
    return params.with_values(flange_smoothing=width)


def hopf_diagram(params, vmin=None, vmax=None, smoothing=1e-4, max_points=BRANCH_POINTS, seed=True,
                 stop_at_fold=False, progress=None, follow_seed=True):
    """Follow the limit cycles from every Hopf point in [vmin, vmax], and through the hunting cycle.

    Parameters
    ----------
    params : ParameterSet
    vmin, vmax : float, optional
        Speed range [m/s]; default 0.5 and 1.15 times the linear critical speed.
    smoothing : float
        Flange smoothing width for the path [m] (used when the set's own is 0).
    max_points : int
        Orbits per branch at most (the simulated cycle's branch too, which may
        run far before its fold).
    seed : bool
        Also follow the branch through the cycle a simulation settles on at
        the top of the range (or 10 km/h above the highest Hopf point), or
        lower where that run is not periodic (``cycle_branch``).
    stop_at_fold : bool
        End each branch at its first fold next to stable cycles below the
        lowest stable cycle of the branches before it: enough for the
        nonlinear critical speed where the cycles born at a Hopf point turn
        stable there (a subcritical Hopf bifurcation).
    progress : callable, optional
        Called as ``progress(label, orbit)`` after each orbit.
    follow_seed : bool
        With ``seed``, follow the simulated cycle's branch; False settles the
        run (``diagram.hunting``) and leaves following its branch to the
        caller, who may not need it (``critical.established_speed``).

    Returns
    -------
    HopfDiagram

    Raises
    ------
    NoBifurcation
        If no complex pair crosses into the right half plane in the range.
    RailsimInputError
        Naming the argument at fault.
    """
    start_time = time.perf_counter()
    parameter_set(params)
    vmin, vmax = check_speed_range(vmin, vmax)
    checks.count(max_points, "max_points", 2)
    seed, stop_at_fold = flag(seed, "seed"), flag(stop_at_fold, "stop_at_fold")
    follow_seed = flag(follow_seed, "follow_seed")
    callback(progress, call="progress(label, orbit)")
    params = path_parameters(params, smoothing)
    check_adhesion(params)
    ensure_compiled(params, CYCLE_JOBS)  # at once, before the path needs them one by one
    p = params.vector()
    critical = linear_critical_speed(params, vmax=max(LINEAR_CEILING, vmax or 0.0))
    if not critical.found:
        raise NoBifurcation(f"{critical.outcome}: no Hopf bifurcation to follow")
    at_fault = "vmin" if vmin is not None else "vmax"  # the one given, against the other's default
    vmin = 0.5 * critical.speed if vmin is None else vmin
    vmax = 1.15 * critical.speed if vmax is None else vmax
    if not vmax > vmin:
        raise RailsimInputError(f"speed range {vmin * KMH:g} to {vmax * KMH:g} km/h: expected vmax > vmin",
                                at_fault)
    vehicle = params.vehicle
    hopf = hopf_points(p, vmin, vmax, vehicle=vehicle)
    if not hopf:
        raise NoBifurcation(f"no Hopf bifurcation between {vmin * KMH:g} and {vmax * KMH:g} km/h (the linear "
                            f"critical speed is {critical.speed_kmh:.2f} km/h); widen the speed range (vmin, vmax)")
    options = ContinuationOptions(speed_range=(vmin, vmax), max_points=max_points, stop_at_fold=stop_at_fold)
    diagram = HopfDiagram(params["flange_smoothing"], (vmin, vmax), critical.speed, hopf, [], vehicle=vehicle)
    symmetric = mirror_symmetric(p, vehicle)  # then every Hopf branch is of symmetric cycles: half periods
    for k, speed in enumerate(hopf):
        x0, period, wheelset = hopf_start(p, speed, HOPF_START_AMPLITUDE, vehicle)
        label = f"hopf {k + 1}"
        branch = continue_from_hopf(VehicleShooting(p, period, wheelset, vehicle=vehicle, symmetric=symmetric), x0,
                                    period, speed, options, _labelled(progress, label))
        diagram.branches.append(DiagramBranch(label, speed, branch))
        lowest = branch.lowest_stable_speed()
        if lowest is not None and lowest < options.stop_below:
            options = replace(options, stop_below=lowest)  # a later branch's fold above it changes nothing
    if seed:
        diagram.hunting = settled_hunting(params, diagram.hunting_start, critical.speed - SEED_ABOVE_HOPF)
        if diagram.hunting is not None and follow_seed:
            diagram.branches.append(cycle_branch(params, diagram.hunting, options, "cycle",
                                                 _labelled(progress, "cycle"), not stop_at_fold))
    diagram.compute_seconds = time.perf_counter() - start_time
    return diagram


def _labelled(progress, label):
    return None if progress is None else (lambda orbit: progress(label, orbit))


def settled_hunting(params, speed, floor=None):
    """The hunting cycle a simulation settles on at ``speed`` [m/s], or as far below it as
    ``nonlinear.settle_at_or_below`` goes (down to ``floor``), or None.

    Returns
    -------
    HuntingRun or None
        None if the vehicle does not hunt there; its ``speed`` is where it settled.
    """
    try:
        speed, settled, amplitudes = settle_at_or_below(params, speed, floor)
    except HuntingNotFound:
        return None
    return HuntingRun(speed, amplitudes, True, end_state(settled))


def cycle_branch(params, run, options, label="cycle", progress=None, both_ways=False):
    """The branch through the periodic cycle a simulation settles on, from a hunting run down.

    Where the run at ``run.speed`` is not periodic (the two bogies hunting
    apart, or a cycle not yet settled), or its cycle does not close, the
    speed steps down by SEED_STEP, each run starting from the last one's end,
    until a run is periodic and Newton's method turns it into a stable cycle
    with at least CYCLE_SHARE of its amplitude (not the centred motion,
    which closes for any period, nor an unstable cycle nearby).

    Parameters
    ----------
    params : ParameterSet
        Smoothed for the path (``path_parameters``).
    run : HuntingRun
        A hunting state and its speed.
    options : ContinuationOptions
        Its speed range's bottom is the lowest speed tried.
    label : str
    progress : callable, optional
        Called as ``progress(orbit)``.
    both_ways : bool
        Also follow the branch toward higher speeds.

    Returns
    -------
    DiagramBranch
        With no orbits, and the reason in the branch's message, if no
        periodic cycle was found.
    """
    p = params.vector()
    speed, state, tried = run.speed, run.state, []
    for _ in range(SEED_TRIES):
        if speed < options.speed_range[0]:
            break
        coarse = simulate(params, SimulationOptions(speed=speed, duration=SEED_RUN, initial=state))
        if not coarse.success:
            tried.append(f"{speed * KMH:.1f} km/h: the run {coarse.message}")
            break
        amplitudes = last_amplitudes(coarse, 1.0)
        if amplitudes.max() < min(HUNTING_THRESHOLD, CYCLE_SHARE * run.amplitude):
            tried.append(f"{speed * KMH:.1f} km/h: the hunting died out")
            break
        wheelset = int(np.argmax(amplitudes))
        branch = _try_cycle(params, p, coarse, speed, wheelset, amplitudes.max(), options, progress, both_ways)
        if branch.orbits:
            return DiagramBranch(label, speed, branch)
        tried.append(f"{speed * KMH:.1f} km/h: {branch.message}")
        speed, state = speed - SEED_STEP, end_state(coarse)
    message = "no periodic simulated cycle to follow (" + "; ".join(tried) + ")"
    return DiagramBranch(label, run.speed, Branch(outcome="degenerate", message=message))


def _try_cycle(params, p, coarse, speed, wheelset, amplitude, options, progress, both_ways):
    """The branch through the cycle of a settled run, or an empty Branch saying why not.

    A run can linger near a weakly unstable cycle (the two bogies' hunting
    drifts slowly from one phase relation to another): Newton then finds
    that cycle. The run is then pushed off it along its unstable Floquet
    direction, both ways, and each push settles and is tried again.
    """
    branch = _cycle_from_run(params, p, coarse, speed, wheelset, amplitude, options, progress, both_ways)
    if branch.orbits or branch.rejected is None or branch.rejected.stable:
        return branch
    for push in _unstable_pushes(p, branch.rejected, wheelset, params.vehicle):
        state = dict(zip(sidecar(params.vehicle)["states"], map(float, push)))
        pushed = simulate(params, SimulationOptions(speed=speed, duration=SEED_RUN, initial=state))
        if not pushed.success:
            continue
        retry = _cycle_from_run(params, p, pushed, speed, wheelset, amplitude, options, progress, both_ways)
        if retry.orbits:
            return retry
    return branch


def _cycle_from_run(params, p, coarse, speed, wheelset, amplitude, options, progress, both_ways):
    """The branch through the cycle of a settled run (fine resampling, Newton), or an empty Branch."""
    vehicle = params.vehicle
    try:
        indices, times = crossing_times(coarse, wheelset, vehicle)
        estimate = float(np.median(np.diff(times[-7:]))) if indices.size >= 3 else 0.2
        x0, period = _settled_start(params, speed, end_state(coarse), wheelset, estimate)
    except ValueError as exc:
        return Branch(outcome="degenerate", message=str(exc))
    return continue_from_orbit(VehicleShooting(p, period, wheelset, vehicle=vehicle), x0, period, speed, options, progress,
                               both_ways=both_ways, min_amplitude=CYCLE_SHARE * amplitude, require_stable=True)


def _settled_start(params, speed, state, wheelset, estimate):
    """``cycle_start`` of a fine run (2 kHz, ten periods of about ``estimate`` [s]) from ``state``,
    after settling runs where the cycle still drifts (SETTLED_DRIFT, SETTLE_CHUNK, SETTLE_LIMIT);
    ValueError from ``cycle_start`` or where a run fails."""
    settled, previous = 0.0, np.inf
    while True:
        fine = simulate(params, SimulationOptions(speed=speed, duration=max(1.0, 10 * estimate),
                                                  sample_rate=2000.0, initial=state))
        if not fine.success:
            raise ValueError(f"the fine run {fine.message}")
        x0, period, drift = cycle_start(fine, wheelset, vehicle=params.vehicle)
        if drift <= SETTLED_DRIFT or settled >= SETTLE_LIMIT or drift > SETTLE_PROGRESS * previous:
            return x0, period
        longer = simulate(params, SimulationOptions(speed=speed, duration=SETTLE_CHUNK, initial=end_state(fine)))
        if not longer.success:
            raise ValueError(f"the settling run {longer.message}")
        settled, previous, state = settled + SETTLE_CHUNK, drift, end_state(longer)


def _unstable_pushes(p, orbit, wheelset, vehicle=DEFAULT_VEHICLE):
    """The states of an unstable orbit pushed PUSH along its leading Floquet direction, both ways.

    Returns
    -------
    list of ndarray, shape (n_states,)
        Empty if the flow fails.
    """
    problem = VehicleShooting(p, orbit.period, wheelset, vehicle=vehicle)
    result = problem.flow(orbit.state, orbit.period, orbit.speed, True)
    if not result.ok:
        return []
    values, vectors = np.linalg.eig(result.monodromy)
    direction = vectors[:, np.argmax(np.abs(values))].real
    size = np.max(np.abs(direction[wheelset_y(vehicle)]))
    if not size > 0:
        return []
    direction *= PUSH / size
    return [orbit.state + direction, orbit.state - direction]
