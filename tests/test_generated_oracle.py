"""The generated numba functions against a plain sympy ``lambdify`` oracle.

The oracle evaluates the same symbolic x' = [q', M^-1 F] (nonlinear and
linear) without common-subexpression elimination or numba, so it checks the
code printer, the CSE, the argument wiring (x, v, p, u) and the compiled
Piecewise/SafeHypot branches. The generated Jacobian is checked against
central finite differences of the generated rhs, and at the centred position
against the generated state matrix of the linear model.
"""

import json
from pathlib import Path

import numpy as np
import pytest
import sympy

ROOT = Path(__file__).resolve().parent.parent
N = 17
# docs/model.md order: index -> kind of coordinate, for the sampling ranges.
KINDS = ("y", "psi", "phi", "y", "psi", "phi", "y", "psi", "phi",
         "y", "psi", "y", "psi", "y", "psi", "y", "psi")
WHEELSET_Y = {1: 9, 2: 11, 3: 13, 4: 15}  # index of y_i; psi_i follows it
# Sampling half ranges at amplitude 1 (positions [m, rad], velocities [m/s, rad/s]).
Q_RANGE = {"y": 0.015, "psi": 5e-3, "phi": 1e-2}
QD_RANGE = {"y": 0.1, "psi": 0.05, "phi": 0.1}

TABLE1 = dict(
    m_c=30760.0, m_b=2300.0, m_o=1410.0, I_cx=53596.0, I_cz=1661732.0, I_bx=2240.0,
    I_bz=2965.0, I_oy=980.0, I_oz=100.0,
    k_cx=133e3, k_cy=133e3, k_cz=473e3, k_ox=256e3, k_oy=885e3, k_oz=904e3,
    rho_cx=0.0, rho_cy=25e3, rho_cz=18e3, rho_ox=0.0, rho_oy=0.0, rho_oz=3.67e3,
    l=8.6, d_s=1.0, d_o=1.0, e=0.7175, a=1.28, h_cc=1.24, h_ob=0.01, h_cb=0.06, r0=0.46,
    Q=51250.0, lam=0.14, f11=190.0 * 51250, f12=0.0, f22=0.0, f33=190.0 * 51250,
    mu=0.3, delta_fl=9.1e-3, k_fl=1.46e7, flange_smoothing=0.0,
    gyro_lateral=0.0, wheelset_roll_primary=0.0,
)


@pytest.fixture(scope="module")
def setup():
    from railsim.codegen.lagrange import form_lagranges_equations
    from railsim.codegen.linearize import first_order, linear_forcing, nonlinear_forcing
    from railsim.model.functions import safe_hypot
    from railsim.model.vehicles import build_model
    import railsim.generated.paper as gv

    vector = json.loads((ROOT / "generated" / "paper.json").read_text())["parameter_vector"]
    model = build_model()
    eom = form_lagranges_equations(model)
    f_nonlinear = first_order(eom, nonlinear_forcing(model, eom))
    f_linear = first_order(eom, linear_forcing(model, eom))
    args = [[*eom.q, *eom.qd], model.v, [model.parameters[n] for n in vector], list(model.inputs)]
    modules = [{"SafeHypot": safe_hypot}, "math"]
    oracle = sympy.lambdify(args, list(f_nonlinear), modules=modules)
    oracle_linear = sympy.lambdify(args, list(f_linear), modules=modules)
    return dict(gv=gv, vector=vector, oracle=oracle, oracle_linear=oracle_linear)


def random_parameters(rng, smoothing):
    """A physically sensible parameter set around Table 1 (every value by name)."""
    p = {}
    for name, base in TABLE1.items():
        p[name] = base * rng.uniform(0.5, 2.0)
    for name in ("rho_cx", "rho_ox", "rho_oy"):  # 0 in Table 1: exercise their terms
        p[name] = rng.uniform(1e3, 3e4)
    for name in ("h_cb", "h_ob"):  # heights may be either side of the reference
        p[name] *= rng.choice([-1.0, 1.0])
    p["Q"] = TABLE1["Q"] * rng.uniform(0.5, 1.5)
    p["lam"] = rng.uniform(0.05, 0.4)
    p["f11"] = p["Q"] * rng.uniform(100.0, 250.0)
    p["f33"] = p["Q"] * rng.uniform(100.0, 250.0)
    p["f12"] = rng.uniform(1e3, 2e4)
    p["f22"] = rng.uniform(10.0, 5e2)
    p["mu"] = rng.uniform(0.1, 0.5)
    p["delta_fl"] = rng.uniform(5e-3, 1.2e-2)
    p["flange_smoothing"] = smoothing
    p["gyro_lateral"] = float(rng.integers(0, 2))
    p["wheelset_roll_primary"] = float(rng.integers(0, 2))
    p["polach"] = float(rng.integers(0, 2))  # both creep laws
    return p


def state_ranges(amplitude):
    return np.array([Q_RANGE[k] for k in KINDS] + [QD_RANGE[k] for k in KINDS]) * amplitude


def creep_ratio_and_flange(x, v, p, u):
    """Per wheelset (docs/model.md): u = F_lin/(mu Q) and w = y - eta, recomputed here."""
    kappa = 1 + p["r0"] * p["lam"] / p["e"]
    ratios, offsets = [], []
    for i, k in WHEELSET_Y.items():
        y, psi, yd, psid = x[k], x[k + 1], x[N + k], x[N + k + 1]
        w = y - u[i - 1]
        Fx = p["f33"] * (p["e"] * psid / v + p["lam"] * w / p["r0"])
        Fy = p["f11"] * (kappa * yd / v - psi)
        ratios.append(np.hypot(Fx, Fy) / (p["mu"] * p["Q"]))
        offsets.append(w)
    return np.array(ratios), np.array(offsets)


AMPLITUDES = np.geomspace(3e-3, 4.0, 20)


def samples(seed=20240611):
    """(x, v, p, u) spread over amplitudes from 3e-3 (creep far below saturation,
    inside the flange clearance) to 4 (saturated, well into the flange), with
    flange smoothing 0 and > 0 alternately."""
    rng = np.random.default_rng(seed)
    out = []
    for k, amplitude in enumerate(AMPLITUDES):
        smoothing = 0.0 if k % 2 == 0 else rng.uniform(1e-4, 2e-3)
        p = random_parameters(rng, smoothing)
        x = rng.uniform(-1, 1, 2 * N) * state_ranges(amplitude)
        curves = np.column_stack([rng.uniform(-1 / 150, 1 / 150, 7), rng.uniform(-0.13, 0.13, 7)]).ravel()
        u = np.concatenate([rng.uniform(-5e-3, 5e-3, 4) * amplitude, rng.uniform(-5e3, 5e3, 2), curves])
        v = rng.uniform(5.0, 80.0)
        out.append((x, v, p, u))
    return out


SAMPLES = samples()


def _vector(p, vector):
    return np.array([p[name] for name in vector], dtype=float)


def test_samples_cover_the_regimes():
    # Exact counts: the sample design must reach every branch the oracle checks.
    ratios, offsets, smooth = [], [], []
    for x, v, p, u in SAMPLES:
        r, w = creep_ratio_and_flange(x, v, p, u)
        ratios.extend(r)
        offsets.extend(np.abs(w) / p["delta_fl"])
        smooth.append(p["flange_smoothing"] > 0)
    ratios, offsets = np.array(ratios), np.array(offsets)
    assert (ratios < 3).sum() >= 8 and (ratios > 3).sum() >= 8      # both saturation branches
    assert (offsets < 1).sum() >= 8 and (offsets > 1).sum() >= 4    # in and beyond the clearance
    assert 5 <= sum(smooth) <= len(SAMPLES) - 5                      # both flange forms


def term_scale(gv, x, v, p, pv, u):
    """Sum of the magnitudes of the terms of each component of x'.

    |E| |x| + [0; |M^-1 B| |u|] from the linear model (saturation only shrinks
    the creep terms, eps <= 1), plus the flange terms k_fl (|w| + delta_fl) / m_o,
    which the smoothed form computes as differences of that size.
    """
    E, M, B = np.empty((2 * N, 2 * N)), np.empty((N, N)), np.empty((N, u.size))
    gv.state_matrix(v, pv, E)
    gv.mass_matrix(pv, M)
    gv.input_matrix(v, pv, B)
    T = np.abs(E) @ np.abs(x)
    T[N:] += np.abs(B) @ np.abs(u) / np.diag(M)
    _, w = creep_ratio_and_flange(x, v, p, u)
    for i, k in WHEELSET_Y.items():
        T[N + k] += p["k_fl"] * (abs(w[i - 1]) + p["delta_fl"]) / p["m_o"]
    return T


@pytest.mark.parametrize("linear", [False, True], ids=["rhs", "rhs_linear"])
def test_rhs_matches_lambdify_oracle(setup, linear):
    gv, vector = setup["gv"], setup["vector"]
    function = gv.rhs_linear if linear else gv.rhs
    oracle = setup["oracle_linear"] if linear else setup["oracle"]
    for k, (x, v, p, u) in enumerate(SAMPLES):
        pv = _vector(p, vector)
        out = np.full(2 * N, np.nan)
        function(0.0, x, v, pv, u, out)
        expected = np.array(oracle(list(x), v, list(pv), list(u)), dtype=float)
        assert np.all(np.isfinite(out)), f"sample {k}"  # exact: no NaN/inf in the box
        # q' half of x' is the state itself: exactly equal (tolerance 0).
        np.testing.assert_array_equal(out[:N], x[N:], err_msg=f"sample {k}")
        # Relative 1e-12, plus 1e-12 of the summed term sizes: where terms cancel
        # (the smoothed flange force near the centre is a difference of two
        # k_fl delta_fl sized terms) CSE and the plain tree round differently.
        tol = 1e-12 * (np.abs(expected) + term_scale(gv, x, v, p, pv, u))
        err = np.abs(out - expected)
        assert np.all(err <= tol), \
            f"sample {k}: components {np.flatnonzero(err > tol).tolist()}, " \
            f"max error/tol {np.max(err / np.maximum(tol, 1e-300)):.3g}"


def test_rhs_linear_is_state_matrix_plus_inputs(setup):
    gv, vector = setup["gv"], setup["vector"]
    for x, v, p, u in SAMPLES[::4]:
        pv = _vector(p, vector)
        E, M, B = np.empty((2 * N, 2 * N)), np.empty((N, N)), np.empty((N, u.size))
        gv.state_matrix(v, pv, E)
        gv.mass_matrix(pv, M)
        gv.input_matrix(v, pv, B)
        out = np.empty(2 * N)
        gv.rhs_linear(0.0, x, v, pv, u, out)
        forced = E @ x + np.concatenate([np.zeros(N), np.linalg.solve(M, B @ u)])
        # Eq. 16: x' = E x + [0; M^-1 B u]; 1e-12 of the summed term sizes
        # (the matrix products reorder sums of terms of mixed sign).
        terms = np.abs(E) @ np.abs(x)
        terms[N:] += np.abs(B) @ np.abs(u) / np.diag(M)
        np.testing.assert_array_less(np.abs(out - forced), 1e-12 * terms + 1e-300)


def _away_from_corners(x, v, p, u, h):
    """True if no wheelset is within a few FD steps of a non-smooth point."""
    r, w = creep_ratio_and_flange(x, v, p, u)
    if np.any(np.abs(r - 3) < 1e-3):  # saturation branch switch (C1 only)
        return False
    if p["flange_smoothing"] == 0 and np.any(np.abs(np.abs(w) - p["delta_fl"]) < 1e3 * h):
        return False  # flange corner (C0 only)
    return True


def test_jacobian_matches_finite_differences(setup):
    gv, vector = setup["gv"], setup["vector"]
    checked = 0
    for k, (x, v, p, u) in enumerate(SAMPLES):
        ranges = state_ranges(AMPLITUDES[k])
        steps = 1e-6 * ranges  # relative step ~1e-6 of each state's typical size
        if not _away_from_corners(x, v, p, u, steps[9]):
            continue
        pv = _vector(p, vector)
        J = np.empty((2 * N, 2 * N))
        gv.jacobian(0.0, x, v, pv, u, J)
        Jfd = np.empty_like(J)
        plus, minus = np.empty(2 * N), np.empty(2 * N)
        for j in range(2 * N):
            dx = np.zeros(2 * N)
            dx[j] = steps[j]
            gv.rhs(0.0, x + dx, v, pv, u, plus)
            gv.rhs(0.0, x - dx, v, pv, u, minus)
            Jfd[:, j] = (plus - minus) / (2 * steps[j])
        # Tolerance: 1e-6 of S_i / range_j, S_i = sum_j |J_ij| range_j the row's
        # typical variation over the box. FD rounding is ~eps/1e-6 = 2e-10 and
        # truncation (h/x_nonlinear)^2 < 1e-8 of that scale, so a real error in
        # an entry that changes x'_i by 1e-6 of its size still fails.
        S = np.abs(J) @ ranges
        tol = 1e-6 * np.outer(S, 1 / ranges) + 1e-300
        bad = np.argwhere(np.abs(J - Jfd) > tol)
        assert bad.size == 0, f"sample {k}: (row, col) {bad[:5].tolist()}, " \
                              f"J {J[tuple(bad[0])]}, FD {Jfd[tuple(bad[0])]}"
        checked += 1
    assert checked >= 12  # exact count: most samples are far from every corner


def test_jacobian_at_centre_is_state_matrix(setup):
    gv, vector = setup["gv"], setup["vector"]
    rng = np.random.default_rng(11)
    for _ in range(5):
        p = random_parameters(rng, 0.0)
        pv = _vector(p, vector)
        v = rng.uniform(5.0, 80.0)
        u = np.array([0, 0, 0, 0, *rng.uniform(-5e3, 5e3, 2), *np.zeros(14)])  # F_d enter linearly; no curve
        J, E = np.empty((2 * N, 2 * N)), np.empty((2 * N, 2 * N))
        gv.jacobian(0.0, np.zeros(2 * N), v, pv, u, J)
        gv.state_matrix(v, pv, E)
        # At x = 0, eta = 0 the saturation factor is 1 with zero derivative and the
        # flange force is 0 in its dead band, so the two are the same linear
        # map; rtol 1e-12 for the different printing of the same terms, atol 0
        # because structural zeros must agree exactly.
        np.testing.assert_allclose(J, E, rtol=1e-12, atol=0)


@pytest.mark.parametrize("form", ["paper", pytest.param("paper_contact", marks=pytest.mark.slow)])  # the forms the suite's shooting runs (compiled anyway)
def test_jacobian_product_is_the_jacobian_times_the_matrix(form):
    """The variational equations' product over J's structural nonzeros equals the full J Y: every
    structurally nonzero entry is in the sum (an entry left out would change a column by J_ij Y_j).
    States include flange contact (|y| past delta_fl) and, on tables, both flanges; 1e-13 of the
    summed term sizes (the same products, summed in another order)."""
    import importlib

    from railsim.contact.geometry import contact_geometry
    from railsim.contact.tables import from_geometry
    from railsim.parameters import load_parameter_set

    module = importlib.import_module(f"railsim.generated.{form}")
    params = load_parameter_set(vehicle=form.replace("_contact", ""))
    if "contact" in form:
        params = params.with_contact(from_geometry(contact_geometry(), wheel_load=params["Q"]))
    p = params.vector()
    rng = np.random.default_rng(5)
    n_x, J = module.N_STATES, np.empty((module.N_STATES, module.N_STATES))
    for offset in (0.0, 3e-3, 9.5e-3, -9.5e-3):
        x = rng.normal(0, 1e-3, n_x)
        x[module.WHEELSET_LATERAL] += offset
        u = np.zeros(module.N_INPUTS)
        Y = rng.normal(size=(n_x, n_x + 1))
        module.jacobian(0.0, x, 50.0, p, u, J)
        product = np.empty_like(Y)
        module.jacobian_product(J, Y, product)
        np.testing.assert_array_less(np.abs(product - J @ Y), 1e-13 * (np.abs(J) @ np.abs(Y)) + 1e-300)
