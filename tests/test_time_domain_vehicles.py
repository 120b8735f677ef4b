"""The time-domain commands and APIs run every generated vehicle (issue 13, item 4).

The nonlinear critical speed, the Hopf diagram, sweeps and comfort used to refuse every vehicle
but the paper's car; each now runs the vehicle's own kernels (``railsim.kernels``), sized by its
own layout. The physics asserted here is derived from the linear analysis (eigenvalues of the
vehicle's own state matrix), not from the code under test.
"""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import railsim
from railsim.cycles.hopf import hopf_diagram
from railsim.errors import RailsimInputError
from railsim.linear.stability import linear_critical_speed
from railsim.units import KMH

pytestmark = pytest.mark.slow  # the other vehicles in the time domain: their own kernels


@pytest.fixture(scope="module")
def bogie_path():
    """`railsim critical-speed --nonlinear --model bogie --json` (the path method), run once."""
    from click.testing import CliRunner

    from railsim.cli.main import cli

    result = CliRunner().invoke(cli, ["critical-speed", "--nonlinear", "--model", "bogie", "--json"],
                                catch_exceptions=False)
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)


def test_bogie_nonlinear_critical_speed_folds_below_the_linear_one(bogie_path):
    """`critical-speed --nonlinear --model bogie` (path): the bogie's Hopf bifurcation is subcritical,
    so the cycles born at the linear critical speed grow toward lower speeds, unstable, and turn
    stable at a fold: the nonlinear critical speed lies below the linear one (Hopf point and
    linear critical speed agree to the linear search's 0.01 km/h), and runs from the fold's
    cycle hunt 1 km/h above it and die out 1 km/h below it."""
    found = bogie_path
    assert found["found"] and found["parameter_set"] == "bogie"
    linear = linear_critical_speed(railsim.load_parameter_set(vehicle="bogie")).speed_kmh
    assert found["linear_critical_speed_kmh"] == pytest.approx(linear, abs=1e-9)
    assert found["hopf_speeds_kmh"][0] == pytest.approx(linear, abs=0.02)
    assert found["nonlinear_critical_speed_kmh"] < linear - 1.0  # subcritical: a fold well below
    check = found["confirmation"]
    assert check["at_fold"] and check["above"]["hunting"] and not check["below"]["hunting"]


def test_bogie_brute_force_agrees_with_the_path(run_cli, bogie_path):
    """Brute force only steps the speed down from the hunting a simulation settles on (exact flange,
    no cycle solved for): it finds the bogie's hunting dying out where the path's fold is, within
    the 2 km/h the paper's car is held to (tests/test_nonlinear_agreement.py; measured 0.08 km/h),
    below the linear critical speed."""
    result = run_cli("critical-speed", "--nonlinear", "--method", "brute", "--model", "bogie", "--json")
    assert result.exit_code == 0, result.output
    brute = json.loads(result.stdout)
    low, high = brute["bracket_kmh"]
    assert low < brute["nonlinear_critical_speed_kmh"] < high < brute["linear_critical_speed_kmh"]
    assert abs(brute["nonlinear_critical_speed_kmh"] - bogie_path["nonlinear_critical_speed_kmh"]) < 2.0


def test_wheelset_hopf_point_is_its_linear_critical_speed_and_subcritical():
    """The single wheelset's Hopf point is where its hunting pair crosses the imaginary axis: the
    linear critical speed of its own set (~666 km/h), to the continuation's extrapolation (first
    three orbits, 1e-5 m and up: within 0.05 km/h). The first orbits lie below that speed and are
    unstable (a subcritical bifurcation): any stable hunting cycle sets in below the linear
    critical speed. Every orbit is a state of the wheelset's 4 and one wheelset's amplitude."""
    params = railsim.load_parameter_set(vehicle="wheelset")
    linear = linear_critical_speed(params, vmax=1000 / KMH)
    assert 600 < linear.speed_kmh < 700
    diagram = hopf_diagram(params, 600 / KMH, 700 / KMH, max_points=8, seed=False)
    assert diagram.vehicle == "wheelset"
    assert diagram.hopf_speeds[0] * KMH == pytest.approx(linear.speed_kmh, abs=0.02)
    branch = diagram.branches[0].branch
    assert branch.hopf_speed * KMH == pytest.approx(linear.speed_kmh, abs=0.05)
    assert all(orbit.state.shape == (4,) and orbit.amplitudes.shape == (1,) for orbit in branch.orbits)
    assert all(orbit.speed < linear.speed and not orbit.stable for orbit in branch.orbits[1:])


def test_sweep_of_the_wheelset_equals_direct_linear_critical_speeds(run_cli, tmp_path):
    """`sweep --model wheelset` over k_wy (k_wpsi = 1e4 N m/rad: every point below the 600 km/h top of
    the linear search) stores, point by point, what `linear_critical_speed` gives for that set."""
    from railsim.sweep.store import Store

    store = tmp_path / "wheelset.sqlite"
    values = (1e5, 2e5, 5e5)
    result = run_cli("sweep", "--model", "wheelset", "--set", "k_wpsi=1e4", "--param",
                     "k_wy=" + ",".join(f"{v:g}" for v in values), "--quantity", "linear", "--workers", "1",
                     "--store", store)
    assert result.exit_code == 0, result.output
    with Store.read(store) as done:
        rows = done.rows()
    assert len(rows) == len(values)
    for row in rows:
        params = railsim.load_parameter_set(vehicle="wheelset", overrides={"k_wpsi": 1e4, "k_wy": row["params"]["k_wy"]})
        direct = linear_critical_speed(params)
        assert direct.found and row["status"] == "ok"
        assert row["results"]["linear_critical_speed_kmh"] == pytest.approx(direct.speed_kmh, rel=1e-12)


def test_comfort_of_the_two_axle_wagon_reads_its_floor_over_its_wheelsets():
    """The two-axle wagon has a carbody and no controlled dampers: "passive" runs its own suspension.
    Its floor points lie over its wheelsets, at +-a = +-4.5 m (its 9 m wheelbase), and the
    EN 14363 limit is (12 - m/5)/2 for the frame its wheelsets hang from, the carbody with both
    wheelsets: m = 20 + 2 x 1.41 t. At 8 m/s it is below its linear critical speed (~36 km/h):
    the floor moves by the track's excitation alone, far below the UIC 518 limit."""
    params = railsim.load_parameter_set(vehicle="two-axle-wagon")
    assert linear_critical_speed(params).speed > 8.0
    result = railsim.comfort(params, speed=8.0, duration=16.0, settle=2.0)
    assessment = result.assessments["passive"]
    assert result.floor.positions == {"over wheelset 1": 4.5, "centre": 0.0, "over wheelset 2": -4.5}
    assert assessment["uic518_ok"] and 0 < assessment["peak_lateral_acc"] < 2.5
    assert assessment["bogies"]["carbody"]["limit"] == pytest.approx((12 - (20.0 + 2 * 1.41) / 5) / 2)
    with pytest.raises(RailsimInputError, match="vehicle 'two-axle-wagon' has no controlled dampers"):
        railsim.comfort(params, dampers=("skyhook",))


def test_paper_floor_points_stay_over_its_bogies(table1):
    """The paper's standard floor points, now from its wheelsets' positions: over each bogie at +-l."""
    from railsim.ride.response import FloorPoints

    assert FloorPoints.standard(table1).positions == {"over bogie 1": table1["l"], "centre": 0.0,
                                                      "over bogie 2": -table1["l"]}


@pytest.mark.parametrize("name", ["bogie", "wheelset"])
def test_comfort_refuses_a_vehicle_without_a_carbody(run_cli, name):
    """Comfort reads the carbody floor: the bogie and the wheelset have none; refused before any
    run (exit 2), naming the vehicle and those that have a carbody."""
    result = run_cli("comfort", "--model", name, "--duration", "8")
    assert result.exit_code == 2
    assert f"vehicle '{name}' has no carbody" in result.stderr and "two-axle-wagon" in result.stderr
    with pytest.raises(RailsimInputError, match=f"vehicle '{name}' has no carbody"):
        railsim.parameter_sweep(railsim.load_parameter_set(vehicle=name), {"mu": [0.3]}, quantities=("comfort",))


def test_hopf_and_comfort_commands_take_the_model(run_cli, tmp_path):
    """`hopf --model bogie` runs the bogie's linear analysis (no Hopf point between 300 and 310 km/h,
    its linear critical speed named: exit 3, a result not established, not a refused model);
    `comfort --model two-axle-wagon` runs (exit 0)."""
    hopf = run_cli("hopf", "--model", "bogie", "--vmin", "300", "--vmax", "310", "--out", tmp_path / "hopf")
    assert hopf.exit_code == 3 and "linear critical speed is 215.08 km/h" in hopf.stderr
    comfort = run_cli("comfort", "--model", "two-axle-wagon", "--speed", "28", "--duration", "16",
                      "--no-error-check", "--json")
    assert comfort.exit_code == 0, comfort.output
    assert set(json.loads(comfort.stdout)["floor_points"]) == {"over wheelset 1", "centre", "over wheelset 2"}


def test_variational_equations_hold_with_internal_coordinates():
    """With internal first-order coordinates z (the yaw dampers' series stiffness), x = [q, q', z]:
    the shooting flow's monodromy matrix and speed sensitivity equal central differences of the
    flow itself, columns of q, q' and z alike (the variational rows of q are q' = x[N:2N], not
    x[N:]), to the differences' truncation and the flow's tolerance (1e-6 relative)."""
    from railsim.cycles.hopf import VehicleShooting
    from railsim.kernels import kernels
    from railsim.layout import generated

    params = railsim.load_parameter_set(vehicle="paper-yaw-dampers")  # k_yd > 0: the series form
    model = generated(params.vehicle)
    n, n_states = model.N_COORDINATES, model.N_STATES
    if n_states == 2 * n:
        pytest.skip(f"{params.vehicle} has no internal coordinates")
    assert VehicleShooting(params.vector(), 0.17, 0, vehicle=params.vehicle).scale.shape == (n_states + 2,)
    flow, p = kernels(params.vehicle).shooting.flow, params.vector()
    x0 = np.random.default_rng(1).normal(scale=1e-3, size=n_states)

    def end(x, v=50.0, variational=False):
        return flow(x, 0.05, v, p, 1e-11, 1e-14, variational, 0.05, 100_000)

    status, _, _, monodromy, sensitivity, _, _ = end(x0, variational=True)
    assert status == 0
    h = 1e-7
    for k in (0, n - 1, n, 2 * n - 1, *range(2 * n, n_states)):
        step = np.zeros(n_states)
        step[k] = h
        column = (end(x0 + step)[1] - end(x0 - step)[1]) / (2 * h)
        np.testing.assert_allclose(monodromy[:, k], column, rtol=0, atol=1e-6 * max(1.0, np.abs(column).max()))
    speed = (end(x0, 50.0 + 1e-5)[1] - end(x0, 50.0 - 1e-5)[1]) / 2e-5
    np.testing.assert_allclose(sensitivity, speed, rtol=0, atol=1e-6 * np.abs(speed).max())


def test_sweep_warm_up_loads_the_sweeps_vehicles_kernels():
    """In a fresh process, warming a worker on the wheelset's set loads the wheelset's time loop and
    shooting flow (its own kernel instances), and leaves the paper's uncompiled."""
    child = """
from railsim.kernels import kernels, passive_integrator
from railsim.parameters import load_parameter_set
from railsim.sweep.run import warm_worker

warm_worker(load_parameter_set(vehicle="wheelset"))
mine, paper = kernels("wheelset"), kernels("paper")
assert mine.shooting.flow.signatures and passive_integrator("wheelset").integrate.signatures, \
    "the wheelset's kernels not loaded"
assert not paper.shooting.flow.signatures, "the paper's shooting flow was warmed instead"
"""
    root = Path(__file__).resolve().parent.parent
    result = subprocess.run([sys.executable, "-c", child], cwd=root, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr[-2000:]
