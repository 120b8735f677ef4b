"""Each wheel's forces along a time response: Y, Q, Y/Q, the wheelsets' sum Y and the wear number.

The generated ``wheel_rail_contact`` (``CONTACT_OUTPUTS``, docs/model.md "Curves") evaluated at every
recorded sample, from the sample's state and inputs (the track and the designed track under each body):
the same expressions the equations use, so the forces are the run's, not a reconstruction.

Signs, in the track's axes: each wheel's Y is its lateral force on its rail, positive outward from
the track (toward that rail's field side: the sense of flange climb on either rail), so Y/Q is the
derailment quotient of either wheel; sum Y is the wheelset's lateral force on the track, positive to
the left.
"""

import numpy as np

from railsim.layout import generated

# name -> (unit, description); each a signal per wheelset i, named ``<name>_<i>``.
SIGNALS = {
    "Y_left": ("N", "lateral force of the left wheel on its rail, outward"),
    "Y_right": ("N", "lateral force of the right wheel on its rail, outward"),
    "Q_left": ("N", "vertical load of the left wheel, with its quasi-static transfer"),
    "Q_right": ("N", "vertical load of the right wheel, with its quasi-static transfer"),
    "YQ_left": ("1", "Y/Q of the left wheel"),
    "YQ_right": ("1", "Y/Q of the right wheel"),
    "sumY": ("N", "lateral force of the wheelset on the track, to the left"),
    "Tgamma_left": ("N", "wear number of the left wheel, |F_x xi_x| + |F_y xi_y| summed over its contact points"),
    "Tgamma_right": ("N", "wear number of the right wheel, |F_x xi_x| + |F_y xi_y| summed over its contact points"),
}


def contact_columns(params, states, speeds, inputs):
    """The generated ``wheel_rail_contact`` at every sample: ``CONTACT_OUTPUTS`` by name.

    Parameters
    ----------
    params : ParameterSet
        The run's (its form's generated ``wheel_rail_contact``).
    states : ndarray, shape (k, n_states)
    speeds : ndarray, shape (k,)
        [m/s].
    inputs : ndarray, shape (k, n_inputs)
        Every input at each sample, as the run recorded them.

    Returns
    -------
    dict of str to ndarray, shape (k, n_wheelsets)
    """
    model = generated(params.vehicle)
    p = params.vector()
    contact = np.empty((len(states), model.N_WHEELSETS, len(model.CONTACT_OUTPUTS)))
    for k in range(len(states)):
        model.wheel_rail_contact(states[k], speeds[k], p, inputs[k], contact[k])
    return {name: contact[:, :, j] for j, name in enumerate(model.CONTACT_OUTPUTS)}


def wheel_rail_signals(column):
    """``SIGNALS`` from `contact_columns`: dict of str to ndarray, shape (k, n_wheelsets)."""
    y_left, y_right = -column["lateral_left"], column["lateral_right"]
    q_left, q_right = column["load_left"], column["load_right"]
    return {
        "Y_left": y_left, "Y_right": y_right, "Q_left": q_left, "Q_right": q_right,
        "YQ_left": y_left / q_left, "YQ_right": y_right / q_right, "sumY": -column["sum_y"],
        "Tgamma_left": column["wear_left"], "Tgamma_right": column["wear_right"],
    }
