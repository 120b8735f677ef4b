"""dopri5: Dormand-Prince 5(4), the step kernel of the adaptive driver loop (a kernel template:
``Vehicle.kernels.dopri5``).

Dormand-Prince 5(4) with local extrapolation (FSAL, 6 new stages a step) and its continuous
extension of order 4 (Hairer, Norsett, Wanner, Solving ODEs I, II.6, "dense output"); its tableau
is ``railsim.time.tableaus``' (C, A, E, D5). Its stage loop, where a run spends its time, takes
the track under the wheelsets at all of a step's stage times first (``stage_track``) and evaluates
the nonlinear right-hand side inlined (``stage_field``). The loop, ``integrate_dopri5``, is
``railsim.time.driver``'s (the same vehicle's instance, in the same form) with this step.
"""

import numba
import numpy as np

import railsim.numba_cache  # noqa: F401  (before the kernels: caches them by source digest)
from railsim.kernels import sibling
from railsim.refcount import borrowed
from railsim.time.tableaus import A, C, D5, E

_driver = sibling("driver", globals(), same_form=True)
vehicle, N_STATES, CONTROLLED = _driver.vehicle, _driver.N_STATES, _driver.CONTROLLED
copy_into, damper_inputs, stage_track = _driver.copy_into, _driver.damper_inputs, _driver.stage_track
pi_retry, pi_accept, dense_value = _driver.pi_retry, _driver.pi_accept, _driver.dense_value

# The PI controller's constants (Hairer & Wanner's DOPRI5 code, ``railsim.time.driver.next_step``).
BETA, MAX_SHRINK, MAX_GROW = 0.04, 0.2, 10.0
ALPHA = 0.2 - 0.75 * BETA
N_DENSE = 4  # rows of the continuous extension's polynomial

# The nonlinear right-hand side compiled into its caller: the stage loop, its one call site. A call
# of the compiled function passes some thirty words of arguments (numba's arrays are seven each) and
# costs 1.25x the inlined body in an njit loop (tests/benchmarks/peers.py measures both).
_rhs_inline = numba.njit(error_model="numpy", inline="always")(vehicle.rhs.py_func)


@numba.njit(cache=True, inline="always")
def stage_field(t, x, linear, p, v0, accel, law_kind, rates, work, u, out):
    """``vector_field`` at a stage, u's track columns filled before (``stage_track``): the
    dampers' inputs into u, then the right-hand side into ``out``, the nonlinear one inlined."""
    if CONTROLLED:
        damper_inputs(law_kind, rates, p, x, u, work)
    if linear:
        vehicle.rhs_linear(t, x, v0 + accel * t, p, u, out)
    else:
        _rhs_inline(t, x, v0 + accel * t, p, u, out)


@numba.njit(cache=True, error_model="numpy", fastmath={"contract"}, inline="always")
def stage_state(x, K, a, stages, step, out, n):
    """out = x + step * sum_r a[r] K[r] over the first ``stages`` (1 to 6) rows and the ``n`` elements
    (``N_STATES`` for a state: a constant the loops unroll over), in place.

    One loop per row count, each term written out: a single pass over the elements that
    vectorizes (a loop over the rows inside one over the elements costs 5x as much). Rows from
    ``stages`` on are never read (a failed step may have left them non-finite); ``a`` has at
    least 6 entries.
    """
    c0, c1, c2, c3, c4, c5 = step * a[0], step * a[1], step * a[2], step * a[3], step * a[4], step * a[5]
    if stages == 1:
        for i in range(n):
            out[i] = x[i] + c0 * K[0, i]
    elif stages == 2:
        for i in range(n):
            out[i] = x[i] + c0 * K[0, i] + c1 * K[1, i]
    elif stages == 3:
        for i in range(n):
            out[i] = x[i] + c0 * K[0, i] + c1 * K[1, i] + c2 * K[2, i]
    elif stages == 4:
        for i in range(n):
            out[i] = x[i] + c0 * K[0, i] + c1 * K[1, i] + c2 * K[2, i] + c3 * K[3, i]
    elif stages == 5:
        for i in range(n):
            out[i] = x[i] + c0 * K[0, i] + c1 * K[1, i] + c2 * K[2, i] + c3 * K[3, i] + c4 * K[4, i]
    else:
        for i in range(n):
            out[i] = x[i] + c0 * K[0, i] + c1 * K[1, i] + c2 * K[2, i] + c3 * K[3, i] + c4 * K[4, i] + c5 * K[5, i]


@numba.njit(cache=True, error_model="numpy", fastmath={"contract", "reassoc"})
def error_norm(K, x, x_new, step, rtol, atol):
    """RMS over the states of dopri5's error estimate step * sum(E K) scaled by atol + rtol |x|;
    a step is accepted at <= 1 (1e10 if not finite).

    One pass over the states with the tableau's nonzero weights written out (E[1] = 0), which
    vectorizes; the sum's order is free (a norm for the controller, not a result).
    """
    e0, e2, e3, e4, e5, e6 = E[0], E[2], E[3], E[4], E[5], E[6]
    err = 0.0
    for i in range(N_STATES):
        estimate = step * (e0 * K[0, i] + e2 * K[2, i] + e3 * K[3, i] + e4 * K[4, i] + e5 * K[5, i]
                           + e6 * K[6, i])
        ratio = estimate / (atol + rtol * max(abs(x[i]), abs(x_new[i])))
        err += ratio * ratio
    err = np.sqrt(err / N_STATES)
    return err if np.isfinite(err) else 1e10


@numba.njit(cache=True, inline="always")
def dense_coefficients(x, x_new, K, step, F):
    """dopri5's continuous extension of the step x -> x_new of ``step`` [s]: fill F
    (N_DENSE, n_states) for ``dense_value``; D5[1] = 0, so one pass over the states with the
    others written out."""
    d0, d2, d3, d4, d5, d6 = D5[0], D5[2], D5[3], D5[4], D5[5], D5[6]
    for i in range(N_STATES):
        delta = x_new[i] - x[i]
        slope = step * K[0, i] - delta
        F[0, i] = delta
        F[1, i] = slope
        F[2, i] = delta - step * K[6, i] - slope
        F[3, i] = step * (d0 * K[0, i] + d2 * K[2, i] + d3 * K[3, i] + d4 * K[4, i] + d5 * K[5, i] + d6 * K[6, i])


# The driver loop's names (``railsim.time.driver.METHOD_NAMES``): the step kernel.
LOOP_FLAGS = {"fastmath": {"contract"}, "error_model": "numpy"}
RATE_ROWS, START_ROW = 7, 0  # K: the stages' rates; the 7th, at the new state, is the next step's first


@numba.njit(cache=True)
def scratch():
    """The stages' inputs (6, n_inputs) (``stage_track``) and the continuous extension (N_DENSE, n_states)."""
    return np.zeros((6, vehicle.N_INPUTS)), np.zeros((N_DENSE, N_STATES))


@numba.njit(cache=True, inline="always")
def borrow(owned):
    return borrowed(owned[0]), borrowed(owned[1])


@numba.njit(cache=True, inline="always")
def end_inputs(u, space):
    return space[0][5]  # the last two stages share t + step


@numba.njit(cache=True, fastmath={"contract"}, error_model="numpy", inline="always")
def attempt(t, step, x, x_new, stage, K, space, linear, p, v0, accel, kind, coeffs, samples, places, law_kind,
            held, work, u, rtol, atol):
    """One step of ``step`` [s] from (t, x): the stages into K[1:7], the 5th-order solution into x_new;
    returns the error norm and the right-hand side calls (6)."""
    U = space[0]
    stage_track(t, step, C, 6, v0, accel, kind, coeffs, samples, places, U)  # the last two share t + step
    for s in range(1, 7):
        stage_state(x, K, A[s], s, step, stage, N_STATES)
        stage_field(t + C[s] * step, stage, linear, p, v0, accel, law_kind, held, work, U[min(s, 5)], K[s])
    copy_into(x_new, stage)  # stage 7 is evaluated at the 5th-order solution (FSAL)
    return error_norm(K, x, x_new, step, rtol, atol), 6


@numba.njit(cache=True, inline="always")
def retry_step(step, err, log_err_previous):
    return pi_retry(step, err, log_err_previous, ALPHA, BETA, MAX_SHRINK, MAX_GROW)


@numba.njit(cache=True, inline="always")
def accept_step(step, err, log_err_previous, rejected):
    return pi_accept(step, err, log_err_previous, rejected, ALPHA, BETA, MAX_SHRINK, MAX_GROW)


@numba.njit(cache=True, fastmath={"contract"}, error_model="numpy", inline="always")
def dense_prepare(t, step, x, x_new, stage, K, space, linear, p, v0, accel, kind, coeffs, samples, places,
                  law_kind, held, work, u):
    dense_coefficients(x, x_new, K, step, space[1])
    return 0


@numba.njit(cache=True, fastmath={"contract"}, error_model="numpy", inline="always")
def dense_at(x, x_new, K, space, step, theta, value, rate):
    dense_value(space[1], N_DENSE, x, theta, step, value, rate)


@numba.njit(cache=True, inline="always")
def advance(K, space):
    copy_into(K[0], K[6])


integrate_dopri5 = _driver.adaptive_loop(globals(), "integrate_dopri5")
