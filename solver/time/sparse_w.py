"""The implicit loops' linear systems W k = b, W = I - gamma J, by a sparse LU of W's reduced form (a kernel
template: ``Vehicle.kernels.sparse_w``).

The first n_q rows of every generated model's J are [0, I, 0] (q' = the velocities), so W k = b gives
k_q = b_q + gamma k_v, and the other rows are R [k_v, k_z] = [b_v, b_z] + gamma J_.q b_q with

    R = I - gamma J_.(v, z) - gamma^2 [J_.q, 0],

half W's size. R is sparse the way the vehicle is: a wheelset's rows couple it to its own bogie, a
bogie's to its wheelsets and the carbody (the paper's car: 91 of R's 289 entries). Its LU in a
minimum-degree order of the rows and columns (Tinney and Walker's scheme 2: eliminate first the
coordinate coupled to the fewest others) fills in little (107 entries, 184 multiply-adds, against the
4913 of a dense inverse), and is taken without pivoting: R's diagonal holds the bodies' own inertia,
damping and stiffness, M^-1 (M + gamma C + gamma^2 K), and a pivot below ``PIVOT_FLOOR`` of its row
is refused as singular (the loops then shorten the step, which brings R towards I).

The pattern is J's structural nonzeros, read from the generated ``jacobian_nonzeros`` (straight-line
code, one assignment per nonzero); the order, the fill and the index lists of the elimination are
worked out once per vehicle, at import, and compiled in as constants.
"""

import inspect
import re

import numba
import numpy as np

import railsim.numba_cache  # noqa: F401  (before the kernels: caches them by source digest)
from railsim.kernels import vehicle_of

vehicle = vehicle_of(globals())
N_COORDINATES, N_STATES = vehicle.N_COORDINATES, vehicle.N_STATES
N_REDUCED = N_STATES - N_COORDINATES
PIVOT_FLOOR = 1e-10   # a pivot smaller than this times its row's largest entry of R is refused


def jacobian_pattern(model):
    """J's structural nonzeros, (n_states, n_states) bool: the entries ``jacobian_nonzeros`` assigns.

    Raises
    ------
    RuntimeError
        Where the generated function assigns no entry (not the generator's straight-line form).
    """
    source = inspect.getsource(model.jacobian_nonzeros.py_func)
    pattern = np.zeros((model.N_STATES, model.N_STATES), dtype=bool)
    for row, column in re.findall(r"^\s*out\[(\d+), (\d+)\] =", source, re.M):
        pattern[int(row), int(column)] = True
    if not pattern.any():
        raise RuntimeError(f"{model.__name__}.jacobian_nonzeros assigns no entry of J: regenerate the model")
    return pattern


def reduced_pattern(pattern, n_q):
    """R's structural nonzeros (n_x - n_q, n_x - n_q) from J's: the identity, J_.(v, z) and J_.q."""
    n_r = pattern.shape[0] - n_q
    out = np.eye(n_r, dtype=bool) | pattern[n_q:, n_q:]
    out[:, :n_q] |= pattern[n_q:, :n_q]
    return out


def minimum_degree(pattern):
    """An elimination order of a square pattern: at each step the node with the fewest neighbours left
    (the graph of pattern | pattern^T), its neighbours then joined (the fill). Ties go to the lower index."""
    graph = pattern | pattern.T
    left, order = list(range(pattern.shape[0])), []
    while left:
        node = min(left, key=lambda i: sum(graph[i, j] for j in left if j != i))
        order.append(node)
        left.remove(node)
        neighbours = [j for j in left if graph[node, j]]
        for i in neighbours:
            graph[i, neighbours] = True
    return np.array(order, dtype=np.int64)


def elimination(pattern):
    """The LU's pattern (fill included) of a square pattern in its given order, and, for each pivot k,
    the rows i > k with L[i, k] != 0 and the columns j > k with U[k, j] != 0, as CSR lists
    (starts (n + 1,), indices)."""
    filled = pattern.copy()
    n = filled.shape[0]
    rows, columns = [[] for _ in range(n)], [[] for _ in range(n)]
    for k in range(n):
        rows[k] = [i for i in range(k + 1, n) if filled[i, k]]
        columns[k] = [j for j in range(k + 1, n) if filled[k, j]]
        for i in rows[k]:
            filled[i, columns[k]] = True

    def csr(lists):
        starts = np.cumsum([0] + [len(entries) for entries in lists]).astype(np.int64)
        flat = [index for entries in lists for index in entries]
        return starts, np.array(flat, dtype=np.int64)

    return filled, csr(rows), csr(columns)


_J = jacobian_pattern(vehicle)
_R = reduced_pattern(_J, N_COORDINATES)
ORDER = minimum_degree(_R)                              # R's rows and columns in elimination order
_FILLED, (L_STARTS, L_ROWS), (U_STARTS, U_COLUMNS) = elimination(_R[np.ix_(ORDER, ORDER)])
ENTRY_ROWS, ENTRY_COLUMNS = (index.astype(np.int64) for index in np.nonzero(_FILLED))   # the LU's entries
# R's entries from J, in the permuted order: (permuted row, permuted column, J's row, J's column) of
# J_.(v, z) (times -gamma) and of J_.q (times -gamma^2).
_position = np.argsort(ORDER)


def _entries(block, column_offset):
    rows, columns = np.nonzero(block)
    return (_position[rows].astype(np.int64), _position[columns].astype(np.int64),
            (rows + N_COORDINATES).astype(np.int64), (columns + column_offset).astype(np.int64))


VZ_ROWS, VZ_COLUMNS, VZ_J_ROWS, VZ_J_COLUMNS = _entries(_J[N_COORDINATES:, N_COORDINATES:], N_COORDINATES)
Q_ROWS, Q_COLUMNS, Q_J_ROWS, Q_J_COLUMNS = _entries(_J[N_COORDINATES:, :N_COORDINATES], 0)
# J_.q's entries for the right-hand side gamma J_.q b_q: permuted row, J's row, J's column.
B_ROWS, B_J_ROWS, B_J_COLUMNS = Q_ROWS, Q_J_ROWS, Q_J_COLUMNS
ORIGINAL = (ORDER + N_COORDINATES).astype(np.int64)     # state index of each permuted row of R
LU_ENTRIES = int(_FILLED.sum())


@numba.njit(cache=True, fastmath={"contract"}, error_model="numpy")
def factor_w(J, gamma, LU, scale):
    """Factor R (see the module) into ``LU`` (n_r, n_r), permuted, L's multipliers below the diagonal;
    ``scale`` (n_r,) scratch. False where a pivot is below ``PIVOT_FLOOR`` of its row (or not finite)."""
    for m in range(ENTRY_ROWS.size):
        LU[ENTRY_ROWS[m], ENTRY_COLUMNS[m]] = 0.0
    for r in range(N_REDUCED):
        LU[r, r] = 1.0
    for m in range(VZ_ROWS.size):
        LU[VZ_ROWS[m], VZ_COLUMNS[m]] -= gamma * J[VZ_J_ROWS[m], VZ_J_COLUMNS[m]]
    gamma2 = gamma * gamma
    for m in range(Q_ROWS.size):
        LU[Q_ROWS[m], Q_COLUMNS[m]] -= gamma2 * J[Q_J_ROWS[m], Q_J_COLUMNS[m]]
    for r in range(N_REDUCED):
        scale[r] = 0.0
    for m in range(ENTRY_ROWS.size):
        scale[ENTRY_ROWS[m]] = max(scale[ENTRY_ROWS[m]], abs(LU[ENTRY_ROWS[m], ENTRY_COLUMNS[m]]))
    for k in range(N_REDUCED):
        pivot = LU[k, k]
        if not abs(pivot) > PIVOT_FLOOR * scale[k]:
            return False
        inverse = 1.0 / pivot
        for a in range(L_STARTS[k], L_STARTS[k + 1]):
            i = L_ROWS[a]
            factor = LU[i, k] * inverse
            LU[i, k] = factor
            for b in range(U_STARTS[k], U_STARTS[k + 1]):
                j = U_COLUMNS[b]
                LU[i, j] -= factor * LU[k, j]
    return True


@numba.njit(cache=True, fastmath={"contract"}, error_model="numpy")
def solve_w(J, LU, gamma, b, s):
    """Solve W k = b in place in ``b`` (n_states,) with the LU of `factor_w` (at the same gamma);
    ``s`` (n_r,) scratch."""
    for r in range(N_REDUCED):
        s[r] = b[ORIGINAL[r]]
    for m in range(B_ROWS.size):
        s[B_ROWS[m]] += gamma * J[B_J_ROWS[m], B_J_COLUMNS[m]] * b[B_J_COLUMNS[m]]
    for k in range(N_REDUCED):                # L y = s (unit diagonal)
        value = s[k]
        for a in range(L_STARTS[k], L_STARTS[k + 1]):
            s[L_ROWS[a]] -= LU[L_ROWS[a], k] * value
    for k in range(N_REDUCED - 1, -1, -1):    # U k = y
        acc = s[k]
        for e in range(U_STARTS[k], U_STARTS[k + 1]):
            acc -= LU[k, U_COLUMNS[e]] * s[U_COLUMNS[e]]
        s[k] = acc / LU[k, k]
    for r in range(N_REDUCED):
        b[ORIGINAL[r]] = s[r]
    for c in range(N_COORDINATES):
        b[c] += gamma * b[N_COORDINATES + c]
