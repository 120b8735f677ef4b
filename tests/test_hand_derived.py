"""The linear model's M, C(v), K(v) and B(v) against matrices derived by hand from docs/model.md.

The hand matrices below are written entry by entry from the energies, the
dissipation function and Eq. 14 as docs/model.md states them; nothing here calls
the model's energy functions or Lagrange's equations. They are compared with

- the symbolic matrices of ``railsim.codegen.linearize.linear_matrices`` (exact
  symbolic equality), and
- the generated numba functions at Table 1 (numerically, rtol 1e-12).

Convention: M q'' + C q' + K q = B u, u = [eta_1..eta_4, F_d1, F_d2, then the
curvature kappa_b and cant ratio cant_b = cant / gauge under each body b], F_dj a
force along the secondary lateral deflection dy_j of bogie j.
"""

import json
from pathlib import Path

import numpy as np
import pytest
import sympy

from tests.oracles.table1 import table1_values

ROOT = Path(__file__).resolve().parent.parent

# docs/model.md's coordinate order, written out here independently of the code.
ORDER = ("y_c", "psi_c", "phi_c",
         "y_b1", "psi_b1", "phi_b1", "y_b2", "psi_b2", "phi_b2",
         "y_1", "psi_1", "y_2", "psi_2", "y_3", "psi_3", "y_4", "psi_4")
BODY_SUFFIXES = ("c", "b1", "b2", "1", "2", "3", "4")  # carbody, bogies, wheelsets: docs/model.md's body order
INPUT_ORDER = ("eta_1", "eta_2", "eta_3", "eta_4", "F_d1", "F_d2",
               *(f"{kind}_{b}" for b in BODY_SUFFIXES for kind in ("kappa", "cant")))
GRAVITY = 9.81  # [m/s^2], docs/model.md
IDX = {name: k for k, name in enumerate(ORDER)}
IN = {name: k for k, name in enumerate(INPUT_ORDER)}
N, M_IN = len(ORDER), len(INPUT_ORDER)

BOGIE_SIGN = {1: +1, 2: -1}                                   # s_j: bogie 1 leads at x = +l
WHEELSETS = {1: (1, +1), 2: (1, -1), 3: (2, +1), 4: (2, -1)}  # i: (bogie j, s_i)

def hand_matrices(P, v, zeros):
    """M, C, K, B written out by hand from docs/model.md.

    Parameters
    ----------
    P : mapping of str to sympy.Symbol or float
    v : sympy.Symbol or float
    zeros : callable (rows, cols) -> matrix (``sympy.zeros`` or ``np.zeros``)
    """
    M, C, K, B = zeros(N, N), zeros(N, N), zeros(N, N), zeros(N, M_IN)

    # Mass: T = 1/2 sum m q'^2, wheelset roll is not a coordinate.
    for name, m in (("y_c", "m_c"), ("psi_c", "I_cz"), ("phi_c", "I_cx")):
        M[IDX[name], IDX[name]] = P[m]
    for j in (1, 2):
        M[IDX[f"y_b{j}"], IDX[f"y_b{j}"]] = P["m_b"]
        M[IDX[f"psi_b{j}"], IDX[f"psi_b{j}"]] = P["I_bz"]
        M[IDX[f"phi_b{j}"], IDX[f"phi_b{j}"]] = P["I_bx"]
    for i in WHEELSETS:
        M[IDX[f"y_{i}"], IDX[f"y_{i}"]] = P["m_o"]
        M[IDX[f"psi_{i}"], IDX[f"psi_{i}"]] = P["I_oz"]

    def suspension(A, cy, cx, cz, oy, ox, oz):
        """Fill the symmetric suspension matrix of one kind (k: stiffness, rho: damping).

        Each element is a pair: V = k x^2 per pair, so d2V/dq dq' = 2 k (dx/dq)(dx/dq').
        """
        def put(r, c, value):
            A[IDX[r], IDX[c]] = value
            A[IDX[c], IDX[r]] = value

        h_cc, h_cb, h_ob, l, a = P["h_cc"], P["h_cb"], P["h_ob"], P["l"], P["a"]
        ds2, do2 = P["d_s"] ** 2, P["d_o"] ** 2
        w, lam, e = P["wheelset_roll_primary"], P["lam"], P["e"]
        # carbody: two bogies, two sets each; the +-l yaw coupling of y_c and
        # phi_c with psi_c cancels between the bogies (entries stay 0).
        put("y_c", "y_c", 4 * cy)
        put("y_c", "phi_c", 4 * cy * h_cc)
        put("psi_c", "psi_c", 4 * cy * l**2 + 4 * cx * ds2)
        put("phi_c", "phi_c", 4 * cy * h_cc**2 + 4 * cz * ds2)
        for j, s in BOGIE_SIGN.items():
            yb, psib, phib = f"y_b{j}", f"psi_b{j}", f"phi_b{j}"
            # secondary: dy_j = y_c + h_cc phi_c + s l psi_c - y_bj + h_cb phi_bj
            put("y_c", yb, -2 * cy)
            put("y_c", phib, 2 * cy * h_cb)
            put("psi_c", yb, -2 * cy * s * l)
            put("psi_c", phib, 2 * cy * s * l * h_cb)
            put("psi_c", psib, -2 * cx * ds2)
            put("phi_c", yb, -2 * cy * h_cc)
            put("phi_c", phib, 2 * cy * h_cc * h_cb - 2 * cz * ds2)
            # bogie: secondary + two wheelsets (their +-a yaw coupling cancels)
            put(yb, yb, 2 * cy + 4 * oy)
            put(yb, phib, -2 * cy * h_cb + 4 * oy * h_ob)
            put(psib, psib, 2 * cx * ds2 + 4 * oy * a**2 + 4 * ox * do2)
            put(phib, phib, 2 * cy * h_cb**2 + 2 * cz * ds2 + 4 * oy * h_ob**2 + 4 * oz * do2)
        for i, (j, s_i) in WHEELSETS.items():
            yb, psib, phib, y, psi = f"y_b{j}", f"psi_b{j}", f"phi_b{j}", f"y_{i}", f"psi_{i}"
            # primary: dy_i = y_bj + s_i a psi_bj + h_ob phi_bj - y_i,
            # yaw d_o (psi_bj - psi_i), roll d_o (phi_bj - w lam/e y_i)
            put(yb, y, -2 * oy)
            put(psib, y, -2 * oy * s_i * a)
            put(phib, y, -2 * oy * h_ob - 2 * oz * do2 * w * lam / e)
            put(psib, psi, -2 * ox * do2)
            put(y, y, 2 * oy + 2 * oz * do2 * w**2 * lam**2 / e**2)
            put(psi, psi, 2 * ox * do2)

    suspension(K, P["k_cy"], P["k_cx"], P["k_cz"], P["k_oy"], P["k_ox"], P["k_oz"])
    suspension(C, P["rho_cy"], P["rho_cx"], P["rho_cz"], P["rho_oy"], P["rho_ox"], P["rho_oz"])

    # Wheel-rail, Eq. 14 with eps = 1 and no flange force (moved to the left side).
    lam, e, r0, Q, I_oy = P["lam"], P["e"], P["r0"], P["Q"], P["I_oy"]
    f11, f12, f22, f33 = P["f11"], P["f12"], P["f22"], P["f33"]
    kappa = 1 + r0 * lam / e
    gyro = I_oy * v * lam / (r0 * e)
    for i in WHEELSETS:
        y, psi = IDX[f"y_{i}"], IDX[f"psi_{i}"]
        K[y, y] += Q * lam / e
        K[y, psi] += -2 * f11
        K[psi, y] += 2 * f33 * e * lam / r0
        K[psi, psi] += 2 * f12 - e * Q * lam
        C[y, y] += 2 * f11 * kappa / v
        C[y, psi] += 2 * f12 / v - P["gyro_lateral"] * gyro
        C[psi, y] += -2 * f12 * kappa / v + gyro
        C[psi, psi] += 2 * f33 * e**2 / v + 2 * f22 / v
        # track deviation enters through y - eta only
        B[y, IN[f"eta_{i}"]] = Q * lam / e
        B[psi, IN[f"eta_{i}"]] = 2 * f33 * e * lam / r0

    # Damper force F_dj does virtual work F_dj * d(dy_j): column = d(dy_j)/dq.
    for j, s in BOGIE_SIGN.items():
        col = IN[f"F_d{j}"]
        B[IDX["y_c"], col] = 1
        B[IDX["psi_c"], col] = s * P["l"]
        B[IDX["phi_c"], col] = P["h_cc"]
        B[IDX[f"y_b{j}"], col] = -1
        B[IDX[f"phi_b{j}"], col] = P["h_cb"]
    curve_columns(B, P, v)
    return M, C, K, B


def curve_columns(B, P, v):
    """B's curvature and cant columns, by hand from docs/model.md's "Curves".

    A pair of deflection x(q) + x_u(u) stores V = k x^2, so its force on q is -2 k (dx/dq) x_u:
    column u gets -2 k (dx/dq) (dx_u/du). The chord offset of a point x ahead of a body's
    centre, held to another body's centre, is x^2 (2 kappa_self + kappa_other) / 6; a yaw pair
    gains the track's turn (X_upper - X_lower)(kappa_upper + kappa_lower) / 2, a roll pair the
    twist -(cant_upper - cant_lower).
    """
    def add(row, column, value):
        B[IDX[row], IN[column]] += value

    l, a, d_s, d_o = P["l"], P["a"], P["d_s"], P["d_o"]
    w, lam, e, r0 = P["wheelset_roll_primary"], P["lam"], P["e"], P["r0"]
    for j, s in BOGIE_SIGN.items():
        b = f"b{j}"
        # secondary lateral: dy_j = y_c + s l psi_c + h_cc phi_c - l^2 (2 kappa_c + kappa_bj) / 6 - y_bj + h_cb phi_bj
        for row, slope in (("y_c", 1), ("psi_c", s * l), ("phi_c", P["h_cc"]), (f"y_{b}", -1),
                           (f"phi_{b}", P["h_cb"])):
            add(row, "kappa_c", 2 * P["k_cy"] * slope * l**2 / 3)
            add(row, f"kappa_{b}", 2 * P["k_cy"] * slope * l**2 / 6)
        # secondary yaw: d_s (psi_c - psi_bj - s l (kappa_c + kappa_bj) / 2)
        for row, slope in (("psi_c", d_s), (f"psi_{b}", -d_s)):
            for column in ("kappa_c", f"kappa_{b}"):
                add(row, column, P["k_cx"] * slope * d_s * s * l)
        # secondary roll: d_s (phi_c - phi_bj - (cant_c - cant_bj))
        for row, slope in (("phi_c", d_s), (f"phi_{b}", -d_s)):
            add(row, "cant_c", 2 * P["k_cz"] * slope * d_s)
            add(row, f"cant_{b}", -2 * P["k_cz"] * slope * d_s)
    for i, (j, s_i) in WHEELSETS.items():
        b, n = f"b{j}", str(i)
        # primary lateral: dy_i = y_bj + s_i a psi_bj + h_ob phi_bj - a^2 (2 kappa_bj + kappa_i) / 6 - y_i
        for row, slope in ((f"y_{b}", 1), (f"psi_{b}", s_i * a), (f"phi_{b}", P["h_ob"]), (f"y_{n}", -1)):
            add(row, f"kappa_{b}", 2 * P["k_oy"] * slope * a**2 / 3)
            add(row, f"kappa_{n}", 2 * P["k_oy"] * slope * a**2 / 6)
        # primary yaw: d_o (psi_bj - psi_i - s_i a (kappa_bj + kappa_i) / 2)
        for row, slope in ((f"psi_{b}", d_o), (f"psi_{n}", -d_o)):
            for column in (f"kappa_{b}", f"kappa_{n}"):
                add(row, column, P["k_ox"] * slope * d_o * s_i * a)
        # primary roll: d_o (phi_bj - w lam / e y_i - (cant_bj - cant_i))
        for row, slope in ((f"phi_{b}", d_o), (f"y_{n}", -d_o * w * lam / e)):
            add(row, f"cant_{b}", 2 * P["k_oz"] * slope * d_o)
            add(row, f"cant_{n}", -2 * P["k_oz"] * slope * d_o)
        # wheel-rail: the spin terms take psi' + v kappa_i (Eq. 14's psi'/v -> psi'/v + kappa_i)
        gyro = P["I_oy"] * v * lam / (r0 * e)
        add(f"y_{n}", f"kappa_{n}", -2 * P["f12"] + P["gyro_lateral"] * gyro * v)
        add(f"psi_{n}", f"kappa_{n}", -2 * P["f33"] * e**2 - 2 * P["f22"])
    # the cant deficiency's force on every body: -m (v^2 kappa - g cant)
    masses = {"c": P["m_c"], "b1": P["m_b"], "b2": P["m_b"], **{str(i): P["m_o"] for i in WHEELSETS}}
    for b, m in masses.items():
        add(f"y_{b}", f"kappa_{b}", -m * v**2)
        add(f"y_{b}", f"cant_{b}", m * GRAVITY)


# ---------------------------------------------------------------- symbolic


@pytest.fixture(scope="module")
def symbolic():
    from railsim.codegen.lagrange import form_lagranges_equations
    from railsim.codegen.linearize import linear_matrices
    from railsim.model.coordinates import COORDINATES
    from railsim.model.vehicles import build_model

    model = build_model()
    eom = form_lagranges_equations(model)
    lin = linear_matrices(model, eom)
    P = {name: sympy.Symbol(name, real=True) for name in model.parameters}
    v = sympy.Symbol("v", real=True)
    hand = hand_matrices(P, v, sympy.zeros)
    return dict(model=model, lin=lin, hand=hand, P=P, v=v,
                coordinates=COORDINATES, inputs=tuple(map(str, model.inputs)))


def test_orders_match_model_md(symbolic):
    # Exact: the hand matrices are indexed by docs/model.md's order; the model must use it.
    assert tuple(symbolic["coordinates"]) == ORDER
    assert tuple(symbolic["inputs"]) == INPUT_ORDER
    # Exact: the parameter symbols of the model are Symbol(name, real=True).
    assert all(symbolic["model"].parameters[n] == s for n, s in symbolic["P"].items())


def _difference(A, B):
    return (A - B).applyfunc(sympy.expand)


@pytest.mark.parametrize("which, k", [("mass", 0), ("damping", 1), ("stiffness", 2), ("input", 3)])
def test_symbolic_equals_hand(symbolic, which, k):
    derived, hand = getattr(symbolic["lin"], which), symbolic["hand"][k]
    assert derived.shape == hand.shape  # exact: 17x17, or 17x20 for B
    diff = _difference(derived, hand)
    wrong = [(ORDER[r], (ORDER if k < 3 else INPUT_ORDER)[c], diff[r, c])
             for r in range(diff.rows) for c in range(diff.cols) if diff[r, c] != 0]
    # Exact (tolerance 0): both are polynomials/rationals in the same symbols.
    assert not wrong, f"{which}: entries (row, col, derived - hand): {wrong}"


def test_symbolic_free_symbols(symbolic):
    # Exact: the linear matrices depend only on parameters and v, never on the state.
    allowed = set(symbolic["P"].values()) | {symbolic["v"]}
    lin = symbolic["lin"]
    for A in (lin.mass, lin.damping, lin.stiffness, lin.input):
        assert A.free_symbols <= allowed


# ---------------------------------------------------------------- numeric


@pytest.fixture(scope="module")
def gen():
    import railsim.generated.paper as gv

    vector = json.loads((ROOT / "generated" / "paper.json").read_text())["parameter_vector"]
    return gv, vector


def _parameter_sets():
    base = table1_values()
    optional = dict(base, f12=1.3e4, f22=2.1e2, gyro_lateral=1.0, wheelset_roll_primary=1.0)
    return {"table1": base, "table1+optional physics": optional}


@pytest.mark.parametrize("set_name", list(_parameter_sets()))
@pytest.mark.parametrize("v", [5.0, 30.0, 50.0])
def test_generated_equals_hand_numerically(gen, set_name, v):
    gv, vector = gen
    values = _parameter_sets()[set_name]
    p = np.array([values[name] for name in vector], dtype=float)
    M, C, K, B = hand_matrices(values, v, lambda r, c: np.zeros((r, c)))
    out = {name: np.full(shape, np.nan) for name, shape in
           (("M", (N, N)), ("C", (N, N)), ("K", (N, N)), ("B", (N, M_IN)))}
    gv.mass_matrix(p, out["M"])
    gv.damping_matrix(v, p, out["C"])
    gv.stiffness_matrix(v, p, out["K"])
    gv.input_matrix(v, p, out["B"])
    for name, hand in (("M", M), ("C", C), ("K", K), ("B", B)):
        # rtol 1e-12: the same few-term products in a different order differ
        # by a few ulp; atol 0 because structural zeros must be exact zeros.
        np.testing.assert_allclose(out[name], hand, rtol=1e-12, atol=0,
                                   err_msg=f"{name} at v = {v}, {set_name}")
