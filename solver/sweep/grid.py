"""The grid of a parameter sweep: axes ``NAME=START:STOP:COUNT`` or ``NAME=A,B,C`` (``--param``), full factorial."""

import itertools
import math
from dataclasses import dataclass

import numpy as np

from railsim import checks
from railsim.errors import RailsimInputError

FORMS = "NAME=START:STOP:COUNT (e.g. k_oy=200e3:3e6:20) or NAME=A,B,C"
# Grid points of a sweep at most unless the caller allows more (max_points): the points, their
# keys and the store's claims are held in memory, and at seconds a point 100,000 take days.
MAX_POINTS = 100_000


@dataclass(frozen=True)
class Grid:
    """Swept parameters and their values; the points are every combination, in C order.

    Attributes
    ----------
    names : tuple of str
        In the order given (the grid's dimensions).
    values : tuple of tuple of float
        The values of each, increasing.
    log : tuple of str
        The names spaced logarithmically.
    """

    names: tuple
    values: tuple
    log: tuple = ()

    @property
    def shape(self):
        return tuple(len(v) for v in self.values)

    @property
    def size(self):
        return math.prod(self.shape)

    def points(self):
        """(index, {name: value}) for every point, index the flat C-order position."""
        for index, combination in enumerate(itertools.product(*self.values)):
            yield index, dict(zip(self.names, combination))

    def to_dict(self):
        return {name: list(values) for name, values in zip(self.names, self.values)}


def _number(text, spec):
    try:
        value = float(text)
    except ValueError:
        raise RailsimInputError(f"axis {spec}: '{text}' is not a number; expected {FORMS}") from None
    if not math.isfinite(value):
        raise RailsimInputError(f"axis {spec}: '{text}' is not finite; expected {FORMS}")
    return value


def parse_axis(spec, log=False, max_points=MAX_POINTS, override="max_points"):
    """One ``--param`` value: (name, values).

    Parameters
    ----------
    spec : str
        ``NAME=START:STOP:COUNT`` (COUNT >= 2 values from START to STOP,
        both included) or ``NAME=A,B,C``.
    log : bool
        Space START:STOP:COUNT logarithmically (START, STOP > 0).
    max_points, override
        A COUNT above the grid's limit is refused before its values are made (``check_size``).
    """
    name, sep, body = spec.partition("=")
    name = name.strip()
    if not sep or not name or not body.strip():
        raise RailsimInputError(f"axis '{spec}': expected {FORMS}")
    if ":" in body:
        parts = body.split(":")
        if len(parts) != 3:
            raise RailsimInputError(f"axis {spec}: expected START:STOP:COUNT, three fields")
        start, stop = _number(parts[0], spec), _number(parts[1], spec)
        try:
            count = int(parts[2])
        except ValueError:
            raise RailsimInputError(f"axis {spec}: COUNT '{parts[2]}' is not a whole number") from None
        if count < 2:
            raise RailsimInputError(f"axis {spec}: COUNT {count}: expected at least 2 (a list A,B for other cases)")
        if count > max_points:
            raise RailsimInputError(f"axis {spec}: COUNT {count} values alone exceed the {max_points:,} points a grid "
                                    f"holds at most; give a smaller COUNT, or allow more with {override}", "grid")
        if not stop > start:
            raise RailsimInputError(f"axis {spec}: expected STOP > START")
        if log:
            if start <= 0:
                raise RailsimInputError(f"axis {spec} with log {name}: log spacing needs START > 0")
            values = np.geomspace(start, stop, count)
        else:
            values = np.linspace(start, stop, count)
    else:
        values = sorted({_number(item, spec) for item in body.split(",") if item.strip()})
        if not values:
            raise RailsimInputError(f"axis '{spec}': no values; expected {FORMS}")
    return name, tuple(float(v) for v in values)


def parse_grid(specs, log_names=(), base=None, max_points=MAX_POINTS, cost=None, override="max_points"):
    """The grid of several ``--param`` specs.

    Parameters
    ----------
    specs : sequence of str
    log_names : sequence of str
        Names given to ``--log``; each must be swept with START:STOP:COUNT.
    base : ParameterSet, optional
        Checks every name and every value against the model's rules.
    max_points, cost, override
        As in ``check_size``.

    Returns
    -------
    Grid
    """
    if not specs:
        raise RailsimInputError(f"no axis given; expected at least one, {FORMS}")
    axes = [parse_axis(spec, spec.partition("=")[0].strip() in log_names, max_points, override) for spec in specs]
    names = [name for name, _ in axes]
    repeated = sorted({n for n in names if names.count(n) > 1})
    if repeated:
        raise RailsimInputError(f"axis {', '.join(repeated)} given more than once; give each parameter once")
    return make_grid(dict(axes), log_names, base, max_points, cost, override)


def check_size(shape, names, max_points=MAX_POINTS, cost=None, override="max_points"):
    """Refuse a grid of more than ``max_points`` points, before any point is made or checked.

    Parameters
    ----------
    shape : sequence of int
        The number of values of each axis.
    names : sequence of str
        The axes' names.
    max_points : int
        The caller's limit (MAX_POINTS unless allowed more).
    cost : float, optional
        Compute time of a point [s], for the message.
    override : str
        How the caller allows more (``max_points``, ``--max-points``), for the message.

    Raises
    ------
    RailsimInputError
        Naming ``grid``, with the number of points and what they would take.
    """
    size = math.prod(shape)
    if size > max_points:
        work = f", about {checks.duration_text(size * cost)} of computing at {cost:g} s a point" if cost else ""
        raise RailsimInputError(
            f"grid {' x '.join(names)} ({' x '.join(map(str, shape))} values): {size:,} points{work}; at most "
            f"{max_points:,} unless allowed: give fewer values, or allow more with {override}", "grid")


def make_grid(axes, log_names=(), base=None, max_points=MAX_POINTS, cost=None, override="max_points"):
    """The grid of ``axes`` (name -> values, increasing), checked.

    Parameters
    ----------
    axes : dict of str to tuple of float
    log_names : sequence of str
        The names spaced logarithmically; each must be an axis.
    base : ParameterSet, optional
        Checks every name and every value against the model's rules.
    max_points, cost, override
        As in ``check_size``, checked first.

    Returns
    -------
    Grid
    """
    check_size([len(values) for values in axes.values()], list(axes), max_points, cost, override)
    log_names = tuple(dict.fromkeys(log_names))
    for name in log_names:
        if name not in axes:
            raise RailsimInputError(f"log {name}: not swept; add an axis {name}=START:STOP:COUNT")
    if base is not None:
        from railsim.sweep.points import CONTACT_AXES, check_contact_axis

        for name, values in axes.items():
            if name in CONTACT_AXES:
                check_contact_axis(base, name, values)
                continue
            for value in values:
                try:
                    base.with_values(**{name: value})  # unknown names and out-of-range values raise here
                except RailsimInputError as exc:
                    raise RailsimInputError(str(exc), "grid") from None  # the grid's value at fault
    return Grid(tuple(axes), tuple(axes.values()), log_names)
