"""RODAS3, the Rosenbrock time loop, on a vehicle's vector field and its generated Jacobian (a kernel
template: ``Vehicle.kernels.rosenbrock``).

A linearly implicit method for the runs whose fast modes (the creep forces' at low speed) hold the
explicit methods to their stability limit: its tableau is ``railsim.time.tableaus``' RODAS3, its
step kernel below (W factored once a step by ``railsim.time.sparse_w``, the stages, the error estimate, the cubic Hermite dense
output), and its loop, ``integrate_rosenbrock``, the adaptive driver loop of ``railsim.time.driver``
(the same vehicle's instance, in the same form) with this step: its vector field, records, checks
and flange-corner events. The Jacobian and df/dt are evaluated once per accepted state, and a step
rejected or cut at a flange corner reuses them.
"""

import math

import numba
import numpy as np

import railsim.numba_cache  # noqa: F401  (before the kernels: caches them by source digest)
from railsim.kernels import sibling
from railsim.refcount import borrowed
from railsim.time.tableaus import (ROS_A, ROS_AT_START, ROS_C, ROS_E, ROS_GAMMA, ROS_M, ROS_NODES, ROS_STAGES,
                                   ROS_TIME_WEIGHTS)

_driver = sibling("driver", globals(), same_form=True)
vehicle, N_STATES = _driver.vehicle, _driver.N_STATES
vector_field, copy_into, check_run_arguments = _driver.vector_field, _driver.copy_into, _driver.check_run_arguments
jacobian = _driver.jacobian
_sparse = sibling("sparse_w", globals())  # W's reduced form by its sparse LU
factor_w, solve_w, PACKED_SIZE = _sparse.factor_w, _sparse.solve_w, _sparse.PACKED_SIZE


ROS_SAFETY, ROS_MAX_GROW, ROS_MAX_SHRINK = 0.9, 5.0, 0.2
TIME_DERIVATIVE_STEP = 1.5e-8  # relative step of the finite difference for df/dt (sqrt of eps)


@numba.njit(cache=True)
def _hermite(x, x_new, f0, f_new, step, theta, out, rate):
    """The cubic Hermite interpolant of a step of ``step`` [s] (Hairer, Norsett, Wanner I, II.6, eq. 6.7)
    at theta in [0, 1] into ``out``, and its time derivative into ``rate`` (f0 and f_new at the ends)."""
    for i in range(N_STATES):
        delta = x_new[i] - x[i]
        inner = (1.0 - 2.0 * theta) * delta + (theta - 1.0) * step * f0[i] + theta * step * f_new[i]
        out[i] = x[i] + theta * delta + theta * (theta - 1.0) * inner
        slope = step * (f0[i] + f_new[i]) - 2.0 * delta
        rate[i] = (delta + (2.0 * theta - 1.0) * inner + theta * (theta - 1.0) * slope) / step


# The driver loop's names (``railsim.time.driver.METHOD_NAMES``): the step kernel.
LOOP_FLAGS = {}  # numba's defaults: no contraction (the loop's arithmetic as it was written)
# K: the stages' increments U (ROS_STAGES), then f at the step's start and at its end, a stage's f,
# df/dt
RATE_ROWS, START_ROW = ROS_STAGES + 4, ROS_STAGES
SINGULAR = math.inf  # ``attempt``'s error norm when W is singular (a finite one is at most 1e10)


@numba.njit(cache=True)
def scratch():
    """J (n_x, n_x), the LU's work array (n_x - n_q, n_x - n_q), its packed factors (``sparse_w``),
    ``solve_w``'s scratch and whether J and df/dt are those of the current (t, x) (``fresh``, one element)."""
    nr = N_STATES - vehicle.N_COORDINATES
    return (np.zeros((N_STATES, N_STATES)), np.zeros((nr, nr)), np.zeros(PACKED_SIZE), np.zeros(nr),
            np.zeros(1, dtype=np.bool_))


@numba.njit(cache=True, inline="always")
def borrow(owned):
    return borrowed(owned[0]), borrowed(owned[1]), borrowed(owned[2]), borrowed(owned[3]), borrowed(owned[4])


@numba.njit(cache=True, inline="always")
def end_inputs(u, space):
    return u  # from f's call at the new state


@numba.njit(cache=True, inline="always")
def attempt(t, step, x, x_new, stage, K, space, linear, p, v0, accel, kind, coeffs, samples, places, law_kind,
            held, work, u, rtol, atol):
    """One step of ``step`` [s] from (t, x): J and df/dt if not fresh, W's inverse, the stages, x_new,
    and on acceptance f at x_new into K[START_ROW + 1]; returns the error norm (SINGULAR if W is) and
    the right-hand side calls."""
    J, LU, packed, scratch, fresh = space
    U, f0, f_new, fi, dfdt = K[:ROS_STAGES], K[ROS_STAGES], K[ROS_STAGES + 1], K[ROS_STAGES + 2], K[ROS_STAGES + 3]
    n2 = N_STATES
    n_fev = 0
    if not fresh[0]:  # u holds the inputs at (t, x): from f0's call
        jacobian(t, x, linear, p, v0, accel, u, J)
        delta = TIME_DERIVATIVE_STEP * max(abs(t), step)
        vector_field(t + delta, x, linear, p, v0, accel, kind, coeffs, samples, places, law_kind, held, work,
                     u, dfdt)
        for i in range(n2):
            dfdt[i] = (dfdt[i] - f0[i]) / delta
        n_fev += 1
        fresh[0] = True
    gamma = step * ROS_GAMMA
    if not factor_w(J, gamma, LU, packed):
        return SINGULAR, n_fev
    for s in range(ROS_STAGES):
        if ROS_AT_START[s]:
            copy_into(fi, f0)
        else:
            for i in range(n2):
                acc = x[i]
                for r in range(s):
                    acc += ROS_A[s, r] * U[r, i]
                stage[i] = acc
            vector_field(t + ROS_NODES[s] * step, stage, linear, p, v0, accel, kind, coeffs, samples, places,
                         law_kind, held, work, u, fi)
            n_fev += 1
        row = U[s]
        for i in range(n2):  # W u_s = h gamma (f_s + sum_r C_sr u_r / h + gamma_s h df/dt)
            acc = fi[i] + ROS_TIME_WEIGHTS[s] * step * dfdt[i]
            for r in range(s):
                acc += ROS_C[s, r] * U[r, i] / step
            row[i] = gamma * acc
        solve_w(packed, gamma, row, scratch)
    err = 0.0
    for i in range(n2):
        acc = x[i]
        e = 0.0
        for r in range(ROS_STAGES):
            acc += ROS_M[r] * U[r, i]
            e += ROS_E[r] * U[r, i]
        x_new[i] = acc
        scale = atol + rtol * max(abs(x[i]), abs(acc))
        err += (e / scale) ** 2
    err = np.sqrt(err / n2)
    if not np.isfinite(err):
        err = 1e10
    if err <= 1.0:
        vector_field(t + step, x_new, linear, p, v0, accel, kind, coeffs, samples, places, law_kind, held, work,
                     u, f_new)  # the next step's f0, and the interpolant's end slope
        n_fev += 1
    return err, n_fev


@numba.njit(cache=True, inline="always")
def retry_step(step, err, log_err_previous):
    if err == SINGULAR:
        return 0.25 * step
    return step * max(ROS_MAX_SHRINK, ROS_SAFETY * err ** (-1.0 / 3.0))


@numba.njit(cache=True, inline="always")
def accept_step(step, err, log_err_previous, rejected):
    grow = ROS_MAX_GROW if err == 0.0 else min(ROS_MAX_GROW, ROS_SAFETY * err ** (-1.0 / 3.0))
    return step * (min(grow, 1.0) if rejected else grow), log_err_previous


@numba.njit(cache=True, inline="always")
def dense_prepare(t, step, x, x_new, stage, K, space, linear, p, v0, accel, kind, coeffs, samples, places,
                  law_kind, held, work, u):
    return 0  # the Hermite interpolant needs nothing more than the step's ends


@numba.njit(cache=True, inline="always")
def dense_at(x, x_new, K, space, step, theta, value, rate):
    _hermite(x, x_new, K[START_ROW], K[START_ROW + 1], step, theta, value, rate)


@numba.njit(cache=True, inline="always")
def advance(K, space):
    copy_into(K[START_ROW], K[START_ROW + 1])
    space[4][0] = False  # J and df/dt are of the old state


integrate_rosenbrock = _driver.adaptive_loop(globals(), "integrate_rosenbrock")
