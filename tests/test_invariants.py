"""Physical invariants of the generated linear matrices at Table 1.

- M is symmetric positive definite.
- The suspension alone (wheel-rail forces removed: Q = 0, f11 = f12 = f22 =
  f33 = 0, I_oy = 0) gives symmetric positive semi-definite K and C, because
  V and D are sums of squares.
- K_suspension has exactly two zero eigenvalues, the rigid lateral shift and
  the rigid yaw of the whole vehicle about the carbody centre; nothing else
  is free once the springs are attached.
- The suspension never feeds energy in: qd^T C_susp qd >= 0.
"""

import json
from pathlib import Path

import numpy as np
import pytest

from tests.oracles.table1 import table1_values

ROOT = Path(__file__).resolve().parent.parent
N = 17
ORDER = ("y_c", "psi_c", "phi_c",
         "y_b1", "psi_b1", "phi_b1", "y_b2", "psi_b2", "phi_b2",
         "y_1", "psi_1", "y_2", "psi_2", "y_3", "psi_3", "y_4", "psi_4")
IDX = {name: k for k, name in enumerate(ORDER)}
BOGIE_SIGN = {1: +1, 2: -1}
WHEELSETS = {1: (1, +1), 2: (1, -1), 3: (2, +1), 4: (2, -1)}  # i: (bogie j, s_i)
SPEEDS = (10.0, 50.0)

def suspension_only(values):
    """The same vehicle with every wheel-rail force removed."""
    return dict(values, Q=0.0, f11=0.0, f12=0.0, f22=0.0, f33=0.0, I_oy=0.0)


@pytest.fixture(scope="module")
def gen():
    import railsim.generated.paper as gv

    vector = json.loads((ROOT / "generated" / "paper.json").read_text())["parameter_vector"]

    def matrices(values, v):
        p = np.array([values[name] for name in vector], dtype=float)
        M, C, K = (np.full((N, N), np.nan) for _ in range(3))
        gv.mass_matrix(p, M)
        gv.damping_matrix(v, p, C)
        gv.stiffness_matrix(v, p, K)
        return M, C, K

    return matrices


def rigid_shift():
    x = np.zeros(N)
    for name in ORDER:
        if name.startswith("y_"):
            x[IDX[name]] = 1.0
    return x


def rigid_yaw():
    """Yaw by 1 rad about the carbody centre: every point at x moves x laterally."""
    x = np.zeros(N)
    for name in ORDER:
        if name.startswith("psi_"):
            x[IDX[name]] = 1.0
    values = table1_values()
    for j, s_j in BOGIE_SIGN.items():
        x[IDX[f"y_b{j}"]] = s_j * values["l"]
    for i, (j, s_i) in WHEELSETS.items():
        x[IDX[f"y_{i}"]] = BOGIE_SIGN[j] * values["l"] + s_i * values["a"]
    return x


def _flag_sets():
    base = table1_values()
    return {"paper": base, "wheelset_roll_primary": dict(base, wheelset_roll_primary=1.0)}


# ---------------------------------------------------------------- mass


def test_mass_matrix_symmetric_positive_definite(gen):
    M, _, _ = gen(table1_values(), 30.0)
    # Symmetric to rounding: 1e-15 of the largest entry (it is built diagonal).
    np.testing.assert_allclose(M, M.T, rtol=0, atol=1e-15 * np.abs(M).max())
    eig = np.linalg.eigvalsh(M)
    # The smallest inertia (I_oz = 100) is ~6e-5 of the largest (I_cz); 1e-10
    # of the largest is far above eigvalsh rounding (~1e-16) and far below it.
    assert eig.min() > 1e-10 * eig.max()
    # Every body keeps its own inertia: the diagonal equals Table 1 exactly
    # (rtol 1e-15: a copy of the parameter, no arithmetic).
    t = table1_values()
    expected = [t["m_c"], t["I_cz"], t["I_cx"]] + [t["m_b"], t["I_bz"], t["I_bx"]] * 2 \
        + [t["m_o"], t["I_oz"]] * 4
    np.testing.assert_allclose(np.diag(M), expected, rtol=1e-15, atol=0)


# ---------------------------------------------------------------- suspension


@pytest.mark.parametrize("flags", list(_flag_sets()))
@pytest.mark.parametrize("v", SPEEDS)
def test_suspension_symmetric_positive_semidefinite(gen, flags, v):
    _, C, K = gen(suspension_only(_flag_sets()[flags]), v)
    for name, A in (("K", K), ("C", C)):
        scale = np.abs(A).max()
        assert scale > 0  # exact: the suspension is not empty
        # Symmetric to rounding: the Hessian of a quadratic form, entries are
        # a few products, so 1e-14 of the largest entry.
        np.testing.assert_allclose(A, A.T, rtol=0, atol=1e-14 * scale, err_msg=name)
        # Semi-definite: eigenvalues >= 0 up to eigvalsh rounding, ~17 eps of
        # the largest; 1e-12 of it leaves a margin and still rejects any real
        # negative stiffness (the softest real mode is ~1e-4 of the largest).
        eig = np.linalg.eigvalsh((A + A.T) / 2)
        assert eig.min() >= -1e-12 * eig.max(), f"{name}: {eig.min()}"


@pytest.mark.parametrize("v", SPEEDS)
def test_wheel_rail_forces_only_in_wheelset_blocks(gen, v):
    # The wheel-rail part (full minus suspension) couples only y_i and psi_i of
    # the same wheelset; elsewhere full and suspension must agree to rounding
    # (1e-14 of the largest entry).
    _, C, K = gen(table1_values(), v)
    _, Cs, Ks = gen(suspension_only(table1_values()), v)
    mask = np.ones((N, N), dtype=bool)
    for i in WHEELSETS:
        block = [IDX[f"y_{i}"], IDX[f"psi_{i}"]]
        mask[np.ix_(block, block)] = False
    for name, A, As in (("K", K, Ks), ("C", C, Cs)):
        np.testing.assert_allclose(A[mask], As[mask], rtol=0, atol=1e-14 * np.abs(A).max(),
                                   err_msg=name)
        assert np.abs(A - As)[~mask].max() > 1e-6 * np.abs(A).max()  # and it is there


def test_stiffness_has_exactly_the_two_rigid_modes(gen):
    _, _, K = gen(suspension_only(table1_values()), 30.0)
    eig, vec = np.linalg.eigh((K + K.T) / 2)
    scale = np.abs(eig).max()
    # Zero to rounding: |lambda| < 1e-12 of the largest (eigh error ~17 eps).
    # Non-zero: the softest elastic mode is well above 1e-8 of the largest.
    zero = np.abs(eig) < 1e-12 * scale
    assert zero.sum() == 2, f"eigenvalues / largest: {np.sort(np.abs(eig))[:4] / scale}"
    assert np.sort(np.abs(eig))[2] > 1e-8 * scale

    shift, yaw = rigid_shift(), rigid_yaw()
    for name, x in (("shift", shift), ("yaw", yaw)):
        # K x = 0: every spring deflection is zero; rounding of sums of
        # +-terms of size |K| |x| is ~eps, so 1e-13 of it.
        residual = np.abs(K @ x).max()
        assert residual <= 1e-13 * np.abs(K).max() * np.abs(x).max(), f"{name}: {residual}"
        # and x lies in the computed null space: the part of x outside the span
        # of the two zero eigenvectors is at rounding level (1e-10 of |x|,
        # eigenvectors carry ~eps / gap relative error).
        null = vec[:, zero]
        outside = x - null @ (null.T @ x)
        assert np.linalg.norm(outside) <= 1e-10 * np.linalg.norm(x), f"{name}"
    # The two modes are independent (singular-value tol 1e-8, they differ at
    # order 1), so with two zero eigenvalues they span the whole null space.
    assert np.linalg.matrix_rank(np.column_stack([shift, yaw]), tol=1e-8) == 2


def test_rigid_modes_do_not_dissipate(gen):
    _, C, _ = gen(suspension_only(table1_values()), 30.0)
    for name, x in (("shift", rigid_shift()), ("yaw", rigid_yaw())):
        # A rigid motion moves no damper: C x = 0 to rounding (1e-13 of |C| |x|).
        assert np.abs(C @ x).max() <= 1e-13 * np.abs(C).max() * np.abs(x).max(), name


@pytest.mark.parametrize("flags", list(_flag_sets()))
def test_dissipation_never_negative(gen, flags):
    rng = np.random.default_rng(3)
    values = suspension_only(_flag_sets()[flags])
    # Table 1 has rho_cx = rho_ox = rho_oy = 0; also give every damper a value
    # so that each dissipation term is exercised.
    damped = dict(values, rho_cx=8e3, rho_ox=5e3, rho_oy=6e3)
    for vals in (values, damped):
        _, C, _ = gen(vals, 30.0)
        qd = rng.normal(size=(200, N)) * rng.uniform(1e-3, 1.0, size=(200, 1))
        power = np.einsum("ki,ij,kj->k", qd, C, qd)
        # D >= 0 up to rounding of the quadratic form: 1e-13 of |C| |qd|^2.
        bound = 1e-13 * np.abs(C).max() * np.sum(np.abs(qd), axis=1) ** 2
        assert np.all(power >= -bound)
    # The damped set must dissipate strictly for almost every direction
    # (only the two rigid modes are free; random vectors miss them).
    _, C, _ = gen(damped, 30.0)
    qd = rng.normal(size=(50, N))
    assert np.all(np.einsum("ki,ij,kj->k", qd, C, qd) > 1e-6 * np.abs(C).max())
