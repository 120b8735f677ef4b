"""The designed curve of the command line (``--radius --cant --transition --curve-length``) as a
``railsim.inputs.geometry.DesignedTrack``, the options' values checked one by one."""

import math

from railsim import checks
from railsim.errors import RailsimInputError
from railsim.inputs.geometry import MAX_CANT, MIN_RADIUS, DesignedTrack


def parse_curve_options(radius, cant_mm=None, transition=None, curve_length=None):
    """The curve of the command line's ``--radius --cant --transition --curve-length``, or None.

    Parameters
    ----------
    radius : float or None
        Radius [m]; negative for a curve to the right; None for no curve.
    cant_mm : float, optional
        Cant [mm], 0 to 200.
    transition, curve_length : float, optional
        Lengths [m], >= 0 (0 if None); they cannot both be 0.

    Returns
    -------
    DesignedTrack or None
        `DesignedTrack.curve` with 50 m straights before and after.
    """
    given = [flag for flag, value in (("--cant", cant_mm), ("--transition", transition),
                                      ("--curve-length", curve_length)) if value is not None]
    if radius is None:
        if given:
            raise RailsimInputError(f"{', '.join(given)} without --radius; expected --radius R [m] "
                                    "(negative for a curve to the right)", given[0])
        return None
    radius = checks.number(radius, "--radius", "m")
    if not (abs(radius) >= MIN_RADIUS):
        raise RailsimInputError(f"--radius {radius:g}: expected |radius| >= {MIN_RADIUS:g} m "
                                "(negative for a curve to the right)", "--radius")
    values = {}
    for flag, value, low, high, unit in (("--cant", cant_mm, 0.0, MAX_CANT * 1e3, "mm"),
                                         ("--transition", transition, 0.0, math.inf, "m"),
                                         ("--curve-length", curve_length, 0.0, math.inf, "m")):
        value = 0.0 if value is None else checks.number(value, flag, unit)
        if not low <= value <= high:
            limit = f"{low:g} to {high:g} {unit}" if math.isfinite(high) else f"a length >= {low:g} {unit}"
            raise RailsimInputError(f"{flag} {value:g}: expected {limit}", flag)
        values[flag] = value
    if values["--transition"] == 0 and values["--curve-length"] == 0:
        raise RailsimInputError(f"--radius {radius:g} without --curve-length or --transition: expected "
                                "--curve-length L [m] (the arc) and/or --transition L [m]", "--curve-length")
    return DesignedTrack.curve(abs(radius), cant=values["--cant"] / 1e3, transition=values["--transition"],
                               curve_length=values["--curve-length"],
                               direction="left" if radius > 0 else "right")
