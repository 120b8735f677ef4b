"""The generated models' layouts for Python code: names, sizes, indices, and length checks.

Every vehicle of ``model.vehicles`` is generated into ``railsim.generated.<module>``
(module constants and kernels) with a sidecar ``generated/<module>.json``; everything
here comes from them, by vehicle name (default ``"paper"``). Nothing here knows how many
coordinates, wheelsets or inputs a vehicle has.
"""

import importlib
import json
from functools import cache
from importlib import resources

import numpy as np

from railsim.errors import RailsimInputError
from railsim.model.vehicles import generated_module

DEFAULT_VEHICLE = "paper"


@cache
def _forms():
    """Every generated model's name -> the vehicle it is a form of (from the sidecars in generated/)."""
    infos = (json.loads(entry.read_text()) for entry in resources.files("railsim.generated").iterdir()
             if entry.name.endswith(".json"))
    return {info["vehicle"]: info.get("variant_of", info["vehicle"]) for info in infos}


@cache
def vehicles():
    """The generated vehicles' names, the default first; a vehicle's further forms
    are not listed (`vehicle_of_form`)."""
    names = {base for name, base in _forms().items() if name == base}
    return tuple(sorted(names, key=lambda name: (name != DEFAULT_VEHICLE, name)))


def check_vehicle(vehicle):
    """``vehicle`` if it is generated (a vehicle or a form of one), else RailsimInputError naming the vehicles."""
    if not isinstance(vehicle, str) or vehicle not in _forms():
        raise RailsimInputError(f"vehicle {vehicle!r} is not a model railsim has; expected one of "
                                f"{', '.join(vehicles())}", "vehicle")
    return vehicle


def vehicle_of_form(name):
    """The vehicle whose generated form ``name`` is (``name`` itself for a vehicle)."""
    return _forms()[check_vehicle(name)]


def form_for(vehicle, values):
    """The generated form of ``vehicle`` a set of parameter values runs.

    A form listed in the vehicle's ``variants`` runs when every parameter it names is > 0 in
    ``values`` (e.g. yaw dampers with their series stiffness: k_yd > 0 and rho_yd > 0), the one
    that names the most where several do (series stiffness on contact tables); else the vehicle's
    own model.

    Parameters
    ----------
    vehicle : str
        A vehicle or any of its forms.
    values : dict of str to float
    """
    base = vehicle_of_form(vehicle)
    met = [(len(needs), form) for form, needs in sidecar(base).get("variants", {}).items()
           if all(values.get(name, 0.0) > 0 for name in needs)]
    return max(met)[1] if met else base  # the form that needs the most: series stiffness and tables


@cache
def generated(vehicle=DEFAULT_VEHICLE):
    """The generated module of ``vehicle`` (its numba kernels and layout constants)."""
    return importlib.import_module(f"railsim.generated.{generated_module(check_vehicle(vehicle))}")


@cache
def sidecar(vehicle=DEFAULT_VEHICLE):
    """The sidecar of ``vehicle`` as a dict (parameter vector order, units, coordinates, layout, hashes).

    Raises
    ------
    RuntimeError
        If the sidecar and the generated module come from different runs of
        ``make generate``.
    """
    module = generated_module(check_vehicle(vehicle))
    info = json.loads(resources.files("railsim.generated").joinpath(f"{module}.json").read_text())
    if info["model_sha256"] != generated(vehicle).MODEL_SHA256:
        raise RuntimeError(f"generated/{module}.json and generated/{module}.py disagree: run `make generate`")
    return info


def coordinates(vehicle=DEFAULT_VEHICLE):
    """The coordinate names in docs/model.md's order, tuple of length n."""
    return tuple(sidecar(check_vehicle(vehicle))["coordinates"])


def bodies(vehicle=DEFAULT_VEHICLE):
    """Body name -> its coordinate names."""
    return {body: tuple(names) for body, names in sidecar(vehicle)["bodies"].items()}


def body_of_coordinate(vehicle=DEFAULT_VEHICLE):
    """Index of each coordinate -> the name of its body, as a tuple of length n."""
    owner = {name: body for body, names in bodies(vehicle).items() for name in names}
    return tuple(owner[name] for name in coordinates(vehicle))


def input_names(vehicle=DEFAULT_VEHICLE):
    """The names of the inputs u (``eta_1``, ``F_d1``), tuple of length m."""
    return tuple(entry["name"] for entry in sidecar(vehicle)["inputs"])


def wheelsets(vehicle=DEFAULT_VEHICLE):
    """Each wheelset, leading first: name, bogie, state indices ``lateral`` and ``yaw``, and
    ``track_input`` (the u index of the track deviation under it); tuple of dict."""
    return tuple(dict(entry) for entry in sidecar(vehicle)["wheelsets"])


def wheelset_positions(params):
    """x of each wheelset along the car [m], leading first, ndarray (n_wheelsets,).

    Parameters
    ----------
    params : ParameterSet
    """
    model = generated(params.vehicle)
    out = np.empty(model.N_WHEELSETS)
    model.wheelset_positions(check_parameters(params.vector(), vehicle=params.vehicle), out)
    return out


def check_length(name, values, expected, vehicle=DEFAULT_VEHICLE):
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
                                f"(the layout of vehicle '{vehicle}', generated/{generated_module(vehicle)}.py)")
    return array


def check_state(x, name="state x", vehicle=DEFAULT_VEHICLE):
    """x as an array of the model's state size N_STATES, or RailsimInputError."""
    return check_length(name, x, generated(vehicle).N_STATES, vehicle)


def check_parameters(p, name="parameter vector p", vehicle=DEFAULT_VEHICLE):
    """p as an array of the generated parameter vector's size N_PARAMETERS (on contact tables,
    followed by the tables' block of its own stated size), or RailsimInputError."""
    model = generated(vehicle)
    if not model.TABLE_QUANTITIES:
        return check_length(name, p, model.N_PARAMETERS, vehicle)
    array = np.asarray(p, dtype=float)
    offset = model.N_PARAMETERS
    nodes = array[offset] if array.ndim == 1 and array.size > offset + 2 else 0
    if nodes < 4 or nodes != int(nodes) or not array[offset + 2] > 0:
        raise RailsimInputError(f"{name} of vehicle '{vehicle}': expected N_PARAMETERS = {offset} values, then "
                                "the contact tables' block (n >= 4 points, w0, dw > 0, the tables; "
                                "railsim.contact.tables.ContactTables.block)")
    return check_length(name, array, offset + 3 + 2 * int(nodes) * len(model.TABLE_QUANTITIES), vehicle)

