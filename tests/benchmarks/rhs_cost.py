"""Cost of the generated rhs against the hand-written one, both called in a numba loop."""

import numba
import numpy as np

from railsim.refcount import borrowed

from .core import BenchmarkError, Row, best_of, progress
from .hand_rhs import hand_rhs, max_relative_difference, parameter_vector
from .states import random_states

CALLS = 500_000
STATES = 64          # the loop cycles through this many different states
REPEATS = 7
RTOL = 1e-10         # two writings of the same equations agree to rounding
TARGET = 1.5         # generated / hand


def loop_calling(rhs, error_model="python"):
    """An njit loop of ``calls`` rhs evaluations over varying states (same body for both rhs); an rhs
    compiled inline takes the loop's ``error_model`` (the generated one needs "numpy")."""
    @numba.njit(error_model=error_model)
    def loop(states, speeds, inputs, p, out, calls):
        # Views without reference counts, as the time loops pass them (railsim.refcount); Python holds
        # the owners through the call.
        states, inputs, p, out = borrowed(states), borrowed(inputs), borrowed(p), borrowed(out)
        acc = 0.0
        m = states.shape[0]
        for k in range(calls):
            s = k % m
            rhs(0.0, states[s], speeds[s], p, inputs[s], out)
            acc += out[17 + k % 17]   # depends on every call: nothing is optimised away
        return acc
    return loop


def bench_rhs_cost():
    """Generated rhs against the hand-written one in an njit loop (ratio of ns/call)."""
    from railsim.generated.paper import rhs as generated_rhs
    from railsim.parameters import load_parameter_set

    ps = load_parameter_set()
    states, speeds, inputs = random_states(np.random.default_rng(20240), STATES, v_range=(20.0, 80.0))

    progress("checking that the hand rhs and the generated rhs agree (same model)")
    worst = max_relative_difference(ps.values, states, speeds, inputs)
    progress(f"max relative difference {worst:.2e} (allowed {RTOL:g})")
    if not worst <= RTOL:
        raise BenchmarkError(f"hand rhs and generated rhs disagree: max relative difference {worst:.3e} > {RTOL:g};"
                             " they do not compute the same model, no ratio is reported")

    p, P = ps.vector(), parameter_vector(ps.values)
    out = np.empty(34)
    loops = {"generated": (loop_calling(generated_rhs), p), "hand": (loop_calling(hand_rhs), P)}
    progress("compiling both loops (not timed)")
    results = {name: loop(states, speeds, inputs, params, out, 1000) for name, (loop, params) in loops.items()}
    if not np.isclose(results["generated"], results["hand"], rtol=1e-9, atol=0.0):
        raise BenchmarkError(f"loop accumulators differ: {results}")

    best = {name: float("inf") for name in loops}
    for _ in range(REPEATS):          # interleaved, so drifts of the machine hit both alike
        for name, (loop, params) in loops.items():
            best[name] = min(best[name], min(best_of(lambda: loop(states, speeds, inputs, params, out, CALLS), 1)))
    ns = {name: seconds / CALLS * 1e9 for name, seconds in best.items()}
    progress(f"generated {ns['generated']:.1f} ns/call, hand {ns['hand']:.1f} ns/call "
             f"(best of {REPEATS} x {CALLS} calls)")
    ratio = ns["generated"] / ns["hand"]
    note = f"best of {REPEATS} x {CALLS} calls in an njit loop over {STATES} states; rhs agree to {worst:.1e}"
    return [
        Row("rhs cost, generated / hand-written", ratio, "x", "<=", TARGET, note),
        Row("rhs cost, generated", ns["generated"], "ns/call", note=note),
        Row("rhs cost, hand-written", ns["hand"], "ns/call", note=note),
    ]


# rhs on contact tables / rhs on cones: issue 34's 2.5 for the tables' forces at each wheel's own
# contact point (lever arms, contact plane, spin, the yawed contact point); issue 14 had 2.0 for the
# one-point equations before them (1.47 measured on the same machine as the first 2.5 row)
TABLES_TARGET = 2.5


def bench_rhs_on_contact_tables():
    """The paper's car on S1002/UIC60 1:40 contact tables (each wheel's forces at its own contact point,
    the spin terms computed though their coefficients are 0 by default) against the same car on
    cones, both generated, in the same njit loop over the same states (ratio of ns/call)."""
    from railsim.contact.geometry import contact_geometry
    from railsim.contact.tables import from_geometry
    from railsim.generated.paper import rhs as cone_rhs
    from railsim.generated.paper_contact import rhs as table_rhs
    from railsim.parameters import load_parameter_set

    ps = load_parameter_set()
    on_tables = ps.with_contact(from_geometry(contact_geometry(), wheel_load=ps["Q"]))
    states, speeds, inputs = random_states(np.random.default_rng(20241), STATES, v_range=(20.0, 80.0))
    out = np.empty(34)
    loops = {"tables": (loop_calling(table_rhs), on_tables.vector()), "cones": (loop_calling(cone_rhs), ps.vector())}
    progress("compiling both loops (not timed)")
    for loop, params in loops.values():
        loop(states, speeds, inputs, params, out, 1000)
    best = {name: float("inf") for name in loops}
    for _ in range(REPEATS):
        for name, (loop, params) in loops.items():
            best[name] = min(best[name], min(best_of(lambda: loop(states, speeds, inputs, params, out, CALLS), 1)))
    ns = {name: seconds / CALLS * 1e9 for name, seconds in best.items()}
    progress(f"tables {ns['tables']:.1f} ns/call, cones {ns['cones']:.1f} ns/call")
    note = f"best of {REPEATS} x {CALLS} calls in an njit loop over {STATES} states, 601-point tables"
    return [Row("rhs cost, contact tables / cones", ns["tables"] / ns["cones"], "x", "<=", TABLES_TARGET, note),
            Row("rhs cost, contact tables", ns["tables"], "ns/call", note=note)]
