"""The curve's terms in the generated equations, against closed forms derived by hand.

docs/model.md, "Curves": every body sees the curvature kappa and the cant ratio
c = cant / gauge of the track at its own place; the cant deficiency's force
-m (v^2 kappa - g c) acts on each body; the wheelsets' spin terms take the
absolute yaw rate psi' + v kappa. The steady states below are found by Newton's
method on the generated accelerations (q' = 0) with the generated Jacobian; the
expected values are written out here from the equations, not from the code.
"""

import numpy as np
import pytest

from railsim.layout import generated, sidecar
from railsim.parameters import load_parameter_set

G = 9.81  # [m/s^2], docs/model.md


def _inputs(vehicle, kappa, cant):
    """u with the same curvature and cant ratio under every body, the rest 0."""
    model = generated(vehicle)
    u = np.zeros(model.N_INPUTS)
    u[model.CURVATURE_INPUTS] = kappa
    u[model.CANT_INPUTS] = cant
    return u


def _steady(vehicle, p, v, u, linear=False, iterations=30):
    """q with q'' = 0 at q' = 0: Newton on the generated accelerations."""
    model = generated(vehicle)
    n = model.N_COORDINATES
    x, f, jac = np.zeros(model.N_STATES), np.empty(model.N_STATES), np.zeros((model.N_STATES,) * 2)
    rhs = model.rhs_linear if linear else model.rhs
    for _ in range(iterations):
        rhs(0.0, x, v, p, u, f)
        if linear:
            model.state_matrix(v, p, jac)
        else:
            model.jacobian(0.0, x, v, p, u, jac)
        step = np.linalg.solve(jac[n:2 * n, :n], -f[n:2 * n])
        x[:n] += step
        if np.max(np.abs(step)) < 1e-15:
            break
    rhs(0.0, x, v, p, u, f)
    assert np.max(np.abs(f[n:2 * n])) < 1e-9, "no steady state"
    return x[:n]


def _free_wheelset(lam):
    """Table 1's wheelset without restraint, no spin creep or gyroscopic term (the textbook case)."""
    return load_parameter_set("wheelset").with_values(k_wy=0.0, k_wpsi=0.0, lam=lam, gyro_lateral=0.0)


@pytest.mark.parametrize("radius", [600.0, 1500.0, 5000.0])
@pytest.mark.parametrize("lam", [0.14, 0.3])
def test_a_free_wheelset_at_the_balance_speed_rolls_purely(radius, lam):
    # Pure rolling: lam y / r0 + e kappa = 0 (no longitudinal creep), y = -e r0 kappa / lam (outward,
    # to the right in a left-hand curve), no angle of attack. The gravitational stiffness Q lam / e
    # takes a lateral creep force 2 f11 psi = Q lam y / e, psi ~ 2e-6 rad here: hence atol 1e-5 rad.
    params = _free_wheelset(lam)
    kappa, cant = 1 / radius, 0.1
    v = np.sqrt(G * cant / kappa)  # balance: v^2 kappa = g c
    q = _steady("wheelset", params.vector(), v, _inputs("wheelset", kappa, cant))
    e, r0 = params["e"], params["r0"]
    assert q[0] == pytest.approx(-e * r0 * kappa / lam, rel=1e-4)
    assert abs(q[1]) < 1e-5


def test_the_restrained_wheelset_solves_its_two_steady_equations():
    # The linear steady state of Eq. 14 with the restraint springs, the spin coefficients and the
    # gyroscopic term, written out (docs/model.md): K [y, psi] = b,
    #   K = [[k_wy + Q lam / e, -2 f11], [2 f33 e lam / r0, k_wpsi + 2 f12 - e Q lam]]
    #   b = [-2 f12 kappa + gyro v kappa - m_o (v^2 kappa - g c), -(2 f33 e^2 + 2 f22) kappa]
    # with gyro = I_oy v lam / (r0 e). Solved by Cramer's rule; rtol 1e-9 (a 2x2 solve by LU).
    params = load_parameter_set("wheelset").with_values(f12=1.3e4, f22=2.1e2, gyro_lateral=1.0)
    P = {name: params[name] for name in ("k_wy", "k_wpsi", "Q", "lam", "e", "r0", "m_o", "I_oy")}
    f11 = f33 = params["chi"] * params["Q"]
    f12, f22 = 1.3e4, 2.1e2
    kappa, cant, v = 1 / 800, 0.06, 30.0
    gyro = P["I_oy"] * v * P["lam"] / (P["r0"] * P["e"])
    K = np.array([[P["k_wy"] + P["Q"] * P["lam"] / P["e"], -2 * f11],
                  [2 * f33 * P["e"] * P["lam"] / P["r0"], P["k_wpsi"] + 2 * f12 - P["e"] * P["Q"] * P["lam"]]])
    b = np.array([-2 * f12 * kappa + gyro * v * kappa - P["m_o"] * (v**2 * kappa - G * cant),
                  -(2 * f33 * P["e"] ** 2 + 2 * f22) * kappa])
    det = K[0, 0] * K[1, 1] - K[0, 1] * K[1, 0]
    expected = [(b[0] * K[1, 1] - K[0, 1] * b[1]) / det, (K[0, 0] * b[1] - K[1, 0] * b[0]) / det]
    q = _steady("wheelset", params.vector(), v, _inputs("wheelset", kappa, cant), linear=True)
    np.testing.assert_allclose(q, expected, rtol=1e-9)


def test_the_whole_car_feels_the_cant_deficiency_alone():
    # At q = q' = 0 every internal force (suspension, the chord offsets) cancels in the sum of the
    # lateral forces; without spin creep (f12 = 0) and gyroscopic term the wheel-rail forces of
    # the curve are longitudinal only. So sum_b m_b y_b'' = -(m_c + 2 m_b + 4 m_o)(v^2 kappa - g c):
    # zero at the balance speed. rtol 1e-9 of the deficiency force's size (sums of ~1e5 N terms).
    params = load_parameter_set()
    model = generated("paper")
    names = sidecar("paper")["coordinates"]
    masses = {"y_c": params["m_c"], "y_b1": params["m_b"], "y_b2": params["m_b"],
              **{f"y_{i}": params["m_o"] for i in range(1, 5)}}
    total = params["m_c"] + 2 * params["m_b"] + 4 * params["m_o"]
    kappa, cant = 1 / 600, 0.1
    n = model.N_COORDINATES
    for v in (np.sqrt(G * cant / kappa), 30.0, 45.0):
        f = np.empty(model.N_STATES)
        model.rhs(0.0, np.zeros(model.N_STATES), v, params.vector(), _inputs("paper", kappa, cant), f)
        net = sum(m * f[n + names.index(name)] for name, m in masses.items())
        force = total * (v**2 * kappa - G * cant)
        assert net == pytest.approx(-force, abs=1e-9 * total * v**2 * kappa)


@pytest.mark.parametrize("vehicle", ["paper", "jacobs-pair", "two-axle-wagon", "paper-yaw-dampers-series"])
def test_a_curve_to_the_right_mirrors_one_to_the_left(vehicle):
    # The lateral model is odd: x -> -x, u -> -u (curvature, cant, track and damper forces) gives
    # x' -> -x' in the nonlinear equations (saturation on |F|, the flange force odd). Exact up to
    # rounding: rtol 1e-12 of the rates' size.
    from railsim.vehicle import Vehicle

    model = generated(vehicle)
    p = Vehicle(vehicle).default_parameters().vector()
    rng = np.random.default_rng(7)
    x = rng.normal(scale=2e-3, size=model.N_STATES)
    u = _inputs(vehicle, 1 / 400, 0.08)
    a, b = np.empty(model.N_STATES), np.empty(model.N_STATES)
    model.rhs(0.0, x, 40.0, p, u, a)
    model.rhs(0.0, -x, 40.0, p, -u, b)
    np.testing.assert_allclose(b, -a, rtol=0, atol=1e-12 * np.max(np.abs(a)))
