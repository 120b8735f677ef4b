"""railsim's solution of Kalker's linear theory against Cerruti's kernels, Kalker's table and the
strip-theory limit; the C33 column hertz carries against that solution."""

import math

import numpy as np
import pytest
from scipy.integrate import dblquad

from railsim.contact import hertz, linear_theory
from railsim.errors import RailsimInputError


@pytest.mark.parametrize("centre", [(1.3, 0.7), (-1.3, 0.7), (0.4, -2.0), (-0.8, -0.9)])
def test_influence_coefficients_are_the_integrals_of_cerruti_kernels(centre):
    # The closed forms against a quadrature of (1/(pi G)) [(1-nu)/r + nu x^2/r^3] and nu x y/(pi G r^3)
    # over the element, in every quadrant (the log forms are easy to get wrong off the first one).
    nu, h = 0.25, 0.5
    cx, cy = centre
    kernels = (lambda y, x: ((1 - nu) / math.hypot(x, y) + nu * x * x / math.hypot(x, y) ** 3) / math.pi,
               lambda y, x: ((1 - nu) / math.hypot(x, y) + nu * y * y / math.hypot(x, y) ** 3) / math.pi,
               lambda y, x: nu * x * y / math.hypot(x, y) ** 3 / math.pi)
    closed = linear_theory.influence_coefficients(np.array(cx), np.array(cy), h, h, nu)
    for kernel, value in zip(kernels, closed):
        expected = dblquad(kernel, cx - h / 2, cx + h / 2, cy - h / 2, cy + h / 2, epsabs=1e-13, epsrel=1e-11)[0]
        assert float(value) == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize("case, row", [("narrow", 1), ("narrow", 9), ("long", 4)])
@pytest.mark.parametrize("nu_index", [0, 1, 2])
def test_linear_theory_reproduces_kalkers_table(case, row, nu_index):
    # Kalker (1990), Table E.3 (hertz._KALKER) at a/b = 0.2, 1 and 2: three significant digits, and the
    # extrapolated grids scatter by up to 1 % (the 'spread'), so 1.5 % for the forces; C23 was
    # within 2.1 % over the whole table (module docstring of linear_theory), so 2.5 % here.
    g = float(hertz._G[row])
    nu = hertz._NU[nu_index]
    c = linear_theory.kalker_linear_theory(g if case == "narrow" else 1 / g, nu)
    for name, tolerance in (("C11", 0.015), ("C22", 0.015), ("C23", 0.025)):
        assert c[name] == pytest.approx(hertz._KALKER[case][name][row][nu_index], rel=tolerance), name


@pytest.mark.slow
def test_spin_moment_of_a_narrow_ellipse_is_the_strip_limit():
    # a/b -> 0: each lateral strip y rolls with the longitudinal creepage -phi y; its force per unit
    # length is pi G a(y) / (2 (1 - nu)) per unit creepage (what gives Kalker's C11 -> pi^2/(4 (1 - nu))),
    # so Mz = pi G a phi / (2 (1 - nu)) int y^2 sqrt(1 - y^2/b^2) dy = pi^2 G a b^3 phi / (16 (1 - nu)):
    # C33 -> pi^2 / (16 (1 - nu) g). At g = 0.02 the next-order terms are of order g log g, about 1 %.
    g, nu = 0.02, 0.25
    c = linear_theory.kalker_linear_theory(g, nu, aspect_max=linear_theory.SLENDER_ASPECT["narrow"])
    assert c["C33"] == pytest.approx(math.pi ** 2 / (16 * (1 - nu) * g), rel=0.02)
    # and C11, C22 their limits pi^2 / (4 (1 - nu)) and pi^2 / 4 (Kalker's, as hertz carries them).
    assert c["C11"] == pytest.approx(math.pi ** 2 / (4 * (1 - nu)), rel=0.01)
    assert c["C22"] == pytest.approx(math.pi ** 2 / 4, rel=0.01)


def test_reciprocity_and_isotropy():
    # Betti's reciprocal theorem: the lateral force per spin equals the spin moment per lateral
    # creepage (Kalker's C23 = C32). Without Poisson's ratio Cerruti's kernel is isotropic: C11 = C22.
    c = linear_theory.coefficients_on_grid(0.6, 0.3, 16)
    assert abs(c["C23"]) == pytest.approx(abs(c["C32"]), rel=1e-6)
    c0 = linear_theory.coefficients_on_grid(1.7, 0.0, 12)
    assert abs(c0["C11"]) == pytest.approx(abs(c0["C22"]), rel=1e-9)


def test_hertz_carries_the_linear_theory_c33():
    # The column is c33_column's output, rounded to 4 digits: recomputed at the circle and nu = 0.25.
    c = linear_theory.kalker_linear_theory(1.0, 0.25, grids=linear_theory.FINE_GRIDS)
    assert float(hertz.kalker_coefficients(1.0, 0.25)["C33"]) == pytest.approx(c["C33"], abs=6e-5)
    # Between the column's Poisson's ratios, the quadratic through them (the other coefficients' rule).
    column = [hertz._C33["narrow"][-1][k] for k in range(3)]
    expected = np.polyval(np.polyfit(hertz._NU, column, 2), 0.28)
    assert float(hertz.kalker_coefficients(1.0, 0.28)["C33"]) == pytest.approx(expected, rel=1e-12)


def test_c33_of_hertz_joins_its_limits():
    # Below the column's first row the narrow ellipse takes the strip limit (within 1.5 % at the join,
    # the column's value there less the limit); long ellipses past a/b = 50 have no value.
    nu = 0.28
    edge, beyond = (float(hertz.kalker_coefficients(g, nu)["C33"]) for g in (0.02, 0.0199999))
    assert beyond == pytest.approx(math.pi ** 2 / (16 * (1 - nu) * 0.0199999), rel=1e-12)
    assert edge == pytest.approx(beyond, rel=0.015)
    assert np.isfinite(hertz.kalker_coefficients(50.0, nu)["C33"])
    assert np.isnan(hertz.kalker_coefficients(51.0, nu)["C33"])
    # f33 = G (a b)^2 C33
    f = hertz.creep_coefficients(0.006, 0.005, shear_modulus=8e10, poisson=nu)
    assert float(f["f33"]) == pytest.approx(8e10 * (0.006 * 0.005) ** 2 * float(f["C33"]), rel=1e-12)


def test_bad_input_is_refused():
    for call in (lambda: linear_theory.kalker_linear_theory(0.001, 0.25),
                 lambda: linear_theory.kalker_linear_theory(1.0, 0.6),
                 lambda: linear_theory.kalker_linear_theory(1.0, 0.25, grids=(8,)),
                 lambda: linear_theory.kalker_linear_theory(50.0, 0.25, grids=(40, 60))):  # too many elements
        with pytest.raises(RailsimInputError):
            call()
