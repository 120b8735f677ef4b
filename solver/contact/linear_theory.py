"""Kalker's linear theory of rolling contact, solved on a grid: the creep coefficients of an ellipse.

Two quasi-identical elastic half-spaces (same G and nu, so the normal and tangential problems
decouple) roll on an elliptic contact of semi-axes a (rolling direction x) and b (lateral y) with
creepages xi, eta and spin phi small enough that nothing slips. In the frame of the contact the
material enters at the leading edge x = +a, and steady rolling without slip reads

    du_x/dx = xi - phi y,    du_y/dx = eta + phi x    inside the ellipse,

with u the difference of the two surfaces' tangential displacements, set by the tangential
traction p over the ellipse through Cerruti's point-force solution (Johnson, Contact Mechanics,
1985, eq. 3.86a-b, doubled for the two bodies):

    u_x = 1/(pi G) [(1 - nu)/r + nu x^2/r^3] * p_x + nu x y/(pi G r^3) * p_y,   and x <-> y for u_y.

The traction vanishes where the material enters: no condition is set there beyond the equations.
Kalker's coefficients are the resultants per unit creepage (hertz module for their use):

    C11 = Fx/(G a b xi),  C22 = Fy/(G a b eta),  C23 = Fy/(G (a b)^1.5 phi),  C33 = Mz/(G (a b)^2 phi).

Discretization (as Kalker's program CONTACT does for steady rolling): a grid of rectangular
elements, constant traction on each element inside the ellipse, the influence of each element on
each centre in closed form, and du/dx at an element as the difference to its upstream neighbour
over the grid step. ``a b`` is taken as the area of the elements in contact over pi, so that the
staircase edge of the grid does not bias the coefficients. The error falls as 1/n with n elements
across the short semi-axis; `kalker_linear_theory` fits c0 + c1/n over several grids and returns
c0. Against every entry of Kalker's published C11, C22 and C23 (``hertz._KALKER``, a/b = 0.1 to
10, nu = 0, 0.25, 0.5) this is within 1.7 % for C11 and C22 and 2.1 % for C23, with GRIDS or
FINE_GRIDS (``tests/test_contact_linear_theory.py`` checks nine of them); hertz takes its C33
column from it (`c33_column`).
"""

import math

import numpy as np

from railsim.errors import RailsimInputError

GRIDS = (12, 16, 20, 24)                # elements across the short axis, for the extrapolation
FINE_GRIDS = (16, 20, 24, 28, 32, 40)   # those of hertz's C33 column from g = 0.1 to 1
ASPECT_MAX = 4.0                        # elements up to this many times longer along the long axis [1]
MAX_ELEMENTS = 6000  # in contact, of one grid: its dense system (2 per element) then needs about 3 GB


def influence_coefficients(dx, dy, hx, hy, poisson):
    """Surface displacement difference at (dx, dy) from unit traction on a rectangle at the origin.

    Parameters
    ----------
    dx, dy : ndarray
        Position of the point relative to the rectangle's centre [m].
    hx, hy : float
        Sides of the rectangle [m].
    poisson : float

    Returns
    -------
    Axx, Ayy, Axy : ndarray
        u_x per p_x, u_y per p_y and u_x per p_y (= u_y per p_x), times G [m].
    """
    total = [0.0, 0.0, 0.0]
    for sx, sy, sign in ((1, 1, 1), (-1, 1, -1), (1, -1, -1), (-1, -1, 1)):
        for k, value in enumerate(_antiderivatives(dx + sx * hx / 2, dy + sy * hy / 2, poisson)):
            total[k] = total[k] + sign * value
    return tuple(t / math.pi for t in total)


def _antiderivatives(x, y, nu):
    """F with d2F/dxdy the Cerruti kernels: of 1/r it is x ln(y + r) + y ln(x + r), of x^2/r^3 it
    is y ln(x + r), of x y/r^3 it is -r (the terms x ln(.) and y ln(.) vanish where x or y does)."""
    r = np.hypot(x, y)
    with np.errstate(divide="ignore", invalid="ignore"):
        x_log = np.where(x == 0, 0.0, x * np.log(y + r))
        y_log = np.where(y == 0, 0.0, y * np.log(x + r))
    x_log, y_log = (np.nan_to_num(v, nan=0.0, posinf=0.0, neginf=0.0) for v in (x_log, y_log))
    return (1 - nu) * x_log + y_log, (1 - nu) * y_log + x_log, -nu * r


def coefficients_on_grid(a_over_b, poisson, n, aspect_max=ASPECT_MAX):
    """Kalker's C11, C22, C23, C32, C33 of one grid, n elements across the short semi-axis pair.

    Parameters
    ----------
    a_over_b : float
        The ellipse's semi-axis in the rolling direction over the lateral one, > 0.
    poisson : float
        0 <= nu <= 0.5.
    n : int
        Elements across the short axis (2 min(a, b)), >= 4.
    aspect_max : float
        Along the long axis the elements are longer, by (long/short axis) / 2.5 up to this.

    Returns
    -------
    dict of str to float
        ``C11``, ``C22``, ``C23`` (lateral force per spin), ``C32`` (spin moment per lateral
        creepage; equal to C23 by reciprocity), ``C33`` [1], and ``elements`` in contact.
    """
    a, b = float(a_over_b), 1.0
    short = 2 * min(a, b) / n
    aspect = min(aspect_max, max(1.0, max(a, b) / min(a, b) / 2.5))
    nx = n if a <= b else max(n, int(round(2 * a / (short * aspect))))
    ny = n if b < a else max(n, int(round(2 * b / (short * aspect))))
    if math.pi / 4 * nx * ny > MAX_ELEMENTS:
        raise RailsimInputError(f"a/b {a_over_b:g} with {n} elements across: about {math.pi / 4 * nx * ny:.0f} "
                                f"elements, more than the {MAX_ELEMENTS} a dense solve holds in memory; use fewer "
                                "elements across or a larger aspect_max")
    hx, hy = 2 * a / nx, 2 * b / ny
    xc = -a + hx * (np.arange(nx) + 0.5)
    yc = -b + hy * (np.arange(ny) + 0.5)
    ii, jj = np.nonzero((xc[:, None] / a) ** 2 + (yc[None, :] / b) ** 2 < 1.0)
    x, y = xc[ii], yc[jj]
    m = x.size
    # du/dx at each element in contact: (u at its upstream neighbour - u at it) / hx
    dx = np.concatenate([x + hx, x])[:, None] - x[None, :]
    dy = np.concatenate([y, y])[:, None] - y[None, :]
    slopes = [(c[:m] - c[m:]) / hx for c in influence_coefficients(dx, dy, hx, hy, poisson)]
    axx, ayy, axy = slopes
    system = np.block([[axx, axy], [axy, ayy]])
    creepages = np.column_stack([np.r_[np.ones(m), np.zeros(m)],   # xi
                                 np.r_[np.zeros(m), np.ones(m)],   # eta
                                 np.r_[-y, x]])                    # phi
    traction = np.linalg.solve(system, creepages)
    px, py = traction[:m], traction[m:]
    area = hx * hy
    fx, fy, mz = px.sum(axis=0) * area, py.sum(axis=0) * area, (x @ py - y @ px) * area
    ab = m * area / math.pi
    return {"C11": fx[0] / ab, "C22": fy[1] / ab, "C23": fy[2] / ab ** 1.5, "C32": mz[1] / ab ** 1.5,
            "C33": mz[2] / ab ** 2, "elements": m}


def kalker_linear_theory(a_over_b, poisson, grids=GRIDS, aspect_max=ASPECT_MAX):
    """Kalker's coefficients extrapolated to the continuum: c0 of c0 + c1/n fitted over the grids.

    Parameters
    ----------
    a_over_b : float
        0.01 <= a/b <= 100.
    poisson : float
        0 <= nu <= 0.5.
    grids : sequence of int
        Elements across the short axis, at least two.
    aspect_max : float
        See `coefficients_on_grid`.

    Returns
    -------
    dict of str to float
        ``C11``, ``C22``, ``C23``, ``C33`` (the signs of Kalker's table: all positive), and
        ``spread``: the largest relative residual of the fit, a measure of the grids' scatter.
    """
    if not (np.isfinite(a_over_b) and 0.01 <= a_over_b <= 100):
        raise RailsimInputError(f"a/b {a_over_b:g}: expected an ellipse's axis ratio from 0.01 to 100")
    if not 0.0 <= poisson <= 0.5:
        raise RailsimInputError(f"poisson {poisson:g}: expected Poisson's ratio from 0 to 0.5")
    if len(grids) < 2 or min(grids) < 4:
        raise RailsimInputError("grids: give at least two grids of 4 or more elements across")
    runs = [coefficients_on_grid(a_over_b, poisson, n, aspect_max) for n in grids]
    design = np.column_stack([np.ones(len(grids)), 1.0 / np.asarray(grids, dtype=float)])
    out, spread = {}, 0.0
    for name in ("C11", "C22", "C23", "C33"):
        values = np.abs([run[name] for run in runs])
        fit, *_ = np.linalg.lstsq(design, values, rcond=None)
        out[name] = float(fit[0])
        spread = max(spread, float(np.max(np.abs(design @ fit - values)) / fit[0]))
    out["spread"] = spread
    return out


# hertz's C33 column: the rows g = a/b ("narrow") or b/a ("long"), and the grids of each.
C33_ROWS = (0.02, 0.05) + tuple(np.round(np.linspace(0.1, 1.0, 10), 2))
C33_POISSON = (0.0, 0.25, 0.5)
SLENDER_ASPECT = {"narrow": 10.0, "long": ASPECT_MAX}  # below g = 0.1, with GRIDS (long is the slow case)


def c33_column():
    """C33 in the layout of ``hertz._C33``: per case and row of C33_ROWS, the values at each of
    C33_POISSON. Rows from g = 0.1 use FINE_GRIDS, the slender rows GRIDS. Takes some 12 minutes."""
    def value(case, g, nu):
        options = {"grids": FINE_GRIDS} if g >= 0.1 else {"aspect_max": SLENDER_ASPECT[case]}
        return round(kalker_linear_theory(g if case == "narrow" else 1 / g, nu, **options)["C33"], 4)

    return {case: [[value(case, g, nu) for nu in C33_POISSON] for g in C33_ROWS] for case in ("narrow", "long")}


if __name__ == "__main__":
    import json

    print(json.dumps(c33_column()))
