"""Python source for numba from sympy expressions, with common subexpressions eliminated."""

import sympy
from sympy.printing.pycode import PythonCodePrinter

from railsim.model.functions import HYPOT_FLOOR

HELPERS = f'''
@numba.njit(cache=True, inline="always")
def _safe_hypot(a, b):
    """sqrt(a^2 + b^2) + {HYPOT_FLOOR!r}: a / _safe_hypot(a, b) is 0 at the origin."""
    return math.sqrt(a * a + b * b) + {HYPOT_FLOOR!r}
'''


class NumbaPrinter(PythonCodePrinter):
    """Prints scalar expressions with ``math`` functions and the model's helpers."""

    def _print_Pow(self, expr, rational=False):
        # 1/x**n rather than x**(-n): numba raises ZeroDivisionError on 0.0**(-n), while
        # a division follows error_model="numpy" (inf) in a branch a Piecewise never takes.
        base, exponent = expr.as_base_exp()
        if exponent.is_Number and exponent < 0 and exponent != -1:
            return f"1/{self.parenthesize(sympy.Pow(base, -exponent, evaluate=False), 1000)}"
        return super()._print_Pow(expr, rational=rational)

    def _print_SafeHypot(self, expr):
        return "_safe_hypot({}, {})".format(*(self._print(arg) for arg in expr.args))


def function_source(name, args, docstring, assignments, sources, zero_fill=None):
    """Source of one ``numba.njit(cache=True)`` function filling ``out``.

    Parameters
    ----------
    name : str
    args : str
        The argument list, e.g. ``"t, x, v, p, u, out"``.
    docstring : str
    assignments : list of (str, sympy.Expr)
        Target (``"out[3]"``) and expression; zero expressions are skipped.
    sources : dict of sympy.Symbol to str
        Where each free symbol is read from (``"p[4]"``, ``"v"``).
    zero_fill : str, optional
        Statement run first, e.g. ``"out[:, :] = 0.0"`` for sparse outputs.

    Returns
    -------
    str
    """
    printer = NumbaPrinter({"fully_qualified_modules": True, "standard": "python3"})
    nonzero = [(target, expr) for target, expr in assignments if expr != 0]
    temporaries, reduced = sympy.cse([expr for _, expr in nonzero],
                                     symbols=sympy.numbered_symbols("c"), order="canonical")
    used = set().union(*(expr.free_symbols for _, expr in nonzero)) if nonzero else set()
    lines = [f'@numba.njit(cache=True, error_model="numpy")', f"def {name}({args}):",
             f'    """{docstring}"""']
    for symbol, source in sources.items():
        if symbol in used and source != str(symbol):
            lines.append(f"    {symbol} = {source}")
    for symbol, expr in temporaries:
        lines.append(f"    {symbol} = {printer.doprint(expr)}")
    if zero_fill:
        lines.append(f"    {zero_fill}")
    for (target, _), expr in zip(nonzero, reduced):
        lines.append(f"    {target} = {printer.doprint(expr)}")
    unknown = used - set(sources)
    if unknown:
        raise ValueError(f"{name}: no source for symbols {sorted(map(str, unknown))}")
    return "\n".join(lines) + "\n"
