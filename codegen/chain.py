"""The nonlinear model's derivatives by the chain rule through its saturation factors.

On contact tables every wheelset carries one saturation factor per contact point, each a function of
the state. Written out into the right-hand side, each factor is differentiated again wherever it
appears, and the Jacobian's expressions (and the time to find their common subexpressions) grow
with the square of the factors' count. Kept as intermediate variables eps_k(x), the factors give

    d(x')/dx = df/dx + sum_k df/d(eps_k) d(eps_k)/dx,

with each factor's own derivatives d(eps_k)/dx_j intermediates too (the generated code evaluates
them once, before the entries that read them). The result is the same function, in a different
order of operations.
"""

from dataclasses import dataclass

import sympy

from .linearize import first_order


@dataclass(frozen=True)
class ChainedForms:
    """x', d(x')/dx and d(x')/dv with the saturation factors as intermediate variables.

    Attributes
    ----------
    factors : list of (sympy.Symbol, sympy.Expr)
        Each factor eps_k and its expression in the state; the intermediates of ``rhs``.
    rhs : sympy.Matrix, shape (n_x, 1)
        x', reading the factors.
    jacobian, speed : sympy.Matrix, shapes (n_x, n_x) and (n_x, 1)
        d(x')/dx and d(x')/dv, reading the factors and ``jacobian_terms``, ``speed_terms``.
    jacobian_terms, speed_terms : list of (sympy.Symbol, sympy.Expr)
        Each factor's nonzero derivatives d(eps_k)/dx_j (symbols ``{eps_k}_dx{j}``) and d(eps_k)/dv
        (``{eps_k}_dv``).
    """

    factors: list
    rhs: sympy.Matrix
    jacobian: sympy.Matrix
    speed: sympy.Matrix
    jacobian_terms: list
    speed_terms: list


def chained_forms(model, eom, speed):
    """The `ChainedForms` of a model, its nonlinear placeholders (``model.nonlinear_terms``) kept.

    Parameters
    ----------
    model : model.assembly.VehicleModel
    eom : codegen.lagrange.EquationsOfMotion
    speed : sympy.Symbol
        The speed v.
    """
    states = list(eom.states)
    factors = [(symbol, eom.to_plain(expr)) for symbol, expr in model.nonlinear_terms.items()]
    rhs = first_order(eom, eom.forcing)
    jacobian, rate = rhs.jacobian(states), rhs.diff(speed)
    jacobian_terms, speed_terms = [], []
    for symbol, expr in factors:
        along = rhs.diff(symbol)
        if along.is_zero_matrix:
            continue
        for j, state in enumerate(states):
            derivative = expr.diff(state)
            if derivative != 0:
                term = sympy.Symbol(f"{symbol}_dx{j}", real=True)
                jacobian_terms.append((term, derivative))
                jacobian[:, j] += along * term
        derivative = expr.diff(speed)
        if derivative != 0:
            term = sympy.Symbol(f"{symbol}_dv", real=True)
            speed_terms.append((term, derivative))
            rate += along * term
    return ChainedForms(factors, rhs, jacobian, rate, jacobian_terms, speed_terms)
