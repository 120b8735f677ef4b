"""The time loops' shared layer (a kernel template, one instance per vehicle and form): the vector
field, a run's arrays and checks, the flange-corner events, output sampling, step control and the
adaptive driver loop every adaptive method runs in (``adaptive_loop``).

Every method runs on one vector field (the vehicle at speed v(t) = v0 + accel t over a track, the
generated nonlinear or linear right-hand side, ``vector_field``). Each method is a module of its own
(``railsim.time.dopri5``, ``dop853``, ``rosenbrock``; ``rk4``, fixed-step, has its own short loop on
these helpers) holding its step kernel; its tableau is data (``railsim.time.tableaus``).

The adaptive methods control the error per state (rtol |x| + atol), step freely across the output
times and record the states there from their continuous extension, their derivatives from its
derivative (exact rates at the step ends), and the inputs at the interpolated state: no right-hand
side call is spent on output. With a controlled-damper law the controller samples the state at the
output times and holds the dampers' rates between them, so the vector field changes there: the
steps then end on every output time (``_sample``).

The exact flange dead band has a corner at |y_i - eta_i| = delta_fl: the force is continuous, its
derivative jumps by k_fl. A step over the corner loses the method's order (its error grows like the
step squared times the jump), and the embedded estimate does not see it reliably. The adaptive
loop therefore locates each crossing of the switching functions g_i = |y_i - eta_i| - c (c each of
``corners``, ``_switching``) and ends a step there (secant on g, ``_crossing``, to within
``EVENT_SLIVER`` of either end of the step), so that every step integrates a smooth field.

A run stops early with a status when the state is no longer finite, when a wheelset leaves the
physical range (more than ``y_limit`` off the track's centre line, |y_i - eta_i|, or yawed more
than ``YAW_LIMIT``, ``_check``), or when the step size collapses. Nothing is allocated inside the
step loop.

Every size and index (state, inputs, wheelsets, dampers) is the generated model's, the state's
length a constant of the compiled loops (``N_STATES``).
"""

import math
import types

import numba
import numpy as np

import railsim.numba_cache  # noqa: F401  (before the kernels: caches them by source digest)
from railsim.inputs.geometry import designed_inputs
from railsim.inputs.track import placement, wheelset_inputs
from railsim.kernels import PASSIVE, sibling, vehicle_name, vehicle_of
from railsim.numba_cache import FORM_KEY
from railsim.layout import check_length, check_parameters, check_state
from railsim.refcount import borrowed, keep_alive
from railsim.time.status import NOT_FINITE, OUT_OF_RANGE, STEP_TOO_SMALL, SUCCESS, TOO_MANY_STEPS, YAW_LIMIT

VEHICLE = vehicle_name(globals())
vehicle = vehicle_of(globals())  # the generated model this instance runs for (railsim.kernels)
# The state's length, a constant of the compiled loops over it: they unroll, without tests for a
# remainder (dopri5's stage sums run 1.06x faster for it).
N_STATES = vehicle.N_STATES
# False in the passive form (``railsim.kernels.passive_integrator``): numba leaves the semi-active
# dampers' code out of the vector field, which runs faster for it.
CONTROLLED = globals().get(FORM_KEY) != PASSIVE
_dampers = sibling("dampers", globals())
damper_inputs, sample_rates = _dampers.damper_inputs, _dampers.sample_rates
WORK_COLUMNS = _dampers.N_COLUMNS + 1  # the dampers' scratch array (``damper_laws.work_array``)

EVENT_SLIVER = 1e-4  # a step may run this fraction of itself past a flange corner (its error ~ sliver^2)
# PI step-size controller (Hairer & Wanner's DOPRI5 code): next step = step / fac with
# fac = err^alpha / err_previous^beta / SAFETY, bounded to [1 / max_grow, 1 / max_shrink] (each
# method's constants: railsim.time.dopri5, dop853).
SAFETY = 0.9
LOG_ERR_FLOOR = math.log(1e-4)  # the PI term's floor on the last accepted norm (Hairer & Wanner's)


def check_run_arguments(x0, p, offsets):
    """The arrays of a time loop that Python builds, checked against the generated sizes.

    Parameters
    ----------
    x0 : array_like, shape (n_states,)
    p : array_like, shape (n_parameters,)
    offsets : array_like, shape (n_wheelsets,)

    Returns
    -------
    x0, p, offsets : ndarray of float64

    Raises
    ------
    RailsimInputError
        Naming the argument of the wrong length, its length and the expected one.
    """
    return (check_state(x0, "initial state x0", VEHICLE), check_parameters(p, vehicle=VEHICLE),
            check_length("track offsets", offsets, vehicle.N_WHEELSETS, VEHICLE))


@numba.njit(cache=True)
def next_step(step, log_err, log_err_previous, rejected, alpha, beta, max_shrink, max_grow):
    """The PI controller: the step [s] to try after one of ``step`` [s] with error norm exp(``log_err``).

    ``log_err_previous`` is the log of the norm of the last accepted step (``log_norm``); after a
    rejection (``rejected``: this step, or the one before an accepted one) the step does not grow.
    The method's constants (alpha, beta, max_shrink, max_grow: dopri5's or dop853's) bound it.
    Logs, so that each step takes one log (its own norm's) and one exp.
    """
    if log_err == -math.inf:
        return step * max_grow
    if log_err > 0.0:  # rejected: shrink on the error alone
        return step / min(1.0 / max_shrink, math.exp(alpha * log_err) / SAFETY)
    fac = min(1.0 / max_shrink, max(1.0 / max_grow, math.exp(alpha * log_err - beta * log_err_previous) / SAFETY))
    new = step / fac
    return min(new, step) if rejected else new


@numba.njit(cache=True, inline="always")
def log_norm(err):
    """log(err) for ``next_step`` (-inf at 0)."""
    return math.log(err) if err > 0.0 else -math.inf


@numba.njit(cache=True, inline="always")
def pi_retry(step, err, log_err_previous, alpha, beta, max_shrink, max_grow):
    """The PI controller's step [s] after a rejected one of ``step`` with error norm ``err``: an explicit
    method's ``retry_step`` with its constants."""
    return next_step(step, log_norm(err), log_err_previous, True, alpha, beta, max_shrink, max_grow)


@numba.njit(cache=True, inline="always")
def pi_accept(step, err, log_err_previous, rejected, alpha, beta, max_shrink, max_grow):
    """The PI controller's step [s] after an accepted one, and the log norm its next PI term takes
    (floored at LOG_ERR_FLOOR): an explicit method's ``accept_step`` with its constants."""
    log_err = log_norm(err)
    return (next_step(step, log_err, log_err_previous, rejected, alpha, beta, max_shrink, max_grow),
            max(log_err, LOG_ERR_FLOOR))


@numba.njit(cache=True, inline="always")
def copy_into(out, x):
    """out[i] = x[i] for every element of the 1-d ``out``: one loop that vectorizes (a slice
    assignment, ``out[:] = x``, compiles to a scalar loop clamping the source index for broadcasting)."""
    for i in range(out.size):
        out[i] = x[i]


@numba.njit(cache=True, inline="always")
def track_inputs(t, v0, accel, kind, coeffs, samples, places, u):
    """Fill u's track columns with the track at time t [s], s = v0 t + accel t^2 / 2 [m]: under each
    wheelset eta(s + offset_i), and on a designed track each body's curvature and cant (``places``
    from ``railsim.inputs.track.placement``)."""
    s = v0 * t + 0.5 * accel * t * t
    wheelset_inputs(kind, coeffs, samples, places, s, vehicle.TRACK_INPUTS, u)
    if places.shape[0] > vehicle.N_WHEELSETS:  # a designed track (straight: its inputs stay 0)
        designed_inputs(places, vehicle.N_WHEELSETS, vehicle.N_CURVE_BODIES, s, vehicle.CURVATURE_INPUTS,
                        vehicle.CANT_INPUTS, u)


@numba.njit(cache=True, inline="always")
def stage_track(t, step, nodes, stages, v0, accel, kind, coeffs, samples, places, U):
    """``track_inputs`` into U[s] at t + nodes[s] step [s] for s = 1 ... stages - 1, all before the
    stages: the track depends on time alone, and the evaluations, independent of each other, overlap
    (one in each vector field call waits for its own)."""
    for s in range(1, stages):
        track_inputs(t + nodes[s] * step, v0, accel, kind, coeffs, samples, places, U[s])


@numba.njit(cache=True, inline="always")
def vehicle_inputs(t, x, p, v0, accel, kind, coeffs, samples, places, law_kind, rates, work, u):
    """Fill ``u`` (n_inputs,) with the inputs at time t [s] and state x: the track under each
    wheelset (``track_inputs``) and the semi-active dampers' forces at their held ``rates``
    (``railsim.inputs.damper_laws``; with NO_LAW they stay 0)."""
    track_inputs(t, v0, accel, kind, coeffs, samples, places, u)
    if CONTROLLED:
        damper_inputs(law_kind, rates, p, x, u, work)


@numba.njit(cache=True, inline="always")
def vector_field(t, x, linear, p, v0, accel, kind, coeffs, samples, places, law_kind, rates, work, u, out):
    """x' of the vehicle at time t [s] at speed v0 + accel t [m/s]; fills ``u`` (n_inputs,) with the
    inputs used (``vehicle_inputs``); ``work`` is the dampers' scratch (``damper_laws.work_array``)."""
    vehicle_inputs(t, x, p, v0, accel, kind, coeffs, samples, places, law_kind, rates, work, u)
    if linear:
        vehicle.rhs_linear(t, x, v0 + accel * t, p, u, out)
    else:
        vehicle.rhs(t, x, v0 + accel * t, p, u, out)


@numba.njit(cache=True, inline="always")
def jacobian(t, x, linear, p, v0, accel, u, J):
    """The vector field's Jacobian d x' / d x at time t [s] and state x into J (n_states, n_states): the
    generated ``jacobian_nonzeros`` with the inputs ``u`` at (t, x) (it writes the structural nonzeros
    only; J starts at zero), or the linear model's state matrix."""
    if linear:
        vehicle.state_matrix(v0 + accel * t, p, J)
    else:
        vehicle.jacobian_nonzeros(t, x, v0 + accel * t, p, u, J)


@numba.njit(cache=True, fastmath={"contract"}, error_model="numpy")  # the explicit loops', for the same arithmetic
def field(t, x, linear, p, v0, accel, kind, coeffs, samples, places, law_kind, rates, work, u, out):
    """``vector_field``, called rather than inlined: for the calls outside dopri5's and dop853's stage
    loops, and rk4's (each inlined copy costs about a second of compilation, and saves only a call)."""
    vector_field(t, x, linear, p, v0, accel, kind, coeffs, samples, places, law_kind, rates, work, u, out)


@numba.njit(cache=True, fastmath={"reassoc"})
def _finite(x):
    """Whether every element of x is finite: x * 0 sums to 0 unless one is inf or nan, a sum in any
    order (it vectorizes, where a test per element branches on each)."""
    total = 0.0
    for k in range(N_STATES):
        total += x[k] * 0.0
    return total == 0.0


@numba.njit(cache=True, inline="always")
def _check(x, u, y_limit):
    """SUCCESS, NOT_FINITE, or OUT_OF_RANGE if a wheelset is more than ``y_limit`` [m] off the
    track's centre line (|y_i - eta_i|, eta_i in ``u``) or yawed more than ``YAW_LIMIT``."""
    if not _finite(x):
        return NOT_FINITE
    for i in range(vehicle.N_WHEELSETS):
        if abs(x[vehicle.WHEELSET_LATERAL[i]] - u[vehicle.TRACK_INPUTS[i]]) > y_limit:
            return OUT_OF_RANGE
        if abs(x[vehicle.WHEELSET_YAW[i]]) > YAW_LIMIT:
            return OUT_OF_RANGE
    return SUCCESS


@numba.njit(cache=True)
def _switching(x, u, corners, g):
    """Fill ``g`` (n_wheelsets * len(corners),) with |y_i - eta_i| - c for each wheelset i and corner c [m]."""
    for i in range(vehicle.N_WHEELSETS):
        w = abs(x[vehicle.WHEELSET_LATERAL[i]] - u[vehicle.TRACK_INPUTS[i]])
        for k in range(corners.size):
            g[i * corners.size + k] = w - corners[k]


@numba.njit(cache=True)
def _crossing(g_old, g_new):
    """Fraction of a step at which the first switching function changes sign, by linear
    interpolation (2.0 if none does)."""
    first = 2.0
    for m in range(g_old.size):
        if (g_old[m] > 0.0) != (g_new[m] > 0.0):
            theta = g_old[m] / (g_old[m] - g_new[m])
            first = min(first, theta)
    return first


@numba.njit(cache=True)
def _sample(j, t, x, linear, p, v0, accel, kind, coeffs, samples, places, law_kind, law, held, work, u, f,
            states, derivatives, inputs):
    """Output sample j at a step's end: the controller's new rates, x' with them into ``f``, the record."""
    sample_rates(law_kind, law, p, x, held, work)
    vector_field(t, x, linear, p, v0, accel, kind, coeffs, samples, places, law_kind, held, work, u, f)
    copy_into(states[j], x)
    copy_into(derivatives[j], f)
    copy_into(inputs[j], u)

@numba.njit(cache=True, error_model="numpy", fastmath={"contract"}, inline="always")
def dense_value(F, rows, x, theta, step, value, rate):
    """The continuous extension at theta in [0, 1] of a step from x of ``step`` [s] (the first
    ``rows`` rows of F, from ``dense_coefficients`` or ``dense_coefficients_853``): fill ``value``
    (the state) and ``rate`` (its time derivative).

    The polynomial is F[0] theta + F[1] theta (1 - theta) + F[2] theta^2 (1 - theta) + ...: row k's
    weight is the product of k + 1 factors, theta and 1 - theta in turn, updated row by row with
    its derivative in theta, and each row is one pass over the states (it vectorizes).
    """
    weight, slope = theta, 1.0  # row 0's
    d = 1.0 / step
    for i in range(N_STATES):
        value[i] = x[i] + weight * F[0, i]
        rate[i] = d * F[0, i]
    for k in range(1, rows):
        if k % 2 == 0:
            slope, weight = slope * theta + weight, weight * theta
        else:
            slope, weight = slope * (1.0 - theta) - weight, weight * (1.0 - theta)
        w, d = weight, slope / step
        for i in range(N_STATES):
            value[i] += w * F[k, i]
            rate[i] += d * F[k, i]


@numba.njit(cache=True)
def _run_arrays(t_out, x0, p, law_kind, law):
    """A run's records (times, states, derivatives: uninitialised, a run fills the rows it returns as
    reached; inputs: zeros, as the dense output fills the track's columns only), the inputs' scratch
    ``u``, the dampers' scratch ``work`` and ``held`` rates, sampled at x0 (each output time after)."""
    if law_kind >= 0 and not CONTROLLED:
        raise ValueError("a damper law given to the passive time loop (railsim.kernels.passive_integrator)")
    if x0.size != N_STATES:
        raise ValueError("x0 is not of the vehicle's state length (check_run_arguments checks it)")
    k_out = t_out.size
    n2 = N_STATES
    u = np.zeros(vehicle.N_INPUTS)
    work = np.zeros((vehicle.N_DAMPERS, WORK_COLUMNS))
    held = np.zeros(vehicle.N_DAMPERS)
    sample_rates(law_kind, law, p, x0, held, work)
    return (t_out.copy(), np.empty((k_out, n2)), np.empty((k_out, n2)), np.zeros((k_out, vehicle.N_INPUTS)), u, work,
            held)


@numba.njit(cache=True)
def _first_sample(t_out, x, linear, p, v0, accel, kind, coeffs, samples, places, law_kind, held, work, u, f,
                  states, derivatives, inputs, y_limit, h0):
    """Record the start (x' into ``f``, the inputs into ``u``); returns its status and the first step
    to try: ``h0``, or min(interval, 1 ms)."""
    t = t_out[0]
    vector_field(t, x, linear, p, v0, accel, kind, coeffs, samples, places, law_kind, held, work, u, f)
    copy_into(states[0], x)
    copy_into(derivatives[0], f)
    copy_into(inputs[0], u)
    h = h0 if h0 > 0.0 else (min(t_out[1] - t_out[0], 1e-3) if t_out.size > 1 else 0.0)
    return _check(x, u, y_limit), h


def _adaptive(t_out, x0, linear, p, v0, accel, track, dampers, control, y_limit, max_steps, corners):
    """Integrate from t_out[0] by the method bound into this loop (``adaptive_loop``) and record the
    state at every output time.

    Parameters
    ----------
    t_out : ndarray, shape (k,)
        Output times [s], increasing; the first is the start.
    x0 : ndarray, shape (n_states,)
    linear : bool
    p : ndarray
        Generated parameter vector.
    v0, accel : float
        Speed at t = 0 [m/s] and its rate of change [m/s^2].
    track : railsim.time.records.TrackInput
    dampers : railsim.time.records.DamperInput
        The controlled dampers' law; its controller samples the state at every output time and
        holds the dampers' rates.
    control : railsim.time.records.StepControl
        Tolerances (per state component), first step (0: min(interval, 1 ms); the last call's
        ``h`` goes on from it) and longest step [s] (inf: none; dop853 needs one).
    y_limit : float
        A wheelset further than this from the track centre [m] ends the run.
    max_steps : int
    corners : ndarray, shape (c,)
        Clearances [m] at which the flange force has a corner (delta_fl for the exact dead
        band); a step ends on each crossing. Empty: none.

    Returns
    -------
    status : int
    n_out : int
        Output samples recorded (all of them on success).
    times, states, derivatives, inputs : ndarray, shapes (k,), (k, n_states), (k, n_states), (k, n_inputs)
    n_steps, n_rejected, n_fev : int
    t_fail : float
        Time of the last accepted state (the end on success).
    h : float
        The step the controller would try next [s].
    """
    kind, coeffs, samples, offsets, design = track
    law_kind, law = dampers
    rtol, atol, h0, max_step = control
    if not max_step > 0.0:
        raise ValueError("max_step must be positive (inf: no bound)")
    times, states, derivatives, inputs, u_owned, work_owned, held_owned = _run_arrays(t_out, x0, p, law_kind, law)
    places_owned = placement(kind, coeffs, offsets, design)
    block_owned = np.zeros((RATE_ROWS + 3, N_STATES))  # the method's rows, then x, x_new, a stage's state
    space_owned = scratch()
    switching_owned = np.zeros((2, vehicle.N_WHEELSETS * corners.size))
    # The loop runs on views that numba does not reference-count (railsim.refcount); their owners stay
    # in use to the end (keep_alive).
    u, work, held, places = borrowed(u_owned), borrowed(work_owned), borrowed(held_owned), borrowed(places_owned)
    p, coeffs, samples = borrowed(p), borrowed(coeffs), borrowed(samples)
    block, switching, space = borrowed(block_owned), borrowed(switching_owned), borrow(space_owned)
    K = block[:RATE_ROWS]
    x, x_new, stage = block[-3], block[-2], block[-1]
    g_old, g_new = switching[0], switching[1]
    copy_into(x, x0)
    k_out = t_out.size
    t = t_out[0]
    n_steps = n_rejected = n_fev = 0
    status, h = _first_sample(t_out, x, linear, p, v0, accel, kind, coeffs, samples, places, law_kind, held, work,
                              u, K[START_ROW], states, derivatives, inputs, y_limit, h0)
    n_fev += 1
    if status != SUCCESS or k_out < 2:
        return status, 1, times, states, derivatives, inputs, n_steps, n_rejected, n_fev, t, h
    sampled = law_kind >= 0  # the vector field changes at every output time: steps end there
    u_end = end_inputs(u, space)  # the inputs at t + step once a step's stages are done
    log_err_previous = LOG_ERR_FLOOR
    rejected = False
    forced = 0.0  # > 0: the next step's length, ending on a flange corner [s]
    _switching(x, u, corners, g_old)
    j = 1
    t_end = t_out[k_out - 1]
    while j < k_out:
        if n_steps + n_rejected >= max_steps:
            return TOO_MANY_STEPS, j, times, states, derivatives, inputs, n_steps, n_rejected, n_fev, t, h
        target = t_out[j] if sampled else t_end
        size = forced if forced > 0.0 else min(h, max_step)
        last = size >= (target - t) * (1 - 1e-6)  # no sliver of a step left before target
        step = target - t if last else size
        if step < 1e-14 * max(1.0, abs(t)):
            return STEP_TOO_SMALL, j, times, states, derivatives, inputs, n_steps, n_rejected, n_fev, t, h
        err, calls = attempt(t, step, x, x_new, stage, K, space, linear, p, v0, accel, kind, coeffs, samples, places,
                             law_kind, held, work, u, rtol, atol)
        n_fev += calls
        if err > 1.0:
            n_rejected += 1
            h = retry_step(step, err, log_err_previous)
            rejected = True
            forced = 0.0
            continue
        if corners.size > 0:
            _switching(x_new, u_end, corners, g_new)
            theta = _crossing(g_old, g_new)
            if EVENT_SLIVER < theta < 1.0 - EVENT_SLIVER:
                # a flange corner inside the step (not within a sliver of either end): retry
                # it ending just past the corner
                forced = step * (theta + 0.5 * EVENT_SLIVER)
                n_rejected += 1  # counted as a rejected step
                continue
        t_new = target if last else t + step
        status = _check(x_new, u_end, y_limit)
        if not sampled:
            first = True
            while j < k_out and t_out[j] <= t_new:
                if first:
                    n_fev += dense_prepare(t, step, x, x_new, stage, K, space, linear, p, v0, accel, kind, coeffs,
                                           samples, places, law_kind, held, work, u)
                    first = False
                theta = min(1.0, (t_out[j] - t) / step)
                dense_at(x, x_new, K, space, step, theta, states[j], derivatives[j])
                vehicle_inputs(t_out[j], states[j], p, v0, accel, kind, coeffs, samples, places, law_kind,
                               held, work, inputs[j])
                j += 1
        t = t_new
        copy_into(x, x_new)
        advance(K, space)
        copy_into(g_old, g_new)
        n_steps += 1
        if status != SUCCESS:
            return status, j, times, states, derivatives, inputs, n_steps, n_rejected, n_fev, t, h
        if forced == 0.0 and not (last and step < h):  # a step cut short says nothing of the step size
            h, log_err_previous = accept_step(step, err, log_err_previous, rejected)
        rejected = False
        forced = 0.0
        if sampled and last:  # the controller's sample: new rates, and x' with them for the next step
            _sample(j, t, x, linear, p, v0, accel, kind, coeffs, samples, places, law_kind, law, held, work, u,
                    K[START_ROW], states, derivatives, inputs)
            n_fev += 1
            j += 1
    keep_alive(u_owned, work_owned, held_owned, places_owned, block_owned, space_owned, switching_owned)
    return SUCCESS, k_out, times, states, derivatives, inputs, n_steps, n_rejected, n_fev, t, h


# The names a method module defines for ``adaptive_loop`` (its step kernel), with the loop's calls:
METHOD_NAMES = (
    "LOOP_FLAGS",     # numba's fastmath and error_model for the loop, into which the hooks are inlined
    "RATE_ROWS",      # rows of the method's (RATE_ROWS, n_states) array K: its stages' rates or increments
    "START_ROW",      # the row of K holding x' at the step's start (the first sample's, a damper sample's)
    "scratch",        # () -> a tuple of the method's other arrays, allocated once a run
    "borrow",         # (owned) -> that tuple as views without reference counts (railsim.refcount)
    "end_inputs",     # (u, space) -> the inputs array holding those at the step's end once it is attempted
    "attempt",        # (t, step, x, x_new, stage, K, space, field args..., u, rtol, atol) -> (err, rhs calls):
                      #   x_new, and the error norm (> 1: rejected; inf: no step possible at this size)
    "retry_step",     # (step, err, log_err_previous) -> the step to try after a rejection [s]
    "accept_step",    # (step, err, log_err_previous, rejected) -> (next step [s], log_err_previous)
    "dense_prepare",  # (t, step, x, x_new, stage, K, space, field args..., u) -> rhs calls: the continuous
                      #   extension of the accepted step, before its first output time
    "dense_at",       # (x, x_new, K, space, step, theta, value, rate): the extension at theta in [0, 1]
    "advance",        # (K, space): the accepted step's end becomes the next one's start
)


def adaptive_loop(method_globals, name):
    """The adaptive driver loop (``_adaptive``) compiled for one method: the loop's code with the
    method module's step kernel (``METHOD_NAMES``, from ``method_globals``) over this module's
    helpers, compiled with the method's ``LOOP_FLAGS`` and cached under ``name`` (its own qualified
    name: numba files cached code by source file, name and line).

    Parameters
    ----------
    method_globals : dict
        The method module's globals (its instance's, for the same vehicle and form as this one).
    name : str
        The loop's name (``integrate_dopri5``).

    Returns
    -------
    numba dispatcher
        With ``_adaptive``'s arguments and returns.
    """
    missing = [key for key in METHOD_NAMES if key not in method_globals]
    if missing:
        raise TypeError(f"{method_globals.get('__name__')} lacks the driver's names {', '.join(missing)}")
    namespace = {**globals(), **{key: method_globals[key] for key in METHOD_NAMES}}
    loop = types.FunctionType(_adaptive.__code__, namespace, name)
    loop.__qualname__ = name
    loop.__module__ = method_globals["__name__"]
    loop.__doc__ = _adaptive.__doc__.replace("the method bound into this loop (``adaptive_loop``)",
                                             f"{method_globals['__name__'].split('[')[0]}")
    return numba.njit(cache=True, **method_globals["LOOP_FLAGS"])(loop)
