"""The classical fixed-step Runge-Kutta method (rk4) on a vehicle's vector field (a kernel template:
``Vehicle.kernels.rk4``).

``substeps`` equal steps per output interval (``railsim.time.simulate`` chooses them inside RK4's
stability region), on the vector field, the records, the checks and the output sampling of
``railsim.time.driver`` (the same vehicle's instance, in the same form), with whose adaptive loop it
shares its arguments (``substeps`` for ``control``, ``h0`` for its ``max_steps`` and ``corners``) and
returns. Fixed steps need no step control, events or dense output: its loop is its own.
"""

import numba
import numpy as np

import railsim.numba_cache  # noqa: F401  (before the kernels: caches them by source digest)
from railsim.inputs.track import placement
from railsim.kernels import sibling
from railsim.refcount import borrowed, keep_alive
from railsim.time.status import SUCCESS

_driver = sibling("driver", globals(), same_form=True)
N_STATES, N_INPUTS = _driver.N_STATES, _driver.vehicle.N_INPUTS
field, copy_into, _check, _sample = _driver.field, _driver.copy_into, _driver._check, _driver._sample
_run_arrays, _first_sample = _driver._run_arrays, _driver._first_sample
check_run_arguments = _driver.check_run_arguments


@numba.njit(cache=True, fastmath={"contract"}, error_model="numpy")
def integrate_rk4(t_out, x0, linear, p, v0, accel, track, dampers, substeps, y_limit, h0):
    """Integrate from t_out[0] by rk4 and record the state at every output time.

    Parameters
    ----------
    t_out, x0, linear, p, v0, accel, track, dampers, y_limit
        As the adaptive loop's (``railsim.time.driver``, ``integrate_dopri5``).
    h0 : float
        As the adaptive loop's ``control.h0``.
    substeps : int
        rk4 steps per output interval.

    Returns
    -------
    The returns of the adaptive loop (no step is rejected; the last one's ``h`` is the adaptive
    loop's first step from ``h0``, returned unchanged).
    """
    kind, coeffs, samples, offsets, design = track
    law_kind, law = dampers
    times, states, derivatives, inputs, u_owned, work_owned, held_owned = _run_arrays(t_out, x0, p, law_kind, law)
    places_owned = placement(kind, coeffs, offsets, design)
    n2 = N_STATES
    block_owned = np.zeros((7, n2))
    u, work, held, places = borrowed(u_owned), borrowed(work_owned), borrowed(held_owned), borrowed(places_owned)
    p, coeffs, samples = borrowed(p), borrowed(coeffs), borrowed(samples)
    block = borrowed(block_owned)
    K = block[:4]
    x, stage, f = block[4], block[5], block[6]
    copy_into(x, x0)
    k_out = t_out.size
    t = t_out[0]
    n_steps = n_rejected = n_fev = 0
    status, h = _first_sample(t_out, x, linear, p, v0, accel, kind, coeffs, samples, places, law_kind, held, work,
                              u, K[0], states, derivatives, inputs, y_limit, h0)
    n_fev += 1
    if status != SUCCESS or k_out < 2:
        return status, 1, times, states, derivatives, inputs, n_steps, n_rejected, n_fev, t, h
    for j in range(1, k_out):
        h_fixed = (t_out[j] - t) / substeps
        for _ in range(substeps):
            field(t, x, linear, p, v0, accel, kind, coeffs, samples, places, law_kind, held, work,
                  u, K[0])
            for i in range(n2):
                stage[i] = x[i] + 0.5 * h_fixed * K[0, i]
            field(t + 0.5 * h_fixed, stage, linear, p, v0, accel, kind, coeffs, samples, places,
                  law_kind, held, work, u, K[1])
            for i in range(n2):
                stage[i] = x[i] + 0.5 * h_fixed * K[1, i]
            field(t + 0.5 * h_fixed, stage, linear, p, v0, accel, kind, coeffs, samples, places,
                  law_kind, held, work, u, K[2])
            for i in range(n2):
                stage[i] = x[i] + h_fixed * K[2, i]
            field(t + h_fixed, stage, linear, p, v0, accel, kind, coeffs, samples, places,
                  law_kind, held, work, u, K[3])
            for i in range(n2):
                x[i] += h_fixed / 6.0 * (K[0, i] + 2.0 * K[1, i] + 2.0 * K[2, i] + K[3, i])
            t += h_fixed
            n_steps += 1
            n_fev += 4
            status = _check(x, u, y_limit)
            if status != SUCCESS:
                return status, j, times, states, derivatives, inputs, n_steps, n_rejected, n_fev, t, h
        t = t_out[j]
        _sample(j, t, x, linear, p, v0, accel, kind, coeffs, samples, places, law_kind, law, held, work, u, f,
                states, derivatives, inputs)
        n_fev += 1
    keep_alive(u_owned, work_owned, held_owned, places_owned, block_owned)
    return SUCCESS, k_out, times, states, derivatives, inputs, n_steps, n_rejected, n_fev, t, h
