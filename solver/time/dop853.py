"""dop853: Dormand-Prince 8(5,3), the step kernel of the adaptive driver loop (a kernel template:
``Vehicle.kernels.dop853``).

Dormand-Prince 8(5,3) (Hairer, Norsett, Wanner, Solving ODEs I, II.10; the coefficients of
``scipy.integrate``'s DOP853, ``railsim.time.tableaus``), 12 stages a step and its continuous
extension of order 7 at 3 more stages on the steps that hold an output time, for tight tolerances.
Its continuous extension is bounded only inside |h lambda| <= ``DOP853_RADIUS`` (on the left
half-plane). Beyond, it amplifies a fast mode far more mid-step than the step does at its end (3e8
against 2e5 at h lambda = -24), so a step the error estimate accepts, because the mode was quiet,
can still spoil the output samples inside it. Its steps are therefore bounded by ``max_step``, which
the caller sets to DOP853_RADIUS / |lambda|max of the run (``railsim.time.simulate.step_bound``).
The loop, ``integrate_dop853``, is ``railsim.time.driver``'s (the same vehicle's instance, in the
same form) with this step.
"""

import numba
import numpy as np

import railsim.numba_cache  # noqa: F401  (before the kernels: caches them by source digest)
from railsim.kernels import sibling
from railsim.refcount import borrowed
from railsim.time.tableaus import A853, B853, C853, D853, E3_853, E5_853, N_DENSE853, N_K853, S853

_driver = sibling("driver", globals(), same_form=True)
vehicle, N_STATES = _driver.vehicle, _driver.N_STATES
copy_into, vector_field, field = _driver.copy_into, _driver.vector_field, _driver.field
pi_retry, pi_accept, dense_value = _driver.pi_retry, _driver.pi_accept, _driver.dense_value

# The step controller's constants (Hairer & Wanner's DOP853 code): exponent 1/8, no PI term, steps
# shrink at most 3x, grow 6x.
ALPHA853, BETA853, MAX_SHRINK853, MAX_GROW853 = 1 / 8, 0.0, 1 / 3, 6.0


@numba.njit(cache=True, error_model="numpy", fastmath={"contract"})
def stage_sum(x, K, a, stages, step, out):
    """dopri5's ``stage_state`` for any number of rows (dop853's 15): out = x + step * sum_r a[r] K[r]
    over the first ``stages`` rows, one pass along each row with a[r] != 0 (it vectorizes)."""
    copy_into(out, x)
    for r in range(stages):
        c = step * a[r]
        if c != 0.0:
            for i in range(N_STATES):
                out[i] += c * K[r, i]


@numba.njit(cache=True, error_model="numpy", fastmath={"contract", "reassoc"})
def error_norm_853(K, x, x_new, step, rtol, atol):
    """dop853's error norm: its 5th-order estimate corrected by the 3rd-order one (Hairer's
    err5^2 / sqrt(err5^2 + 0.01 err3^2)), RMS over the states scaled as dopri5's ``error_norm``."""
    e5 = 0.0
    e3 = 0.0
    for i in range(N_STATES):
        a5 = 0.0
        a3 = 0.0
        for r in range(S853 + 1):
            a5 += E5_853[r] * K[r, i]
            a3 += E3_853[r] * K[r, i]
        scale = atol + rtol * max(abs(x[i]), abs(x_new[i]))
        e5 += (a5 / scale) ** 2
        e3 += (a3 / scale) ** 2
    if e5 == 0.0:
        return 0.0
    err = abs(step) * e5 / np.sqrt((e5 + 0.01 * e3) * N_STATES)
    return err if np.isfinite(err) else 1e10


@numba.njit(cache=True)
def dense_coefficients_853(x, x_new, K, step, F):
    """dop853's continuous extension of the step x -> x_new of ``step`` [s], its 3 extra stages in
    K[13:16]: fill F (N_DENSE853, n_states) for ``dense_value``."""
    for i in range(N_STATES):
        delta = x_new[i] - x[i]
        F[0, i] = delta
        F[1, i] = step * K[0, i] - delta
        F[2, i] = 2.0 * delta - step * (K[S853, i] + K[0, i])
        for row in range(N_DENSE853 - 3):
            acc = 0.0
            for r in range(N_K853):
                acc += D853[row, r] * K[r, i]
            F[3 + row, i] = step * acc


# The driver loop's names (``railsim.time.driver.METHOD_NAMES``): the step kernel.
LOOP_FLAGS = {"fastmath": {"contract"}, "error_model": "numpy"}
# K: the stages' rates; row S853, at the new state, is the next step's first; the continuous
# extension's 3 extra stages follow.
RATE_ROWS, START_ROW = N_K853, 0


@numba.njit(cache=True)
def scratch():
    """The continuous extension (N_DENSE853, n_states), in a tuple."""
    return (np.zeros((N_DENSE853, N_STATES)),)


@numba.njit(cache=True, inline="always")
def borrow(owned):
    return (borrowed(owned[0]),)


@numba.njit(cache=True, inline="always")
def end_inputs(u, space):
    return u  # from the last stage's call, at the new state


@numba.njit(cache=True, fastmath={"contract"}, error_model="numpy", inline="always")
def attempt(t, step, x, x_new, stage, K, space, linear, p, v0, accel, kind, coeffs, samples, places, law_kind,
            held, work, u, rtol, atol):
    """One step of ``step`` [s] from (t, x): the stages into K[1:S853 + 1], the 8th-order solution
    into x_new; returns the error norm and the right-hand side calls (S853)."""
    for s in range(1, S853):
        stage_sum(x, K, A853[s], s, step, stage)
        vector_field(t + C853[s] * step, stage, linear, p, v0, accel, kind, coeffs, samples, places,
                     law_kind, held, work, u, K[s])
    stage_sum(x, K, B853, S853, step, x_new)
    field(t + step, x_new, linear, p, v0, accel, kind, coeffs, samples, places, law_kind, held,
          work, u, K[S853])
    return error_norm_853(K, x, x_new, step, rtol, atol), S853


@numba.njit(cache=True, inline="always")
def retry_step(step, err, log_err_previous):
    return pi_retry(step, err, log_err_previous, ALPHA853, BETA853, MAX_SHRINK853, MAX_GROW853)


@numba.njit(cache=True, inline="always")
def accept_step(step, err, log_err_previous, rejected):
    return pi_accept(step, err, log_err_previous, rejected, ALPHA853, BETA853, MAX_SHRINK853, MAX_GROW853)


@numba.njit(cache=True, fastmath={"contract"}, error_model="numpy", inline="always")
def dense_prepare(t, step, x, x_new, stage, K, space, linear, p, v0, accel, kind, coeffs, samples, places,
                  law_kind, held, work, u):
    """The continuous extension's extra stages into K[S853 + 1:], then its coefficients; returns
    the right-hand side calls (3)."""
    for s in range(S853 + 1, N_K853):
        stage_sum(x, K, A853[s], s, step, stage)
        field(t + C853[s] * step, stage, linear, p, v0, accel, kind, coeffs, samples,
              places, law_kind, held, work, u, K[s])
    dense_coefficients_853(x, x_new, K, step, space[0])
    return N_K853 - S853 - 1


@numba.njit(cache=True, fastmath={"contract"}, error_model="numpy", inline="always")
def dense_at(x, x_new, K, space, step, theta, value, rate):
    dense_value(space[0], N_DENSE853, x, theta, step, value, rate)


@numba.njit(cache=True, inline="always")
def advance(K, space):
    copy_into(K[0], K[S853])


integrate_dop853 = _driver.adaptive_loop(globals(), "integrate_dop853")
