"""Assembly of the 17-DOF vehicle: energies, dissipation and generalized forces."""

from dataclasses import dataclass

import sympy
from sympy.physics.mechanics import dynamicsymbols

from .coordinates import COORDINATES, INPUTS
from .parameters import PARAMETERS
from .suspension import kinetic_energy, secondary_lateral_deflection, suspension_energies
from .wheel_rail import nonlinear_terms, wheelset_forces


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

    # A damper force F along dy_j does virtual work F * d(dy_j).
    for j in (1, 2):
        dy = secondary_lateral_deflection(q, p, j)
        for name in COORDINATES:
            forces[name] += u[f"F_d{j}"] * dy.diff(q[name])

    return VehicleModel(
        t=t, q=tuple(q.values()), v=v, inputs=tuple(u.values()), parameters=p,
        kinetic_energy=T, potential_energy=V, dissipation=D,
        generalized_forces=sympy.Matrix([forces[name] for name in COORDINATES]),
        nonlinear_terms=nonlinear, linear_terms=linear,
    )
