"""Hertz ellipse against the classical circle and the Hertz potential; Kalker's coefficients against his table."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from railsim.contact.hertz import (contact_creep_table, creep_coefficients, effective_modulus, hertz_ellipse,
                                   kalker_coefficients)

E, NU = 2.1e11, 0.28


def test_equal_curvatures_give_the_classical_circle():
    # Sphere-like contact: A = B = 1/(2R); a = (3 N R / (4 E*))^(1/3) (Hertz; Johnson 1985, eq. 4.22).
    radius, force = 0.3, 80e3
    a, b = hertz_ellipse(1 / (2 * radius), 1 / (2 * radius), force, E, NU)
    expected = (3 * force * radius / (4 * effective_modulus(E, NU))) ** (1 / 3)
    assert a == pytest.approx(expected, rel=1e-12) and b == pytest.approx(expected, rel=1e-12)
    # Nearly equal curvatures join the circle continuously.
    a2, b2 = hertz_ellipse(1 / (2 * radius), 1 / (2 * radius) * (1 + 1e-7), force, E, NU)
    assert a2 == pytest.approx(expected, rel=1e-6) and b2 == pytest.approx(expected, rel=1e-6)


def curvatures_of(a, b, force, e_star):
    """A and B that an ellipse (a, b) under ``force`` fits, from the Hertz potential of the ellipsoidal
    pressure: u_z = 3N/(4 pi E*) int_0^inf (1 - x^2/(a^2+w) - y^2/(b^2+w)) dw / sqrt((a^2+w)(b^2+w)w),
    so A and B are the integrals of the x^2 and y^2 terms (a quadrature, not elliptic integrals)."""
    scale = 3 * force / (4 * math.pi * e_star)

    def term(first):
        def f(u):  # w = u^2 removes the w^(-1/2) singularity
            w = u * u
            return 2 / ((first ** 2 + w) * math.sqrt((a ** 2 + w) * (b ** 2 + w)))
        knee = math.sqrt(a * b)
        return scale * (quad(f, 0, knee, limit=200, epsabs=0, epsrel=1e-13)[0]
                        + quad(f, knee, math.inf, limit=200, epsabs=0, epsrel=1e-13)[0])

    return term(a), term(b)


@pytest.mark.parametrize("a_curv, b_curv", [(1 / (2 * 0.46), 1 / (2 * 0.3)),   # tread on a 300 mm crown
                                            (1 / (2 * 0.46), 60.0),             # flange on a 13 mm corner
                                            (40.0, 1.2)])                        # long in the rolling direction
def test_semi_axes_satisfy_the_hertz_relations(a_curv, b_curv):
    force = 60e3
    a, b = hertz_ellipse(a_curv, b_curv, force, E, NU)
    got_a, got_b = curvatures_of(float(a), float(b), force, effective_modulus(E, NU))
    assert got_a == pytest.approx(a_curv, rel=1e-8)
    assert got_b == pytest.approx(b_curv, rel=1e-8)
    # The ellipse is long across the direction of the larger relative curvature.
    assert (a > b) == (a_curv < b_curv)


def test_no_hertzian_contact_for_a_non_positive_relative_curvature():
    # The caller's curvature <= 0 is refused; along a contact geometry (the private path that
    # contact_creep_table takes) such a contact is NaN, no Hertzian ellipse.
    from railsim.contact.hertz import _semi_axes
    from railsim.errors import RailsimInputError

    with pytest.raises(RailsimInputError, match="b_curvature = -0.5"):
        hertz_ellipse([1.0, 1.0], [2.0, -0.5], 50e3)
    a, b = _semi_axes(np.array([1.0, 1.0]), np.array([2.0, -0.5]), 50e3, effective_modulus())
    assert np.isfinite(a[0]) and np.isnan(a[1]) and np.isnan(b[1])


def test_kalker_coefficients_at_a_circle_are_the_tables():
    # Kalker (1990), Table E.3, row a/b = 1: C11, C22, C23 at nu = 0, 0.25, 0.5.
    table = {0.0: (3.40, 3.40, 1.33), 0.25: (4.12, 3.67, 1.47), 0.5: (5.20, 3.98, 1.63)}
    for nu, expected in table.items():
        c = kalker_coefficients(1.0, nu)
        assert (float(c["C11"]), float(c["C22"]), float(c["C23"])) == pytest.approx(expected, abs=1e-12)


def test_kalker_coefficients_behave_as_the_theory_says():
    g = np.array([0.1, 0.15, 0.3, 0.55, 0.8, 1.0, 1.25, 2.0, 5.0, 10.0])
    c0 = kalker_coefficients(g, 0.0)
    # Without Poisson's ratio the tangential problem is isotropic: C11 = C22 for every ellipse.
    assert np.allclose(c0["C11"], c0["C22"])
    # The coefficients grow with Poisson's ratio (C22 and C23 too) and continuously in a/b.
    lo, mid, hi = (kalker_coefficients(g, nu) for nu in (0.0, 0.28, 0.5))
    for name in ("C11", "C22", "C23"):
        assert np.all(lo[name] <= mid[name] + 1e-12) and np.all(mid[name] <= hi[name] + 1e-12)
    # The slender-ellipse asymptotes take over below a/b = 0.1 close to the table's edge row.
    edge, beyond = kalker_coefficients(0.1, 0.25), kalker_coefficients(0.0999, 0.25)
    for name in ("C11", "C22", "C23"):
        assert float(beyond[name]) == pytest.approx(float(edge[name]), rel=0.06)
    # and for a/b -> 0: C11 -> pi^2 / (4 (1 - nu)), C22 -> pi^2 / 4 (Kalker's limits).
    tiny = kalker_coefficients(1e-4, 0.25)
    assert float(tiny["C11"]) == pytest.approx(math.pi ** 2 / 3, rel=1e-12)
    assert float(tiny["C22"]) == pytest.approx(math.pi ** 2 / 4, rel=1e-12)


def test_creep_coefficients_scale_with_the_ellipse():
    a, b, nu = 0.006, 0.005, 0.25
    f = creep_coefficients(a, b, shear_modulus=8e10, poisson=nu)
    c = kalker_coefficients(a / b, nu)
    assert float(f["f11"]) == pytest.approx(8e10 * a * b * float(c["C11"]))
    assert float(f["f23"]) == pytest.approx(8e10 * (a * b) ** 1.5 * float(c["C23"]))


def test_creep_table_of_a_contact_geometry():
    from railsim.contact.geometry import contact_geometry

    g = contact_geometry(y_max=0.004, step=0.001)
    table = contact_creep_table(g, 56e3)
    centre = int(np.nonzero(g.y == 0)[0][0])
    # New S1002 on UIC60 on the tread: an ellipse of some 5 to 8 mm semi-axes, f11 of order 10 MN.
    assert 0.003 < table["a_left"][centre] < 0.01 and 0.003 < table["b_left"][centre] < 0.01
    assert 3e6 < table["f11_left"][centre] < 3e7
    assert np.allclose(table["f22_left"], table["f22_right"][::-1], rtol=1e-6)
