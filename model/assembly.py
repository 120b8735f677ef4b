"""A vehicle's symbolic model from its components: T, V, D, the generalized forces and the layout."""

from dataclasses import dataclass, replace

import sympy
from sympy.physics.mechanics import dynamicsymbols

from .components import cant_deficiency_force, curve_inputs, roll_probe
from .kinematics import GRAVITY, lateral_specific_force
from .parameters import PARAMETERS
from .vehicles import CONTACT


@dataclass(frozen=True)
class RideSensors:
    """Lateral accelerometers [m/s^2] (specific force, ``model.kinematics``), functions of t.

    Attributes
    ----------
    depth, position : sympy.Symbol
        A carbody floor point's depth below the carbody's centre of mass and its x along the
        car [m] (given at run time).
    gravity : sympy.Symbol
        g [m/s^2], ``model.kinematics.GRAVITY``.
    floor : sympy.Expr or None
        The carbody floor point's reading (None: the vehicle has no carbody).
    floor_body : str or None
        The name of the body whose floor that is.
    frames : tuple of sympy.Expr
        The reading of the frame guiding each wheelset (its bogie, or the carbody of a two-axle
        wagon) over that wheelset, at the frame's centre of mass height, in the order of
        ``VehicleModel.wheelsets``.
    """

    depth: sympy.Symbol
    position: sympy.Symbol
    gravity: sympy.Symbol
    floor: object
    frames: tuple
    floor_body: object = None


@dataclass(frozen=True)
class VehicleModel:
    """The symbolic model of one vehicle, ready for Lagrange's equations.

    Attributes
    ----------
    name : str
        The vehicle's name (``model.vehicles``).
    t : sympy.Symbol
        Time [s].
    q : tuple of sympy.Function
        Generalized coordinates, functions of t, in the vehicle's order.
    internal : tuple of sympy.Function
        Internal first-order coordinates of massless elements (a `SeriesDamper`'s stroke), functions
        of t; empty for most vehicles. The state is x = [q, q', internal].
    v : sympy.Symbol
        Speed [m/s].
    inputs : tuple of sympy.Symbol
        The track deviation under each wheelset [m], then each controlled damper's force [N], then
        the designed track under each body: its curvature [1/m] and cant ratio [1] (``curves``).
    parameters : dict of str to sympy.Symbol
        Every parameter of ``model.parameters.PARAMETERS`` by name.
    kinetic_energy, potential_energy, dissipation : sympy.Expr
        T [J], V [J] and the dissipation function D [W] (Eq. 6).
    generalized_forces : sympy.Matrix, shape (n, 1)
        Non-conservative forces other than D: wheel-rail (Eq. 14) and the controlled damper
        forces, with the placeholders of ``nonlinear_terms``.
    nonlinear_terms : dict of sympy.Symbol to sympy.Expr
        eps_i (creep saturation) and F_fl_i (flange force) of each wheelset.
    linear_terms : dict of sympy.Symbol to int
        The same placeholders in the linear model: eps_i = 1, F_fl_i = 0.
    bodies : dict of str to tuple of str
        Body name -> its coordinate names (bodies without coordinates left out).
    wheelsets : tuple of model.components.WheelsetOnTrack
        Leading first.
    dampers : tuple of model.components.ControlledDamper
        In the order of their force inputs.
    sensors : RideSensors
    curves : tuple of (str, sympy.Symbol, sympy.Symbol, sympy.Expr)
        For each moving body: its name, its curvature and cant inputs
        (``model.components.curve_inputs``) and the x of its centre of mass along the car [m].
    roll_moments : tuple of sympy.Expr
        The suspension's roll moment on each wheelset about its centre [N m], positive lifting its
        left wheel (``model.components.roll_probe``): the wheel loads' transfer.
    """

    name: str
    t: sympy.Symbol
    q: tuple
    internal: tuple
    v: sympy.Symbol
    inputs: tuple
    parameters: dict
    kinetic_energy: sympy.Expr
    potential_energy: sympy.Expr
    dissipation: sympy.Expr
    generalized_forces: sympy.Matrix
    nonlinear_terms: dict
    linear_terms: dict
    bodies: dict
    wheelsets: tuple
    dampers: tuple
    sensors: RideSensors
    curves: tuple = ()
    roll_moments: tuple = ()


class Parameters(dict):
    """Parameter name -> its sympy symbol, for the catalogue ``model.parameters.PARAMETERS`` and a
    vehicle's own declarations; a name declared nowhere is a KeyError saying how to declare it."""

    def __missing__(self, name):
        raise KeyError(f"parameter '{name}' is not declared: add it to the vehicle file's PARAMETERS "
                       f"(name: (unit, kind, description), e.g. \"{name}\": (\"N/m\", \"stiffness\", \"...\")) "
                       "and pass them to symbols(coordinates, inputs, PARAMETERS)")


def symbols(coordinate_names, input_names, parameters=None):
    """(t, v, {name: coordinate function}, {name: parameter symbol}, {name: input symbol}).

    Parameters
    ----------
    coordinate_names, input_names : sequence of str
        The vehicle's coordinates in its order (``y_c``, ``psi_1``, ...) and inputs (the track under
        each wheelset, ``eta_1``, then each controlled damper's force, ``F_d1``).
    parameters : dict of str to (str, str, str), optional
        The vehicle's own parameters beyond ``model.parameters.PARAMETERS``: name -> (unit, kind of
        ``KIND_RANGES``, description).
    """
    t = dynamicsymbols._t
    v = sympy.Symbol("v", real=True)
    q = dict(zip(coordinate_names, dynamicsymbols(coordinate_names)))
    p = Parameters((name, sympy.Symbol(name, real=True)) for name in {**PARAMETERS, **(parameters or {})})
    u = {name: sympy.Symbol(name, real=True) for name in input_names}
    return t, v, q, p, u


def ride_sensors(t, carbody, frames):
    """The carbody floor point at (depth, position), and each wheelset's guiding frame over it.

    Parameters
    ----------
    t : sympy.Symbol
    carbody : model.components.Body or None
    frames : sequence of (Body, sympy.Expr)
        For each wheelset, the body guiding it and the wheelset's x relative to that body [m].
    """
    depth, position, g = sympy.symbols("depth position g", real=True)

    def reading(body, x, z):
        lateral = 0 if body.lateral is None else body.lateral
        return lateral_specific_force(lateral, body.angle("yaw"), body.angle("roll"), x, z, t, g)

    floor = None if carbody is None else reading(carbody, position, -depth)
    return RideSensors(depth, position, g, floor, tuple(reading(body, x, 0) for body, x in frames),
                       None if carbody is None else carbody.name)


def assemble(name, t, v, q, p, u, bodies, springs, wheelsets, dampers, sensors):
    """Sum the components into a VehicleModel.

    Parameters
    ----------
    name : str
        Ending in ``CONTACT`` (a form of ``model.vehicles``), every wheelset runs on tabulated
        contact (``WheelsetOnTrack.contact``).
    t, v, q, p, u
        From `symbols`: ``q`` in the vehicle's coordinate order, ``u`` in its input order.
    bodies : sequence of model.components.Body
        Every moving body; together they hold every coordinate of ``q`` once.
    springs : sequence of model.components.Spring or model.components.SeriesDamper
        A SeriesDamper brings its internal coordinate (`VehicleModel.internal`, in this order).
    wheelsets : sequence of model.components.WheelsetOnTrack
        Leading first.
    dampers : sequence of model.components.ControlledDamper
    sensors : RideSensors

    Returns
    -------
    VehicleModel
    """
    _check_ownership(name, q, bodies)
    if name.endswith(CONTACT):  # a vehicle's form on real profiles: every wheelset on tables
        wheelsets = [replace(w, contact="tables") for w in wheelsets]
    internal = tuple(s.internal for s in springs if getattr(s, "internal", None) is not None)
    T = sum((body.kinetic_energy(t) for body in bodies), sympy.S.Zero)
    for body in bodies:
        for coordinate in body.coordinates:
            if T.diff(coordinate.diff(t), 2) == 0:
                raise ValueError(f"{name}: body '{body.name}' has coordinate {coordinate.func.__name__} but no "
                                 f"{'mass' if coordinate == body.lateral else 'inertia'} for it (0): give the "
                                 "body its mass and inertias, or leave the coordinate out")
    V = D = sympy.S.Zero
    for spring in springs:
        dV, dD = spring.energies(t)
        V, D = V + dV, D + dD
    # The suspension's roll moment on each wheelset (its roll probe's generalized force), then no probe.
    roll_moments = []
    for wheelset in wheelsets:
        probe = roll_probe(wheelset.body)
        moment = -V.diff(probe) - D.diff(probe.diff(t))
        moment += sum((d.force_input * (d.upper - d.lower).diff(probe) for d in dampers), sympy.S.Zero)
        roll_moments.append(moment)
    no_probe = _without_probes(t, bodies)
    V, D, roll_moments = no_probe(V), no_probe(D), tuple(map(no_probe, roll_moments))
    dampers = [replace(d, upper=no_probe(d.upper), lower=no_probe(d.lower)) for d in dampers]
    sensors = replace(sensors, floor=no_probe(sensors.floor), frames=tuple(map(no_probe, sensors.frames)))
    forces = dict.fromkeys(q.values(), sympy.S.Zero)
    nonlinear, linear = {}, {}
    for wheelset in wheelsets:
        generalized, placeholders, values = wheelset.forces(v, p, t)
        for coordinate, force in generalized.items():
            forces[coordinate] += force
        nonlinear.update(placeholders)
        linear.update(values)
    curves = _curves(name, bodies)
    for body in bodies:  # the quasi-static force of the curve's cant deficiency
        force = cant_deficiency_force(body, v, GRAVITY)
        if force != 0:
            forces[body.lateral] += force
    for damper in dampers:  # a damper force F along upper - lower does virtual work F d(upper - lower)
        deflection = damper.upper - damper.lower
        for coordinate in q.values():
            forces[coordinate] += damper.force_input * deflection.diff(coordinate)
    generalized = sympy.Matrix([forces[c] for c in q.values()])
    curve_symbols = tuple(symbol for _, kappa, cant, _ in curves for symbol in (kappa, cant))
    known = {t, v, *p.values(), *u.values(), *curve_symbols, *nonlinear}
    stray = sorted(map(str, set().union(T.free_symbols, V.free_symbols, D.free_symbols, generalized.free_symbols)
                       - known))
    if stray:
        raise ValueError(f"{name}: symbol {', '.join(stray)} is neither a parameter nor an input; take every "
                         "parameter from the p of symbols() (declare a new one in the file's PARAMETERS)")
    return VehicleModel(
        name=name, t=t, q=tuple(q.values()), internal=internal, v=v, inputs=(*u.values(), *curve_symbols),
        parameters=p,
        kinetic_energy=T, potential_energy=V, dissipation=D,
        generalized_forces=generalized,
        nonlinear_terms=nonlinear, linear_terms=linear,
        bodies={body.name: tuple(c.func.__name__ for c in body.coordinates) for body in bodies if body.coordinates},
        wheelsets=tuple(wheelsets), dampers=tuple(dampers), sensors=sensors, curves=curves,
        roll_moments=roll_moments,
    )


def _without_probes(t, bodies):
    """A function setting every body's roll probe (and its rates) to 0 in an expression (None kept)."""
    probes = [roll_probe(body) for body in bodies if body.coordinates]
    zero = {probe.diff(t, k): 0 for probe in probes for k in (2, 1)}
    zero_probes = dict.fromkeys(probes, 0)

    def no_probe(expr):
        return None if expr is None else sympy.sympify(expr).xreplace(zero).xreplace(zero_probes)
    return no_probe


def _curves(name, bodies):
    """(body name, kappa, cant, position) of each moving body, its inputs' names its own
    (ValueError naming two bodies whose first coordinates share a suffix)."""
    curves, owner = [], {}
    for body in bodies:
        inputs = curve_inputs(body)
        if inputs is None:
            continue
        if inputs[0] in owner:
            raise ValueError(f"{name}: bodies '{owner[inputs[0]]}' and '{body.name}' would share the curve input "
                             f"{inputs[0]}; name their first coordinates with different suffixes (y_b1, y_b2)")
        owner[inputs[0]] = body.name
        curves.append((body.name, *inputs, sympy.sympify(body.position)))
    return tuple(curves)


def _check_ownership(name, q, bodies):
    """Every coordinate of ``q`` is held by exactly one body (ValueError naming the one that is not)."""
    owners = {}
    for body in bodies:
        for coordinate in body.coordinates:
            owners.setdefault(coordinate.func.__name__, []).append(body.name)
    for coordinate, held in owners.items():
        if len(held) > 1:
            raise ValueError(f"{name}: coordinate {coordinate} is owned by two bodies ({' and '.join(held)}); "
                             "give each body its own coordinates")
        if coordinate not in q:
            raise ValueError(f"{name}: body '{held[0]}' has coordinate {coordinate}, which is not one of the "
                             f"vehicle's ({', '.join(q)}); add it to the coordinates given to symbols()")
    missing = [c for c in q if c not in owners]
    if missing:
        raise ValueError(f"{name}: no body has coordinate {', '.join(missing)}; give it to a body or leave it "
                         "out of the coordinates given to symbols()")
