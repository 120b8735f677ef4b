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


def _by_row(rows, *columns):
    """CSR starts (n_r + 1,) of entries grouped by row, and the columns' arrays in that order."""
    order = np.argsort(rows, kind="stable")
    starts = np.searchsorted(rows[order], np.arange(N_REDUCED + 1)).astype(np.int64)
    return (starts, *(np.ascontiguousarray(column[order]) for column in columns))


# The solves read by rows (a dot product a row, no scattered writes): J_.q's entries for the right-hand
# side gamma J_.q b_q (J's row and column), and L's multipliers (their pivot's column).
B_STARTS, B_J_ROWS, B_J_COLUMNS = _by_row(Q_ROWS, Q_J_ROWS, Q_J_COLUMNS)
_l_pivots = np.repeat(np.arange(N_REDUCED), np.diff(L_STARTS)).astype(np.int64)
LR_STARTS, LR_COLUMNS = _by_row(L_ROWS, _l_pivots)
ORIGINAL = (ORDER + N_COORDINATES).astype(np.int64)     # state index of each permuted row of R
LU_ENTRIES = int(_FILLED.sum())


# The factors, packed for the solves (contiguous, in the order the solves read them): gamma J_.q's
# entries (B) and L's multipliers, both by row, U's off-diagonal entries by row, and 1 / U's diagonal.
N_B, N_L, N_U = B_J_ROWS.size, L_ROWS.size, U_COLUMNS.size
PACKED_SIZE = N_B + N_L + N_U + N_REDUCED


@numba.njit(cache=True, fastmath={"contract"}, error_model="numpy")
def factor_w(J, gamma, LU, packed):
    """Factor R (see the module) at ``gamma`` in the work array ``LU`` (n_r, n_r; permuted, L's
    multipliers below the diagonal) and pack the factors into ``packed`` (PACKED_SIZE,) for `solve_w`.
    False where a pivot is below ``PIVOT_FLOOR`` of its row (or not finite)."""
    for m in range(ENTRY_ROWS.size):
        LU[ENTRY_ROWS[m], ENTRY_COLUMNS[m]] = 0.0
    for r in range(N_REDUCED):
        LU[r, r] = 1.0
    for m in range(VZ_ROWS.size):
        LU[VZ_ROWS[m], VZ_COLUMNS[m]] -= gamma * J[VZ_J_ROWS[m], VZ_J_COLUMNS[m]]
    gamma2 = gamma * gamma
    for m in range(Q_ROWS.size):
        LU[Q_ROWS[m], Q_COLUMNS[m]] -= gamma2 * J[Q_J_ROWS[m], Q_J_COLUMNS[m]]
    scale = packed[PACKED_SIZE - N_REDUCED:]   # each row's largest entry, then 1 / the pivots
    for r in range(N_REDUCED):
        scale[r] = 0.0
    for m in range(ENTRY_ROWS.size):
        scale[ENTRY_ROWS[m]] = max(scale[ENTRY_ROWS[m]], abs(LU[ENTRY_ROWS[m], ENTRY_COLUMNS[m]]))
    for k in range(N_REDUCED):
        pivot = LU[k, k]
        if not abs(pivot) > PIVOT_FLOOR * scale[k]:
            return False
        inverse = 1.0 / pivot
        scale[k] = inverse
        for a in range(L_STARTS[k], L_STARTS[k + 1]):
            i = L_ROWS[a]
            factor = LU[i, k] * inverse
            LU[i, k] = factor
            for b in range(U_STARTS[k], U_STARTS[k + 1]):
                j = U_COLUMNS[b]
                LU[i, j] -= factor * LU[k, j]
    for m in range(N_B):
        packed[m] = gamma * J[B_J_ROWS[m], B_J_COLUMNS[m]]
    for i in range(N_REDUCED):
        for a in range(LR_STARTS[i], LR_STARTS[i + 1]):
            packed[N_B + a] = LU[i, LR_COLUMNS[a]]
    for k in range(N_REDUCED):
        for b in range(U_STARTS[k], U_STARTS[k + 1]):
            packed[N_B + N_L + b] = LU[k, U_COLUMNS[b]]
    return True


@numba.njit(cache=True, fastmath={"contract"}, error_model="numpy")
def solve_w(packed, gamma, b, s):
    """Solve W k = b in place in ``b`` (n_states,) with the factors `factor_w` packed (at the same gamma);
    ``s`` (n_r,) scratch."""
    for i in range(N_REDUCED):                # s = [b_v, b_z] + gamma J_.q b_q, then L y = s (unit diagonal)
        acc = b[ORIGINAL[i]]
        for m in range(B_STARTS[i], B_STARTS[i + 1]):
            acc += packed[m] * b[B_J_COLUMNS[m]]
        for a in range(LR_STARTS[i], LR_STARTS[i + 1]):
            acc -= packed[N_B + a] * s[LR_COLUMNS[a]]
        s[i] = acc
    inverse = packed[PACKED_SIZE - N_REDUCED:]
    for k in range(N_REDUCED - 1, -1, -1):    # U k = y
        acc = s[k]
        for e in range(U_STARTS[k], U_STARTS[k + 1]):
            acc -= packed[N_B + N_L + e] * s[U_COLUMNS[e]]
        s[k] = acc * inverse[k]
    for r in range(N_REDUCED):
        b[ORIGINAL[r]] = s[r]
    for c in range(N_COORDINATES):
        b[c] += gamma * b[N_COORDINATES + c]
