"""The creep forces' vertical balance on the contact tables, flange climb against Nadal, and each
wheel's two contact points, its tread's and its flange's (issue 34, item 1).

The expected values do not come from the code under test:

- flange climb against Nadal's limit, (tan(delta) - mu) / (1 + mu tan(delta)), with the contact angle
  from the S1002 profile's steepest flange slope; at small angles of attack against the same balance
  with the lateral share of the saturated creep force, mu c_y, c_y = F_2 / |F| of Kalker's linear
  forces at the flange point, derived by hand below;
- each wheel's forces against the equations of docs/model.md written out here in numpy;
- on a Hertzian tread (one patch) the tread point's coefficients against Kalker's on Hertz's ellipse
  (`railsim.contact.hertz`), within the semi-Hertzian method's own error (tests/test_semi_hertz.py).
"""

import math

import numpy as np
import pytest
from scipy.interpolate import PchipInterpolator

import railsim
from railsim.contact import hertz
from railsim.contact.geometry import contact_geometry
from railsim.contact.tables import contact_points, from_geometry
from railsim.layout import generated

Q, R0, MU = 51250.0, 0.46, 0.3


@pytest.fixture(scope="module")
def wheelset():
    """The wheelset on S1002/UIC60 1:40 at 1435 mm, Hertz-Kalker tables at Q, with its generated contact
    kernel, and the geometry."""
    geometry = contact_geometry(y_max=0.012, step=5e-5)
    params = railsim.load_parameter_set("wheelset").with_contact(from_geometry(geometry, wheel_load=Q))
    assert params["Q"] == Q and params["r0"] == R0 and params["mu"] == MU
    return params, geometry


def contact_at(params, w, psi, w_rate=0.0, psi_rate=0.0, speed=30.0):
    """The generated ``CONTACT_OUTPUTS`` of the wheelset at y = w, yaw psi and the rates, by name."""
    model = generated(params.vehicle)
    x = np.zeros(model.N_STATES)
    n = model.N_COORDINATES
    x[[0, 1, n, n + 1]] = w, psi, w_rate, psi_rate
    out = np.empty((model.N_WHEELSETS, len(model.CONTACT_OUTPUTS)))
    model.wheel_rail_contact(x, speed, params.vector(), np.zeros(model.N_INPUTS), out)
    return dict(zip(model.CONTACT_OUTPUTS, out[0]))


def nadal(tan, mu):
    return (tan - mu) / (1 + mu * tan)


def climb(params, psi, shifts=np.arange(5.5e-3, 7.5e-3, 5e-6)):
    """Push the wheelset at yaw psi (its angle of attack) to the left by a growing force H = -sum_y,
    at rest: it climbs where H peaks. Returns (w [m], Y/Q of the left wheel there, its tan(delta))."""
    rows = [contact_at(params, w, psi) for w in shifts]
    k = int(np.argmax([-row["sum_y"] for row in rows]))
    assert 0 < k < len(shifts) - 1  # a peak inside the range, not at its end
    values = params.contact.values
    assert float(PchipInterpolator(params.contact.w, values["share_second_left"])(shifts[k])) > 0.99  # the flange alone
    tan = float(PchipInterpolator(params.contact.w, values["tan_second_left"])(shifts[k]))
    return shifts[k], -rows[k]["lateral_left"] / params["Q"], tan


def steepest_flange_angle(geometry, w):
    """The S1002 flange's steepest slope on the wheel plus the wheelset's roll at w [rad]."""
    wheel = geometry.wheel.sample(2e-5)
    flange = wheel.lateral < -0.02
    return float(np.max(np.arctan(-wheel.slope[flange])) + np.interp(w, geometry.y, geometry.roll))


@pytest.mark.parametrize("polach", [0.0, 1.0])
def test_flange_climb_at_a_large_angle_of_attack_is_nadals(wheelset, polach):
    """At 20 mrad the flange's creep force saturates almost along the lateral direction, and the wheel
    climbs where the flange is steepest (70.1 deg with the roll) at Y/Q within 10 % of Nadal's limit
    for that angle and mu = 0.3 (1.348), above it (Nadal is the lower bound: part of the adhesion goes
    to the longitudinal creepage): 1.43, with either saturation law. The one-point tables without the
    vertical balance climbed at tan(delta) - mu = 2.47."""
    params, geometry = wheelset
    params = params.with_values(polach=polach)
    w, y_over_q, tan = climb(params, 0.020)
    assert math.atan(tan) == pytest.approx(steepest_flange_angle(geometry, w), abs=2e-3)
    limit = nadal(tan, MU)
    assert limit == pytest.approx(1.348, abs=2e-3)
    assert limit < y_over_q < 1.10 * limit
    assert y_over_q < 0.7 * (tan - MU)


def test_flange_climb_at_small_angles_of_attack_is_above_nadal(wheelset):
    """At 2 to 10 mrad the flange's longitudinal creepage (r_L - r_c) / r0 = 0.035 takes most of the
    saturated force mu N, whose lateral share is c_y = f_y eta / |(f_x xi_x, f_y eta)|, eta =
    psi / cos(delta): the wheel climbs at the balance (tan(delta) - mu c_y) / (1 + mu c_y tan(delta)),
    to 1.5 %, above Nadal's limit by more the smaller the angle (Nadal is conservative there)."""
    params, _ = wheelset
    tables = params.contact
    ratios = []
    for psi in (0.002, 0.005, 0.010):
        w, y_over_q, tan = climb(params, psi)
        value = {name: float(PchipInterpolator(tables.w, tables.values[f"{name}_second_left"])(w))
                 for name in ("r", "f_lateral", "f_longitudinal")}
        cos = 1 / math.sqrt(1 + tan ** 2)
        lateral, longitudinal = value["f_lateral"] * psi / cos, value["f_longitudinal"] * value["r"] / R0
        assert math.hypot(lateral, longitudinal) * cos / (MU * Q) > 3  # saturated: |F| = mu N
        share = lateral / math.hypot(lateral, longitudinal)
        assert y_over_q == pytest.approx(nadal(tan, MU * share), rel=0.015)
        ratios.append(y_over_q / nadal(tan, MU))
    assert ratios[0] > ratios[1] > ratios[2] > 1.10


def point_oracle(tables, w, psi, w_rate, psi_rate, speed):
    """Each wheel's (F_x, lateral force in the track, wear number) of docs/model.md's equations [N],
    summed over its two points (the wear number |F_x xi_x| + |F_2 eta| in each point's plane): each
    point at its share sigma of the load (the first 1 - sigma_2), Kalker's linear forces on its own
    coefficients, saturated on their resultant (Shen-Hedrick-Elkins) at its normal
    force sigma Q / cos(delta), then scaled by rho = sigma Q / (sigma Q + s F_2 sin(delta)) (no spin:
    the default tables). A second point without load (sigma_2 = 0) adds nothing."""
    def at(name, order=0):
        curve = PchipInterpolator(tables.w, tables.values[name])
        return float(curve.derivative(order)(w) if order else curve(w))

    xi_y = (1 + R0 * at("roll", 1)) * w_rate / speed - psi
    out = {}
    for side, s in (("left", 1), ("right", -1)):
        second = at(f"share_second_{side}")
        out[side] = np.zeros(3)
        for point, share in (("", 1 - second), ("_second", second)):
            if share <= 0:
                continue
            tan = at(f"tan{point}_{side}")
            cos = 1 / math.sqrt(1 + tan ** 2)
            xi_x = s * at(f"r{point}_{side}") / R0 + at(f"lever{point}_{side}") * psi_rate / speed
            F_x, F_2 = s * at(f"f_longitudinal{point}_{side}") * xi_x, -at(f"f_lateral{point}_{side}") * xi_y / cos
            u = math.hypot(F_x, F_2) * cos / (MU * share * Q)
            eps = 1 - u / 3 + u ** 2 / 27 if u < 3 else 1 / u
            rho = share * Q / (share * Q + s * eps * F_2 * tan * cos)
            wear = abs(rho * eps * F_x * xi_x) + abs(rho * eps * F_2 * xi_y / cos)
            out[side] += rho * eps * F_x, rho * (-s * share * Q * tan + eps * F_2 * cos), wear
    return out


@pytest.mark.parametrize("w", [0.0, 2.0e-3, 3.0123e-3, -2.5e-3, 4.8e-3, 6.8e-3])
def test_each_wheel_sums_its_points_balanced(wheelset, w):
    """On the treads, at the centre (one merged patch), at 4.8 mm (tread and flange root at once) and on
    the flange (6.8 mm) each wheel's forces are the sums over its points of docs/model.md's equations,
    each point saturated and balanced on its own share of the load, and its wear number the sum of
    its points', to 1e-9."""
    params, _ = wheelset
    tables = params.contact
    state = dict(psi=1.5e-3, w_rate=0.02, psi_rate=-0.01, speed=30.0)
    found = contact_at(params, w, **state)
    expected = point_oracle(tables, w, **state)
    for side in ("left", "right"):
        assert found[f"force_x_{side}"] == pytest.approx(expected[side][0], rel=1e-9, abs=1e-6)
        assert found[f"lateral_{side}"] == pytest.approx(expected[side][1], rel=1e-9, abs=1e-6)
        assert found[f"wear_{side}"] == pytest.approx(expected[side][2], rel=1e-9, abs=1e-9)
    if w == 4.8e-3:
        assert 0.05 < np.interp(w, tables.w, tables.values["share_second_left"]) < 0.95  # the case is two points


@pytest.fixture(scope="module")
def points():
    """S1002 on UIC60 1:40 at 1435 mm and each wheel's two points at Table 1's wheel load."""
    geometry = contact_geometry(y_max=0.012, step=5e-5)
    return geometry, contact_points(geometry, Q, hertz.YOUNG, hertz.POISSON)


def test_a_hertzian_tread_has_hertzs_coefficients(points):
    """At 2 to 3 mm the left wheel touches at one Hertzian patch on its tread: the tread point carries
    the whole load, at the rigid contact point's angle to 0.005 in tan, and its Kalker coefficients
    are those on Hertz's ellipse at the normal force Q / cos(delta) within the method's 7 % on the
    area (f22, f11 scale as a b)."""
    geometry, found = points
    rows = (geometry.y >= 2e-3) & (geometry.y <= 3e-3)
    tread = found["left"][""]
    np.testing.assert_allclose(tread["share"][rows], 1.0, rtol=1e-12)
    np.testing.assert_allclose(np.tan(tread["angle"][rows]), np.tan(geometry.angle_left[rows]), atol=5e-3)
    whole = hertz.contact_creep_table(geometry, Q)
    for name in ("f11", "f22"):
        np.testing.assert_allclose(tread["creep"][name][rows], whole[f"{name}_left"][rows], rtol=0.07)


def test_each_wheel_has_a_tread_and_a_flange_point(points):
    """The shares add up to the load; the flange point carries none at the centre, all of it on the
    flange (6.8 mm: the rigid contact angle 60-70 deg, its own resultant's within 1 deg), and the
    mirrored right wheel has the left one's shares at -y."""
    geometry, found = points
    left = found["left"]
    np.testing.assert_allclose(left[""]["share"] + left["_second"]["share"], 1.0, atol=1e-12)
    centre, flange = int(np.argmin(np.abs(geometry.y))), int(np.argmin(np.abs(geometry.y - 6.8e-3)))
    assert left["_second"]["share"][centre] == 0 and left["_second"]["share"][flange] == 1
    assert math.degrees(left["_second"]["angle"][flange]) == pytest.approx(math.degrees(geometry.angle_left[flange]),
                                                                          abs=1.0)
    np.testing.assert_allclose(found["right"]["_second"]["share"], left["_second"]["share"][::-1], atol=1e-9)
    unloaded = left["_second"]["share"] == 0
    assert np.all(left["_second"]["creep"]["f22"][unloaded] == 0)
