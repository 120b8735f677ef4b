"""The explicit adaptive methods by code (a kernel template: ``Vehicle.kernels.integrate``), and the
names the callers of the earlier single-module time layer reach here.

The time layer is one module per method, each with its step kernel, on one driver (scipy's
``integrate._ivp`` is the model):

- ``railsim.time.driver``: the vector field, a run's arrays and checks, the flange-corner events,
  output sampling, step control and the adaptive driver loop (``adaptive_loop``);
- ``railsim.time.dopri5``: Dormand-Prince 5(4) and its continuous extension of order 4;
- ``railsim.time.dop853``: Dormand-Prince 8(5,3) and its continuous extension of order 7, for
  tight tolerances;
- ``railsim.time.rosenbrock``: RODAS3, linearly implicit with the generated Jacobian, for runs
  whose fast modes hold dopri5 to its stability limit;
- ``railsim.time.rk4``: the classical fixed-step Runge-Kutta method;

their data in ``railsim.time.tableaus``, ``status`` and ``records``; ``railsim.time.simulate``
dispatches by method (``run_time_loop``).
"""

import numba

import railsim.numba_cache  # noqa: F401  (before the kernels: caches them by source digest)
from railsim.kernels import sibling
from railsim.time.status import DOP853, DOPRI5

_driver = sibling("driver", globals(), same_form=True)
_dopri5 = sibling("dopri5", globals(), same_form=True)
_dop853 = sibling("dop853", globals(), same_form=True)
# The names reached here before the split (railsim.cycles.shooting, railsim.time.reference, tests).
vehicle, N_STATES, EVENT_SLIVER, CONTROLLED = _driver.vehicle, _driver.N_STATES, _driver.EVENT_SLIVER, \
    _driver.CONTROLLED
check_run_arguments, copy_into, vector_field, vehicle_inputs = (_driver.check_run_arguments, _driver.copy_into,
                                                                _driver.vector_field, _driver.vehicle_inputs)
_check, _sample, _switching, _crossing = _driver._check, _driver._sample, _driver._switching, _driver._crossing
_run_arrays, _first_sample = _driver._run_arrays, _driver._first_sample
stage_state, error_norm = _dopri5.stage_state, _dopri5.error_norm
integrate_dopri5, integrate_dop853 = _dopri5.integrate_dopri5, _dop853.integrate_dop853


@numba.njit(cache=True)
def integrate(method, t_out, x0, linear, p, v0, accel, track, dampers, control, y_limit, max_steps, corners):
    """``railsim.time.dopri5.integrate_dopri5`` or ``railsim.time.dop853.integrate_dop853`` by
    ``method`` (DOPRI5 or DOP853; ValueError for another code: ``railsim.time.rk4`` runs RK4,
    ``railsim.time.rosenbrock`` ROSENBROCK); the other arguments and the returns are theirs
    (``railsim.time.driver``'s adaptive loop)."""
    if method == DOPRI5:
        return integrate_dopri5(t_out, x0, linear, p, v0, accel, track, dampers, control, y_limit, max_steps,
                                corners)
    if method == DOP853:
        return integrate_dop853(t_out, x0, linear, p, v0, accel, track, dampers, control, y_limit, max_steps,
                                corners)
    raise ValueError("integrate runs dopri5 and dop853 only (rk4: railsim.time.rk4, rosenbrock: "
                     "railsim.time.rosenbrock)")
