"""The generated models' layouts for Python code: names, sizes, indices, and length checks.

Every vehicle of ``model.vehicles`` is generated into ``railsim.generated.<module>``
(module constants and kernels) with a sidecar ``generated/<module>.json``; everything
here comes from them, by vehicle name (default ``"paper"``). Nothing here knows how many
coordinates, wheelsets or inputs a vehicle has.
"""

import importlib
import importlib.util
import json
import sys
from functools import cache
from importlib import resources
from pathlib import Path

import numpy as np

from railsim.errors import RailsimInputError
from railsim.model.vehicles import CONTACT, DEFAULT as DEFAULT_VEHICLE, generated_module

MANIFEST = "vehicle.json"  # in the folder of a vehicle generated from a user's file (railsim.vehicle_files)
DEFERRED = "contact"  # its subfolder of the forms on contact tables, derived on their first use
_from_files = {}  # vehicle or form name -> the folder of a vehicle generated from a user's file, and its file


@cache
def _builtin_forms():
    """Every built-in generated model's name -> the vehicle it is a form of (the sidecars in generated/)."""
    infos = (json.loads(entry.read_text()) for entry in resources.files("railsim.generated").iterdir()
             if entry.name.endswith(".json"))
    return {info["vehicle"]: info.get("variant_of", info["vehicle"]) for info in infos}


def _forms():
    """Every generated model's name -> the vehicle it is a form of: the built-in ones, then those of
    the user's files loaded in this process (`add_generated`)."""
    found = dict(_builtin_forms())
    found.update({name: entry["base"] for name, entry in _from_files.items()})
    return found


def vehicles():
    """The generated vehicles' names, the default first, then the built-in ones, then those of user's
    files loaded in this process; a vehicle's further forms are not listed (`vehicle_of_form`)."""
    names = {base for name, base in _forms().items() if name == base}
    return tuple(sorted(names, key=lambda name: (name != DEFAULT_VEHICLE, name in _from_files, name)))


def add_generated(folder, file=None):
    """Make the vehicle generated into ``folder`` from a user's file known to this process.

    Parameters
    ----------
    folder : Path
        Holds each form's ``<module>.py`` and ``<module>.json`` and the manifest ``vehicle.json``
        (``name``, ``key``: the content hash, ``forms``).
    file : Path, optional
        The vehicle's file (its parameter set is the TOML beside it).

    Returns
    -------
    str
        The vehicle's name.

    Raises
    ------
    RailsimInputError
        If the name is a built-in vehicle's, or another file's vehicle's in this process.
    """
    folder = Path(folder)
    manifest = json.loads((folder / MANIFEST).read_text())
    name = check_name_free(manifest["name"], file or folder, folder)
    deferred = manifest.get("deferred", {})
    for form in manifest["forms"]:
        _from_files[form] = {"folder": folder / DEFERRED if form in deferred else folder, "file": file, "base": name,
                             "key": manifest["key"], "summary": deferred.get(form)}
    return name


def pending(vehicle):
    """Whether ``vehicle`` is a user's form on contact tables whose code is not derived yet (it is on
    its first use, ``railsim.vehicle_files.generate_deferred``)."""
    entry = _from_files.get(str(vehicle))
    return entry is not None and entry["summary"] is not None and not (entry["folder"] / MANIFEST).is_file()


def _derived(vehicle):
    """The entry of a vehicle from a user's file (None for a built-in one), its code derived first if it
    is `pending`."""
    if pending(vehicle):
        from railsim.vehicle_files import generate_deferred

        generate_deferred(str(vehicle))
    return _from_files.get(str(vehicle))


def summary(vehicle):
    """``title``, ``internal`` and ``parameter_vector`` of a vehicle or form, without deriving a
    `pending` one (its ``parameter_vector`` is then a superset, ``railsim.vehicle_files.deferred_summary``)."""
    vehicle = check_vehicle(vehicle)
    return _from_files[vehicle]["summary"] if pending(vehicle) else sidecar(vehicle)


def check_name_free(name, file, folder=None):
    """``name`` if a vehicle from ``file`` (generated into ``folder``) may take it in this process.

    Raises
    ------
    RailsimInputError
        If a built-in vehicle has the name, or another file's vehicle, or this file's before an edit
        (a process runs one version of a vehicle: its compiled kernels are loaded).
    """
    held = _from_files.get(name)
    if name in _builtin_forms():
        other = f"the built-in vehicle '{name}'"
    elif held is None or held["folder"] == folder:
        return name
    elif held["file"] is not None and Path(held["file"]) == Path(file):
        raise RailsimInputError(f"{file} has changed since this process loaded its vehicle '{name}'; a process "
                                "runs one version of a vehicle: start a new one (restart the Python session) to "
                                "run the edited file", "vehicle")
    else:
        other = f"the vehicle of {held['file'] or held['folder']}"
    raise RailsimInputError(f"vehicle name '{name}' (of {file}) is taken by {other}; give this one another name: "
                            "rename the file (or Vehicle.from_file(FILE, name=...))", "vehicle")


def from_file(vehicle):
    """The folder and file of a vehicle generated from a user's file, or None for a built-in one;
    dict with ``folder``, ``file``, ``base``, ``key``."""
    return _from_files.get(str(vehicle))


def parameter_sets(vehicle):
    """The parameter sets written for ``vehicle``'s base vehicle, its own first: built-in names, or for a
    user's file the TOML beside it; tuple of str."""
    entry = _from_files.get(str(vehicle))
    if entry is None:
        return tuple(sidecar(vehicle_of_form(vehicle))["parameter_sets"])
    return () if entry["file"] is None else (str(Path(entry["file"]).with_suffix(".toml")),)


def cache_name(vehicle):
    """The name the compiled kernels of ``vehicle`` are filed under (``railsim.numba_cache``): a
    built-in vehicle's name; for a user's file, the name and its content hash, so that two files of
    one name never share compiled code."""
    entry = _from_files.get(str(vehicle))
    return str(vehicle) if entry is None else f"{vehicle}@{entry['key'][:16]}"


def check_vehicle(vehicle):
    """``vehicle`` if it is generated (a vehicle or a form of one), else RailsimInputError naming the vehicles."""
    if isinstance(vehicle, str) and vehicle not in _forms():
        from railsim.vehicle_files import load_entry_point  # a package's vehicle, generated on first use

        load_entry_point(vehicle) or load_entry_point(vehicle.removesuffix(CONTACT))
    if not isinstance(vehicle, str) or vehicle not in _forms():
        raise RailsimInputError(f"vehicle {vehicle!r} is not a model railsim has; expected one of "
                                f"{', '.join(vehicles())}", "vehicle")
    return vehicle


def vehicle_of_form(name):
    """The vehicle whose generated form ``name`` is (``name`` itself for a vehicle)."""
    name = check_vehicle(name)  # first: a package's vehicle becomes known
    return _forms()[name]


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
    module = generated_module(check_vehicle(vehicle))
    entry = _derived(vehicle)
    if entry is None:
        return importlib.import_module(f"railsim.generated.{module}")
    dotted = f"railsim_vehicles.{module}_{entry['key'][:16]}"
    if dotted not in sys.modules:
        spec = importlib.util.spec_from_file_location(dotted, entry["folder"] / f"{module}.py")
        sys.modules[dotted] = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(sys.modules[dotted])
    return sys.modules[dotted]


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
    entry = _derived(vehicle)
    folder = resources.files("railsim.generated") if entry is None else entry["folder"]
    info = json.loads(folder.joinpath(f"{module}.json").read_text())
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
    columns = 2 * len(model.TABLE_QUANTITIES) + len(model.TABLE_FLAGS)
    return check_length(name, array, offset + 3 + columns * int(nodes), vehicle)

