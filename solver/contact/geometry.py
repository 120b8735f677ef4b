"""Rigid contact geometry of a wheelset on straight track: contact points, Δr, contact angles, roll.

Coordinates: x forward, y to the left, z up (as the rest of railsim). The
wheelset is displaced laterally by y (positive to the left) and, as a rigid
body, rises by z and rolls by phi (positive: the left wheel up) until both
wheels touch their rails without penetrating them. The wheelset has no yaw,
so the problem is the plane one of the profiles in the vertical plane of the
axle (the usual contact-geometry tabulation).

For y > 0 the left wheel rolls on a larger radius: Δr = r_L - r_R > 0.

Method. Both profiles are resampled densely (`Profile.sample`); for a trial
roll angle the vertical gap between each wheel and its rail is minimised over
the wheel's samples (with a parabolic refinement between samples), and the
roll angle is found, for all y at once, by a safeguarded Newton iteration on
the difference of the two gaps (its exact derivative is that of the gap at the
minimising point). The wheelset then rises by the common gap.

A second point of contact (tread and flange) is reported when another local
minimum of a wheel's gap, at least 2 mm along the profile from the first, is
closer than ``two_point_tolerance`` (the rigid model touches at two points
only at isolated y; the elastic approach of real contact, some 0.05 mm, makes
the second one carry load). A jump is a move of the contact point on the
wheel by more than ``jump_threshold`` between neighbouring y.

The result is a `ContactGeometry`: plain arrays on a uniform y grid, which
later work passes to generated code as tables of w = y - eta.
"""

import os
from dataclasses import dataclass, field

import numpy as np

from railsim.checks import in_range, number, positive
from railsim.contact.profiles import (MEASURING_CIRCLE_TO_FLANGE_BACK, Profile, gauge_point, parse_inclination,
                                      read_profile)
from railsim.errors import NumericalError, RailsimInputError

DEFAULT_GAUGE = 1.435          # m, measured 14 mm below the top of the rails
DEFAULT_FLANGE_BACK = 1.360    # m, between the backs of the flanges
DEFAULT_RADIUS = 0.46          # m, nominal rolling radius at the measuring circle
GAUGE_DEPTH = 0.014            # m
SECOND_CONTACT_SEPARATION = 0.002  # m along the wheel profile
MAX_SLOPE = 20.0  # rail slope bound for interpolation (87 degrees; contact angles stay below 80)
FLANGE_HEIGHT = 0.010  # m above the measuring circle, where a flange's thickness is measured (EN 15313)
FLANGE_ANGLE = 0.5     # rad: a contact angle above this is on the flange
MEMORY_LIMIT = 4e9     # bytes: the most the contact search's arrays may take
SEARCH_BYTES = 80      # bytes of those arrays per (position, wheel sample) pair searched (measured: 10 doubles)


@dataclass(frozen=True)
class ContactGeometry:
    """Contact geometry of a wheelset against its lateral displacement.

    Every array has shape (n,), one value per entry of ``y``; SI units (m, rad, 1/m).
    Left and right quantities are each wheel's own: contact angles are positive when the
    contact plane tilts toward flange contact on that wheel; lateral positions on a wheel are
    measured from its measuring circle, on a rail from the top of its head, both positive toward
    the field side of that wheel or rail.

    Attributes
    ----------
    y : ndarray
        Lateral displacement of the wheelset, positive to the left [m]; uniform.
    z : ndarray
        Rise of the wheelset centre from the centred position [m].
    roll : ndarray
        Roll angle, positive with the left wheel up [rad].
    r_left, r_right : ndarray
        Rolling radii [m].
    delta_r : ndarray
        r_left - r_right [m].
    angle_left, angle_right : ndarray
        Contact angles [rad].
    wheel_left, wheel_right, rail_left, rail_right : ndarray
        Lateral contact positions on the wheel and rail profiles [m].
    y_contact_left, y_contact_right : ndarray
        Lateral positions of the contact points in the track [m].
    curvature_wheel_left, curvature_wheel_right, curvature_rail_left, curvature_rail_right : ndarray
        Profile curvatures across the rolling direction at the contact points [1/m], positive for
        a surface convex toward the other body.
    a_left, a_right, b_left, b_right : ndarray
        Principal relative curvatures (Hertz's A, rolling direction, and B, across) [1/m]:
        A = cos(d) / (2 r) with d the profile's slope angle on the wheel, B = (k_w + k_r) / 2.
    two_point_left, two_point_right : ndarray of bool
    second_gap_left, second_gap_right : ndarray
        Gap at a second local minimum [m] (NaN: none).
    jump_left, jump_right : ndarray of bool
        The contact point on the wheel jumped from the previous y to this one.
    radius, gauge, flange_back : float
        Nominal rolling radius, track gauge and flange-back spacing [m].
    e0 : float
        Half the lateral distance between the two contact points in the centred position [m].
    wheel, rail : Profile
        The profiles used (the rail at its inclination in the track).
    """

    y: np.ndarray
    z: np.ndarray
    roll: np.ndarray
    r_left: np.ndarray
    r_right: np.ndarray
    delta_r: np.ndarray
    angle_left: np.ndarray
    angle_right: np.ndarray
    wheel_left: np.ndarray
    wheel_right: np.ndarray
    rail_left: np.ndarray
    rail_right: np.ndarray
    y_contact_left: np.ndarray
    y_contact_right: np.ndarray
    curvature_wheel_left: np.ndarray
    curvature_wheel_right: np.ndarray
    curvature_rail_left: np.ndarray
    curvature_rail_right: np.ndarray
    a_left: np.ndarray
    a_right: np.ndarray
    b_left: np.ndarray
    b_right: np.ndarray
    two_point_left: np.ndarray
    two_point_right: np.ndarray
    second_gap_left: np.ndarray
    second_gap_right: np.ndarray
    jump_left: np.ndarray
    jump_right: np.ndarray
    radius: float
    gauge: float
    flange_back: float
    e0: float
    wheel: Profile = field(repr=False)
    rail: Profile = field(repr=False)

    @property
    def two_point(self):
        """Two-point contact on either wheel, shape (n,) of bool."""
        return self.two_point_left | self.two_point_right

    def columns(self):
        """The table in output units: name -> array (mm, rad, 1/m, 0/1), the issue's columns first."""
        mm = 1e3
        return {
            "y_mm": self.y * mm, "r_left_mm": self.r_left * mm, "r_right_mm": self.r_right * mm,
            "delta_r_mm": self.delta_r * mm, "contact_angle_left_rad": self.angle_left,
            "contact_angle_right_rad": self.angle_right, "roll_rad": self.roll,
            "two_point": self.two_point.astype(int), "z_mm": self.z * mm,
            "wheel_contact_left_mm": self.wheel_left * mm, "wheel_contact_right_mm": self.wheel_right * mm,
            "rail_contact_left_mm": self.rail_left * mm, "rail_contact_right_mm": self.rail_right * mm,
            "y_contact_left_mm": self.y_contact_left * mm, "y_contact_right_mm": self.y_contact_right * mm,
            "curvature_wheel_left_1pm": self.curvature_wheel_left,
            "curvature_wheel_right_1pm": self.curvature_wheel_right,
            "curvature_rail_left_1pm": self.curvature_rail_left,
            "curvature_rail_right_1pm": self.curvature_rail_right,
            "A_left_1pm": self.a_left, "B_left_1pm": self.b_left,
            "A_right_1pm": self.a_right, "B_right_1pm": self.b_right,
            "two_point_left": self.two_point_left.astype(int), "two_point_right": self.two_point_right.astype(int),
            "second_gap_left_mm": self.second_gap_left * mm, "second_gap_right_mm": self.second_gap_right * mm,
            "jump_left": self.jump_left.astype(int), "jump_right": self.jump_right.astype(int),
        }

    def table(self, w=None, wheel_load=None, young=None, poisson=None):
        """The tables for a running wheelset: Δr, contact angles, roll and rise against w = y - eta.

        Parameters
        ----------
        w : ndarray, optional
            Grid [m]; default this geometry's own uniform ``y``.
        wheel_load : float, optional
            Vertical load per wheel [N]: adds each wheel's Kalker coefficients ``f11_left``,
            ``f22_left``, ``f23_left``, ``f33_left`` (and right) of `railsim.contact.hertz.contact_creep_table`.
        young, poisson : float, optional
            Elastic constants for the creep coefficients (default steel, see `railsim.contact.hertz`).

        Returns
        -------
        dict of str to ndarray
            ``w``, ``delta_r``, ``angle_left``, ``angle_right``, ``roll``, ``z`` (and the creep
            coefficients), each shape (n,), SI units.
        """
        columns = {n: getattr(self, n) for n in ("delta_r", "angle_left", "angle_right", "roll", "z")}
        if wheel_load is not None:
            from railsim.contact import hertz

            creep = hertz.contact_creep_table(self, wheel_load, hertz.YOUNG if young is None else young,
                                              hertz.POISSON if poisson is None else poisson)
            columns.update({f"{f}_{side}": creep[f"{f}_{side}"] for f in ("f11", "f22", "f23", "f33")
                            for side in ("left", "right")})
        if w is None:
            return {"w": self.y.copy(), **{n: np.array(v, dtype=float) for n, v in columns.items()}}
        w = np.asarray(w, dtype=float)
        return {"w": w, **{n: np.interp(w, self.y, v) for n, v in columns.items()}}

    def summary(self):
        """Main figures: mean Δr slope over abs(y) <= 1 mm, flange contact, two-point contact and jumps (mm, rad)."""
        centre = np.abs(self.y) <= 1e-3 + 1e-12
        slope = np.polyfit(self.y[centre], self.delta_r[centre], 1)[0] if centre.sum() >= 3 else float("nan")
        info = {"points": int(self.y.size), "y_range_mm": [float(self.y[0] * 1e3), float(self.y[-1] * 1e3)],
                "e0_mm": self.e0 * 1e3, "delta_r_slope_within_1mm": float(slope),
                "half_slope_within_1mm": float(slope / 2),
                "max_contact_angle_rad": float(np.nanmax(np.maximum(self.angle_left, self.angle_right)))}
        flange = self.y[(self.angle_left > FLANGE_ANGLE)]
        info["flange_contact_from_y_mm"] = float(flange.min() * 1e3) if flange.size else None
        info["two_point_y_mm"] = [float(v) for v in self.y[self.two_point] * 1e3]
        jumps = self.y[self.jump_left | self.jump_right] * 1e3
        info["jump_y_mm"] = [float(v) for v in jumps]
        return info

    def to_xarray(self):
        """An xarray Dataset indexed by y_mm (for .nc output)."""
        import xarray as xr

        cols = self.columns()
        y = cols.pop("y_mm")
        ds = xr.Dataset({name: ("y_mm", values) for name, values in cols.items()}, coords={"y_mm": y})
        ds.attrs.update({"sign_convention": "y positive to the left; delta_r = r_left - r_right > 0 for y > 0",
                         "wheel": self.wheel.name, "rail": self.rail.name,
                         "gauge_mm": self.gauge * 1e3, "flange_back_mm": self.flange_back * 1e3,
                         "radius_m": self.radius, "e0_mm": self.e0 * 1e3})
        return ds


def prepare_profiles(wheel, rail, rail_inclination=None, units=None, rail_mirror=False):
    """The wheel and rail profiles from names, paths or Profiles, the rail at its inclination in the track.

    Parameters
    ----------
    wheel, rail : str, Path or Profile
    rail_inclination : str or float, optional
        The rail's inclination in the track ("none", "1:20", "1:40"); default: as the profile is.
    units : {"mm", "m"}, optional
        Units of CSV files.
    rail_mirror : bool
        Reverse the rail file's lateral axis.

    Returns
    -------
    (Profile, Profile)
    """
    for name, value in (("wheel", wheel), ("rail", rail)):
        if not isinstance(value, (str, os.PathLike, Profile)):
            raise RailsimInputError(f"{name} = {value!r:.60}: expected a built-in profile name, a file path or a "
                                    "Profile", name)
    if not isinstance(wheel, Profile):
        wheel = _read(wheel, "wheel", units)
    if not isinstance(rail, Profile):
        rail = _read(rail, "rail", units, rail_mirror)
    if wheel.kind != "wheel" or rail.kind != "rail":
        raise RailsimInputError(f"wheel profile {wheel.name} is a {wheel.kind}, rail profile {rail.name} a "
                                f"{rail.kind}; give a wheel and a rail")
    if rail_inclination is not None:
        rail = rail.inclined(parse_inclination(rail_inclination, "rail_inclination"))
    return wheel, rail


def _read(source, kind, units, mirror=False):
    """`read_profile` of the ``kind`` argument: its errors about the file name that argument."""
    try:
        return read_profile(source, kind, units, mirror=mirror)
    except RailsimInputError as exc:
        if exc.argument in (None, "source"):
            exc.argument = kind
        raise


def contact_geometry(wheel="S1002", rail="UIC60-1:40", *, rail_inclination=None, gauge=DEFAULT_GAUGE,
                     flange_back=DEFAULT_FLANGE_BACK, radius=DEFAULT_RADIUS, y_max=0.015, step=5e-5,
                     units=None, rail_mirror=False, two_point_tolerance=5e-5, jump_threshold=1e-3,
                     sample_step=2e-5):
    """The rigid contact geometry of a wheelset on a profile pair for y in [-y_max, y_max].

    Both sides use the same wheel and rail profile, mirrored for the right side.

    Parameters
    ----------
    wheel, rail : str, Path or Profile
        Built-in names (``"S1002"``, ``"UIC60-1:40"``), files, or profiles.
    rail_inclination : str or float, optional
        Rail inclination in the track; default: the profile as it is (see `Profile.inclined`).
    gauge : float
        Track gauge [m], between the gauge faces 14 mm below the top of the rails.
    flange_back : float
        Distance between the backs of the two flanges [m].
    radius : float
        Nominal rolling radius at the measuring circle [m].
    y_max, step : float
        Half range and step of the lateral displacement [m]; ``y_max`` a multiple of ``step``.
    units : {"mm", "m"}, optional
        Units of CSV profile files.
    rail_mirror : bool
        Reverse the rail file's lateral axis.
    two_point_tolerance : float
        Gap [m] below which a second local minimum counts as a second contact point.
    jump_threshold : float
        Move of the contact point on the wheel [m] between neighbouring y that counts as a jump.
    sample_step : float
        Arc-length spacing of the profile samples [m].

    Returns
    -------
    ContactGeometry

    Raises
    ------
    RailsimInputError
        Bad profiles or values.
    NumericalError
        If the wheel cannot be placed on the rail at some y (it leaves the rail head).
    """
    if not isinstance(rail_mirror, (bool, np.bool_)):
        raise RailsimInputError(f"rail_mirror {rail_mirror!r}: expected True or False", "rail_mirror")
    gauge, flange_back, radius = _pair_lengths(gauge, flange_back, radius)
    y_max = in_range(number(y_max, "y_max", "m"), "y_max", 1e-4, 0.04, "m")
    step = in_range(number(step, "step", "m"), "step", 1e-6, y_max, "m")
    two_point_tolerance = in_range(number(two_point_tolerance, "two_point_tolerance", "m"), "two_point_tolerance",
                                   0.0, 0.005, "m")
    jump_threshold = in_range(number(jump_threshold, "jump_threshold", "m"), "jump_threshold", 1e-5, 0.05, "m")
    sample_step = in_range(positive(sample_step, "sample_step", "m", kind="a spacing"), "sample_step", 0.0, 5e-4,
                           "m (2e-5 by default)")
    n_half = round(y_max / step)
    if abs(n_half * step - y_max) > 1e-9 * y_max:
        raise RailsimInputError(f"y_max {y_max:g} m is not a multiple of step {step:g} m; "
                                "choose a step that divides it", "step")
    wheel, rail = prepare_profiles(wheel, rail, rail_inclination, units, rail_mirror)
    _check_size(wheel, 2 * n_half + 1, sample_step)
    _check_clearance(wheel, gauge, flange_back)
    y = np.round(step * np.arange(-n_half, n_half + 1), 12)  # no float noise in the grid's values

    side = _Side(wheel, rail, gauge, flange_back, radius, sample_step, y_max)
    centre = _centred_contact(side, gauge, flange_back)
    roll = _solve_roll(side, y)
    left, right = side.contact(y, roll), side.contact(-y, -roll)
    # The global check of the windowed solution: a minimum outside a window penetrates there.
    wrong = np.nonzero(np.abs(left["gap"] - right["gap"]) > 1e-11)[0]
    if wrong.size:
        roll[wrong] = _solve_roll(side, y, wrong)
        fixed_left, fixed_right = side.contact(y[wrong], roll[wrong]), side.contact(-y[wrong], -roll[wrong])
        for part, fixed in ((left, fixed_left), (right, fixed_right)):
            for key in part:
                part[key][wrong] = fixed[key]
        mismatch = np.abs(left["gap"] - right["gap"])
        if np.any(mismatch > 1e-9):
            k = int(np.argmax(mismatch))
            raise NumericalError(f"no rigid contact on both wheels found at y = {y[k] * 1e3:.4g} mm (gaps differ by "
                                 f"{mismatch[k]:.3g} m); try another step or check the profiles")
    if not (np.all(left["inside"]) and np.all(right["inside"])):
        bad = y[~(left["inside"] & right["inside"])]
        raise NumericalError(f"the wheel runs off its profile's or the rail's end at y = {bad[0] * 1e3:.3g} mm; "
                             "give longer profiles or a smaller y range")
    z = centre["gap"][0] - left["gap"]  # the wheelset rises (from the centred position) until the gap closes
    e0 = float(centre["y_track"][0])

    def jumps(s):
        out = np.zeros(s.size, dtype=bool)
        out[1:] = np.abs(np.diff(s)) > jump_threshold
        return out

    def second(part):
        return (part["second_gap"] - part["gap"]) < two_point_tolerance

    # Convex toward the other body positive: the samples' signed curvature is d2v/ds2-like, and a
    # convex wheel has a radius maximum (dr'' < 0), a convex rail a height maximum (h'' < 0).
    kwl, krl = -left["curvature_wheel"], -left["curvature_rail"]
    kwr, krr = -right["curvature_wheel"], -right["curvature_rail"]
    return ContactGeometry(
        y=y, z=z, roll=roll, r_left=radius + left["dr"], r_right=radius + right["dr"],
        delta_r=left["dr"] - right["dr"], angle_left=left["angle"], angle_right=right["angle"],
        wheel_left=left["s_wheel"], wheel_right=right["s_wheel"], rail_left=left["s_rail"],
        rail_right=right["s_rail"], y_contact_left=left["y_track"], y_contact_right=-right["y_track"],
        curvature_wheel_left=kwl, curvature_wheel_right=kwr, curvature_rail_left=krl, curvature_rail_right=krr,
        a_left=np.cos(left["wheel_slope_angle"]) / (2 * (radius + left["dr"])),
        a_right=np.cos(right["wheel_slope_angle"]) / (2 * (radius + right["dr"])),
        b_left=0.5 * (kwl + krl), b_right=0.5 * (kwr + krr),
        two_point_left=second(left), two_point_right=second(right),
        second_gap_left=left["second_gap"] - left["gap"], second_gap_right=right["second_gap"] - right["gap"],
        jump_left=jumps(left["s_wheel"]), jump_right=jumps(right["s_wheel"]),
        radius=radius, gauge=gauge, flange_back=flange_back, e0=e0, wheel=wheel, rail=rail)


def check_fit(wheel="S1002", rail="UIC60-1:40", gauge=DEFAULT_GAUGE, flange_back=DEFAULT_FLANGE_BACK,
              radius=DEFAULT_RADIUS):
    """Refuse a wheelset that does not fit the track, as `contact_geometry` does before its work.

    The wheelset's width across its flanges (the flange-back spacing and twice the wheel's
    flange thickness, `flange_thickness`) must be less than the gauge, and the centred wheelset
    must touch its rails on the treads.

    Parameters
    ----------
    wheel, rail : Profile
        As `prepare_profiles` gives them.
    gauge, flange_back, radius : float
        [m], as for `contact_geometry`.

    Raises
    ------
    RailsimInputError
        Naming the gauge, the flange-back spacing and the flange clearance.
    """
    gauge, flange_back, radius = _pair_lengths(gauge, flange_back, radius)
    _check_clearance(wheel, gauge, flange_back)
    _centred_contact(_Side(wheel, rail, gauge, flange_back, radius, 2e-5, 0.0), gauge, flange_back)


def flange_thickness(wheel, height=FLANGE_HEIGHT):
    """The wheel's flange thickness [m]: from the flange back (70 mm inboard of the measuring circle)
    to the flange face ``height`` above the measuring circle; None for a wheel without such a flange."""
    s, dr = wheel.lateral, wheel.vertical
    tip = int(np.argmax(dr))
    below = np.nonzero(dr[tip:] < height)[0]  # from the flange tip toward the tread
    if dr[tip] < height or below.size == 0:
        return None
    k = tip + below[0]
    s_face = s[k - 1] + (s[k] - s[k - 1]) * (dr[k - 1] - height) / (dr[k - 1] - dr[k])
    return MEASURING_CIRCLE_TO_FLANGE_BACK + float(s_face)


def _pair_lengths(gauge, flange_back, radius):
    """Gauge, flange-back spacing and rolling radius [m], checked."""
    return (in_range(number(gauge, "gauge", "m"), "gauge", 1.0, 2.0, "m (1.435 for standard gauge)"),
            in_range(number(flange_back, "flange_back", "m"), "flange_back", 0.9, 1.9,
                     "m (1.360 for standard gauge)"),
            in_range(number(radius, "radius", "m"), "radius", 0.2, 0.8, "m (0.46 for a 920 mm wheel)"))


def _fit_terms(gauge, flange_back):
    return f"gauge {gauge * 1e3:g} mm, flange back {flange_back * 1e3:g} mm"


def _check_clearance(wheel, gauge, flange_back):
    """Refuse a wheelset wider across its flanges than the gauge."""
    thickness = flange_thickness(wheel)
    if thickness is None:  # a wheel without a flange: nothing to clear
        return
    across = flange_back + 2 * thickness
    clearance = gauge - across
    if clearance > 0:
        return
    tip = flange_back / 2 + MEASURING_CIRCLE_TO_FLANGE_BACK + float(wheel.lateral[np.argmax(wheel.vertical)])
    where = ("its flange tips would stand on the rail heads" if tip > gauge / 2 else
             "its flanges would cut into the rails' gauge faces")
    raise RailsimInputError(
        f"{_fit_terms(gauge, flange_back)}: flange clearance {clearance * 1e3:.1f} mm; the wheelset is "
        f"{across * 1e3:.1f} mm across its flanges ({wheel.name}: {thickness * 1e3:.1f} mm thick, "
        f"{FLANGE_HEIGHT * 1e3:g} mm above the measuring circle), {-clearance * 1e3:.1f} mm more than the gauge, so "
        f"{where}; give a gauge above {across * 1e3:.1f} mm or a flange-back spacing below "
        f"{(gauge - 2 * thickness) * 1e3:.1f} mm (1435 and 1360 for standard gauge)", "gauge")


def _centred_contact(side, gauge, flange_back):
    """The contact of the centred wheelset (a dict of `_Side.contact`); refused off the treads."""
    centre = side.contact(np.zeros(1), np.zeros(1))
    angle, s_wheel = float(centre["angle"][0]), float(centre["s_wheel"][0])
    if not centre["inside"][0] or angle > FLANGE_ANGLE:
        place = (f"on the flanges (contact angle {angle:.2f} rad)" if angle > FLANGE_ANGLE else
                 "at the ends of the profiles")
        raise RailsimInputError(f"{_fit_terms(gauge, flange_back)}: the centred wheelset touches its rails {place}, "
                                f"{s_wheel * 1e3:.1f} mm from the measuring circle, not on the treads; give a "
                                "wider gauge or a smaller flange-back spacing (1435 and 1360 for standard gauge)",
                                "gauge")
    return centre


def _check_size(wheel, positions, sample_step):
    """Refuse a search whose arrays would not fit in memory, naming their size."""
    samples = float(np.hypot(np.diff(wheel.lateral), np.diff(wheel.vertical)).sum()) / sample_step
    need = SEARCH_BYTES * samples * max(2 * positions / 5, 128)
    if need > MEMORY_LIMIT:
        raise RailsimInputError(f"contact geometry of {positions} positions on {samples:.3g} wheel samples "
                                f"(sample_step {sample_step:g} m) needs about {need / 1e9:.3g} GB of memory, more than "
                                f"the limit of {MEMORY_LIMIT / 1e9:g} GB; give a larger sample_step, step or a "
                                "smaller y_max", "sample_step")


class _Side:
    """The left wheel and rail; the right side is the left one at (-y, -phi)."""

    def __init__(self, wheel, rail, gauge, flange_back, radius, sample_step, y_max):
        w, r = wheel.sample(sample_step), rail.sample(sample_step / 2, uniform_lateral=True)
        self.s_gauge = gauge_point(rail, GAUGE_DEPTH)
        self.s_top = float(r.lateral[np.argmax(r.vertical)])
        offset_rail = gauge / 2 - self.s_gauge           # track y of rail s = 0
        offset_wheel = flange_back / 2 + 0.070           # body Y of the measuring circle
        # Wheel samples that can lie over the rail head for some |y| <= y_max (roll moves them ~ r phi).
        margin = y_max + 0.5 * radius + 0.002  # roll up to 1 rad would move a sample by r phi
        lo, hi = r.lateral[0] + offset_rail - offset_wheel - margin, r.lateral[-1] + offset_rail - offset_wheel + margin
        keep = (w.lateral >= lo) & (w.lateral <= hi)
        if keep.sum() < 10:
            raise RailsimInputError("the wheel does not lie over the rail: check the gauge and flange-back spacing")
        self.w = {k: getattr(w, k)[keep] for k in ("lateral", "vertical", "slope", "curvature")}
        self.Y = offset_wheel + self.w["lateral"]
        self.Z = -(radius + self.w["vertical"])
        self.rail_y = offset_rail + r.lateral
        self.rail = r
        self.rail_y0, self.rail_dy = self.rail_y[0], r.lateral[1] - r.lateral[0]
        # Slopes for the Hermite interpolation, bounded where the rail is near vertical (no contact there).
        self.rail_slope = np.clip(np.nan_to_num(r.slope, nan=0.0, posinf=MAX_SLOPE, neginf=-MAX_SLOPE),
                                  -MAX_SLOPE, MAX_SLOPE)
        # Cubic Hermite polynomials of each sample interval in t in [0, 1), padded by a constant -1 m
        # (off the rail) before the first and after the last.
        h0, h1 = r.vertical[:-1], r.vertical[1:]
        m0, m1 = self.rail_slope[:-1] * self.rail_dy, self.rail_slope[1:] * self.rail_dy
        def pad(c, value):
            return np.concatenate(([value], c, [value, value]))

        self.hermite = (pad(h0, -1.0), pad(m0, 0.0), pad(3 * (h1 - h0) - 2 * m0 - m1, 0.0),
                        pad(2 * (h0 - h1) + m0 + m1, 0.0))
        self.offset_rail = offset_rail
        self.span = (self.rail_y[0], self.rail_y[-1])
        self.index_gap = max(round(SECOND_CONTACT_SEPARATION / sample_step), 2)
        self.sample_step = sample_step

    def gaps(self, y, phi, window=None, coarse=1):
        """Vertical gap between the wheel samples and the rail, shape (len(y), m), and their track y.

        ``window``: (first, width) -- only samples first[i] ... first[i] + width - 1 for row i;
        ``coarse``: only every so many samples.
        """
        if window is None:
            Y, Z = self.Y[None, ::coarse], self.Z[None, ::coarse]
        else:
            cols = window[0][:, None] + np.arange(window[1])[None, :]
            Y, Z = self.Y[cols], self.Z[cols]
        c, s = np.cos(phi)[:, None], np.sin(phi)[:, None]
        yt = y[:, None] + Y * c - Z * s
        zt = Y * s + Z * c
        return zt - self.rail_height(yt), yt

    def rail_height(self, yt):
        """Rail height at track y: the cubic Hermite interpolant of the uniform samples; -1 m off the rail."""
        u = (yt - self.rail_y0) * (1.0 / self.rail_dy) + 1.0  # interval j - 1 of the samples for u in [j, j + 1)
        j = np.clip(u.astype(np.intp), 0, self.hermite[0].size - 1)  # 0 and the last ones: off the rail
        t = u - j
        c0, c1, c2, c3 = (np.take(c, j) for c in self.hermite)
        return c0 + t * (c1 + t * (c2 + t * c3))

    def minimum(self, y, phi, window=None, full=False):
        """The refined minimum gap over the wheel samples at each (y, phi).

        Returns
        -------
        gap, k, t, dgap_dphi : ndarray, shape (len(y),)
            The gap [m], the minimising sample k with its fractional offset t in [-0.5, 0.5], and
            the derivative of the gap with respect to the roll angle.
        d : ndarray, shape (len(y), m), only with ``full``
            All the gaps.
        """
        d, yt = self.gaps(y, phi, window)
        first = 0 if window is None else window[0]
        rows = np.arange(y.size)
        j = np.clip(np.argmin(d, axis=1), 1, d.shape[1] - 2)
        dm, d0, dp = d[rows, j - 1], d[rows, j], d[rows, j + 1]
        curv = dm - 2 * d0 + dp
        t = np.where(curv > 0, 0.5 * (dm - dp) / np.where(curv > 0, curv, 1.0), 0.0)
        t = np.clip(t, -0.5, 0.5)
        gap = d0 - 0.25 * (dm - dp) * t
        k = j + first
        # Danskin: the derivative of a minimum is that of the minimising sample's gap.
        Y, Z = self.Y[k], self.Z[k]
        c, s = np.cos(phi), np.sin(phi)
        slope = np.interp(yt[rows, j], self.rail_y, self.rail_slope, left=0.0, right=0.0)
        dgap = (Y * c - Z * s) - slope * (-Y * s - Z * c)
        if full:
            return gap, k, t, dgap, d
        return gap, k, t, dgap

    def contact(self, y, phi):
        """Everything about the contact at (y, phi), in left-side coordinates; dict of arrays."""
        n = y.size
        gap, t, second = np.empty((3, n))
        k = np.empty(n, dtype=np.int64)
        idx = np.arange(self.Y.size)
        for start in range(0, n, 128):
            part = slice(start, start + 128)
            gap[part], k[part], t[part], _, d = self.minimum(y[part], phi[part], full=True)
            # A second contact: the lowest local minimum of the gap at least 2 mm along the wheel
            # from the first, with a hump between them (not a flat stretch of a conformal contact).
            far = np.abs(idx[None, :] - k[part, None]) >= self.index_gap
            local = np.zeros_like(d, dtype=bool)
            local[:, 1:-1] = (d[:, 1:-1] <= d[:, :-2]) & (d[:, 1:-1] < d[:, 2:])
            candidates = np.where(far & local, d, np.inf)
            best = np.argmin(candidates, axis=1)
            value = candidates[np.arange(d.shape[0]), best]
            lo, hi = np.minimum(best, k[part]), np.maximum(best, k[part])
            between = np.where((idx[None, :] >= lo[:, None]) & (idx[None, :] <= hi[:, None]), d, -np.inf)
            hump = between.max(axis=1) - value
            second[part] = np.where(np.isfinite(value) & (value < 0.5) & (hump > 1e-6), value, np.nan)

        def at(values):
            return np.interp(k + t, idx, values)

        Y, Z = at(self.Y), at(self.Z)
        c, s = np.cos(phi), np.sin(phi)
        y_track = y + Y * c - Z * s
        s_rail = y_track - self.offset_rail
        wheel_slope_angle = np.arctan(-at(self.w["slope"]))  # the wheel surface's slope in the axle frame
        inside = (k > 1) & (k < self.Y.size - 2) & (y_track > self.span[0]) & (y_track < self.span[1])
        return {"gap": gap, "dr": at(self.w["vertical"]), "s_wheel": at(self.w["lateral"]), "y_track": y_track,
                "s_rail": s_rail - self.s_top, "angle": wheel_slope_angle + phi,
                "wheel_slope_angle": wheel_slope_angle, "curvature_wheel": at(self.w["curvature"]),
                "curvature_rail": np.interp(s_rail, self.rail.lateral, self.rail.curvature),
                "second_gap": second, "inside": inside}


def _solve_roll(side, y, rows=None, tol=1e-13, max_iter=60, half_window=0.005):
    """Roll angle at which both wheels touch: F(phi) = g(y, phi) - g(-y, -phi) = 0 for all y at once.

    A safeguarded Newton iteration. By default, after a first global search on every fifth
    sample, each row searches a window of +-``half_window`` along the wheel around its last
    minimiser (the caller checks the result globally); with ``rows`` (indices into ``y``) those
    rows are solved with global searches throughout.
    """
    n = y.size
    yy = np.concatenate((y, -y))
    width = 2 * round(half_window / side.sample_step) + 1
    width = min(width, side.Y.size)

    def solve(rows, windowed):
        m = rows.size
        lo, hi = np.full(m, -0.2), np.full(m, 0.2)
        phi = np.zeros(m)
        both = np.concatenate((rows, rows + n))
        k = None
        if windowed:  # where to look first: a global search on every fifth sample at phi = 0
            k = 5 * np.argmin(side.gaps(yy[both], np.zeros(2 * m), coarse=5)[0], axis=1)
        for _ in range(max_iter):
            window = None
            if windowed:
                window = (np.clip(k - width // 2, 0, side.Y.size - width), width)
            gap, k, _, d = side.minimum(yy[both], np.concatenate((phi, -phi)), window)
            f = gap[:m] - gap[m:]
            df = d[:m] + d[m:]
            lo = np.where(f < 0, phi, lo)
            hi = np.where(f > 0, phi, hi)
            newton = phi - f / np.where(df > 0, df, 1.0)
            bad = ~((newton > lo) & (newton < hi)) | ~(df > 0)
            new = np.where(bad, 0.5 * (lo + hi), newton)
            done = np.abs(f) < tol
            if np.all(done | (np.abs(new - phi) < 1e-15)):
                return phi
            phi = np.where(done, phi, new)
        raise NumericalError(f"wheelset roll not converged at {np.sum(~done)} of {m} lateral displacements "
                             f"(worst gap difference {np.max(np.abs(f)):.3g} m)")

    if rows is None:
        return solve(np.arange(n), windowed=True)
    return solve(rows, windowed=False)
