"""BDF, the variable-order backward-differentiation time loop (orders 1 to 5, the NDF variant), on a
vehicle's vector field and its generated Jacobian (a kernel template: ``Vehicle.kernels.bdf``).

For the stiff runs, whose fast modes (the creep forces' at low speed) hold the explicit methods to
their stability limit and whose smooth solution lets a multistep method take long steps of high
order. The method is the quasi-constant step size NDF/BDF of Shampine and Reichelt (The MATLAB ODE
suite, SIAM J. Sci. Comput. 18, 1997), in the form of scipy's ``solve_ivp(method="BDF")``: the
history is the array D of the backward differences of the solution at the last points, spaced by
the step (D[0] = x_n, D[k] = nabla^k x_n), a step size change rescales D (``change_history``),
and each step solves its implicit equation by a simplified Newton iteration

    W dx = c f(t_new, x) - psi - d,    W = I - c J,    c = h / alpha_k,

whose matrix W is factored only when the step size or the order changes, and whose Jacobian J (the
generated ``jacobian_nonzeros``, the linear model's state matrix) is refreshed only where the
iteration fails to converge with the one held. W is factored through its reduced form, half the
size and sparse the way the vehicle is (``railsim.time.sparse_w``), so each Newton iteration is a
right-hand side and two sparse triangular solves.

Output: the states at the output times from the step's interpolating polynomial of the current order,
their derivatives from its derivative, the inputs at the interpolated state. Flange corners end a step
as in the other loops, and the history restarts at order 1 after one (the field's derivative jumps
there); with a damper law the steps end on every output time, where the held rates change, and the
history restarts there too (so ``auto`` takes rosenbrock, a one-step method, for a stiff controlled
run). Same arguments (less ``method``; ``control.max_step`` is not used) and returns as
``railsim.time.integrate.integrate``.
"""

import numba
import numpy as np

import railsim.numba_cache  # noqa: F401  (before the kernels: caches them by source digest)
from railsim.inputs.track import placement
from railsim.kernels import sibling
from railsim.refcount import borrowed, keep_alive
from railsim.time.status import STEP_TOO_SMALL, SUCCESS, TOO_MANY_STEPS
from railsim.time.tableaus import NDF_ALPHA as ALPHA, NDF_ERROR as ERROR_CONSTANTS, NDF_GAMMA as GAMMA_SUMS, \
    NDF_MAX_ORDER as MAX_ORDER

_loop = sibling("driver", globals(), same_form=True)  # the vector field, records, checks, events
_sparse = sibling("sparse_w", globals())
vehicle, N_STATES, EVENT_SLIVER = _loop.vehicle, _loop.N_STATES, _loop.EVENT_SLIVER
vector_field, vehicle_inputs, copy_into, jacobian = _loop.vector_field, _loop.vehicle_inputs, _loop.copy_into, \
    _loop.jacobian
_check, _sample, _switching, _crossing = _loop._check, _loop._sample, _loop._switching, _loop._crossing
_run_arrays, _first_sample = _loop._run_arrays, _loop._first_sample
check_run_arguments = _loop.check_run_arguments
factor_w, solve_w, PACKED_SIZE = _sparse.factor_w, _sparse.solve_w, _sparse.PACKED_SIZE

NEWTON_MAXITER = 4
MIN_FACTOR, MAX_FACTOR = 0.2, 10.0   # bounds of a step size change


@numba.njit(cache=True)
def _rescaling(order, factor, out):
    """The matrix of the history's change to a step ``factor`` times the current, (order + 1, order + 1) in
    ``out``: R[i, j] = prod_{m=1..i} (m - 1 - factor j) / m (Shampine & Reichelt's R; row 0 ones)."""
    for j in range(order + 1):
        out[0, j] = 1.0
    for i in range(1, order + 1):
        for j in range(order + 1):
            out[i, j] = out[i - 1, j] * (i - 1 - factor * j) / i


@numba.njit(cache=True, fastmath={"contract"})
def change_history(D, order, factor, scratch, rows):
    """Rescale the differences D[0..order] (of a step h) to the step ``factor`` h in place:
    D <- (R U)^T D with R = ``_rescaling(factor)`` and U = ``_rescaling(1)``. ``scratch`` (3, 6, 6),
    ``rows`` (6, n_states)."""
    R, U, RU = scratch[0], scratch[1], scratch[2]
    _rescaling(order, factor, R)
    _rescaling(order, 1.0, U)
    for i in range(order + 1):
        for j in range(order + 1):
            acc = 0.0
            for m in range(order + 1):
                acc += R[i, m] * U[m, j]
            RU[i, j] = acc
    for i in range(order + 1):
        for c in range(N_STATES):
            rows[i, c] = 0.0
        for m in range(order + 1):
            weight = RU[m, i]
            for c in range(N_STATES):
                rows[i, c] += weight * D[m, c]
    for i in range(order + 1):
        copy_into(D[i], rows[i])


@numba.njit(cache=True, fastmath={"contract"})
def _rms(x, scale):
    """sqrt(mean((x / scale)^2)) over the state."""
    acc = 0.0
    for i in range(N_STATES):
        acc += (x[i] / scale[i]) ** 2
    return np.sqrt(acc / N_STATES)


@numba.njit(cache=True, fastmath={"contract"})
def interpolate(D, order, t_new, step, t, out, rate):
    """The interpolating polynomial of the step ending at ``t_new`` (its differences D, of step ``step``)
    at time t into ``out``, and its time derivative into ``rate``:
    x(t) = D[0] + sum_k D[k] prod_{m<k} (t - t_new + m h) / ((m + 1) h)."""
    copy_into(out, D[0])
    for i in range(N_STATES):
        rate[i] = 0.0
    product, slope = 1.0, 0.0
    for k in range(1, order + 1):
        m = k - 1
        factor = (t - t_new + m * step) / ((m + 1) * step)
        slope = slope * factor + product / ((m + 1) * step)
        product *= factor
        for i in range(N_STATES):
            out[i] += D[k, i] * product
            rate[i] += D[k, i] * slope


@numba.njit(cache=True)
def _restart(D, x, f, step):
    """The history of order 1 at state x with rate f, for steps of ``step`` [s]."""
    D[:] = 0.0
    for i in range(N_STATES):
        D[0, i] = x[i]
        D[1, i] = step * f[i]


@numba.njit(cache=True)
def integrate_bdf(t_out, x0, linear, p, v0, accel, track, dampers, control, y_limit, max_steps, corners):
    """``integrate`` by the variable-order NDF/BDF with the generated Jacobian (the linear model: its state
    matrix). Same arguments (less ``method``; ``control.max_step`` is not used) and returns."""
    kind, coeffs, samples, offsets, design = track
    law_kind, law = dampers
    rtol, atol, h0, _ = control
    times, states, derivatives, inputs, u_owned, work_owned, held_owned = _run_arrays(t_out, x0, p, law_kind, law)
    places_owned = placement(kind, coeffs, offsets, design)
    k_out = t_out.size
    n2 = N_STATES
    nr = n2 - vehicle.N_COORDINATES
    J_owned, LU_owned, packed_owned = np.zeros((n2, n2)), np.zeros((nr, nr)), np.zeros(PACKED_SIZE)
    D_owned = np.zeros((MAX_ORDER + 3, n2))
    block_owned = np.zeros((8, n2))
    rescale_owned = np.zeros((3, MAX_ORDER + 1, MAX_ORDER + 1))
    rows_owned = np.zeros((MAX_ORDER + 1, n2))
    switching_owned = np.zeros((2, vehicle.N_WHEELSETS * corners.size))
    # Views that numba does not reference-count, as in ``integrate``.
    u, work, held, places = borrowed(u_owned), borrowed(work_owned), borrowed(held_owned), borrowed(places_owned)
    p, coeffs, samples = borrowed(p), borrowed(coeffs), borrowed(samples)
    J, LU, packed = borrowed(J_owned), borrowed(LU_owned), borrowed(packed_owned)
    D, block = borrowed(D_owned), borrowed(block_owned)
    rescale, rows = borrowed(rescale_owned), borrowed(rows_owned)
    f, x, y, d, psi, scale, dy, scratch = (block[0], block[1], block[2], block[3], block[4], block[5], block[6],
                                          block[7][:nr])
    switching = borrowed(switching_owned)
    g_old, g_new = switching[0], switching[1]
    copy_into(x, x0)
    t = t_out[0]
    n_steps = n_rejected = n_fev = 0
    status, h = _first_sample(t_out, x, linear, p, v0, accel, kind, coeffs, samples, places, law_kind, held, work,
                              u, f, states, derivatives, inputs, y_limit, h0)
    n_fev += 1
    if status != SUCCESS or k_out < 2:
        return status, 1, times, states, derivatives, inputs, n_steps, n_rejected, n_fev, t, h
    newton_tol = max(10.0 * 2.220446049250313e-16 / rtol, min(0.03, np.sqrt(rtol)))
    sampled = law_kind >= 0
    t_end = t_out[k_out - 1]
    _restart(D, x, f, h)
    order, equal_steps = 1, 0
    factored = False        # W is factored for the current c
    _switching(x, u, corners, g_old)
    jacobian(t, x, linear, p, v0, accel, u, J)
    j = 1
    forced = False          # the step was cut to end on a flange corner
    while j < k_out:
        if n_steps + n_rejected >= max_steps:
            return TOO_MANY_STEPS, j, times, states, derivatives, inputs, n_steps, n_rejected, n_fev, t, h
        target = t_out[j] if sampled else t_end
        last = h >= (target - t) * (1 - 1e-6)
        if last and h != target - t:
            change_history(D, order, (target - t) / h, rescale, rows)
            h = target - t
            equal_steps = 0
            factored = False
        if h < 1e-14 * max(1.0, abs(t)):
            return STEP_TOO_SMALL, j, times, states, derivatives, inputs, n_steps, n_rejected, n_fev, t, h
        t_new = target if last else t + h
        for i in range(n2):
            acc = 0.0
            for k in range(order + 1):
                acc += D[k, i]
            y[i] = acc
            scale[i] = atol + rtol * abs(acc)
            acc = 0.0
            for k in range(1, order + 1):
                acc += GAMMA_SUMS[k] * D[k, i]
            psi[i] = acc / ALPHA[order]
        c = h / ALPHA[order]
        current = False     # J was evaluated on this step's attempt
        converged = False
        iterations = 0
        while True:
            if not factored:
                factored = factor_w(J, c, LU, packed)
            if factored:
                for i in range(n2):
                    x[i] = y[i]
                    d[i] = 0.0
                previous = -1.0
                for iterations in range(1, NEWTON_MAXITER + 1):
                    vector_field(t_new, x, linear, p, v0, accel, kind, coeffs, samples, places, law_kind, held,
                                 work, u, f)
                    n_fev += 1
                    for i in range(n2):
                        dy[i] = c * f[i] - psi[i] - d[i]
                    solve_w(packed, c, dy, scratch)
                    norm = _rms(dy, scale)
                    if not np.isfinite(norm):
                        break
                    rate = norm / previous if previous > 0.0 else -1.0
                    if rate >= 1.0 or (rate > 0.0 and
                                       rate ** (NEWTON_MAXITER - iterations + 1) / (1.0 - rate) * norm > newton_tol):
                        break
                    for i in range(n2):
                        x[i] += dy[i]
                        d[i] += dy[i]
                    if norm == 0.0 or (rate > 0.0 and rate / (1.0 - rate) * norm < newton_tol):
                        converged = True
                        break
                    previous = norm
            if converged or current:
                break
            # A fresh Jacobian at the predicted state, then the iteration again.
            vehicle_inputs(t_new, y, p, v0, accel, kind, coeffs, samples, places, law_kind, held, work, u)
            jacobian(t_new, y, linear, p, v0, accel, u, J)
            current = True
            factored = False
        if not converged:
            n_rejected += 1
            change_history(D, order, 0.5, rescale, rows)
            h *= 0.5
            equal_steps = 0
            factored = False
            continue
        safety = 0.9 * (2 * NEWTON_MAXITER + 1) / (2 * NEWTON_MAXITER + iterations)
        for i in range(n2):
            scale[i] = atol + rtol * abs(x[i])
        err = ERROR_CONSTANTS[order] * _rms(d, scale)
        if err > 1.0:
            n_rejected += 1
            factor = max(MIN_FACTOR, safety * err ** (-1.0 / (order + 1)))
            change_history(D, order, factor, rescale, rows)
            h *= factor
            equal_steps = 0
            continue        # W of the old c is kept: the iteration converged with it
        if corners.size > 0 and not forced:
            _switching(x, u, corners, g_new)
            theta = _crossing(g_old, g_new)
            if EVENT_SLIVER < theta < 1.0 - EVENT_SLIVER:
                n_rejected += 1
                factor = theta + 0.5 * EVENT_SLIVER
                change_history(D, order, factor, rescale, rows)
                h *= factor
                equal_steps = 0
                factored = False
                forced = True
                continue
        status = _check(x, u, y_limit)
        # The new differences (of the polynomial through x_new): D^{k+1} x_new = D^k x_new - D^k x_n,
        # d = D^{order+1} x_new.
        for i in range(n2):
            D[order + 2, i] = d[i] - D[order + 1, i]
            D[order + 1, i] = d[i]
        for k in range(order, -1, -1):
            for i in range(n2):
                D[k, i] += D[k + 1, i]
        t = t_new
        n_steps += 1
        equal_steps += 1
        if not sampled:
            while j < k_out and t_out[j] <= t:
                interpolate(D, order, t, h, t_out[j], states[j], derivatives[j])
                vehicle_inputs(t_out[j], states[j], p, v0, accel, kind, coeffs, samples, places, law_kind, held,
                               work, inputs[j])
                j += 1
        if status != SUCCESS:
            return status, j, times, states, derivatives, inputs, n_steps, n_rejected, n_fev, t, h
        if forced or (sampled and last):
            # The field's derivative jumps at a corner, the held rates at a sample: a new history.
            if sampled and last:
                _sample(j, t, x, linear, p, v0, accel, kind, coeffs, samples, places, law_kind, law, held, work,
                        u, f, states, derivatives, inputs)
                j += 1
            else:
                vector_field(t, x, linear, p, v0, accel, kind, coeffs, samples, places, law_kind, held, work, u,
                             f)
            n_fev += 1
            _switching(x, u, corners, g_old)
            _restart(D, x, f, h)
            order, equal_steps = 1, 0
            factored = False
            forced = False
            continue
        if corners.size > 0:
            copy_into(g_old, g_new)
        if equal_steps < order + 1 or last:
            continue
        # A new order and step size, from the error estimates of the orders next to this one.
        # (An order that cannot be taken has an infinite error, which allows a growth of 0.)
        errors_down = ERROR_CONSTANTS[order - 1] * _rms(D[order], scale) if order > 1 else np.inf
        errors_up = ERROR_CONSTANTS[order + 1] * _rms(D[order + 2], scale) if order < MAX_ORDER else np.inf
        best, change = _growth(err, order + 1), 0
        down, up = _growth(errors_down, order), _growth(errors_up, order + 2)
        if down > best:
            best, change = down, -1
        if up > best:
            best, change = up, 1
        order += change
        factor = min(MAX_FACTOR, safety * best)
        change_history(D, order, factor, rescale, rows)
        h *= factor
        equal_steps = 0
        factored = False
    keep_alive(u_owned, work_owned, held_owned, places_owned, J_owned, LU_owned, packed_owned, D_owned, block_owned,
               rescale_owned, rows_owned, switching_owned)
    return SUCCESS, k_out, times, states, derivatives, inputs, n_steps, n_rejected, n_fev, t, h


@numba.njit(cache=True)
def _growth(err, exponent):
    """err^(-1 / exponent): the step factor an error norm allows (inf at 0)."""
    return err ** (-1.0 / exponent) if err > 0.0 else np.inf
