"""Contact tables: what a wheelset on real profiles reads at run time, against w = y - eta.

A vehicle's "-contact" form (``model.vehicles``) evaluates each quantity of
``TABLE_QUANTITIES`` (the sidecar's ``table_quantities``) by a C1 cubic Hermite
interpolant of the values and slopes given here, passed as the tail of the
parameter vector (docs/model.md). The slopes are those of the monotone piecewise
cubic (PCHIP) through the values, so a jump of the contact point becomes a steep
but finite rise without overshoot.
"""

from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import PchipInterpolator

from railsim.checks import in_range, instance, number
from railsim.errors import RailsimInputError
from railsim.layout import DEFAULT_VEHICLE, sidecar

# The quantities, in the generated models' order (model.wheel_rail.TABLE_QUANTITIES), and the contact
# points whose load the block flags per interval (model.wheel_rail.TABLE_FLAGS: "left", "second_left", ...).
TABLE_QUANTITIES = tuple(sidecar(DEFAULT_VEHICLE + "-contact")["table_quantities"])
TABLE_FLAGS = tuple(sidecar(DEFAULT_VEHICLE + "-contact")["table_flags"])
LOADED_BY = ("f_lateral", "f_longitudinal", "f_spin", "f_spin_moment")  # with its share: a point's forces
FLANGE_TAN = 0.5  # a contact angle steeper than this (27 deg) is on the flange, off the tread [1]
ROLL_LIMIT = 0.2  # rad, model.wheel_rail.SMALL_ANGLE: the models' cos and sin of the roll hold to 3e-14
SYMMETRY_TOLERANCE = 1e-6  # relative: a table must give no force at w = 0 (a symmetric profile pair)


@dataclass(frozen=True)
class ContactTables:
    """The contact quantities on a uniform grid of w [m].

    Attributes
    ----------
    w : ndarray, shape (n,)
        Uniform grid of the wheelset's position on the rails, w = y - eta [m], symmetric about 0.
    values : dict of str to ndarray, shape (n,)
        Each of ``TABLE_QUANTITIES``, per wheel and contact point (its tread's, and its flange's,
        ``_second``): the rolling radius less the centred one [m], the tangent of the contact angle
        in the track (the roll included) [1], the lateral and longitudinal creep coefficients [N],
        the lateral distance in the track from the wheelset centre (its lever arm, positive) [m],
        the spin coefficients, lateral-spin [N m] and spin-moment [N m^2], and the flange point's
        share of the wheel load [1]; the roll [rad].
    source : str
        Where they come from (the profile pair, or a cone).
    e0 : float
        Half the distance of the centred contact points [m].
    geometry : ContactGeometry, optional
        The contact geometry the tables were made of, and ``options`` the keywords of
        `from_geometry` beside it: what `rebuilt` needs (another gauge, flange-back spacing or
        wheel load).
    """

    w: np.ndarray
    values: dict
    source: str
    e0: float
    geometry: object = field(default=None, repr=False, compare=False)
    options: dict = field(default=None, repr=False, compare=False)
    _block: np.ndarray = field(default=None, repr=False, compare=False)

    def __post_init__(self):
        step = np.diff(self.w)
        if self.w.ndim != 1 or self.w.size < 4 or not np.allclose(step, step[0], rtol=1e-9, atol=0):
            raise RailsimInputError("contact tables: expected a uniform grid of w with at least 4 points")
        for name in TABLE_QUANTITIES:
            column = np.asarray(self.values.get(name, np.array([])), dtype=float)
            if column.shape != self.w.shape or not np.all(np.isfinite(column)):
                raise RailsimInputError(f"contact table '{name}': expected {self.w.size} finite values "
                                        f"(NaN where the contact is not Hertzian: narrow the range of w)")
        largest = float(np.max(np.abs(self.values["roll"])))
        if largest > ROLL_LIMIT:
            raise RailsimInputError(f"contact tables from {self.source}: a roll of {largest:.3g} rad, beyond the "
                                    f"models' {ROLL_LIMIT} rad: narrow the range of w to where the wheels stay on "
                                    "their treads and flanges")
        pairs = [(f"{name}_left", f"{name}_right") for name in ("tan", "r", "lever", "share_second")
                 if f"{name}_left" in TABLE_QUANTITIES]
        at_zero = {name: float(PchipInterpolator(self.w, self.values[name])(0.0)) for pair in pairs for name in pair}
        for a, b in pairs:
            scale = max(abs(at_zero[a]), abs(at_zero[b]), 1e-9)
            if abs(at_zero[a] - at_zero[b]) > SYMMETRY_TOLERANCE * scale + 1e-12:
                raise RailsimInputError(f"contact tables from {self.source}: {a} = {at_zero[a]:.6g} and {b} = "
                                        f"{at_zero[b]:.6g} at w = 0: the centred wheelset is not in equilibrium; "
                                        "give a symmetric profile pair (the same profiles both sides)")

    def rebuilt(self, wheel_load=None, gauge=None, flange_back=None):
        """The tables of the same profile pair at another wheel load [N] (for Hertz and Kalker),
        track gauge or flange-back spacing [m]; None keeps the value.

        Raises
        ------
        RailsimInputError
            If the tables were not made from a profile pair (`from_geometry`).
        """
        from railsim.contact.geometry import contact_geometry

        if self.geometry is None:
            raise RailsimInputError(f"contact tables from {self.source}: not made from a profile pair, so they "
                                    "cannot be made again at another gauge or load; build them with from_geometry")
        old = self.geometry
        geometry = old if gauge is None and flange_back is None else contact_geometry(
            old.wheel, old.rail, gauge=old.gauge if gauge is None else gauge,
            flange_back=old.flange_back if flange_back is None else flange_back, radius=old.radius,
            y_max=float(old.y[-1]), step=float(old.y[1] - old.y[0]))
        options = dict(self.options)
        if wheel_load is not None:
            options["wheel_load"] = wheel_load
        return from_geometry(geometry, **options)

    def steepest_tangent(self, side):
        """At each w, the largest magnitude of tan(delta) among the wheel's points that carry load;
        ndarray of shape (n,)."""
        second = self.values[f"share_second_{side}"]
        return np.maximum(np.where(second < 1, np.abs(self.values[f"tan_{side}"]), 0.0),
                          np.where(second > 0, np.abs(self.values[f"tan_second_{side}"]), 0.0))

    def flange_clearance(self):
        """The smallest w >= 0 [m] at which a loaded point of the left wheel has a contact angle above
        FLANGE_TAN (its flange touches), or None where the tables stay on the tread."""
        outward = self.w >= 0
        on_flange = np.nonzero(self.steepest_tangent("left")[outward] > FLANGE_TAN)[0]
        return float(self.w[outward][on_flange[0]]) if on_flange.size else None

    def steepest_angle(self):
        """The largest contact angle of a loaded point of either wheel in the tables [rad]: the
        flange's (Nadal's limit, the balance of a wheel's load on its flange)."""
        return float(np.arctan(max(np.max(self.steepest_tangent(side)) for side in ("left", "right"))))

    @property
    def step(self):
        """The tables' uniform spacing in w [m]."""
        return float(self.w[1] - self.w[0])

    def block(self):
        """The tail of the parameter vector: n, w0, dw, then per quantity n values and n slopes, then per
        contact point of ``TABLE_FLAGS`` n flags (`loaded_intervals`); ndarray of shape
        (3 + (2 len(TABLE_QUANTITIES) + len(TABLE_FLAGS)) n,)."""
        if self._block is None:
            parts = [np.array([self.w.size, self.w[0], self.step], dtype=float)]
            data = {}
            for name in TABLE_QUANTITIES:
                curve = PchipInterpolator(self.w, self.values[name])
                data[name] = (np.asarray(self.values[name], dtype=float), curve.derivative()(self.w))
                parts += data[name]
            parts += [loaded_intervals(data, point) for point in TABLE_FLAGS]
            object.__setattr__(self, "_block", np.concatenate(parts))
        return self._block

    def slope_at_centre(self, name):
        """d(quantity)/dw at w = 0 (of the interpolant), e.g. the effective conicity is
        (r_left - r_right)'/2 [1]."""
        return float(PchipInterpolator(self.w, self.values[name]).derivative()(0.0))

    def conicity_at_centre(self):
        """Half the slope of Δr = r_left - r_right at w = 0 [1]."""
        return 0.5 * (self.slope_at_centre("r_left") - self.slope_at_centre("r_right"))


def loaded_intervals(data, point):
    """A contact point's flags, ndarray of shape (n,): 1 at node i where the point carries load
    anywhere between nodes i and i + 1 (the last node: 1), else 0.

    A point carries none on an interval where its share of the load and its creep coefficients
    (``LOADED_BY``) have value and slope 0 at both nodes: their interpolants are 0 there, and so are the
    point's normal and creep forces. The generated code skips the point on such intervals.

    Parameters
    ----------
    data : dict of str to (ndarray, ndarray)
        Each quantity's values and slopes at the nodes.
    point : str
        ``"left"``, ``"right"`` (the treads' points) or ``"second_left"``, ``"second_right"``.
    """
    side = point.rsplit("_", 1)[-1]
    suffix = point.removesuffix(side)  # "" or "second_"
    columns = [np.concatenate(data[f"{name}_{suffix}{side}"]).reshape(2, -1) for name in LOADED_BY]
    share = data.get(f"share_second_{side}")
    if share is not None:  # the tread's share is 1 - the flange's
        value, slope = share
        columns.append(np.array([value, slope]) if suffix else np.array([1.0 - value, -slope]))
    elif suffix:
        raise ValueError(f"contact point '{point}' without a share of the load in the tables")
    else:
        columns.append(np.ones((2, data["roll"][0].size)))  # one point per wheel: it carries the whole load
    at_node = np.any(np.concatenate(columns) != 0.0, axis=0)
    flags = np.ones(at_node.size)
    flags[:-1] = at_node[:-1] | at_node[1:]
    return flags


def check_tables(value, argument="tables"):
    """``value`` if it is `ContactTables` (or None, the cones), else RailsimInputError naming ``argument``.

    For callers that take tables, as ``ParameterSet.with_contact``.
    """
    if value is None or isinstance(value, ContactTables):
        return value
    raise RailsimInputError(f"{argument} = {value!r:.60}: expected contact tables (railsim.contact.tables."
                            "from_geometry(contact_geometry(...), wheel_load=...)) or None", argument)


def from_geometry(geometry, wheel_load=None, creep=None, young=None, poisson=None, spin=False):
    """Contact tables of a `railsim.contact.geometry.ContactGeometry`.

    Parameters
    ----------
    geometry : ContactGeometry
    wheel_load : float, optional
        Vertical load per wheel [N], for each wheel's semi-Hertzian contact, its two points
        (`contact_points`) and their Kalker coefficients on each point's equivalent ellipse:
        lateral C22 G a b, longitudinal C11 G a b [N], lateral-spin C23 G (a b)^1.5 [N m],
        spin-moment C33 G (a b)^2 [N m^2].
    creep : (float, float), optional
        Constant lateral and longitudinal creep coefficients [N] instead (e.g. a parameter set's
        f11 and f33), for a comparison with the constant-conicity model; the spin coefficients are
        then 0, as the cone model's f12 and f22 are by default.

    young, poisson : float, optional
        Elastic constants for Hertz and Kalker (default steel, see `railsim.contact.hertz`).
    spin : bool
        With ``wheel_load``, keep Kalker's spin coefficients (C23, C33); by default they are 0.
        Linear spin on the tables is not yet a model to trust (docs/model.md, "What the contact
        tables do not model"): on S1002/UIC60 1:40 its lateral force cancels 82 % of the normal
        forces' lateral stiffness at the centre, and on the flange (spin about 2 /m) its linear
        force is several times mu N, so that the saturated resultant leaves the flange contact
        almost no creep force to damp the wheelset's yaw; spin-aware saturation (Polach's) is not
        built yet.

    Returns
    -------
    ContactTables
    """
    from railsim.contact.geometry import ContactGeometry

    instance(geometry, ContactGeometry, "geometry", "a ContactGeometry (contact_geometry(...))")
    if creep is not None:
        if isinstance(creep, (str, bytes)) or not hasattr(creep, "__len__") or len(creep) != 2:
            raise RailsimInputError(f"creep {creep!r:.60}: expected two numbers, the lateral and longitudinal "
                                    "creep coefficients in N", "creep")
        creep = tuple(in_range(number(c, "creep", "N"), "creep", 1e3, 1e9, "N (a creep coefficient)")
                      for c in creep)
    from railsim.contact import hertz

    young, poisson = hertz.YOUNG if young is None else young, hertz.POISSON if poisson is None else poisson
    hertz.effective_modulus(young, poisson)  # checks both
    if creep is None and wheel_load is None:
        raise RailsimInputError("contact tables: give the wheel load (Hertz and Kalker) or constant creep "
                                "coefficients")
    points = contact_points(geometry, wheel_load, young, poisson)
    values = {"roll": geometry.roll}
    for side in ("left", "right"):
        for suffix, point in points[side].items():
            share = point["share"]
            if creep is not None:  # the wheel's constant coefficients, shared as its load is
                lateral, longitudinal, spin_lateral, spin_moment = creep[0] * share, creep[1] * share, 0.0, 0.0
            else:
                lateral, longitudinal = point["creep"]["f22"], point["creep"]["f11"]
                spin_lateral, spin_moment = point["creep"]["f23"] * spin, point["creep"]["f33"] * spin
            values.update({f"tan{suffix}_{side}": np.tan(point["angle"]), f"lever{suffix}_{side}": point["lever"],
                           f"f_lateral{suffix}_{side}": lateral, f"f_longitudinal{suffix}_{side}": longitudinal,
                           f"f_spin{suffix}_{side}": spin_lateral * np.ones_like(share),
                           f"f_spin_moment{suffix}_{side}": spin_moment * np.ones_like(share)})
        values[f"share_second_{side}"] = points[side]["_second"]["share"]
    rolling = free_rolling_radius(geometry, points, values)
    for side in ("left", "right"):
        for suffix, point in points[side].items():
            values[f"r{suffix}_{side}"] = point["radius"] - rolling
    name = f"{getattr(geometry.wheel, 'name', 'wheel')} on {getattr(geometry.rail, 'name', 'rail')}"
    options = {"wheel_load": wheel_load, "creep": creep, "young": young, "poisson": poisson, "spin": spin}
    return ContactTables(np.asarray(geometry.y, dtype=float), values, name, float(geometry.e0), geometry, options)


def free_rolling_radius(geometry, points, values):
    """r_c [m], the radius the tables' radii are measured from: the mean of the centred wheelset's
    contact points' radii weighted by their longitudinal creep coefficients, at which it rolls
    freely (its longitudinal creep forces have no moment about the axle); with one point per wheel,
    0.5 (r_left + r_right)."""
    centre = int(np.argmin(np.abs(geometry.y)))
    radii, weights = [], []
    for side in ("left", "right"):
        for suffix, point in points[side].items():
            radii.append(point["radius"][centre])
            weights.append(values[f"f_longitudinal{suffix}_{side}"][centre])
    return float(np.dot(radii, weights) / np.sum(weights))


def contact_points(geometry, wheel_load=None, young=None, poisson=None):
    """Each wheel's two contact points: its tread's and its flange's resultant.

    With ``wheel_load``, the wheel's semi-Hertzian contact (`railsim.contact.semi_hertz`) at the
    geometry's rigid positions (no yaw) carries the load, and each point is the resultant of its
    part of the wheel: its share of the vertical load, the angle of its resultant normal force, its
    load-weighted rolling radius and lateral position, and Kalker's coefficients on the ellipse of its
    area. A merged, nearly conformal patch (S1002/UIC60 about the centre) is one continuous
    resultant, not two Hertz points that appear and vanish. Without ``wheel_load``, the first point
    is the geometry's rigid contact point and carries the whole load.

    Parameters
    ----------
    geometry : ContactGeometry
    wheel_load : float, optional
        Vertical load per wheel [N].
    young, poisson : float
        Elastic constants.

    Returns
    -------
    dict of str to dict of str to dict of str to ndarray, shape (n,)
        Per side, per point suffix ("": the tread, "_second": the flange): ``radius`` [m], ``angle`` in
        the track [rad], ``lever``, the lateral distance of the point from the wheelset centre [m],
        ``share`` of the wheel load [1] (the two add up to 1) and ``creep``, Kalker's ``f11``,
        ``f22`` [N], ``f23`` [N m], ``f33`` [N m^2] (None without ``wheel_load``). A point without
        load has the other one's radius, angle and lever, and coefficients 0.
    """
    from railsim.contact import geometry as geo, hertz, semi_hertz

    n = geometry.y.size
    levers = lever_arms(geometry)
    if wheel_load is None:
        return {side: {suffix: {"radius": getattr(geometry, f"r_{side}"), "angle": getattr(geometry, f"angle_{side}"),
                                "lever": levers[f"lever_{side}"], "share": np.full(n, 1.0 - k), "creep": None}
                       for k, suffix in enumerate(("", "_second"))} for side in ("left", "right")}
    wheel_load = in_range(number(wheel_load, "wheel_load", "N"), "wheel_load", *hertz.WHEEL_LOAD_RANGE,
                          "N (the vertical load per wheel)")
    model = geo._Side(geometry.wheel, geometry.rail, geometry.gauge, geometry.flange_back, geometry.radius,
                      semi_hertz.STRIP, float(np.max(np.abs(geometry.y))))
    rows_y, rows_roll = np.concatenate((geometry.y, -geometry.y)), np.concatenate((geometry.roll, -geometry.roll))
    parts = semi_hertz.wheel_parts(model, rows_y, rows_roll, wheel_load, hertz.effective_modulus(young, poisson))
    out = {}
    for side, rows in (("left", slice(0, n)), ("right", slice(n, 2 * n))):
        out[side] = {}
        for k, suffix in enumerate(("", "_second")):
            a, b = parts["a"][rows, k], parts["b"][rows, k]
            loaded = a > 0
            creep = hertz.creep_coefficients(np.where(loaded, a, 1.0), np.where(loaded, b, 1.0), poisson=poisson,
                                             young=young)
            out[side][suffix] = {"radius": parts["radius"][rows, k], "angle": parts["angle"][rows, k],
                                 "lever": parts["lever"][rows, k], "share": parts["share"][rows, k],
                                 "creep": {name: np.where(loaded, creep[name], 0.0)
                                           for name in ("f11", "f22", "f23", "f33")}}
    return out


def lever_arms(geometry):
    """Each wheel's lever arm [m]: the lateral distance in the track of its contact point from the
    wheelset centre, y_contact_left - y on the left, y - y_contact_right on the right (both > 0).

    Parameters
    ----------
    geometry : ContactGeometry

    Returns
    -------
    dict of str to ndarray, shape (n,)
        ``lever_left``, ``lever_right``.
    """
    return {"lever_left": geometry.y_contact_left - geometry.y, "lever_right": geometry.y - geometry.y_contact_right}
