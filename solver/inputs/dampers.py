"""Control laws of the secondary lateral dampers, evaluated inside the numba time loop.

Each bogie j has a pair of lateral dampers across the secondary suspension,
whose deflection is dy_j (``model.suspension.secondary_lateral_deflection``):

    dy_j  = (y_c + h_cc phi_c + s_j l psi_c) - (y_bj - h_cb phi_bj)
    dy_j' = v_c - v_b,   v_c, v_b the lateral velocities of the carbody and
                         bogie attachment points (absolute: the track is straight)

A semi-active damper is a damper whose rate c >= 0 a controller sets: the
force of one damper is F = -c dy', so it only ever dissipates, and the pair
applies 2 F (docs/model.md's factor 2 per pair), the generated code's input F_dj.
The controller samples the state at the run's output times (its sample
rate) and holds each damper's rate until the next sample, as a valve
controller does; between samples the force follows dy' continuously, which
keeps the vector field smooth for the integrator. A law gives the rate at a
sample; where it is written as a force (balance logic) the rate is the one
that gives that force at the sample. A run with a law sets the model's
passive rho_cy to 0: the law's damper replaces it.

Adding a law: one small ``@numba.njit`` function with the signature of the
others, a branch in ``damper_rate``, and an entry in ``LAWS``.
"""

import math
from dataclasses import dataclass

import numba
import numpy as np

from railsim.errors import RailsimInputError

NO_LAW = -1  # the model's own passive damper (rho_cy in D); no input force
LAWS = {"passive": 0, "balance-logic": 1, "skyhook": 2, "skyhook-continuous": 3, "groundhook": 4}
# Law parameters, one vector: [rho, alpha, f_max, c_min, c_max, c_sky].
RHO, ALPHA, F_MAX, C_MIN, C_MAX, C_SKY = range(6)
# Geometry: [h_cc, h_cb, l, k_cy].
Y_C, PSI_C, PHI_C = 0, 1, 2
N = 17


@numba.njit(cache=True)
def passive(dy, dy_rate, v_c, v_b, k_cy, law):
    """A linear damper of rate law[RHO] [N s/m]."""
    return law[RHO]


@numba.njit(cache=True)
def balance_logic(dy, dy_rate, v_c, v_b, k_cy, law):
    """Paper Eq. 18 as docs/model.md reads it: the force -2 alpha k_cy |dy| sgn(dy') while the
    suspension returns toward its centre (dy dy' < 0), else 0. With alpha = 1/2 it cancels the
    spring's force k_cy dy while the suspension returns."""
    if dy * dy_rate >= 0.0:
        return 0.0
    return 2.0 * law[ALPHA] * k_cy * abs(dy) / abs(dy_rate)


@numba.njit(cache=True)
def skyhook(dy, dy_rate, v_c, v_b, k_cy, law):
    """On-off skyhook: c_max when the ideal skyhook force -c v_c opposes dy' (v_c dy' > 0), else c_min."""
    return law[C_MAX] if v_c * dy_rate > 0.0 else law[C_MIN]


@numba.njit(cache=True)
def skyhook_continuous(dy, dy_rate, v_c, v_b, k_cy, law):
    """Continuous skyhook: the rate that gives -c_sky v_c, clipped to [c_min, c_max]."""
    if v_c * dy_rate > 0.0:
        return min(law[C_MAX], max(law[C_MIN], law[C_SKY] * v_c / dy_rate))
    return law[C_MIN]


@numba.njit(cache=True)
def groundhook(dy, dy_rate, v_c, v_b, k_cy, law):
    """On-off groundhook: c_max when the ideal force on the bogie, -c v_b, is one the damper can
    give (v_b dy' < 0), else c_min."""
    return law[C_MAX] if v_b * dy_rate < 0.0 else law[C_MIN]


@numba.njit(cache=True)
def damper_rate(kind, dy, dy_rate, v_c, v_b, k_cy, law):
    """The rate of one damper [N s/m] by law ``kind`` (a value of ``LAWS``), at most the rate
    that gives law[F_MAX] at this dy' (every law but passive)."""
    if kind == 0:
        return passive(dy, dy_rate, v_c, v_b, k_cy, law)
    if kind == 1:
        c = balance_logic(dy, dy_rate, v_c, v_b, k_cy, law)
    elif kind == 2:
        c = skyhook(dy, dy_rate, v_c, v_b, k_cy, law)
    elif kind == 3:
        c = skyhook_continuous(dy, dy_rate, v_c, v_b, k_cy, law)
    else:
        c = groundhook(dy, dy_rate, v_c, v_b, k_cy, law)
    if c * abs(dy_rate) > law[F_MAX]:
        c = law[F_MAX] / abs(dy_rate)
    return c


@numba.njit(cache=True)
def secondary_state(x, geometry, j):
    """(dy_j, dy_j', v_c, v_b) of bogie j (1 or 2) from the state x (34,) [m, m/s]."""
    h_cc, h_cb, l = geometry[0], geometry[1], geometry[2]
    s = 1.0 if j == 1 else -1.0
    b = 3 * j  # y_bj, psi_bj, phi_bj
    carbody = x[Y_C] + h_cc * x[PHI_C] + s * l * x[PSI_C]
    bogie = x[b] - h_cb * x[b + 2]
    v_c = x[N + Y_C] + h_cc * x[N + PHI_C] + s * l * x[N + PSI_C]
    v_b = x[N + b] - h_cb * x[N + b + 2]
    return carbody - bogie, v_c - v_b, v_c, v_b


@numba.njit(cache=True)
def sample_rates(kind, law, geometry, x, rates):
    """The controller's sample: fill rates (2,) with each bogie's damper rate [N s/m] at state x."""
    if kind < 0:
        return
    for j in (1, 2):
        dy, dy_rate, v_c, v_b = secondary_state(x, geometry, j)
        rates[j - 1] = damper_rate(kind, dy, dy_rate, v_c, v_b, geometry[3], law)


@numba.njit(cache=True)
def damper_inputs(kind, rates, geometry, x, u):
    """Fill u[4:6] with the pair forces -2 c_j dy_j' [N] at the held rates; nothing for NO_LAW."""
    if kind < 0:
        return
    for j in (1, 2):
        u[3 + j] = -2.0 * rates[j - 1] * secondary_state(x, geometry, j)[1]


@dataclass(frozen=True)
class DamperLaw:
    """A damper law and its parameters, validated on creation.

    Attributes
    ----------
    name : str
        A key of ``LAWS``.
    alpha : float
        balance-logic: proportion coefficient of Eq. 18 (-).
    f_max : float
        Largest force of one damper at a controller sample [N] (every law but passive).
    c_min, c_max : float
        Damping rates of one damper, off and on [N s/m] (skyhook, groundhook).
    c_sky : float
        skyhook-continuous: the skyhook rate [N s/m].
    """

    name: str
    alpha: float = 0.5
    f_max: float = 10e3
    c_min: float = 1e3
    c_max: float = 50e3
    c_sky: float = 50e3

    def __post_init__(self):
        if self.name not in LAWS:
            raise RailsimInputError(f"damper law '{self.name}': expected one of {', '.join(LAWS)}")
        for field in ("alpha", "f_max", "c_min", "c_max", "c_sky"):
            value = getattr(self, field)
            if not (math.isfinite(value) and value >= 0):
                raise RailsimInputError(f"damper {field} = {value!r}: expected a finite number >= 0")
        if self.f_max == 0:
            raise RailsimInputError("damper f_max = 0: expected the largest damper force, > 0 [N]")
        if self.c_max < self.c_min:
            raise RailsimInputError(f"damper c_max = {self.c_max:g} < c_min = {self.c_min:g}: "
                                    "expected c_min <= c_max [N s/m]")

    def arrays(self, params):
        """(kind, law vector (6,), geometry (4,)) for the numba loop, with the passive rate rho_cy of params."""
        law = np.array([params["rho_cy"], self.alpha, self.f_max, self.c_min, self.c_max, self.c_sky])
        return LAWS[self.name], law, geometry(params)

    def model_parameters(self, params):
        """The parameter set to run with: the model's passive damper removed (the law replaces it)."""
        return params.with_values(rho_cy=0.0)


def geometry(params):
    """[h_cc, h_cb, l, k_cy] of a parameter set, the numba laws' geometry vector."""
    return np.array([params["h_cc"], params["h_cb"], params["l"], params["k_cy"]])


def no_law():
    """The arguments of a run with the model's own passive damper."""
    return NO_LAW, np.zeros(6), np.zeros(4)
