"""Time response of the vehicle on a track: options, the run, and its result."""

import math
import signal
import threading
from collections.abc import Mapping
from contextlib import contextmanager
from dataclasses import asdict, dataclass, field, replace

import numpy as np


from railsim.inputs.damper_laws import DamperLaw, no_law
from railsim.units import KMH
from railsim import checks
from railsim.checks import number, positive, problem
from railsim.errors import RailsimInputError
from railsim.kernels import time_loops
from railsim.time.records import STRAIGHT, DamperInput, StepControl, TrackInput
from railsim.warmup import ensure_compiled
from railsim.time.status import NOT_FINITE, OUT_OF_RANGE, STATUS_TEXT, SUCCESS, YAW_LIMIT
from railsim.time.tableaus import DOP853_RADIUS
from railsim.linear.matrices import state_matrix
from railsim.layout import DEFAULT_VEHICLE, coordinates, generated, sidecar, wheelset_positions
from railsim.parameters import check_speed
from railsim.time.results import SimulationResult
from railsim.inputs.geometry import DesignedTrack, design_rows
from railsim.inputs.track import FlatTrack
from railsim.inputs.track import _Track as Track  # the base of every track make_track builds

METHODS = {"dopri5": 0, "rk4": 1, "rosenbrock": 2, "dop853": 3, "bdf": 4}
AUTO = "auto"  # the default: dopri5, dop853, bdf or rosenbrock, by ``choose_method``
# ``choose_method``: an implicit method where dopri5's stability limit on the run's stiffest mode is below
# AUTO_STEP (rtol / 1e-3)^AUTO_EXPONENT [s]: the crossover of rosenbrock's and dopri5's times at equal
# rtol, measured on the paper's car at 10 to 200 km/h and rtol 1e-3 to 1e-6 (docs/guide/benchmarks.md,
# "Where the implicit method pays"). bdf, 1.3 to 12 x faster than rosenbrock on the same runs, is also
# faster than dopri5 wherever rosenbrock is, so the rule holds for it too (conservatively: bdf's own
# crossover lies at higher speeds).
AUTO_STEP, AUTO_EXPONENT = 1.8e-3, 0.25
# ... and where it is not, dop853 at rtol <= DOP853_RTOL: from there it is the faster of the two at equal
# rtol on the peer benchmark's periodic (200 km/h) and hunting (230 km/h) runs, in three runs of each
# (docs/guide/benchmarks.md, "Where dop853 pays"); at 1e-9 the two are level.
DOP853_RTOL = 1e-10
DOPRI5_RADIUS = 3.3  # h |lambda| at the edge of dopri5's stability region on the negative real axis
CHUNK_SECONDS = 0.5  # simulated time between progress reports [s]
RK4_SAFETY = 0.5  # rk4's step is at most this fraction of its stability limit (for accuracy as well)
RK4_SPEEDS = 5  # speeds of a ramp at which the stability limit is evaluated
RK4_MAX_STEPS = 1e9  # more fixed steps than this in one run are refused (hours of computing)
def sample_bytes(vehicle=DEFAULT_VEHICLE):
    """One output sample as recorded: time, state, x', inputs [B]."""
    model = generated(vehicle)
    return 8 * (1 + 2 * model.N_STATES + model.N_INPUTS)


SAMPLE_BYTES = sample_bytes()  # the paper's car
MEMORY_SHARE = 0.5  # a run may use at most this share of the memory available
ERROR_CHECK_FACTOR = 10.0  # the companion run of ``check_error``: tolerances this much tighter
ERROR_SHARE = 1e-3  # a result is established if its error estimate is within this share of each signal
ERROR_FLOOR = 1e-9  # ... plus this [m, rad] (the default atol)
TIGHTEST_RTOL = 1e-14  # no companion run below this relative tolerance (rounding dominates)


@dataclass(frozen=True, kw_only=True)
class SimulationOptions:
    """What to simulate, validated on creation.

    Attributes
    ----------
    speed : float
        Speed at t = 0 [m/s].
    duration : float
        [s].
    acceleration : float
        Rate of change of the speed [m/s^2]; the speed must stay > 0.
    linear : bool
        The linear model (eps = 1, no flange) instead of the nonlinear one.
    method : str
        ``"auto"`` (by ``choose_method``), ``"dopri5"`` (explicit, adaptive, ``railsim.time.integrate``),
        ``"dop853"`` (explicit, adaptive, of order 8, for tight tolerances), ``"rosenbrock"`` (linearly
        implicit, adaptive, for stiff runs), ``"bdf"`` (implicit multistep of variable order, adaptive, for
        stiff runs) or ``"rk4"`` (fixed step).
    rtol, atol : float
        Tolerances of the adaptive methods.
    sample_rate : float
        Output samples per second [Hz].
    substeps : int
        rk4 steps per output interval, at least; ``simulate`` raises them to keep the step
        within ``RK4_SAFETY`` of RK4's stability limit (``fixed_step``).
    initial : dict of str to float
        Initial values by coordinate (``"y_1"``) or velocity (``"y_1_d"``) name; others 0.
    max_wheelset_displacement : float
        A wheelset further from the track centre [m] ends the run as diverged.
    """

    speed: float
    duration: float
    acceleration: float = 0.0
    linear: bool = False
    method: str = AUTO
    rtol: float = 1e-6
    atol: float = 1e-9
    sample_rate: float = 200.0
    substeps: int = 10
    initial: dict = field(default_factory=dict)
    max_wheelset_displacement: float = 0.05

    def __post_init__(self):
        problems = []
        units = {"speed": "m/s", "duration": "s", "sample_rate": "Hz", "max_wheelset_displacement": "m"}
        for name in ("speed", "duration", "sample_rate", "rtol", "atol", "max_wheelset_displacement"):
            problems.append(problem(positive, getattr(self, name), name, units.get(name, "")))
        problems.append(problem(number, self.acceleration, "acceleration", "m/s^2"))
        problems = [p for p in problems + [problem(checks.flag, self.linear, "linear")] if p]
        if not problems and (speed_problem := problem(check_speed, self.speed)):
            problems.append(speed_problem)
        if not problems and self.speed + self.acceleration * self.duration <= 0:
            problems.append(f"the speed falls to {KMH * (self.speed + self.acceleration * self.duration):g} km/h "
                            f"by the end of the run; expected it to stay > 0 (shorten the run or the deceleration)")
        elif not problems and not math.isfinite(self.duration * self.sample_rate):
            problems.append(f"duration {self.duration:g} s at {self.sample_rate:g} Hz: more output samples "
                            "than can be counted; shorten the run or lower the sample rate")
        elif not problems and round(self.duration * self.sample_rate) < 1:
            problems.append(f"duration {self.duration:g} s is shorter than one output interval "
                            f"(sample rate {self.sample_rate:g} Hz); run longer or sample faster")
        if isinstance(self.rtol, float) and not TIGHTEST_RTOL <= self.rtol < 1:
            problems.append(f"rtol = {self.rtol:g}: expected a relative tolerance from {TIGHTEST_RTOL:g} (below it "
                            "rounding dominates the error estimate) to below 1, e.g. 1e-6")
        if not isinstance(self.method, str) or self.method not in (AUTO, *METHODS):
            problems.append(f"method {self.method!r}: expected one of {', '.join((AUTO, *METHODS))}")
        if isinstance(self.substeps, bool) or not (isinstance(self.substeps, int) and self.substeps >= 1):
            problems.append(f"substeps = {self.substeps!r}: expected an integer >= 1")
        if not isinstance(self.initial, Mapping) or not all(isinstance(k, str) for k in self.initial):
            problems.append(f"initial = {self.initial!r}: expected a dict of coordinate or velocity name -> "
                            "value, e.g. {'y_1': 0.005}")
        else:  # the names are the vehicle's: `initial_state` checks them
            problems.extend(problem(number, value, f"initial value {name}") for name, value in self.initial.items())
        problems = [p for p in problems if p]
        if problems:
            raise RailsimInputError("; ".join(problems))

    def sample_count(self):
        """Output samples of the run, both ends included (a float: it may be astronomically large)."""
        return math.floor(self.duration * self.sample_rate + 0.5) + 1.0

    def distance(self):
        """Distance the leading wheelset travels over the run [m]."""
        return self.duration * (self.speed + 0.5 * self.acceleration * self.duration)

    def output_times(self):
        """Output times [s], ndarray from 0 to duration at ``sample_rate``."""
        count = int(round(self.duration * self.sample_rate))
        return np.linspace(0.0, count / self.sample_rate, count + 1)

    def initial_state(self, vehicle=DEFAULT_VEHICLE):
        """x0 of ``vehicle``, ndarray of shape (n_states,); RailsimInputError for a name it lacks."""
        states = sidecar(vehicle)["states"]
        unknown = [name for name in self.initial if name not in states]
        if unknown:
            raise RailsimInputError(f"initial values for {', '.join(unknown)}: vehicle '{vehicle}' has no such "
                                    f"coordinate; its coordinates are {', '.join(coordinates(vehicle))}", "initial")
        x0 = np.zeros(len(states))
        for name, value in self.initial.items():
            x0[states.index(name)] = value
        return x0


def available_memory():
    """Memory available to a new allocation [B]: MemAvailable of /proc/meminfo, else the
    physical memory; None if neither is known."""
    try:
        with open("/proc/meminfo") as handle:
            for line in handle:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        import os

        return os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (AttributeError, ValueError, OSError):
        return None


def check_memory(samples, bytes_per_sample, what="the run"):
    """Refuse a run whose results would not fit in memory, before any computation.

    Parameters
    ----------
    samples : float
        Output samples held at once.
    bytes_per_sample : float
        Memory per sample [B] over every copy held at the peak.
    what : str
        What needs it, for the message.

    Raises
    ------
    RailsimInputError
        If the estimate exceeds ``MEMORY_SHARE`` of the available memory.
    """
    need = samples * bytes_per_sample
    available = available_memory()
    if available is not None and need > MEMORY_SHARE * available:
        raise RailsimInputError(
            f"{what} would hold {samples:.4g} output samples, about {_size(need)} in memory, more than "
            f"{MEMORY_SHARE:.0%} of the {_size(available)} available; lower the sample rate or the "
            f"duration (at most about {MEMORY_SHARE * available / bytes_per_sample:.3g} samples)")


def _size(n_bytes):
    for unit, scale in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6)):
        if n_bytes >= scale:
            return f"{n_bytes / scale:.3g} {unit}"
    return f"{n_bytes / 1e3:.3g} kB"


def result_bytes_per_sample(copies=1, vehicle=DEFAULT_VEHICLE):
    """Peak memory per output sample of ``copies`` results [B]: each one's recorded chunks and
    their concatenation (the result), with the chunks freed after each run."""
    return sample_bytes(vehicle) * (copies + 1)


@contextmanager
def deferred_interrupt():
    """Hold Ctrl-C (SIGINT) while compiled code runs; yields a function that says if it came.

    numba code cannot be interrupted safely: a KeyboardInterrupt raised while it runs surfaces
    as a SystemError. Inside this block SIGINT only sets a flag, which the caller checks
    between chunks and answers with KeyboardInterrupt. Outside the main thread (where
    signals cannot be handled) it does nothing.
    """
    if threading.current_thread() is not threading.main_thread():
        yield lambda: False
        return
    caught = []
    previous = signal.signal(signal.SIGINT, lambda signum, frame: caught.append(signum))
    try:
        yield lambda: bool(caught)
    finally:
        signal.signal(signal.SIGINT, previous if previous is not None else signal.default_int_handler)


@dataclass(frozen=True)
class ErrorCheck:
    """A run's global error, estimated by a companion run of higher accuracy.

    Attributes
    ----------
    established : bool
        True if every coordinate's estimated error is within ``ERROR_SHARE`` of its largest
        value plus ``ERROR_FLOOR``.
    companion : str
        How the companion run was made more accurate.
    coordinate : str
        The coordinate with the largest error relative to its allowance (the companion's
        message if it did not finish).
    error : float
        Its estimated error: the largest difference of the two runs [m or rad].
    scale : float
        Its largest absolute value over the run [m or rad].
    time : float
        When the difference was largest [s].
    """

    established: bool
    companion: str
    coordinate: str = ""
    error: float = 0.0
    scale: float = 0.0
    time: float = 0.0

    def to_dict(self):
        """JSON-ready: every attribute."""
        return asdict(self)

    def describe(self):
        """One sentence: the estimate, or why the result is not established."""
        if not math.isfinite(self.error):
            return f"a run with {self.companion} did not finish ({self.coordinate}) where this one did"
        share = f"{100 * self.error / self.scale:.2g} % of its range" if self.scale > 0 else "its range is 0"
        return (f"a run with {self.companion} differs from this one by at most {self.error:.3g} in "
                f"{self.coordinate} (at t = {self.time:.4g} s; {share})")


def check_error(params, options, result, track=None, damper=None, geometry=None):
    """Estimate ``result``'s global error by running it again more accurately.

    dopri5's error control bounds the error of each step; the error at the end of a run can be
    far larger where the motion amplifies small differences (flange impacts, chaotic motion).
    The companion run uses tolerances ``ERROR_CHECK_FACTOR`` x tighter (rk4: twice the
    substeps); its difference from ``result`` estimates ``result``'s error (global error
    follows the tolerance), and the result is established if it stays within ``ERROR_SHARE``
    of every coordinate's range plus ``ERROR_FLOOR``.

    Parameters
    ----------
    params, options, track, damper, geometry
        As given to ``simulate`` for ``result``.
    result : SimulationResult
        A successful run.

    Returns
    -------
    ErrorCheck
    """
    if options.method == "rk4":
        substeps = 2 * result.fixed_step["substeps"]
        companion, how = replace(options, substeps=substeps), f"rk4 at {substeps} steps per sample"
    else:
        check_error_checkable(options)
        rtol, atol = options.rtol / ERROR_CHECK_FACTOR, options.atol / ERROR_CHECK_FACTOR
        companion, how = replace(options, rtol=rtol, atol=atol), f"rtol {rtol:.3g}, atol {atol:.3g}"
    other = simulate(params, companion, track, damper=damper, geometry=geometry)
    names = coordinates(params.vehicle)
    if not other.success:
        return ErrorCheck(established=False, companion=how, coordinate=other.message, error=math.inf,
                          scale=0.0, time=other.t_end)
    difference = np.abs(result.q - other.q)
    error, scale = difference.max(axis=0), np.abs(other.q).max(axis=0)
    allowance = ERROR_SHARE * scale + ERROR_FLOOR
    k = int(np.argmax(error / allowance))
    return ErrorCheck(established=bool(error[k] <= allowance[k]), companion=how, coordinate=names[k],
                      error=float(error[k]), scale=float(scale[k]),
                      time=float(result.time[int(np.argmax(difference[:, k]))]))


def check_track(track):
    """``track`` if it is a track of ``railsim.make_track`` or None, else RailsimInputError naming it."""
    if track is not None:
        checks.instance(track, Track, "track", "a track (railsim.make_track(kind, ...)) or None")
    return track


def check_error_checkable(options):
    """Refuse, before any run, tolerances too tight for `check_error`'s companion run.

    Raises
    ------
    RailsimInputError
        rtol below ``ERROR_CHECK_FACTOR`` x ``TIGHTEST_RTOL``: the companion would run below the
        floor where rounding dominates, and could not estimate the error.
    """
    floor = ERROR_CHECK_FACTOR * TIGHTEST_RTOL
    if options.method != "rk4" and options.rtol < floor * (1 - 1e-12):
        raise RailsimInputError(f"rtol = {options.rtol:g} with the error check: its companion run "
                                f"{ERROR_CHECK_FACTOR:g} x tighter would be below {TIGHTEST_RTOL:g}, where rounding "
                                f"dominates; give rtol >= {floor:g} or run without the error check", "rtol")


def failure_advice(result):
    """What a failed run's status means for its model and what to change, one sentence."""
    linear = result.options["linear"]
    if result.status in (NOT_FINITE, OUT_OF_RANGE) and linear:
        return ("Above the critical speed the linear model grows without bound: use the nonlinear model, "
                "a lower speed or a shorter run")
    if result.status == OUT_OF_RANGE:
        limit = 1e3 * result.options["max_wheelset_displacement"]
        return (f"A wheelset went more than {limit:g} mm from the track centre, far beyond the flange "
                f"clearance, or yawed more than {YAW_LIMIT:g} rad: the vehicle derails or climbs the flange, "
                f"which the model (no wheel lift, small angles) does not cover; lower the speed, the track "
                f"irregularity or the initial offsets, or check the flange and suspension parameters")
    if result.status == NOT_FINITE:
        if result.options["method"] == "rk4":
            return "The fixed rk4 step did not hold the model; use dopri5 or check the parameters"
        return ("The state became infinite or NaN: the parameters make the model extreme (check the "
                "stiffnesses and masses) or the tolerances are too loose; tighten rtol/atol")
    return ("The model is too stiff for the error control at these tolerances: check the stiffness "
            "parameters, or loosen rtol/atol")


def check_adhesion(params, fix=""):
    """Raise RailsimInputError unless mu Q > 0, the nonlinear model's adhesion limit, and, on contact
    tables, mu tan(delta) < 1 at their steepest contact angle; ``fix`` ends the first message.

    On the tables each wheel's normal and creep forces carry its load together (docs/model.md,
    "The equations"): N (cos(delta) - mu sin(delta)) = Q where the saturated creep force pulls the
    wheel down its flange, which has no solution once mu tan(delta) >= 1 (the flange wedges).
    """
    if params["mu"] * params["Q"] <= 0:
        raise RailsimInputError(f"mu = {params['mu']:g}, Q = {params['Q']:g} N: the nonlinear model needs "
                                f"mu > 0 and Q > 0 (the adhesion limit mu Q){fix}")
    tables = params.contact
    if tables is not None:
        angle = tables.steepest_angle()
        steepest = math.tan(angle)
        if params["mu"] * steepest >= 1:
            raise RailsimInputError(
                f"mu = {params['mu']:g} on the contact tables of {tables.source}, whose steepest contact angle is "
                f"{math.degrees(angle):.1f} deg: mu tan(delta) = {params['mu'] * steepest:.3f} >= 1, where "
                "a wheel's normal force cannot carry its load against a saturated creep force pulling it down the "
                f"flange (the flange wedges); give mu below {1 / steepest:.3f}", "mu")


def check_runnable(params, options):
    """Raise RailsimInputError if the model cannot run with these parameters."""
    if not options.linear:
        check_adhesion(params, "; run the linear model (linear=True) or set both")


def rk4_amplification(z):
    """RK4's amplification factor R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24, vectorised over complex z."""
    return 1 + z * (1 + z / 2 * (1 + z / 3 * (1 + z / 4)))


def rk4_stability_radius(eigenvalues):
    """The largest h |lambda| with |R(s lambda)| <= 1 for every s in (0, h] along each eigenvalue's ray.

    Eigenvalues with Re >= 0 (growing modes, followed for accuracy, not stability) impose
    nothing and give inf. On the negative real axis the radius is 2.785, on the imaginary
    axis 2 sqrt(2).

    Parameters
    ----------
    eigenvalues : ndarray of complex, shape (m,)

    Returns
    -------
    ndarray, shape (m,)
        h |lambda| at the region's boundary along each ray [-].
    """
    lam = np.asarray(eigenvalues, dtype=complex)
    radius = np.full(lam.shape, np.inf)
    decaying = lam.real < 0
    if not decaying.any():
        return radius
    direction = lam[decaying] / np.abs(lam[decaying])
    reach = np.linspace(1e-3, 4.0, 4000)
    outside = np.abs(rk4_amplification(direction[:, None] * reach[None, :])) > 1 + 1e-12
    first = np.where(outside.any(axis=1), reach[np.argmax(outside, axis=1)] - reach[1] + reach[0], reach[-1])
    radius[decaying] = first
    return radius


def fastest_modes(p, options, vehicle=DEFAULT_VEHICLE):
    """Eigenvalues of the linearised vehicle over the run's speeds [1/s], ndarray (m,) complex.

    The state matrix A(v) at ``RK4_SPEEDS`` speeds from the start to the end speed; for the
    nonlinear model also the Jacobian with every wheelset in flange contact, whose stiffness the
    linear model leaves out: on cones 1 mm past delta_fl (the flange stiffness k_fl), on contact
    tables, whose flange is the contact angle's rise, at eight shifts across the tables' grid. Creep
    saturation only lowers the creep forces' rates, so these bound the nonlinear model's fastest modes.
    """
    end = options.speed + options.acceleration * options.duration
    values = []
    model = generated(vehicle)
    n2 = model.N_STATES
    contact = np.zeros(n2)
    clearance = sidecar(vehicle)["parameters"]["delta_fl"]["index"]
    if clearance is not None:
        shifts = [p[clearance] + 1e-3]
    else:  # n, w0, dw of the tables' grid
        nodes, start, step = p[model.TABLE_OFFSET:model.TABLE_OFFSET + 3]
        shifts = np.linspace(0.0, start + (nodes - 1) * step, 9)[1:]
    jac = np.empty((n2, n2))
    for v in np.unique(np.linspace(options.speed, end, RK4_SPEEDS)):
        values.append(np.linalg.eigvals(state_matrix(v, p, vehicle)))
        for shift in shifts if not options.linear else ():
            contact[model.WHEELSET_LATERAL] = shift
            model.jacobian(0.0, contact, float(v), p, np.zeros(model.N_INPUTS), jac)
            values.append(np.linalg.eigvals(jac))
    return np.concatenate(values)


@dataclass(frozen=True)
class FixedStep:
    """rk4's steps per output interval and why.

    Attributes
    ----------
    substeps : int
        Steps per output interval used.
    step : float
        The step [s].
    stable_step : float
        The largest stable step over the run's speeds [s].
    eigenvalue : complex
        The eigenvalue that sets it [1/s].
    raised : bool
        True if more substeps than asked were needed.
    """

    substeps: int
    step: float
    stable_step: float
    eigenvalue: complex
    raised: bool

    def to_dict(self):
        """JSON-ready (the eigenvalue as [real, imaginary])."""
        return {"substeps": self.substeps, "step_s": self.step, "stable_step_s": self.stable_step,
                "eigenvalue": [self.eigenvalue.real, self.eigenvalue.imag], "raised": self.raised,
                "safety": RK4_SAFETY, "description": self.describe()}

    def describe(self):
        """One line for a summary."""
        lam = self.eigenvalue
        value = f"{lam.real:.4g}" + (f" +- {abs(lam.imag):.4g}i" if lam.imag else "")
        why = (f"raised to stay inside RK4's stability region: {RK4_SAFETY:g} x the limit "
               f"{self.stable_step:.3g} s set by the eigenvalue {value} 1/s" if self.raised
               else f"within RK4's stability limit {self.stable_step:.3g} s")
        return f"{self.substeps} steps of {self.step:.3g} s per sample ({why})"


def step_bound(p, options, method, vehicle=DEFAULT_VEHICLE):
    """The longest step ``method`` may take [s]: for dop853 ``DOP853_RADIUS`` / |lambda|max over the
    run's fastest modes (``fastest_modes``), where its continuous extension stays bounded
    (``railsim.time.integrate``); inf for the others."""
    if method != "dop853":
        return math.inf
    fastest = float(np.abs(fastest_modes(p, options, vehicle)).max())
    return DOP853_RADIUS / fastest if fastest > 0 else math.inf


def fixed_step(p, options, vehicle=DEFAULT_VEHICLE):
    """The rk4 substeps: at least ``options.substeps``, and enough for a step of at most
    ``RK4_SAFETY`` x the stability limit of the fastest mode over the run (``fastest_modes``)."""
    eigenvalues = fastest_modes(p, options, vehicle)
    limits = rk4_stability_radius(eigenvalues) / np.abs(eigenvalues)
    k = int(np.argmin(limits))
    stable = float(limits[k])
    interval = 1.0 / options.sample_rate
    needed = int(math.ceil(interval / (RK4_SAFETY * stable))) if math.isfinite(stable) else 1
    substeps = max(options.substeps, needed)
    return FixedStep(substeps=substeps, step=interval / substeps, stable_step=stable,
                     eigenvalue=complex(eigenvalues[k]), raised=substeps > options.substeps)


def choose_method(p, options, vehicle=DEFAULT_VEHICLE, controlled=False):
    """The method ``options.method`` stands for, and why.

    ``"auto"`` is implicit where the run is stiff for dopri5: where dopri5's stability limit
    DOPRI5_RADIUS / |lambda|max on the linearised vehicle at the run's lowest speed (the creep
    forces' fastest modes grow as 1/v) is below AUTO_STEP (rtol / 1e-3)^AUTO_EXPONENT, the step
    below which the implicit methods, whose steps are set by accuracy alone, are the faster: bdf, or
    rosenbrock for a ``controlled`` run (a damper law's samples would restart bdf's history at every
    output time). Else dop853 at rtol <= DOP853_RTOL, and dopri5 above.

    Returns
    -------
    method : str
        A key of METHODS.
    reason : str
        One line; empty where the method was given.
    """
    if options.method != AUTO:
        return options.method, ""
    slowest = min(options.speed, options.speed + options.acceleration * options.duration)
    fastest = float(np.abs(np.linalg.eigvals(state_matrix(slowest, p, vehicle))).max())
    stable = DOPRI5_RADIUS / fastest if fastest > 0 else math.inf
    crossover = AUTO_STEP * (options.rtol / 1e-3) ** AUTO_EXPONENT
    stiff = stable < crossover
    implicit = "rosenbrock" if controlled else "bdf"
    method = implicit if stiff else "dop853" if options.rtol <= DOP853_RTOL else "dopri5"
    order = {"bdf": "", "rosenbrock": "; with a damper law (whose samples would restart bdf)",
             "dop853": f"; rtol <= {DOP853_RTOL:g}: the order-8 pair",
             "dopri5": f"; rtol > {DOP853_RTOL:g}: the order-5 pair"}[method]
    return method, (f"auto: {method}; dopri5's stability limit at {slowest * KMH:.4g} km/h is {stable * 1e3:.3g} ms, "
                    f"{'below' if stiff else 'not below'} the crossover {crossover * 1e3:.3g} ms "
                    f"at rtol {options.rtol:g}{order}")


def compile_jobs(method, damper):
    """The kernel families a run of ``method`` needs compiled (``railsim.warmup``): the linear model ("auto"
    chooses with it), the explicit loops, and the loop it runs if another (with "auto", the Rosenbrock
    loop is asked for once chosen)."""
    loop = "dampers" if damper is not None else "stiff" if method in ("rosenbrock", "bdf") else None
    return ["linear", "time"] + ([loop] if loop else [])


def flange_corners(params, options):
    """Clearances [m] where the flange force has a corner: delta_fl for the exact dead band
    of the nonlinear model, none for the linear model, a rounded band (smooth, C2) or contact
    tables (whose flange is the smooth rise of the contact angle)."""
    if options.linear or params["flange_smoothing"] > 0 or params.contact is not None:
        return np.zeros(0)
    return np.array([params["delta_fl"]])


def run_time_loop(loops, method, t_out, x0, linear, p, speed, acceleration, track, offsets, law, rtol, atol, substeps,
                  y_limit, max_steps, corners, h0, max_step, design=STRAIGHT):
    """One call of the time loop of ``method`` (a key of METHODS) of ``loops``
    (``railsim.kernels.time_loops``): ``rk4.integrate_rk4``, ``bdf.integrate_bdf``, or the driver's
    adaptive loop with the method's step (``max_step`` from ``step_bound``; bdf and rosenbrock take
    none): ``rosenbrock.integrate_rosenbrock``, and dopri5's and dop853's through
    ``integrate.integrate`` (which the warm-up compiles with both, and a sweep's worker loads).
    ``design``: the designed track's rows (``railsim.inputs.geometry.design_rows``). Returns its returns."""
    run = (t_out, x0, linear, p, speed, acceleration,
           TrackInput(track.kind, track.coeffs, track.samples, offsets, design), DamperInput(*law))
    if method == "rk4":
        return loops.rk4.integrate_rk4(*run, substeps, y_limit, h0)
    control = StepControl(rtol, atol, h0, max_step)
    if method in ("dopri5", "dop853"):
        return loops.integrate.integrate(METHODS[method], *run, control, y_limit, max_steps, corners)
    loop = getattr(getattr(loops, method), f"integrate_{method}")
    return loop(*run, control, y_limit, max_steps, corners)


def _run_chunks(options, x0, p, track, offsets, law, substeps, max_step, corners, progress, interrupted,
                vehicle=DEFAULT_VEHICLE, design=STRAIGHT):
    """``integrate`` over the output times, ``CHUNK_SECONDS`` of simulated time at a call.

    Returns the recorded pieces (a list of [times, states, derivatives, inputs]), the step
    counts (3,), the status and the time of the last good state; KeyboardInterrupt between
    chunks if ``interrupted()``.
    """
    t_out = options.output_times()
    per_chunk = max(1, int(round(CHUNK_SECONDS * options.sample_rate)))
    loops = time_loops(vehicle, passive=law[0] < 0)
    x, p, offsets = loops.integrate.check_run_arguments(x0, p, offsets)
    pieces, stats = [], np.zeros(3, dtype=np.int64)
    status, t_end, h = SUCCESS, 0.0, 0.0
    for start in range(0, len(t_out) - 1, per_chunk):
        if interrupted():
            raise KeyboardInterrupt
        times = t_out[start: start + per_chunk + 1]
        status, count, *arrays, n_steps, n_rejected, n_fev, t_end, h = run_time_loop(
            loops, options.method, times, x, options.linear, p, options.speed, options.acceleration, track, offsets,
            law, options.rtol, options.atol, substeps, options.max_wheelset_displacement, 10_000_000, corners, h,
            max_step, design)
        stats += (n_steps, n_rejected, n_fev)
        first = 0 if start == 0 else 1  # a later chunk's first sample repeats the last one's end
        pieces.append([a[first:count] for a in arrays])
        if status != SUCCESS:
            break
        x = arrays[1][count - 1].copy()
        if progress is not None:
            progress(float(times[-1]), float(t_out[-1]))
    if interrupted():
        raise KeyboardInterrupt
    return pieces, stats, status, t_end


def _design(model, p, geometry):
    """The designed track's rows for the time loops (``design_rows``), each body at its x along the car."""
    if geometry is None:
        return STRAIGHT
    positions = np.empty(model.N_CURVE_BODIES)
    model.body_positions(p, positions)
    return design_rows(geometry, positions)


def simulate(params, options, track=None, progress=None, damper=None, geometry=None):
    """Integrate the vehicle over a track.

    Parameters
    ----------
    params : ParameterSet
    options : SimulationOptions
    track : track object of ``railsim.inputs.track``, optional
        The irregularity. Default: a perfect track.
    progress : callable, optional
        Called as ``progress(t_done, t_total)`` after each chunk of simulated time.
    damper : DamperLaw, optional
        A control law for the secondary lateral dampers (``railsim.inputs.damper_laws``); it
        replaces the model's passive rho_cy. Default: the model's own damper.
    geometry : railsim.inputs.geometry.DesignedTrack, optional
        The designed track's curvature and cant, the vehicle's x = 0 (the carbody's centre) at
        s = 0 of it at t = 0; the irregularity lies on it. Default: straight.

    Returns
    -------
    SimulationResult
        With ``status`` and ``message``; on divergence it holds the samples up
        to the last good one and ``t_end``, the time it happened.

    Raises
    ------
    RailsimInputError
        Before any computation: a run whose results would not fit in memory, a run that
        would take the vehicle past the end of a sampled track, an rk4 run needing more
        than ``RK4_MAX_STEPS`` stable steps.
    KeyboardInterrupt
        On Ctrl-C (SIGINT), at the end of the chunk of simulated time it came in.
    """
    checks.parameter_set(params)
    checks.instance(options, SimulationOptions, "options", "SimulationOptions(speed=..., duration=...)")
    check_track(track)
    if damper is not None:
        checks.instance(damper, DamperLaw, "damper", "a DamperLaw (railsim.DamperLaw(name)) or None")
    checks.callback(progress, call="progress(t_done, t_total)")
    if geometry is not None:
        checks.instance(geometry, DesignedTrack, "geometry", "a DesignedTrack (DesignedTrack.curve(...)) or None")
    vehicle, model = params.vehicle, generated(params.vehicle)
    if track is None:
        track = FlatTrack()
    check_runnable(params, options)
    x0 = options.initial_state(vehicle)
    check_memory(options.sample_count(), result_bytes_per_sample(vehicle=vehicle))
    track.check_run_length(options.distance())
    if damper is None:
        law = no_law()
        p = params.vector()
    else:
        if model.N_DAMPERS == 0:
            raise RailsimInputError(f"damper law '{damper.name}': vehicle '{vehicle}' has no controlled dampers; "
                                    "run it with its own suspension (no damper law)", "damper")
        law = damper.arrays(params)
        p = damper.model_parameters(params).vector()
    ensure_compiled(params, compile_jobs(options.method, damper))
    offsets = np.asarray(track.offsets(wheelset_positions(params)), dtype=float)
    corners = flange_corners(params, options)
    method, choice = choose_method(p, options, vehicle, controlled=damper is not None)
    requested, options = options, replace(options, method=method)
    ensure_compiled(params, compile_jobs(method, damper))
    with deferred_interrupt() as interrupted:
        fixed = fixed_step(p, options, vehicle) if options.method == "rk4" else None
        if fixed and fixed.substeps * options.sample_count() > RK4_MAX_STEPS:
            raise RailsimInputError(f"rk4 would need {fixed.substeps * options.sample_count():.3g} steps of "
                                    f"{fixed.step:.3g} s to stay stable ({fixed.describe()}); use dopri5, "
                                    "which chooses its own steps")
        substeps = fixed.substeps if fixed else options.substeps
        max_step = step_bound(p, options, options.method, vehicle)
        pieces, stats, status, t_end = _run_chunks(options, x0, p, track, offsets, law, substeps, max_step, corners,
                                                   progress, interrupted, vehicle, _design(model, p, geometry))
    times, states, rates, inputs = (np.concatenate(parts) for parts in zip(*pieces))
    message = STATUS_TEXT[status]
    if status != SUCCESS:
        message += f" at t = {t_end:.4f} s"
    n = model.N_COORDINATES
    return SimulationResult(
        time=times, q=states[:, :n], qd=states[:, n:2 * n], qdd=rates[:, n:2 * n], internal=states[:, 2 * n:],
        track=inputs[:, model.TRACK_INPUTS],
        damper_force=inputs[:, model.DAMPER_INPUTS], damper="model" if damper is None else damper.name,
        speed=options.speed + options.acceleration * times, status=int(status), message=message,
        t_end=float(t_end if status != SUCCESS else times[-1]), params=params,
        options={**asdict(requested), "method_used": method, "method_choice": choice},
        track_description=track.describe() if geometry is None else {**track.describe(), "design": geometry.describe()},
        inputs=inputs,
        n_steps=int(stats[0]), n_rejected=int(stats[1]), n_fev=int(stats[2]),
        fixed_step=None if fixed is None else fixed.to_dict())
