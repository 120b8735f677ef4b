"""The vehicles on contact tables (real profiles): the '-contact' forms against the cone model and
against their own right-hand side.

A cone on a narrow crown is the constant-conicity model's contact; its tables must give that model's
critical speed. The generated Jacobian must be the derivative of the generated right-hand side (the
tables' interpolant differentiated exactly), checked by central differences.
"""

import json

import numpy as np
import pytest

import railsim
from railsim.contact.geometry import contact_geometry
from railsim.contact.tables import ContactTables, from_geometry
from railsim.layout import generated
from tests.test_contact_geometry import cone_wheel, round_rail

pytestmark = pytest.mark.slow  # the car on contact tables: its own kernels


@pytest.fixture(scope="module")
def table1():
    return railsim.load_parameter_set()


@pytest.fixture(scope="module")
def cone(table1):
    """Table 1's cone (lam = 0.14) on rails with a 10 mm crown, with the set's creep coefficients."""
    geometry = contact_geometry(cone_wheel(table1["lam"]), round_rail(0.01), y_max=0.005, step=5e-5)
    return from_geometry(geometry, creep=(table1["f11"], table1["f33"]))


def test_a_cone_on_tables_is_the_constant_conicity_model(table1, cone):
    """The same contact through the tables: the linear critical speed of the cone model with the
    tables' own conicity (half the Δr slope at 0) and contact half distance e0, to 0.1 %, and the
    lateral creep coefficient f11 (1 + tan^2 d) of the cone's contact angle d (tan d = lam = 0.14):
    on the tables each wheel's normal and creep forces carry its load together, N cos d + F_2 sin d
    = Q, so the lateral force -Q tan d + F_2 / cos d holds F_2 cos d (1 + tan^2 d) (0.77 % of the
    critical speed; Eq. 14 leaves it out). What is left is the gravitational stiffness, which the
    tables take from the contact angles (-Q (tan d_L - tan d_R), twice Eq. 14's -(Q lam/e) w: 0.03 %
    of the critical speed); measured 0.05 % in all."""
    on_tables = table1.with_contact(cone)
    assert on_tables.vehicle == "paper-contact"
    balanced = table1["f11"] * (1 + table1["lam"] ** 2)
    expected = railsim.linear_critical_speed(table1.with_values(lam=cone.conicity_at_centre(), e=cone.e0,
                                                                f11=balanced))
    found = railsim.linear_critical_speed(on_tables.with_values(e=cone.e0))
    assert found.speed_kmh == pytest.approx(expected.speed_kmh, rel=1e-3)
    assert cone.conicity_at_centre() == pytest.approx(table1["lam"], rel=0.15)  # the crown moves the contact


def test_the_jacobian_is_the_derivative_of_the_rhs_on_real_profiles(table1):
    """The bogie on S1002/UIC60 1:40: d(rhs)/dx by central differences equals the generated Jacobian at
    states with the wheelsets between nodes, on the tread and on the flange root (rel 1e-5 of the column)."""
    tables = from_geometry(contact_geometry(), wheel_load=table1["Q"])
    params = railsim.load_parameter_set("bogie").with_contact(tables)
    model, p = generated(params.vehicle), params.vector()
    rng = np.random.default_rng(11)
    u = np.zeros(model.N_INPUTS)
    for offset in (0.37e-3, 2.61e-3, 5.93e-3):
        x = rng.normal(0, 1e-4, model.N_STATES)
        x[model.WHEELSET_LATERAL] = offset + rng.normal(0, 2e-5, model.WHEELSET_LATERAL.size)
        J = np.empty((model.N_STATES, model.N_STATES))
        model.jacobian(0.0, x, 50.0, p, u, J)
        for k in range(model.N_STATES):
            h = 1e-9 * max(1.0, abs(x[k]))
            up, down = np.empty(model.N_STATES), np.empty(model.N_STATES)
            xp, xm = x.copy(), x.copy()
            xp[k] += h
            xm[k] -= h
            model.rhs(0.0, xp, 50.0, p, u, up)
            model.rhs(0.0, xm, 50.0, p, u, down)
            column = (up - down) / (2 * h)
            np.testing.assert_allclose(J[:, k], column, rtol=1e-5, atol=1e-6 * (np.abs(column).max() + 1e-9),
                                       err_msg=f"state {model.STATES[k]} at y = {offset * 1e3} mm")


def _read(model, p, k, order, w):
    """Table k (or its derivative) at w as the generated code reads it: the interpolant's weights of
    the interval's four node data (codegen/printer.py)."""
    offset = model.TABLE_OFFSET
    s = model._contact_locate(p, offset, w)
    i = model._contact_index(p, offset, s)
    start, n = model._contact_stride(p, offset, i), model._contact_size(p, offset, i)
    return sum(model._contact_basis(p, offset, j, order, s, i) * p[start + (2 * k + j % 2) * n + j // 2]
               for j in range(4))


def test_the_interpolant_passes_through_the_table_with_its_slopes(table1, cone):
    """At every node the generated interpolant returns the table's value and its slope; halfway it is
    the cubic Hermite mean (f0 + f1)/2 + (d0 - d1) dw/8; beyond the grid, the end's tangent."""
    params = table1.with_contact(cone)
    model, p = generated(params.vehicle), params.vector()
    block, n = cone.block(), cone.w.size
    for k in (0, 2, 4):
        values, slopes = block[3 + 2 * n * k:3 + 2 * n * k + n], block[3 + 2 * n * k + n:3 + 2 * n * (k + 1)]
        for i in (0, 17, n - 1):
            assert _read(model, p, k, 0, cone.w[i]) == pytest.approx(values[i], abs=1e-15)
            assert _read(model, p, k, 1, cone.w[i]) == pytest.approx(slopes[i], rel=1e-9, abs=1e-12)
        middle = 0.5 * (cone.w[40] + cone.w[41])
        expected = 0.5 * (values[40] + values[41]) + (slopes[40] - slopes[41]) * cone.step / 8
        assert _read(model, p, k, 0, middle) == pytest.approx(expected, abs=1e-15)
        beyond = cone.w[-1] + 3e-3
        assert _read(model, p, k, 0, beyond) == pytest.approx(values[-1] + slopes[-1] * 3e-3, abs=1e-15)
        assert _read(model, p, k, 1, beyond) == pytest.approx(slopes[-1], abs=1e-15)


def test_tables_of_an_unbalanced_pair_and_a_bare_switch_are_refused(table1, cone):
    values = dict(cone.values, tan_left=cone.values["tan_left"] + 0.01)
    with pytest.raises(railsim.RailsimInputError, match="not in equilibrium; give a symmetric profile pair"):
        ContactTables(cone.w, values, "a lopsided pair", cone.e0)
    with pytest.raises(railsim.RailsimInputError, match="contact_tables = 1: it is set with the tables"):
        table1.with_values(contact_tables=1.0)


def test_cli_runs_the_car_on_the_profile_pair(run_cli, table1):
    """--contact is the API's tables with Hertz-Kalker creep at the set's wheel load; --conicity-at 3 is
    the cone model at the equivalent conicity `railsim conicity` reports at 3 mm."""
    tables = run_cli("critical-speed", "--linear", "--contact", "--json")
    assert tables.exit_code == 0, tables.output
    found = json.loads(tables.stdout)
    assert found["vehicle"] == "paper-contact"
    api = railsim.linear_critical_speed(table1.with_contact(from_geometry(contact_geometry(), wheel_load=table1["Q"])))
    assert found["linear_critical_speed_kmh"] == pytest.approx(api.speed_kmh, abs=1e-6)
    curve = json.loads(run_cli("conicity", "--amplitudes", "3:3:1", "--json").stdout)
    cone = run_cli("critical-speed", "--linear", "--conicity-at", "3", "--json")
    expected = railsim.linear_critical_speed(table1.with_values(lam=curve["equivalent_conicity"][0]))
    assert json.loads(cone.stdout)["linear_critical_speed_kmh"] == pytest.approx(expected.speed_kmh, abs=1e-6)
    both = run_cli("critical-speed", "--contact", "--conicity-at", "3")
    assert both.exit_code == 2 and "not both" in both.stderr


@pytest.mark.parametrize("u", [1e-4, 0.05, 0.7, 2.0, 3.5, 12.0])
def test_polachs_law_is_its_closed_form(u):
    """The wheelset with pure lateral creep (y' only, centred): m y'' = Q_y = -2 eps f11 kappa y'/v, and
    with polach = 1, eps = (2 / (pi u)) (e / (1 + e^2) + atan e), e = pi u / 4 (Polach 1999, k_A = k_S = 1),
    u = f11 kappa |y'| / (v mu Q); the Shen-Hedrick-Elkins law (polach = 0) is 1 - u/3 + u^2/27 below 3."""
    import math

    params = railsim.load_parameter_set("wheelset").with_values(polach=1.0)
    model, p = generated(params.vehicle), params.vector()
    v = 30.0
    kappa = 1 + params["r0"] * params["lam"] / params["e"]
    yd = u * v * params["mu"] * params["Q"] / (params["f11"] * kappa)
    x = np.zeros(model.N_STATES)
    x[model.N_COORDINATES + railsim.coordinates("wheelset").index("y_1")] = yd
    out = np.empty(model.N_STATES)
    model.rhs(0.0, x, v, p, np.zeros(model.N_INPUTS), out)
    eps = -out[model.N_COORDINATES] * params["m_o"] / (2 * params["f11"] * kappa * yd / v)
    e = math.pi * u / 4
    assert eps == pytest.approx(2 / (math.pi * u) * (e / (1 + e * e) + math.atan(e)), rel=1e-10)
    model.rhs(0.0, x, v, params.with_values(polach=0.0).vector(), np.zeros(model.N_INPUTS), out)
    shen = -out[model.N_COORDINATES] * params["m_o"] / (2 * params["f11"] * kappa * yd / v)
    assert shen == pytest.approx(1 - u / 3 + u * u / 27 if u < 3 else 1 / u, rel=1e-10)


def test_polachs_law_keeps_the_jacobian_finite_at_the_centred_state():
    """No creep at all (u = 0): the series below e = 1e-2 gives d(eps)/du = 0 there, not 0/0."""
    params = railsim.load_parameter_set("wheelset").with_values(polach=1.0)
    model = generated(params.vehicle)
    J = np.empty((model.N_STATES, model.N_STATES))
    model.jacobian(0.0, np.zeros(model.N_STATES), 30.0, params.vector(), np.zeros(model.N_INPUTS), J)
    J0 = np.empty_like(J)
    model.jacobian(0.0, np.zeros(model.N_STATES), 30.0, params.with_values(polach=0.0).vector(),
                   np.zeros(model.N_INPUTS), J0)
    assert np.all(np.isfinite(J))
    np.testing.assert_allclose(J, J0, rtol=1e-12, atol=0)  # both laws have slope 1 at u = 0


def test_yaw_dampers_with_series_stiffness_run_on_tables_too(cone):
    """The form that needs the most of what the values give: series stiffness and tables together."""
    yaw = railsim.load_parameter_set("paper-yaw-dampers")
    assert yaw.with_contact(cone).vehicle == "paper-yaw-dampers-series-contact"
    assert yaw.with_values(k_yd=0.0).with_contact(cone).vehicle == "paper-yaw-dampers-contact"
    assert yaw.with_contact(cone).with_contact(None).vehicle == "paper-yaw-dampers-series"


def test_dop853_on_tables_bounds_its_step_by_the_flange_contact_modes(table1):
    """dop853 bounds its step by the fastest modes (``step_bound``). On tables there is no flange
    clearance delta_fl: the flange is the contact angle's rise, so the Jacobians sample shifts across
    the tables' grid. The bound is finite and covers the linear model's modes at the centre (for
    Table 1's car its fastest mode, 3922 1/s, is a suspension mode either way), and a short dop853
    run on S1002/UIC60 finishes (it crashed on delta_fl's missing index before)."""
    from railsim.linear.stability import state_matrix
    from railsim.time.simulate import SimulationOptions, fastest_modes

    params = table1.with_contact(from_geometry(contact_geometry(), wheel_load=table1["Q"]))
    options = SimulationOptions(speed=40.0, duration=0.2, method="dop853", initial={"y_1": 0.005})
    fastest = np.abs(fastest_modes(params.vector(), options, params.vehicle)).max()
    centre = np.abs(np.linalg.eigvals(state_matrix(40.0, params.vector(), params.vehicle))).max()
    assert np.isfinite(fastest) and fastest >= centre
    result = railsim.simulate(params, options)
    assert result.success
