"""Flange contact as real contact on the contact tables (issue 34, item 1): each wheel's forces at its
own contact point, the normal forces' yaw moment of a yawed wheelset, Kalker's spin coefficients.

The expected values do not come from the code under test: the contact point of a yawed wheel is found
by a direct search of the gap between the yawed wheel's surface of revolution and the prismatic rail
(three-dimensional, in this file); the lever arms from the measuring circle's position on the axle
(70 mm from the flange back, EN 13715) and the contact point's place on the wheel; the spin coefficient
from Hertz's circle (Johnson, Contact Mechanics, 1985, eq. 4.22) and Kalker's table (C23 = 1.47 for
a = b, nu = 0.25).
"""

import math

import numpy as np
import pytest
import sympy

import railsim
from railsim.contact import geometry as geo
from railsim.contact.geometry import contact_geometry
from railsim.contact.profiles import Profile
from railsim.contact.tables import from_geometry
from railsim.model.functions import ContactFlag, ContactTable
from railsim.model.wheel_rail import SATURATION_SUFFIXES, TABLE_NAMES, table_wheelset_forces
from tests.test_contact_geometry import round_rail

Q, R0 = 51250.0, 0.46


@pytest.fixture(scope="module")
def flange():
    """S1002 on UIC60 1:40 at 1435 mm, tables with constant creep coefficients: each wheel's point is
    then the rigid geometry's contact point (`contact_points` without a wheel load), whose yawed
    position this file finds by its own search (with a wheel load the points are the resultants of
    the semi-Hertzian patches, tests/test_semi_hertz.py)."""
    geometry = contact_geometry(y_max=0.012, step=5e-4)
    return geometry, from_geometry(geometry, creep=(1e7, 1e7))


def yawed_contact_x(side, y, roll, psi, thetas=np.linspace(-0.01, 0.01, 2001)):
    """x [m] of the left wheel's contact point at shift y, roll and yaw psi: the lowest vertical gap
    between the wheel's samples, turned about the axle by theta, and the rail, with a parabola through
    the best angle's neighbours."""
    Y, R = side.Y, -side.Z
    best = []
    for theta in thetas:
        x, z = R * math.sin(theta), -R * math.cos(theta)
        y_rolled, z_rolled = Y * math.cos(roll) - z * math.sin(roll), Y * math.sin(roll) + z * math.cos(roll)
        x_track = x * math.cos(psi) - y_rolled * math.sin(psi)
        y_track = x * math.sin(psi) + y_rolled * math.cos(psi) + y
        gap = z_rolled - side.rail_height(y_track)
        k = int(np.argmin(gap))
        best.append((gap[k], x_track[k]))
    best = np.array(best)
    j = int(np.argmin(best[:, 0]))
    below, at, above = best[j - 1:j + 2, 0]
    offset = 0.5 * (below - above) / (below - 2 * at + above)
    return float(np.interp(j + offset, np.arange(len(thetas)), best[:, 1]))


def normal_yaw_moment(tables, i, psi):
    """The tables' Q_psi at node i, yaw psi, at rest in yaw and lateral rate, with the creep forces'
    saturation factors 0: the normal forces' yaw moment alone [N m]."""
    t, v = sympy.symbols("t v", positive=True)
    y, yaw = sympy.Function("y")(t), sympy.Function("psi")(t)
    p = {name: sympy.Symbol(name) for name in ("r0", "Q", "I_oy", "gyro_lateral", "mu", "polach")}
    _, Q_psi = table_wheelset_forces(y, yaw, 0, v, p, t, *(0,) * len(SATURATION_SUFFIXES))
    Q_psi = Q_psi.subs({y.diff(t): 0, yaw.diff(t): 0})
    block = tables.block()
    n = tables.w.size

    def node(k, order, w):
        return sympy.Float(block[3 + 2 * n * int(k) + int(order) * n + i])

    Q_psi = Q_psi.replace(ContactFlag, lambda column, w: 1)  # every point evaluated
    numbers = Q_psi.replace(ContactTable, node).subs({y: tables.w[i], yaw: psi, v: 50.0, p["r0"]: R0, p["Q"]: Q,
                                                       p["I_oy"]: 0, p["gyro_lateral"]: 0})
    return float(numbers)


@pytest.mark.parametrize("shift", [7e-3, 10e-3])
def test_the_normal_forces_yaw_moment_is_their_lateral_forces_at_the_yawed_contact_points(flange, shift):
    """On the flange (S1002, 1435 mm: tan(delta) 1.83 at 7 mm, 1.03 at 10 mm) and yawed by 2 mrad,
    each wheel's normal force, lateral component -+Q tan(delta), acts where the yawed wheel touches its
    rail: the moment about the wheelset centre is the sum of x_c (-+Q tan(delta)) with x_c from the
    three-dimensional gap search (the right wheel is the left one mirrored: shift, roll and yaw
    negated), to 0.5 % (the search resolves x_c to 1e-3 of r tan(delta) psi). Where r tan(delta)
    exceeds the lever arm (tan(delta) > l / r = 1.48) it restores the yaw (the sign of -psi); below,
    it is what remains of the knife-edge term Q psi sum(l tan(delta)) the tables had before."""
    geometry, tables = flange
    i = int(np.argmin(np.abs(tables.w - shift)))
    side = geo._Side(geometry.wheel, geometry.rail, geometry.gauge, geometry.flange_back, geometry.radius, 2e-5,
                     0.012)
    psi = 2e-3
    x_left = yawed_contact_x(side, geometry.y[i], geometry.roll[i], psi)
    x_right = yawed_contact_x(side, -geometry.y[i], -geometry.roll[i], -psi)
    tan_left, tan_right = math.tan(geometry.angle_left[i]), math.tan(geometry.angle_right[i])
    expected = -Q * x_left * tan_left + Q * x_right * tan_right
    found = normal_yaw_moment(tables, i, psi)
    assert found == pytest.approx(expected, rel=5e-3)
    knife_edge = Q * psi * (tables.values["lever_left"][i] * tan_left + tables.values["lever_right"][i] * tan_right)
    if tan_left > 1.5:
        assert found < 0 < knife_edge
    else:
        assert 0 < found < 0.4 * knife_edge


def test_the_yaw_moment_at_the_centre_is_the_cones_with_the_contact_point_shift(flange):
    """Centred and yawed: with tan(delta) = 0.0243 on both treads, lever arms e0 = 753.25 mm and radius
    r, the moment is 2 Q psi tan(delta) (e0 - r tan(delta)): Eq. 14's destabilising e Q lam psi
    (doubled, docs/model.md) less the contact points' shift r tan(delta) psi, 1.5 % of it here."""
    geometry, tables = flange
    i = int(np.argmin(np.abs(tables.w)))
    tan = math.tan(geometry.angle_left[i])
    assert tan == pytest.approx(0.02429, abs=1e-5)
    psi = 1e-3
    expected = 2 * Q * psi * tan * (0.75325 - geometry.r_left[i] * tan)
    assert normal_yaw_moment(tables, i, psi) == pytest.approx(expected, rel=1e-4)


def test_the_lever_arms_are_the_contact_points_places_on_the_rolled_axle(flange):
    """Each wheel's lever arm is its contact point's lateral distance in the track from the wheelset
    centre: the measuring circle lies flange_back/2 + 70 mm along the axle (EN 13715), the contact point
    s from it (positive to the field side), and the roll phi turns the point at radius r by r sin(phi):
    l = (flange_back/2 + 0.070 + s) cos(phi) +- r sin(phi). Centred, both are e0 = 753.25 mm
    (`railsim contact-geometry`: the contact points 1506.51 mm apart)."""
    geometry, tables = flange
    base = geometry.flange_back / 2 + 0.070
    roll = geometry.roll
    left = (base + geometry.wheel_left) * np.cos(roll) + geometry.r_left * np.sin(roll)
    right = (base + geometry.wheel_right) * np.cos(roll) - geometry.r_right * np.sin(roll)
    np.testing.assert_allclose(tables.values["lever_left"], left, atol=2e-6)
    np.testing.assert_allclose(tables.values["lever_right"], right, atol=2e-6)
    centre = int(np.argmin(np.abs(tables.w)))
    assert tables.values["lever_left"][centre] == pytest.approx(0.75325, abs=1e-5)
    assert TABLE_NAMES.index("lever_left") > TABLE_NAMES.index("f_longitudinal_right")  # appended: old order kept


def test_the_spin_coefficient_is_kalkers_on_a_hertz_circle():
    """A cylindrical wheel of radius 0.46 m on a rail crowned at 0.46 m touches on a circle (A = B =
    1 / (2 r)): Hertz gives a^3 = 3 N r / (4 E*), 1/E* = 2 (1 - nu^2) / E, and Kalker's table C23 = 1.47
    and C22 = 3.67 at a = b and nu = 0.25; so f_spin = G a^3 C23 and f_lateral = G a^2 C22 with
    G = E / (2 (1 + nu)), at the centred wheelset (contact angle 0, N = Q), to 0.5 % (the table's
    three digits). The spin-moment coefficient is G a^4 C33 with C33 = 1.176 (railsim's own column,
    hertz module) for the circle."""
    young, nu = 2.1e11, 0.25
    wheel = Profile("wheel", np.linspace(-0.070, 0.060, 131), np.zeros(131), "cylinder")
    geometry = contact_geometry(wheel, round_rail(R0, edge=0.03), radius=R0, y_max=1e-3, step=5e-4)
    tables = from_geometry(geometry, wheel_load=Q, young=young, poisson=nu, spin=True)
    centre = int(np.argmin(np.abs(tables.w)))
    assert tables.values["tan_left"][centre] == pytest.approx(0.0, abs=1e-6)
    e_star = young / (2 * (1 - nu ** 2))
    a_cubed = 3 * Q * R0 / (4 * e_star)
    shear = young / (2 * (1 + nu))
    for side in ("left", "right"):
        assert tables.values[f"f_spin_{side}"][centre] == pytest.approx(shear * a_cubed * 1.47, rel=5e-3)
        assert tables.values[f"f_lateral_{side}"][centre] == pytest.approx(shear * a_cubed ** (2 / 3) * 3.67,
                                                                           rel=5e-3)
        assert tables.values[f"f_spin_moment_{side}"][centre] == pytest.approx(
            shear * a_cubed ** (4 / 3) * 1.1764, rel=5e-3)
    # Spin is off unless asked for (the paper's case without spin), and tables made again keep the choice:
    # at twice the load the circle's a^3 doubles, and so does f_spin (to the 0.1 mm strips' resolution).
    default = from_geometry(geometry, wheel_load=Q, young=young, poisson=nu)
    assert not np.any(default.values["f_spin_left"]) and not np.any(default.values["f_spin_moment_left"])
    heavier = tables.rebuilt(wheel_load=2 * Q)
    assert heavier.values["f_spin_left"][centre] == pytest.approx(2 * tables.values["f_spin_left"][centre], rel=1e-3)


@pytest.mark.slow
def test_the_wheelsets_at_1440_mm_stay_in_range_in_the_brute_force_run_without_spin():
    """The brute-force run of the nonlinear critical speed at 1440 mm gauge from 243.3 km/h (every
    wheelset started 5 mm off centre) left the model's range at t = 2.86 s while the tables' yaw moment
    was the knife edge's e Q psi (tan d_L + tan d_R): the trailing wheelsets yawed to 50 and 77 mrad on
    their flanges. With each wheel's lever arm and the yawed contact points' moment (the default
    tables, without spin: with Kalker's spin the flange's spin, sin(gamma) / r0 = 2 1/m, takes the
    whole adhesion under the saturation law and the run still leaves the range, docs/model.md), it
    runs 4 s with every body's yaw below 20 mrad."""
    from railsim.cycles.nonlinear import start_offset, wheelset_lateral_names

    table1 = railsim.load_parameter_set()
    params = table1.with_contact(from_geometry(contact_geometry(gauge=1.440), wheel_load=table1["Q"]))
    initial = dict.fromkeys(wheelset_lateral_names(params.vehicle), start_offset(params))
    assert start_offset(params) == pytest.approx(5e-3)
    run = railsim.simulate(params, railsim.SimulationOptions(speed=railsim.kmh_to_ms(243.3), duration=4.0,
                                                             initial=initial))
    assert run.success, run.message
    history = run.to_xarray()
    yaws = [name for name in history.data_vars if name.startswith("psi_") and not name.endswith(("_d", "_dd"))]
    assert len(yaws) == 7  # the car body, two bogies, four wheelsets
    assert max(float(np.abs(history[name]).max()) for name in yaws) < 0.02
