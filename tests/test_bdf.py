"""BDF, railsim's variable-order multistep method: its coefficients and history against hand
derivations, its runs against exact solutions and other methods; ``auto``'s choice."""

import numpy as np
import pytest

from railsim.inputs.damper_laws import DamperLaw
from railsim.inputs.track import PeriodicTrack
from railsim.linear.stability import KMH
from railsim.time.simulate import SimulationOptions, choose_method, simulate
from tests.test_rosenbrock import free_response_error


def test_ndf_coefficients_are_shampine_and_reichelts():
    """alpha_k = (1 - kappa_k) gamma_k with gamma_k = sum_{j<=k} 1/j, and the error constants
    kappa_k gamma_k + 1/(k + 1): for kappa = 0 (BDF, order 5) the classical 1/(k + 1) (the leading
    term of the BDF of order k, in the backward-difference form); the NDF's kappa of Table 1 of
    Shampine & Reichelt (1997) for orders 1 to 4."""
    from railsim.time import tableaus as it

    gammas = [sum(1.0 / j for j in range(1, k + 1)) for k in range(6)]
    assert np.allclose(it.NDF_GAMMA, gammas)
    assert np.allclose(it.NDF_KAPPA[1:5], [-0.1850, -1 / 9, -0.0823, -0.0415]) and it.NDF_KAPPA[5] == 0.0
    assert it.NDF_ALPHA[5] == pytest.approx(gammas[5]) and it.NDF_ERROR[5] == pytest.approx(1 / 6)
    assert it.NDF_ERROR[1] == pytest.approx(-0.1850 + 0.5)
    assert np.allclose(it.NDF_ALPHA[1:], (1 - it.NDF_KAPPA[1:]) * np.array(gammas[1:]))


@pytest.mark.parametrize("order, factor", [(1, 0.5), (3, 0.37), (5, 2.6)])
def test_history_rescaling_keeps_the_interpolating_polynomial(table1, order, factor):
    """D[k] = the k-th backward differences of the samples at t_n, t_n - h, ... of a polynomial of
    degree ``order`` (which the differences of that order represent exactly); after
    ``change_history`` to the step ``factor`` h they are the differences of the samples at spacing
    factor h (numpy's diff of the polynomial's values: a derivation independent of the rescaling
    matrices)."""
    kernels = table1.vehicle.kernels.bdf
    n, h = kernels.N_STATES, 0.01
    rng = np.random.default_rng(order)
    coefficients = rng.normal(size=(order + 1, n))

    def differences(step):
        times = 1.0 - step * np.arange(order + 1)
        values = np.array([np.polyval(coefficients[:, i], times) for i in range(n)]).T   # (order+1, n)
        return np.array([np.diff(values[::-1], k, axis=0)[-1] for k in range(order + 1)])

    D = np.zeros((kernels.MAX_ORDER + 3, n))
    D[:order + 1] = differences(h)
    kernels.change_history(D, order, factor, np.zeros((3, 6, 6)), np.zeros((6, n)))
    np.testing.assert_allclose(D[:order + 1], differences(factor * h), rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("kmh", [20, 150])
def test_bdf_error_follows_tolerance(table1, kmh):
    """The linear model's free response against expm(A t) x0, stiff (20 km/h, fastest mode -3.6e4 1/s)
    and not (150 km/h). A variable-order method controls the local error of each step, and takes more
    steps at a tighter tolerance, so its global error falls more slowly than rtol (as C rtol^(k/(k+1))
    at order k): 100 x tighter rtol gives at least 20 x smaller errors (measured 25 x at 20 km/h, 41 x
    at 150 km/h). The carbody's lightly damped mode (-0.07 +- 3.5i 1/s) keeps each step's error: within
    300 x rtol of the response at rtol 1e-4 (measured 132 and 23) and 1000 x at 1e-6 (516 and 56)."""
    errors = []
    for rtol, bound in ((1e-4, 300), (1e-6, 1000)):
        options = SimulationOptions(speed=kmh / KMH, duration=2.0, linear=True, method="bdf", rtol=rtol,
                                    atol=rtol * 1e-3, initial={"y_1": 0.004})
        error, size, _ = free_response_error(table1, options)
        assert error <= bound * rtol * size
        errors.append(error)
    assert errors[1] < errors[0] / 20


def test_bdf_records_the_accelerations_from_its_polynomial(table1):
    """The accelerations at the output samples come from the derivative of the step's interpolating
    polynomial: at 30 km/h over a periodic track against dopri5 at rtol 1e-11, within 1e-4 of their
    largest value at rtol 1e-7 (the derivative of a polynomial of order k loses one order against the
    states)."""
    track = PeriodicTrack(amplitude=0.003, wavelength=20.0)
    base = dict(speed=30 / KMH, duration=1.0, initial={"y_1": 0.003})
    result = simulate(table1, SimulationOptions(method="bdf", rtol=1e-7, atol=1e-10, **base), track)
    reference = simulate(table1, SimulationOptions(method="dopri5", rtol=1e-11, atol=1e-14, **base), track)
    assert result.success and reference.success
    assert np.abs(result.qdd - reference.qdd).max() < 1e-4 * np.abs(reference.qdd).max()


def test_auto_takes_bdf_for_a_stiff_passive_run(table1):
    """Where dopri5 is held by stability (20 km/h), ``auto`` runs bdf without a damper law and the
    Rosenbrock method with one (whose samples would restart bdf's history at every output time)."""
    p = table1.vector()
    slow = SimulationOptions(speed=20 / KMH, duration=1.0, rtol=1e-6)
    assert choose_method(p, slow)[0] == "bdf"
    assert choose_method(p, slow, controlled=True)[0] == "rosenbrock"
    result = simulate(table1, SimulationOptions(speed=20 / KMH, duration=0.2, initial={"y_1": 0.001}))
    assert result.options["method_used"] == "bdf"
    controlled = simulate(table1, SimulationOptions(speed=20 / KMH, duration=0.2, initial={"y_1": 0.001}),
                          damper=DamperLaw("balance-logic"))
    assert controlled.options["method_used"] == "rosenbrock"
