"""Wheel-rail generalized forces (paper Eq. 14), creep saturation and flange contact.

The saturation factor eps_i and the flange force F_fl,i of each wheelset enter
Eq. 14 as placeholder symbols; ``nonlinear_terms`` gives their expressions in
the state. The linear model is eps_i = 1, F_fl,i = 0 (docs/model.md).
"""

import sympy

from .functions import SafeHypot


def saturation_factor(u):
    """Vermeulen-Johnson saturation in Shen-Hedrick-Elkins form, eps = F_sat / F_lin.

    Parameters
    ----------
    u : sympy.Expr
        F_lin / (mu Q), the linear creep force over the adhesion limit.
    """
    return sympy.Piecewise((1 - u / 3 + u**2 / 27, u < 3), (1 / u, True))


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


def wheelset_forces(y, psi, eta, v, p, t, eps, F_fl):
    """Generalized forces Q_y [N] and Q_psi [N m] of one wheelset (Eq. 14).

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
    """
    yd, psid = y.diff(t), psi.diff(t)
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


def nonlinear_terms(y, psi, eta, v, p, t):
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
    F_x = p["f33"] * (e * psi.diff(t) / v + lam * (y - eta) / r0)
    F_y = p["f11"] * (kappa * y.diff(t) / v - psi)
    u = SafeHypot(F_x, F_y) / (p["mu"] * p["Q"])
    F_fl = flange_force(y - eta, p["delta_fl"], p["k_fl"], p["flange_smoothing"])
    return saturation_factor(u), F_fl
