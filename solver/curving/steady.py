"""The quasi-static equilibrium of a vehicle in a circular curve of constant cant.

In the circle every input is constant, so the steady state has q' = 0 and
solves q''(q) = 0 (and z' = 0 for the internal coordinates of series dampers)
with the generated nonlinear equations: creep saturation, the flange or the
contact tables included. Newton's method with the generated Jacobian solves it
directly, not a simulation until it settles. The curve enters through the
curvature and cant inputs of every body (docs/model.md, "Curves"); the
curvature is raised from 0 in steps (a homotopy), each equilibrium the next
one's start, so that Newton starts close on every step.

Signs: a positive radius is a curve to the left (the right rail is the outer
one); the angle of attack is the wheelset's yaw from the local tangent, positive
when its leading side turns toward the outer rail (-psi in a left-hand curve).
"""

from dataclasses import dataclass

import numpy as np

from railsim.checks import instance, number, parameter_set, positive
from railsim.errors import NumericalError, RailsimInputError
from railsim.inputs.geometry import DEFAULT_GAUGE, G, MAX_CANT, MIN_RADIUS
from railsim.layout import generated, sidecar
from railsim.time.wheel_rail import contact_columns, wheel_rail_signals
from railsim.units import KMH

TOLERANCE = 1e-12  # Newton stops when the largest residual acceleration falls below this [m/s^2, rad/s^2]
STEP_TOLERANCE = 1e-13  # or when a full step moves no unknown more than this [m, rad] (stiff suspensions)
MAX_ITERATIONS = 60  # per step of the homotopy
FIRST_SHARE = 0.25  # the homotopy's first step: this share of the curvature
MIN_SHARE = 1e-4  # the homotopy's smallest step (a share of the curvature); below it, no equilibrium
Y_LIMIT = 0.05  # a wheelset further than this from the track centre [m] is outside the model's range
MAX_MOVE = 5e-4  # a Newton step moves no wheelset more than this laterally [m] (a damped step beyond)


class NoEquilibrium(NumericalError):
    """Newton found no steady state; ``str`` says where and why."""


@dataclass(frozen=True)
class SteadyCurving:
    """A vehicle's equilibrium in a circular curve.

    Attributes
    ----------
    radius : float
        [m], positive to the left.
    cant : float
        Superelevation [m] over ``gauge`` [m].
    speed : float
        [m/s].
    coordinates : tuple of str
    q : ndarray, shape (n,)
        The equilibrium coordinates [m, rad], relative to the track at each body.
    z : ndarray, shape (n_z,)
        The internal coordinates [m] (series dampers' strokes; none for most vehicles).
    lateral : ndarray, shape (n_wheelsets,)
        Each wheelset's lateral displacement [m], leading first.
    attack_angle : ndarray, shape (n_wheelsets,)
        Each wheelset's yaw from the local tangent [rad], positive toward the outer rail.
    creep_forces : ndarray, shape (n_wheelsets, 4)
        Longitudinal creep force on the left and right wheel, lateral on the left and right [N]
        (forward, to the left; ``CONTACT_OUTPUTS`` of the generated ``wheel_rail_contact``).
    flange_force : ndarray, shape (n_wheelsets,)
        The flange's lateral force on the wheelset [N] (0 on contact tables, where the contact angle
        carries it).
    sum_y : ndarray, shape (n_wheelsets,)
        The wheelset's lateral force on the track [N], positive toward the outer rail: creep,
        gravity's share through the contact angles, flange.
    lateral_forces : ndarray, shape (n_wheelsets, 2)
        Y of the left and right wheel: its lateral force on its rail [N], positive toward that
        rail's field side, outward from the track (``sum_y`` is the outer wheel's less the inner's).
    wheel_loads : ndarray, shape (n_wheelsets, 2)
        Q of the left and right wheel [N], with the quasi-static load transfer of the cant
        deficiency (``model.wheel_rail.wheel_loads``).
    t_gamma : ndarray, shape (n_wheelsets, 2)
        The wear number of the left and right wheel, |F_x xi_x| + |F_y xi_y| [N].
    flange_contact : ndarray of bool, shape (n_wheelsets,)
        On cones a flange force; on tables a wheelset at least the tables' flange clearance from
        the centre (``ContactTables.flange_clearance``).
    iterations : int
        Newton iterations over every step of the homotopy.
    """

    radius: float
    cant: float
    gauge: float
    speed: float
    coordinates: tuple
    q: np.ndarray
    z: np.ndarray
    lateral: np.ndarray
    attack_angle: np.ndarray
    creep_forces: np.ndarray
    flange_force: np.ndarray
    sum_y: np.ndarray
    lateral_forces: np.ndarray
    wheel_loads: np.ndarray
    t_gamma: np.ndarray
    flange_contact: np.ndarray
    iterations: int

    @property
    def y_over_q(self):
        """Y/Q of the left and right wheel, shape (n_wheelsets, 2), Y outward (the sense of flange climb)."""
        return self.lateral_forces / self.wheel_loads

    @property
    def cant_deficiency(self):
        """gauge v^2 / (g |R|) - cant [m]: positive above the balance speed."""
        return self.gauge * self.speed**2 / (G * abs(self.radius)) - self.cant

    @property
    def balance_speed(self):
        """sqrt(g sin(theta) |R|) [m/s], sin(theta) = cant / gauge (0 on an uncanted curve)."""
        return float(np.sqrt(G * self.cant / self.gauge * abs(self.radius)))


def steady_curving(params, radius, speed, cant=0.0, gauge=DEFAULT_GAUGE, start=None):
    """The equilibrium of the vehicle of ``params`` in a circle of ``radius`` at ``speed``.

    Parameters
    ----------
    params : ParameterSet
        On cones or on contact tables (its form's generated equations).
    radius : float
        [m], |radius| >= 50, positive for a curve to the left.
    speed : float
        [m/s], > 0.
    cant : float
        Superelevation [m], 0 to 0.2, raising the outer rail.
    gauge : float
        The cant's reference gauge [m] (between the rails' contact points).
    start : SteadyCurving, optional
        An equilibrium of the same vehicle and parameters to continue from (the last point of a
        sweep): the curvature, cant and speed move from its values to these in steps, each
        equilibrium the next one's start. Default: from straight track at rest.

    Returns
    -------
    SteadyCurving

    Raises
    ------
    RailsimInputError
        A radius, speed, cant or gauge out of range.
    NoEquilibrium
        Newton does not converge, or the equilibrium leaves the model's range (a wheelset more
        than 50 mm from the track centre, or beyond the contact tables; on the tables a wheel
        whose Y/Q reaches Nadal's limit for their steepest contact angle: flange climb); never a
        last iterate.
    """
    parameter_set(params)
    radius = number(radius, "radius", "m")
    if not abs(radius) >= MIN_RADIUS:
        raise RailsimInputError(f"radius {radius:g} m: expected |radius| >= {MIN_RADIUS:g} m (negative for a "
                                "curve to the right)", "radius")
    speed = positive(speed, "speed", "m/s")
    cant = number(cant, "cant", "m")
    if not 0.0 <= cant <= MAX_CANT:
        raise RailsimInputError(f"cant {cant * 1e3:g} mm: expected 0 to {MAX_CANT * 1e3:g} mm (the side follows "
                                "the radius's sign)", "cant")
    gauge = positive(gauge, "gauge", "m")
    model = generated(params.vehicle)
    kappa, ratio = 1.0 / radius, np.sign(radius) * cant / gauge
    tables = params.contact
    if tables is not None:
        from railsim.time.simulate import check_adhesion

        check_adhesion(params)  # the tables' balance of each wheel's load needs mu tan(delta) < 1
    limit = Y_LIMIT if tables is None else min(Y_LIMIT, -tables.w[0], tables.w[-1])
    p = params.vector()
    if start is None:
        begin, x0, first = (speed, 0.0, 0.0), np.zeros(model.N_STATES), FIRST_SHARE
    else:
        instance(start, SteadyCurving, "start", "a SteadyCurving of the same parameter set, or None")
        begin, first = (start.speed, 1.0 / start.radius, np.sign(start.radius) * start.cant / start.gauge), 1.0
        x0 = np.zeros(model.N_STATES)
        x0[:model.N_COORDINATES] = start.q
        x0[2 * model.N_COORDINATES:] = start.z
    x, iterations = _homotopy(model, p, begin, (speed, kappa, ratio), x0, first, limit)
    column = {name: values[0] for name, values in
              contact_columns(params, x[None], np.array([speed]), _inputs(model, kappa, ratio)[None]).items()}
    wheels = wheel_rail_signals(column)
    q = x[:model.N_COORDINATES].copy()
    lateral = q[model.WHEELSET_LATERAL].copy()
    clearance = None if tables is None else tables.flange_clearance()
    on_flange = (column["flange_force"] != 0 if tables is None else
                 np.zeros(lateral.size, bool) if clearance is None else np.abs(lateral) >= clearance)
    if tables is not None:
        _check_flange_climb(wheels, tables, params["mu"])
    outer = np.sign(radius)  # the rails' force on a wheelset to the left: its force on the track to the right
    creep = np.column_stack([column[f"force_{axis}_{side}"] for axis in "xy" for side in ("left", "right")])
    return SteadyCurving(radius, cant, gauge, speed, tuple(sidecar(params.vehicle)["coordinates"]), q,
                         x[2 * model.N_COORDINATES:].copy(), lateral,
                         -outer * q[model.WHEELSET_YAW], creep, column["flange_force"], outer * column["sum_y"],
                         np.column_stack([wheels["Y_left"], wheels["Y_right"]]),
                         np.column_stack([wheels["Q_left"], wheels["Q_right"]]),
                         np.column_stack([wheels["Tgamma_left"], wheels["Tgamma_right"]]), on_flange, iterations)


def _homotopy(model, p, begin, end, x, first, limit):
    """The equilibrium at ``end`` = (speed, kappa, ratio), reached from the equilibrium x at ``begin`` in
    steps of the way between them (the first ``first``), each step's equilibrium the next one's start."""
    share, step, total = 0.0, first, 0
    while share < 1.0:
        target = min(1.0, share + step)
        speed, kappa, ratio = (a + target * (b - a) for a, b in zip(begin, end))
        try:
            x_new, iterations = _newton(model, p, speed, _inputs(model, kappa, ratio), x, limit)
        except NoEquilibrium as failure:
            if step / 2 < MIN_SHARE:
                raise NoEquilibrium(f"no equilibrium at radius {1 / end[1]:g} m, {end[0] * KMH:g} km/h: {failure} at "
                                    f"{target:.4g} of the way") from None
            step /= 2
            continue
        x, share, total = x_new, target, total + iterations
        step = min(2 * step, 1.0)
    return x, total


def _inputs(model, kappa, ratio):
    u = np.zeros(model.N_INPUTS)
    u[model.CURVATURE_INPUTS] = kappa
    u[model.CANT_INPUTS] = ratio
    return u


def _newton(model, p, speed, u, x0, limit):
    """x = [q, 0, z] with q'' = 0 and z' = 0 from x0: Newton on the generated rhs and Jacobian, each
    step shortened so that no wheelset moves more than MAX_MOVE (real profiles' radius difference
    turns sharply within a millimetre of the centre; a full step there jumps to the far flange)."""
    n, n_x = model.N_COORDINATES, model.N_STATES
    unknowns = np.r_[0:n, 2 * n:n_x]  # q and z; q' stays 0
    x, f, jac = x0.copy(), np.empty(n_x), np.zeros((n_x, n_x))
    for iteration in range(1, MAX_ITERATIONS + 1):
        model.rhs(0.0, x, speed, p, u, f)
        residual = f[n:]
        if not np.all(np.isfinite(residual)):
            raise NoEquilibrium("the equations are not finite")
        if np.max(np.abs(residual)) < TOLERANCE:
            _check_range(model, x, limit)
            return x, iteration
        model.jacobian(0.0, x, speed, p, u, jac)
        try:
            step = np.linalg.solve(jac[n:][:, unknowns], -residual)
        except np.linalg.LinAlgError:
            raise NoEquilibrium("the Jacobian is singular") from None
        move = np.max(np.abs(step[model.WHEELSET_LATERAL]))
        x[unknowns] += step * min(1.0, MAX_MOVE / move) if move > 0 else step
        _check_range(model, x, limit)
        if np.max(np.abs(step)) < STEP_TOLERANCE:
            return x, iteration
    raise NoEquilibrium(f"Newton did not converge in {MAX_ITERATIONS} iterations")


def nadal_limit(flange_angle, mu):
    """Nadal's limit (Y/Q)lim = (tan d - mu) / (1 + mu tan d) for a flange angle d [rad] and friction mu."""
    return (np.tan(flange_angle) - mu) / (1.0 + mu * np.tan(flange_angle))


def _check_flange_climb(wheels, tables, mu):
    """NoEquilibrium where a wheel's Y/Q reaches Nadal's limit for the contact tables' steepest contact
    angle (the flange's) and mu: the wheel would climb the rail, which the model does not follow."""
    flange = tables.steepest_angle()
    limit = nadal_limit(flange, mu)
    ratio = np.maximum(wheels["YQ_left"], wheels["YQ_right"])
    if np.max(ratio) >= limit:
        i = int(np.argmax(ratio))
        raise NoEquilibrium(f"flange climb: wheelset {i + 1}'s Y/Q {ratio[i]:.3f} reaches Nadal's limit {limit:.3f} "
                            f"(flange angle {np.degrees(flange):.1f} deg, mu {mu:g})")


def _check_range(model, x, limit):
    """NoEquilibrium if a wheelset is further than ``limit`` [m] from the track centre (the model's
    range, or the contact tables')."""
    lateral = np.abs(x[model.WHEELSET_LATERAL])
    if np.max(lateral) > limit:
        raise NoEquilibrium(f"a wheelset moves {np.max(lateral) * 1e3:.1f} mm from the track centre, beyond the "
                            f"model's {limit * 1e3:g} mm (or the contact tables' range)")
