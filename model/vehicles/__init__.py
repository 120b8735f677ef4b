"""The vehicles railsim generates, each a short assembly of ``model.components``.

Each module defines ``build(name)`` -> ``model.assembly.VehicleModel``, a one-line
``TITLE`` and ``PARAMETER_SETS`` (the built-in sets written for it). The
generated code of vehicle ``name`` is ``generated/<module>.py``.
"""

import importlib

# Vehicle name -> its module here (also the generated module's name).
VEHICLES = {
    "paper": "paper",
    "paper-yaw-dampers": "paper_yaw_dampers",
    "bogie": "bogie",
    "wheelset": "wheelset",
    "two-axle-wagon": "two_axle_wagon",
}
DEFAULT = "paper"


def vehicle_module(name):
    """The module of vehicle ``name`` (ValueError naming the vehicles if unknown)."""
    if name not in VEHICLES:
        raise ValueError(f"vehicle '{name}': expected one of {', '.join(VEHICLES)}")
    return importlib.import_module(f"{__name__}.{VEHICLES[name]}")


def build_model(name=DEFAULT):
    """The symbolic model of vehicle ``name``."""
    return vehicle_module(name).build(name)
