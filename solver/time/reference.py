"""scipy's ``solve_ivp`` on the generated right-hand side and Jacobian: the reference integrator."""

import numpy as np
from scipy.integrate import solve_ivp

from railsim.inputs.damper_laws import no_law, work_array
from railsim.inputs.track import placement
from railsim.layout import wheelset_positions
from railsim.time.records import STRAIGHT


def simulate_reference(params, options, track, method="Radau", rtol=1e-8, atol=1e-10):
    """Integrate with ``scipy.integrate.solve_ivp`` (the implicit methods use the generated Jacobian), on
    the set's vehicle.

    Parameters
    ----------
    params : ParameterSet
    options : SimulationOptions
        Speed, acceleration, duration, model, initial state and output times.
    track : track object of ``railsim.inputs.track``
    method : str
        Any solve_ivp method ("RK45", "DOP853", "Radau", "BDF", "LSODA").
    rtol, atol : float

    Returns
    -------
    scipy.integrate OdeResult
        ``t`` and ``y`` (n_states, k) at the options' output times.
    """
    vehicle, kernels = params.vehicle.module, params.vehicle.kernels  # the set's generated model, its loops
    x0, p, offsets = kernels.integrate.check_run_arguments(options.initial_state(params.vehicle), params.vector(),
                                                           track.offsets(wheelset_positions(params)))
    vector_field, n2 = kernels.integrate.vector_field, vehicle.N_STATES
    u, out, jac = np.zeros(vehicle.N_INPUTS), np.empty(n2), np.empty((n2, n2))
    fields = (options.linear, p, options.speed, options.acceleration, track.kind, track.coeffs,
              track.samples, placement(track.kind, track.coeffs, offsets, STRAIGHT), *no_law(),
              work_array(params.vehicle))

    def rhs(t, x):
        vector_field(t, x, *fields, u, out)
        return out.copy()

    def jacobian(t, x):
        vector_field(t, x, *fields, u, out)  # fills u, the inputs at t
        v = options.speed + options.acceleration * t
        if options.linear:
            vehicle.state_matrix(v, p, jac)
        else:
            vehicle.jacobian(t, x, v, p, u, jac)
        return jac.copy()

    t_out = options.output_times()
    implicit = method in ("Radau", "BDF", "LSODA")
    return solve_ivp(rhs, (t_out[0], t_out[-1]), x0, method=method, t_eval=t_out,
                     rtol=rtol, atol=atol, **({"jac": jacobian} if implicit else {}))
