"""The time loops' coefficients, as data: the Runge-Kutta tableaus, RODAS3's, and the NDF/BDF's."""

import numpy as np
from scipy.integrate._ivp import dop853_coefficients as _dop853

# Dormand-Prince 5(4) tableau (Dormand & Prince 1980; Hairer, Norsett, Wanner, Table II.5.2).
C = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0])
A = np.array([
    [0, 0, 0, 0, 0, 0, 0],
    [1 / 5, 0, 0, 0, 0, 0, 0],
    [3 / 40, 9 / 40, 0, 0, 0, 0, 0],
    [44 / 45, -56 / 15, 32 / 9, 0, 0, 0, 0],
    [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0, 0, 0],
    [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656, 0, 0],
    [35 / 384, 0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84, 0],
])
# b - b*, the embedded error estimate (7 stages, FSAL).
E = np.array([71 / 57600, 0, -71 / 16695, 71 / 1920, -17253 / 339200, 22 / 525, -1 / 40])
# The continuous extension's fifth coefficient row (Hairer, Norsett, Wanner, II.6, for DOPRI5).
D5 = np.array([-12715105075 / 11282082432, 0, 87487479700 / 32700410799, -10690763975 / 1880347072,
               701980252875 / 199316789632, -1453857185 / 822651844, 69997945 / 29380423])

# Dormand-Prince 8(5,3): stages 0..11, stage 12 at the new state (the next step's first), 13..15 for
# the continuous extension.
S853 = _dop853.N_STAGES
N_K853 = _dop853.N_STAGES_EXTENDED
A853 = np.ascontiguousarray(_dop853.A[:N_K853, :N_K853])
C853 = np.ascontiguousarray(_dop853.C[:N_K853])
B853 = np.ascontiguousarray(_dop853.B)
E3_853, E5_853 = np.ascontiguousarray(_dop853.E3), np.ascontiguousarray(_dop853.E5)
D853 = np.ascontiguousarray(_dop853.D)
N_DENSE853 = _dop853.INTERPOLATOR_POWER  # rows of its continuous extension's polynomial
# h |lambda| up to which dop853's continuous extension of x' = lambda x stays within 1.06 over the step
# (the exact solution's bound is 1) for arg lambda from 105 to 180 degrees; on the real axis it reaches
# 3.2 at 5.5 and 25 at its stability limit 6.4 (docs/guide/benchmarks.md, "dop853's step bound").
DOP853_RADIUS = 5.0

# RODAS3, the stiffly accurate, L-stable Rosenbrock method of order 3 with an embedded one of order 2
# (Sandu, Verwer, Blom, Spee, Carmichael, Potra, Atmos. Environ. 31, 1997, "Benchmarking stiff ODE
# solvers for atmospheric chemistry II: Rosenbrock solvers"). Its stages (Hairer & Wanner, Solving
# ODEs II, IV.7, eq. 7.4), with gamma_i the row sums of GAMMA:
#     (I - h gamma J) k_i = h f(t + alpha_i h, x + sum_j ALPHA_ij k_j) + h J sum_j GAMMA_ij k_j
#                           + gamma_i h^2 df/dt,   x_new = x + sum_i B_i k_i,
# and the order conditions, the stiff accuracy (B is GAMMA + ALPHA's last row) and L-stability are
# checked in tests/test_rosenbrock.py. The step (``railsim.time.rosenbrock``) runs the equivalent form
# without products with J (Hairer & Wanner, eq. 7.25) in u = GAMMA k: ROS_A, ROS_C, ROS_M and ROS_E
# below. W is factored once a step (``railsim.time.sparse_w``), and each stage is a solve with the factors.
ROS_GAMMA = 0.5
ROS_ALPHA = np.array([[0, 0, 0, 0], [0, 0, 0, 0], [1, 0, 0, 0], [3 / 4, -1 / 4, 1 / 2, 0]])
ROS_GAMMAS = np.array([[0.5, 0, 0, 0], [1, 0.5, 0, 0], [-1 / 4, -1 / 4, 0.5, 0], [1 / 12, 1 / 12, -2 / 3, 0.5]])
ROS_B = np.array([5 / 6, -1 / 6, -1 / 6, 1 / 2])
ROS_B_EMBEDDED = np.array([3 / 4, -1 / 4, 1 / 2, 0])
_inverse = np.linalg.inv(ROS_GAMMAS)
ROS_A = ROS_ALPHA @ _inverse                      # stage arguments x + sum_j A_ij u_j
ROS_C = np.diag(1 / np.diag(ROS_GAMMAS)) - _inverse  # (1/(h gamma) - J) u_i = f_i + sum_j C_ij u_j / h + ...
ROS_M = ROS_B @ _inverse                          # x_new = x + sum_j M_j u_j
ROS_E = (ROS_B - ROS_B_EMBEDDED) @ _inverse         # error estimate sum_j E_j u_j
ROS_NODES = ROS_ALPHA.sum(axis=1)                 # alpha_i
ROS_TIME_WEIGHTS = ROS_GAMMAS.sum(axis=1)         # gamma_i
ROS_STAGES = 4
# stages evaluated at (t, x) itself (alpha_i = 0 and no earlier stage in the argument): f there is f0
ROS_AT_START = (ROS_NODES == 0) & np.all(ROS_A == 0, axis=1)

# The NDF of orders 1 to 5 (Shampine & Reichelt, The MATLAB ODE suite, SIAM J. Sci. Comput. 18, 1997,
# Table 1: kappa of orders 1 to 4; order 5 is the plain BDF, kappa = 0, as its NDF would lose too much
# stability), in the backward-difference form of ``railsim.time.bdf``: gamma_k = sum_{j<=k} 1/j,
# alpha_k = (1 - kappa_k) gamma_k (the step's c = h / alpha_k), and the error constants
# kappa_k gamma_k + 1/(k + 1) of the local error estimate from the (k+1)-th difference.
NDF_MAX_ORDER = 5
NDF_KAPPA = np.array([0.0, -0.1850, -1.0 / 9.0, -0.0823, -0.0415, 0.0])
NDF_GAMMA = np.concatenate(([0.0], np.cumsum(1.0 / np.arange(1, NDF_MAX_ORDER + 1))))
NDF_ALPHA = (1.0 - NDF_KAPPA) * NDF_GAMMA
NDF_ERROR = NDF_KAPPA * NDF_GAMMA + 1.0 / np.arange(1, NDF_MAX_ORDER + 2)
