"""Semi-Hertzian normal contact of a wheel on its rail, and the forces' resultants on its tread and flange.

Where the gap between wheel and rail has two minima with a low hump between them, the two
interpenetration regions merge into one wide, nearly conformal patch, and separate Hertz points
(`railsim.contact.multipoint`) are the wrong model: a second point appears and vanishes as the hump
crosses a threshold. This module follows J. Piotrowski and W. Kik, "A simplified model of
wheel/rail contact mechanics for non-Hertzian problems and its application in rail vehicle dynamic
simulations", Vehicle System Dynamics 46(1-2), 2008, 27-48 (the "KP" method):

1. The wheel approaches its rail vertically by dz from its rigid position. At each wheel strip j
   (the profile's samples, of arc length h_j) the normal interpenetration at the virtual
   penetration is g_j = (EPSILON (dz - m_j) - (d_j - m_j)) cos(delta_j), d_j the rigid vertical
   gap, delta_j the contact angle in the track and m_j the bottom of the strip's valley
   (`_basins`): a dip whose hump rises above its deeper neighbour's virtual penetration is a patch
   of its own, measured from its own bottom, so that it starts to carry load where its real
   approach does, as a Hertz point would; a dip with a lower hump is measured from its neighbour's
   bottom, and in between m_j is interpolated linearly in the hump's height. (KP measure every
   strip from the deepest point, with which a second patch starts at EPSILON dz already loaded.)
   The contact area is where g_j > 0, strip j reaching |x| < x_j = sqrt(g_j / A_j) along the track,
   A_j = cos(gamma_j) / (2 r_j) the wheel's longitudinal curvature there (gamma_j its slope, r_j
   its radius; the rail is straight).
2. The pressure is semi-elliptic along the track, p = C_j sqrt(x_j^2 - x^2): strip j carries
   P_j = C_j (pi / 2) x_j^2 h_j.
3. C from the elastic approach: the half-space's normal displacement, (1 / (pi E*)) times the
   integral of p / distance (Boussinesq, every strip's pressure on every other), equals the real
   normal approach (dz - d_j) cos(delta_j). KP take one C per contact region and impose this at its
   deepest point. Here C(s) is piecewise linear along the wheel's arc, on nodes HAT apart, and the
   condition holds in Galerkin's sense: on each node's hat, weighted by the loads of the strips
   (every TARGET_STRIDE-th strip of the wheel, a fixed subset). A small penalty on C's differences
   between neighbouring nodes fixes the nodes the loaded strips barely reach. So the tread and the
   flange, when they touch apart, each take their own amplitude, as KP's regions do; where they
   merge, or where two dips of one patch exchange the deepest point, C changes continuously; and a
   circular Hertz contact, where a constant C meets the condition at every point, is exact.
4. dz from the wheel load: sum_j P_j cos(delta_j) = Q (the normal forces carry it).

The strips are summed in two parts at a fixed place on the wheel, where its slope reaches ROOT_TAN
(on S1002 between the tread's last stable contact point, tan 0.13, and the flange root's first,
tan 0.30): the tread, and the flange with its root. Each part's resultant is what the tables carry
as a contact point: its share of the load (the vertical components), the contact angle of its
resultant normal force, its load-weighted rolling radius and lateral position, and Kalker's
coefficients of the ellipse of its area with the largest half-length x_j as semi-axis along the
track.

Piotrowski and Kik take EPSILON = 0.55; here EPSILON = 0.5, which reproduces a circular Hertz
contact exactly (approach and area) and an elliptic one, for A/B from 0.17 to 4.3, to 2.5 % in the
approach and 6.5 % in the area (tests/test_semi_hertz.py); with 0.55 the areas are 7 to 12 % larger
than Hertz's. On a Hertzian tread the tables made of it stay close to those of Hertz's ellipses.
"""

import math

import numpy as np
from scipy.special import ellipe, ellipkm1

from railsim.errors import NumericalError

EPSILON = 0.5       # virtual over real penetration: exact for a circular Hertz contact (KP use 0.55)
TARGET_STRIDE = 4   # every so many strips of the wheel, where loaded, imposes the elastic approach
HAT = 2e-3          # m of arc between the nodes of the pressure amplitude C(s)
SMOOTHING = 1e-3    # weight of C's differences between neighbouring nodes, relative to the largest equation's
RIDGE = 1e-9        # and of C itself: it fixes a node without a target strip
ROOT_TAN = 0.2      # the wheel's slope (11 deg) that divides its tread from its flange and the flange's root
STRIP = 1e-4        # m of the wheel's arc per strip
PART_FIELDS = ("share", "angle", "radius", "lever", "a", "b")
_GAUSS_T, _GAUSS_W = np.polynomial.legendre.leggauss(8)


def strip_integral(x, distance):
    """The integral over x' in (-x, x) of sqrt(x^2 - x'^2) / sqrt(x'^2 + distance^2) [m].

    ``2 c (K(m) - E(m))``, c^2 = x^2 + distance^2, m = x^2 / c^2 (complete elliptic integrals, K by
    its complement 1 - m = distance^2 / c^2, precise where m is near 1): the Boussinesq kernel of a
    strip's semi-elliptic pressure seen from a point ``distance`` across.
    """
    c2 = x * x + distance * distance
    with np.errstate(invalid="ignore", divide="ignore"):
        safe = np.where(c2 > 0, c2, 1.0)
        return np.where(x > 0, 2 * np.sqrt(c2) * (ellipkm1(distance * distance / safe) - ellipe(x * x / safe)), 0.0)


def own_strip(x, width):
    """The integral of `strip_integral` (x, Y) over Y in (-width/2, width/2) [m^2]: a strip seen from
    its own middle, where the kernel is log-singular (Gauss-Legendre in t, Y = width t^4 / 2)."""
    t = 0.5 * (_GAUSS_T + 1)
    width = np.asarray(width, dtype=float)[..., None]
    values = strip_integral(np.asarray(x, dtype=float)[..., None], 0.5 * width * t ** 4)
    return width[..., 0] * np.sum(values * 4 * t ** 3 * 0.5 * _GAUSS_W, axis=-1)


class WheelStrips:
    """The strips of one wheel at one rigid position (left-side coordinates, see `railsim.contact.geometry`).

    Parameters
    ----------
    gap : ndarray, shape (m,)
        Rigid vertical gap of each strip [m], 0 at the contact.
    angle, slope : ndarray, shape (m,)
        Contact angle in the track (the roll included) and the wheel's own slope angle [rad].
    radius, arc, y_track : ndarray, shape (m,)
        Rolling radius [m], arc length along the profile [m] and lateral position in the track [m].
    flange : ndarray of bool, shape (m,)
        The strips of the flange part.
    """

    def __init__(self, gap, angle, slope, radius, arc, y_track, flange):
        self.gap, self.cos, self.sin = gap - gap.min(), np.cos(angle), np.sin(angle)
        self.curvature = np.cos(slope) / (2 * radius)
        self.radius, self.arc, self.y_track, self.flange = radius, arc, y_track, flange
        self.width = np.gradient(arc)
        self.basin, self.dips = _basins(self.gap)

    def references(self, approach):
        """Each strip's reference gap m_j [m], from which its virtual penetration is measured."""
        m = np.empty(len(self.dips))
        for k in sorted(range(len(self.dips)), key=lambda k: self.dips[k][0]):
            bottom, prominence, parent = self.dips[k]
            if parent is None:
                m[k] = bottom
                continue
            depth = EPSILON * (approach - m[parent])
            apart = 1.0 if depth <= 0 else min(prominence / depth, 1.0)
            m[k] = apart * bottom + (1 - apart) * m[parent]
        return m[self.basin]

    def loads(self, approach, e_star):
        """Each strip's normal force P_j [N] and half-length x_j [m] at the vertical approach dz [m]."""
        reference = self.references(approach)
        g = np.maximum((EPSILON * (approach - reference) - (self.gap - reference)) * self.cos, 0.0)
        on = np.flatnonzero(g > 0)
        x = np.sqrt(g[on] / self.curvature[on])
        width = self.width[on]
        # C(s) = sum_k c_k phi_k(s): hats phi_k on nodes HAT apart along the arc
        position = self.arc[on] / HAT
        first = np.floor(position).astype(int)
        nodes = np.unique(np.concatenate((first, first + 1)))
        hats = np.zeros((on.size, nodes.size))
        column = np.searchsorted(nodes, first)
        hats[np.arange(on.size), column] = 1 - (position - first)
        hats[np.arange(on.size), column + 1] = position - first
        chosen = on % TARGET_STRIDE == 0
        if not np.any(chosen):
            chosen = g[on] == g[on].max()
        target = on[chosen]
        distance = np.abs(self.arc[target][:, None] - self.arc[on][None, :])
        kernel = strip_integral(x[None, :], distance) * width[None, :]
        kernel[np.arange(target.size), np.flatnonzero(chosen)] = own_strip(x[chosen], width[chosen])
        test = hats[chosen] * (x[chosen] ** 2 * width[chosen])[:, None]  # each target weighted by its load
        system = test.T @ (kernel @ hats)
        real = (approach - self.gap[target]) * self.cos[target]
        scale = np.abs(np.diag(system)).max()
        step = np.diff(np.eye(nodes.size), axis=0)[np.diff(nodes) == 1]
        system += scale * (SMOOTHING * step.T @ step + RIDGE * np.eye(nodes.size))
        amplitude = np.maximum(hats @ np.linalg.solve(system, math.pi * e_star * test.T @ real), 0.0)
        loads = np.zeros_like(g)
        loads[on] = amplitude * 0.5 * math.pi * x * x * width
        half_length = np.zeros_like(g)
        half_length[on] = x
        return loads, half_length

    def solve(self, wheel_load, e_star):
        """The approach dz [m] at which the strips carry ``wheel_load`` [N], and the loads there: the
        secant method on log(vertical force) against log(dz), which is nearly linear (Hertz: slope
        1.5), bracketed by bisection where a step leaves the bracket."""
        last = {}

        def error(log_dz):
            last["approach"] = math.exp(log_dz)
            last["loads"] = self.loads(last["approach"], e_star)
            return math.log(float(np.dot(last["loads"][0], self.cos)) / wheel_load)

        lo, hi = math.log(1e-6), math.log(2e-6)
        f_lo, f_hi = error(lo), error(hi)
        while f_hi < 0:
            lo, f_lo, hi = hi, f_hi, hi + math.log(4)
            if hi > math.log(1e-2):
                raise NumericalError(f"no approach up to 10 mm carries a wheel load of {wheel_load:g} N")
            f_hi = error(hi)
        a, f_a, b, f_b = lo, f_lo, hi, f_hi  # the secant's two points; [lo, hi] brackets the root
        for _ in range(60):
            step = b - f_b * (b - a) / (f_b - f_a) if f_b != f_a else 0.5 * (lo + hi)
            if not lo < step < hi:
                step = 0.5 * (lo + hi)
            f_step = error(step)
            if f_step < 0:
                lo = step
            else:
                hi = step
            a, f_a, b, f_b = b, f_b, step, f_step
            if abs(f_step) < 1e-12 or hi - lo < 1e-12:
                break
        return last["approach"], *last["loads"]  # the last step evaluated is b

    def parts(self, wheel_load, e_star):
        """The tread's and the flange's resultants at ``wheel_load`` [N] (`PART_FIELDS`, each a pair:
        tread, flange): ``share`` of the vertical load [1], ``angle`` of the resultant normal force in
        the track [rad], load-weighted ``radius`` [m] and lateral position in the track ``lever``
        (``y_track``'s weighted mean) [m], and the semi-axes ``a`` (the largest half-length) and
        ``b`` (area / (pi a)) of the part's equivalent ellipse [m]. A part without load has share 0
        and the other part's angle, radius, lever and semi-axes 0."""
        _, loads, half_length = self.solve(wheel_load, e_star)
        out = {name: [0.0, 0.0] for name in PART_FIELDS}
        total = np.dot(loads, self.cos)
        for k, part in enumerate((~self.flange, self.flange)):
            load = loads[part]
            if not np.any(load > 0):
                continue
            vertical, lateral = np.dot(load, self.cos[part]), np.dot(load, self.sin[part])
            a = float(half_length[part].max())
            out["share"][k] = vertical / total
            out["angle"][k] = math.atan2(lateral, vertical)
            out["radius"][k] = np.dot(load, self.radius[part]) / load.sum()
            out["lever"][k] = np.dot(load, self.y_track[part]) / load.sum()
            out["a"][k], out["b"][k] = a, 2 * np.dot(half_length[part], self.width[part]) / (math.pi * a)
        for name in ("angle", "radius", "lever"):
            for k in (0, 1):
                if out["share"][k] == 0:
                    out[name][k] = out[name][1 - k]
        return out


def _basins(gap):
    """The dips of a gap function and the strips each one's valley holds (between its humps).

    Returns
    -------
    basin : ndarray of int, shape (m,)
        Each strip's dip.
    dips : list of (bottom, prominence, parent)
        Each dip's gap [m]; the height [m] of the lowest hump to climb from it to a deeper dip (its
        key col) over its bottom, and that deeper dip (None and inf for the deepest).
    """
    inner = np.flatnonzero((gap[1:-1] < gap[:-2]) & (gap[1:-1] <= gap[2:])) + 1
    lows = np.concatenate(([0] if gap[0] < gap[1] else [], inner, [gap.size - 1] if gap[-1] < gap[-2] else []))
    lows = lows.astype(int)
    if lows.size == 0:
        lows = np.array([int(np.argmin(gap))])
    humps = [int(a + np.argmax(gap[a:b + 1])) for a, b in zip(lows[:-1], lows[1:])]
    basin = np.searchsorted(np.array(humps, dtype=int), np.arange(gap.size), side="right")
    bottoms = gap[lows]
    dips = []
    for k, bottom in enumerate(bottoms):
        best = (math.inf, None)
        for direction in (-1, 1):
            col, j = -math.inf, k
            while 0 <= j + direction < lows.size:
                col = max(col, gap[humps[min(j, j + direction)]])
                j += direction
                if bottoms[j] < bottom:
                    best = min(best, (col, j), key=lambda pair: pair[0])
                    break
        dips.append((float(bottom), best[0] - bottom, best[1]))
    return basin, dips


def wheel_parts(side, y, roll, wheel_load, e_star):
    """`WheelStrips.parts` of the left wheel of ``side`` (a `railsim.contact.geometry._Side`) at each
    rigid position (y [m], roll [rad]); the right wheel is the left one at (-y, -roll).

    Returns
    -------
    dict of str to ndarray, shape (len(y), 2)
        `PART_FIELDS` for the tread (column 0) and the flange (column 1), ``lever`` as the lateral
        distance of the part's resultant from the wheelset centre, positive outward [m].
    """
    gaps, y_track = side.gaps(np.asarray(y, dtype=float), np.asarray(roll, dtype=float))
    slope = np.arctan(-side.w["slope"])
    lateral = side.w["lateral"]
    steep = (lateral < 0) & (-side.w["slope"] >= ROOT_TAN)
    flange = lateral <= lateral[steep].max() if np.any(steep) else np.zeros(lateral.size, dtype=bool)
    arc = np.concatenate(([0.0], np.cumsum(np.hypot(np.diff(side.Y), np.diff(side.Z)))))
    out = {name: np.empty((len(y), 2)) for name in PART_FIELDS}
    for row, (shift, phi) in enumerate(zip(y, roll)):
        parts = WheelStrips(gaps[row], slope + phi, slope, -side.Z, arc, y_track[row], flange).parts(wheel_load, e_star)
        for name in PART_FIELDS:
            out[name][row] = parts[name]
        out["lever"][row] -= shift
    return out
