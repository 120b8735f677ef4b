"""The time integrators against exact solutions, and the nonlinear model's behaviour."""

from dataclasses import replace

import numpy as np
import pytest
from scipy.linalg import expm

from railsim.linear.matrices import linearize
from railsim.time.records import STRAIGHT, DamperInput, StepControl, TrackInput
from railsim.time.reference import simulate_reference
from railsim.time.simulate import SimulationOptions, simulate
from railsim.linear.stability import KMH, linear_critical_speed
from railsim.inputs.track import FlatTrack, PeriodicTrack
from railsim.layout import wheelset_positions


def states(result):
    return np.hstack([result.q, result.qd])


def exact_free_response(params, options):
    A = linearize(params, options.speed).state
    x0 = options.initial_state()
    return np.array([expm(A * t) @ x0 for t in options.output_times()])


@pytest.fixture(scope="module")
def critical(table1):
    return linear_critical_speed(table1).speed


def periodic_steady_state(params, speed, eta0, wavelength):
    """The linear model's steady state on Eq. 2's track: Re(X e^{i w t}) with (i w I - A) X = G U
    from the frequency response. Returns the track, X (n_states,) complex, w [rad/s] and the
    wheelsets' track offsets [m]."""
    track = PeriodicTrack(amplitude=eta0, wavelength=wavelength)
    system = linearize(params, speed)
    n = system.mass.shape[0]
    G = np.vstack([np.zeros_like(system.input), np.linalg.solve(system.mass, system.input)])
    omega = 2 * np.pi * speed / wavelength
    x_i = track.offsets(wheelset_positions(params))
    U = np.zeros(G.shape[1], dtype=complex)
    U[:len(x_i)] = eta0 * np.exp(1j * 2 * np.pi * np.asarray(x_i) / wavelength)
    X = np.linalg.solve(1j * omega * np.eye(2 * n) - system.state, G @ U)
    return track, X, omega, x_i


@pytest.mark.parametrize("method, rtol, bound", [("dopri5", 1e-9, 1e-6), ("dop853", 1e-11, 1e-9)])
def test_linear_periodic_steady_state(table1, method, rtol, bound):
    """Eq. 2 input on the linear model: the response equals Re(X e^{i w t}) with
    (i w I - A) X = G U from the frequency response. Started on the steady state, so no
    transient; ``bound`` of the amplitude (global error ~ 10-100 x rtol; measured 1.6e-10 for
    dopri5 at rtol 1e-9 and 1.3e-13 for dop853 at 1e-11)."""
    speed, eta0, wavelength = 150 / KMH, 0.003, 25.0
    track, X, omega, x_i = periodic_steady_state(table1, speed, eta0, wavelength)
    options = SimulationOptions(speed=speed, duration=3.0, linear=True, rtol=rtol, atol=rtol * 1e-4,
                                initial=dict(zip(_state_names(), X.real)), method=method)
    result = simulate(table1, options, track)
    exact = np.real(X[None, :] * np.exp(1j * omega * result.time)[:, None])
    assert result.success
    np.testing.assert_allclose(result.track[:, 0], eta0 * np.cos(2 * np.pi * (speed * result.time + x_i[0]) / wavelength),
                               atol=1e-12 * eta0)  # the input is Eq. 2 itself
    error = np.abs(states(result) - exact).max(axis=0)
    amplitude = np.abs(X)
    assert (error <= bound * amplitude.max() + bound * amplitude).all()


def _state_names():
    from railsim.layout import sidecar

    return sidecar()["states"]


@pytest.mark.parametrize("method", ["dopri5", "dop853"])
@pytest.mark.parametrize("rtol", [1e-6, 1e-8])
def test_adaptive_error_follows_tolerance(table1, rtol, method):
    """Free response of the linear model against expm(A t) x0: the global error stays
    within 100 x rtol of the response's size (about 1600 steps accumulate local errors
    each held to rtol), the output samples read off each method's continuous extension.

    At 150 km/h the creep forces' modes (-2400 1/s) put dop853's steps at its stability limit.
    Unbounded, its steps there reach h |lambda| = 24 while the fast modes are quiet, and the
    continuous extension amplifies their content mid-step: 2.8e-4 of the response at rtol 1e-8 (scipy's
    DOP853, 5.1e-4). ``step_bound`` keeps it to h |lambda| <= 5 (1.9e-9)."""
    options = SimulationOptions(speed=150 / KMH, duration=2.0, linear=True, rtol=rtol, atol=rtol * 1e-3,
                                initial={"y_1": 0.004}, method=method)
    result = simulate(table1, options)
    exact = exact_free_response(table1, options)
    error = np.abs(states(result) - exact).max()
    assert error <= 100 * rtol * np.abs(exact).max()


def test_dop853_step_bound_is_its_radius_over_the_fastest_mode(table1):
    """step_bound: 5 / |lambda|max of the linear model's state matrix at the run's speed for dop853
    (eigenvalues from linearize, independently of fastest_modes), no bound for the other methods,
    and for the nonlinear model no longer than the linear one's (flange contact only adds k_fl)."""
    from railsim.time.simulate import step_bound

    options = SimulationOptions(speed=150 / KMH, duration=1.0, linear=True)
    fastest = np.abs(np.linalg.eigvals(linearize(table1, options.speed).state)).max()
    p = table1.vector()
    assert step_bound(p, options, "dop853") == pytest.approx(5.0 / fastest, rel=1e-12)
    assert step_bound(p, options, "dopri5") == np.inf
    assert step_bound(p, replace(options, linear=False), "dop853") <= 5.0 / fastest * (1 + 1e-12)


def test_dop853_agrees_with_dopri5_through_flange_contact(table1):
    """The nonlinear car at 230 km/h from y_1 = 9.5 mm, 0.4 mm into flange contact: the leading
    wheelset leaves it across the exact dead band's corner, which both methods locate. dop853 at
    rtol 1e-9 against dopri5 at rtol 1e-11, over 2 s: each carries a global error of 10-100 x rtol
    of the 10 mm motion (at most 1e-9 m for dop853); measured 2e-12 m."""
    delta = table1["delta_fl"]
    runs = [simulate(table1, SimulationOptions(speed=230 / KMH, duration=2.0, initial={"y_1": delta + 4e-4},
                                               method=method, rtol=rtol, atol=rtol * 1e-3))
            for method, rtol in (("dop853", 1e-9), ("dopri5", 1e-11))]
    assert all(run.success for run in runs)
    y1 = np.abs(runs[0].q[:, _state_names().index("y_1")])
    assert y1[0] > delta and y1[-1] < delta  # the corner was crossed
    assert np.abs(runs[0].q - runs[1].q).max() < 1e-9


def test_dopri5_error_shrinks_with_tolerance(table1):
    """Tolerance proportionality: 100 x tighter rtol gives at least 10 x smaller error."""
    errors = []
    for rtol in (1e-6, 1e-8):
        options = SimulationOptions(speed=150 / KMH, duration=2.0, linear=True, rtol=rtol, atol=rtol * 1e-3,
                                    initial={"y_1": 0.004})
        errors.append(np.abs(states(simulate(table1, options)) - exact_free_response(table1, options)).max())
    assert errors[1] < errors[0] / 10


def test_rk4_fourth_order(table1):
    """Halving the step divides the error by 2^4 = 16 (order 3.7 to 4.3 allowed for
    round-off and the pre-asymptotic range). Steps inside RK4's stability region: the
    stiffest eigenvalue at 150 km/h is about -2400 1/s, so h <= 2.785 / 2400 = 1.16 ms, and
    the 32 substeps of a 10 ms interval (0.31 ms) are also within the half of it that
    ``railsim.time.simulate`` asks for, so they are used as given."""
    errors = []
    for substeps in (32, 64, 128):
        options = SimulationOptions(speed=150 / KMH, duration=0.5, linear=True, method="rk4",
                                    substeps=substeps, sample_rate=100, initial={"y_1": 0.004})
        result = simulate(table1, options)
        assert result.fixed_step["substeps"] == substeps and not result.fixed_step["raised"]
        errors.append(np.abs(states(result)[-1] - exact_free_response(table1, options)[-1]).max())
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert ((orders > 3.7) & (orders < 4.3)).all(), orders


def test_dopri5_matches_radau_on_nonlinear_model(table1, critical):
    """The nonlinear model above the critical speed (saturation active) against scipy's
    Radau with the generated Jacobian: two different methods, 1e-8 m apart."""
    options = SimulationOptions(speed=critical * 1.05, duration=2.0, rtol=1e-10, atol=1e-13,
                                initial={"y_1": 0.004})
    result = simulate(table1, options)
    reference = simulate_reference(table1, options, FlatTrack(), method="Radau", rtol=1e-10, atol=1e-13)
    assert reference.success and result.success
    assert np.abs(result["y_1"] - reference.y[9]).max() < 1e-8


def test_tiny_motion_nonlinear_equals_linear(table1, critical):
    """At 1 micrometre the creep forces are far below saturation (eps - 1 ~ u / 3 ~ 1e-4)
    and the flange is far away: the two models agree to 1e-3 of the motion."""
    kwargs = dict(speed=0.9 * critical, duration=2.0, rtol=1e-10, atol=1e-16, initial={"y_1": 1e-6})
    linear = simulate(table1, SimulationOptions(linear=True, **kwargs))
    nonlinear = simulate(table1, SimulationOptions(**kwargs))
    assert np.abs(linear["y_1"] - nonlinear["y_1"]).max() < 1e-3 * 1e-6


def test_below_critical_speed_disturbance_decays(table1, critical):
    """Below the linear critical speed a 5 mm offset of wheelset 1 dies out (to 1 %)."""
    result = simulate(table1, SimulationOptions(speed=0.9 * critical, duration=20.0, initial={"y_1": 0.005}))
    assert result.success
    assert np.abs(result["y_1"][-400:]).max() < 0.01 * 0.005


def test_above_critical_speed_bounded_limit_cycle(table1, critical):
    """Above it the nonlinear model settles on a bounded limit cycle: the amplitude over
    the last two seconds equals that of the two before within 2 %, and stays inside the
    flange clearance plus the flange's elastic deflection (a wheelset never runs away)."""
    result = simulate(table1, SimulationOptions(speed=1.1 * critical, duration=30.0, initial={"y_1": 0.008}))
    assert result.success
    y = np.abs(result["y_1"])
    late, earlier = y[-400:].max(), y[-800:-400].max()
    assert late > 1e-3  # it hunts
    assert abs(late - earlier) < 0.02 * late
    assert late < table1["delta_fl"] + 0.005


def test_linear_model_diverges_above_critical_speed(table1, critical):
    """No flange, no saturation: the linear model grows until a wheelset leaves the
    physical range; the run stops there with its time and keeps only finite samples."""
    result = simulate(table1, SimulationOptions(speed=1.2 * critical, duration=20.0, linear=True,
                                                initial={"y_1": 0.005}))
    assert not result.success and "diverged" in result.message and 0 < result.t_end < 20.0
    assert np.isfinite(result.q).all() and result.time[-1] <= result.t_end


# --------------------------------------------------------------------------------------------
# rk4's step inside its stability region
# --------------------------------------------------------------------------------------------

def test_rk4_stability_radius_closed_forms():
    """On the negative real axis |R(-x)| = 1 where R(-x) = 1 (R > -1 there), i.e. the real root
    of x^3/24 - x^2/6 + x/2 - 1 = 0 (2.7853); on the imaginary axis
    |R(iy)|^2 = 1 - y^6/72 + y^8/576 = 1 at y = 2 sqrt(2). Growing modes impose nothing."""
    from railsim.time.simulate import rk4_stability_radius

    roots = np.roots([1 / 24, -1 / 6, 1 / 2, -1])
    real_root = roots[np.abs(roots.imag) < 1e-12].real[0]
    radius = rk4_stability_radius(np.array([-5.0, -1e-9 + 3j, 0.1 + 2j]))
    assert radius[0] == pytest.approx(real_root, abs=2e-3)  # the scan's resolution, 1e-3
    assert radius[1] == pytest.approx(2 * np.sqrt(2), abs=2e-3)
    assert radius[2] == np.inf


@pytest.mark.parametrize("kmh, sample_rate", [(20, 200), (200, 20)])
def test_rk4_default_step_is_stable_and_accurate(table1, kmh, sample_rate):
    """rk4 at its default 10 substeps per sample would step 0.5 ms (20 km/h) and 5 ms (200 km/h,
    20 Hz) against creep modes of -18000 and -1800 1/s: h |lambda| = 9, outside RK4's region,
    and the old runs ended 3 mm (20 km/h) and 6 mm (200 km/h) off. Now the step is raised to
    within half the stability limit. Against DOP853 at rtol 1e-11 on the same generated rhs,
    within 1 micrometre over 2 s (2e-4 of the 5 mm start): fourth order at h |lambda_slow| < 0.1."""
    options = SimulationOptions(speed=kmh / KMH, duration=2.0, method="rk4", sample_rate=sample_rate,
                                initial={"y_1": 0.005})
    result = simulate(table1, options)
    reference = simulate_reference(table1, options, FlatTrack(), method="DOP853", rtol=1e-11, atol=1e-14)
    assert result.success and reference.success
    assert np.abs(result.q - reference.y[:17].T).max() < 1e-6
    # The substeps follow from the fastest eigenvalue of A, computed here independently.
    fastest = np.abs(np.linalg.eigvals(linearize(table1, options.speed).state)).max()
    expected = int(np.ceil((1 / sample_rate) / (0.5 * 2.7853 / fastest)))
    assert result.fixed_step["raised"] and abs(result.fixed_step["substeps"] - expected) <= 1


def test_rk4_ramp_uses_the_slowest_speed(table1):
    """The creep modes scale as 1/v: over a ramp from 150 down to 20 km/h the step is set by
    20 km/h, the end of the run, as for a run at constant 20 km/h."""
    from railsim.time.simulate import fixed_step

    ramp = SimulationOptions(speed=150 / KMH, duration=1.0, acceleration=(20 - 150) / KMH, method="rk4")
    constant = SimulationOptions(speed=20 / KMH, duration=1.0, method="rk4")
    assert fixed_step(table1.vector(), ramp).substeps == fixed_step(table1.vector(), constant).substeps > 10


# --------------------------------------------------------------------------------------------
# Stiff flange contact: the corner of the dead band
# --------------------------------------------------------------------------------------------

STIFF = {"k_oy": 1e9, "k_fl": 1e9}


def test_stiff_flange_contact_error_follows_tolerance():
    """k_oy = k_fl = 1e9 N/m, wheelset 1 started 2.9 mm into the flange at 200 km/h: in 50 ms it
    leaves and meets the flange several times. Against LSODA (another method) at rtol 1e-12,
    the error of the default tolerances stays within 100 x rtol of the displacements (as for
    the smooth model above), and 100 x tighter rtol gives at least 10 x smaller errors. Before
    dopri5 ended its steps on the flange corners, the steps over the corner's jump in stiffness
    made 8e-6 m at rtol 1e-6 and 1.9e-6 m at 1e-8 (no tolerance proportionality)."""
    from railsim.parameters import load_parameter_set

    params = load_parameter_set(None, STIFF)
    base = dict(speed=200 / KMH, duration=0.05, sample_rate=1000, initial={"y_1": 0.012})
    reference = simulate_reference(params, SimulationOptions(**base), FlatTrack(), method="LSODA",
                                   rtol=1e-12, atol=1e-15)
    exact = reference.y[:17].T
    errors = []
    for rtol in (1e-6, 1e-8):
        result = simulate(params, SimulationOptions(rtol=rtol, atol=rtol * 1e-3, **base))
        assert result.success
        errors.append(np.abs(result.q - exact).max())
    assert errors[0] <= 100 * 1e-6 * np.abs(exact).max()
    assert errors[1] < errors[0] / 10


def test_wheelset_range_is_measured_from_the_track():
    """The physical range (50 mm) is about the track's centre line: wheelsets that follow a slow
    70 mm lateral bump (200 m long, allowed up to 0.1 m) are not diverged."""
    from railsim.parameters import load_parameter_set
    from railsim.inputs.track import BumpTrack

    params = load_parameter_set()
    track = BumpTrack(height=0.07, length=200.0)
    result = simulate(params, SimulationOptions(speed=100 / KMH, duration=5.0, sample_rate=50), track)
    assert result.success, result.message
    assert np.abs(result["y_1"]).max() > 0.06  # far past 50 mm from the straight line
    assert np.abs(result["y_1"] - result.track[:, 0]).max() < 0.01  # on the track all along


def test_the_passive_time_loop_is_the_full_one_without_a_law(table1):
    """``passive_integrator`` is the same source with the dampers' code left out: with no damper law
    both forms must give the same run to the last bit, and the passive one must refuse a law."""
    from railsim.inputs.damper_laws import DamperLaw, no_law
    from railsim.kernels import kernels, passive_integrator
    from railsim.time.simulate import METHODS, flange_corners

    options = SimulationOptions(speed=200 / KMH, duration=1.0, initial={"y_1": 0.003})
    track = PeriodicTrack(amplitude=0.003, wavelength=20.0)
    offsets = track.offsets(wheelset_positions(table1))
    runs = []
    for loop in (kernels().integrate, passive_integrator()):
        x0, p, offs = loop.check_run_arguments(options.initial_state(), table1.vector(), offsets)
        runs.append(loop.integrate(METHODS["dopri5"], options.output_times(), x0, False, p, options.speed, 0.0,
                                   TrackInput(track.kind, track.coeffs, track.samples, offs, STRAIGHT), DamperInput(*no_law()),
                                   StepControl(options.rtol, options.atol, 0.0, np.inf), 0.05, 1_000_000,
                                   flange_corners(table1, options)))
    assert runs[0][0] == runs[1][0] == 0
    np.testing.assert_array_equal(runs[0][3], runs[1][3])
    with pytest.raises(ValueError, match="passive"):
        passive_integrator().integrate(METHODS["dopri5"], options.output_times(), x0, False, p, options.speed, 0.0,
                                       TrackInput(track.kind, track.coeffs, track.samples, offs, STRAIGHT),
                                       DamperInput(*DamperLaw("skyhook").arrays(table1)),
                                       StepControl(options.rtol, options.atol, 0.0, np.inf), 0.05, 1_000_000,
                                       flange_corners(table1, options))


@pytest.mark.parametrize("method", ["dopri5", "dop853", "rk4", "rosenbrock", "bdf"])
def test_passive_run_records_no_semi_active_force(table1, method):
    """Without a damper law the semi-active force inputs F_d are zero at every sample (the passive
    dampers act through rho_cy in the equations, not through inputs): the records between steps are
    filled from the dense output, which writes the track's columns only."""
    track = PeriodicTrack(amplitude=0.002, wavelength=20.0)
    options = SimulationOptions(speed=200 / KMH, duration=1.0, method=method)
    history = simulate(table1, options, track=track).to_xarray()
    for name in ("F_d1", "F_d2"):
        assert np.all(history[name].values == 0.0), f"{name}: {history[name].values[:5]}"
