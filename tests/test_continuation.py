"""Continuation of periodic orbits on the Bautin normal form, with analytic answers.

In polar coordinates the system is

    r' = r (mu + r^2 - r^4),    theta' = omega + b r^2,    mu = v - V_H,

so its periodic orbits are the circles with mu = r^4 - r^2: a subcritical Hopf
point at mu = 0, a fold of cycles at mu = -1/4, r^2 = 1/2, period
T = 2 pi / (omega + b r^2), and the non-trivial Floquet multiplier
exp(T (2 r^2 - 4 r^4)) (unstable below the fold's radius, stable above it).
"""

from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from railsim.cycles import continuation
from railsim.cycles.continuation import ContinuationOptions, Flow, continue_from_hopf, continue_from_orbit

V_H = 2.0  # Hopf "speed"
OMEGA = 2 * np.pi
B = 1.0
FOLD_SPEED = V_H - 0.25
FOLD_RADIUS = np.sqrt(0.5)


def bautin_rhs(state, speed):
    """Vector field of the Bautin normal form in Cartesian coordinates.

    Parameters
    ----------
    state : ndarray, shape (2,)
        (x, y).
    speed : float
        The parameter v; mu = v - V_H.

    Returns
    -------
    ndarray, shape (2,)
    """
    x, y = state
    r2 = x * x + y * y
    g, h = speed - V_H + r2 - r2 * r2, OMEGA + B * r2
    return np.array([g * x - h * y, h * x + g * y])


def bautin_jacobian(state, speed):
    """d f / d (x, y), by hand.

    Parameters
    ----------
    state : ndarray, shape (2,)
    speed : float

    Returns
    -------
    ndarray, shape (2, 2)
    """
    x, y = state
    r2 = x * x + y * y
    g, h = speed - V_H + r2 - r2 * r2, OMEGA + B * r2
    c = 2.0 * (1.0 - 2.0 * r2)  # d g / d(r^2) times 2; d g / dx = c x, d h / dx = 2 b x
    return np.array([[g + c * x * x - 2 * B * x * y, c * x * y - h - 2 * B * y * y],
                     [h + 2 * B * x * x + c * x * y, g + 2 * B * x * y + c * y * y]])


class BautinShooting:
    """The Bautin normal form as a ``railsim.cycles.continuation.Shooting`` problem.

    Orbits start on the positive x axis (y = 0); the amplitude is max |x|.

    Attributes
    ----------
    phase_index : int
        1: y = 0 at the start.
    amplitude_index : int
        0: x is the first orbit's amplitude.
    scale : ndarray, shape (4,)
        Typical sizes of (x, y, T, v): all of order 1.
    """

    phase_index = 1
    amplitude_index = 0
    scale = np.array([1.0, 1.0, 1.0, 1.0])

    def flow(self, x0, period, speed, variational):
        """Integrate over one period, with the variational equations if asked.

        Parameters
        ----------
        x0 : ndarray, shape (2,)
        period, speed : float
        variational : bool
            Also integrate Phi' = J Phi, Phi(0) = I, and s' = J s + df/dv, s(0) = 0.

        Returns
        -------
        Flow
        """
        def rhs(_, z):
            x = z[:2]
            f = bautin_rhs(x, speed)
            if not variational:
                return f
            jac = bautin_jacobian(x, speed)
            phi, s = z[2:6].reshape(2, 2), z[6:]
            return np.concatenate([f, (jac @ phi).ravel(), jac @ s + x])  # df/dv = df/dmu = (x, y)

        start = np.concatenate([x0, np.eye(2).ravel(), np.zeros(2)]) if variational else np.asarray(x0, float)
        sol = solve_ivp(rhs, (0.0, period), start, method="DOP853", rtol=1e-11, atol=1e-13)
        if not sol.success:
            nan = np.full(2, np.nan)
            return Flow(False, sol.message, nan, nan, None, None, np.array([np.nan]))
        end = sol.y[:, -1]
        amplitude = max(abs(x0[0]), np.max(np.abs(sol.y[0])))
        return Flow(True, "", end[:2], bautin_rhs(end[:2], speed),
                    end[2:6].reshape(2, 2) if variational else None,
                    end[6:] if variational else None, np.array([amplitude]))


class FailingShooting(BautinShooting):
    """Every integration fails, as a diverging one would."""

    def flow(self, x0, period, speed, variational):
        """Return a failed ``Flow``."""
        nan = np.full(2, np.nan)
        return Flow(False, "step size too small", nan, nan, None, None, np.array([np.nan]))


class FlatJacobianShooting(BautinShooting):
    """The Bautin flow with its monodromy's departure from I divided by FLAT.

    Newton's steps come out about FLAT times too long, as where the
    distance from 1 of a nearly neutral multiplier is underestimated.
    """

    FLAT = 2.5

    def flow(self, x0, period, speed, variational):
        """``BautinShooting.flow`` with the monodromy M replaced by I + (M - I) / FLAT."""
        flow = super().flow(x0, period, speed, variational)
        if flow.monodromy is None:
            return flow
        return replace(flow, monodromy=np.eye(2) + (flow.monodromy - np.eye(2)) / self.FLAT)


def analytic_speed(r):
    """v on the circle of radius r: V_H + r^4 - r^2."""
    return V_H + r ** 4 - r ** 2


def analytic_multiplier(r, period):
    """The non-trivial Floquet multiplier exp(T (2 r^2 - 4 r^4))."""
    return np.exp(period * (2 * r ** 2 - 4 * r ** 4))


START_RADIUS = 1e-3  # the first orbit next to the Hopf point

HOPF_OPTIONS = ContinuationOptions(
    step=0.1, min_step=1e-4, max_step=0.2, speed_range=(0.5, 3.5),
    max_amplitude=1.3, max_points=200, tolerance=1e-8, max_iterations=12,
    fold_tolerance=1e-6,  # the fold's radius is off by ~ fold_tolerance / (d2v/ds2 = 4): 2.5e-7
    min_tangent_cosine=0.95)

# Up to just below V_H, so the unstable side stops before the orbits shrink to
# the equilibrium (where the shooting Jacobian is singular).
ORBIT_OPTIONS = ContinuationOptions(
    step=0.05, min_step=1e-4, max_step=0.2, speed_range=(0.5, V_H - 0.01),
    max_amplitude=1.3, max_points=200, tolerance=1e-8, max_iterations=12, fold_tolerance=1e-6,
    min_tangent_cosine=0.95)


@pytest.fixture(scope="module")
def hopf_branch():
    return continue_from_hopf(BautinShooting(), np.array([START_RADIUS, 0.0]),
                              2 * np.pi / OMEGA, V_H, HOPF_OPTIONS)


R_START = 0.9


@pytest.fixture(scope="module")
def orbit_branch():
    speed = analytic_speed(R_START)
    period = 2 * np.pi / (OMEGA + B * R_START ** 2)
    return continue_from_orbit(BautinShooting(), np.array([R_START + 0.01, 0.0]), 1.01 * period, speed,
                               ORBIT_OPTIONS)


def test_jacobian_matches_finite_differences():
    """The hand-written Jacobian, so that the monodromy below is the right one."""
    state, speed, h = np.array([0.7, -0.4]), 1.9, 1e-6
    numeric = np.column_stack([(bautin_rhs(state + h * e, speed) - bautin_rhs(state - h * e, speed)) / (2 * h)
                               for e in np.eye(2)])
    np.testing.assert_allclose(bautin_jacobian(state, speed), numeric, atol=1e-8)  # central differences: O(h^2)


def test_hopf_speed(hopf_branch):
    """The branch extrapolates to the Hopf point.

    v - V_H = -a^2 + a^4 is even in the amplitude a (as at any Hopf point), so
    a straight line through the first two orbits (a0 = 1e-3, a1) in a^2 errs
    by a0^2 a1^2 (1e-9 here, a1 = 0.026), the orbits' own speeds by ~1e-10;
    a straight line in a itself errs by a0 a1 (2.6e-5), never less than a0^2.
    """
    assert hopf_branch.hopf_speed is not None
    # Limited by the a^4 term between the first two orbits (extrapolating in a^2), see above.
    assert abs(hopf_branch.hopf_speed - V_H) < 1e-6, hopf_branch.hopf_speed - V_H


def test_hopf_branch_fold(hopf_branch):
    """One fold of cycles at mu = -1/4, r = sqrt(1/2), T = 2 pi / (omega + b / 2); it ends the stable orbits."""
    assert len(hopf_branch.folds) == 1  # the only turning point of mu = r^4 - r^2 for r > 0
    fold = hopf_branch.folds[0]
    assert fold.bounds_stable  # the orbits beyond it (r^2 > 1/2) are stable
    # |dv/ds| < 1e-6 at the located fold: v is off by ~ (1e-6)^2 / 8, r by ~ 2.5e-7.
    assert abs(fold.orbit.speed - FOLD_SPEED) < 1e-6  # quadratic in the distance to the fold
    assert abs(fold.orbit.amplitude - FOLD_RADIUS) < 1e-5  # linear in it: ~ fold_tolerance / 4
    assert abs(fold.orbit.period - 2 * np.pi / (OMEGA + B / 2)) < 1e-6  # dT/dr ~ 0.2 times the radius error
    assert hopf_branch.lowest_stable_speed() == pytest.approx(FOLD_SPEED, abs=1e-6)  # the fold is the lowest


def test_fold_is_located_superlinearly(monkeypatch):
    """The turn of the cubic through the bracket's speeds and slopes, from the two orbits either
    side of the fold: v(sigma) is smooth there, so a cubic's error is of the bracket's fourth power
    and two corrections reach |dv/ds| < 1e-6 from a bracket of about 0.1 (regula falsi on dv/ds
    alone took 4; halving the kept end's slope at every iteration, instead of only when one end is
    kept twice, 12)."""
    located = {"inside": False, "corrections": 0}
    locate, correct = continuation._locate_fold, continuation.correct

    def counted_locate(*args):
        located["inside"] = True
        try:
            return locate(*args)
        finally:
            located["inside"] = False

    def counted_correct(*args):
        located["corrections"] += located["inside"]
        return correct(*args)

    monkeypatch.setattr(continuation, "_locate_fold", counted_locate)
    monkeypatch.setattr(continuation, "correct", counted_correct)
    branch = continue_from_hopf(BautinShooting(), np.array([START_RADIUS, 0.0]), 2 * np.pi / OMEGA, V_H,
                                HOPF_OPTIONS)
    assert abs(branch.folds[0].orbit.speed - FOLD_SPEED) < 1e-6
    assert located["corrections"] <= 3  # measured 2


def test_branch_stopped_at_its_fold_ends_with_the_orbit_past_it():
    """stop_at_fold: the branch ends at the fold (r^2 = 1/2) with the first orbit beyond it, on the
    stable side (r^2 > 1/2, multiplier exp(T (2 r^2 - 4 r^4)) < 1), where runs that confirm it start."""
    branch = continue_from_hopf(BautinShooting(), np.array([START_RADIUS, 0.0]), 2 * np.pi / OMEGA, V_H,
                                replace(HOPF_OPTIONS, stop_at_fold=True))
    assert branch.outcome == "fold" and len(branch.folds) == 1
    last, before = branch.orbits[-1], branch.orbits[-2]
    assert before.amplitude < FOLD_RADIUS < last.amplitude
    assert last.stable and not before.stable
    assert last.speed > FOLD_SPEED


def test_a_fold_above_stop_below_does_not_stop_the_branch():
    """stop_at_fold with stop_below under the fold's speed (a lower stable cycle known from another
    branch): the fold is recorded, ending stable cycles, but the path goes on past it."""
    branch = continue_from_hopf(BautinShooting(), np.array([START_RADIUS, 0.0]), 2 * np.pi / OMEGA, V_H,
                                replace(HOPF_OPTIONS, stop_at_fold=True, stop_below=FOLD_SPEED - 0.01))
    assert branch.outcome in ("range", "amplitude"), branch.message
    assert len(branch.folds) == 1 and branch.folds[0].bounds_stable


def test_hopf_branch_passes_fold_and_ends(hopf_branch):
    """The path goes through the fold onto the stable side and stops at max_amplitude or the range."""
    radii = np.array([o.amplitude for o in hopf_branch.orbits])
    assert np.any(radii ** 2 < 0.5) and np.any(radii ** 2 > 0.5)  # orbits on both sides of the fold
    assert radii[0] == pytest.approx(START_RADIUS, abs=1e-12)  # the first orbit's constraint
    assert hopf_branch.outcome in ("range", "amplitude"), hopf_branch.message  # not a Newton or budget stop
    assert radii[-1] > 1.0  # it got well past the fold (max_amplitude 1.3 is reached at v = 3.17 < 3.5)


def check_orbits(orbits):
    """Every orbit against the analytic circle: speed, stability, multipliers."""
    assert orbits
    for orbit in orbits:
        r, period = orbit.amplitude, orbit.period
        assert abs(orbit.state[1]) < 1e-10  # the phase condition y0 = 0
        # The orbit is the circle through x0: r is exact up to the Newton and integration errors (~1e-10).
        assert abs(orbit.speed - analytic_speed(r)) < 1e-7, (orbit.speed, r)
        assert abs(period - 2 * np.pi / (OMEGA + B * r ** 2)) < 1e-7  # theta' = omega + b r^2
        # The trivial multiplier is 1 up to the error of x0 (~ Newton's tolerance, 1e-8) times the
        # shear of the flow over the gap to the other multiplier: ~1e-11 far from the fold, 2e-7 at
        # |r^2 - 1/2| = 0.015 (the gap closes at the fold, where M - I is a Jordan block).
        assert orbit.trivial_multiplier_error < 1e-6, (orbit.speed, r, orbit.multipliers)
        # Relative 1e-5: the same error as the trivial one; the multiplier is as small as 1e-3 at r = 1.3.
        assert orbit.leading_multiplier == pytest.approx(analytic_multiplier(r, period), rel=1e-5)
        if abs(r ** 2 - 0.5) > 1e-3:  # at the fold both multipliers are 1: the flag is decided by rounding
            assert orbit.stable == (r ** 2 > 0.5), (orbit.speed, r, orbit.multipliers)


def test_hopf_branch_orbits_are_analytic(hopf_branch):
    """Each orbit of the branch from the Hopf point is the analytic one."""
    check_orbits(hopf_branch.orbits)


def test_branch_from_orbit(orbit_branch):
    """From a perturbed stable orbit at r = 0.9: both ways along the branch, through the fold."""
    start_speed = analytic_speed(R_START)
    check_orbits(orbit_branch.orbits)
    speeds = np.array([o.speed for o in orbit_branch.orbits])
    radii = np.array([o.amplitude for o in orbit_branch.orbits])
    start = np.argmin(np.abs(speeds - start_speed))
    assert abs(speeds[start] - start_speed) < 1e-12  # the speed is held fixed while the start is corrected
    assert abs(radii[start] - R_START) < 1e-7  # the x0 = 0.91, T + 1 % guess corrected onto the circle r = 0.9
    assert np.any(speeds > start_speed + 1e-3) and np.any(speeds < start_speed - 1e-3)  # both ways in speed
    assert np.any(radii > R_START + 1e-3) and np.any(radii ** 2 < 0.5)  # up the stable side, past the fold
    assert len(orbit_branch.folds) == 1  # only the downward path meets a fold
    fold = orbit_branch.folds[0]
    assert fold.bounds_stable  # the orbits on the r = 0.9 side of it are stable
    assert abs(fold.orbit.speed - FOLD_SPEED) < 1e-6  # as from the Hopf point
    assert abs(fold.orbit.amplitude - FOLD_RADIUS) < 1e-5
    assert orbit_branch.lowest_stable_speed() == pytest.approx(FOLD_SPEED, abs=1e-6)
    # The downward path climbs the unstable side to the top of the speed range.
    assert orbit_branch.outcome == "range", orbit_branch.message


def test_failing_flow_gives_newton_outcome():
    """A flow that always fails ends the path with outcome "newton" and a message, not an exception."""
    branch = continue_from_hopf(FailingShooting(), np.array([1e-3, 0.0]), 1.0, V_H, HOPF_OPTIONS)
    assert branch.outcome == "newton"
    assert not branch.orbits and not branch.folds and branch.hopf_speed is None
    assert f"{V_H * 3.6:.3f} km/h" in branch.message  # the speed it failed at, in the module's km/h
    assert "step size too small" in branch.message  # the flow's own reason is passed on


def test_orbit_start_below_the_required_amplitude_is_degenerate():
    """A start corrected onto the circle r = 0.9 is refused when at least 0.95 is asked: no orbits."""
    speed = analytic_speed(R_START)
    period = 2 * np.pi / (OMEGA + B * R_START ** 2)
    branch = continue_from_orbit(BautinShooting(), np.array([R_START + 0.01, 0.0]), period, speed,
                                 ORBIT_OPTIONS, min_amplitude=0.95)
    assert branch.outcome == "degenerate" and not branch.orbits
    assert "0.9" in branch.message and "0.95" in branch.message  # the corrected radius and the bound


def test_unstable_orbit_start_is_degenerate_when_a_stable_one_is_asked():
    """r = 0.5 < sqrt(1/2) lies on the unstable side (multiplier exp(T (2 r^2 - 4 r^4)) = exp(T / 4) > 1)."""
    r = 0.5
    speed, period = analytic_speed(r), 2 * np.pi / (OMEGA + B * r ** 2)
    start = np.array([r + 0.01, 0.0])
    refused = continue_from_orbit(BautinShooting(), start, period, speed, ORBIT_OPTIONS, require_stable=True)
    assert refused.outcome == "degenerate" and not refused.orbits
    assert f"{analytic_multiplier(r, period):.4f}" in refused.message  # the corrected orbit's multiplier
    followed = continue_from_orbit(BautinShooting(), start, period, speed,
                                   replace(ORBIT_OPTIONS, max_points=3), both_ways=False)
    assert followed.orbits and not followed.orbits[0].stable  # the same start is followed when allowed


def test_doubling_back_is_within_half_a_step_of_an_orbit_before_the_last_three():
    """Orbits at 0, 1, ..., 5 on a line (scaled units), step 1, the path running along it: a point
    0.4 from the first, coming back along the line, is back on the branch; one 0.4 from the fourth
    is not (the last three are the path's own neighbours), nor one 0.6 from the first (more than
    half a step)."""
    passed = np.column_stack([np.arange(6.0), np.zeros(6)])
    tangents = np.tile([1.0, 0.0], (6, 1))
    back = np.array([-1.0, 0.0])  # running along the line, the other way
    assert continuation._doubles_back(passed, tangents, np.array([0.4, 0.0]), back, 1.0)
    assert continuation._doubles_back(passed, tangents, np.array([0.4, 0.0]), -back, 1.0)  # or the same way
    assert not continuation._doubles_back(passed, tangents, np.array([3.0, 0.4]), back, 1.0)
    assert not continuation._doubles_back(passed, tangents, np.array([0.0, 0.6]), back, 1.0)
    # nothing before the last three
    assert not continuation._doubles_back(passed[:3], tangents[:3], np.array([0.0, 0.0]), back, 1.0)


def test_a_path_that_crosses_near_earlier_orbits_does_not_double_back():
    """The same orbits, a point 0.4 from the first but the path crossing the line there (cos 0.3
    and 0): it passes near them and goes on. Table 1's second Hopf branch does so on its way back
    up to its fold at 214.99 km/h: near the equilibrium all small orbits lie close, and it passes
    its own first orbits at right angles (abs(cos) about 0.1); ending it there gave the first
    branch's fold, 0.09 km/h above the lowest stable cycle."""
    passed = np.column_stack([np.arange(6.0), np.zeros(6)])
    tangents = np.tile([1.0, 0.0], (6, 1))
    for crossing in (np.array([0.0, 1.0]), np.array([0.3, np.sqrt(1 - 0.09)])):
        assert not continuation._doubles_back(passed, tangents, np.array([0.4, 0.0]), crossing, 1.0)


ISOLA_CENTRE, ISOLA_RADIUS, ISOLA_R2 = 1.5, 0.2, 0.5  # the closed curve (mu - c)^2 + (r^2 - R2)^2 = rho^2


def isola_rhs(state, speed):
    """The isola's vector field (``IsolaShooting``) in Cartesian coordinates, and the parts of its
    derivatives: g, h and 2 dg/d(r^2)."""
    x, y = state
    r2 = x * x + y * y
    g, h = ISOLA_RADIUS ** 2 - (speed - ISOLA_CENTRE) ** 2 - (r2 - ISOLA_R2) ** 2, OMEGA + B * r2
    return np.array([g * x - h * y, h * x + g * y]), g, h, -4.0 * (r2 - ISOLA_R2)


class IsolaShooting(BautinShooting):
    """A closed branch: r' = r g, g = rho^2 - (v - c)^2 - (r^2 - R2)^2, theta' = omega + b r^2.

    Its periodic orbits, the circles of radius r with (v - c, r^2 - R2) on a circle of radius rho,
    form an isola between two folds (v = c -+ rho); a path along it comes back to where it began.
    """

    def flow(self, x0, period, speed, variational):
        """``BautinShooting.flow`` of this vector field."""
        def rhs(_, z):
            f, g, h, c = isola_rhs(z[:2], speed)
            if not variational:
                return f
            x, y = z[:2]
            jac = np.array([[g + c * x * x - 2 * B * x * y, c * x * y - h - 2 * B * y * y],
                            [h + 2 * B * x * x + c * x * y, g + 2 * B * x * y + c * y * y]])
            phi, s = z[2:6].reshape(2, 2), z[6:]
            return np.concatenate([f, (jac @ phi).ravel(), jac @ s - 2 * (speed - ISOLA_CENTRE) * z[:2]])

        start = np.concatenate([x0, np.eye(2).ravel(), np.zeros(2)]) if variational else np.asarray(x0, float)
        sol = solve_ivp(rhs, (0.0, period), start, method="DOP853", rtol=1e-11, atol=1e-13)
        end = sol.y[:, -1]
        return Flow(sol.success, sol.message, end[:2], isola_rhs(end[:2], speed)[0],
                    end[2:6].reshape(2, 2) if variational else None, end[6:] if variational else None,
                    np.array([max(abs(x0[0]), np.max(np.abs(sol.y[0])))]))


def test_a_closed_branch_ends_where_it_comes_back():
    """From an orbit of the isola, the path goes round it, through both folds, and ends "reversed"
    where it runs onto its first orbits again, not at the point budget."""
    r2 = ISOLA_R2 + ISOLA_RADIUS  # the top of the isola, at v = c
    r = np.sqrt(r2)
    period = 2 * np.pi / (OMEGA + B * r2)
    branch = continue_from_orbit(IsolaShooting(), np.array([r, 0.0]), period, ISOLA_CENTRE,
                                 replace(ORBIT_OPTIONS, speed_range=(0.5, 3.5)), both_ways=False)
    assert branch.outcome == "reversed", branch.message
    assert len(branch.folds) == 2  # v = c - rho and v = c + rho
    assert sorted(f.orbit.speed for f in branch.folds) == pytest.approx(
        [ISOLA_CENTRE - ISOLA_RADIUS, ISOLA_CENTRE + ISOLA_RADIUS], abs=1e-6)
    radii = np.array([o.amplitude for o in branch.orbits])
    assert radii.min() ** 2 == pytest.approx(ISOLA_R2 - ISOLA_RADIUS, abs=0.05)  # it went all the way round


def test_backtracking_newton_closes_the_orbit_where_full_steps_overshoot(monkeypatch):
    """At a fixed speed on the stable circle r = 0.9 (radial multiplier exp(T (2 r^2 - 4 r^4)) = 0.42),
    with a monodromy's departure from I 2.5 times too small, a full step turns a radial error e into
    about e - 2.5 e = -1.5 e: plain Newton (without Anderson's extrapolation) does not converge.
    Halving the steps that make the residual grow (e - 1.25 e = -0.25 e) reaches the analytic orbit
    (r, T = 2 pi / (omega + b r^2)); the error is of the order of the last step (below the 1e-8
    tolerance)."""
    speed, period = analytic_speed(R_START), 2 * np.pi / (OMEGA + B * R_START ** 2)
    guess = np.array([R_START + 0.01, 0.0, 1.01 * period, speed])
    constraint = (np.array([0.0, 0.0, 0.0, 1.0]), speed)  # the speed held
    options = replace(ORBIT_OPTIONS, max_iterations=60, noise_residual=1e-10)  # the flow is exact to ~1e-11
    with monkeypatch.context() as patch:
        patch.setattr(continuation, "ANDERSON_BELOW", 0.0)
        with pytest.raises(continuation.NewtonFailure):
            continuation.correct(FlatJacobianShooting(), guess, constraint, None, options)
    z, _, _, iterations = continuation.correct(FlatJacobianShooting(), guess, constraint, None,
                                               replace(options, backtrack=True))
    assert z[0] == pytest.approx(R_START, abs=1e-7) and abs(z[1]) < 1e-7
    assert z[2] == pytest.approx(period, rel=1e-7) and z[3] == speed


def test_anderson_extrapolation_closes_the_orbit_the_chord_overshoots():
    """The same overshooting iteration (a radial error e becomes about -1.5 e per step: linear, along
    one direction) is what Anderson's extrapolation of the chord's corrections undoes: over two
    corrections g_1 = -1.5 g_0 it moves by g_1 / 2.5, onto the fixed point. Without backtracking,
    from 0.001 off (below ANDERSON_BELOW, so every correction after the first is extrapolated), it
    reaches the analytic orbit."""
    speed, period = analytic_speed(R_START), 2 * np.pi / (OMEGA + B * R_START ** 2)
    guess = np.array([R_START + 0.001, 0.0, 1.001 * period, speed])
    constraint = (np.array([0.0, 0.0, 0.0, 1.0]), speed)
    options = replace(ORBIT_OPTIONS, max_iterations=60, noise_residual=1e-10)
    z, _, _, iterations = continuation.correct(FlatJacobianShooting(), guess, constraint, None, options)
    assert z[0] == pytest.approx(R_START, abs=1e-7) and abs(z[1]) < 1e-7
    assert z[2] == pytest.approx(period, rel=1e-7) and z[3] == speed
    assert iterations < 10  # against none converging without it


def test_the_lowest_sustained_speed_counts_only_stable_cycles_of_the_amplitude_asked():
    """Hand-made branch: stable orbits of 0.4 mm at 115 km/h and 6 mm at 150 km/h, an unstable one of
    8 mm at 140 km/h, and a fold ending stable 5 mm cycles at 145 km/h. Above 1 mm the lowest
    sustained cycle is the fold's (145), above 5.5 mm the 6 mm orbit's (150), above 7 mm none (the 8 mm
    orbit is unstable); with no threshold the 0.4 mm orbit's 115 km/h."""
    from railsim.cycles.continuation import Branch, Fold, Orbit
    from railsim.units import KMH

    def orbit(kmh, mm, stable):
        multipliers = np.array([1.0, 0.5 if stable else 1.5, 0.1], dtype=complex)
        return Orbit(kmh / KMH, 0.2, np.zeros(3), np.array([mm * 1e-3]), np.diag(multipliers), 0.0)

    branch = Branch(orbits=[orbit(115, 0.4, True), orbit(150, 6.0, True), orbit(140, 8.0, False)],
                    folds=[Fold(orbit(145, 5.0, False), True)])
    assert branch.lowest_stable_speed() * KMH == pytest.approx(115)
    assert branch.lowest_stable_speed(1e-3) * KMH == pytest.approx(145)
    assert branch.lowest_stable_speed(5.5e-3) * KMH == pytest.approx(150)
    assert branch.lowest_stable_speed(7e-3) is None
