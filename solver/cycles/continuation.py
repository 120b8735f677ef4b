"""Pseudo-arclength continuation of periodic orbits by single shooting.

The unknowns are z = (x0, T, v): a point of the orbit, its period and the
speed. The orbit satisfies

    phi(x0, T, v) - x0 = 0        (n equations: it closes after one period)
    x0[phase_index]   = 0         (phase condition: start where that rate is 0)

and the branch is followed in the arclength s of the scaled unknowns: from a
point z_k with unit tangent t_k, the predictor z_k + ds t_k + ds^2 k_k / 2
(k_k the branch's curvature, from the last step's turn of the tangent) is
corrected by Newton's method on the equations above plus
t_k . (z - z_pred) = 0. The
Jacobian is [[M - I, f(x(T)), dphi/dv], [e_phase, 0, 0]] with the monodromy
matrix M from the variational equations. Newton starts with the Jacobian of
the last orbit (a chord iteration, one plain flow per iterate, its small
corrections extrapolated by Anderson's method) and takes a fresh one when
that stalls; a step whose chord stalls more than
``max_stalls`` times is taken again shorter (from a predictor that far off,
Newton can land on a branch that runs close by).

The Floquet multipliers are the eigenvalues of M; one of them is 1 (the
phase shift along the orbit), the orbit is stable when all others lie inside
the unit circle. For an orbit with a symmetry S, x(t + T/2) = S x(t), the
problem may shoot over half a period (``Flow.half_period``): phi is then
S x(T/2), the equations above hold with it, M becomes H = S Phi(T/2), and the
orbit's monodromy matrix is H^2.

A fold of cycles is where dv/ds changes sign; it is located on the step from
the last orbit before it, each iterate where the cubic through the bracket's
speeds and slopes turns (``_locate_fold``).

The problem is any object with the attributes and method of ``Shooting``;
the vehicle's is ``railsim.cycles.hopf.VehicleShooting``.
"""

import warnings
from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import Protocol

import numpy as np
from scipy.linalg import LinAlgWarning, lu_factor, lu_solve

from railsim.errors import NumericalError
from railsim.units import KMH


class Shooting(Protocol):
    """What continuation needs from a system.

    Attributes
    ----------
    phase_index : int
        State component whose value is 0 at the start of every orbit.
    amplitude_index : int
        State component held at its starting value on the first orbit next
        to a Hopf point (it sets the size of that orbit).
    scale : ndarray, shape (n + 2,)
        Typical sizes of (x0, T, v) for the norms and the arclength.
    """

    phase_index: int
    amplitude_index: int
    scale: np.ndarray

    def flow(self, x0, period, speed, variational):
        """Return a ``Flow`` over one ``period`` from ``x0`` at ``speed``."""


@dataclass
class Flow:
    """The end of one integration over T.

    Attributes
    ----------
    ok : bool
    message : str
        Why it failed, if it did.
    x_end, f_end : ndarray, shape (n,)
        x(T) and x'(T).
    monodromy : ndarray, shape (n, n) or None
        d x(T) / d x0.
    speed_sensitivity : ndarray, shape (n,) or None
        d x(T) / dv.
    amplitudes : ndarray, shape (k,)
        Largest abs(value) over the orbit of each of the k measured components;
        the orbit's amplitude is the largest of them.
    half_period : bool
        The map is the half-period map x0 -> S x(T/2) of an orbit with the symmetry
        x(t + T/2) = S x(t), S^2 = I, S commuting with the flow: ``x_end`` is S x(T/2), its
        derivatives those of S x(T/2) (``f_end`` with respect to T), and the orbit's monodromy
        matrix, S Phi(T/2) S Phi(T/2), is the square of ``monodromy``.
    """

    ok: bool
    message: str
    x_end: np.ndarray
    f_end: np.ndarray
    monodromy: np.ndarray | None
    speed_sensitivity: np.ndarray | None
    amplitudes: np.ndarray
    half_period: bool = False


@dataclass(frozen=True)
class Orbit:
    """One periodic orbit of the branch.

    Attributes
    ----------
    speed : float
        [m/s].
    period : float
        [s].
    state : ndarray, shape (n,)
        x0, the point of the orbit where x[phase_index] = 0.
    amplitudes : ndarray, shape (k,)
        Largest abs(value) of each measured component over the orbit.
    monodromy : ndarray, shape (n, n)
        The Jacobian of the orbit's map (``Flow.monodromy``).
    arclength : float
        Along the branch, in scaled units.
    half_period : bool
        The map is a half-period map (``Flow.half_period``).
    """

    speed: float
    period: float
    state: np.ndarray
    amplitudes: np.ndarray
    monodromy: np.ndarray
    arclength: float
    half_period: bool = False

    @property
    def amplitude(self):
        """The largest of ``amplitudes``."""
        return float(np.max(self.amplitudes))

    @cached_property
    def multipliers(self):
        """Floquet multipliers, largest modulus first, ndarray of complex, shape (n,): computed when
        first asked for (most orbits' stability is never asked: the lowest stable speed looks at the
        orbits in order of speed)."""
        values = np.linalg.eigvals(self.monodromy)
        if self.half_period:
            values = values ** 2
        return values[np.argsort(-np.abs(values))]

    @property
    def trivial_multiplier_error(self):
        """abs(mu - 1) of the multiplier closest to 1 (0 in exact arithmetic)."""
        return float(np.min(np.abs(self.multipliers - 1.0)))

    @cached_property
    def leading_multiplier(self):
        """Largest abs(mu) among the multipliers other than the trivial one (computed once)."""
        others = np.delete(self.multipliers, np.argmin(np.abs(self.multipliers - 1.0)))
        return float(np.max(np.abs(others)))

    @property
    def stable(self):
        """Every multiplier but the trivial one inside the unit circle."""
        return self.leading_multiplier < 1.0


@dataclass(frozen=True)
class Fold:
    """A fold of cycles: the orbit where dv/ds = 0.

    Attributes
    ----------
    orbit : Orbit
    bounds_stable : bool
        One of the orbits next to it is stable: the stable cycles end here.
    """

    orbit: Orbit
    bounds_stable: bool


@dataclass
class Branch:
    """A branch of periodic orbits from a Hopf point.

    Attributes
    ----------
    orbits : list of Orbit
        In the order followed.
    folds : list of Fold
        Folds of cycles, located to ``fold_tolerance``.
    hopf_speed : float or None
        The speed at zero amplitude, extrapolated from the first three orbits [m/s].
    outcome : str
        Why the path ended: "range" (left the speed range), "fold" (stopped
        at a fold, on request), "reversed" (it came back onto orbits it had
        passed, running along them: where branches meet, or a closed branch
        closes), "amplitude" (the
        orbit left the physical range), "points" (the point budget was
        spent), "newton" (Newton failed at the smallest step, or an
        integration failed), "degenerate" (an orbit found otherwise
        corrected to one smaller than asked, or unstable when a stable one
        was asked for).
    message : str
        The outcome in words, with where it happened.
    rejected : Orbit or None
        "degenerate": the corrected start orbit that was refused.
    exit_speed : float or None
        "range": the speed of the first orbit outside the range [m/s] (not kept in ``orbits``).
    """

    orbits: list = field(default_factory=list)
    folds: list = field(default_factory=list)
    hopf_speed: float | None = None
    outcome: str = ""
    message: str = ""
    rejected: Orbit | None = None
    exit_speed: float | None = None

    def left_below(self, vmin):
        """True if the path left the speed range through its bottom ``vmin`` [m/s]: its cycles below,
        stable ones among them perhaps, are not followed."""
        return self.outcome == "range" and self.exit_speed < vmin

    def lowest_stable_speed(self, min_amplitude=0.0):
        """The lowest speed of a stable orbit or of a fold that ends stable ones [m/s], of amplitude
        at least ``min_amplitude`` [m], or None."""
        folds = [f.orbit.speed for f in self.folds if f.bounds_stable and f.orbit.amplitude >= min_amplitude]
        lowest = min(folds, default=np.inf)
        for orbit in sorted(self.orbits, key=lambda o: o.speed):  # the first stable one, by speed
            if orbit.speed >= lowest:
                break
            if orbit.amplitude >= min_amplitude and orbit.stable:
                lowest = orbit.speed
                break
        return None if lowest == np.inf else lowest


@dataclass(frozen=True)
class ContinuationOptions:
    """Step control and stopping rules.

    Attributes
    ----------
    step, min_step, max_step : float
        Arclength steps in scaled units.
    speed_range : tuple of float
        (vmin, vmax) [m/s]; the path ends when it leaves it.
    max_amplitude : float
        The path ends when the amplitude exceeds it [m].
    max_points : int
    tolerance : float
        Newton stops when the scaled correction is below it, or when the
        scaled residual, below ``noise_residual``, no longer halves between
        iterations with fresh Jacobians.
    noise_residual : float
        The residual the flow's own error can leave (scaled).
    max_iterations : int
        Newton iterations per point before the step is halved.
    max_correction : float
        Longest Newton correction taken at once (scaled); longer ones are
        shortened to it.
    fold_tolerance : float
        abs(dv/ds) at a located fold (scaled); with ``stop_at_fold``, LOOSE_FOLD
        times it at a fold that ends no stable cycles (it neither ends the
        branch nor is an answer).
    min_tangent_cosine : float
        A step is retried shorter when the tangent turns by more than the
        angle of this cosine, so that the path does not jump between
        branches that lie close; the next step is no longer than the one
        whose turn, at the curvature of the last step, is TURN_SHARE of
        that angle (fewer steps taken again).
    stop_at_fold : bool
        End the branch at its first fold next to stable cycles below
        ``stop_below``, with the first orbit past it (on its stable side,
        where runs that confirm the fold start).
    stop_below : float
        [m/s]; with ``stop_at_fold``, a fold at or above it does not end the
        branch (the lowest stable cycle of branches followed before: such a
        fold cannot lower the nonlinear critical speed).
    max_stalls : int or None
        A step along the branch is retried shorter when its Newton iteration
        needs a fresh Jacobian more often than this (None: no limit). The
        predictor then lay outside the region where Newton converges fast,
        and a long step from there can land on a branch that runs close by
        (Table 1's second Hopf branch passes close to the first one's near
        215 km/h).
    backtrack : bool
        Newton takes a step that made the residual grow again, shorter
        (``correct``). Set for an orbit corrected from a simulation; along
        a branch the predictor is close, and backtracking at the flow's
        noise would shrink the steps to a crawl.
    """

    step: float = 0.3
    min_step: float = 1e-4
    max_step: float = 3.0
    speed_range: tuple = (1.0, 200.0)
    max_amplitude: float = 0.05
    max_points: int = 400
    tolerance: float = 1e-5
    noise_residual: float = 1e-5
    max_iterations: int = 12
    max_correction: float = 0.5
    fold_tolerance: float = 1e-4
    min_tangent_cosine: float = 0.95
    stop_at_fold: bool = False
    stop_below: float = np.inf
    max_stalls: int | None = 1
    backtrack: bool = False


REVERSAL_COSINE = 0.9  # a point near an earlier orbit doubles back where their tangents are this parallel
TURN_SHARE = 0.8  # at the last step's curvature, the next step's tangent turns at most this share of the limit
LOOSE_FOLD = 100  # with stop_at_fold, a fold that ends no stable cycles is located to this times fold_tolerance
MIN_SHARE = 1 / 16  # the shortest share of a Newton step tried where the residual grows
# The chord's iterates are extrapolated (Anderson) over the last ANDERSON_DEPTH corrections once
# they are below ANDERSON_BELOW (scaled: near the orbit, where the chord's map is nearly linear).
ANDERSON_DEPTH = 2
ANDERSON_BELOW = 1e-2


class NewtonFailure(NumericalError):
    """Newton's method did not converge; ``str`` says where."""


def _jacobian(problem, x0, flow):
    n = x0.size
    jac = np.zeros((n + 1, n + 2))
    jac[:n, :n] = flow.monodromy - np.eye(n)
    jac[:n, n] = flow.f_end
    jac[:n, n + 1] = flow.speed_sensitivity
    jac[n, problem.phase_index] = 1.0
    return jac


def _residual(x0, flow, phase_index):
    return np.append(flow.x_end - x0, x0[phase_index])


def _tangent(jac, scale, previous=None):
    """Unit null vector of the scaled (n+1, n+2) Jacobian, oriented like ``previous``.

    Raises NewtonFailure if the Jacobian is not finite (the variational equations overflowed).
    """
    scaled = jac * scale
    if not np.all(np.isfinite(scaled)):
        raise NewtonFailure("the shooting Jacobian is not finite (the variational equations overflowed)")
    if previous is not None:
        # The null vector from [scaled; previous] t = (0, ..., 0, 1), one LU (an SVD costs 10x as
        # much); t . previous = 1 orients it. The SVD where that system is singular.
        try:
            tangent = np.linalg.solve(np.vstack([scaled, previous]), np.eye(scaled.shape[1])[-1])
        except np.linalg.LinAlgError:
            tangent = None
        if tangent is not None and np.all(np.isfinite(tangent)):
            return tangent / np.linalg.norm(tangent)
    try:
        _, _, vt = np.linalg.svd(scaled)
    except np.linalg.LinAlgError as exc:
        raise NewtonFailure(f"the shooting Jacobian has no tangent ({exc})") from None
    tangent = vt[-1]
    if previous is not None and tangent @ previous < 0:
        tangent = -tangent
    return tangent


def _flow(problem, z, variational):
    n = z.size - 2
    flow = problem.flow(z[:n], z[n], z[n + 1], variational)
    if not flow.ok:
        raise NewtonFailure(f"the integration at {z[n + 1] * KMH:.3f} km/h, period {z[n]:.4f} s "
                            f"failed ({flow.message})")
    return flow


def correct(problem, z_guess, constraint, jac_guess, options, max_stalls=None):
    """Newton's method on the shooting equations plus one scalar constraint.

    With ``options.backtrack``, a step after which the residual grows
    (above ``noise_residual``), or the integration fails, overshot: it is
    taken again from the iterate before it, halved, with a fresh Jacobian
    there. Where a second Floquet multiplier is near 1 the Jacobian is
    nearly singular, its smallest singular value no better known than the
    flow's error, and a full step along that direction can throw the
    iterate off the orbit.

    Parameters
    ----------
    problem : Shooting
    z_guess : ndarray, shape (n + 2,)
    constraint : tuple (row, target)
        The last equation, row . (z / scale) = target, row of shape (n + 2,).
    jac_guess : ndarray, shape (n + 1, n + 2) or None
        Jacobian to start the chord iteration with; None takes a fresh one.
    options : ContinuationOptions
    max_stalls : int, optional
        NewtonFailure when a fresh Jacobian is needed (the chord stalls, or a
        correction is cut to ``max_correction``) more often than this.

    Returns
    -------
    z : ndarray, shape (n + 2,)
    flow : Flow
        With the monodromy matrix at z.
    jac : ndarray, shape (n + 1, n + 2)
        The Jacobian at z.
    iterations : int
    """
    scale = problem.scale
    n = z_guess.size - 2
    rows = np.append(scale[:n], scale[problem.phase_index])  # equation scales
    row, target = constraint
    z = z_guess.copy()
    jac = jac_guess
    last_norm = last_residual = np.inf
    base, base_size, share, retry = None, np.inf, 1.0, False  # the last iterate whose residual fell; the step's share
    base_flow = reuse = None  # base's flow where it has the monodromy; the one to take again on a retry
    factor = None  # LU of the scaled Newton matrix
    stalls = 0
    history = []
    for iteration in range(1, options.max_iterations + 1):
        fresh = jac is None
        try:
            flow = reuse if reuse is not None else _flow(problem, z, fresh)
            residual = np.append(_residual(z[:n], flow, problem.phase_index) / rows, row @ (z / scale) - target)
            size = np.linalg.norm(residual)
        except NewtonFailure:
            if base is None or not options.backtrack:
                raise
            size = np.inf
        if options.backtrack and not retry and base is not None and size > max(base_size, options.noise_residual):
            if share / 2 < MIN_SHARE:
                raise NewtonFailure(f"the residual near {z[n + 1] * KMH:.3f} km/h grows after every step, down to "
                                    f"{share:g} of the Newton step") from None
            z, jac, last_norm, share, retry, reuse = base, None, np.inf, share / 2, True, base_flow
            continue
        reuse = None
        share = share if retry else min(1.0, 2 * share)
        retry = False
        if fresh:
            jac = _jacobian(problem, z[:n], flow)
        if fresh and size < options.noise_residual and size > 0.5 * last_residual:
            # The residual has stopped falling at the integration's noise: where a second
            # multiplier is near 1 the corrections then only amplify that noise.
            return z, flow, jac, iteration
        last_residual = size if fresh else last_residual
        base, base_size, base_flow = z.copy(), size, flow if fresh else None
        if fresh or factor is None:  # the chord's matrix, factored once for its iterations
            factor = _factor(np.vstack([jac * scale / rows[:, None], row]), z[n + 1])
        step = lu_solve(factor, -residual, check_finite=False)
        if not np.all(np.isfinite(step)):
            raise NewtonFailure(f"the Newton step near {z[n + 1] * KMH:.3f} km/h is not finite")
        step *= share
        norm = np.linalg.norm(step)
        if fresh:
            history = []  # the chord's iterates with this factor: (z / scale, its correction)
        history.append((z / scale, step))
        if len(history) > 1 and norm < ANDERSON_BELOW and not options.backtrack:
            step = _anderson(history[-(ANDERSON_DEPTH + 1):])
        if norm > options.max_correction:  # far from the orbit: a damped step, then a fresh Jacobian
            step *= options.max_correction / norm
            z = z + step * scale
            jac, last_norm = None, np.inf
            stalls += 1
            _check_stalls(stalls, max_stalls, z[n + 1])
            continue
        z = z + step * scale
        if norm < options.tolerance:
            flow = _flow(problem, z, True)
            return z, flow, _jacobian(problem, z[:n], flow), iteration
        if norm > 0.5 * last_norm and not fresh:
            jac = None  # the chord iteration stalls: a fresh Jacobian at the next iterate
            stalls += 1
            _check_stalls(stalls, max_stalls, z[n + 1])
        last_norm = norm
    raise NewtonFailure(f"Newton did not converge in {options.max_iterations} iterations "
                        f"near {z[n + 1] * KMH:.3f} km/h (last correction {last_norm:.2e}, scaled)")


def _anderson(history):
    """The next correction of a fixed-point iteration by Anderson's extrapolation (type II, no mixing).

    ``history`` holds the last k + 1 iterates u_j (scaled z) with their corrections g_j (the chord's
    Newton steps from them): with the differences dU, dG of consecutive ones, gamma minimises
    |g_k - dG gamma|, and the iteration moves by g_k - (dU + dG) gamma. On a linear iteration
    whose error is contracted by -0.24 along nearly one direction (Table 1's branches: successive
    chord corrections anti-parallel, cosine -0.99), this removes that component, which the chord
    otherwise takes an iteration per factor 4 to shed.
    """
    u = np.array([h[0] for h in history])
    g = np.array([h[1] for h in history])
    du, dg = np.diff(u, axis=0).T, np.diff(g, axis=0).T
    gamma = np.linalg.lstsq(dg, g[-1], rcond=None)[0]
    return g[-1] - (du + dg) @ gamma


def _check_stalls(stalls, max_stalls, speed):
    """NewtonFailure once ``stalls`` fresh Jacobians exceed ``max_stalls`` (None: no limit)."""
    if max_stalls is not None and stalls > max_stalls:
        raise NewtonFailure(f"Newton needed a fresh Jacobian {stalls} times near {speed * KMH:.3f} km/h")


def _factor(matrix, speed):
    """LU factors of the scaled Newton matrix (``lu_factor``); NewtonFailure if it is singular or not finite."""
    if not np.all(np.isfinite(matrix)):
        raise NewtonFailure(f"the Newton matrix near {speed * KMH:.3f} km/h is not finite")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LinAlgWarning)  # an exactly singular matrix: refused below
        factor = lu_factor(matrix, check_finite=False)
    if not np.all(np.diag(factor[0])):
        raise NewtonFailure(f"the Newton step near {speed * KMH:.3f} km/h has no solution (singular matrix)")
    return factor


def _orbit(z, flow, arclength):
    n = z.size - 2
    return Orbit(float(z[n + 1]), float(z[n]), z[:n].copy(), np.array(flow.amplitudes, dtype=float),
                 flow.monodromy, float(arclength), flow.half_period)


def _first_orbit(problem, z, row, target, options, toward):
    """Correct z with one constraint, and the unit tangent there with tangent . toward > 0."""
    z, flow, jac, _ = correct(problem, z, (row, target), None, options)
    return z, flow, jac, _tangent(jac, problem.scale, toward)


def continue_from_hopf(problem, x0, period, speed, options, progress=None):
    """Follow the branch of periodic orbits born at a Hopf point.

    Parameters
    ----------
    problem : Shooting
    x0 : ndarray, shape (n,)
        A small orbit's start point: the real part of the critical
        eigenvector, scaled small, with x0[phase_index] = 0; the first orbit
        keeps x0[amplitude_index].
    period, speed : float
        2 pi / omega [s] and the Hopf speed [m/s].
    options : ContinuationOptions
    progress : callable, optional
        Called as ``progress(orbit)`` after each orbit.

    Returns
    -------
    Branch
        Starting next to the Hopf point, growing in amplitude; ``hopf_speed``
        extrapolated to zero amplitude.
    """
    n = x0.size
    row = np.zeros(n + 2)
    row[problem.amplitude_index] = 1.0
    try:
        start = _first_orbit(problem, np.concatenate([x0, [period, speed]]), row,
                             x0[problem.amplitude_index] / problem.scale[problem.amplitude_index], options, row)
    except NewtonFailure as failure:
        return Branch(outcome="newton", message=f"no orbit next to the Hopf point: {failure}")
    branch = _follow(problem, *start, options, progress)
    if len(branch.orbits) >= 3:
        # v = v_H + c1 a + c2 a^2 through the first three orbits: c1 = 0 at a smooth
        # Hopf point, c1 != 0 where the nonlinearity is |a| a (creep saturation).
        amplitudes = np.array([o.amplitude for o in branch.orbits[:3]])
        speeds = np.array([o.speed for o in branch.orbits[:3]])
        branch.hopf_speed = float(np.linalg.solve(np.vander(amplitudes, 3, increasing=True), speeds)[0])
    return branch


def continue_from_orbit(problem, x0, period, speed, options, progress=None, both_ways=True, min_amplitude=0.0,
                        require_stable=False):
    """Follow the branch through an orbit found otherwise (a simulation's limit cycle).

    Parameters
    ----------
    problem : Shooting
    x0 : ndarray, shape (n,)
        A point near the orbit with x0[phase_index] close to 0.
    period, speed : float
        Estimated period [s] and the speed it was found at [m/s] (kept fixed
        while the orbit is corrected).
    options : ContinuationOptions
    progress : callable, optional
    both_ways : bool
        Also follow the branch toward higher speeds.
    min_amplitude : float
        The corrected orbit must have at least this amplitude; a smaller one
        (Newton drawn to the equilibrium, which closes for any period) ends
        the branch with outcome "degenerate" and no orbits.
    require_stable : bool
        So does an unstable corrected orbit (a simulation settles only on
        stable cycles: Newton went to another one).

    Returns
    -------
    Branch
        In order of arclength: from the high-speed end (if ``both_ways``)
        through the orbit down the decreasing-speed side.
    """
    n = x0.size
    row = np.zeros(n + 2)
    row[n + 1] = 1.0
    try:
        z, flow, jac, down = _first_orbit(problem, np.concatenate([x0, [period, speed]]), row,
                                          speed / problem.scale[n + 1],
                                          replace(options, max_iterations=4 * options.max_iterations, backtrack=True),
                                          -row)
    except NewtonFailure as failure:
        return Branch(outcome="newton", message=f"the simulated cycle does not close: {failure}")
    first = _orbit(z, flow, 0.0)
    if not first.amplitude >= min_amplitude:
        return Branch(outcome="degenerate", rejected=first,
                      message=f"the corrected orbit's amplitude {first.amplitude:.3g} is below {min_amplitude:.3g}: "
                              "Newton left the cycle it started on")
    if require_stable and not first.stable:
        return Branch(outcome="degenerate", rejected=first,
                      message=f"the corrected orbit is unstable (leading Floquet multiplier "
                              f"{first.leading_multiplier:.4f}): Newton left the cycle it started on")
    lower = _follow(problem, z, flow, jac, down, options, progress)
    if not both_ways:
        return lower
    upper = _follow(problem, z, flow, jac, -down, options, progress)
    folds = list(lower.folds)
    folds += [fold for fold in upper.folds if _is_new(fold.orbit, folds)]
    return Branch(orbits=upper.orbits[:0:-1] + lower.orbits, folds=folds, outcome=lower.outcome,
                  message=f"{lower.message}; upward: {upper.message}", exit_speed=lower.exit_speed)


def _follow(problem, z, flow, jac, tangent, options, progress):
    """Pseudo-arclength steps from a corrected orbit z along ``tangent``."""
    scale = problem.scale
    n = z.size - 2
    branch = Branch()
    vmin, vmax = options.speed_range
    arclength = 0.0
    orbit = _orbit(z, flow, arclength)
    branch.orbits.append(orbit)
    passed = np.empty((options.max_points, z.size))  # the orbits' z / scale, in order
    passed_tangents = np.empty_like(passed)  # and their unit tangents
    passed[0], passed_tangents[0] = z / scale, tangent
    if progress:
        progress(orbit)
    ds = options.step
    curvature = np.zeros_like(tangent)  # of the branch at z, from the last step's turn (scaled)
    while True:
        if len(branch.orbits) >= options.max_points:
            branch.outcome, branch.message = "points", f"stopped after {options.max_points} orbits"
            break
        try:
            z_new, flow_new, jac_new, iterations = correct(
                problem, z + (ds * tangent + 0.5 * ds ** 2 * curvature) * scale,
                (tangent, tangent @ (z / scale) + ds), jac, options, options.max_stalls)
            tangent_new = _tangent(jac_new, scale, tangent)
        except NewtonFailure as failure:
            if ds / 2 < options.min_step:
                branch.outcome = "newton"
                branch.message = f"{failure}; the arclength step {ds:.2e} cannot be halved further"
                break
            ds /= 2
            continue
        turn_cosine, step = tangent_new @ tangent, ds
        if turn_cosine < options.min_tangent_cosine and ds / 2 >= options.min_step:
            ds /= 2  # the branch turns sharply (or another one is near): a shorter step
            continue
        new = _orbit(z_new, flow_new, arclength + ds)
        if np.sign(tangent_new[n + 1]) != np.sign(tangent[n + 1]) and tangent[n + 1] != 0:
            bounds_stable = orbit.stable or new.stable
            # With stop_at_fold, a fold that ends no stable cycles neither ends the branch nor is an answer
            tolerance = options.fold_tolerance * (LOOSE_FOLD if options.stop_at_fold and not bounds_stable else 1)
            fold = _locate_fold(problem, z, tangent, jac, (ds, z_new[n + 1], tangent_new), arclength, options,
                                tolerance)
            slope = tolerance * scale[n + 1]  # the located fold's abs(dv/ds) at most [m/s per unit arclength]
            if fold is not None and not _is_turning_point(fold, orbit, new, branch.folds, slope):
                fold = None
            if fold is not None:
                branch.folds.append(Fold(fold, bounds_stable))
                if options.stop_at_fold and branch.folds[-1].bounds_stable and fold.speed < options.stop_below:
                    branch.orbits.append(new)  # the first orbit past the fold, on its stable side
                    if progress:
                        progress(new)
                    branch.outcome = "fold"
                    branch.message = f"stopped at the fold at {fold.speed * KMH:.3f} km/h"
                    break
        arclength += ds
        curvature = (tangent_new - tangent) / ds
        curvature -= (curvature @ tangent_new) * tangent_new  # normal to the branch: the predictor stays on its plane
        z, flow, jac, tangent, orbit = z_new, flow_new, jac_new, tangent_new, new
        if not vmin <= orbit.speed <= vmax:
            branch.outcome, branch.exit_speed = "range", orbit.speed
            branch.message = (f"the branch left the speed range {vmin * KMH:g} to {vmax * KMH:g} km/h "
                              f"at {orbit.speed * KMH:.2f} km/h")
            break
        point = z / scale
        count = len(branch.orbits)
        if _doubles_back(passed[:count], passed_tangents[:count], point, tangent, ds):
            branch.outcome = "reversed"
            branch.message = (f"the path doubled back onto orbits it had passed, running along them, at "
                              f"{orbit.speed * KMH:.2f} km/h (branches meet there, or the branch closes)")
            break
        passed[count], passed_tangents[count] = point, tangent
        branch.orbits.append(orbit)
        if progress:
            progress(orbit)
        if orbit.amplitude > options.max_amplitude:
            branch.outcome = "amplitude"
            branch.message = (f"the orbit left the physical range: amplitude {orbit.amplitude * 1e3:.2f} mm "
                              f"> {options.max_amplitude * 1e3:g} mm at {orbit.speed * KMH:.2f} km/h")
            break
        turn = np.arccos(np.clip(turn_cosine, -1.0, 1.0))  # the tangent's turn over this step
        if iterations <= 8:
            ds = min(options.max_step, ds * 1.5)
        elif iterations > 10:
            ds = max(options.min_step, ds * 0.7)
        if turn > 0:
            ds = max(options.min_step, min(ds, step * TURN_SHARE * np.arccos(options.min_tangent_cosine) / turn))
    return branch


def _doubles_back(passed, tangents, point, tangent, ds):
    """True if ``point`` (z / scale) lies within half a step of one of ``passed`` (the branch's
    orbits so far, shape (k, n + 2), scaled alike) before the last three, with a ``tangent``
    (anti)parallel to that orbit's in ``tangents`` (abs(cos) above REVERSAL_COSINE).

    A branch that comes back onto itself, or onto orbits it passed, runs along them; one that
    only passes near them crosses their direction (Table 1's second Hopf branch, on its way
    back up to its fold at 214.99 km/h, passes its own first orbits next to the equilibrium,
    where all small orbits lie close, at right angles to them), and goes on.
    """
    earlier = passed[:-3]
    if not earlier.size:
        return False
    near = np.sum((earlier - point) ** 2, axis=1) < (0.5 * ds) ** 2
    return bool(np.any(near & (np.abs(tangents[:-3] @ tangent) > REVERSAL_COSINE)))


def _is_turning_point(fold, before, after, known, slope):
    """A fold has both neighbours on one side of its speed (the path turns there), and is new.

    A fold is located where abs(dv/ds) is below a tolerance, not at the turn itself: a neighbour on
    the other side by no more than ``slope`` (that tolerance in m/s per unit of arclength) over its
    arclength from the fold (a step that ended next to the turn) is on the fold's side."""
    sides = np.array([before.speed - fold.speed, after.speed - fold.speed])
    if sides[0] * sides[1] < 0:
        near = int(np.argmin(np.abs(sides)))
        reach = slope * abs((before, after)[near].arclength - fold.arclength)
        if abs(sides[near]) > reach:
            return False
    return _is_new(fold, known)


def _is_new(fold, known):
    """False if a fold of ``known`` is the same orbit (a path can pass one twice)."""
    return not any(abs(f.orbit.speed - fold.speed) < 1e-6 * fold.speed and
                   np.allclose(f.orbit.amplitudes, fold.amplitudes, rtol=1e-4) for f in known)


def _locate_fold(problem, z, tangent, jac, end, arclength, options, tolerance):
    """The orbit where abs(dv/ds) < ``tolerance`` between z (step 0) and the next orbit.

    Each iterate is the orbit on the plane tangent . (z' - z) / scale = sigma. The next sigma is
    where the derivative of the cubic Hermite interpolant of v(sigma) through the bracket's ends
    (their speeds and slopes dv/dsigma = t_v / (tangent . t), t the orbit's unit tangent) vanishes;
    where that cubic has no such point inside, regula falsi (Illinois) on dv/ds, whose slope kept
    from an end is halved only when that end is kept a second time in a row. None if a
    correction fails.

    Parameters
    ----------
    end : tuple (ds, speed, tangent)
        The next orbit's step, speed [m/s] and unit tangent; its tangent's v component has the
        other sign than ``tangent``'s.
    """
    n = z.size - 2
    scale = problem.scale
    ds, speed_end, tangent_end = end
    a, ga, va, sa = 0.0, tangent[n + 1], z[n + 1], tangent[n + 1]
    b, gb, vb, sb = ds, tangent_end[n + 1], speed_end, tangent_end[n + 1] / (tangent @ tangent_end)
    kept = 0  # the end kept by the last iteration: -1 for a, +1 for b
    for _ in range(30):
        target = _hermite_turn(a, va, sa, b, vb, sb)
        if target is None:
            target = b - gb * (b - a) / (gb - ga)
        try:
            z_t, flow_t, jac_t, _ = correct(problem, z + target * tangent * scale,
                                            (tangent, tangent @ (z / scale) + target), jac, options)
            tangent_t = _tangent(jac_t, scale, tangent)
        except NewtonFailure:
            return None
        g, v, slope = tangent_t[n + 1], z_t[n + 1], tangent_t[n + 1] / (tangent @ tangent_t)
        if abs(g) < tolerance:
            return _orbit(z_t, flow_t, arclength + target)
        if np.sign(g) == np.sign(gb):
            b, gb, vb, sb = target, g, v, slope
            if kept == -1:
                ga /= 2
            kept = -1
        else:
            a, ga, va, sa = target, g, v, slope
            if kept == 1:
                gb /= 2
            kept = 1
    return None


def _hermite_turn(a, va, sa, b, vb, sb):
    """Where in (a, b) the derivative of the cubic through (a, va), (b, vb) with slopes sa, sb
    vanishes (sa and sb of opposite signs: once), or None if not strictly inside."""
    h = b - a
    d = (vb - va) / h
    # dv/dsigma at t = (sigma - a) / h: c2 t^2 + c1 t + c0
    c2, c1, c0 = 3 * (sa + sb) - 6 * d, 6 * d - 4 * sa - 2 * sb, sa
    roots = np.roots([c2, c1, c0]) if abs(c2) > 1e-14 * (abs(c1) + abs(c0)) else np.array([-c0 / c1])
    inside = [t.real for t in np.atleast_1d(roots) if abs(t.imag) < 1e-12 and 0.0 < t.real < 1.0]
    return a + h * inside[0] if len(inside) == 1 else None
