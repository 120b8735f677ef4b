"""Where things sit along the car, and the lateral motion of points on its rigid bodies.

Frame and signs of docs/model.md: x forward, y to the left, z up; a point x
ahead of and z above a body's centre of mass moves laterally by
y + x psi - z phi. An accelerometer fixed to a body with its sensitive axis
along the body's lateral axis reads the specific force y_point'' + g phi (the
rolled body's lateral axis picks up g phi of gravity).
"""

import sympy

from .coordinates import BOGIE_SIGN, WHEELSET_BOGIE, WHEELSET_SIGN

GRAVITY = 9.81  # [m/s^2], the accelerometers' gravity


def bogie_position(p, j):
    """x of bogie j's centre from the carbody centre [m]: s_j l."""
    return BOGIE_SIGN[j] * p["l"]


def wheelset_position(p, i):
    """x of wheelset i from the carbody centre [m]: s_j l + s_i a (l+a, l-a, -l+a, -l-a)."""
    return bogie_position(p, WHEELSET_BOGIE[i]) + WHEELSET_SIGN[i] * p["a"]


def point_lateral(y, psi, phi, x, z):
    """Lateral displacement [m] of the point x ahead of and z above a body's centre of mass.

    Parameters
    ----------
    y, psi, phi : sympy.Expr
        The body's lateral displacement [m], yaw and roll [rad] (0 for a coordinate it lacks).
    x, z : sympy.Expr
        The point's position relative to the centre of mass [m].
    """
    return y + x * psi - z * phi


def lateral_specific_force(y, psi, phi, x, z, t, g):
    """What a lateral accelerometer at (x, z) on the body reads [m/s^2]: y_point'' + g phi."""
    return sympy.sympify(point_lateral(y, psi, phi, x, z)).diff(t, 2) + g * phi
