"""Hertz contact ellipse and Kalker's linear creep coefficients.

Hertz. Two bodies whose gap near the contact point is h = A x^2 + B y^2
(A, B > 0 the principal relative curvatures, A = (1/R1x + 1/R2x)/2 and so on)
touch, under a normal force N, on an ellipse of semi-axes a (along x) and b
(along y). With e the eccentricity of the ellipse, K(e) and E(e) the complete
elliptic integrals of the first and second kind (argument m = e^2) and
1/E* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2, the classical relations are (Johnson,
Contact Mechanics, 1985, ch. 4; with the major semi-axis along the smaller
relative curvature):

    B/A = ((major/minor)^2 E - K) / (K - E),
    major^3 = 3 N (K - E) / (2 pi E* A_min e^2),    minor = major sqrt(1 - e^2),

where A_min is the smaller of A, B. The eccentricity is found from the first
relation by a root search (not a table); equal curvatures give a circle of
radius (3 N R / (4 E*))^(1/3), R = 1 / (2A).

Kalker. The linear creep forces of the contact (Kalker's linear theory of
rolling contact) are

    Fx = -f11 nu_x,  Fy = -f22 nu_y - f23 phi,  Mz = f23 nu_y - f33 phi,
    f11 = G a b C11,  f22 = G a b C22,  f23 = G (a b)^(3/2) C23,  f33 = G (a b)^2 C33,

with a the semi-axis in the rolling direction, G the shear modulus and C_ij
Kalker's coefficients, functions of a/b and Poisson's ratio. The values of
C11, C22 and C23 below are those of Kalker's table (J.J. Kalker, Three-
dimensional Elastic Bodies in Rolling Contact, Kluwer, 1990, Table E.3; the
same table as in Kalker's 1967 thesis), as carried by the open-source
CONTACT package of E.A.H. Vollebregt and J.J. Kalker (module m_hertz,
subroutine linrol), for nu = 0, 0.25, 0.5 and g = a/b or b/a = 0.1 ... 1.0.
Outside the table (g < 0.1) the slender-ellipse asymptotes of the same
source are used. Between table rows the coefficients are interpolated
linearly in g; between the three Poisson's ratios by the quadratic through
them.

C33 (the spin moment): no verified copy of that column of Kalker's table is
at hand, so the column below is railsim's own solution of the same linear
theory (`railsim.contact.linear_theory`, which reproduces the published
C11 and C22 within 1.7 % and C23 within 2.1 % at every row). Below g = 0.1 it
has, for narrow ellipses, the strip-theory limit C33 = pi^2 / (16 (1 - nu) g)
(each lateral strip a two-dimensional rolling contact of the local
longitudinal creepage -phi y, with the strip law that gives Kalker's C11
limit pi^2 / (4 (1 - nu))); for ellipses long in the rolling direction,
rows solved down to b/a = 0.02, and NaN beyond (a/b > 50).
"""

import math

import numpy as np

from railsim.checks import in_range, instance, number, numeric_array, positive
from railsim.contact.linear_theory import C33_ROWS
from railsim.errors import RailsimInputError

YOUNG = 2.1e11    # Pa, steel
POISSON = 0.28    # steel (Kalker's and CONTACT's usual value)

# Kalker's table (see the module docstring): rows g = 0.1, 0.2, ..., 1.0; per coefficient the
# values at nu = 0, 0.25, 0.5. "narrow": a/b = g <= 1 (ellipse short in the rolling direction);
# "long": b/a = g < 1 (ellipse long in the rolling direction; its g = 1 row is the circle again).
_G = np.linspace(0.1, 1.0, 10)
_NU = (0.0, 0.25, 0.5)
_KALKER = {
    "narrow": {
        "C11": [[2.51, 3.31, 4.85], [2.59, 3.37, 4.81], [2.68, 3.44, 4.80], [2.78, 3.53, 4.82],
                [2.88, 3.62, 4.83], [2.98, 3.72, 4.91], [3.09, 3.81, 4.97], [3.19, 3.91, 5.05],
                [3.29, 4.01, 5.12], [3.40, 4.12, 5.20]],
        "C22": [[2.51, 2.52, 2.53], [2.59, 2.63, 2.66], [2.68, 2.75, 2.81], [2.78, 2.88, 2.98],
                [2.88, 3.01, 3.14], [2.98, 3.14, 3.31], [3.09, 3.28, 3.48], [3.19, 3.41, 3.65],
                [3.29, 3.54, 3.82], [3.40, 3.67, 3.98]],
        "C23": [[0.334, 0.473, 0.731], [0.483, 0.603, 0.809], [0.607, 0.715, 0.889], [0.720, 0.823, 0.977],
                [0.827, 0.929, 1.07], [0.930, 1.03, 1.18], [1.03, 1.14, 1.29], [1.13, 1.25, 1.40],
                [1.23, 1.36, 1.51], [1.33, 1.47, 1.63]],
    },
    "long": {
        "C11": [[10.7, 11.7, 12.9], [6.96, 7.78, 8.82], [5.57, 6.34, 7.34], [4.84, 5.57, 6.57],
                [4.37, 5.10, 6.11], [4.06, 4.78, 5.80], [3.82, 4.54, 5.58], [3.65, 4.36, 5.42],
                [3.51, 4.22, 5.30], [3.40, 4.12, 5.20]],
        "C22": [[10.7, 12.8, 16.0], [6.96, 8.14, 9.79], [5.57, 6.40, 7.51], [4.84, 5.48, 6.31],
                [4.37, 4.90, 5.56], [4.06, 4.50, 5.04], [3.82, 4.21, 4.67], [3.65, 3.99, 4.39],
                [3.51, 3.81, 4.16], [3.40, 3.67, 3.98]],
        "C23": [[12.2, 14.6, 18.0], [5.72, 6.63, 7.89], [3.79, 4.32, 5.01], [2.88, 3.24, 3.70],
                [2.35, 2.62, 2.96], [2.01, 2.23, 2.50], [1.76, 1.95, 2.18], [1.58, 1.75, 1.94],
                [1.44, 1.59, 1.77], [1.33, 1.47, 1.63]],
    },
}
# C33 from railsim.contact.linear_theory.c33_column (see the module docstring): per case, the rows
# C33_ROWS of g, each with the values at nu = 0, 0.25, 0.5.
_C33_ROWS = np.array(C33_ROWS)
_C33 = {
    "narrow": [
        [31.2304, 41.5, 61.7569], [12.2498, 16.1344, 23.5942], [6.4596, 8.3399, 11.7843], [3.4702, 4.2965, 5.7042],
        [2.4983, 2.9726, 3.7404], [2.0223, 2.3204, 2.7858], [1.7662, 1.9619, 2.2581], [1.5597, 1.6775, 1.8528],
        [1.447, 1.521, 1.6316], [1.3472, 1.3824, 1.4375], [1.2587, 1.256, 1.257], [1.2004, 1.1764, 1.1491],
    ],
    "long": [
        [0.8551, 0.5423, 0.2221], [0.8283, 0.5339, 0.2162], [0.8188, 0.5525, 0.2586], [0.8351, 0.6078, 0.3473],
        [0.8697, 0.6748, 0.4458], [0.9104, 0.7439, 0.5444], [0.9637, 0.8236, 0.6536], [1.0167, 0.9015, 0.7597],
        [1.054, 0.9621, 0.8482], [1.0977, 1.0284, 0.9426], [1.1661, 1.1216, 1.0671], [1.2004, 1.1764, 1.1491],
    ],
}
KALKER_SOURCE = ("J.J. Kalker, Three-dimensional Elastic Bodies in Rolling Contact (Kluwer, 1990), Table E.3, "
                 "as in CONTACT (Vollebregt & Kalker, Apache-2.0), m_hertz.f90, linrol")


YOUNG_RANGE = (1e9, 1e12)       # Pa: plastics to the stiffest metals
WHEEL_LOAD_RANGE = (100.0, 1e6)  # N per wheel


def effective_modulus(young=YOUNG, poisson=POISSON, young2=None, poisson2=None):
    """E* of two bodies [Pa]: 1/E* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2 (same material by default)."""
    young, poisson = _material(young, poisson)
    young2, poisson2 = _material(young if young2 is None else young2, poisson if poisson2 is None else poisson2,
                                 "young2", "poisson2")
    return 1.0 / ((1 - poisson ** 2) / young + (1 - poisson2 ** 2) / young2)


def _material(young, poisson, young_name="young", poisson_name="poisson"):
    """Young's modulus [Pa] and Poisson's ratio, checked."""
    return (in_range(number(young, young_name, "Pa"), young_name, *YOUNG_RANGE, "Pa (2.1e11 for steel)"),
            _poisson(poisson, poisson_name))


def _poisson(value, name="poisson"):
    return in_range(number(value, name), name, 0.0, 0.5, "(Poisson's ratio; 0.28 for steel)")


def _array(values, name, allow_nan=False):
    """``values`` as a float array of numbers > 0 (NaN allowed with ``allow_nan``), else RailsimInputError."""
    array = numeric_array(values, name)
    if array.size == 0:
        raise RailsimInputError(f"{name} = {values!r:.60}: expected at least one value", name)
    ok = (array > 0) & np.isfinite(array)
    if allow_nan:
        ok |= np.isnan(array)
    if not np.all(ok):
        value = float(array[~ok].flat[0])
        raise RailsimInputError(f"{name} = {value:g}: expected finite values > 0", name)
    return array


def hertz_ellipse(a_curvature, b_curvature, normal_force, young=YOUNG, poisson=POISSON):
    """Semi-axes of the Hertz contact ellipse.

    Parameters
    ----------
    a_curvature, b_curvature : float or array_like
        Principal relative curvatures A (rolling direction x) and B (lateral y) [1/m], > 0.
    normal_force : float or array_like
        N [N], > 0.
    young, poisson : float
        Both bodies' Young's modulus [Pa] and Poisson's ratio.

    Returns
    -------
    a, b : ndarray
        Semi-axes along x and y [m], shape of the broadcast inputs.

    Raises
    ------
    RailsimInputError
        A curvature <= 0 (no Hertzian contact: a conformal or concave pair), a force <= 0, a
        material constant out of range, or values that are not numbers.
    """
    curvatures = (_array(a_curvature, "a_curvature"), _array(b_curvature, "b_curvature"))
    return _semi_axes(*curvatures, _array(normal_force, "normal_force"), effective_modulus(young, poisson))


def _semi_axes(a_curvature, b_curvature, normal_force, e_star):
    """`hertz_ellipse` of checked arrays; NaN where A or B is not > 0 (no Hertzian contact)."""
    try:
        A, B, N = np.broadcast_arrays(a_curvature, b_curvature, normal_force)
    except ValueError:
        raise RailsimInputError(f"a_curvature, b_curvature and normal_force of shapes {np.shape(a_curvature)}, "
                                f"{np.shape(b_curvature)} and {np.shape(normal_force)}: expected shapes that "
                                "broadcast together", "normal_force") from None
    a, b = np.full(A.shape, np.nan), np.full(A.shape, np.nan)
    for index in np.ndindex(A.shape):
        if A[index] > 0 and B[index] > 0 and np.isfinite(A[index] + B[index]):
            major, minor = _ellipse(min(A[index], B[index]), max(A[index], B[index]), N[index], e_star)
            a[index], b[index] = (major, minor) if A[index] <= B[index] else (minor, major)
    return a, b


def _ellipse(small, large, force, e_star):
    """(major, minor) semi-axes for relative curvatures small <= large."""
    from scipy.optimize import brentq
    from scipy.special import ellipe, ellipkm1

    ratio = large / small
    if ratio - 1.0 < 1e-12:
        radius = (3 * force / (4 * e_star * 2 * small)) ** (1 / 3)
        return radius, radius

    def k_minus_e_over_m(k2):
        """(K - E)/e^2 with e^2 = 1 - k2, by the series near the circle where K - E cancels."""
        m = 1.0 - k2
        if m < 1e-6:
            return math.pi / 4 * (1 + 3 * m / 8)  # (K - E)/m = pi/4 (1 + 3m/8 + ...)
        return (ellipkm1(k2) - ellipe(m)) / m

    def mismatch(log_k):  # k = minor/major; B/A of the ellipse minus the given one
        k2 = math.exp(2 * log_k)
        m = 1.0 - k2
        big_k, big_e = ellipkm1(k2), ellipe(m)
        return (big_e / k2 - big_k) / (m * k_minus_e_over_m(k2)) - ratio

    # B/A grows without bound as k -> 0 and tends to 1 as k -> 1: bracket ln k in [ln 1e-8, 0).
    log_k = brentq(mismatch, math.log(1e-8), -1e-12, xtol=1e-14, rtol=1e-14, maxiter=200)
    k2 = math.exp(2 * log_k)
    major = (3 * force * k_minus_e_over_m(k2) / (2 * math.pi * e_star * small)) ** (1 / 3)
    return major, major * math.sqrt(k2)


def kalker_coefficients(a_over_b, poisson=POISSON):
    """Kalker's linear creep coefficients C11, C22, C23, C33 for an ellipse a/b and Poisson's ratio.

    Parameters
    ----------
    a_over_b : float or array_like
        Semi-axis in the rolling direction over the lateral one, > 0.
    poisson : float
        0 <= nu <= 0.5.

    Returns
    -------
    dict of str to ndarray
        ``C11``, ``C22``, ``C23``, ``C33`` (dimensionless), shape of ``a_over_b``; NaN where a/b is
        NaN, and C33 NaN where a/b > 50 (see the module docstring).
    """
    return _coefficients(_array(a_over_b, "a_over_b"), _poisson(poisson))


def _coefficients(ratio, poisson):
    """`kalker_coefficients` of a checked ratio (NaN where it is NaN)."""
    out = {name: np.full(ratio.shape, np.nan) for name in ("C11", "C22", "C23", "C33")}
    weights = _poisson_weights(poisson)
    for index in np.ndindex(ratio.shape):
        g = ratio[index]
        if not (np.isfinite(g) and g > 0):
            continue
        case, g = ("narrow", g) if g <= 1.0 else ("long", 1.0 / g)
        if g < 0.1:
            values = _asymptotes(case, g, poisson)
        else:
            values = {name: float(np.interp(g, _G, np.asarray(_KALKER[case][name]) @ weights))
                      for name in ("C11", "C22", "C23")}
        values["C33"] = _spin_coefficient(case, g, weights, poisson)
        for name, column in out.items():
            column[index] = values[name]
    return out


def _spin_coefficient(case, g, weights, nu):
    """C33 from the column _C33: for narrow ellipses g C33 is interpolated (it tends to the strip
    limit pi^2 / (16 (1 - nu)), taken below the first row), for long ones C33 itself."""
    column = np.asarray(_C33[case]) @ weights
    if case == "narrow":
        if g < _C33_ROWS[0]:
            return math.pi ** 2 / (16 * (1 - nu) * g)
        return float(np.interp(g, _C33_ROWS, _C33_ROWS * column)) / g
    return float(np.interp(g, _C33_ROWS, column)) if g >= _C33_ROWS[0] else math.nan


def _poisson_weights(nu):
    """Lagrange weights of the quadratic through nu = 0, 0.25, 0.5."""
    n0, n1, n2 = _NU
    return np.array([(nu - n1) * (nu - n2) / ((n0 - n1) * (n0 - n2)),
                     (nu - n0) * (nu - n2) / ((n1 - n0) * (n1 - n2)),
                     (nu - n0) * (nu - n1) / ((n2 - n0) * (n2 - n1))])


def _asymptotes(case, g, nu):
    """Kalker's slender-ellipse limits for g = a/b -> 0 ("narrow") or g = b/a -> 0 ("long")."""
    pi = math.pi
    if case == "narrow":
        return {"C11": pi ** 2 / (4 * (1 - nu)), "C22": pi ** 2 / 4,
                "C23": pi * math.sqrt(g) / (3 * (1 - nu)) * (1 + nu * (math.log(16 / g) - 5))}
    lam = math.log(16 / g ** 2)
    w = (1 - nu) * lam + 2 * nu
    return {"C11": 2 * pi / ((lam - 2 * nu) * g) * (1 + (3 - math.log(4)) / (lam - 2 * nu)),
            "C22": 2 * pi / (g * w) * (1 + (1 - nu) * (3 - math.log(4)) / w),
            "C23": 2 * pi / (3 * g ** 1.5 * ((1 - nu) * lam - 2 + 4 * nu))}


def creep_coefficients(a, b, shear_modulus=None, poisson=POISSON, young=YOUNG):
    """Kalker's linear creep coefficients f11, f22 [N], f23 [N m] and f33 [N m^2] of ellipses (a, b).

    Parameters
    ----------
    a, b : array_like
        Semi-axes in the rolling and lateral directions [m], > 0 (NaN: no contact, NaN out).
    shear_modulus : float, optional
        G [Pa]; default E / (2 (1 + nu)).

    Returns
    -------
    dict of str to ndarray
        ``f11``, ``f22``, ``f23``, ``f33`` and the ``C11``, ``C22``, ``C23``, ``C33`` used.
    """
    a, b = _array(a, "a", allow_nan=True), _array(b, "b", allow_nan=True)
    young, poisson = _material(young, poisson)
    g_mod = young / (2 * (1 + poisson)) if shear_modulus is None else positive(shear_modulus, "shear_modulus", "Pa")
    with np.errstate(invalid="ignore", divide="ignore"):
        c = _coefficients(a / b, poisson)
    ab = a * b
    return {"f11": g_mod * ab * c["C11"], "f22": g_mod * ab * c["C22"], "f23": g_mod * ab ** 1.5 * c["C23"],
            "f33": g_mod * ab ** 2 * c["C33"], **c}


def contact_creep_table(geometry, wheel_load, young=YOUNG, poisson=POISSON):
    """Hertz ellipses and creep coefficients of both wheels along a `ContactGeometry`.

    The normal force of each wheel is ``wheel_load / cos(contact angle)``: the vertical wheel load
    carried by the contact normal alone (the quasi-static value without lateral force, as usual
    for tabulated contact data).

    Parameters
    ----------
    geometry : ContactGeometry
    wheel_load : float
        Vertical load per wheel [N].

    Returns
    -------
    dict of str to ndarray, shape (n,)
        ``normal_{side}`` [N], ``a_{side}``, ``b_{side}`` [m], ``f11_{side}``, ``f22_{side}`` [N],
        ``f23_{side}`` [N m], ``f33_{side}`` [N m^2] for side in left, right. NaN where the contact
        is not Hertzian (B <= 0).
    """
    from railsim.contact.geometry import ContactGeometry

    instance(geometry, ContactGeometry, "geometry", "a ContactGeometry (contact_geometry(...))")
    wheel_load = in_range(number(wheel_load, "wheel_load", "N"), "wheel_load", *WHEEL_LOAD_RANGE,
                          "N (the vertical load per wheel)")
    out = {}
    for side in ("left", "right"):
        normal = wheel_load / np.cos(getattr(geometry, f"angle_{side}"))
        point = point_creep_coefficients(getattr(geometry, f"a_{side}"), getattr(geometry, f"b_{side}"), normal,
                                         young, poisson)
        out.update({f"{name}_{side}": values for name, values in point.items()})
    return out


def point_creep_coefficients(a_curvature, b_curvature, normal, young=YOUNG, poisson=POISSON):
    """The Hertz ellipse and Kalker's coefficients of contact points at normal forces ``normal``.

    Parameters
    ----------
    a_curvature, b_curvature : ndarray, shape (n,)
        Relative curvatures A (rolling direction) and B (across) [1/m].
    normal : ndarray, shape (n,)
        Normal forces [N], >= 0.

    Returns
    -------
    dict of str to ndarray, shape (n,)
        ``normal`` [N], ``a``, ``b`` [m], ``f11``, ``f22`` [N], ``f23`` [N m], ``f33`` [N m^2]; NaN
        where the loaded contact is not Hertzian (B <= 0), 0 where the normal force is 0.
    """
    normal = np.broadcast_to(np.asarray(normal, dtype=float), np.shape(a_curvature))
    loaded = normal > 0
    a, b = _semi_axes(a_curvature, b_curvature, np.where(loaded, normal, 1.0), effective_modulus(young, poisson))
    f = creep_coefficients(a, b, poisson=poisson, young=young)
    out = {"normal": normal, "a": np.where(loaded, a, 0.0), "b": np.where(loaded, b, 0.0)}
    out.update({name: np.where(loaded, f[name], 0.0) for name in ("f11", "f22", "f23", "f33")})
    return out
