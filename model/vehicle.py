"""Assembly of the 17-DOF vehicle: energies, dissipation, generalized forces and its layout
(wheelsets, controlled dampers, ride sensors)."""

from dataclasses import dataclass

import sympy
from sympy.physics.mechanics import dynamicsymbols

from .coordinates import BODIES, COORDINATES, INPUTS, WHEELSET_BOGIE
from .kinematics import bogie_position, lateral_specific_force, wheelset_position
from .parameters import PARAMETERS
from .suspension import kinetic_energy, secondary_lateral_attachments, suspension_energies
from .wheel_rail import nonlinear_terms, wheelset_forces


@dataclass(frozen=True)
class Wheelset:
    """One wheelset: its coordinates, where it sits and the track input under it.

    Attributes
    ----------
    name, bogie : str
        Its body name (``"wheelset 1"``) and the bogie it belongs to.
    lateral, yaw : sympy.Function
        Its coordinates y_i [m], psi_i [rad] as functions of t.
    position : sympy.Expr
        x along the car from the carbody centre [m], forward positive.
    track_input : sympy.Symbol
        The input eta_i: the track's lateral deviation under it [m].
    """

    name: str
    bogie: str
    lateral: object
    yaw: object
    position: sympy.Expr
    track_input: sympy.Symbol


@dataclass(frozen=True)
class Damper:
    """A controlled damper pair: where it acts and the input that carries its force.

    Attributes
    ----------
    element : str
        E.g. ``"secondary lateral damper, bogie 1"``.
    force_input : sympy.Symbol
        The input of the pair's force [N], positive when it lengthens the deflection.
    upper, lower : sympy.Expr
        Lateral displacements of its two attachment points [m] (functions of t);
        the deflection is upper - lower.
    upper_body, lower_body : str
        The bodies the attachment points are on.
    parallel_stiffness : sympy.Expr
        Stiffness of one spring in parallel with one damper [N/m] (balance logic).
    """

    element: str
    force_input: sympy.Symbol
    upper: sympy.Expr
    lower: sympy.Expr
    upper_body: str
    lower_body: str
    parallel_stiffness: sympy.Expr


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
    floor : sympy.Expr
        The carbody floor point's reading.
    frames : tuple of sympy.Expr
        The bogie frame's reading over each wheelset, at the frame's centre of mass height,
        in the order of ``VehicleModel.wheelsets``.
    """

    depth: sympy.Symbol
    position: sympy.Symbol
    gravity: sympy.Symbol
    floor: sympy.Expr
    frames: tuple


@dataclass(frozen=True)
class VehicleModel:
    """The symbolic model, ready for Lagrange's equations.

    Attributes
    ----------
    t : sympy.Symbol
        Time [s].
    q : tuple of sympy.Function, length 17
        Generalized coordinates, functions of t, in docs/model.md's order.
    v : sympy.Symbol
        Speed [m/s].
    inputs : tuple of sympy.Symbol, length 6
        eta_1..eta_4 [m] and the secondary lateral damper forces F_d1, F_d2 [N].
    parameters : dict of str to sympy.Symbol
        Every parameter of ``model.parameters.PARAMETERS`` by name.
    kinetic_energy, potential_energy, dissipation : sympy.Expr
        T [J], V [J] and the dissipation function D [W] (Eq. 6).
    generalized_forces : sympy.Matrix, shape (17, 1)
        Non-conservative forces other than D: wheel-rail (Eq. 14) and the
        controlled damper forces, with the placeholders of ``nonlinear_terms``.
    nonlinear_terms : dict of sympy.Symbol to sympy.Expr
        eps_i (creep saturation) and F_fl_i (flange force) of each wheelset.
    linear_terms : dict of sympy.Symbol to int
        The same placeholders in the linear model: eps_i = 1, F_fl_i = 0.
    bodies : dict of str to tuple of str
        Body name -> its coordinate names.
    wheelsets : tuple of Wheelset
        Leading first.
    dampers : tuple of Damper
        The controlled damper pairs, in the order of their force inputs.
    sensors : RideSensors
    """

    t: sympy.Symbol
    q: tuple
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


def build_model():
    """Build the symbolic 17-DOF lateral model of docs/model.md.

    Returns
    -------
    VehicleModel
    """
    t = dynamicsymbols._t
    v = sympy.Symbol("v", real=True)
    q = dict(zip(COORDINATES, dynamicsymbols(COORDINATES)))
    p = {name: sympy.Symbol(name, real=True) for name in PARAMETERS}
    u = {name: sympy.Symbol(name, real=True) for name in INPUTS}

    T = kinetic_energy(q, p, t)
    V, D = suspension_energies(q, p, t)

    forces = dict.fromkeys(COORDINATES, sympy.S.Zero)
    nonlinear, linear = {}, {}
    for i in (1, 2, 3, 4):
        eps, F_fl = sympy.symbols(f"eps_{i} F_fl_{i}", real=True)
        y, psi, eta = q[f"y_{i}"], q[f"psi_{i}"], u[f"eta_{i}"]
        forces[f"y_{i}"], forces[f"psi_{i}"] = wheelset_forces(y, psi, eta, v, p, t, eps, F_fl)
        nonlinear[eps], nonlinear[F_fl] = nonlinear_terms(y, psi, eta, v, p, t)
        linear[eps], linear[F_fl] = 1, 0

    dampers = _secondary_dampers(q, p, u)
    # A damper force F along dy_j does virtual work F * d(dy_j).
    for damper in dampers:
        dy = damper.upper - damper.lower
        for name in COORDINATES:
            forces[name] += damper.force_input * dy.diff(q[name])

    return VehicleModel(
        t=t, q=tuple(q.values()), v=v, inputs=tuple(u.values()), parameters=p,
        kinetic_energy=T, potential_energy=V, dissipation=D,
        generalized_forces=sympy.Matrix([forces[name] for name in COORDINATES]),
        nonlinear_terms=nonlinear, linear_terms=linear, bodies=dict(BODIES),
        wheelsets=tuple(Wheelset(f"wheelset {i}", f"bogie {WHEELSET_BOGIE[i]}", q[f"y_{i}"], q[f"psi_{i}"],
                                 wheelset_position(p, i), u[f"eta_{i}"]) for i in (1, 2, 3, 4)),
        dampers=dampers, sensors=_ride_sensors(q, p, t),
    )


def _secondary_dampers(q, p, u):
    """The secondary lateral damper pair of each bogie, force input F_dj."""
    dampers = []
    for j in (1, 2):
        upper, lower = secondary_lateral_attachments(q, p, j)
        dampers.append(Damper(f"secondary lateral damper, bogie {j}", u[f"F_d{j}"], upper, lower,
                              "carbody", f"bogie {j}", p["k_cy"]))
    return tuple(dampers)


def _ride_sensors(q, p, t):
    """The carbody floor point at (depth, position) and the bogie frame over each wheelset."""
    depth, position, g = sympy.symbols("depth position g", real=True)
    floor = lateral_specific_force(q["y_c"], q["psi_c"], q["phi_c"], position, -depth, t, g)
    frames = []
    for i in (1, 2, 3, 4):
        j = WHEELSET_BOGIE[i]
        x = wheelset_position(p, i) - bogie_position(p, j)  # s_i a: over the wheelset
        frames.append(lateral_specific_force(q[f"y_b{j}"], q[f"psi_b{j}"], q[f"phi_b{j}"], x, 0, t, g))
    return RideSensors(depth, position, g, floor, tuple(frames))
