"""The compiled kernels of each vehicle: the time loop, the shooting flow and the input laws.

The kernel modules (``KERNEL_MODULES``) are templates written once, against "the vehicle"
of the module they run in: each reads its generated model with `vehicle_of` and
its sibling kernels with `sibling`. Every vehicle gets its own instance of each module, executed
from the same source with the vehicle's generated model bound, so numba
compiles (and inlines) that model's functions; importing a template as a plain module is an
ImportError that says so. ``railsim.numba_cache`` files
each instance's compiled code under its vehicle, so no vehicle can load another's.

The time loops have a second form (``time_loops(vehicle, passive=True)``): the same sources with
``PASSIVE`` in their globals, so that numba leaves the semi-active dampers' code
out of the vector field (about 45 ns of each of its calls, though a passive
run never executes that code). It is filed under ``<vehicle>+passive``; a method's loop reaches
the vector field of its own form (``sibling(..., same_form=True)``).
"""

import importlib
import importlib.util
import sys
from types import SimpleNamespace

from railsim.layout import DEFAULT_VEHICLE, check_vehicle, generated
from railsim.numba_cache import FORM_KEY, VEHICLE_KEY

# (The track kernels do not depend on the vehicle: every instance shares railsim.inputs.track.)
KERNEL_MODULES = {
    "dampers": "railsim.inputs.dampers",
    "driver": "railsim.time.driver",
    "dopri5": "railsim.time.dopri5",
    "dop853": "railsim.time.dop853",
    "integrate": "railsim.time.integrate",
    "rk4": "railsim.time.rk4",
    "rosenbrock": "railsim.time.rosenbrock",
    "bdf": "railsim.time.bdf",
    "sparse_w": "railsim.time.sparse_w",
    "shooting": "railsim.cycles.shooting",
}


def vehicle_name(module_globals):
    """The vehicle a kernel module instance runs for (its globals).

    Raises
    ------
    ImportError
        For a kernel module imported as a plain module: it is a template of no vehicle.
    """
    if VEHICLE_KEY not in module_globals:
        name = module_globals.get("__name__")
        short = next((key for key, dotted in KERNEL_MODULES.items() if dotted == name), "integrate")
        raise ImportError(f"{name} is a kernel template, compiled for one vehicle at a time: take a vehicle's "
                          f"instance from railsim.Vehicle.load(name).kernels.{short} (railsim.kernels)")
    return module_globals[VEHICLE_KEY]


def vehicle_of(module_globals):
    """The generated model of the vehicle a kernel module instance runs for."""
    return generated(vehicle_name(module_globals))


def sibling(name, module_globals, same_form=False):
    """Kernel module ``name`` (a key of ``KERNEL_MODULES``) for the same vehicle as the caller, in its
    full form, or with ``same_form`` in the caller's form (a method's loop on the time loop's own)."""
    return _module(name, vehicle_name(module_globals), module_globals.get(FORM_KEY) if same_form else None)


PASSIVE = "passive"  # the time loop's form without the semi-active dampers' code
_instances = {}  # (vehicle, form) -> {short name: module}


def _module(short, vehicle, form=None):
    """Kernel module ``short`` of ``vehicle`` in ``form`` (None: the full one), made on first use
    (its own siblings made as it asks)."""
    found = _instances.setdefault((check_vehicle(vehicle), form), {})
    if short not in found:
        dotted = KERNEL_MODULES[short]
        name = f"{dotted}[{vehicle}{'' if form is None else '+' + form}]"
        spec = importlib.util.spec_from_file_location(name, importlib.util.find_spec(dotted).origin)
        module = importlib.util.module_from_spec(spec)
        setattr(module, VEHICLE_KEY, vehicle)
        if form is not None:
            setattr(module, FORM_KEY, form)
        sys.modules[name] = module
        spec.loader.exec_module(module)
        found[short] = module
    return found[short]


def kernels(vehicle=DEFAULT_VEHICLE):
    """The kernel modules of ``vehicle``, as attributes: ``kernels("wheelset").integrate.integrate``."""
    return SimpleNamespace(**{short: _module(short, vehicle) for short in KERNEL_MODULES})


def passive_integrator(vehicle=DEFAULT_VEHICLE):
    """The time loop of ``vehicle`` compiled without the semi-active dampers (runs with no damper law)."""
    return _module("integrate", vehicle, PASSIVE)


TIME_LOOPS = ("driver", "dopri5", "dop853", "rk4", "rosenbrock", "bdf", "integrate")  # the driver, one module a method


def time_loops(vehicle=DEFAULT_VEHICLE, passive=False):
    """The time loops of ``vehicle``, one module a method (``.dopri5.integrate_dopri5``, ``.dop853``,
    ``.rosenbrock``, ``.bdf``, ``.rk4``) on their ``.driver``, and ``.integrate`` (dopri5 and dop853 by
    code), in their full form or, with ``passive``, without the semi-active dampers."""
    form = PASSIVE if passive else None
    return SimpleNamespace(**{short: _module(short, vehicle, form) for short in TIME_LOOPS})
