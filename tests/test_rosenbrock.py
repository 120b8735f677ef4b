"""RODAS3, railsim's Rosenbrock method: its tableau against the order conditions, its runs against exact
solutions and another method; ``auto``'s choice."""

from dataclasses import replace

import numpy as np
import pytest
from scipy.linalg import expm

from railsim.inputs.track import PeriodicTrack
from railsim.linear.matrices import linearize
from railsim.linear.stability import KMH
from railsim.time.simulate import SimulationOptions, choose_method, simulate


def free_response_error(params, options):
    """Largest |state - expm(A t) x0| over the run, and the response's size."""
    result = simulate(params, options)
    assert result.success, result.message
    A = linearize(params, options.speed).state
    x0 = options.initial_state()
    exact = np.array([expm(A * t) @ x0 for t in result.time])
    return np.abs(np.hstack([result.q, result.qd]) - exact).max(), np.abs(exact).max(), result


def test_rodas3_tableau_meets_the_order_conditions():
    """Hairer & Wanner II, Table IV.7.1, with beta = ALPHA + GAMMA (diagonal gamma) and beta_i' its
    strict row sums: order 3 for B, order 2 for the embedded B; stiffly accurate (B = beta's last
    row, so R(inf) = 0); and the stability function R(z) = 1 + z B (I - z beta)^-1 1 within the unit
    disc on the imaginary axis and in the left half-plane (A-stable), 0 at infinity (L-stable)."""
    from railsim.time import tableaus as it

    g, alpha, gam, b, b_hat = it.ROS_GAMMA, it.ROS_ALPHA, it.ROS_GAMMAS, it.ROS_B, it.ROS_B_EMBEDDED
    assert np.allclose(np.diag(gam), g)
    beta = alpha + gam
    strict = beta - np.diag(np.diag(beta))
    beta_row = strict.sum(axis=1)
    nodes = alpha.sum(axis=1)
    for weights, order in ((b, 3), (b_hat, 2)):
        assert weights.sum() == pytest.approx(1.0, abs=1e-14)
        assert weights @ beta_row == pytest.approx(0.5 - g, abs=1e-14)
        if order == 3:
            assert weights @ nodes ** 2 == pytest.approx(1 / 3, abs=1e-14)
            assert weights @ strict @ beta_row == pytest.approx(1 / 6 - g + g * g, abs=1e-14)
    assert np.allclose(b, beta[-1]) and np.allclose(b_hat, alpha[-1])

    def stability(z):
        return 1 + z * b @ np.linalg.solve(np.eye(4) - z * beta, np.ones(4))

    assert abs(stability(-1e12)) < 1e-9
    assert max(abs(stability(1j * y)) for y in np.geomspace(1e-3, 1e6, 400)) <= 1 + 1e-12
    left = [complex(-x, y) for x in np.geomspace(1e-3, 1e4, 60) for y in np.linspace(-1e3, 1e3, 61)]
    assert max(abs(stability(z)) for z in left) <= 1 + 1e-12
    # The loop's transformed coefficients (Hairer & Wanner, eq. 7.25) are those of this tableau.
    inverse = np.linalg.inv(gam)
    assert np.allclose(it.ROS_M, b @ inverse) and np.allclose(it.ROS_A, alpha @ inverse)


@pytest.mark.parametrize("kmh", [20, 150])
def test_rosenbrock_error_follows_tolerance(table1, kmh):
    """The linear model's free response against expm(A t) x0, stiff (20 km/h, fastest mode
    -3.6e4 1/s) and not (150 km/h). The method advances with its third-order solution and controls
    the second-order one's error, so its global error is proportional to rtol: 100 x tighter rtol
    gives at least 50 x smaller errors. At 20 km/h the carbody's lightly damped mode (-0.07 +- 3.5i
    1/s) keeps each step's error, so the error is held to 300 x rtol of the response (about 100 x)."""
    errors = []
    for rtol in (1e-4, 1e-6):
        options = SimulationOptions(speed=kmh / KMH, duration=2.0, linear=True, method="rosenbrock", rtol=rtol,
                                    atol=rtol * 1e-3, initial={"y_1": 0.004})
        error, size, _ = free_response_error(table1, options)
        assert error <= 300 * rtol * size
        errors.append(error)
    assert errors[1] < errors[0] / 50


@pytest.mark.parametrize("kmh", [30, 120])
def test_rosenbrock_records_the_accelerations_from_its_interpolant(table1, kmh):
    """The accelerations at the output samples come from the derivative of each step's cubic Hermite
    interpolant, not from a right-hand side call: over a periodic track against dopri5 at rtol 1e-11
    they are within the method's global error, 100 x rtol of their largest value at rtol 1e-7 (as the
    states are, test_rosenbrock_error_follows_tolerance); measured 7.6e-8 and 6.0e-8."""
    track = PeriodicTrack(amplitude=0.003, wavelength=20.0)
    base = dict(speed=kmh / KMH, duration=1.0, initial={"y_1": 0.003})
    result = simulate(table1, SimulationOptions(method="rosenbrock", rtol=1e-7, atol=1e-10, **base), track)
    reference = simulate(table1, SimulationOptions(method="dopri5", rtol=1e-11, atol=1e-14, **base), track)
    assert result.success and reference.success
    assert np.abs(result.qdd - reference.qdd).max() < 100 * 1e-7 * np.abs(reference.qdd).max()


def test_auto_takes_an_implicit_method_where_dopri5_is_held_by_stability(table1):
    """At 20 km/h dopri5's limit (0.18 ms) is far below the crossover; at 200 km/h (1.8 ms) above it
    for rtol 1e-6, and dop853 runs there at rtol 1e-10 and below; a ramp is judged at its lowest
    speed. The implicit method is bdf (rosenbrock with a damper law: tests/test_bdf.py). The result
    says which ran and why."""
    p = table1.vector()
    slow = SimulationOptions(speed=20 / KMH, duration=1.0, rtol=1e-6)
    fast = SimulationOptions(speed=200 / KMH, duration=1.0, rtol=1e-6)
    ramp = SimulationOptions(speed=200 / KMH, duration=1.0, acceleration=(20 - 200) / KMH, rtol=1e-6)
    assert choose_method(p, slow)[0] == "bdf"
    assert choose_method(p, fast)[0] == "dopri5"
    assert choose_method(p, replace(fast, rtol=1e-10))[0] == "dop853"
    assert choose_method(p, replace(fast, rtol=2e-10))[0] == "dopri5"
    assert choose_method(p, ramp)[0] == "bdf"
    assert choose_method(p, SimulationOptions(speed=20 / KMH, duration=1.0, method="dopri5")) == ("dopri5", "")
    result = simulate(table1, SimulationOptions(speed=20 / KMH, duration=0.2, initial={"y_1": 0.001}))
    assert result.options["method"] == "auto" and result.options["method_used"] == "bdf"
    assert "stability limit" in result.options["method_choice"]
