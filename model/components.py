"""The building blocks of a vehicle: rigid bodies, suspension elements, wheelsets on the track.

Each element contributes its terms to the kinetic energy T, the potential
energy V, the dissipation function D or the generalized forces, in the frame
and signs of docs/model.md (x forward, y to the left, z up). A vehicle
(``model.vehicles``) is a short list of them; ``model.assembly`` sums them.

Suspension elements follow the model's convention: the stiffness and damping
rate are those of one spring or damper, and a *pair* (two equal elements at
+-d, or one each side) contributes 2 x 1/2 k x^2 to V and 2 x 1/2 rho x'^2 to D
(docs/model.md, "the factor 2").
"""

from dataclasses import dataclass

import sympy

from .kinematics import point_lateral
from .wheel_rail import (SATURATION_SUFFIXES, contact_outputs, nonlinear_terms, table_contact_outputs,
                         table_nonlinear_terms, table_wheelset_forces, wheelset_forces)


@dataclass(frozen=True)
class Body:
    """A rigid body with a chosen subset of lateral, yaw and roll coordinates.

    A coordinate left out is held at 0; a body with none is a fixed frame of
    reference. ``roll`` may also be an expression of other coordinates (a
    wheelset's roll tied to its lateral displacement), which adds no kinetic energy.

    Attributes
    ----------
    name : str
        E.g. ``"carbody"``, ``"bogie 1"``, ``"wheelset 1"``.
    lateral, yaw, roll : sympy.Function or sympy.Expr or None
        The coordinates y [m], psi [rad], phi [rad] as functions of t.
    mass, yaw_inertia, roll_inertia : sympy.Expr
        [kg], [kg m^2] (0 where the coordinate is absent).
    position : sympy.Expr
        x of its centre of mass along the car [m].
    """

    name: str
    lateral: object = None
    yaw: object = None
    roll: object = None
    mass: object = 0
    yaw_inertia: object = 0
    roll_inertia: object = 0
    position: object = 0

    @property
    def coordinates(self):
        """The body's generalized coordinates (functions of t), lateral, yaw, roll order."""
        return tuple(c for c in (self.lateral, self.yaw, self.roll) if _is_coordinate(c))

    def point(self, x=0, z=0):
        """Lateral displacement [m] of the point x ahead of and z above the centre of mass."""
        return point_lateral(0 if self.lateral is None else self.lateral, self.angle("yaw"), self.angle("roll"), x, z)

    def angle(self, which):
        """The body's yaw or roll [rad] (0 if it has none). The roll carries the body's `roll_probe`,
        which the assembly reads the suspension's roll moment from and then sets to 0."""
        value = getattr(self, which)
        value = 0 if value is None else value
        return value + roll_probe(self) if which == "roll" else value

    def kinetic_energy(self, t):
        """1/2 m y'^2 + 1/2 I_z psi'^2 + 1/2 I_x phi'^2 over its coordinates [J]."""
        terms = ((self.lateral, self.mass), (self.yaw, self.yaw_inertia), (self.roll, self.roll_inertia))
        return sum((m * c.diff(t) ** 2 / 2 for c, m in terms if _is_coordinate(c)), sympy.S.Zero)


def fixed_frame(name="fixed frame"):
    """A body that does not move relative to the track: the frame of reference springs may be tied
    to. In a curve it follows the track at every point it holds (no geometric offsets)."""
    return Body(name)


# --- the designed track under each body (docs/model.md, "Curves") ----------------------------------


def _suffix(body):
    """The suffix of the body's first coordinate (``y_c`` -> ``c``), or its whole name."""
    name = body.coordinates[0].func.__name__
    return name.split("_", 1)[1] if "_" in name else name


def roll_probe(body):
    """A virtual roll theta(t) [rad] of a moving body about its centre of mass (0 for a fixed frame).

    Every element reads the body's roll through ``Body.angle`` and ``Body.point``, so that
    -dV/dtheta - dD/dtheta' is the roll moment the suspension exerts on the body about its centre:
    on a wheelset, whose roll the rails hold, it fixes the wheel loads' quasi-static transfer
    (``model.wheel_rail.wheel_loads``). The assembly sets every probe to 0 after reading it.
    """
    if not body.coordinates:
        return 0
    return sympy.Function(f"rollprobe_{_suffix(body)}", real=True)(body.coordinates[0].args[0])


def curve_inputs(body):
    """The designed track under a body's centre of mass, as two inputs: the curvature kappa [1/m]
    (positive to the left) and the cant ratio c = cant / gauge = sin(theta) [1] (positive with the
    right rail up, the superelevation of a curve to the left), named after the body's first
    coordinate (``y_c`` -> ``kappa_c``, ``cant_c``). None for a fixed frame.

    Every body's coordinates are measured from the track at its own place along the car: y from the
    centreline, psi from the tangent, phi from the canted track plane.
    """
    if not body.coordinates:
        return None
    suffix = _suffix(body)
    return sympy.Symbol(f"kappa_{suffix}", real=True), sympy.Symbol(f"cant_{suffix}", real=True)


def track_lateral(body, x, z, other):
    """Lateral displacement [m] of the point x ahead of and z above ``body``'s centre of mass from
    the track's centreline at that point, the point held by an element to ``other``.

    ``Body.point`` less the track's offset at x from its tangent at the body's centre: the chord
    offset x^2 (2 kappa_body + kappa_other) / 6, exact for kappa linear in s where the point lies at
    the other body's centre (the suspension's points do), x^2 kappa / 2 in a circle.
    """
    mine = curve_inputs(body)
    if mine is None:
        return body.point(x, z)
    theirs = curve_inputs(other)
    kappa_other = mine[0] if theirs is None else theirs[0]
    return body.point(x, z) - x**2 * (2 * mine[0] + kappa_other) / 6


def relative_yaw(upper, lower):
    """psi_upper - psi_lower as the two bodies turn against each other [rad]: each yaw is taken from
    the track's tangent at its own centre, so the track's turn between the centres,
    (X_upper - X_lower) (kappa_upper + kappa_lower) / 2 (exact for kappa linear in s), is added.
    Against a fixed frame, the yaw itself."""
    turn = 0
    ends = curve_inputs(upper), curve_inputs(lower)
    if None not in ends:
        turn = (upper.position - lower.position) * (ends[0][0] + ends[1][0]) / 2
    return upper.angle("yaw") - lower.angle("yaw") + turn


def relative_roll(upper, lower):
    """phi_upper - phi_lower as the two bodies roll against each other [rad]: each roll is taken
    from the canted track plane at its own centre (the track there rolled by -theta), so the
    track's twist between them, -(c_upper - c_lower) with c = sin(theta) ~ theta, is added."""
    twist = 0
    ends = curve_inputs(upper), curve_inputs(lower)
    if None not in ends:
        twist = -(ends[0][1] - ends[1][1])
    return upper.angle("roll") - lower.angle("roll") + twist


def cant_deficiency_force(body, v, gravity):
    """The quasi-static lateral force [N] of the curve on a body with a lateral coordinate, in the
    track plane: -m (v^2 kappa - g c), centrifugal less gravity's share on the canted track
    (0 at the balance speed, v^2 kappa = g sin(theta)); 0 for a fixed frame or a body without one."""
    inputs = curve_inputs(body)
    if inputs is None or not _is_coordinate(body.lateral):
        return sympy.S.Zero
    kappa, cant = inputs
    return -body.mass * (v**2 * kappa - gravity * cant)


def _is_coordinate(value):
    return isinstance(value, sympy.Expr) and isinstance(getattr(value, "func", None), sympy.core.function.UndefinedFunction)


@dataclass(frozen=True)
class Spring:
    """Springs and dampers along one deflection: V = n/2 k x^2, D = n/2 rho x'^2.

    Attributes
    ----------
    name : str
    deflection : sympy.Expr
        x [m or rad] of each element, a function of t.
    stiffness, damping : sympy.Expr
        k [N/m or N m/rad] and rho [N s/m or N m s/rad] of each element.
    count : int
        Equal elements along it: 2 for a pair (the model's factor 2), 1 for a single one.
    """

    name: str
    deflection: object
    stiffness: object = 0
    damping: object = 0
    count: int = 2

    def energies(self, t):
        """(V [J], D [W]) of the elements."""
        n = sympy.Rational(self.count, 2)
        return n * self.stiffness * self.deflection**2, n * self.damping * self.deflection.diff(t) ** 2


@dataclass(frozen=True)
class SeriesDamper:
    """Dampers each with a spring in series (a Maxwell element), along one deflection:
    V = n/2 k (x - z)^2, D = n/2 rho z'^2.

    The internal coordinate z is the damper's own stroke; the spring takes the rest, x - z.
    Massless, z is a first-order coordinate: Lagrange's equation for it is the force balance
    rho z' = k (x - z) between the spring and the damper. Of a pair (``count`` 2) the two
    elements' strokes are mirror images (+-x in a lateral model), so one z serves both.

    Attributes
    ----------
    name : str
    deflection : sympy.Expr
        x [m] of each element, a function of t.
    internal : sympy.Function
        z(t) [m].
    stiffness, damping : sympy.Expr
        Series stiffness k [N/m] and damping rate rho [N s/m] of each element.
    count : int
    """

    name: str
    deflection: object
    internal: object
    stiffness: object
    damping: object
    count: int = 2

    def energies(self, t):
        """(V [J], D [W]) of the elements."""
        n = sympy.Rational(self.count, 2)
        return (n * self.stiffness * (self.deflection - self.internal) ** 2,
                n * self.damping * self.internal.diff(t) ** 2)


def lateral_pair(name, upper, lower, stiffness, damping, upper_at=(0, 0), lower_at=(0, 0), count=2):
    """Lateral springs and dampers between points of two bodies (or a body and a fixed frame).

    The deflection is upper point minus lower point, each point given as (x, z) from its
    body's centre of mass [m], each from the track at that point (``track_lateral``).
    """
    return Spring(name, pair_deflection(upper, lower, upper_at, lower_at), stiffness, damping, count)


def pair_deflection(upper, lower, upper_at=(0, 0), lower_at=(0, 0)):
    """Upper point minus lower point [m], points (x, z) from each body's centre of mass, each
    from the track's centreline there (``track_lateral``)."""
    return track_lateral(upper, *upper_at, lower) - track_lateral(lower, *lower_at, upper)


def yaw_pair(name, upper, lower, stiffness, damping, half_distance, count=2):
    """A longitudinal pair at +-``half_distance`` [m] resisting the relative yaw:
    deflection d (psi_upper - psi_lower) (``relative_yaw``)."""
    return Spring(name, half_distance * relative_yaw(upper, lower), stiffness, damping, count)


def roll_pair(name, upper, lower, stiffness, damping, half_distance, count=2):
    """A vertical pair at +-``half_distance`` [m] resisting the relative roll:
    deflection d (phi_upper - phi_lower) (``relative_roll``)."""
    return Spring(name, half_distance * relative_roll(upper, lower), stiffness, damping, count)


def series_yaw_pair(name, upper, lower, stiffness, damping, half_distance, internal, count=2):
    """A longitudinal pair of Maxwell elements (`SeriesDamper`) at +-``half_distance`` [m] across the
    relative yaw: deflection d (psi_upper - psi_lower) (``relative_yaw``), internal coordinate ``internal``."""
    return SeriesDamper(name, half_distance * relative_yaw(upper, lower), internal, stiffness, damping, count)


@dataclass(frozen=True)
class ControlledDamper:
    """A damper pair whose force an input carries (a semi-active law sets it at run time).

    The input F [N] is the pair's force, positive when it lengthens the deflection
    upper - lower; it does the virtual work F d(upper - lower).

    Attributes
    ----------
    element : str
        E.g. ``"secondary lateral damper, bogie 1"``.
    force_input : sympy.Symbol
    upper, lower : sympy.Expr
        Lateral displacements of its two attachment points [m] (functions of t).
    upper_body, lower_body : str
    parallel_stiffness : sympy.Expr
        Stiffness of one spring beside one damper [N/m] (the balance-logic law uses it).
    """

    element: str
    force_input: sympy.Symbol
    upper: object
    lower: object
    upper_body: str
    lower_body: str
    parallel_stiffness: object


def controlled_lateral_damper(element, force_input, upper, lower, parallel_stiffness, upper_at=(0, 0),
                              lower_at=(0, 0)):
    """A `ControlledDamper` across a lateral pair between two bodies' points (x, z) [m], each from
    the track there (``track_lateral``)."""
    return ControlledDamper(element, force_input, track_lateral(upper, *upper_at, lower),
                            track_lateral(lower, *lower_at, upper), upper.name, lower.name, parallel_stiffness)


@dataclass(frozen=True)
class WheelsetOnTrack:
    """A wheelset body running on the track: the wheel-rail forces of Eq. 14 on its lateral and yaw
    coordinates, with the creep saturation and flange placeholders of ``model.wheel_rail``.

    Attributes
    ----------
    body : Body
        With lateral and yaw coordinates.
    index : int
        1, 2, ... from the leading wheelset: names its placeholders eps_i, F_fl_i.
    track_input : sympy.Symbol
        The track's lateral deviation under it, eta_i [m].
    bogie : str
        The bogie (or body) it is guided by, for the layout.
    contact : str
        ``"cone"``: Eq. 14, the wheels cones of conicity lam with a flange spring; ``"tables"``:
        real profiles, the contact quantities tabulated against w = y - eta and passed at run
        time (``model.wheel_rail.table_wheelset_forces``).
    """

    body: Body
    index: int
    track_input: sympy.Symbol
    bogie: str
    contact: str = "cone"

    @property
    def name(self):
        return self.body.name

    @property
    def lateral(self):
        return self.body.lateral

    @property
    def yaw(self):
        return self.body.yaw

    @property
    def position(self):
        """x along the car [m]."""
        return self.body.position

    def forces(self, v, p, t):
        """(generalized forces {coordinate: Q}, nonlinear placeholders {symbol: expr}, linear ones)."""
        y, psi = self.body.lateral, self.body.yaw
        kappa = curve_inputs(self.body)[0]
        if self.contact == "tables":
            eps = sympy.symbols(" ".join(f"eps_{self.index}{suffix}" for suffix in SATURATION_SUFFIXES), real=True)
            Q_y, Q_psi = table_wheelset_forces(y, psi, self.track_input, v, p, t, *eps, curvature=kappa)
            factors = table_nonlinear_terms(y, psi, self.track_input, v, p, t, kappa)
            return {y: Q_y, psi: Q_psi}, dict(zip(eps, factors)), dict.fromkeys(eps, 1)
        eps, F_fl = sympy.symbols(f"eps_{self.index} F_fl_{self.index}", real=True)
        Q_y, Q_psi = wheelset_forces(y, psi, self.track_input, v, p, t, eps, F_fl, kappa)
        eps_expr, F_fl_expr = nonlinear_terms(y, psi, self.track_input, v, p, t, kappa)
        return {y: Q_y, psi: Q_psi}, {eps: eps_expr, F_fl: F_fl_expr}, {eps: 1, F_fl: 0}

    def contact_outputs(self, v, p, t, roll_moment=0):
        """Its creepages and creep forces, each wheel's, the rails' lateral forces on it and the wheel
        loads (``model.wheel_rail.CONTACT_OUTPUTS``), as expressions of the state and inputs;
        ``roll_moment`` [N m] is the suspension's on it (``VehicleModel.roll_moments``)."""
        kappa = curve_inputs(self.body)[0]
        outputs = table_contact_outputs if self.contact == "tables" else contact_outputs
        return outputs(self.body.lateral, self.body.yaw, self.track_input, v, p, t, kappa, roll_moment)
