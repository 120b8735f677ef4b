"""The semi-Hertzian wheel contact (`railsim.contact.semi_hertz`) against Hertz and against itself.

The expected values do not come from the code under test:

- the strip kernel against scipy's quadrature of its integral, and the strip's own term against the
  integral of the kernel's logarithmic asymptote, 2 x h ln(8 x / h) for h << x (derived in the test);
- a circular contact against Hertz's closed forms (Johnson, Contact Mechanics, 1985, eq. 4.22-4.23:
  a^3 = 3 N R / (4 E*), delta = a^2 / R); elliptic ones against Hertz's ellipse and approach
  3 N K(e) / (2 pi a E*) (eq. 4.39, `railsim.contact.hertz`'s ellipse), within the method's own error;
- two circular dips far apart at the same gap: Hertz's N = (4/3) E* sqrt(R) d^1.5 at their common
  approach d puts their loads in the ratio sqrt(R1 / R2);
- on S1002/UIC60 1:40 at 1435 mm, the rigid contact point jumps (tan 0.027 to 0.065 about the centre,
  0.13 to 0.30 at 4.8 mm); the loads and the resultant's angle must not.
"""

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.special import ellipk

from railsim.contact import geometry as geo, hertz
from railsim.contact.semi_hertz import STRIP, WheelStrips, own_strip, strip_integral, wheel_parts

E_STAR = hertz.effective_modulus()
Q = 60e3


def strips(gap, radius=0.46, step=2e-5, flange=None):
    """A flat wheel (contact angle 0) of radius ``radius`` over strips 2e-5 m apart with rigid gap
    ``gap(s)``."""
    s = np.arange(-0.03, 0.03, step)
    radius = np.broadcast_to(radius, s.shape)
    return WheelStrips(gap(s), 0 * s, 0 * s, radius, s - s[0], s,
                       np.zeros(s.size, dtype=bool) if flange is None else flange(s))


@pytest.mark.parametrize("x, distance", [(1.0, 0.3), (2.0, 5.0), (0.5, 0.01), (3e-3, 1e-4)])
def test_the_strip_kernel_is_its_integral(x, distance):
    expected = quad(lambda t: math.sqrt(x * x - t * t) / math.hypot(t, distance), -x, x, limit=200)[0]
    assert strip_integral(np.array(x), np.array(distance)) == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize("h", [0.01, 1.0, 3.0])
def test_a_strip_seen_from_its_middle_is_the_kernels_integral(h):
    """The strip's own term is the kernel's integral over |Y| < h / 2 (scipy's quadrature); for
    |Y| << x the kernel is 2 x (ln(4 x / |Y|) - 1) (K(m) ~ ln(4 / sqrt(1 - m)), E(m) ~ 1), whose
    integral 2 x h ln(8 x / h) it meets for h << x to that asymptote's own error."""
    x = 1.0
    found = own_strip(np.array([x]), np.array([h]))[0]
    expected = 2 * quad(lambda t: float(strip_integral(np.array(x), np.array(t))), 0, h / 2, limit=200)[0]
    assert found == pytest.approx(expected, rel=1e-6)
    if h < 0.1:
        assert found == pytest.approx(2 * x * h * math.log(8 * x / h), rel=1e-5)


def test_a_circular_contact_is_hertzs():
    """A = B = 1 / (2 R) with R = 0.46 m and EPSILON = 0.5: the approach and the radius of the contact
    are Hertz's to 0.2 % (the strips' discretisation)."""
    radius = 0.46
    approach, loads, half_length = strips(lambda s: s ** 2 / (2 * radius), radius).solve(Q, E_STAR)
    a = (3 * Q * radius / (4 * E_STAR)) ** (1 / 3)
    assert approach == pytest.approx(a * a / radius, rel=2e-3)
    assert half_length.max() == pytest.approx(a, rel=2e-3)
    assert np.sum(loads) == pytest.approx(Q, rel=1e-9)


@pytest.mark.parametrize("lateral_radius", [0.3, 0.08, 2.0])
def test_an_elliptic_contact_is_hertzs_within_the_methods_error(lateral_radius):
    """A / B from 0.17 to 4.3: the approach within 3 % of Hertz's, the area within 7 % (the
    semi-elliptic pressure on the interpenetration region is not Hertz's ellipsoid unless A = B)."""
    radius = 0.46
    parts = strips(lambda s: s ** 2 / (2 * lateral_radius), radius)
    approach, _, _ = parts.solve(Q, E_STAR)
    a, b = hertz.hertz_ellipse(1 / (2 * radius), 1 / (2 * lateral_radius), Q)
    major, minor = max(a, b), min(a, b)
    hertz_approach = 3 * Q * ellipk(1 - (minor / major) ** 2) / (2 * math.pi * major * E_STAR)
    assert approach == pytest.approx(hertz_approach, rel=0.03)
    found = parts.parts(Q, E_STAR)
    assert found["a"][0] * found["b"][0] == pytest.approx(a * b, rel=0.07)


def test_two_dips_apart_carry_hertzs_shares():
    """Two dips D apart, of radii 0.3 and 0.1 m, both touching: at one approach d Hertz gives
    N_i = (4/3) E* sqrt(R_i) d^1.5, loads in the ratio sqrt(3) = 1.732 whatever d; their pressure
    amplitudes differ by 3 (one amplitude per wheel would be far off). Each dip's pressure also
    presses the other's surface down by about N / (pi E* D), so the ratio exceeds sqrt(3) by an
    amount that halves as D doubles: within 1.5 % at D = 120 mm."""
    def ratio(apart):
        s = np.arange(-apart, apart, 2e-5)
        gap = np.minimum((s + apart / 2) ** 2 / (2 * 0.3), (s - apart / 2) ** 2 / (2 * 0.1))
        found = WheelStrips(gap, 0 * s, 0 * s, np.where(s < 0, 0.3, 0.1), s - s[0], s, s > 0).parts(Q, E_STAR)
        return found["share"][0] / found["share"][1]

    excess = [ratio(apart) / math.sqrt(3) - 1 for apart in (0.06, 0.12)]
    assert 0 < excess[1] < 0.015
    assert excess[0] / excess[1] == pytest.approx(2, rel=0.15)


@pytest.fixture(scope="module")
def s1002():
    """S1002/UIC60 1:40 at 1435 mm, the left wheel's parts on a fine grid about the centre and about
    the flange root's onset, at 57 kN."""
    geometry = geo.contact_geometry(y_max=0.006, step=5e-6)
    side = geo._Side(geometry.wheel, geometry.rail, geometry.gauge, geometry.flange_back, geometry.radius,
                     STRIP, 0.006)
    rows = (np.abs(geometry.y) <= 4e-4) | ((geometry.y >= 4.4e-3) & (geometry.y <= 5.4e-3))
    return geometry, rows, wheel_parts(side, geometry.y[rows], geometry.roll[rows], 57e3, E_STAR)


def test_the_contact_moves_continuously_where_the_rigid_point_jumps(s1002):
    """On a 5 micrometre grid: where the rigid contact point jumps (its tangent by 0.038 about the
    centre, by 0.17 at the root), the tread's resultant tangent moves by less than 4e-4 per step and
    monotonically, and the root's share of the load by less than 0.05 per step (two Hertz points
    gave it steps of 0.27 and 0.64 about the centre, at a threshold on the hump between them)."""
    geometry, rows, parts = s1002
    y, rigid = geometry.y[rows], np.tan(geometry.angle_left[rows])
    centre = np.abs(y) <= 4e-4
    assert np.max(np.abs(np.diff(rigid[centre]))) > 0.03  # the rigid point jumps
    tread = np.tan(parts["angle"][centre, 0])
    assert np.all(np.diff(tread) > 0) and np.max(np.diff(tread)) < 4e-4
    root = ~centre
    assert np.max(np.abs(np.diff(rigid[root]))) > 0.1
    share = parts["share"][root, 1]
    assert share[0] == 0 and share[-1] == 1  # from the tread alone to the root alone
    assert np.max(np.abs(np.diff(share))) < 0.05


def test_the_parts_carry_the_load(s1002):
    """The shares add up to 1, each in [0, 1], and a part with load has its angle between the contact
    angles of the profile it covers (tread below the root's 0.2, root above it)."""
    _, _, parts = s1002
    share = parts["share"]
    assert np.allclose(share.sum(axis=1), 1.0, atol=1e-12) and np.all((share >= 0) & (share <= 1 + 1e-12))
    loaded = share > 1e-3
    tangent = np.tan(parts["angle"])
    assert np.all(tangent[loaded[:, 0], 0] < 0.2) and np.all(tangent[loaded[:, 1], 1] > 0.2)
