"""Parameter sets: TOML files with units and sources, overrides, validation, the vector.

A parameter file is TOML with optional ``name``, ``title`` and ``source`` keys
and a ``[parameters]`` table whose entries are either a number (SI units) or
``{ value = ..., unit = "...", source = "..." }``. A given unit must be the
model's unit for that name. Parameters with a default (``f11 = chi * Q``,
``f12 = 0``, the 0/1 switches) may be left out; every other one must be there.
"""

import difflib
import functools
import math
import tomllib
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from railsim.model.parameters import COORDINATE_MINIMUM, KIND_RANGES, SPEED_RANGE

from railsim.checks import number
from railsim.errors import ParameterError, RailsimInputError, RailsimWarning
from railsim.layout import (DEFAULT_VEHICLE, form_for, from_file, parameter_sets, sidecar, summary, vehicle_of_form,
                            vehicles)
from railsim.units import KMH
from railsim.vehicle import Vehicle

#: The built-in parameter sets: name (for `load_parameter_set`) -> its TOML file in ``model/parameter_sets/``
#: (every file there, named as the file with ``_`` as ``-``).
BUILTIN_SETS = {entry.name.removesuffix(".toml").replace("_", "-"): entry.name
                for entry in sorted(resources.files("railsim.model").joinpath("parameter_sets").iterdir(),
                                    key=lambda entry: entry.name) if entry.name.endswith(".toml")}


@dataclass(frozen=True)
class ParameterSet:
    """A validated set of parameter values.

    Attributes
    ----------
    name, title, source : str
        Identification and citation of the set.
    given : dict of str to float
        Values as given by the file and the overrides (SI units).
    sources : dict of str to str
        Where each given value comes from.
    values : dict of str to float
        ``given`` completed with the defaults.
    vehicle : Vehicle
        The generated model the set runs (a `railsim.Vehicle`, which is also its name): the vehicle it
        is for (``railsim.layout.vehicles()``),
        or the form of it its values ask for (``railsim.layout.form_for``: yaw dampers with
        k_yd > 0 run ``paper-yaw-dampers-series``, contact tables a ``-contact`` form). That model
        decides which parameters the set must hold.
    contact : railsim.contact.tables.ContactTables or None
        The contact tables of real profiles the wheelsets run on (`with_contact`); None: cones of
        conicity lam.
    """

    name: str
    title: str
    source: str
    given: dict
    sources: dict = field(default_factory=dict)
    vehicle: str = DEFAULT_VEHICLE
    contact: object = None
    values: dict = field(init=False)

    def __post_init__(self):
        base = vehicle_of_form(self.vehicle)
        values = _validated(self.given, self.name, base, self.sources)
        if (values["contact_tables"] == 1.0) != (self.contact is not None):
            raise ParameterError([f"contact_tables = {values['contact_tables']:g}: it is set with the tables "
                                  "themselves; attach them with ParameterSet.with_contact"])
        form = form_for(base, values)
        if form != base:
            values = _validated(self.given, self.name, form, self.sources)
        object.__setattr__(self, "vehicle", Vehicle.load(form))
        object.__setattr__(self, "values", values)

    def __getitem__(self, name):
        return self.values[name]

    def vector(self):
        """The parameter vector of the generated code, ndarray of shape (n_p,): the values in the
        generated order, then, on contact tables, the tables (``railsim.contact.tables``)."""
        scalars = np.array([self.values[name] for name in sidecar(self.vehicle)["parameter_vector"]], dtype=float)
        return scalars if self.contact is None else np.concatenate([scalars, self.contact.block()])

    def with_values(self, **overrides):
        """A new set with some values replaced (validated; defaults re-derived). On contact tables
        whose creep coefficients come from Hertz and Kalker at the wheel load, a new Q remakes them
        (``ContactTables.rebuilt``)."""
        _check_overrides(overrides)
        given = {**self.given, **{k: _as_float(k, v) for k, v in overrides.items()}}
        sources = {**self.sources, **dict.fromkeys(overrides, "override")}
        new = ParameterSet(self.name, self.title, self.source, given, sources, self.vehicle, self.contact)
        tables = self.contact
        if ("Q" in overrides and tables is not None and tables.geometry is not None
                and tables.options.get("creep") is None and new["Q"] != self["Q"]):
            return new.with_contact(tables.rebuilt(wheel_load=new["Q"]))
        return new

    def with_contact(self, tables):
        """A new set whose wheelsets run on contact tables (``railsim.contact.tables.ContactTables``,
        real profiles) instead of cones of conicity lam; None goes back to the cones."""
        from railsim.contact.tables import check_tables

        check_tables(tables)
        given = {k: v for k, v in self.given.items() if k != "contact_tables"}
        sources = {k: v for k, v in self.sources.items() if k != "contact_tables"}
        if tables is not None:
            given["contact_tables"], sources["contact_tables"] = 1.0, f"contact tables of {tables.source}"
        return ParameterSet(self.name, self.title, self.source, given, sources, self.vehicle, tables)

    def provenance(self):
        """What a result records of the set it ran: its name, the generated model (the vehicle's form,
        `railsim.layout.form_for`) and the source of its contact tables (None on cones)."""
        return {"parameter_set": self.name, "vehicle": self.vehicle,
                "contact_tables": self.sources.get("contact_tables")}

    def unit(self, name):
        """The SI unit of a parameter, e.g. ``"N/m"``."""
        return sidecar(self.vehicle)["parameters"][name]["unit"]


def _check_overrides(overrides, argument="overrides"):
    """Refuse overrides that are not a mapping of names, and overrides of recorded parameters
    (they would change nothing)."""
    if not isinstance(overrides, Mapping) or not all(isinstance(k, str) for k in overrides):
        raise RailsimInputError(f"{argument} = {overrides!r}: expected a dict of parameter name -> value, "
                                "e.g. {'k_oy': 1e6}", argument)
    recorded = sorted(set(overrides) & recorded_parameters())
    if recorded:
        raise ParameterError([f"parameter '{name}' is recorded only: no vehicle's equations use it, so an "
                              "override changes nothing; leave it out" for name in recorded])


def _as_float(name, value):
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ParameterError([f"parameter '{name}' = {value!r} is not a number; expected a finite number "
                              f"in {sidecar()['parameters'].get(name, {}).get('unit', 'SI units')}"])
    return float(value)


def _unknown(name, vehicle=DEFAULT_VEHICLE):
    known = list(sidecar(vehicle)["parameters"])
    swapped = [k for k in known if sorted(k) == sorted(name)]  # letters transposed, as k_yo for k_oy
    close = (swapped + [k for k in difflib.get_close_matches(name, known, n=3, cutoff=0.5) if k not in swapped])[:3]
    hint = f"; did you mean {', '.join(close)}?" if close else "; run `railsim params` for the list"
    return f"unknown parameter '{name}'{hint}"


def used_parameters(vehicle=DEFAULT_VEHICLE, given=()):
    """The parameters some equation of ``vehicle`` (any of its forms) uses.

    A factor of a default (``chi`` of ``f11 = chi * Q``) counts while a parameter it defaults is not
    in ``given``.

    Returns
    -------
    set of str
    """
    used = set(_in_equations(vehicle_of_form(vehicle)))
    for name, rule in sidecar()["defaults"].items():
        if isinstance(rule, list) and name in used and name not in given:
            used |= set(rule)
    return used


@functools.cache
def _in_equations(vehicle):
    variants = sidecar(vehicle)["variants"]
    return frozenset(sidecar(vehicle)["parameter_vector"]).union(
        *(set(summary(form)["parameter_vector"]) | set(needs) for form, needs in variants.items()))


@functools.cache
def recorded_parameters():
    """The parameters no vehicle's equations use (``I_ox``, ``chi_s``, ``v_max``): a set may hold
    them for the record. frozenset of str."""
    builtin = [name for name in vehicles() if from_file(name) is None]
    return frozenset(sidecar()["parameters"]).difference(*(used_parameters(name) for name in builtin))


def unused_parameters(given, vehicle=DEFAULT_VEHICLE):
    """The names in ``given`` that are known parameters but neither used by ``vehicle``'s equations nor
    recorded ones; list of str."""
    meta, used = sidecar(vehicle)["parameters"], used_parameters(vehicle, given) | recorded_parameters()
    return [name for name in given if name in meta and name not in used]


def _unused(name, vehicle):
    users = [other for other in vehicles() if name in used_parameters(other)]
    return (f"parameter '{name}' is not used by vehicle '{vehicle}'"
            + (f" (only by {', '.join(users)})" if users else "") + ": no term of its equations has it, so its "
            "value changes nothing")


def _range_problem(name, value, meta, on_mass_diagonal):
    """The problem with one value, or None."""
    unit, kind = meta[name]["unit"], meta[name]["kind"]
    low, inclusive, high = KIND_RANGES[kind]
    shown = "" if unit == "1" else f" {unit}"
    if not math.isfinite(value):
        return f"parameter '{name}' = {value} is not finite; expected a finite number in {unit}"
    if kind == "flag" and value not in (0.0, 1.0):
        return f"{name} = {value:g}: a switch must be 0 or 1"
    if name in on_mass_diagonal and value < COORDINATE_MINIMUM[kind]:
        return (f"{name} = {value:g}{shown}: a {kind} of a coordinate must be >= {COORDINATE_MINIMUM[kind]:g}"
                f"{shown}")
    if value < low or (value == low and not inclusive) or value > high:
        bracket = "[" if inclusive else "("
        return (f"{name} = {value:g}{shown} is outside the plausible range of a {kind}, "
                f"{bracket}{low:g}, {high:g}]{shown}; check the value and its unit (SI)")
    return None


def plausible_range(name, vehicle=DEFAULT_VEHICLE):
    """The plausible range of a parameter as text, e.g. ``"[0, 1e+10] N/m"`` (``railsim params``)."""
    meta = sidecar(vehicle)["parameters"][name]
    low, inclusive, high = KIND_RANGES[meta["kind"]]
    if meta["kind"] == "flag":
        return "0 or 1"
    if name in sidecar(vehicle)["mass_parameters"]:
        low, inclusive = COORDINATE_MINIMUM[meta["kind"]], True
    unit = "" if meta["unit"] == "1" else f" {meta['unit']}"
    return f"{'[' if inclusive else '('}{low:g}, {high:g}]{unit}"


def check_speed(speed, what="speed"):
    """Refuse a speed [m/s] that is not finite or outside ``SPEED_RANGE`` (1 to 1000 km/h).

    Raises
    ------
    RailsimInputError
    """
    if isinstance(speed, (bool, np.bool_)) or not isinstance(speed, (int, float, np.integer, np.floating)):
        number(speed, what, "m/s")  # raises, naming what was given
    low, high = SPEED_RANGE
    if not (math.isfinite(speed) and low * (1 - 1e-12) <= speed <= high * (1 + 1e-12)):
        raise RailsimInputError(f"{what} = {speed:g} m/s; expected a speed from {low:g} to {high:g} m/s "
                                f"({low * KMH:g} to {high * KMH:g} km/h)", what)
    return float(speed)


def check_speed_range(vmin, vmax):
    """The speed range arguments (vmin, vmax) [m/s]: each None (its default) or a speed
    (``check_speed``), and vmax > vmin where both are given.

    Raises
    ------
    RailsimInputError
        Naming the argument at fault.
    """
    vmin = None if vmin is None else check_speed(vmin, "vmin")
    vmax = None if vmax is None else check_speed(vmax, "vmax")
    if vmin is not None and vmax is not None and not vmax > vmin:
        raise RailsimInputError(f"speed range {vmin * KMH:g} to {vmax * KMH:g} km/h: expected vmax > vmin", "vmax")
    return vmin, vmax


def _validated(given, set_name, vehicle=DEFAULT_VEHICLE, sources=None):
    """Check every given value, add the defaults; raise one ParameterError with every problem.

    A value the vehicle's equations do not use is refused unless ``sources`` says it comes from a
    file (which `load_parameter_set` warns of): an override of it would change nothing.
    """
    meta, defaults = sidecar(vehicle)["parameters"], sidecar()["defaults"]
    on_mass_diagonal = set(sidecar(vehicle)["mass_parameters"])
    problems = [_unknown(name, vehicle) if name not in meta else _range_problem(name, value, meta, on_mass_diagonal)
                for name, value in given.items()]
    problems = [p for p in problems if p] + [f"{_unused(name, vehicle_of_form(vehicle))}; leave it out"
                                             for name in unused_parameters(given, vehicle)
                                             if (sources or {}).get(name, "override") == "override"]
    values = {k: v for k, v in given.items() if k in meta}
    for name, default in defaults.items():
        if name in given:
            continue
        if not isinstance(default, list):
            values[name] = float(default)
            continue
        absent = [f for f in default if f not in given]
        if absent:
            problems.append(f"parameter '{name}' is not given and its default {' * '.join(default)} "
                            f"needs {', '.join(absent)}; add them or {name} to set '{set_name}'")
        else:
            values[name] = math.prod(values[f] for f in default)
    for name in sidecar(vehicle)["parameter_vector"]:
        if name not in given and name not in defaults:
            problems.append(f"parameter '{name}' ({meta[name]['description']}, {meta[name]['unit']}) is "
                            f"missing from set '{set_name}'; add it to the file or to the overrides ({name}=VALUE)")
    if problems:
        raise ParameterError(problems)
    return values


def _read_toml(path):
    try:
        return tomllib.loads(Path(path).read_text())
    except FileNotFoundError:
        raise RailsimInputError(f"parameter file '{path}' does not exist; give a TOML file or one of "
                                f"the built-in sets: {', '.join(BUILTIN_SETS)}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise RailsimInputError(f"parameter file '{path}' cannot be read: {exc}") from None
    except tomllib.TOMLDecodeError as exc:
        raise RailsimInputError(f"parameter file '{path}' is not valid TOML: {exc}") from None


def parse_parameter_table(data, origin, vehicle=DEFAULT_VEHICLE):
    """Values, units checked, and sources from a parsed TOML document.

    Returns
    -------
    given : dict of str to float
    sources : dict of str to str
    """
    table = data.get("parameters")
    if not isinstance(table, dict):
        raise RailsimInputError(f"{origin}: expected a [parameters] table of NAME = value entries")
    meta = sidecar(vehicle)["parameters"]
    given, sources, problems = {}, {}, []
    for name, entry in table.items():
        source = origin
        if isinstance(entry, dict):
            unknown_keys = set(entry) - {"value", "unit", "source", "description"}
            if "value" not in entry or unknown_keys:
                problems.append(f"{origin}: entry '{name}' must be a number or a table with 'value' "
                                f"(and optional 'unit', 'source'); got keys {sorted(entry)}")
                continue
            unit, source = entry.get("unit"), entry.get("source", origin)
            if not isinstance(source, str) or (unit is not None and not isinstance(unit, str)):
                problems.append(f"{origin}: entry '{name}': 'unit' and 'source' must be text in quotes, "
                                f"e.g. {{ value = 885e3, unit = \"N/m\", source = \"Table 1\" }}")
                continue
            if name in meta and unit is not None and unit != meta[name]["unit"]:
                problems.append(f"{origin}: '{name}' has unit '{unit}'; expected '{meta[name]['unit']}' "
                                f"(values are in SI units)")
            entry = entry["value"]
        try:
            given[name] = _as_float(name, entry)
        except ParameterError as exc:
            problems.extend(exc.problems)
            continue
        sources[name] = source
    if problems:
        raise ParameterError(problems)
    return given, sources


def _declared_vehicle(data, key, origin, vehicle):
    """The vehicle a set's ``vehicle`` key names: a generated vehicle's (or a package's) name, or a
    vehicle file (``.py``, relative to the set's folder); absent, ``paper``, or for the set beside a
    vehicle file, that file's vehicle."""
    declared = data.get("vehicle")
    if declared is None:
        beside = vehicle is not None and key in parameter_sets(vehicle) and key not in BUILTIN_SETS
        return vehicle_of_form(vehicle) if beside else DEFAULT_VEHICLE
    if isinstance(declared, str) and declared.endswith(".py"):
        file = (Path(declared) if Path(declared).is_absolute() else Path(key).parent / declared).resolve()
        loaded = [name for name in vehicles() if (from_file(name) or {}).get("file") == file]
        return loaded[0] if loaded else Vehicle.from_file(file).base  # the version this process runs
    if not isinstance(declared, str) or _vehicle_of(declared) != declared:
        raise RailsimInputError(f"{origin}: vehicle = {declared!r}; expected one of {', '.join(vehicles())} or a "
                                "vehicle file (\"coach.py\", relative to the set's folder)", "vehicle")
    return declared


def _vehicle_of(name):
    """The vehicle ``name`` is (or a form of), None if railsim has none of that name."""
    try:
        return vehicle_of_form(name)
    except RailsimInputError:
        return None


def load_parameter_set(path_or_name=None, overrides=None, vehicle=None):
    """Load a parameter set from a built-in name or a TOML file, with overrides.

    A set declares its vehicle (top-level ``vehicle = "..."``): a vehicle's name or a vehicle file
    (``"coach.py"``, relative to the set's folder; `railsim.Vehicle.from_file`). Absent, it is
    ``"paper"``, except in the set beside a vehicle file (``coach.toml``), which is that file's.

    Parameters
    ----------
    path_or_name : str or Path, optional
        A built-in set (``BUILTIN_SETS``) or a path. Default: the vehicle's own set
        (``"table1"`` for the paper's car; for a vehicle file, the TOML beside it).
    overrides : dict of str to float, optional
        Values that replace those of the file (``--set NAME=VALUE``).
    vehicle : str, optional
        The vehicle the set must be for; a set for another vehicle is refused.

    Returns
    -------
    ParameterSet

    Raises
    ------
    RailsimInputError
        An unreadable or malformed file, or invalid values (every problem listed).
    """
    if path_or_name is not None and not isinstance(path_or_name, (str, Path)):
        raise RailsimInputError(f"path_or_name = {path_or_name!r}: expected a built-in set's name "
                                f"({', '.join(BUILTIN_SETS)}) or a TOML file's path", "path_or_name")
    _check_overrides({} if overrides is None else overrides)
    if vehicle is not None:
        vehicle_of_form(vehicle)  # a known vehicle or form, else the message naming them
    if path_or_name is None:
        own = () if vehicle is None else parameter_sets(vehicle)
        if vehicle is not None and not own:
            raise RailsimInputError(f"vehicle '{vehicle}' has no parameter set of its own; give one (path_or_name)",
                                    "path_or_name")
        key = parameter_sets(DEFAULT_VEHICLE)[0] if vehicle is None else own[0]
    else:
        key = str(path_or_name)
    if key in BUILTIN_SETS:
        origin = f"built-in set '{key}'"
        data = tomllib.loads(resources.files("railsim.model").joinpath("parameter_sets", BUILTIN_SETS[key]).read_text())
    else:
        origin = f"'{key}'"
        data = _read_toml(key)
    declared = _declared_vehicle(data, key, origin, vehicle)
    if vehicle is not None and declared != vehicle_of_form(vehicle):
        raise RailsimInputError(f"{origin} is a parameter set for vehicle '{declared}', not for '{vehicle}'; "
                                f"give a set for '{vehicle}' (its own: {(parameter_sets(vehicle) or ('none',))[0]})",
                                "vehicle")
    given, sources = parse_parameter_table(data, origin, declared)
    if key not in BUILTIN_SETS:
        for name in unused_parameters(given, declared):
            warnings.warn(f"{origin}: {_unused(name, declared)}", RailsimWarning, stacklevel=2)
    for name, value in (overrides or {}).items():
        given[name] = _as_float(name, value)
        sources[name] = "override"
    params = ParameterSet(str(data.get("name", Path(key).stem)), str(data.get("title", "")),
                          str(data.get("source", origin)), given, sources, declared)
    if vehicle is not None and vehicle != declared and params.vehicle != vehicle:
        needs = " and ".join(f"{name} > 0" for name in sidecar(declared)["variants"][vehicle])
        raise RailsimInputError(f"vehicle '{vehicle}' needs {needs}; {origin} with its overrides gives "
                                + ", ".join(f"{name} = {params[name]:g}" for name in sidecar(declared)["variants"][vehicle])
                                + f" (that is vehicle '{params.vehicle}')", "vehicle")
    return params
