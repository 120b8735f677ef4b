"""Wheel-rail generalized forces (paper Eq. 14), creep saturation and flange contact.

The saturation factor eps_i and the flange force F_fl,i of each wheelset enter
Eq. 14 as placeholder symbols; ``nonlinear_terms`` gives their expressions in
the state. The linear model is eps_i = 1, F_fl,i = 0 (docs/model.md).
"""

import sympy

from .functions import ContactFlag, ContactTable, Guarded, Magnitude, SafeHypot


POLACH_SERIES = 1e-2  # below this epsilon Polach's factor is its series (no 0/0 in the Jacobian at u -> 0)


def saturation_factor(u, polach=0):
    """The creep saturation factor eps = F_sat / F_lin of the resultant creep force.

    ``polach`` 0: the Vermeulen-Johnson law in Shen-Hedrick-Elkins form (the paper's default);
    1: Polach's method (Polach 1999, without the reduction factors: k_A = k_S = 1),
    F_sat = (2 mu Q / pi) (e / (1 + e^2) + atan e) with e = pi u / 4, so that both laws have the
    linear creep force as their slope at 0 and mu Q as their limit.

    Parameters
    ----------
    u : sympy.Expr
        F_lin / (mu Q), the linear creep force over the adhesion limit.
    polach : sympy.Expr or int
        The 0/1 switch (the parameter ``polach``).
    """
    vermeulen_johnson = sympy.Piecewise((1 - u / 3 + u**2 / 27, u < 3), (1 / u, True))
    if polach == 0:
        return vermeulen_johnson
    e = sympy.pi * u / 4
    closed = 2 / (sympy.pi * u) * (e / (1 + e**2) + sympy.atan(e))
    series = 1 - sympy.Rational(2, 3) * e**2 + sympy.Rational(3, 5) * e**4
    return sympy.Piecewise((vermeulen_johnson, polach < sympy.Rational(1, 2)), (series, e < POLACH_SERIES),
                           (closed, True))


def smooth_ramp(x, width):
    """max(x, 0) with its corner rounded over |x| < width (C2; width = 0: exact).

    Inside the band the ramp is 2 width (s^3 - s^4 / 2), s = (x + width) / (2 width),
    whose slope 3 s^2 - 2 s^3 rises smoothly from 0 to 1.
    """
    s = (x + width) / (2 * width)
    return sympy.Piecewise((0, x <= -width), (x, x >= width), (2 * width * (s**3 - s**4 / 2), True))


def flange_force(w, delta, k, width):
    """Lateral flange force on a wheelset [N] at position w relative to the rail.

    A dead band of half width ``delta`` and stiffness ``k`` outside it. With
    ``width`` > 0 each corner is rounded over delta +- width (``smooth_ramp``)
    so that the force is C2 for path-following; it stays exactly 0 for
    |w| <= delta - width, so the linear model (and the Hopf point) is the same
    for every width < delta. width = 0 is the exact dead band.
    """
    return -k * (smooth_ramp(w - delta, width) - smooth_ramp(-w - delta, width))


def wheelset_forces(y, psi, eta, v, p, t, eps, F_fl, curvature=0):
    """Generalized forces Q_y [N] and Q_psi [N m] of one wheelset (Eq. 14).

    In a curve of curvature kappa (``curvature``) the wheelset's yaw psi is measured from the track's local
    tangent, which turns at v kappa: the spin terms take the absolute yaw rate psi' + v kappa
    (``absolute_yaw_rate``), so that the longitudinal creepage lam w / r0 + e psi' / v gains e kappa,
    the curve's path difference between the wheels (docs/model.md, "Curves").

    Parameters
    ----------
    y, psi : sympy.Function
        Lateral displacement [m] and yaw [rad] of the wheelset, functions of t.
    eta : sympy.Symbol
        Track lateral deviation under the wheelset [m].
    v : sympy.Symbol
        Speed [m/s].
    p : dict of str to sympy.Symbol
    t : sympy.Symbol
    eps, F_fl : sympy.Symbol
        Placeholders for the saturation factor and the flange force.
    curvature : sympy.Symbol or 0
        kappa of the track under the wheelset [1/m], positive to the left.
    """
    yd, psid = y.diff(t), absolute_yaw_rate(psi, v, t, curvature)
    lam, e, r0, Q, I_oy = p["lam"], p["e"], p["r0"], p["Q"], p["I_oy"]
    f11, f12, f22, f33 = p["f11"], p["f12"], p["f22"], p["f33"]
    kappa = 1 + r0 * lam / e
    w = y - eta
    gyro = I_oy * (v / r0) * (lam / e)
    Q_y = (-(2 * eps * f11 / v) * (kappa * yd - v * psi) - (2 * eps * f12 / v) * psid
           - (Q * lam / e) * w + F_fl + p["gyro_lateral"] * gyro * psid)
    Q_psi = (-2 * eps * f33 * e * ((lam / r0) * w + (e / v) * psid)
             + (2 * eps * f12 / v) * (kappa * yd - v * psi)
             - gyro * yd - (2 * eps * f22 / v) * psid + e * Q * lam * psi)
    return Q_y, Q_psi


def absolute_yaw_rate(psi, v, t, curvature=0):
    """The wheelset's yaw rate in the ground [rad/s]: psi' + v kappa, psi from the track's tangent."""
    return psi.diff(t) + v * curvature


def nonlinear_terms(y, psi, eta, v, p, t, curvature=0):
    """Expressions of the saturation factor and the flange force of one wheelset.

    Returns
    -------
    eps, F_fl : sympy.Expr
        eps from the resultant of the linear creep forces of one wheel,
        F_x = f33 [e psi'/v + lam (y - eta)/r0], F_y = f11 [kappa y'/v - psi];
        F_fl on w = y - eta.
    """
    lam, e, r0 = p["lam"], p["e"], p["r0"]
    kappa = 1 + r0 * lam / e
    F_x = p["f33"] * (e * absolute_yaw_rate(psi, v, t, curvature) / v + lam * (y - eta) / r0)
    F_y = p["f11"] * (kappa * y.diff(t) / v - psi)
    u = SafeHypot(F_x, F_y) / (p["mu"] * p["Q"])
    F_fl = flange_force(y - eta, p["delta_fl"], p["k_fl"], p["flange_smoothing"])
    return saturation_factor(u, p["polach"]), F_fl


# The contact quantities a wheelset on real profiles reads from its tables, against w = y - eta
# (``railsim.contact.tables`` builds them from a profile pair's contact geometry):
TABLE_QUANTITIES = (
    ("r_left", "m", "rolling radius of the left wheel minus r0"),
    ("r_right", "m", "rolling radius of the right wheel minus r0"),
    ("tan_left", "1", "tangent of the left contact angle in the track (the roll included)"),
    ("tan_right", "1", "tangent of the right contact angle in the track (the roll included)"),
    ("roll", "rad", "wheelset roll, positive with the left wheel up"),
    ("f_lateral_left", "N", "lateral creep coefficient of the left wheel (Kalker's C22 G a b)"),
    ("f_lateral_right", "N", "lateral creep coefficient of the right wheel"),
    ("f_longitudinal_left", "N", "longitudinal creep coefficient of the left wheel (Kalker's C11 G a b)"),
    ("f_longitudinal_right", "N", "longitudinal creep coefficient of the right wheel"),
    ("lever_left", "m", "lateral distance in the track of the left contact point from the wheelset centre"),
    ("lever_right", "m", "lateral distance in the track of the right contact point from the wheelset centre"),
    ("f_spin_left", "N m", "lateral-spin creep coefficient of the left wheel (Kalker's C23 G (a b)^1.5)"),
    ("f_spin_right", "N m", "lateral-spin creep coefficient of the right wheel"),
    ("f_spin_moment_left", "N m^2", "spin-moment creep coefficient of the left wheel (Kalker's C33 G (a b)^2)"),
    ("f_spin_moment_right", "N m^2", "spin-moment creep coefficient of the right wheel"),
) + tuple((f"{name}_second_{side}", unit, f"the {side} wheel's flange point: {meaning}")
          for name, unit, meaning in (
              ("r", "m", "rolling radius minus r0"),
              ("tan", "1", "tangent of the contact angle in the track"),
              ("f_lateral", "N", "lateral creep coefficient"),
              ("f_longitudinal", "N", "longitudinal creep coefficient"),
              ("lever", "m", "lateral distance in the track from the wheelset centre"),
              ("f_spin", "N m", "lateral-spin creep coefficient"),
              ("f_spin_moment", "N m^2", "spin-moment creep coefficient"),
              ("share", "1", "share of the wheel load"))
          for side in ("left", "right"))
TABLE_NAMES = tuple(name for name, _, _ in TABLE_QUANTITIES)
SIDES = (("left", 1), ("right", -1))  # each wheel and the sign of its track y (left wheel at +y)
# Each wheel's contact points: the tables' names are f"{quantity}{point}_{side}": its tread's ("") and
# its flange's ("_second", with its share of the load "share_second_{side}"), the resultants of its
# semi-Hertzian contact (railsim.contact.tables.contact_points).
POINTS = ("", "_second")
# The contact points the tables' block flags per interval (1 where the point carries load), in the order
# of `_contact_points`; their rows follow the quantities' values and slopes.
TABLE_FLAGS = tuple(f"{point}_{side}".lstrip("_") for point in POINTS for side, _ in SIDES)
# The saturation factors' placeholders of a wheelset, in `table_nonlinear_terms`' order: eps_{i}L ...
SATURATION_SUFFIXES = tuple(f"{side[0].upper()}{'2' if point else ''}" for point in POINTS for side, _ in SIDES)
SMALL_ANGLE = 0.2  # rad, the largest tabulated roll `small_angle_cos_sin` is exact for (to 3e-14)
SHARE_FLOOR = sympy.Rational(1, 10**12)  # added to each point's share: u = 0, not 0/0, without load


def small_angle_cos_sin(angle):
    """cos and sin of a small angle [rad] by their Taylor polynomials, to the 8th and 9th power.

    Below ``SMALL_ANGLE`` (0.2 rad) the remainders are under 3e-14 and 6e-16; a wheelset's roll on
    its rails is a few hundredths. The polynomials cost a few multiplications where cos and sin are
    two calls of the maths library per wheelset and rhs call."""
    square = angle**2
    cos = 1 + square * (-sympy.Rational(1, 2) + square * (sympy.Rational(1, 24) + square * (
        -sympy.Rational(1, 720) + square * sympy.Rational(1, 40320))))
    sin = angle * (1 + square * (-sympy.Rational(1, 6) + square * (sympy.Rational(1, 120) + square * (
        -sympy.Rational(1, 5040) + square * sympy.Rational(1, 362880)))))
    return cos, sin


def _tables(w):
    """Each tabulated quantity at w, and the roll's slope dphi/dw, as a dict of sympy expressions."""
    values = {name: ContactTable(k, 0, w) for k, name in enumerate(TABLE_NAMES)}
    values["roll_slope"] = ContactTable(TABLE_NAMES.index("roll"), 1, w)
    return values


def _point_flags(w):
    """{key(""): ContactFlag} of each contact point at w (``TABLE_FLAGS``)."""
    first = 2 * len(TABLE_QUANTITIES)
    return {key(""): ContactFlag(first + m, w) for m, (_, _, _, key) in enumerate(_contact_points())}


def _contact_points():
    """(side, sign, point, key): each wheel's contact points, key(quantity) their table's name."""
    return [(side, sign, point, lambda quantity, side=side, point=point: f"{quantity}{point}_{side}")
            for point in POINTS for side, sign in SIDES]


def _table_creepages(y, psi, eta, v, p, t, curvature=0):
    """Each contact point's creepages on tables, in its contact plane, and its contact angle's cosine.

    Per point, with l its lever arm, r its radius less r_c, delta its contact angle in the track and
    Omega = psi' + v kappa the absolute yaw rate (docs/model.md, "The equations"):

    - longitudinal (along the rail, which lies in the contact plane): xi_x = +-r / r0 + l Omega / v,
      the left wheel's sign first (Eq. 14's lam w / r0 + e psi' / v with each point's own radius and
      lever arm); the creep force on the wheel is +f_x xi_x forward on the left, -f_x xi_x on the right;
    - lateral in the track: xi_y = kappa(w) y' / v - psi, kappa = 1 + r0 dphi/dw (the roll rate);
      across the contact plane it is eta = xi_y / cos(delta) (the slip lies in the plane: the
      contact point rises by tan(delta) per unit of lateral slip);
    - spin, omega . n / v with n the rail's normal (up, tilted toward the wheel's flange):
      phi = Omega cos(delta) / v -+ sin(delta -+ roll) / r0, the left wheel's signs first.

    Returns
    -------
    dict
        ``xi_y``, the table quantities (`_tables`), and per point (key ``{name}{point}_{side}``)
        ``xi_x``, ``eta``, ``phi`` [1/m], ``cos``, ``sin`` of delta, ``wheel_cos``, the cosine of the
        contact angle on the wheel, delta -+ roll, and ``share``, the point's share of the wheel load
        (1 while each wheel has one point).
    """
    c = _tables(y - eta)
    r0 = p["r0"]
    yaw_rate = absolute_yaw_rate(psi, v, t, curvature)
    c["xi_y"] = (1 + r0 * c["roll_slope"]) * y.diff(t) / v - psi
    roll_cos, roll_sin = small_angle_cos_sin(c["roll"])
    for side, sign, _, key in _contact_points():
        cos = 1 / sympy.sqrt(1 + c[key("tan")] ** 2)
        sin = c[key("tan")] * cos
        wheel_sin = sin * roll_cos - sign * cos * roll_sin  # sin(delta -+ roll), the angle on the wheel
        c[key("cos")], c[key("sin")] = cos, sin
        c[key("wheel_cos")] = cos * roll_cos + sign * sin * roll_sin
        c[key("xi_x")] = sign * c[key("r")] / r0 + c[key("lever")] * yaw_rate / v
        c[key("eta")] = c["xi_y"] / cos
        c[key("phi")] = yaw_rate * cos / v - sign * wheel_sin / r0
        c.setdefault(f"share_{side}", 1 - c.get(f"share_second_{side}", 0))
    return c


def _table_creep_forces(c, eps):
    """Each contact point's creep forces on tables at its share of the wheel load, {key(""): (F_x,
    F_2, M_n)}: Kalker's linear law times the point's saturation factor (``eps``, in the order of
    `_contact_points`): F_x along the rail (forward on the left wheel, the sign of `_table_creepages`),
    F_2 = -f_y eta - f_spin phi across the contact plane (its lateral component in the track
    F_2 cos(delta)), M_n = f_spin eta - f_spin_moment phi about the normal."""
    forces = {}
    for (side, sign, point, key), factor in zip(_contact_points(), eps):
        eta, phi = c[key("eta")], c[key("phi")]
        forces[key("")] = (sign * factor * c[key("f_longitudinal")] * c[key("xi_x")],
                           -factor * (c[key("f_lateral")] * eta + c[key("f_spin")] * phi),
                           factor * (c[key("f_spin")] * eta - c[key("f_spin_moment")] * phi))
    return forces


def _load_balance(c, force, Q, key, sign):
    """The factor rho [1] of a contact point's normal and creep forces at which they carry its share
    of the wheel load.

    At its share of Q / cos(delta) the point's normal force carries share Q vertically; its creep
    force across the contact plane adds the vertical component s F_2 sin(delta) (up the flange for
    F_2 > 0 on the left wheel). Both scaled by rho balance the share:
    rho (share Q + s F_2 sin(delta)) = share Q. Scaling the creep force with the normal force is
    exact where it saturates (mu N) and off by s F_2 sin(delta) / (share Q) in the linear range; it
    keeps the equations explicit (docs/model.md, "The equations"). As |F_2| <= mu share Q / cos(delta),
    rho is finite while mu tan(delta) < 1. Each share takes SHARE_FLOOR (no 0/0 without
    load)."""
    share = c[key("share")] + SHARE_FLOOR
    return 1 / (1 + sign * force * c[key("sin")] / (share * Q))


def _contact_shift(c, psi, p, key, sign):
    """x of a contact point [m] at yaw psi, to first order: sign (r sin(delta) / cos(gamma) - l) psi.

    The wheel is a surface of revolution about the axle a = Rz(psi) Rx(roll) (0, 1, 0); the rail is a
    prism along x, so its normal n has no x component, and n is the wheel's normal at the contact,
    cos(gamma) e_r + sign sin(gamma) a, with gamma = delta - sign roll the contact angle on the wheel
    and e_r the radial direction at the angle theta forward of the lowest point. n_x = 0 gives
    sin(theta) = sign psi sin(delta) / cos(gamma): the contact point lies r sin(theta) ahead of the
    axle's vertical plane, which has turned the contact point's own lateral position l to
    x = -sign l psi. r is the point's rolling radius, l its lever arm, sign +1 on the left, -1 on the
    right; ``key(quantity)`` names the point's tables.
    """
    return sign * ((p["r0"] + c[key("r")]) * c[key("sin")] / c[key("wheel_cos")] - c[key("lever")]) * psi


def _table_point_forces(y, psi, eta, v, p, t, eps, curvature=0):
    """Each contact point's balanced forces on the wheel, {key(""): dict}, and the creepages
    (`_table_creepages`). Per point: ``F_x``, ``F_2``, ``M_n`` (`_table_creep_forces` at its
    saturation factor, times rho, `_load_balance`), ``normal``, its normal force's lateral component
    -s rho share Q tan(delta), ``lateral`` = normal + F_2 cos(delta), its whole lateral force in the
    track, and ``moment``, its forces' yaw moment about the wheelset centre, -s l F_x + x_c lateral
    + M_n cos(delta) (`_contact_shift`). ``lateral`` and ``moment`` are written with the saturation
    factor and rho once each, which keeps the derivatives of the equations small."""
    c = _table_creepages(y, psi, eta, v, p, t, curvature)
    linear = _table_creep_forces(c, (1,) * len(SATURATION_SUFFIXES))
    out = {}
    for (side, sign, point, key), factor in zip(_contact_points(), eps):
        F_x, F_2, M_n = linear[key("")]
        balance = _load_balance(c, factor * F_2, p["Q"], key, sign)
        normal = -sign * c[key("share")] * p["Q"] * c[key("tan")]
        x_c, cos = _contact_shift(c, psi, p, key, sign), c[key("cos")]
        out[key("")] = {"F_x": balance * factor * F_x, "F_2": balance * factor * F_2, "M_n": balance * factor * M_n,
                        "normal": balance * normal, "lateral": balance * (normal + factor * F_2 * cos),
                        "moment": balance * (x_c * normal + factor * (-sign * c[key("lever")] * F_x + x_c * F_2 * cos
                                                                      + M_n * cos))}
    return out, c


def table_wheelset_forces(y, psi, eta, v, p, t, *eps, curvature=0):
    """Generalized forces Q_y [N] and Q_psi [N m] of a wheelset on tabulated contact.

    Each wheel touches its rail at its contact points (``POINTS``, docs/model.md), and each
    point's forces act there: its normal force, share Q / cos(delta) before the balance, along the
    rail's normal, lateral component -+share Q tan(delta) (the left wheel's sign first); the creep
    forces of `_table_creep_forces` with each point's saturation factor (placeholders ``eps``, one
    per point in the order of `_contact_points`: left, right), the
    lateral one in the contact plane. Each point's forces are scaled so that they carry its share of
    the load with the creep force's vertical component (`_load_balance`). The yaw moment about the
    wheelset centre is -l F_x at each point's lever arm l, each point's lateral force F_lat (normal
    and creep) times the x of the point (`_contact_shift`), and the spin moments' vertical
    components M_n cos(delta); the normal forces' part, about Q psi sum(l tan(delta) - r tan(delta)^2),
    is restoring where r tan(delta) > l, on the flange. A flange is the steep rise of the contact
    angle, so there is no separate flange force. In a curve (``curvature``) the creepages and the
    gyroscopic term take the absolute yaw rate (``wheelset_forces``). Each point's forces are
    `Guarded` by its flag (``TABLE_FLAGS``): where it carries no load they are 0, and the generated
    code does not evaluate them.
    """
    forces, c = _table_point_forces(y, psi, eta, v, p, t, eps, curvature)
    gyro = p["I_oy"] * (v / p["r0"]) * c["roll_slope"]
    Q_y = p["gyro_lateral"] * gyro * absolute_yaw_rate(psi, v, t, curvature)
    Q_psi = -gyro * y.diff(t)
    for key, flag in _point_flags(y - eta).items():  # a point without load is skipped: its forces are 0
        Q_y += Guarded(flag, forces[key]["lateral"])
        Q_psi += Guarded(flag, forces[key]["moment"])
    return Q_y, Q_psi


def table_nonlinear_terms(y, psi, eta, v, p, t, curvature=0, guarded=True):
    """Each contact point's saturation factor on tabulated contact (``saturation_factor``), in the
    order of `_contact_points`: u is the resultant of its linear creep forces in the contact plane,
    sqrt(F_x^2 + F_2^2), over mu share Q / cos(delta) (the limit at its share of the load before the
    balance; a point without load has u = 0 and no force: SHARE_FLOOR). ``guarded``: each factor is
    `Guarded` by its point's flag (0 where the point carries no load), as the equations read it."""
    c = _table_creepages(y, psi, eta, v, p, t, curvature)
    forces = _table_creep_forces(c, (1,) * len(SATURATION_SUFFIXES))
    flags = _point_flags(y - eta)
    factors = []
    for _, _, _, key in _contact_points():
        F_x, F_2, _ = forces[key("")]
        share = c[key("share")] + SHARE_FLOOR  # no 0/0 where a point has no load
        normal = share * p["Q"] / c[key("cos")]
        factor = saturation_factor(SafeHypot(F_x, F_2) / (p["mu"] * normal), p["polach"])
        factors.append(Guarded(flags[key("")], factor) if guarded else factor)
    return tuple(factors)


# What each wheelset's contact kernel reports (``contact_outputs``), in order: each wheel's
# longitudinal creepage and the lateral one, in Kalker's sign (the creep force is minus the
# coefficient times the creepage), each wheel's longitudinal and lateral creep force on the wheel [N]
# (forward, to the left), the flange force [N], the sum of the rails' lateral forces on the
# wheelset [N] (creep, gravity's share through the contact angles, flange; to the left): Q_y, each
# rail's lateral force on its wheel [N] (to the left; ``lateral_left + lateral_right = sum_y``),
# each wheel's vertical load [N] with its quasi-static transfer (``wheel_loads``) and each wheel's
# wear number T gamma [N], |F_x xi_x| + |F_y xi_y| summed over its contact points.
CONTACT_OUTPUTS = ("creepage_x_left", "creepage_x_right", "creepage_y", "force_x_left", "force_x_right",
                   "force_y_left", "force_y_right", "flange_force", "sum_y", "lateral_left", "lateral_right",
                   "load_left", "load_right", "wear_left", "wear_right")


def wheel_loads(sum_y, roll_moment, p):
    """The vertical loads (Q_L, Q_R) [N] of a wheelset's wheels, from its roll balance about its centre.

    The suspension's roll moment M on the wheelset (``model.components.roll_probe``; positive lifting
    the left wheel), the rails' lateral forces sum_y at rail level, r0 below the centre, and the
    wheels' loads at +-e balance: M + r0 sum_y + e (Q_L - Q_R) = 0, with Q_L + Q_R = 2 Q (the
    wheelset's roll inertia is 0 in the model). In a curve above the balance speed this loads the
    outer wheel by the moments of every body's cant deficiency force about the rails.
    """
    transfer = (roll_moment + p["r0"] * sum_y) / (2 * p["e"])
    return p["Q"] - transfer, p["Q"] + transfer


def _wheel_outputs(creep_left, creep_right, normal_left, normal_right, flange_left, flange_right, sum_y,
                   roll_moment, p):
    """(lateral_left, lateral_right, load_left, load_right): each rail's lateral force on its wheel, its
    creep force, the normal force's lateral component and its flange force, with half of what else
    ``sum_y`` holds (the spin and gyroscopic terms) each; and `wheel_loads`."""
    rest = (sum_y - creep_left - creep_right - normal_left - normal_right - flange_left - flange_right) / 2
    return (creep_left + normal_left + flange_left + rest, creep_right + normal_right + flange_right + rest,
            *wheel_loads(sum_y, roll_moment, p))


def contact_outputs(y, psi, eta, v, p, t, curvature=0, roll_moment=0):
    """``CONTACT_OUTPUTS`` of a wheelset on cones (Eq. 14), the saturation factor written out.

    Each wheel's creep forces are those Eq. 14 sums: longitudinal +-eps f33 xi_x on the left and
    right wheel, xi_x = lam w / r0 + e (psi' + v kappa) / v (their couple -2 eps f33 e xi_x is Eq.
    14's), lateral -eps f11 xi_y on each; Eq. 14's spin terms (f12, f22) enter ``sum_y`` only. Each
    wheel's normal force has the lateral component -+Q tan(delta), the cone's tan(delta) = lam with
    Eq. 14's gravitational force -Q lam w / e shared equally, tan(delta_L,R) = lam (1 +- w / (2 e));
    the flange force is the wheel's on the side the wheelset moved to. ``roll_moment``: the
    suspension's on the wheelset [N m] (``wheel_loads``).
    """
    lam, e, r0, Q = p["lam"], p["e"], p["r0"], p["Q"]
    w = y - eta
    eps, F_fl = nonlinear_terms(y, psi, eta, v, p, t, curvature)
    xi_x = lam * w / r0 + e * absolute_yaw_rate(psi, v, t, curvature) / v
    xi_y = (1 + r0 * lam / e) * y.diff(t) / v - psi
    placeholders = sympy.symbols("eps_out F_fl_out", real=True)
    Q_y, _ = wheelset_forces(y, psi, eta, v, p, t, *placeholders, curvature)
    sum_y = Q_y.xreplace(dict(zip(placeholders, (eps, F_fl))))
    F_x, F_y = eps * p["f33"] * xi_x, -eps * p["f11"] * xi_y
    wheels = _wheel_outputs(F_y, F_y, -Q * lam * (1 + w / (2 * e)), Q * lam * (1 - w / (2 * e)),
                            sympy.Piecewise((F_fl, w > 0), (0, True)), sympy.Piecewise((F_fl, w < 0), (0, True)),
                            sum_y, roll_moment, p)
    wear = Magnitude(F_x * xi_x) + Magnitude(F_y * xi_y)
    return (-xi_x, xi_x, xi_y, F_x, -F_x, F_y, F_y, F_fl, sum_y, *wheels, wear, wear)


def table_contact_outputs(y, psi, eta, v, p, t, curvature=0, roll_moment=0):
    """``CONTACT_OUTPUTS`` of a wheelset on tabulated contact, each contact point with its own creep
    coefficients, saturation factor, lever arm and contact angle and each wheel's forces balanced
    against its load (``table_wheelset_forces``); a flange is the contact angle's steep rise, so
    the flange force is 0 and its share is gravity's in ``sum_y``: each point's normal force has the
    lateral component -+rho share Q tan(delta) of its own contact angle. Each wheel's creep forces
    are its points' sums, the lateral one of the components F_2 cos(delta) across the contact
    planes; its creepages are its first point's, and its wear number sums each point's
    |F_x xi_x| + |F_2 eta| in its own contact plane."""
    eps = table_nonlinear_terms(y, psi, eta, v, p, t, curvature, guarded=False)
    forces, c = _table_point_forces(y, psi, eta, v, p, t, eps, curvature)
    placeholders = sympy.symbols(" ".join(f"eps_out{suffix}" for suffix in SATURATION_SUFFIXES), real=True)
    Q_y, _ = table_wheelset_forces(y, psi, eta, v, p, t, *placeholders, curvature=curvature)
    sum_y = Q_y.xreplace(dict(zip(placeholders, eps)))
    wheel = {}
    for side, _ in SIDES:
        points = [forces[f"{point}_{side}"] for point in POINTS]
        wheel[side] = (sum(f["F_x"] for f in points), sum(f["lateral"] - f["normal"] for f in points),
                       sum(f["normal"] for f in points),
                       sum(Magnitude(forces[k]["F_x"] * c[f"xi_x{k}"]) + Magnitude(forces[k]["F_2"] * c[f"eta{k}"])
                           for k in (f"{point}_{side}" for point in POINTS)))
    wheels = _wheel_outputs(wheel["left"][1], wheel["right"][1], wheel["left"][2], wheel["right"][2], 0, 0, sum_y,
                            roll_moment, p)
    return (-c["xi_x_left"], c["xi_x_right"], c["xi_y"], wheel["left"][0], wheel["right"][0], wheel["left"][1],
            wheel["right"][1], sympy.S.Zero, sum_y, *wheels, wheel["left"][3], wheel["right"][3])
