"""The quasi-static equilibrium in a circle (railsim.curving.steady) against closed forms."""

import numpy as np
import pytest

from railsim.curving.steady import NoEquilibrium, steady_curving
from railsim.errors import RailsimInputError
from railsim import vehicles
from railsim.parameters import load_parameter_set

G = 9.81  # [m/s^2], docs/model.md


@pytest.mark.parametrize("radius", [600.0, -2000.0])
def test_a_free_wheelset_at_the_balance_speed_rolls_purely(radius):
    # Pure rolling (docs/model.md, "Curves"): lam y / r0 + e kappa = 0, y = -e r0 kappa / lam, outward
    # in either direction, on the nonlinear model (saturation is exact at zero creep). The
    # gravitational stiffness asks a lateral creep force 2 f11 psi = Q lam y / e: psi ~ 2e-6 rad,
    # hence atol 1e-5 rad on the angle of attack; rel 1e-4 on y for the same reason.
    params = load_parameter_set("wheelset").with_values(k_wy=0.0, k_wpsi=0.0, gyro_lateral=0.0)
    cant = 0.1
    speed = np.sqrt(G * cant / 1.5 * abs(radius))  # balance: v^2 / R = g cant / gauge
    result = steady_curving(params, radius, speed, cant=cant)
    expected = -params["e"] * params["r0"] / (params["lam"] * radius)
    assert result.lateral[0] == pytest.approx(expected, rel=1e-4)
    assert abs(result.attack_angle[0]) < 1e-5
    assert result.cant_deficiency == pytest.approx(0.0, abs=1e-12)  # by the choice of speed


def test_a_curve_to_the_right_mirrors_one_to_the_left():
    # The lateral model is odd (docs/model.md): the equilibrium in the mirrored curve is -q, and
    # the angles of attack (signed toward the outer rail) are the same. rtol 1e-9: two Newton
    # solutions to 1e-12 of the residual.
    params = load_parameter_set()
    left = steady_curving(params, 600.0, 100 / 3.6, cant=0.1)
    right = steady_curving(params, -600.0, 100 / 3.6, cant=0.1)
    np.testing.assert_allclose(right.q, -left.q, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(right.attack_angle, left.attack_angle, rtol=1e-9)
    # The left and right wheels trade places: Y (outward) and Q swap sides.
    np.testing.assert_allclose(right.lateral_forces, left.lateral_forces[:, ::-1], rtol=1e-9)
    np.testing.assert_allclose(right.wheel_loads, left.wheel_loads[:, ::-1], rtol=1e-9)
    # Above the balance speed every wheelset moves outward (y < 0 in a curve to the left).
    assert np.all(left.lateral < 0)


def test_the_carbody_sits_inside_by_the_chord_at_the_balance_speed():
    # At the balance speed there is no net lateral force (docs/model.md); with the wheelsets at
    # their small pure-rolling offsets the carbody's ends hang over the bogie centres, so the
    # carbody's centre is inside the track there by about the chord's sagitta l^2 / (2 R)
    # (61.6 mm for Table 1's l = 8.6 m at R = 600 m). rel 5e-2: the bogies' own offsets (2.5 mm
    # outward) shift it.
    params = load_parameter_set()
    radius, cant = 600.0, 0.1
    speed = np.sqrt(G * cant / 1.5 * radius)
    result = steady_curving(params, radius, speed, cant=cant)
    y_c = result.q[result.coordinates.index("y_c")]
    assert y_c == pytest.approx(params["l"] ** 2 / (2 * radius), rel=5e-2)


@pytest.mark.parametrize("kwargs, match", [
    (dict(radius=30.0, speed=20.0), "radius 30 m: expected |radius| >= 50"),
    (dict(radius=600.0, speed=0.0), "speed = 0"),
    (dict(radius=600.0, speed=float("nan")), "speed = nan"),
    (dict(radius=600.0, speed=20.0, cant=0.3), "cant 300 mm: expected 0 to 200 mm"),
])
def test_bad_input_is_refused(kwargs, match):
    with pytest.raises(RailsimInputError, match=match):
        steady_curving(load_parameter_set(), **kwargs)


def test_an_equilibrium_beyond_the_models_range_is_no_answer():
    # A soft flange (k_fl = 1e5 N/m) cannot hold a free wheelset 200 km/h through an uncanted
    # 50 m curve (m v^2 / R = 87 kN): it would sit metres out. NoEquilibrium, not a last iterate.
    params = load_parameter_set("wheelset").with_values(k_wy=0.0, k_wpsi=0.0, k_fl=1e5)
    with pytest.raises(NoEquilibrium, match="no equilibrium at radius 50 m, 200 km/h"):
        steady_curving(params, 50.0, 200 / 3.6)


@pytest.mark.parametrize("radius", [1500.0, 3000.0])
def test_a_rigid_bogie_curves_as_the_closed_form_says(radius):
    # A free bogie (no secondary springs) with a very stiff primary suspension is a rigid bogie:
    # wheelsets at x = +-a, y_i = y + x_i psi_b, yaw from their own tangent psi_b - x_i kappa. With
    # Eq. 14's linear creep (f11 = f33 = f, no spin), at the balance speed, the lateral balance
    # sum 2 f (psi_b - x_i kappa) = 0 gives psi_b = 0, and the yaw balance about the bogie centre,
    # sum [-2 f e (lam y_i / r0 + e kappa) + x_i 2 f (psi_b - x_i kappa)] = 0, gives
    #     y = -r0 kappa (e^2 + a^2) / (lam e),   attack angle of the leading wheelset a kappa
    # (Wickens; Boocock 1969). The gravitational stiffness Q lam / e, left out above, is 0.3 % of
    # the creep force here: rel 1e-2. The primary's 1e10 N/m leaves 1e-6 of its deflections.
    params = load_parameter_set("bogie").with_values(k_cy=0.0, k_cx=0.0, k_oy=1e10, k_ox=1e10,
                                                     gyro_lateral=0.0)
    cant = 0.06
    speed = np.sqrt(G * cant / 1.5 * radius)
    result = steady_curving(params, radius, speed, cant=cant)
    e, r0, lam, a, kappa = params["e"], params["r0"], params["lam"], params["a"], 1 / radius
    y = -r0 * kappa * (e**2 + a**2) / (lam * e)
    np.testing.assert_allclose(result.lateral, [y, y], rtol=1e-2)
    assert result.attack_angle[0] == pytest.approx(a * kappa, rel=1e-2)
    assert result.attack_angle[1] == pytest.approx(-a * kappa, rel=1e-2)


@pytest.mark.parametrize("speed_kmh", [80.0, 120.0])
def test_the_rails_hold_the_whole_cant_deficiency(speed_kmh):
    # In equilibrium the rails' lateral forces on the wheelsets carry the whole vehicle's cant
    # deficiency force: sum_i sum_y_i = (m_c + 2 m_b + 4 m_o)(v^2 / R - g cant / gauge), outward
    # positive (docs/model.md, "Curves"; every internal force cancels). rtol 1e-8: Newton's residual.
    params = load_parameter_set()
    result = steady_curving(params, 800.0, speed_kmh / 3.6, cant=0.08)
    total = params["m_c"] + 2 * params["m_b"] + 4 * params["m_o"]
    v = speed_kmh / 3.6
    assert np.sum(result.sum_y) == pytest.approx(total * (v**2 / 800.0 - G * 0.08 / 1.5), rel=1e-8)


@pytest.mark.parametrize("radius, speed_kmh, cant", [(600.0, 100.0, 0.1), (-1200.0, 140.0, 0.05)])
def test_the_wheel_loads_carry_the_moment_of_the_cant_deficiency(radius, speed_kmh, cant):
    # The whole car's roll balance about the rails (every internal force cancels): the outer
    # wheels gain what the inner ones lose, sum_i (Q_out - Q_in) e = a sum_b m_b H_b, a = v^2 / |R|
    # - g cant / gauge, with each body's centre of mass H_b above the rails by Table 1's heights:
    # wheelsets r0, bogies r0 + h_ob (the primary's lateral springs at the axles), the carbody
    # r0 + h_ob + h_cb + h_cc. The axle loads stay 2 Q. rtol 1e-8: Newton's residual.
    params = load_parameter_set()
    result = steady_curving(params, radius, speed_kmh / 3.6, cant=cant)
    r0, bogie = params["r0"], params["r0"] + params["h_ob"]
    moment = (speed_kmh**2 / 3.6**2 / abs(radius) - G * cant / 1.5) * (
        4 * params["m_o"] * r0 + 2 * params["m_b"] * bogie + params["m_c"] * (bogie + params["h_cb"] + params["h_cc"]))
    outer, inner = (1, 0) if radius > 0 else (0, 1)
    transfer = result.wheel_loads[:, outer] - result.wheel_loads[:, inner]
    assert np.sum(transfer) * params["e"] == pytest.approx(moment, rel=1e-8)
    assert np.all(transfer > 0)  # above the balance speed every outer wheel is the loaded one
    np.testing.assert_allclose(np.sum(result.wheel_loads, axis=1), 2 * params["Q"], rtol=1e-12)
    lateral = result.lateral_forces  # outward on each rail: sum Y toward the outer rail is Y_out - Y_in
    np.testing.assert_allclose(lateral[:, outer] - lateral[:, inner], result.sum_y, rtol=1e-9)


def test_a_purely_rolling_coned_wheelset_spreads_the_rails_by_its_cone_angle():
    # Rolling purely there are no creep forces to speak of (below), so each wheel's Y is its normal
    # force's lateral component, Q tan(delta) outward on either rail, tan(delta) = lam on a cone:
    # Y/Q = lam on both wheels. rel 1e-2: the cone's contact angles change by lam w / (2 e) with the
    # offset w = e r0 / (lam R) (0.2 % here).
    params = load_parameter_set("wheelset").with_values(k_wy=0.0, k_wpsi=0.0, gyro_lateral=0.0)
    speed = np.sqrt(G * 0.1 / 1.5 * 1500.0)
    result = steady_curving(params, 1500.0, speed, cant=0.1)
    np.testing.assert_allclose(result.y_over_q, [[params["lam"], params["lam"]]], rtol=1e-2)


def test_a_purely_rolling_wheelset_has_no_creep_and_does_not_wear():
    # At pure rolling (see above) every creepage is 0 but the tiny lateral one that holds the
    # gravitational stiffness (2 f11 psi = Q lam y / e, about 20 N here): the longitudinal creep
    # forces vanish to 1e-6 of mu Q, and T gamma, of order F^2 / f, is below 1e-4 N.
    params = load_parameter_set("wheelset").with_values(k_wy=0.0, k_wpsi=0.0, gyro_lateral=0.0)
    speed = np.sqrt(G * 0.1 / 1.5 * 1500.0)
    result = steady_curving(params, 1500.0, speed, cant=0.1)
    assert np.max(np.abs(result.creep_forces[:, :2])) < 1e-6 * params["mu"] * params["Q"]
    assert np.max(result.t_gamma) < 1e-4


@pytest.mark.slow  # compiles the wheelset's contact-table form
@pytest.mark.parametrize("radius", [20000.0, 5000.0])
def test_a_free_wheelset_on_real_profiles_rolls_where_its_radius_difference_says(radius):
    # Pure rolling on the tables (docs/model.md, "Curves"): each wheel's longitudinal creepage
    # +-r_side / r0 + l_side kappa is 0 with its own lever arm l (docs/model.md, "The equations"), so
    # r_right(y) - r_left(y) = (l_left(y) + l_right(y)) r0 kappa for the tables' own radii and lever
    # arms, read here from the tables with scipy's PCHIP (the tables' interpolant). rel 1e-2: the two
    # wheels' creep coefficients differ (f_L / f_R = 0.94-0.98 here), their radii do not sum to 2 r0 and
    # the spin's yaw moments add a little, which shifts the yaw balance off the plain difference by
    # under 1 % (0.7 % and 0.5 % measured).
    from scipy.interpolate import PchipInterpolator

    from railsim.contact.geometry import contact_geometry
    from railsim.contact.tables import from_geometry

    params = load_parameter_set("wheelset").with_values(k_wy=0.0, k_wpsi=0.0, gyro_lateral=0.0)
    params = params.with_contact(from_geometry(contact_geometry(), wheel_load=params["Q"]))
    speed = np.sqrt(G * 0.05 / 1.5 * radius)
    y = steady_curving(params, radius, speed, cant=0.05).lateral[0]
    tables = params.contact
    difference = (PchipInterpolator(tables.w, tables.values["r_right"])(y)
                  - PchipInterpolator(tables.w, tables.values["r_left"])(y))
    levers = (PchipInterpolator(tables.w, tables.values["lever_left"])(y)
              + PchipInterpolator(tables.w, tables.values["lever_right"])(y))
    assert difference == pytest.approx(levers * params["r0"] / radius, rel=1e-2)


# On the tables it compiles the car's contact-table kernels: the full suite.
@pytest.mark.parametrize("contact", [False, pytest.param(True, marks=pytest.mark.slow)])
def test_a_sweep_continued_point_to_point_finds_the_same_equilibria(contact):
    # Continuation (each point started from the last) and the homotopy from straight track solve the
    # same equations to the same tolerance: the same equilibria to Newton's accuracy (atol 1e-10 m, rad),
    # in fewer iterations.
    params = load_parameter_set()
    if contact:
        from railsim.contact.geometry import contact_geometry
        from railsim.contact.tables import from_geometry

        params = params.with_contact(from_geometry(contact_geometry(), wheel_load=params["Q"]))
    radii = np.linspace(300.0, 3000.0, 6)
    cold = [steady_curving(params, r, 100 / 3.6, cant=0.1) for r in radii]
    warm = [steady_curving(params, radii[0], 100 / 3.6, cant=0.1)]
    for r in radii[1:]:
        warm.append(steady_curving(params, r, 100 / 3.6, cant=0.1, start=warm[-1]))
    for a, b in zip(cold, warm):
        np.testing.assert_allclose(b.q, a.q, atol=1e-10)
    assert sum(p.iterations for p in warm) < sum(p.iterations for p in cold)


@pytest.mark.parametrize("vehicle", vehicles())
def test_every_vehicle_curves_and_the_rails_hold_its_cant_deficiency(vehicle):
    # Every vehicle gains the curve from the component library: in its equilibrium the rails'
    # lateral forces carry the whole vehicle's cant deficiency force, sum_i sum_y_i = M a, with M the
    # sum of the mass matrix's lateral diagonal (each body's mass: the lateral coordinates' entries)
    # and a = v^2 / R - g cant / gauge. rtol 1e-8: Newton's residual. The wheelset and the bogie hang
    # from a fixed frame, which would take a share: their lateral and yaw ties to it are cut.
    from railsim.layout import coordinates
    from railsim.linear.matrices import linearize

    free = {"wheelset": dict(k_wy=0.0, k_wpsi=0.0), "bogie": dict(k_cy=0.0, k_cx=0.0)}
    params = load_parameter_set(vehicle=vehicle).with_values(**free.get(vehicle, {}))
    names = coordinates(params.vehicle)
    mass = linearize(params, 20.0).mass
    total = sum(mass[k, k] for k, name in enumerate(names) if name.startswith("y"))
    result = steady_curving(params, 1000.0, 80 / 3.6, cant=0.05)
    a = (80 / 3.6) ** 2 / 1000.0 - G * 0.05 / 1.5
    assert np.sum(result.sum_y) == pytest.approx(total * a, rel=1e-8)


@pytest.mark.slow  # builds the contact tables
def test_flange_climb_on_the_tables_is_no_answer():
    # Nadal: (tan d - mu) / (1 + mu tan d). S1002/UIC60's steepest contact angle is 70.1 deg (tan 2.77):
    # at mu = 0.3 the limit is 1.35, far above the car's Y/Q in a 60 m curve at 40 km/h (measured
    # 0.67). A wheel whose Y/Q reaches it is no equilibrium (the wheel would climb). A mu at which
    # the flange wedges, mu tan d >= 1 (mu = 1 here), is refused before any solve.
    from railsim.contact.geometry import contact_geometry
    from railsim.contact.tables import from_geometry
    from railsim.curving.steady import _check_flange_climb, nadal_limit

    assert nadal_limit(np.arctan(2.77), 0.3) == pytest.approx((2.77 - 0.3) / (1 + 0.3 * 2.77))
    params = load_parameter_set()
    tables = params.with_contact(from_geometry(contact_geometry(), wheel_load=params["Q"]))
    assert np.max(steady_curving(tables, 60.0, 40 / 3.6, cant=0.1).y_over_q) < 1.0
    limit = (2.768 - 0.3) / (1 + 0.3 * 2.768)  # the tables' steepest tan d, 2.768 (70.1 deg)
    wheels = {"YQ_left": np.array([0.2, 1.005 * limit]), "YQ_right": np.array([0.1, 0.1])}
    with pytest.raises(NoEquilibrium, match="flange climb: wheelset 2's Y/Q .* reaches Nadal's limit 1.348"):
        _check_flange_climb(wheels, tables.contact, 0.3)
    _check_flange_climb({"YQ_left": 0.99 * wheels["YQ_left"], "YQ_right": wheels["YQ_right"]}, tables.contact, 0.3)
    with pytest.raises(RailsimInputError, match="wedges"):
        steady_curving(tables.with_values(mu=1.0), 60.0, 40 / 3.6, cant=0.1)
