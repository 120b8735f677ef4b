"""The compiled kernels of each vehicle: the time loop, the shooting flow and the input laws.

The kernel modules (``KERNEL_MODULES``) are written once, against "the vehicle"
of the module they run in: each reads its generated model with `vehicle_of` and
its sibling kernels with `sibling`. The paper's car uses the modules as
imported; every other vehicle gets its own instance of each module, executed
from the same source with the vehicle's generated model bound, so numba
compiles (and inlines) that model's functions. ``railsim.numba_cache`` files
each instance's compiled code under its vehicle, so no vehicle can load another's.
"""

import importlib
import importlib.util
import sys
from types import SimpleNamespace

from railsim.layout import DEFAULT_VEHICLE, check_vehicle, generated
from railsim.numba_cache import VEHICLE_KEY

# (The track kernels do not depend on the vehicle: every instance shares railsim.inputs.track.)
KERNEL_MODULES = {
    "dampers": "railsim.inputs.dampers",
    "integrate": "railsim.time.integrate",
    "shooting": "railsim.cycles.shooting",
}


def vehicle_name(module_globals):
    """The vehicle a kernel module instance runs for (its globals), the paper's car by default."""
    return module_globals.get(VEHICLE_KEY, DEFAULT_VEHICLE)


def vehicle_of(module_globals):
    """The generated model of the vehicle a kernel module instance runs for."""
    return generated(vehicle_name(module_globals))


def sibling(name, module_globals):
    """Kernel module ``name`` (a key of ``KERNEL_MODULES``) for the same vehicle as the caller."""
    return _module(name, vehicle_name(module_globals))


_instances = {}  # vehicle -> {short name: module}


def _module(short, vehicle):
    """Kernel module ``short`` of ``vehicle``, made on first use (its own siblings made as it asks)."""
    if vehicle == DEFAULT_VEHICLE:
        return importlib.import_module(KERNEL_MODULES[short])
    found = _instances.setdefault(check_vehicle(vehicle), {})
    if short not in found:
        dotted = KERNEL_MODULES[short]
        name = f"{dotted}[{vehicle}]"
        spec = importlib.util.spec_from_file_location(name, importlib.util.find_spec(dotted).origin)
        module = importlib.util.module_from_spec(spec)
        setattr(module, VEHICLE_KEY, vehicle)
        sys.modules[name] = module
        spec.loader.exec_module(module)
        found[short] = module
    return found[short]


def kernels(vehicle=DEFAULT_VEHICLE):
    """The kernel modules of ``vehicle``, as attributes: ``kernels("wheelset").integrate.integrate``."""
    return SimpleNamespace(**{short: _module(short, vehicle) for short in KERNEL_MODULES})
