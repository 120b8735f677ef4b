"""What both implicit methods, bdf and rosenbrock (RODAS3), must do alike: step past the explicit
methods' stability limit, follow a time-dependent input, match Radau on the nonlinear model and a
damper law's run by dopri5. Each method's own checks are in tests/test_bdf.py and test_rosenbrock.py."""

import numpy as np
import pytest

from railsim.inputs.damper_laws import DamperLaw
from railsim.inputs.track import FlatTrack, PeriodicTrack
from railsim.linear.matrices import linearize
from railsim.linear.stability import KMH
from railsim.time.reference import simulate_reference
from railsim.time.simulate import DOPRI5_RADIUS, SimulationOptions, simulate
from tests.test_integrate import periodic_steady_state
from tests.test_rosenbrock import free_response_error

IMPLICIT = ["rosenbrock", "bdf"]


@pytest.mark.parametrize("method", IMPLICIT)
def test_steps_past_the_explicit_stability_limit(table1, method):
    """At 20 km/h dopri5 cannot step past DOPRI5_RADIUS / |lambda|max (0.18 ms). RODAS3 (L-stable) and
    BDF (A(alpha)-stable to order 5 for the creep forces' real fast modes) step by accuracy alone: on
    average more than 10 x longer."""
    options = SimulationOptions(speed=20 / KMH, duration=2.0, linear=True, method=method, rtol=1e-4,
                                atol=1e-7, initial={"y_1": 0.004})
    _, _, result = free_response_error(table1, options)
    fastest = np.abs(np.linalg.eigvals(linearize(table1, options.speed).state)).max()
    assert options.duration / result.n_steps > 10 * DOPRI5_RADIUS / fastest


@pytest.mark.parametrize("method", IMPLICIT)
def test_follows_a_time_dependent_input(table1, method):
    """The linear model on Eq. 2's sinusoidal track, started on its steady state (the frequency
    response (i w I - A) X = G U): within 1e-4 of the amplitude at rtol 1e-7. (RODAS3 takes the input's
    time derivative into each step, df/dt, without which it would be of first order here.)"""
    from railsim.layout import sidecar

    speed = 60 / KMH
    track, X, omega, _ = periodic_steady_state(table1, speed, 0.003, 25.0)
    options = SimulationOptions(speed=speed, duration=2.0, linear=True, method=method, rtol=1e-7, atol=1e-11,
                                initial=dict(zip(sidecar()["states"], X.real)))
    result = simulate(table1, options, track)
    exact = np.real(X[None, :] * np.exp(1j * omega * result.time)[:, None])
    assert np.abs(np.hstack([result.q, result.qd]) - exact).max() <= 1e-4 * np.abs(X).max()


@pytest.mark.parametrize("method", IMPLICIT)
def test_matches_radau_on_the_nonlinear_model(table1, method):
    """Above the critical speed (creep saturation, and the flange's exact dead band, whose corners end
    a step, and restart bdf's history) against scipy's Radau with the generated Jacobian at rtol 1e-10:
    within 100 x rtol of the 4 mm start at rtol 1e-7."""
    options = SimulationOptions(speed=230 / KMH, duration=2.0, method=method, rtol=1e-7, atol=1e-10,
                                initial={"y_1": 0.004})
    result = simulate(table1, options)
    reference = simulate_reference(table1, options, FlatTrack(), method="Radau", rtol=1e-10, atol=1e-13)
    assert result.success and reference.success
    assert np.abs(result["y_1"] - reference.y[9]).max() < 100 * 1e-7 * 0.004


@pytest.mark.parametrize("method", IMPLICIT)
def test_with_a_damper_law_agrees_with_dopri5(table1, method):
    """A controlled damper's law samples the state at the output times and holds its rates between;
    both methods end their steps there (bdf restarts its history): the same run as dopri5's to within
    the tolerances' global error (1e-7 m at rtol 1e-8)."""
    law = DamperLaw("balance-logic")
    track = PeriodicTrack(amplitude=0.003, wavelength=20.0)
    runs = [simulate(table1, SimulationOptions(speed=120 / KMH, duration=1.0, method=m, rtol=1e-8, atol=1e-11),
                     track, damper=law) for m in ("dopri5", method)]
    assert all(r.success for r in runs)
    assert np.abs(runs[0]["y_c"] - runs[1]["y_c"]).max() < 1e-7
