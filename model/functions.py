"""Symbolic functions the model needs beyond sympy's own.

``SafeHypot(a, b)`` is sqrt(a^2 + b^2) with a derivative that stays finite
where a = b = 0. The creep saturation factor depends on the resultant linear
creep force through it; at the centred position (no creep force at all) the
chain rule of a plain sqrt gives 0/0, while the saturated force itself is
differentiable there. The generated code evaluates it as
``sqrt(a*a + b*b) + HYPOT_FLOOR``: the same number wherever it is above
1e-284, and HYPOT_FLOOR at the origin, so a/SafeHypot(a, b) is 0 there, the
correct limit of every term it enters.

``ContactTable(k, order, w)`` is a contact quantity tabulated against the
wheelset's position on the rail (real wheel and rail profiles), or one of its
derivatives. ``ContactFlag(column, w)`` says whether a contact point carries load
on the tables' interval holding w, and ``Guarded(flag, expr)`` is an expression
the generated code evaluates only where its flag is not 0 (a contact point's
forces: 0 where it carries none).
"""

import math

import sympy

HYPOT_FLOOR = 1e-300  # N; far below any creep force, only avoids 0/0


class SafeHypot(sympy.Function):
    """Resultant of two force components, sqrt(a^2 + b^2), safe at the origin."""

    nargs = 2

    def fdiff(self, argindex=1):
        return self.args[argindex - 1] / SafeHypot(*self.args)

    def _eval_evalf(self, prec):
        a, b = (arg.evalf(prec) for arg in self.args)
        if a.is_Number and b.is_Number:
            return sympy.Float(safe_hypot(float(a), float(b)), prec)
        return None


def safe_hypot(a, b):
    """Numeric twin of `SafeHypot`, for oracles (floats in, float out)."""
    return math.sqrt(a * a + b * b) + HYPOT_FLOOR


class Magnitude(sympy.Function):
    """|x| of a real expression, printed as abs(x): unlike sympy.Abs it is not rewritten (into
    products of conjugates) where sympy cannot prove its argument real, as of table reads."""

    nargs = 1

    def fdiff(self, argindex=1):
        return sympy.sign(self.args[0])

    def _eval_evalf(self, prec):
        x = self.args[0].evalf(prec)
        return sympy.Float(abs(float(x)), prec) if x.is_Number else None


class ContactTable(sympy.Function):
    """Tabulated contact quantity number k (``model.wheel_rail.TABLE_QUANTITIES``) at w = y - eta,
    or its ``order``-th derivative in w: ``ContactTable(k, order, w)``.

    The tables are passed at run time (the tail of the parameter vector, docs/model.md); the
    generated code evaluates them by a C1 cubic Hermite interpolant and its exact derivatives, so
    that the Jacobian is the derivative of what the right-hand side evaluates.
    """

    nargs = 3

    def fdiff(self, argindex=3):
        if argindex != 3:
            raise sympy.ArgumentIndexError(self, argindex)
        k, order, w = self.args
        return ContactTable(k, order + 1, w)


class ContactFlag(sympy.Function):
    """``ContactFlag(column, w)``: datum ``column`` of the contact tables' block at the interval holding
    w, not interpolated: 1 where a contact point carries load on the interval, 0 where it carries none
    (``railsim.contact.tables.loaded_intervals``). Constant between nodes: its derivative is 0."""

    nargs = 2

    def fdiff(self, argindex=2):
        return sympy.S.Zero


class Guarded(sympy.Function):
    """``Guarded(flag, expr)``: expr where flag is not 0, else 0, for an expr that is 0 wherever its flag
    is (a contact point's forces where it carries no load): the generated code skips its evaluation
    there (``codegen.printer``). Its derivative is the guarded derivative."""

    nargs = 2

    @classmethod
    def eval(cls, flag, expr):
        if expr.is_zero:
            return sympy.S.Zero
        if flag.is_Number:
            return expr if flag != 0 else sympy.S.Zero
        return None

    def _eval_derivative(self, symbol):
        return Guarded(self.args[0], self.args[1].diff(symbol))
