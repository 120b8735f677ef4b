"""Lagrange's equations with a dissipation function, in first-order form."""

from dataclasses import dataclass

import sympy


@dataclass(frozen=True)
class EquationsOfMotion:
    """M(q) q'' = F(q, q', v, inputs) with plain symbols for the state.

    Attributes
    ----------
    q, qd : tuple of sympy.Symbol, length n
        Coordinates and velocities (names ``y_c`` and ``y_c_d``).
    mass_matrix : sympy.Matrix, shape (n, n)
    forcing : sympy.Matrix, shape (n, 1)
        Right-hand side F, still holding the model's nonlinear placeholders.
    replacements : dict
        The model's functions of time and their derivatives -> state symbols.
    """

    q: tuple
    qd: tuple
    mass_matrix: sympy.Matrix
    forcing: sympy.Matrix
    replacements: dict

    def to_plain(self, expr):
        """Replace the model's functions of time in ``expr`` by the state symbols."""
        return expr.xreplace(self.replacements)


def form_lagranges_equations(model):
    """Derive d/dt(dT/dq') - dT/dq + dV/dq + dD/dq' = Q for every coordinate.

    Parameters
    ----------
    model : model.assembly.VehicleModel

    Returns
    -------
    EquationsOfMotion
        With M = d(residual)/dq'' and F = -(residual at q'' = 0).
    """
    t = model.t
    qd = [qi.diff(t) for qi in model.q]
    qdd = [qi.diff(t, 2) for qi in model.q]
    T, V, D = model.kinetic_energy, model.potential_energy, model.dissipation
    residual = sympy.Matrix([
        T.diff(qdi).diff(t) - T.diff(qi) + V.diff(qi) + D.diff(qdi) - Qi
        for qi, qdi, Qi in zip(model.q, qd, model.generalized_forces)
    ])
    M = residual.jacobian(qdd)
    F = -residual.xreplace(dict.fromkeys(qdd, 0))

    names = [qi.func.__name__ for qi in model.q]
    q_plain = tuple(sympy.Symbol(n, real=True) for n in names)
    qd_plain = tuple(sympy.Symbol(f"{n}_d", real=True) for n in names)
    # xreplace matches the largest subtree first: derivatives before coordinates.
    replacements = {**dict(zip(qd, qd_plain)), **dict(zip(model.q, q_plain))}
    return EquationsOfMotion(q_plain, qd_plain, M.xreplace(replacements),
                             F.xreplace(replacements), replacements)
