"""Wheel and rail profiles: reading (SIMPACK .prw/.prr, CSV), checking, orienting, inclining, sampling.

Conventions (one side of the track; the other side is the mirror image)
-----------------------------------------------------------------------
A `Profile` holds one wheel or one rail in *side coordinates*, in metres:

- ``lateral`` s: positive toward the field side (away from the track
  centre), so the wheel's flange and the rail's gauge face lie at negative s.
- wheel ``vertical``: the radius increase dr(s) over the nominal rolling
  radius, positive toward the flange tip. The lateral origin is the
  measuring circle (tread datum) where dr = 0, 70 mm outboard of the back of
  the flange (the EN 13715 convention the S1002 files follow).
- rail ``vertical``: the height h(s) of the rail surface, z up, with the top
  of the rail head at h = 0.

Reading takes the file's own conventions into account: SIMPACK files carry
their unit factor and mirror flags (their vertical axis points down);
CSV files give lateral and vertical columns in the unit the caller states,
and the vertical direction (up or down) and, for wheels, the side of the
flange are recognised from the shape.

Rail inclination. A profile records the inclination already in its points
(`Profile.inclination`, as a tangent: 1/40 for 1:40). Files are taken as
given upright unless the caller says otherwise; the built-in ``UIC60-1:40``
(the Manchester benchmark rail) and a file identical to it are known to be
inclined 1:40. `Profile.inclined(target)` turns the profile to the target
inclination from the one it has, so asking for 1:40 of the inclined UIC60
changes nothing and it is never inclined twice.
"""

import hashlib
import math
import os
import re
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from railsim.errors import RailsimInputError

PROFILE_FOLDER = Path(__file__).resolve().parent / "profiles"

#: Built-in profiles: name -> (file, kind, inclination already in the points).
BUILTIN_PROFILES = {
    "S1002": ("MBench_S1002_v3.prw", "wheel", 0.0),
    "UIC60-1:40": ("MBench_UIC60_v3.prr", "rail", 1 / 40),
}

#: Rail inclinations by name, as tangents.
INCLINATIONS = {"none": 0.0, "1:20": 1 / 20, "1:40": 1 / 40}

MEASURING_CIRCLE_TO_FLANGE_BACK = 0.070  # m, EN 13715 / S1002
MIN_POINTS = 10
# Plausible lateral extents of a profile, in metres: a rail head is some 60-80 mm wide, a wheel
# profile 120-150 mm; far outside this band the unit stated for the file is wrong.
EXTENT_RANGE = (0.02, 0.40)
MIN_HEAD_SIDE = 0.010  # m: a rail head falls on both sides of its top; this much profile at least each side
TOP_OFFSET = 0.002     # m: a top this far off the head's middle tells its field side (inclined rails)


@dataclass(frozen=True)
class ProfileSamples:
    """A profile resampled densely along its arc length, on its part visible to the other body.

    Attributes
    ----------
    lateral, vertical : ndarray, shape (m,)
        [m], ``lateral`` strictly increasing (side coordinates of `Profile`).
    slope : ndarray, shape (m,)
        d vertical / d lateral.
    curvature : ndarray, shape (m,)
        Signed curvature of the curve (lateral, vertical) [1/m]: d2v/ds2 / (1 + v'^2)^(3/2).
    """

    lateral: np.ndarray
    vertical: np.ndarray
    slope: np.ndarray
    curvature: np.ndarray


@dataclass(frozen=True)
class Profile:
    """One wheel or rail profile in side coordinates (see the module docstring).

    Attributes
    ----------
    kind : {"wheel", "rail"}
    lateral : ndarray, shape (n,)
        s [m], ascending, positive toward the field side.
    vertical : ndarray, shape (n,)
        Wheel: radius increase dr [m], 0 at the measuring circle; rail: height h [m], 0 at the top.
    name, source : str
    inclination : float
        Rails: tangent of the inclination toward the track centre already in the points.
    notes : tuple of str
        What reading did to the data (mirrored, sign of the vertical axis, ...).
    """

    kind: str
    lateral: np.ndarray
    vertical: np.ndarray
    name: str = ""
    source: str = ""
    inclination: float = 0.0
    notes: tuple = field(default=())

    def inclined(self, target):
        """The rail turned from its own inclination to ``target`` (a tangent, or "none", "1:20", "1:40").

        The head tilts toward the track centre (toward negative s); the result's top is at h = 0.
        """
        if self.kind != "rail":
            raise RailsimInputError(f"profile {self.name}: only a rail is inclined, this is a {self.kind}")
        target = parse_inclination(target)
        angle = math.atan(target) - math.atan(self.inclination)
        if angle == 0.0:
            return self
        c, s = math.cos(angle), math.sin(angle)
        # Counter-clockwise in the (s, h) plane: the top moves toward negative s, the track centre.
        lateral = c * self.lateral - s * self.vertical
        vertical = s * self.lateral + c * self.vertical
        note = f"inclined from {format_inclination(self.inclination)} to {format_inclination(target)}"
        return _checked_rail(replace(self, lateral=lateral, vertical=vertical, inclination=target,
                                     notes=self.notes + (note,)))

    def mirrored(self):
        """The profile with its lateral axis reversed (a profile drawn for the other side)."""
        return replace(self, lateral=-self.lateral[::-1], vertical=self.vertical[::-1],
                       notes=self.notes + ("mirrored",))

    def sample(self, step=2e-5, uniform_lateral=False):
        """Dense samples of an interpolating cubic spline through the points (parameter: chord length).

        Only the part of the profile the other body can touch is kept: the longest stretch,
        around the tread (wheel) or the top (rail), along which the lateral coordinate increases.

        Parameters
        ----------
        step : float
            Spacing [m]: along the arc length, or along the lateral coordinate with
            ``uniform_lateral`` (for interpolation at arbitrary lateral positions).

        Returns
        -------
        ProfileSamples
        """
        from scipy.interpolate import CubicSpline

        chord = np.hypot(np.diff(self.lateral), np.diff(self.vertical))
        t = np.concatenate(([0.0], np.cumsum(chord)))
        ys, zs = CubicSpline(t, self.lateral), CubicSpline(t, self.vertical)
        fine = step / 4 if uniform_lateral else step
        tt = np.linspace(0.0, t[-1], max(int(np.ceil(t[-1] / fine)) + 1, 3))
        y = ys(tt)
        centre = int(np.argmin(np.abs(y))) if self.kind == "wheel" else int(np.argmax(zs(tt)))
        keep = _increasing_run(y, centre)
        tt, y = tt[keep], y[keep]
        if uniform_lateral:  # the spline parameter at each grid point: interpolated, then Newton
            grid = y[0] + step * np.arange(int(np.floor((y[-1] - y[0]) / step)) + 1)
            t_lo, t_hi = tt[0], tt[-1]
            tt = np.interp(grid, y, tt)
            for _ in range(3):
                tt = np.clip(tt + (grid - ys(tt)) / ys(tt, 1), t_lo, t_hi)
        y, z = ys(tt), zs(tt)
        y1, z1, y2, z2 = ys(tt, 1), zs(tt, 1), ys(tt, 2), zs(tt, 2)
        speed2 = y1 ** 2 + z1 ** 2
        curvature = (y1 * z2 - z1 * y2) / speed2 ** 1.5
        with np.errstate(divide="ignore"):
            slope = np.where(y1 > 0, z1 / np.where(y1 > 0, y1, 1.0), np.inf)
        return ProfileSamples(y, z, slope, curvature)

    def summary(self):
        """A dict of the profile's main figures, lengths in mm."""
        s, v = self.lateral * 1e3, self.vertical * 1e3
        info = {"name": self.name, "kind": self.kind, "source": self.source, "points": int(s.size),
                "lateral_range_mm": [float(s.min()), float(s.max())], "notes": list(self.notes)}
        if self.kind == "wheel":
            info["flange_height_mm"] = float(v.max())
            info["flange_tip_lateral_mm"] = float(s[np.argmax(v)])
        else:
            info["inclination"] = format_inclination(self.inclination)
            info["gauge_point_lateral_mm"] = 1e3 * gauge_point(self)
            info["top_lateral_mm"] = float(s[np.argmax(v)])
        return info


def parse_inclination(value, name="inclination"):
    """An inclination as a tangent, from a number or "none", "1:20", "1:40", "1:N" (``name``: the
    argument, for the message)."""
    if value is None:
        return 0.0
    if isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool):
        if not (math.isfinite(value) and 0 <= value <= 0.2):
            raise RailsimInputError(f"{name} {float(value):g}: expected a tangent from 0 to 0.2 "
                                    "(1:40 is 0.025)", name)
        return float(value)
    if not isinstance(value, str):
        raise RailsimInputError(f"{name} {value!r}: expected none, 1:20, 1:40 or a tangent", name)
    text = value.strip().lower()
    if text in INCLINATIONS:
        return INCLINATIONS[text]
    match = re.fullmatch(r"1:(\d+(?:\.\d*)?)", text)
    if match and float(match.group(1)) >= 5:
        return 1 / float(match.group(1))
    raise RailsimInputError(f"{name} '{value}': expected none, 1:20 or 1:40", name)


def format_inclination(tangent):
    """"none" or "1:N" for a tangent."""
    return "none" if tangent == 0 else f"1:{1 / tangent:g}"


def builtin_profiles():
    """The names of the built-in profiles and their kinds."""
    return {name: kind for name, (_, kind, _) in BUILTIN_PROFILES.items()}


def read_profile(source, kind=None, units=None, inclination=None, mirror=False):
    """Read a wheel or rail profile: a built-in name, a SIMPACK .prw/.prr file, or a CSV file.

    Parameters
    ----------
    source : str or Path
        A built-in name (``"S1002"``, ``"UIC60-1:40"``) or a file.
    kind : {"wheel", "rail"}, optional
        What the caller expects; a SIMPACK file of the other kind is refused. Required for CSV
        files unless guessed from the suffix (.prw wheel, .prr rail).
    units : {"mm", "m"}, optional
        Units of a CSV file's columns (default mm); SIMPACK files state their own.
    inclination : str or float, optional
        Rails: the inclination already in the file's points (default: none, i.e. upright, except
        for the shipped inclined UIC60, recognised by its content).
    mirror : bool
        Reverse the file's lateral axis (a rail drawn with its gauge face at positive lateral
        coordinates). Wheels are oriented by their flange and need no flag; an inclined rail head
        by its shape (its top lies toward its field side), and a flag contradicting it is refused.

    Returns
    -------
    Profile

    Raises
    ------
    RailsimInputError
        A missing or malformed file: too few points, NaN, a lateral coordinate that turns back,
        magnitudes that suggest the wrong unit, a wheel without a flange.
    """
    if not isinstance(source, (str, os.PathLike)):
        raise RailsimInputError(f"profile source {source!r}: expected a built-in name "
                                f"({', '.join(BUILTIN_PROFILES)}) or a file path", "source")
    if kind not in (None, "wheel", "rail"):
        raise RailsimInputError(f"profile kind {kind!r}: expected 'wheel' or 'rail'", "kind")
    if units not in (None, "mm", "m"):
        raise RailsimInputError(f"profile units {units!r}: expected mm or m", "units")
    if not isinstance(mirror, (bool, np.bool_)):
        raise RailsimInputError(f"mirror {mirror!r}: expected True or False", "mirror")
    name = os.fspath(source)
    if name in BUILTIN_PROFILES:
        file, builtin_kind, own = BUILTIN_PROFILES[name]
        if kind is not None and kind != builtin_kind:
            raise RailsimInputError(f"profile '{name}' is a built-in {builtin_kind} profile, given as the {kind}")
        profile = read_profile(PROFILE_FOLDER / file, builtin_kind, inclination=own)
        return replace(profile, name=name)
    path = Path(source)
    if not path.is_file():
        known = ", ".join(BUILTIN_PROFILES)
        raise RailsimInputError(f"profile '{source}': no such file and no built-in profile of that name "
                                f"(built-in: {known})", "source")
    suffix = path.suffix.lower()
    try:
        text = path.read_text(errors="replace")
    except OSError as exc:
        raise RailsimInputError(f"profile '{path}': cannot read it ({exc.strerror})") from None
    if suffix in (".prw", ".prr"):
        file_kind, lateral, vertical, notes, unit = _parse_simpack(text, path)
        if kind is not None and kind != file_kind:
            raise RailsimInputError(f"profile '{path}': a SIMPACK {file_kind} profile (its header's type), given "
                                    f"as the {kind}; swap the wheel and rail profiles")
        kind = file_kind
        if units is not None:
            notes.append(f"units {units} ignored: the SIMPACK header states its own")
    else:
        if kind is None:
            raise RailsimInputError(f"profile '{path}': say whether it is a wheel or a rail profile")
        lateral, vertical = _parse_csv(text, path)
        unit = (units or "mm", {"mm": 1e-3, "m": 1.0}[units or "mm"])
        lateral, vertical = lateral * unit[1], vertical * unit[1]
        notes = [f"CSV in {units or 'mm'}"]
        # The vertical axis: a rail's ends lie below its top, a wheel's flange tip beyond its tread.
        if _points_up(kind, vertical):
            vertical = -vertical
            notes.append("vertical axis read as pointing up")
    lateral, vertical = _checked_points(lateral, vertical, path, units, unit)
    if kind == "wheel":
        profile = _oriented_wheel(lateral, vertical, path, notes, unit)
    else:
        own = _known_inclination(text) if inclination is None else parse_inclination(inclination)
        profile = Profile("rail", lateral, -vertical, path.name, str(path), own, tuple(notes))
        profile = _checked_rail(_oriented_rail(_head_checked(profile, unit), mirror))
    return profile


def gauge_point(rail, depth=0.014):
    """Lateral position [m] of the rail's gauge face ``depth`` below its top (side coordinates).

    Found on the profile's cubic spline (`Profile.sample`), the top being its highest point.

    Raises
    ------
    RailsimInputError
        If the profile does not reach that depth on its gauge side.
    """
    samples = rail.sample(2e-6)
    s, h = samples.lateral, samples.vertical
    top = int(np.argmax(h))
    below = np.nonzero(h[: top + 1] <= h[top] - depth)[0]
    if below.size == 0:
        raise RailsimInputError(f"rail profile {rail.name}: its gauge side does not reach {depth * 1e3:g} mm below "
                                "the top, where the gauge is measured; give the profile down the gauge face")
    k = below[-1]  # the crossing nearest the top
    h0, h1 = h[k] - (h[top] - depth), h[k + 1] - (h[top] - depth)
    return float(s[k] + (s[k + 1] - s[k]) * h0 / (h0 - h1))


# --- reading -----------------------------------------------------------------------------------

def _parse_simpack(text, path):
    """(kind, lateral [m], vertical-down [m], notes) of a SIMPACK .prw/.prr file."""
    header, points, inside = {}, [], False
    for number, raw in enumerate(text.splitlines(), 1):
        line = raw.split("!", 1)[0].strip()
        if not line:
            continue
        low = line.lower()
        if low == "point.begin":
            inside = True
            continue
        if low == "point.end":
            inside = False
            continue
        if inside:
            fields = line.replace(",", " ").split()
            try:
                points.append([float(f) for f in fields[:2]])
            except ValueError:
                raise RailsimInputError(f"profile '{path}', line {number}: '{raw.strip()}' is not a pair of numbers "
                                        "(y z) inside point.begin/point.end") from None
            if len(fields) < 2:
                raise RailsimInputError(f"profile '{path}', line {number}: expected two numbers (y z), "
                                        f"got '{raw.strip()}'")
        elif "=" in line:
            key, value = (part.strip() for part in line.split("=", 1))
            header.setdefault(key.lower(), value.strip("'\" "))  # the first: header.begin's type
    if not points:
        raise RailsimInputError(f"profile '{path}': no points between point.begin and point.end; "
                                "is it a SIMPACK .prw/.prr file?")
    kind = {"0": "rail", "1": "wheel"}.get(header.get("type", "").split()[0] if header.get("type") else "")
    if kind is None:
        kind = "wheel" if path.suffix.lower() == ".prw" else "rail"
    try:
        factor = float(header.get("units.len.f", "1"))
        shift_y, shift_z = float(header.get("shift.y", "0")), float(header.get("shift.z", "0"))
        rotate = float(header.get("rotate", "0"))
    except ValueError:
        raise RailsimInputError(f"profile '{path}': units.len.f, shift.y, shift.z and rotate must be numbers") from None
    if not factor > 0:
        raise RailsimInputError(f"profile '{path}': units.len.f = {factor:g}; expected the length factor "
                                "(1000 for mm)")
    if rotate != 0:
        raise RailsimInputError(f"profile '{path}': rotate = {rotate:g} is not supported; give the points "
                                "unrotated")
    data = np.array(points, dtype=float)
    y, z = data[:, 0] + shift_y, data[:, 1] + shift_z
    notes = [f"SIMPACK {path.suffix.lower()[1:]}, length factor {factor:g}"]
    if header.get("mirror.y", "0").startswith("1"):
        y = -y
        notes.append("mirror.y applied")
    if header.get("mirror.z", "0").startswith("1"):
        z = -z
        notes.append("mirror.z applied")
    unit = {1000.0: "mm", 1.0: "m"}.get(factor, f"file units (1/{factor:g} m)")
    return kind, y / factor, z / factor, notes, (unit, 1 / factor)


def _parse_csv(text, path):
    """Lateral and vertical columns of a CSV/whitespace table; '#' comments and a header line skipped."""
    rows = []
    for number, raw in enumerate(text.splitlines(), 1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        fields = [f for f in re.split(r"[,;\s]+", line) if f]
        try:
            values = [float(f) for f in fields[:2]]
        except ValueError:
            if not rows:
                continue  # a header line
            raise RailsimInputError(f"profile '{path}', line {number}: '{raw.strip()}' is not two numbers "
                                    "(lateral, vertical)") from None
        if len(values) < 2:
            raise RailsimInputError(f"profile '{path}', line {number}: expected two columns (lateral, vertical), "
                                    f"got '{raw.strip()}'")
        rows.append(values)
    if not rows:
        raise RailsimInputError(f"profile '{path}': no numeric rows; expected two columns lateral, vertical")
    data = np.array(rows)
    return data[:, 0], data[:, 1]


def _points_up(kind, vertical):
    """Whether a CSV profile's vertical axis points up (the SIMPACK axis, and ours on reading, points down)."""
    finite = vertical[np.isfinite(vertical)]
    if finite.size < 3:
        return False
    middle = np.median(finite)
    if kind == "wheel":  # the flange tip is the extreme farthest from the tread, beyond it (down)
        return middle - finite.min() > finite.max() - middle
    ends = np.array([vertical[0], vertical[-1]])  # a rail's ends lie below its top: larger when down
    return bool(np.all(ends < finite.max()) and np.all(ends - finite.min() < finite.max() - ends))


def _checked_points(lateral, vertical, path, units, unit):
    """Points in file order, checked; returned with the lateral coordinate ascending.

    ``unit`` is the file's (name, metres per unit): messages show the file's own values and
    number its points as it does.
    """
    name, size = unit

    def shown(value):
        return f"{value / size:.6g} {name}"

    n = lateral.size
    if n < MIN_POINTS:
        raise RailsimInputError(f"profile '{path}': {n} points; at least {MIN_POINTS} are needed to describe a profile")
    bad = np.nonzero(~(np.isfinite(lateral) & np.isfinite(vertical)))[0]
    if bad.size:
        k = bad[0]
        raise RailsimInputError(f"profile '{path}': point {k + 1} is not a finite number "
                                f"({lateral[k] / size:g}, {vertical[k] / size:g}); remove or fix it")
    extent = float(lateral.max() - lateral.min())
    low, high = EXTENT_RANGE
    if not low <= extent <= high:
        if extent < low:
            hint = ("the values look like metres: state --units m" if units in (None, "mm") else
                    "the profile is too narrow to be a wheel or rail profile")
        else:
            hint = ("the values look like millimetres: state --units mm" if units == "m" else
                    "the profile is too wide to be a wheel or rail profile")
        raise RailsimInputError(f"profile '{path}': lateral extent {shown(extent)}; expected "
                                f"{shown(low)} to {shown(high)}; {hint}")
    # The profile's direction is that from its first point to its last; the first point against
    # it is named, as the file numbers it.
    direction = 1.0 if lateral[-1] >= lateral[0] else -1.0
    step = direction * np.diff(lateral)
    back = np.nonzero(step < 0)[0]
    if back.size:
        k = back[0] + 1
        order = "ascending" if direction > 0 else "descending"
        raise RailsimInputError(f"profile '{path}': the lateral coordinate turns back at point {k + 1} "
                                f"({shown(lateral[k])} after {shown(lateral[k - 1])}); it must be "
                                f"monotone ({order} here, from the first point to the last) along the profile")
    same = np.nonzero((step == 0) & (np.diff(vertical) == 0))[0]
    if same.size:
        raise RailsimInputError(f"profile '{path}': points {same[0] + 1} and {same[0] + 2} are the same point; "
                                "remove the duplicate")
    if direction < 0:
        lateral, vertical = lateral[::-1], vertical[::-1]
    return lateral, vertical


def _oriented_wheel(lateral, dr, path, notes, unit):
    """The wheel with its flange at negative s and dr = 0 at the measuring circle (s = 0)."""
    name, size = unit
    tip = int(np.argmax(dr))
    middle = 0.5 * (lateral.min() + lateral.max())
    if lateral[tip] > middle:  # the flange is on the positive side: the profile is drawn for the other side
        lateral, dr = -lateral[::-1], dr[::-1]
        notes = notes + ["mirrored: flange put on the gauge side"]
    inner = float(lateral.min())
    if not -0.080 <= inner <= -0.060 or lateral.max() <= 0:
        raise RailsimInputError(
            f"wheel profile '{path}': its inner end is at {inner / size:.4g} {name} from the lateral origin; the "
            f"origin must be the measuring circle, {MEASURING_CIRCLE_TO_FLANGE_BACK * 1e3:g} mm outboard of the "
            "flange back (shift the lateral coordinates so that the back of the flange is at -70 mm)")
    flange = dr.max() - np.interp(0.0, lateral, dr)
    if not 0.015 <= flange <= 0.045:
        raise RailsimInputError(f"wheel profile '{path}': flange height {flange / size:.3g} {name} above the "
                                "measuring circle; expected 15 to 45 mm (is it a wheel profile, in the stated units?)")
    dr = dr - np.interp(0.0, lateral, dr)
    return Profile("wheel", lateral, dr, path.name, str(path), 0.0, tuple(notes))


def _head_checked(rail, unit):
    """The rail with its top at h = 0, refused unless its surface falls on both sides of the top (a head)."""
    name, size = unit
    rail = replace(rail, vertical=rail.vertical - rail.vertical.max())
    s_top = float(rail.lateral[np.argmax(rail.vertical)])
    sides = (s_top - rail.lateral[0], rail.lateral[-1] - s_top)
    if min(sides) < MIN_HEAD_SIDE:
        end = rail.lateral[0] if sides[0] < sides[1] else rail.lateral[-1]
        raise RailsimInputError(f"rail profile '{rail.source}': its highest point ({s_top / size:.6g} {name}) lies "
                                f"{min(sides) / size:.3g} {name} from its end at {end / size:.6g} {name}; a rail "
                                f"head falls on both sides of its top, over {MIN_HEAD_SIDE * 1e3:g} mm at least "
                                "(is it a rail profile? a wheel given as the rail?)")
    return rail


def _field_side(rail):
    """+1 if the rail's field side is at positive s, -1 if at negative s, 0 where its shape cannot tell.

    An inclined head's top lies off the middle of its head, 14 mm below the top, toward the field
    side (some 7 mm at 1:40); an upright, symmetric head does not tell its sides apart.
    """
    try:
        middle = 0.5 * (gauge_point(rail) - gauge_point(rail.mirrored()))
    except RailsimInputError:  # a side that does not reach the gauge depth
        return 0
    offset = float(rail.lateral[np.argmax(rail.vertical)]) - middle
    return 0 if abs(offset) < TOP_OFFSET else int(np.sign(offset))


def _oriented_rail(rail, mirror):
    """The rail with its gauge face at negative s: by the shape of an inclined head, else by ``mirror``."""
    side = _field_side(rail)
    if side > 0 and mirror:
        raise RailsimInputError(f"rail profile '{rail.source}': its gauge face is already at negative lateral "
                                "coordinates (the top of its inclined head lies toward positive ones, its field "
                                "side); do not mirror it (mirror=False)", "mirror")
    if side < 0:
        return replace(rail.mirrored(), notes=rail.notes + ("mirrored: gauge face put toward the track centre (the "
                                                            "top of an inclined head lies toward its field side)",))
    return rail.mirrored() if mirror else rail


def _checked_rail(rail):
    """The rail with its top at h = 0; refused if the gauge point cannot be found."""
    rail = replace(rail, vertical=rail.vertical - rail.vertical.max())
    gauge_point(rail)
    return rail


def _known_inclination(text):
    """The inclination of a rail file known by its content: the shipped UIC60 is inclined 1:40."""
    digest = hashlib.sha256(text.encode()).hexdigest()
    for file, kind, own in BUILTIN_PROFILES.values():
        if kind == "rail" and own and digest == _digest(file):
            return own
    return 0.0


def _digest(file):
    return hashlib.sha256((PROFILE_FOLDER / file).read_text(errors="replace").encode()).hexdigest()


def _increasing_run(values, centre):
    """Index slice of the longest stretch around ``centre`` along which ``values`` strictly increase."""
    falls = np.nonzero(np.diff(values) <= 0)[0]  # step k -> k + 1 does not rise
    before, after = falls[falls < centre], falls[falls >= centre]
    lo = before[-1] + 1 if before.size else 0
    hi = after[0] if after.size else values.size - 1
    return slice(int(lo), int(hi) + 1)
