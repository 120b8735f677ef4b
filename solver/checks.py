"""Checks of the values a caller gives: one message form for every library argument.

Each check returns the value (as a float, an int, a bool, a tuple or an array, as it says) or
raises `RailsimInputError` naming the argument, the value given and what was expected, e.g.
``speed = -3 m/s; expected a number > 0 m/s``. ``where`` prefixes the message with the object
being built (``"periodic track"``).
"""

import math
import reprlib

import numpy as np

from railsim.errors import RailsimInputError


def _prefix(where):
    return f"{where}: " if where else ""


def number(value, name, unit="", where=None):
    """``value`` as a finite float; refuses non-numbers (booleans and strings too), NaN and infinities."""
    unit_text = f" in {unit}" if unit else ""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise RailsimInputError(f"{_prefix(where)}{name} = {value!r} is not a number; expected a number{unit_text}",
                                name)
    value = float(value)
    if not math.isfinite(value):
        raise RailsimInputError(f"{_prefix(where)}{name} = {value}; expected a finite number{unit_text}", name)
    return value


def positive(value, name, unit="", where=None, kind="a number"):
    """``value`` as a finite float > 0 (``kind`` words what it is: "a length")."""
    value = number(value, name, unit, where)
    if value <= 0:
        raise RailsimInputError(f"{_prefix(where)}{name} = {value:g}{_unit(unit)}; expected {kind} > 0{_unit(unit)}",
                                name)
    return value


def in_range(value, name, low, high, unit):
    """``value`` if finite and in [low, high], else RailsimInputError ``"{name} {value}: expected
    {low} to {high} {unit}"`` (``unit`` may carry a hint: ``"mm (1435 for standard gauge)"``)."""
    if not (math.isfinite(value) and low <= value <= high):
        raise RailsimInputError(f"{name} {value:g}: expected {low:g} to {high:g} {unit}".rstrip(), name)
    return value


def _unit(unit):
    return f" {unit}" if unit else ""


def problem(check, *args, **kwargs):
    """The message `check` would raise, or None: for collecting every problem before raising once."""
    try:
        check(*args, **kwargs)
    except RailsimInputError as exc:
        return str(exc)
    return None


def instance(value, types, name, expected):
    """``value`` if it is an instance of ``types``, else RailsimInputError ``"{name} = {value!r}:
    expected {expected}"`` (``expected`` in words: ``"a track (railsim.make_track(...))"``)."""
    if not isinstance(value, types):
        raise RailsimInputError(f"{name} = {reprlib.repr(value)}: expected {expected}", name)
    return value


def parameter_set(value, name="params"):
    """``value`` if it is a `ParameterSet`, else RailsimInputError naming ``load_parameter_set``."""
    from railsim.parameters import ParameterSet

    return instance(value, ParameterSet, name, "a ParameterSet (railsim.load_parameter_set())")


def callback(value, name="progress", call="progress(...)"):
    """``value`` if it is callable or None, else RailsimInputError (``call`` shows how it is called)."""
    if value is not None and not callable(value):
        raise RailsimInputError(f"{name} = {reprlib.repr(value)}: expected a function {call} or None", name)
    return value


def flag(value, name):
    """``value`` as a bool if it is one (numpy's too), else RailsimInputError: None, 0 and "yes" are not."""
    if not isinstance(value, (bool, np.bool_)):
        raise RailsimInputError(f"{name} = {reprlib.repr(value)}: expected True or False", name)
    return bool(value)


def count(value, name, low=1):
    """A whole number >= ``low`` as an int (a float, string or boolean refused), naming ``name``."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise RailsimInputError(f"{name} = {reprlib.repr(value)}: expected a whole number >= {low}", name)
    if value < low:
        raise RailsimInputError(f"{name} = {value}: expected a whole number >= {low}", name)
    return int(value)


def names(values, name, example):
    """``values`` as a tuple if a list or tuple of str (a str itself is refused: its letters are no
    names), else RailsimInputError naming ``name``; ``example`` shows the form."""
    if not isinstance(values, (list, tuple)) or not all(isinstance(v, str) for v in values):
        raise RailsimInputError(f"{name} {reprlib.repr(values)}: expected a sequence of names, e.g. {example}", name)
    return tuple(values)


def duration_text(seconds):
    """``seconds`` in words: "3 s", "2.5 h", "41 days" (for the size of work refused up front)."""
    for unit, size in (("days", 86400), ("h", 3600), ("min", 60)):
        if seconds >= 2 * size:
            return f"{seconds / size:.2g} {unit}"
    return f"{seconds:.2g} s"


def numeric_array(values, name, expected="a number or an array of numbers"):
    """``values`` as a float ndarray if it holds numbers only (not text, booleans, objects or a ragged
    list), else RailsimInputError ``"{name} = {values}: expected {expected}"``."""
    try:
        array = np.asarray(values)
    except (TypeError, ValueError):  # a ragged list
        array = None
    if array is None or array.dtype.kind not in "iuf":
        raise RailsimInputError(f"{name} = {reprlib.repr(values)}: expected {expected}", name)
    return array.astype(float)
