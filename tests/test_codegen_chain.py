"""The chain rule through intermediate variables (``codegen.chain``) and the printer's intermediates.

The expected values are sympy's direct derivatives of the right-hand side with the intermediates
written out, the path the cone models' code takes, evaluated by ``sympy.lambdify``.
"""

import math
from types import SimpleNamespace

import numpy as np
import pytest
import sympy

from railsim.codegen.chain import chained_forms
from railsim.codegen.lagrange import EquationsOfMotion
from railsim.codegen.printer import HELPERS, _in_order, function_source
from railsim.model.functions import SafeHypot


@pytest.fixture(scope="module")
def toy():
    """Two coordinates, x = [y, psi, y', psi'], and two saturation-like factors of the state and v."""
    y, psi, yd, psid, v, k, c = sympy.symbols("y psi y_d psi_d v k c", real=True)
    e1, e2 = sympy.symbols("eps_0L eps_0R", real=True)
    terms = {e1: 1 / (1 + SafeHypot(y * v, psid) ** 2), e2: sympy.exp(-(yd / v) ** 2) * sympy.cos(psi)}
    forcing = sympy.Matrix([-k * y - c * e1 * yd * v + e1 * e2 * psi, -k * e2 ** 2 * psi - c * sympy.sin(e1 * psid)])
    eom = EquationsOfMotion((y, psi), (yd, psid), (), sympy.diag(2, 3), forcing, sympy.zeros(0, 1), {})
    model = SimpleNamespace(nonlinear_terms=terms, v=v)
    plain = sympy.Matrix([yd, psid, *(sympy.diag(2, 3).inv() * forcing.xreplace(terms))])
    return model, eom, plain, (k, c)


def test_the_chained_derivatives_are_the_direct_ones(toy):
    """d(x')/dx and d(x')/dv through the factors equal sympy's derivatives of x' with the factors written
    out, identically (their difference simplifies to 0)."""
    model, eom, plain, _ = toy
    chained = chained_forms(model, eom, model.v)
    written = {**dict(chained.factors), **dict(chained.jacobian_terms), **dict(chained.speed_terms)}

    def out(matrix):  # the derivatives' symbols, then the factors inside them
        return matrix.xreplace(written).xreplace(written)

    states = list(eom.states)
    assert sympy.simplify(out(chained.jacobian) - plain.jacobian(states)) == sympy.zeros(4, 4)
    assert sympy.simplify(out(chained.speed) - plain.diff(model.v)) == sympy.zeros(4, 1)
    # Only the factors' nonzero derivatives are intermediates: eps_0R does not depend on y or psi'.
    assert {str(s) for s, _ in chained.jacobian_terms} == {"eps_0L_dx0", "eps_0L_dx3", "eps_0R_dx1", "eps_0R_dx2"}


def _compiled(name, assignments, sources, intermediates=()):
    """The printed function, run as plain Python (numba's decorator replaced by the identity)."""
    source = function_source(name, "x, v, p, out", "doc", assignments, sources, "out[:] = 0.0",
                             intermediates=intermediates)
    namespace = {"math": math, "np": np, "numba": SimpleNamespace(njit=lambda *a, **k: (lambda f: f))}
    exec(HELPERS, namespace)
    exec(source, namespace)
    return namespace[name], source


def test_printed_intermediates_give_the_written_out_values(toy):
    """The printed Jacobian, reading the factors and their derivatives as locals assigned before the
    entries, equals the lambdified direct Jacobian at random states to 1e-13."""
    model, eom, plain, (k, c) = toy
    chained = chained_forms(model, eom, model.v)
    states = list(eom.states)
    sources = {**{s: f"x[{i}]" for i, s in enumerate(states)}, model.v: "v", k: "p[0]", c: "p[1]"}
    entries = [(f"out[{i}]", chained.jacobian[i // 4, i % 4]) for i in range(16)]
    jacobian, source = _compiled("jacobian", entries, sources, chained.factors + chained.jacobian_terms)
    lines = source.splitlines()
    assert max(i for i, line in enumerate(lines) if line.lstrip().startswith("eps_0L =")) < \
        min(i for i, line in enumerate(lines) if line.lstrip().startswith("out[")), "factors before the entries"
    expected = sympy.lambdify([states, model.v, [k, c]], list(plain.jacobian(states)),
                              modules=[{"SafeHypot": lambda a, b: math.sqrt(a * a + b * b) + 1e-300}, "math"])
    rng = np.random.default_rng(3)
    for _ in range(20):
        x, v, p = rng.normal(size=4), rng.uniform(1, 50), rng.uniform(0.5, 2, 2)
        out = np.zeros(16)
        jacobian(x, v, p, out)
        np.testing.assert_allclose(out, np.asarray(expected(x, v, p), float).ravel(), rtol=1e-13, atol=1e-13)


def test_locals_follow_what_they_read():
    """`_in_order` moves an assignment after the locals it reads and keeps the given order otherwise;
    a cycle is refused."""
    a, b, c, d, x = sympy.symbols("a b c d x")
    ordered = _in_order([(a, x + 1), (b, c * 2), (c, x ** 2), (d, a + b)])
    assert [s for s, _ in ordered] == [a, c, b, d]
    with pytest.raises(ValueError, match="cycle"):
        _in_order([(a, b + 1), (b, a + 1)])
