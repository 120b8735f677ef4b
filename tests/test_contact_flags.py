"""Contact points skipped where they carry no load (``Guarded``, ``ContactFlag``; docs/model.md, "The
tables in the parameter vector").

The oracles: a hand-made table whose loaded nodes are known gives the flags by the rule (a point is
loaded on an interval if its share or a creep coefficient has a value or slope other than 0 at either
node); the generated code with every flag set to 1 evaluates every point, which is the code before
the skip: with the tables' own flags it must give the same numbers, to the last bit.
"""

import numpy as np
import pytest
import sympy

from railsim.contact.tables import LOADED_BY, TABLE_FLAGS, TABLE_QUANTITIES, loaded_intervals
from railsim.model.functions import ContactFlag, Guarded
from tests.benchmarks.states import random_states


def _hand_data(n=6):
    """Every quantity 0 with slope 0, but for the left flange point's f_lateral at node 3 and the
    left wheel's flange share: 1 at nodes 4 and 5 (the tread unloaded there), a slope at node 3."""
    data = {name: (np.zeros(n), np.zeros(n)) for name in TABLE_QUANTITIES}
    data["f_lateral_second_left"][0][3] = 2e7
    data["share_second_left"][0][4:] = 1.0
    data["share_second_left"][1][3] = 50.0
    return data


def test_a_point_is_flagged_on_the_intervals_beside_its_loaded_nodes():
    """The left flange point: loaded at node 3 (f_lateral and the share's slope), 4 and 5 (share 1):
    flags 1 on the intervals from nodes 2, 3, 4 and at the last node. The left tread point: its share
    1 - share_second is 1 at nodes 0 to 3 (value) and at node 3 also has the slope: flags 1 from nodes
    0 to 3, 0 from node 4 (share 0 at 4 and 5, slopes 0), 1 at the last node. The right wheel's
    points: the tread carries the whole load everywhere (share 1), the flange nothing."""
    data = _hand_data()
    flags = {point: loaded_intervals(data, point) for point in TABLE_FLAGS}
    assert set(TABLE_FLAGS) == {"left", "right", "second_left", "second_right"}
    assert flags["second_left"].tolist() == [0, 0, 1, 1, 1, 1]
    assert flags["left"].tolist() == [1, 1, 1, 1, 0, 1]
    assert flags["right"].tolist() == [1] * 6
    assert flags["second_right"].tolist() == [0, 0, 0, 0, 0, 1]
    assert "f_spin_moment" in LOADED_BY and "f_longitudinal" in LOADED_BY


def test_guarded_is_its_expression_where_the_flag_is_not_zero_and_differentiates_inside():
    """Guarded(flag, e) is e at a flag 1, 0 at a flag 0 and for e = 0; its derivative is the guarded
    derivative (the flag is constant between nodes: ContactFlag's derivative is 0)."""
    x, w = sympy.symbols("x w", real=True)
    flag = ContactFlag(70, w)
    guarded = Guarded(flag, x**3 * w)
    assert guarded.diff(x) == Guarded(flag, 3 * x**2 * w)
    assert guarded.diff(w) == Guarded(flag, x**3)
    assert flag.diff(w) == 0
    assert Guarded(1, x**3) == x**3 and Guarded(0, x**3) == 0 and Guarded(flag, 0) == 0


def test_the_printer_evaluates_a_guarded_expression_only_under_its_flag():
    """codegen.printer.function_source: out[0] = Guarded(f, a b^2) + Guarded(f, a^3) + a b + a: one
    block for the flag, the guarded locals 0 outside it, and the plain expression's numbers,
    a^3 + a b^2 + a b + a at f = 1, a b + a at f = 0."""
    from railsim.codegen.printer import function_source

    a, b, f = sympy.symbols("a b f", real=True)
    expr = Guarded(f, a * b**2) + Guarded(f, a**3) + a * b + a
    source = function_source("kernel", "s, out", "test", [("out[0]", expr)], {a: "s[0]", b: "s[1]", f: "s[2]"})
    assert source.count("!= 0.0:") == 1 and "else:" in source
    scope = {}
    exec(source.split("\n", 1)[1], {"math": __import__("math"), "np": np}, scope)  # without numba.njit
    out = np.zeros(1)
    for flag in (1.0, 0.0):
        scope["kernel"](np.array([1.5, -2.0, flag]), out)
        assert out[0] == pytest.approx(flag * (1.5**3 + 1.5 * 4.0) + 1.5 * -2.0 + 1.5, rel=1e-15)


@pytest.fixture(scope="module")
def s1002_parameters():
    from railsim.contact.geometry import contact_geometry
    from railsim.contact.tables import from_geometry
    from railsim.parameters import load_parameter_set

    ps = load_parameter_set()
    return ps.with_contact(from_geometry(contact_geometry(), wheel_load=ps["Q"])).vector()


def test_skipping_unloaded_points_gives_the_numbers_of_evaluating_every_point(s1002_parameters):
    """The paper's car on S1002/UIC60: rhs, jacobian_nonzeros and rhs_speed with the tables' flags
    equal, bit for bit, the same functions with every flag 1 (nothing skipped), on states inside and
    outside the flange clearance; and the flags do skip: a wheel carries both points only on the
    narrow band of two-point contact, so at least a third of the flag entries are 0."""
    from railsim.generated import paper_contact as model

    p = s1002_parameters
    n = int(p[model.TABLE_OFFSET])
    first = model.TABLE_OFFSET + 3 + 2 * len(model.TABLE_QUANTITIES) * n
    every = p.copy()
    every[first:] = 1.0
    assert p.size == first + len(model.TABLE_FLAGS) * n
    assert np.mean(p[first:] == 0.0) > 1 / 3
    states, speeds, inputs = random_states(np.random.default_rng(7), 32, v_range=(20.0, 80.0))
    for x, v, u in zip(states, speeds, inputs):
        for kernel, shape in ((model.rhs, (34,)), (model.rhs_speed, (34,)), (model.jacobian_nonzeros, (34, 34))):
            skipped, evaluated = np.zeros(shape), np.zeros(shape)
            kernel(0.0, x, v, p, u, skipped)
            kernel(0.0, x, v, every, u, evaluated)
            np.testing.assert_array_equal(skipped, evaluated, err_msg=kernel.__name__)
