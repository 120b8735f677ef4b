"""Issue 29: speed ranges that cut the answer, the search and sweep arguments, runaway work.

Reference numbers of the paper's car (Table 1, tests/test_hopf.py): linear critical speed 215.27 km/h
(Hopf points 215.27 and 215.39 km/h); the path's nonlinear critical speed over the full range is
209.44 km/h, the fold on hopf 2, whose branch runs down to 209.30 km/h first; brute force 209.36 km/h.
"""

import json
import time

import numpy as np
import pytest

import railsim
from railsim.cycles.critical import NotFound, nonlinear_critical_speed
from railsim.cycles.hopf import hopf_diagram
from railsim.errors import RailsimInputError
from railsim.linear.matrices import linearize
from railsim.linear.stability import linear_critical_speed, modes
from railsim.sweep.grid import make_grid, parse_axis, parse_grid
from railsim.units import KMH
from tests.oracles import headline

FULL_RANGE_ANSWER = headline.NONLINEAR_PATH  # [km/h], the path's answer over its default range
LINEAR = headline.LINEAR_CRITICAL  # [km/h]


def _refused(call, argument, *words):
    """``call()`` raises RailsimInputError naming ``argument``, with every one of ``words``."""
    with pytest.raises(RailsimInputError) as caught:
        call()
    assert caught.value.argument == argument, str(caught.value)
    for word in words:
        assert word in str(caught.value)
    return str(caught.value)


# --- case 3: --linear and --nonlinear together -------------------------------------------------


@pytest.mark.parametrize("flags", [("--linear", "--nonlinear"), ("--nonlinear", "--linear")])
def test_linear_and_nonlinear_together_are_refused(run_cli, flags):
    """Today the later flag wins silently; both at once is a contradiction: exit 2, both named."""
    result = run_cli("critical-speed", *flags)
    assert result.exit_code == 2, result.output
    assert "--linear" in result.stderr and "--nonlinear" in result.stderr
    assert result.stdout == ""


# --- case 4: a speed range that cuts the answer --------------------------------------------------


@pytest.mark.slow
def test_the_path_refuses_an_answer_a_branch_leaving_the_range_may_have_cut(table1):
    """vmin 209.5 km/h lies above the full range's answer (209.44): hopf 2 leaves the range at its
    bottom (209.49 km/h) before its fold, and the fold of hopf 1 (209.53) is not the lowest stable
    cycle. Today 209.53 km/h is the answer; it must not be found, with the advice to widen."""
    with pytest.raises(NotFound) as caught:
        nonlinear_critical_speed(table1, vmin=209.5 / KMH, vmax=240 / KMH)
    message = str(caught.value)
    assert "left the speed range" in message and "widen the speed range (vmin, vmax)" in message


def test_a_cut_path_answer_is_json_found_false_exit_3(run_cli):
    """The same on the command line: exit 3 and, with --json, found false with the reason in CLI terms."""
    result = run_cli("critical-speed", "--nonlinear", "--vmin", 209.5, "--vmax", 240, "--json")
    assert result.exit_code == 3, result.output
    summary = json.loads(result.stdout)
    assert summary["found"] is False and summary["nonlinear_critical_speed_kmh"] is None
    assert "widen --vmin/--vmax" in summary["reason"]


def test_brute_force_answers_only_inside_the_range(table1):
    """vmin 212 km/h lies above brute force's own answer (209.36 km/h): today it answers 209.36,
    below vmin; the hunting does not die out inside the range, so nothing is found there."""
    with pytest.raises(NotFound) as caught:
        nonlinear_critical_speed(table1, "brute", vmin=212 / KMH)
    assert "212" in str(caught.value) and "widen the speed range (vmin, vmax)" in str(caught.value)


def test_a_range_above_the_linear_critical_speed_is_refused_before_any_run(table1):
    """vmin 216 km/h lies above the linear critical speed (215.27): the centred motion is already
    unstable at vmin, so the lowest stable cycle lies below the range. Today the ramp answers about
    209 km/h (below vmin, exit 0) after a 40 km/h ramp; now no run starts."""
    began = time.perf_counter()
    with pytest.raises(NotFound) as caught:
        nonlinear_critical_speed(table1, "ramp", vmin=216 / KMH)
    assert f"{LINEAR:.2f}" in str(caught.value) and "widen the speed range" in str(caught.value)
    assert time.perf_counter() - began < 3  # eigenvalues only


def test_an_answer_outside_the_range_is_not_found():
    """The last check of every method: an answer below vmin or above vmax is not found (as a fold
    located past the range's edge, or a brute-force completion from a lower cycle, can give)."""
    from railsim.cycles.critical import check_in_range

    assert check_in_range(58.0, 50.0, 60.0, "path") == 58.0
    for speed in (49.9, 60.1):
        with pytest.raises(NotFound, match="outside the speed range 180 to 216 km/h"):
            check_in_range(speed, 50.0, 60.0, "path")
    assert check_in_range(40.0, None, None, "brute") == 40.0


# --- case 5 and 7: the linear analyses' arguments -----------------------------------------------


def test_a_parameter_set_that_is_not_one_is_named(table1):
    _refused(lambda: linear_critical_speed("table1"), "params", "'table1'",
             "expected a ParameterSet (railsim.load_parameter_set())")


@pytest.mark.parametrize("call, argument", [
    (lambda p: linear_critical_speed(p, vmin="5"), "vmin"),
    (lambda p: linear_critical_speed(p, vmax=None), "vmax"),
    (lambda p: linear_critical_speed(p, step=-1), "step"),  # today: found False with an unstable mode
    (lambda p: linear_critical_speed(p, step=0), "step"),  # today: ZeroDivisionError
    (lambda p: linear_critical_speed(p, tolerance=0), "tolerance"),
    (lambda p: linear_critical_speed(p, tolerance=1e-13), "tolerance"),  # below what the eigenvalues resolve
    (lambda p: modes(p, "100"), "speed"),
    (lambda p: modes("table1", 50.0), "params"),
    (lambda p: linearize(p, None), "speed"),
    (lambda p: linearize(None, 50.0), "params"),
    (lambda p: railsim.root_locus(p, ["a", "b"]), "speeds"),
    (lambda p: railsim.root_locus(p, [10.0, "b"]), "speeds"),
    (lambda p: railsim.root_locus(p, [10.0, -3.0]), "speeds"),
    (lambda p: railsim.root_locus(42, [10.0, 20.0]), "params"),
])
def test_the_linear_analyses_refuse_wrong_arguments_by_name(table1, call, argument):
    _refused(lambda: call(table1), argument)


def test_a_linear_search_too_fine_to_run_is_refused_with_its_size(table1):
    """step 1e-9 m/s over 5-600 km/h: 1.65e11 eigenvalue problems (today it asks for 1.2 TiB for the
    speeds alone); refused at once, with the count and the coarsest step that fits."""
    began = time.perf_counter()
    message = _refused(lambda: linear_critical_speed(table1, step=1e-9), "step", "1.65e+11 speeds")
    assert "give a step of at least" in message
    assert time.perf_counter() - began < 1


# --- case 7 and 8: the nonlinear searches' arguments --------------------------------------------


@pytest.mark.parametrize("kwargs, argument", [
    ({"method": "zzz"}, "method"),
    ({"method": None}, "method"),
    ({"vmin": "5"}, "vmin"),
    ({"vmax": float("nan")}, "vmax"),
    ({"vmin": 60.0, "vmax": 50.0}, "vmax"),
    ({"smoothing": "a"}, "smoothing"),
    ({"smoothing": -1e-4}, "smoothing"),
    ({"method": "ramp", "rates": 0.02}, "rates"),
    ({"method": "ramp", "rates": ("a",)}, "rates"),
    ({"method": "ramp", "rates": ()}, "rates"),
    ({"method": "brute", "step": 0}, "step"),
    ({"method": "brute", "tolerance": -1.0}, "tolerance"),
    ({"progress": 5}, "progress"),
])
def test_the_nonlinear_search_refuses_wrong_arguments_by_name(table1, kwargs, argument):
    _refused(lambda: nonlinear_critical_speed(table1, **kwargs), argument)
    if "method" not in kwargs:  # the path's own arguments, to the diagram as well
        _refused(lambda: hopf_diagram(table1, **kwargs), argument)


def test_the_nonlinear_search_refuses_a_parameter_set_that_is_not_one():
    _refused(lambda: nonlinear_critical_speed("table1"), "params", "expected a ParameterSet")
    _refused(lambda: hopf_diagram({"k_oy": 1e6}), "params", "expected a ParameterSet")


@pytest.mark.parametrize("kwargs, argument", [
    ({"max_points": 0}, "max_points"), ({"max_points": 2.5}, "max_points"), ({"max_points": "400"}, "max_points"),
    ({"seed": "yes"}, "seed"), ({"stop_at_fold": None}, "stop_at_fold"),
])
def test_the_diagram_refuses_a_wrong_budget_or_switch(table1, kwargs, argument):
    _refused(lambda: hopf_diagram(table1, **kwargs), argument)


def test_brute_force_too_fine_to_run_is_refused_with_its_size(table1):
    """step 1e-9 km/h: the descent from 225.4 km/h down to its floor at half that takes up to
    1.13e11 runs of 30 s (today it runs silently for ever); refused before the first run."""
    began = time.perf_counter()
    message = _refused(lambda: nonlinear_critical_speed(table1, "brute", step=1e-9 / KMH), "step",
                       "1.13e+11 runs")
    assert "give a step of at least" in message
    assert time.perf_counter() - began < 3


def test_a_brute_force_bracket_too_fine_to_reach_is_refused(table1):
    """tolerance 1e-12 km/h from a 1 km/h step: 40 bisections, below what a float's speed resolves
    past 2^-30 of a step; refused before the first run."""
    _refused(lambda: nonlinear_critical_speed(table1, "brute", tolerance=1e-12 / KMH), "tolerance", "bisections")


def test_cli_brute_force_too_fine_is_refused(run_cli):
    result = run_cli("critical-speed", "--nonlinear", "--method", "brute", "--step", "1e-9")
    assert result.exit_code == 2, result.output
    assert "--step" in result.stderr and "runs" in result.stderr


# --- case 6: exit 3 with --json prints the document ----------------------------------------------


def test_cli_no_hopf_point_in_the_range_prints_json_found_false(run_cli):
    """--vmax 212: no Hopf point in the range (exit 3); today nothing is printed with --json."""
    result = run_cli("critical-speed", "--nonlinear", "--vmax", 212, "--json")
    assert result.exit_code == 3, result.output
    summary = json.loads(result.stdout)
    assert summary["found"] is False and summary["nonlinear_critical_speed_kmh"] is None
    assert "no Hopf bifurcation" in summary["reason"] and "widen --vmin/--vmax" in summary["reason"]


def test_cli_linear_not_found_prints_json_with_the_reason(run_cli):
    """--vmin 220 lies above the crossing (215.27 km/h): exit 3, found false and the reason, as for --nonlinear."""
    result = run_cli("critical-speed", "--linear", "--vmin", 220, "--json")
    assert result.exit_code == 3, result.output
    summary = json.loads(result.stdout)
    assert summary["found"] is False and summary["linear_critical_speed_kmh"] is None
    assert "already unstable at 220 km/h" in summary["reason"] and "lower --vmin" in summary["reason"]


# --- case 7 and 8: the sweep's arguments and size -----------------------------------------------


@pytest.mark.parametrize("kwargs, argument", [
    ({"params": "table1"}, "params"),
    ({"grid": []}, "grid"),
    ({"grid": {"k_oy": ["a", "b"]}}, "grid"),
    ({"grid": {5: [1.0, 2.0]}}, "grid"),
    ({"grid": {"nosuch": [1.0, 2.0]}}, "grid"),
    ({"quantities": "linear"}, "quantities"),
    ({"quantities": ("zzz",)}, "quantities"),
    ({"method": "zzz"}, "method"),
    ({"log": "k_oy"}, "log"),
    ({"log": (5,)}, "log"),
    ({"workers": -1}, "workers"),
    ({"workers": "2"}, "workers"),
    ({"workers": True}, "workers"),
    ({"scheduler": 5}, "scheduler"),
    ({"store": 5}, "store"),
    ({"restart": "yes"}, "restart"),
    ({"progress": 5}, "progress"),
    ({"max_points": 0}, "max_points"),
    ({"max_points": 10}, "grid"),  # the grid's 20 points are more
])
def test_the_sweep_refuses_wrong_arguments_by_name(table1, kwargs, argument):
    """Before any worker starts."""
    arguments = {"params": table1, "grid": {"k_oy": np.linspace(2e5, 3e6, 20)}, **kwargs}
    _refused(lambda: railsim.parameter_sweep(arguments.pop("params"), arguments.pop("grid"), **arguments),
             argument)


def test_a_grid_too_large_to_sweep_is_refused_with_its_size(table1):
    """4000 x 4000 values: 16 million points (about 18 h on 2 workers at the linear quantity's 5 ms,
    weeks at the nonlinear's seconds): refused before any value is checked; allowed explicitly."""
    from railsim.sweep.grid import MAX_POINTS

    specs = ["k_oy=2e5:3e6:4000", "k_ox=1e5:1e7:4000"]
    began = time.perf_counter()
    message = _refused(lambda: parse_grid(specs, base=table1), "grid", "16,000,000 points", f"{MAX_POINTS:,}")
    assert "max_points" in message and time.perf_counter() - began < 1
    assert parse_grid(specs, max_points=16_000_000).size == 16_000_000


def test_an_axis_too_long_to_make_is_refused_before_its_values_are(table1):
    """COUNT 1e12 would need 8 TB for the values alone (today numpy's MemoryError)."""
    _refused(lambda: parse_axis("k_oy=2e5:3e6:1000000000000"), "grid", "1000000000000 values")
    _refused(lambda: make_grid({"k_oy": tuple(np.linspace(2e5, 3e6, 20))}, max_points=10), "grid", "20 points")


def test_cli_sweep_max_points(run_cli, tmp_path):
    """--max-points bounds the grid (exit 2, no store made) and names itself as the way to allow more."""
    store = tmp_path / "s.sqlite"
    result = run_cli("sweep", "--param", "k_oy=2e5:3e6:5", "--param", "k_ox=1e5:1e7:4", "--quantity", "linear",
                     "--max-points", 10, "--store", store)
    assert result.exit_code == 2, result.output
    assert "20 points" in result.stderr and "--max-points" in result.stderr
    assert not store.exists()

