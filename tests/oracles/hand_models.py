"""Hand-written reference models for the generated ``wheelset`` and ``bogie`` vehicles.

Written from docs/model.md ("Wheel-rail forces", "Energies and dissipation",
"Frame, signs and coordinates") and Eq. 14 as `model/wheel_rail.py` prints it;
nothing here imports ``model``, ``codegen`` or ``generated``. Everything is SI:
m, s, kg, N, rad, m/s.

Conventions
-----------
Each model is ``M q'' + C(v) q' + K(v) q = 0`` on a straight, perfect track
(eta = 0), linear model (eps = 1, F_fl = 0). The wheel-rail generalized forces
of one wheelset with coordinates (y, psi) are (Eq. 14)::

    kappa = 1 + r0 lam / e,   c_g = I_oy (v / r0)(lam / e)
    Q_y   = -(2 f11/v)(kappa y' - v psi) - (2 f12/v) psi' - (Q lam/e) y
            + gyro_lateral c_g psi'
    Q_psi = -2 f33 e ((lam/r0) y + (e/v) psi') + (2 f12/v)(kappa y' - v psi)
            - c_g y' - (2 f22/v) psi' + e Q lam psi

written as ``Q = -C_wr q' - K_wr q``. Parameter dicts are plain ``dict`` of
str to float; keys with a default may be left out:

- wheel-rail: ``m_o`` [kg], ``I_oz`` [kg m^2], ``e``, ``r0`` [m], ``lam`` [1],
  ``Q`` [N]; ``f11``, ``f33`` [N] (default ``chi * Q``), ``f12`` [N m],
  ``f22`` [N m^2] (default 0); ``I_oy`` [kg m^2] (default 0: no gyroscopic
  terms), ``gyro_lateral`` [0/1] (default 0); ``kappa`` [1] (default
  1 + r0 lam / e; override only to study the classical kappa = 1 kinematics).
- restrained wheelset: ``k_wy`` [N/m], ``k_wpsi`` [N m/rad], ``rho_wy``
  [N s/m], ``rho_wpsi`` [N m s/rad] (dampers default 0), totals on the wheelset.
- rigid bogie: ``m_b`` [kg], ``I_bz`` [kg m^2], ``a`` [m] (half wheelbase),
  ``k_cy`` [N/m], ``k_cx`` [N/m], ``d_s`` [m], ``rho_cy`` [N s/m],
  ``rho_cx`` [N s/m] (dampers default 0), each value for ONE element.

Note: the project's Eq. 14 always carries the gyroscopic yaw term -c_g y'
(there is no switch for it; ``gyro_lateral`` only switches the Q_y partner).
With Table 1's I_oy = 980 kg m^2 it is on here too; set ``I_oy = 0`` for
the gyro-free textbook model.
"""

import math

import numpy as np
import sympy

# A textbook free wheelset (the brief's "typical data"), for the Klingel check.
TYPICAL_WHEELSET = dict(m_o=1400.0, I_oz=700.0, e=0.75, r0=0.46, lam=0.14, Q=51250.0, chi=120.0,
                        k_wy=0.0, k_wpsi=0.0)


def restrained_wheelset_parameters(p):
    """Wheelset springs equal to one wheelset's primary suspension to a fixed bogie frame.

    From docs/model.md's V: the lateral pair gives k_oy dy^2 = 1/2 (2 k_oy) y^2, the
    longitudinal pair k_ox (d_o psi)^2 = 1/2 (2 k_ox d_o^2) psi^2; D likewise.

    Parameters
    ----------
    p : dict
        Reads ``k_oy``, ``k_ox``, ``d_o``, ``rho_oy``, ``rho_ox`` (dampers default 0).

    Returns
    -------
    dict
        A copy of ``p`` with ``k_wy = 2 k_oy`` [N/m], ``k_wpsi = 2 k_ox d_o^2`` [N m/rad],
        ``rho_wy = 2 rho_oy`` [N s/m], ``rho_wpsi = 2 rho_ox d_o^2`` [N m s/rad].
    """
    q = dict(p)
    q["k_wy"] = 2 * p["k_oy"]
    q["k_wpsi"] = 2 * p["k_ox"] * p["d_o"] ** 2
    q["rho_wy"] = 2 * p.get("rho_oy", 0.0)
    q["rho_wpsi"] = 2 * p.get("rho_ox", 0.0) * p["d_o"] ** 2
    return q


def creep_coefficients(p):
    """(f11 [N], f12 [N m], f22 [N m^2], f33 [N]) with docs/model.md's defaults.

    f11 = f33 = chi Q and f12 = f22 = 0 unless given in ``p``.
    """
    f11 = p["f11"] if "f11" in p else p["chi"] * p["Q"]
    f33 = p["f33"] if "f33" in p else p["chi"] * p["Q"]
    return f11, p.get("f12", 0.0), p.get("f22", 0.0), f33


def _wheel_rail(p, v):
    """C_wr, K_wr (nested 2x2 lists) of one wheelset, q = [y, psi]: Q = -C_wr q' - K_wr q.

    Plain arithmetic, so ``v`` and the values of ``p`` may be floats or sympy numbers.
    """
    lam, e, r0, Q = p["lam"], p["e"], p["r0"], p["Q"]
    f11, f12, f22, f33 = creep_coefficients(p)
    kappa = p["kappa"] if "kappa" in p else 1 + r0 * lam / e
    c_g = p.get("I_oy", 0) * (v / r0) * (lam / e)
    gl = p.get("gyro_lateral", 0)
    # Q_y  = -[2 f11 kappa/v] y' - [2 f12/v - gl c_g] psi' - [Q lam/e] y - [-2 f11] psi
    # Q_psi = -[-2 f12 kappa/v + c_g] y' - [2 f33 e^2/v + 2 f22/v] psi'
    #         - [2 f33 e lam/r0] y - [2 f12 - e Q lam] psi
    C = [[2 * f11 * kappa / v, 2 * f12 / v - gl * c_g],
         [-2 * f12 * kappa / v + c_g, 2 * f33 * e**2 / v + 2 * f22 / v]]
    K = [[Q * lam / e, -2 * f11],
         [2 * f33 * e * lam / r0, 2 * f12 - e * Q * lam]]
    return C, K


def _wheelset_lists(p, v):
    C, K = _wheel_rail(p, v)
    M = [[p["m_o"], 0], [0, p["I_oz"]]]
    C[0][0] += p.get("rho_wy", 0)
    C[1][1] += p.get("rho_wpsi", 0)
    K[0][0] += p["k_wy"]
    K[1][1] += p["k_wpsi"]
    return M, C, K


def _rigid_bogie_lists(p, v):
    """Sum over the two wheelsets of T_i^T (.) T_i, T_i = [[1, s_i a], [0, 1]], plus the frame."""
    a = p["a"]
    Cw, Kw = _wheel_rail(p, v)
    C = [[0, 0], [0, 0]]
    K = [[0, 0], [0, 0]]
    for s in (+1, -1):
        T = [[1, s * a], [0, 1]]
        for A, W in ((C, Cw), (K, Kw)):
            for r in range(2):
                for c in range(2):
                    A[r][c] += sum(T[k][r] * W[k][m] * T[m][c] for k in range(2) for m in range(2))
    m_o, I_oz = p["m_o"], p["I_oz"]
    M = [[p["m_b"] + 2 * m_o, 0], [0, p["I_bz"] + 2 * (I_oz + m_o * a**2)]]
    C[0][0] += 2 * p.get("rho_cy", 0)
    C[1][1] += 2 * p.get("rho_cx", 0) * p["d_s"] ** 2
    K[0][0] += 2 * p["k_cy"]
    K[1][1] += 2 * p["k_cx"] * p["d_s"] ** 2
    return M, C, K


def _as_arrays(lists):
    return tuple(np.array(A, dtype=float) for A in lists)


def wheelset_matrices(p, v):
    """M, C(v), K(v) of one wheelset held by lateral and yaw springs to a fixed frame.

    ``M q'' + C q' + K q = 0`` with q = [y, psi]: Eq. 14 plus the spring
    forces -k_wy y, -k_wpsi psi and damper forces -rho_wy y', -rho_wpsi psi'.

    Parameters
    ----------
    p : dict
        Wheel-rail keys and ``k_wy``, ``k_wpsi`` (, ``rho_wy``, ``rho_wpsi``); see the module.
    v : float
        Speed [m/s], > 0.

    Returns
    -------
    M, C, K : ndarray, shape (2, 2)
        Rows/columns [y, psi]; units kg, kg m^2 (M), N s/m .. N m s (C), N/m .. N m (K).
    """
    return _as_arrays(_wheelset_lists(p, v))


def rigid_bogie_matrices(p, v):
    """M, C(v), K(v) of the classical rigid bogie on a fixed carbody, q = [y, psi] of the bogie.

    Two wheelsets rigidly fixed at x = s_i a (s_1 = +1 leading, s_2 = -1): wheelset i
    has y_i = y + s_i a psi and psi_i = psi, so its Eq. 14 forces enter through
    T_i = [[1, s_i a], [0, 1]] as T_i^T C_wr T_i and T_i^T K_wr T_i. Mass
    diag(m_b + 2 m_o, I_bz + 2 (I_oz + m_o a^2)).

    Secondary suspension to the fixed carbody, read from docs/model.md's V and D
    with y_c = psi_c = phi_c = 0 and no bogie roll: the lateral pair has
    dy = -y, giving k_cy y^2 in V (stiffness 2 k_cy on y, damping 2 rho_cy);
    the longitudinal pair at +-d_s has delta = -d_s psi, giving k_cx d_s^2 psi^2
    (stiffness 2 k_cx d_s^2 on psi, damping 2 rho_cx d_s^2).

    Choices/doubts: the project's bogie has a roll coordinate phi_b that couples
    through h_cb (secondary lateral) and h_ob (primary lateral); it is absent
    here (a generated bogie with roll is exactly this model only if phi_b is
    dropped or its couplings vanish). Wheelset roll is not a coordinate in the
    project either (phi_i = (lam/e) y_i, in kappa only).

    Parameters
    ----------
    p : dict
        Wheel-rail keys and ``m_b``, ``I_bz``, ``a``, ``k_cy``, ``k_cx``, ``d_s``
        (, ``rho_cy``, ``rho_cx``); see the module.
    v : float
        Speed [m/s], > 0.

    Returns
    -------
    M, C, K : ndarray, shape (2, 2)
        Rows/columns [y, psi] of the bogie.
    """
    return _as_arrays(_rigid_bogie_lists(p, v))


# -- stability ------------------------------------------------------------------------

def state_matrix(M, C, K):
    """A = [[0, I], [-M^-1 K, -M^-1 C]], shape (2n, 2n), for M, C, K of shape (n, n)."""
    n = M.shape[0]
    Minv = np.linalg.inv(M)
    return np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]])


def max_real_part(M, C, K):
    """Largest real part [1/s] of the eigenvalues of ``state_matrix(M, C, K)``."""
    return float(np.max(np.linalg.eigvals(state_matrix(M, C, K)).real))


def _exact(p):
    """The values of ``p`` as exact sympy rationals (their decimal repr)."""
    return {k: sympy.Rational(repr(float(x))) for k, x in p.items()}


def hurwitz_conditions(builder, p):
    """Routh-Hurwitz functions of v of the 4th-order polynomial det(M s^2 + C(v) s + K(v)).

    Parameters
    ----------
    builder : callable
        ``builder(p, v) -> (M, C, K)`` as nested 2x2 lists (plain arithmetic).
    p : dict
        Parameters, made exact rationals before use.

    Returns
    -------
    v : sympy.Symbol
        The speed symbol (positive).
    a : list of sympy.Expr, length 5
        a[k] is the coefficient of s^k, multiplied by the positive factor v^n
        that makes all of them polynomials in v [SI units of that product].
    H3 : sympy.Expr
        a3 a2 a1 - a3^2 a0 - a4 a1^2, a polynomial in v. The system is
        asymptotically stable iff every a[k] > 0 and H3 > 0.
    """
    v, s = sympy.symbols("v s", positive=True)
    M, C, K = (sympy.Matrix(A) for A in builder(_exact(p), v))
    char = sympy.together((M * s**2 + C * s + K).det())
    num, den = sympy.fraction(char)
    den = sympy.factor(den)
    # den is a positive constant times a power of v: dropping it keeps every sign for v > 0.
    assert den.free_symbols <= {v} and sympy.Poly(den, v).is_monomial, den
    if sympy.Poly(den, v).LC() < 0:
        num = -num
    poly = sympy.Poly(sympy.expand(num), s)
    a = [sympy.expand(poly.coeff_monomial(s**k)) for k in range(5)]
    H3 = sympy.expand(a[3] * a[2] * a[1] - a[3] ** 2 * a[0] - a[4] * a[1] ** 2)
    return v, a, H3


def _critical_speed_routh(builder, p):
    v, a, H3 = hurwitz_conditions(builder, p)
    conds = a + [H3]
    roots = set()
    for c in conds:
        if c.free_symbols:
            for r in sympy.Poly(c, v).real_roots():
                x = sympy.N(r, 40)
                if x > 0:
                    roots.add(x)
    roots = sorted(roots)

    def stable(x):
        return all(c.subs(v, x) > 0 for c in conds)

    edges = [sympy.Float(0, 40)] + roots
    for lo, hi in zip(edges, roots + [None]):
        mid = 2 * lo + 1 if hi is None else (lo + hi) / 2
        if not stable(mid):
            return float(lo)
    return math.inf


def _critical_speed_eig(builder, p, v_min, v_max, n_grid, rtol):
    def g(x):
        return max_real_part(*_as_arrays(builder(p, x)))

    grid = np.geomspace(v_min, v_max, n_grid)
    values = [g(x) for x in grid]
    if values[0] > 0:
        return 0.0
    for k in range(1, n_grid):
        if values[k] > 0:
            lo, hi = grid[k - 1], grid[k]
            while hi - lo > rtol * hi:
                mid = 0.5 * (lo + hi)
                lo, hi = (lo, mid) if g(mid) > 0 else (mid, hi)
            return 0.5 * (lo + hi)
    return math.inf


def wheelset_critical_speed_routh(p):
    """Linear critical speed [m/s] of the restrained wheelset by Routh-Hurwitz.

    The coefficients of det(M s^2 + C(v) s + K(v)) come from sympy on the
    hand-written matrices with exact rational parameters; the stability
    conditions (every a_k > 0, H3 > 0) are polynomials in v, whose positive
    real roots are isolated exactly (``Poly.real_roots``). The critical speed
    is the lowest root at which the system goes from stable to unstable. With
    no dampers, f12 = f22 = 0 and I_oy = 0, H3 = v^2 (alpha - beta v^2) (up to
    a positive factor), so v_c = sqrt(alpha / beta) in closed form; otherwise
    the roots are those of a higher-degree polynomial (no bracketing needed).

    Parameters
    ----------
    p : dict
        As for ``wheelset_matrices``.

    Returns
    -------
    float
        v_c [m/s]; 0.0 if unstable already as v -> 0+, ``math.inf`` if stable at every v.
    """
    return _critical_speed_routh(_wheelset_lists, p)


def wheelset_critical_speed_eig(p, v_min=0.1, v_max=1000.0, n_grid=400, rtol=1e-12):
    """Linear critical speed [m/s] of the restrained wheelset from the eigenvalues.

    The first sign change of the largest real part of eig(A(v)) on a geometric
    grid of ``n_grid`` speeds in [v_min, v_max] [m/s], refined by bisection to
    relative width ``rtol``.

    Returns
    -------
    float
        v_c [m/s]; 0.0 if unstable at v_min, ``math.inf`` if stable up to v_max.
    """
    return _critical_speed_eig(_wheelset_lists, p, v_min, v_max, n_grid, rtol)


def rigid_bogie_critical_speed(p, method="routh", **kwargs):
    """Linear critical speed [m/s] of ``rigid_bogie_matrices``.

    Parameters
    ----------
    p : dict
    method : {"routh", "eig"}
        As ``wheelset_critical_speed_routh`` / ``wheelset_critical_speed_eig``;
        ``kwargs`` go to the eigenvalue search.

    Returns
    -------
    float
        v_c [m/s]; 0.0 if unstable as v -> 0+, ``math.inf`` if never unstable.
    """
    if method == "routh":
        return _critical_speed_routh(_rigid_bogie_lists, p)
    if method == "eig":
        opts = dict(v_min=0.1, v_max=1000.0, n_grid=400, rtol=1e-12)
        opts.update(kwargs)
        return _critical_speed_eig(_rigid_bogie_lists, p, **opts)
    raise ValueError(f"unknown method {method!r}")


# -- kinematics -----------------------------------------------------------------------

def klingel_wavelength(p):
    """Klingel's kinematic wavelength 2 pi sqrt(r0 e / lam) [m]. Reads ``r0``, ``e``, ``lam``."""
    return 2 * math.pi * math.sqrt(p["r0"] * p["e"] / p["lam"])


def kinematic_wavelength(p):
    """Low-speed wavelength of Eq. 14's kinematics, 2 pi sqrt(kappa r0 e / lam) [m].

    Eq. 14's lateral creepage is kappa y'/v - psi (the tied roll rate adds
    r0 lam/e y'/v), so pure rolling gives kappa y' = v psi, psi' = -(v lam/(e r0)) y,
    a wavelength sqrt(kappa) times Klingel's. ``kappa`` defaults to 1 + r0 lam/e.
    """
    kappa = p["kappa"] if "kappa" in p else 1 + p["r0"] * p["lam"] / p["e"]
    return klingel_wavelength(p) * math.sqrt(kappa)


def oscillatory_wavelength(M, C, K, v):
    """Wavelength v / f [m] of the least damped oscillatory eigenvalue pair at speed v [m/s]."""
    lam = np.linalg.eigvals(state_matrix(M, C, K))
    osc = lam[lam.imag > 1e-9 * np.abs(lam).max()]
    if osc.size == 0:
        raise ValueError("no oscillatory eigenvalue")
    w = osc[np.argmax(osc.real)].imag
    return 2 * math.pi * v / w
