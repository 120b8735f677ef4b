"""Tests of tests/oracles/hand_models.py, the generator-independent references for issue 13.

Nothing here touches model/, codegen/ or generated/. SI throughout (speeds in m/s).
"""

import math

import numpy as np
import pytest
import sympy

from tests.oracles import hand_models as hm
from tests.oracles.table1 import TABLE1_MODEL_MD as TABLE1

RESTRAINED = hm.restrained_wheelset_parameters(TABLE1)   # k_wy = 2 k_oy, k_wpsi = 2 k_ox d_o^2


def eq14(p, y, psi, yd, psid, v):
    """Q_y [N], Q_psi [N m] of one wheelset, typed straight from docs/model.md Eq. 14 (eta = 0)."""
    lam, e, r0, Q = p["lam"], p["e"], p["r0"], p["Q"]
    f11 = f33 = p["chi"] * p["Q"]
    f12, f22 = p.get("f12", 0.0), p.get("f22", 0.0)
    kappa = 1 + r0 * lam / e
    c_g = p.get("I_oy", 0.0) * (v / r0) * (lam / e)
    Q_y = (-(2 * f11 / v) * (kappa * yd - v * psi) - (2 * f12 / v) * psid - (Q * lam / e) * y
           + p.get("gyro_lateral", 0.0) * c_g * psid)
    Q_psi = (-2 * f33 * e * ((lam / r0) * y + (e / v) * psid) + (2 * f12 / v) * (kappa * yd - v * psi)
             - c_g * yd - (2 * f22 / v) * psid + e * Q * lam * psi)
    return np.array([Q_y, Q_psi])


ALL_TERMS = dict(TABLE1, f12=0.83 * 51250, f22=0.83 * 51250, gyro_lateral=1.0)


@pytest.mark.parametrize("p", [TABLE1, ALL_TERMS], ids=["table1", "f12-f22-gyro"])
def test_wheelset_matrices_are_eq14_plus_springs(p):
    """-C q' - K q equals Eq. 14 minus the spring and damper forces, for random states.

    Guards the arrangement of Eq. 14's terms into the C and K entries (signs, rows)."""
    q = dict(hm.restrained_wheelset_parameters(p), rho_wy=3e3, rho_wpsi=7e2)
    rng = np.random.default_rng(1)
    for v in (3.0, 40.0):
        M, C, K = hm.wheelset_matrices(q, v)
        assert M.shape == C.shape == K.shape == (2, 2)
        np.testing.assert_array_equal(M, np.diag([q["m_o"], q["I_oz"]]))
        for _ in range(5):
            x, xd = rng.normal(size=2) * 1e-3, rng.normal(size=2) * 1e-2
            expected = (eq14(q, *x, *xd, v) - np.array([q["k_wy"], q["k_wpsi"]]) * x
                        - np.array([q["rho_wy"], q["rho_wpsi"]]) * xd)
            np.testing.assert_allclose(-C @ xd - K @ x, expected, rtol=1e-12, atol=1e-9)


@pytest.mark.parametrize("p", [TABLE1, ALL_TERMS], ids=["table1", "f12-f22-gyro"])
def test_rigid_bogie_is_virtual_work_of_two_wheelsets(p):
    """The bogie's forces are those of the two wheelsets at y + s_i a psi by virtual work.

    delta W = sum_i Q_y,i (dy + s_i a dpsi) + Q_psi,i dpsi, with the secondary pairs
    -2 k_cy y - 2 rho_cy y' and -2 k_cx d_s^2 psi - 2 rho_cx d_s^2 psi' (docs/model.md's V, D
    with a fixed carbody); the mass is m_b + 2 m_o, I_bz + 2 (I_oz + m_o a^2)."""
    q = dict(p, rho_cx=1.5e3)
    a, d_s = q["a"], q["d_s"]
    rng = np.random.default_rng(2)
    for v in (5.0, 30.0):
        M, C, K = hm.rigid_bogie_matrices(q, v)
        np.testing.assert_allclose(
            M, np.diag([q["m_b"] + 2 * q["m_o"], q["I_bz"] + 2 * (q["I_oz"] + q["m_o"] * a**2)]))
        for _ in range(5):
            (y, psi), (yd, psid) = rng.normal(size=2) * 1e-3, rng.normal(size=2) * 1e-2
            F = np.zeros(2)
            for s in (+1, -1):
                Qy, Qpsi = eq14(q, y + s * a * psi, psi, yd + s * a * psid, psid, v)
                F += [Qy, s * a * Qy + Qpsi]
            F -= [2 * q["k_cy"] * y + 2 * q["rho_cy"] * yd,
                  2 * q["k_cx"] * d_s**2 * psi + 2 * q["rho_cx"] * d_s**2 * psid]
            np.testing.assert_allclose(-C @ [yd, psid] - K @ [y, psi], F, rtol=1e-11, atol=1e-6)


WHEELSET_CASES = {
    "table1": RESTRAINED,
    "table1-no-gyro": dict(RESTRAINED, I_oy=0.0),
    "table1-k_wy-2e6": dict(RESTRAINED, k_wy=2e6),
    "dampers-f12-f22": dict(hm.restrained_wheelset_parameters(
        dict(TABLE1, rho_oy=5e3, rho_ox=2e3, f12=0.83 * 51250, f22=0.83 * 51250)), I_oy=0.0),
    "typical": dict(hm.TYPICAL_WHEELSET, k_wy=2e6, k_wpsi=5.12e5),
}


@pytest.mark.parametrize("p", WHEELSET_CASES.values(), ids=WHEELSET_CASES.keys())
def test_wheelset_routh_matches_eigenvalues(p):
    """Routh-Hurwitz on det(M s^2 + C s + K) and the eigenvalue crossing of A(v) give one v_c.

    Two independent routes to the same Hopf point: exact polynomial roots versus
    bisection on max Re eig(A)."""
    v_r = hm.wheelset_critical_speed_routh(p)
    v_e = hm.wheelset_critical_speed_eig(p)
    assert 0 < v_r < math.inf
    assert v_e == pytest.approx(v_r, rel=1e-6)
    # Just below v_c stable, just above unstable.
    assert hm.max_real_part(*hm.wheelset_matrices(p, v_r * (1 - 1e-4))) < 0
    assert hm.max_real_part(*hm.wheelset_matrices(p, v_r * (1 + 1e-4))) > 0


BOGIE_CASES = {
    "table1": TABLE1,
    "table1-no-gyro": dict(TABLE1, I_oy=0.0),
    "dampers-f12-f22": dict(TABLE1, rho_cx=2e3, f12=0.83 * 51250, f22=0.83 * 51250),
}


@pytest.mark.parametrize("p", BOGIE_CASES.values(), ids=BOGIE_CASES.keys())
def test_rigid_bogie_routh_matches_eigenvalues(p):
    v_r = hm.rigid_bogie_critical_speed(p)
    v_e = hm.rigid_bogie_critical_speed(p, method="eig")
    assert 0 < v_r < math.inf
    assert v_e == pytest.approx(v_r, rel=1e-6)


def test_closed_form_without_dampers_spin_and_gyro():
    """With C = diag(2 f11 kappa, 2 f33 e^2)/v and constant K, Hurwitz gives v_c in closed form.

    a4 = m I, a3 = A3/v, a2 = B/v^2 + C2, a1 = A1/v, a0 = det K, so
    H3 = [A3 A1 B - v^2 (A3^2 det K + m I A1^2 - A3 A1 C2)] / v^4 and
    v_c^2 = A3 A1 B / (A3^2 det K + m I A1^2 - A3 A1 C2) (A1 > 0)."""
    p = dict(RESTRAINED, I_oy=0.0)
    m, I, e, r0, lam, Q = p["m_o"], p["I_oz"], p["e"], p["r0"], p["lam"], p["Q"]
    f = p["chi"] * Q
    kappa = 1 + r0 * lam / e
    c11, c22 = 2 * f * kappa, 2 * f * e**2
    K11, K12 = Q * lam / e + p["k_wy"], -2 * f
    K21, K22 = 2 * f * e * lam / r0, p["k_wpsi"] - e * Q * lam
    A3, B, C2, A1 = c11 * I + c22 * m, c11 * c22, m * K22 + I * K11, c11 * K22 + c22 * K11
    detK = K11 * K22 - K12 * K21
    assert A1 > 0
    v_c = math.sqrt(A3 * A1 * B / (A3**2 * detK + m * I * A1**2 - A3 * A1 * C2))
    assert hm.wheelset_critical_speed_routh(p) == pytest.approx(v_c, rel=1e-10)


@pytest.mark.parametrize("p", [hm.TYPICAL_WHEELSET, dict(TABLE1, k_wy=0.0, k_wpsi=0.0, I_oy=0.0)],
                         ids=["typical", "table1"])
def test_kinematic_wavelength_at_low_speed(p):
    """Free wheelset at 1 m/s: the oscillatory pair has the pure-rolling wavelength.

    At low speed the creep terms (~ f/v) dominate inertia (~ m v^2) and gravity
    (Q lam/e << f11), so the motion is pure rolling. With Eq. 14's lateral creepage
    kappa y'/v - psi this gives 2 pi sqrt(kappa r0 e / lam): Klingel's value times
    sqrt(kappa) = 1.042 for the typical data, i.e. NOT within 1 % of Klingel's.
    With kappa forced to 1 (no roll-rate creepage) it is Klingel's wavelength."""
    v = 1.0
    wl = hm.oscillatory_wavelength(*hm.wheelset_matrices(p, v), v)
    assert wl == pytest.approx(hm.kinematic_wavelength(p), rel=1e-2)
    assert abs(wl / hm.klingel_wavelength(p) - 1) > 0.03          # kappa = 1 + r0 lam/e > 1
    q = dict(p, kappa=1.0)
    wl1 = hm.oscillatory_wavelength(*hm.wheelset_matrices(q, v), v)
    assert wl1 == pytest.approx(hm.klingel_wavelength(q), rel=1e-2)
    assert hm.klingel_wavelength(hm.TYPICAL_WHEELSET) == pytest.approx(
        2 * math.pi * math.sqrt(0.46 * 0.75 / 0.14))


@pytest.mark.parametrize("p", [hm.TYPICAL_WHEELSET, dict(TABLE1, k_wy=0.0, k_wpsi=0.0, I_oy=0.0)],
                         ids=["typical", "table1"])
def test_free_wheelset_unstable_at_every_speed(p):
    """No springs, no dampers, no gyroscopic term: unstable at every v > 0 (v_c = 0).

    The s^1 coefficient is a1 = (c11 K22 + c22 K11)/v = (2 e Q lam / v)(f33 - kappa f11):
    negative for f11 = f33 since kappa > 1, and a Hurwitz polynomial needs every
    a_k > 0. (Without the gravitational stiffnesses a1 = 0 and H3 = -a3^2 a0 < 0:
    unstable all the same.) The growth rate scales with v, so it vanishes as v -> 0
    but is positive at every speed."""
    v, a, H3 = hm.hurwitz_conditions(hm._wheelset_lists, p)
    for x in (0.1, 1, 10, 100, 1000):
        assert a[1].subs(v, x) < 0
    assert hm.wheelset_critical_speed_routh(p) == 0.0
    assert hm.wheelset_critical_speed_eig(p) == 0.0
    for x in np.geomspace(0.1, 300, 25):
        assert hm.max_real_part(*hm.wheelset_matrices(p, x)) > 0

    # Gravity-free variant: f given explicitly, Q = 0 in the gravitational terms.
    q = dict(p, f11=p["chi"] * p["Q"], f33=p["chi"] * p["Q"], Q=0.0)
    v, a, H3 = hm.hurwitz_conditions(hm._wheelset_lists, q)
    assert a[1] == 0
    assert sympy.expand(H3 + a[3] ** 2 * a[0]) == 0
    assert hm.wheelset_critical_speed_routh(q) == 0.0


def test_free_wheelset_with_the_projects_gyroscopic_yaw_term():
    """With Eq. 14's -I_oy (v/r0)(lam/e) y' in Q_psi and Table 1's I_oy = 980 kg m^2, the free
    wheelset is stable in a band (about 2.26 to 160 m/s): the term adds 2 f11 c_g > 0 to a1.

    v_c is still 0 (unstable as v -> 0+); the band is a property of the project's literal
    I_oy, recorded so that a generated free ``wheelset`` is not mistaken for wrong."""
    p = dict(TABLE1, k_wy=0.0, k_wpsi=0.0)
    assert hm.wheelset_critical_speed_routh(p) == 0.0
    for x in (1.0, 2.0, 170.0, 300.0):
        assert hm.max_real_part(*hm.wheelset_matrices(p, x)) > 0
    for x in (3.0, 10.0, 50.0, 150.0):
        assert hm.max_real_part(*hm.wheelset_matrices(p, x)) < 0


def test_rigid_bogie_critical_speed_rises_with_yaw_stiffness():
    """Table 1 rigid bogie: finite positive v_c, rising with the secondary yaw stiffness
    2 k_cx d_s^2 (Wickens: yaw restraint holds back the kinematic mode)."""
    speeds = [hm.rigid_bogie_critical_speed(dict(TABLE1, k_cx=f * TABLE1["k_cx"]))
              for f in (0.0, 0.5, 1.0, 2.0, 4.0, 16.0)]
    assert 10 < speeds[2] < 100                                   # Table 1 itself, m/s
    assert all(b > a for a, b in zip(speeds, speeds[1:]))


def test_symbolic_and_numeric_matrices_agree():
    """The sympy path used by Routh builds the same matrices as the numeric path."""
    v = sympy.Symbol("v", positive=True)
    for lists, mats in ((hm._wheelset_lists, hm.wheelset_matrices),
                        (hm._rigid_bogie_lists, hm.rigid_bogie_matrices)):
        p = dict(RESTRAINED, **{k: ALL_TERMS[k] for k in ("f12", "f22", "gyro_lateral")})
        sym = [sympy.Matrix(A) for A in lists(hm._exact(p), v)]
        for x in (2.5, 44.0):
            for S, N in zip(sym, mats(p, x)):
                np.testing.assert_allclose(np.array(S.subs(v, x), dtype=float), N, rtol=1e-13)
