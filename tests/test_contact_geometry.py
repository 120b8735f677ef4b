"""Contact geometry against closed forms: a cone on a knife-edge rail, two circular arcs, S1002/UIC60.

The expectations are derived here from the rigid-body conditions of the wheelset, independently of
the sampling and minimisation of `railsim.contact.geometry`.
"""

import math

import numpy as np
import pytest
from scipy.optimize import brentq, fsolve

from railsim.contact.geometry import contact_geometry
from railsim.contact.profiles import Profile

GAUGE, FLANGE_BACK, R0 = 1.435, 1.360, 0.46
B_WHEEL = FLANGE_BACK / 2 + 0.070  # lateral position of the measuring circle in the axle frame


def cone_wheel(lam):
    """A conical wheel: dr = -lam s across the whole profile (no flange is needed on a knife edge)."""
    s = np.linspace(-0.070, 0.060, 131)
    return Profile("wheel", s, -lam * s, "cone")


def round_rail(radius, flank=1.2, edge=None):
    """A rail whose head is a circular arc of ``radius`` about s = 0 for |s| <= ``edge`` (default
    radius sin(0.9)), continued by straight flanks of slope ``flank`` down to 20 mm; top at h = 0."""
    edge = radius * math.sin(0.9) if edge is None else edge
    arc = np.linspace(-edge, edge, 181)
    h_arc = np.sqrt(radius ** 2 - arc ** 2) - radius
    h_edge = h_arc[0]
    depth = 0.020 + h_edge
    side = np.linspace(edge + 1e-4, edge + depth / flank, 40)
    s = np.concatenate((-side[::-1], arc, side))
    h = np.concatenate((h_edge - flank * (side[::-1] - edge), h_arc, h_edge - flank * (side - edge)))
    return Profile("rail", s, h, f"round R{radius * 1e3:g}")


def rail_offsets(radius, flank=1.2):
    """Track y of the rail's crown centre: the gauge point lies 14 mm below the top on the flank."""
    edge = radius * math.sin(0.9)
    h_edge = math.sqrt(radius ** 2 - edge ** 2) - radius
    if h_edge > -0.014:  # on the flank
        s_gauge = -(edge + (0.014 + h_edge) / flank)
    else:  # on the arc
        s_gauge = -math.sqrt(radius ** 2 - (radius - 0.014) ** 2)
    return GAUGE / 2 - s_gauge


def cone_on_knife_edge(y, lam, y_k, r_offset):
    """Exact Δr and roll of a cone (slope lam) on knife edges at +-y_k (the crown centres).

    A convex crown of radius Rc touches the cone where the cone offset by Rc along its normal (a
    cone of the same slope, radius r0 + Rc sqrt(1 + lam^2)) meets the crown centre: the knife-edge
    problem. With s, s' the contact positions on the left and right (offset) cones, D = s' - s and
    S = s + s', the two contact conditions per wheel give

        sin(phi) = lam D / (2 y_k),   2 b + S = 2 y_k cos(phi),
        D cos(phi) = 2 y + (2 r0' - lam S) sin(phi),

    so that Δr = lam D = 2 y_k sin(phi) exactly (phi the roll angle).
    """
    r0p = R0 + r_offset

    def residual(phi):
        d = 2 * y_k * math.sin(phi) / lam
        s_sum = 2 * y_k * math.cos(phi) - 2 * B_WHEEL
        return d * math.cos(phi) - 2 * y - (2 * r0p - lam * s_sum) * math.sin(phi)

    phi = brentq(residual, -0.1, 0.1, xtol=1e-16)
    return 2 * y_k * math.sin(phi), phi


@pytest.fixture(scope="module")
def cone():
    lam, crown = 0.05, 0.002
    geometry = contact_geometry(cone_wheel(lam), round_rail(crown), gauge=GAUGE, flange_back=FLANGE_BACK,
                                radius=R0, y_max=0.010, step=0.0005)
    return lam, crown, geometry


def test_cone_on_knife_edge_rails_gives_the_exact_rolling_radius_difference(cone):
    lam, crown, g = cone
    y_k = rail_offsets(crown)
    for y, dr, roll in zip(g.y, g.delta_r, g.roll):
        expected, phi = cone_on_knife_edge(y, lam, y_k, crown * math.sqrt(1 + lam ** 2))
        assert dr == pytest.approx(expected, abs=2e-9)
        assert roll == pytest.approx(phi, abs=1e-10)
    # To first order Δr = 2 lam y / (1 - lam r0 / y_k): the roll moves the contact toward the flange.
    inner = np.abs(g.y) > 0
    ratio = g.delta_r[inner] / (2 * lam * g.y[inner])
    assert np.allclose(ratio, 1 / (1 - lam * R0 / y_k), rtol=2e-3)


def test_cone_contact_angles_are_the_cone_angle_plus_and_minus_the_roll(cone):
    lam, _, g = cone
    assert np.allclose(g.angle_left, math.atan(lam) + g.roll, atol=1e-6)
    assert np.allclose(g.angle_right, math.atan(lam) - g.roll, atol=1e-6)
    assert not g.two_point.any() and not (g.jump_left | g.jump_right).any()


def circle_wheel(radius):
    """A wheel whose profile is a convex circular arc of ``radius`` with its lowest point at s = 0."""
    s = np.linspace(-0.070, 0.060, 261)
    return Profile("wheel", s, -(radius - np.sqrt(radius ** 2 - s ** 2)), f"arc R{radius * 1e3:g}")


def two_circles(y, r_wheel, r_rail, y_k):
    """Exact rigid contact of two convex circles per side: the centre distances equal R_w + R_r.

    The left wheel's circle has its centre at (b, -r0 + R_w) in the axle frame (the right one
    mirrored); the rails' crown centres are at (+-y_k, -R_r). Unknowns: rise z and roll phi.
    """
    def centres(z, phi):
        c, s = math.cos(phi), math.sin(phi)
        zc = -R0 + r_wheel
        left = (y + B_WHEEL * c - zc * s, z + B_WHEEL * s + zc * c)
        right = (y - B_WHEEL * c - zc * s, z - B_WHEEL * s + zc * c)
        return left, right

    def equations(v):
        left, right = centres(*v)
        return [math.hypot(left[0] - y_k, left[1] + r_rail) - (r_wheel + r_rail),
                math.hypot(right[0] + y_k, right[1] + r_rail) - (r_wheel + r_rail)]

    z, phi = fsolve(equations, [R0, 0.0], xtol=1e-12)
    left, right = centres(z, phi)
    out = {}
    for name, centre, rail_y in (("left", left, y_k), ("right", right, -y_k)):
        # The contact point lies on the line of centres, R_r from the rail's centre.
        dy, dz = centre[0] - rail_y, centre[1] + r_rail
        norm = math.hypot(dy, dz)
        point = (rail_y + r_rail * dy / norm, -r_rail + r_rail * dz / norm)
        # Rolling radius: distance of the point from the axle, perpendicular to it.
        c, s = math.cos(phi), math.sin(phi)
        out[name] = -(-(point[0] - y) * s + (point[1] - z) * c)
        out[name + "_y"] = point[0]
    out["phi"], out["z"] = phi, z
    return out


def test_two_circular_arcs_give_the_closed_form_contact_points():
    r_wheel, r_rail = 0.25, 0.08
    g = contact_geometry(circle_wheel(r_wheel), round_rail(r_rail), gauge=GAUGE, flange_back=FLANGE_BACK,
                         radius=R0, y_max=0.010, step=0.001)
    y_k = rail_offsets(r_rail)
    for k, y in enumerate(g.y):
        exact = two_circles(y, r_wheel, r_rail, y_k)
        assert g.r_left[k] == pytest.approx(exact["left"], abs=2e-9)
        assert g.r_right[k] == pytest.approx(exact["right"], abs=2e-9)
        assert g.delta_r[k] == pytest.approx(exact["left"] - exact["right"], abs=2e-9)
        assert g.roll[k] == pytest.approx(exact["phi"], abs=1e-11)
        assert g.y_contact_left[k] == pytest.approx(exact["left_y"], abs=5e-9)
        assert g.y_contact_right[k] == pytest.approx(exact["right_y"], abs=5e-9)
    # Curvatures at the points are the two radii's; B = (1/R_w + 1/R_r) / 2.
    assert np.allclose(g.curvature_wheel_left, 1 / r_wheel, rtol=1e-3)
    assert np.allclose(g.curvature_rail_right, 1 / r_rail, rtol=1e-3)
    assert np.allclose(g.b_left, 0.5 * (1 / r_wheel + 1 / r_rail), rtol=1e-3)


def test_s1002_on_uic60_is_antisymmetric_with_flange_contact_and_a_tread_flange_jump():
    g = contact_geometry("S1002", "UIC60-1:40", y_max=0.012, step=0.0001)
    # Mirror symmetry of the pair: Δr and roll odd in y, the left quantities the right ones at -y.
    assert np.allclose(g.delta_r, -g.delta_r[::-1], atol=1e-9)
    assert np.allclose(g.roll, -g.roll[::-1], atol=1e-11)
    assert np.allclose(g.angle_left, g.angle_right[::-1], atol=1e-7)
    assert np.all(g.delta_r[g.y > 0] > 0)
    # Flange contact (S1002's flange flank is at 70 degrees) within the flangeway clearance of a
    # few millimetres, and a jump of the contact point from the tread onto the flange root first.
    flange = g.y[g.angle_left > 1.0]
    assert 0.004 < flange.min() < 0.009
    assert 1.15 < g.angle_left.max() < 1.25
    assert np.any(g.jump_left[(g.y > 0.002) & (g.y < flange.min())])
    # The wheelset rises as the flange climbs the gauge corner.
    assert g.z[-1] > 0.004 and g.z[g.y == 0] == 0


def test_cone_on_knife_edges_has_one_conicity_at_every_amplitude(cone):
    """EN 15302 on the cone's own Δr: the same conicity at every amplitude, that of its Δr slope."""
    from railsim.contact.conicity import equivalent_conicity

    lam, crown, g = cone
    y_k = rail_offsets(crown)
    curve = equivalent_conicity(g.y, g.delta_r, np.arange(1, 10) * 1e-3, "integration", g.e0, g.radius)
    assert np.allclose(curve.conicity, lam / (1 - lam * R0 / y_k), rtol=2e-3)
    assert np.ptp(curve.conicity) < 1e-3 * lam


def test_tables_for_the_running_wheelset_are_plain_arrays_on_a_uniform_grid(cone):
    lam, _, g = cone
    table = g.table(wheel_load=50e3)
    assert np.allclose(np.diff(table["w"]), 0.0005)
    for name in ("delta_r", "angle_left", "angle_right", "roll", "z", "f11_left", "f22_right", "f23_left"):
        assert table[name].shape == table["w"].shape and table[name].dtype == float
    assert np.array_equal(table["delta_r"], g.delta_r)
    coarse = g.table(np.array([-0.004, 0.0, 0.00425]))
    assert coarse["delta_r"][1] == 0 and coarse["delta_r"][2] == pytest.approx(
        0.5 * (g.delta_r[g.y == 0.004][0] + g.delta_r[g.y == 0.0045][0]))
