"""Suspension deflections, potential energy and dissipation function (paper Eq. 5, 6).

Every stiffness and damping value is for one spring or damper; each bogie has
two secondary sets at +-d_s and each wheelset two axle boxes at +-d_o, so
every term carries a factor 2 (docs/model.md).
"""

from .coordinates import WHEELSET_BOGIE, WHEELSET_SIGN
from .kinematics import bogie_position, point_lateral


def secondary_lateral_attachments(q, p, j):
    """Lateral displacements [m] of the two attachment points of bogie j's secondary lateral pair.

    Returns
    -------
    upper, lower : sympy.Expr
        The carbody attachment (h_cc below its centre of mass, at x = s_j l):
        y_c + s_j l psi_c + h_cc phi_c; the bogie attachment (h_cb above the
        bogie centre of mass): y_bj - h_cb phi_bj.
    """
    upper = point_lateral(q["y_c"], q["psi_c"], q["phi_c"], bogie_position(p, j), -p["h_cc"])
    lower = point_lateral(q[f"y_b{j}"], q[f"psi_b{j}"], q[f"phi_b{j}"], 0, p["h_cb"])
    return upper, lower


def secondary_lateral_deflection(q, p, j):
    """Lateral deflection dy_j of the secondary suspension of bogie j [m]: upper minus lower
    attachment (``secondary_lateral_attachments``)."""
    upper, lower = secondary_lateral_attachments(q, p, j)
    return upper - lower


def primary_lateral_deflection(q, p, i):
    """Lateral deflection dy_i of the primary suspension of wheelset i [m].

    Eq. 5 prints a (psi_bj - psi_i) in the yaw term; docs/model.md drops psi_i (a
    wheelset's yaw moves its axle boxes along x, not y).
    """
    j = WHEELSET_BOGIE[i]
    return (q[f"y_b{j}"] + WHEELSET_SIGN[i] * p["a"] * q[f"psi_b{j}"]
            + p["h_ob"] * q[f"phi_b{j}"] - q[f"y_{i}"])


def _pair(k, rho, deflection, t):
    """Potential energy and dissipation of a pair of equal elements: 2 * 1/2 k x^2."""
    return k * deflection**2, rho * deflection.diff(t) ** 2


def suspension_energies(q, p, t):
    """Potential energy V [J] and dissipation function D [W] of both suspension levels.

    Parameters
    ----------
    q : dict of str to sympy.Function
        The 17 coordinates as functions of time, by name.
    p : dict of str to sympy.Symbol
        Parameter symbols by name.
    t : sympy.Symbol
        Time.

    Returns
    -------
    V, D : sympy.Expr
    """
    V = D = 0
    for j in (1, 2):
        for k, rho, x in (
            (p["k_cy"], p["rho_cy"], secondary_lateral_deflection(q, p, j)),
            (p["k_cx"], p["rho_cx"], p["d_s"] * (q["psi_c"] - q[f"psi_b{j}"])),
            (p["k_cz"], p["rho_cz"], p["d_s"] * (q["phi_c"] - q[f"phi_b{j}"])),
        ):
            dV, dD = _pair(k, rho, x, t)
            V, D = V + dV, D + dD
    for i in (1, 2, 3, 4):
        j = WHEELSET_BOGIE[i]
        wheelset_roll = p["wheelset_roll_primary"] * p["lam"] / p["e"] * q[f"y_{i}"]
        for k, rho, x in (
            (p["k_oy"], p["rho_oy"], primary_lateral_deflection(q, p, i)),
            (p["k_ox"], p["rho_ox"], p["d_o"] * (q[f"psi_b{j}"] - q[f"psi_{i}"])),
            (p["k_oz"], p["rho_oz"], p["d_o"] * (q[f"phi_b{j}"] - wheelset_roll)),
        ):
            dV, dD = _pair(k, rho, x, t)
            V, D = V + dV, D + dD
    return V, D


def kinetic_energy(q, p, t):
    """Kinetic energy T [J] (paper Eq. 6, with the carbody roll term docs/model.md keeps)."""
    inertia = {"y_c": "m_c", "psi_c": "I_cz", "phi_c": "I_cx"}
    for j in (1, 2):
        inertia.update({f"y_b{j}": "m_b", f"psi_b{j}": "I_bz", f"phi_b{j}": "I_bx"})
    for i in (1, 2, 3, 4):
        inertia.update({f"y_{i}": "m_o", f"psi_{i}": "I_oz"})
    return sum(p[m] * q[name].diff(t) ** 2 / 2 for name, m in inertia.items())
