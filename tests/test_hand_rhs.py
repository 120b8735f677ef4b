"""The hand-written rhs (tests/benchmarks/hand_rhs.py) against railsim.generated.paper.rhs.

The two are independent writings of the same equations of docs/model.md: one by
hand, one by sympy through Lagrange's equations. They differ only in the
order of floating-point operations, so they must agree to rounding; rtol
1e-10 leaves room for the cancellations of a sum of suspension forces while
any modelling difference (a sign, a factor 2, a missing term) shows up as
an O(1) relative error.
"""

import numpy as np
import pytest

from railsim.generated import paper as vehicle
from railsim.parameters import load_parameter_set
from tests.benchmarks.hand_rhs import hand_rhs, max_relative_difference, parameter_vector, relative_difference
from tests.benchmarks.states import random_states, regimes

RTOL = 1e-10
STATES = 21   # every 7th is creep-free (the 0/0 of the saturation factor)

TABLE1 = load_parameter_set()
VARIANTS = {
    "table1": TABLE1,
    # every optional term on, and the f12/f22 terms of Eq. 14 that Table 1 leaves at 0
    "switches-and-spin-creep": TABLE1.with_values(gyro_lateral=1, wheelset_roll_primary=1,
                                                  f12=2.0e4, f22=3.0e3),
    "swapped-inertia": load_parameter_set("table1-swapped-inertia"),
}


@pytest.fixture(scope="module")
def cases():
    return random_states(np.random.default_rng(17), STATES)


def test_states_cover_every_regime(cases):
    counts = regimes(TABLE1.values, *cases)
    assert all(counts[key] > 0 for key in counts), counts


@pytest.mark.parametrize("name", VARIANTS)
def test_hand_rhs_agrees_with_generated(name, cases):
    assert max_relative_difference(VARIANTS[name].values, *cases) <= RTOL


def test_agreement_is_not_vacuous(cases):
    """A changed parameter in the hand rhs alone must show up far above RTOL."""
    states, speeds, inputs = cases
    P = parameter_vector({**TABLE1.values, "k_fl": TABLE1["k_fl"] * 1.01})
    p = TABLE1.vector()
    hand, gen = np.empty(34), np.empty(34)
    worst = 0.0
    for x, v, u in zip(states, speeds, inputs):
        hand_rhs(0.0, x, v, P, u, hand)
        vehicle.rhs(0.0, x, v, p, u, gen)
        worst = max(worst, float(relative_difference(hand, gen).max()))
    assert worst > 1e-4


def test_smoothing_refused():
    with pytest.raises(ValueError):
        parameter_vector({**TABLE1.values, "flange_smoothing": 1e-4})
