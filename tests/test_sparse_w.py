"""The implicit loops' sparse LU of W's reduced form against a dense solve, on every vehicle."""

import numpy as np
import pytest

from railsim.layout import parameter_sets, vehicles
from railsim.parameters import load_parameter_set

OTHER_VEHICLES = [name for name in vehicles() if name != "paper"]


def _jacobian(params, lateral, speed=30 / 3.6):
    """The generated Jacobian with every wheelset ``lateral`` [m] off centre (in flange contact beyond
    delta_fl), the other states small and random."""
    model = params.vehicle.module
    x = np.random.default_rng(1).normal(scale=1e-4, size=model.N_STATES)
    x[model.WHEELSET_LATERAL] = lateral
    J = np.zeros((model.N_STATES, model.N_STATES))
    model.jacobian(0.0, x, speed, params.vector(), np.zeros(model.N_INPUTS), J)
    return J


def _check_solves(params):
    """factor_w and solve_w against numpy's dense solve of W = I - gamma J (n_x, n_x), on the tread and in
    flange contact, for steps far inside and far beyond an explicit method's stability limit: the LU is
    taken without pivoting, so this is also the check that R's diagonal carries it (within 1e-10)."""
    kernels = params.vehicle.kernels.sparse_w
    n, n_r = kernels.N_STATES, kernels.N_REDUCED
    b = np.linspace(-1.0, 2.0, n)
    for lateral in (0.002, 0.012):
        J = _jacobian(params, lateral)
        assert not (J[~kernels._J] != 0).any(), "the generated Jacobian has a nonzero outside the pattern"
        for gamma in (1e-6, 1e-3, 1e-1):
            packed = np.zeros(kernels.PACKED_SIZE)
            assert kernels.factor_w(J, gamma, np.zeros((n_r, n_r)), packed)
            k = b.copy()
            kernels.solve_w(packed, gamma, k, np.zeros(n_r))
            expected = np.linalg.solve(np.eye(n) - gamma * J, b)
            assert np.abs(k - expected).max() <= 1e-10 * np.abs(expected).max()


def test_sparse_lu_solves_w_on_the_paper_car(table1):
    """The paper's car: R has 91 of its 289 entries, 107 with the minimum-degree order's fill (counted by
    hand from the coupling: each wheelset's 2 rows couple to its bogie's 3, each bogie to the carbody)."""
    kernels = table1.vehicle.kernels.sparse_w
    assert int(kernels._R.sum()) == 91 and kernels.LU_ENTRIES <= 120
    _check_solves(table1)


def test_a_pivot_that_is_not_finite_is_refused(table1):
    """A Jacobian with a NaN gives no factors (False), for the loops to shorten the step."""
    kernels = table1.vehicle.kernels.sparse_w
    J = _jacobian(table1, 0.002)
    J[kernels.N_STATES - 1, kernels.N_STATES - 1] = np.nan
    assert not kernels.factor_w(J, 1e-3, np.zeros((kernels.N_REDUCED,) * 2), np.zeros(kernels.PACKED_SIZE))


@pytest.mark.slow
@pytest.mark.parametrize("name", OTHER_VEHICLES)
def test_sparse_lu_solves_w_on_every_vehicle(name):
    """Every other built-in vehicle (its own kernels: compiled for it), with its first parameter set."""
    _check_solves(load_parameter_set(parameter_sets(name)[0]))
