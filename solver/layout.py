"""The generated model's layout for Python code: names, sizes, indices, and length checks.

Everything comes from ``railsim.generated.paper`` (module constants) and its
sidecar ``generated/paper.json``; nothing here knows how many coordinates,
wheelsets or inputs the vehicle has.
"""

import json
from functools import cache
from importlib import resources

import numpy as np

from railsim.errors import RailsimInputError
from railsim.generated import paper as vehicle


@cache
def sidecar():
    """The sidecar as a dict (parameter vector order, units, coordinates, layout, hashes).

    Raises
    ------
    RuntimeError
        If the sidecar and the generated module come from different runs of
        ``make generate``.
    """
    info = json.loads(resources.files("railsim.generated").joinpath("paper.json").read_text())
    if info["model_sha256"] != vehicle.MODEL_SHA256:
        raise RuntimeError("generated/paper.json and generated/paper.py disagree: run `make generate`")
    return info


def coordinates():
    """The coordinate names in docs/model.md's order, tuple of length n."""
    return tuple(sidecar()["coordinates"])


def states():
    """The state names, [q, q'] (``y_1``, ``y_1_d``), tuple of length 2n."""
    return tuple(sidecar()["states"])


def bodies():
    """Body name -> its coordinate names."""
    return {body: tuple(names) for body, names in sidecar()["bodies"].items()}


def body_of_coordinate():
    """Index of each coordinate -> the name of its body, as a tuple of length n."""
    owner = {name: body for body, names in bodies().items() for name in names}
    return tuple(owner[name] for name in coordinates())


def input_names():
    """The names of the inputs u (``eta_1``, ``F_d1``), tuple of length m."""
    return tuple(entry["name"] for entry in sidecar()["inputs"])


def inputs():
    """Each input's description: name, kind ("track", "damper force"), unit, and its
    wheelset (1-based) or element; tuple of dict."""
    return tuple(dict(entry) for entry in sidecar()["inputs"])


def wheelsets():
    """Each wheelset, leading first: name, bogie, state indices ``lateral`` and ``yaw``, and
    ``track_input`` (the u index of the track deviation under it); tuple of dict."""
    return tuple(dict(entry) for entry in sidecar()["wheelsets"])


def dampers():
    """Each controlled damper pair: element, input (u index of its force), upper and lower
    bodies; tuple of dict."""
    return tuple(dict(entry) for entry in sidecar()["dampers"])


def wheelset_positions(params):
    """x of each wheelset along the car [m], leading first, ndarray (n_wheelsets,).

    Parameters
    ----------
    params : ParameterSet
    """
    out = np.empty(vehicle.N_WHEELSETS)
    vehicle.wheelset_positions(check_length("parameter vector p", params.vector(), vehicle.N_PARAMETERS), out)
    return out


def check_length(name, values, expected):
    """``values`` as a float64 array of shape (expected,), or RailsimInputError naming it.

    Parameters
    ----------
    name : str
        What it is, for the message (``"initial state x0"``).
    values : array_like
    expected : int

    Returns
    -------
    ndarray, shape (expected,)
    """
    array = np.asarray(values, dtype=float)
    if array.ndim != 1 or array.shape[0] != expected:
        got = f"length {array.shape[0]}" if array.ndim == 1 else f"shape {array.shape}"
        raise RailsimInputError(f"{name} has {got}; expected length {expected} "
                                f"(the generated model's layout, generated/paper.py)")
    return array


def check_state(x, name="state x"):
    """x as an array of the model's state size N_STATES, or RailsimInputError."""
    return check_length(name, x, vehicle.N_STATES)


def check_parameters(p, name="parameter vector p"):
    """p as an array of the generated parameter vector's size N_PARAMETERS, or RailsimInputError."""
    return check_length(name, p, vehicle.N_PARAMETERS)


def check_inputs(u, name="input vector u"):
    """u as an array of the model's input count N_INPUTS, or RailsimInputError."""
    return check_length(name, u, vehicle.N_INPUTS)
