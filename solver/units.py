"""Speeds: m/s inside railsim, km/h where people read them (the command line, tables, figures)."""

import numpy as np

from railsim import checks
from railsim.errors import RailsimInputError

#: km/h per m/s: a speed in km/h is ``KMH`` times the speed in m/s.
KMH = 3.6


def kmh_to_ms(kmh):
    """A speed in km/h -> m/s (float or ndarray)."""
    return _numeric(kmh, "kmh") / KMH


def ms_to_kmh(ms):
    """A speed in m/s -> km/h (float or ndarray)."""
    return _numeric(ms, "ms") * KMH


def _numeric(value, name):
    """``value`` if it is a number or an array of numbers (booleans and text are not), else RailsimInputError."""
    if isinstance(value, (bool, np.bool_)):
        raise RailsimInputError(f"{name} = {value!r}: expected a speed, a number or an array of numbers", name)
    checks.numeric_array(value, name, "a speed, a number or an array of numbers")
    return value
