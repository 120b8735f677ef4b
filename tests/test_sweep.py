"""Parametric sweeps: the grid, the engine on a local pool and on Dask, resuming after a kill,
the paper's trends (Figs. 10-13), and bad input through ``railsim sweep``."""

import os
import signal
import subprocess
import sys
import threading
import time

import pytest

from railsim.errors import RailsimInputError
from railsim.sweep.grid import parse_grid
from railsim.sweep.quantities import linear
from railsim.sweep.store import Store
from railsim.sweep.run import SweepSpec, make_runner, run_sweep, sweep_meta

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _sweep(spec, path, workers=2, scheduler=None):
    with make_runner(workers, scheduler) as runner, Store.open(path, sweep_meta(spec)) as store:
        summary = run_sweep(spec, store, runner)
        return summary, store.rows()


def _content(rows):
    """What a sweep computed, without timings: key -> (status, results)."""
    return {r["key"]: (r["status"], r["results"]) for r in rows}


def _same_results(a, b):
    assert a.keys() == b.keys()
    for key in a:
        assert a[key][0] == b[key][0], key
        assert a[key][1].keys() == b[key][1].keys(), key
        for name, value in a[key][1].items():
            other = b[key][1][name]
            # Same code and inputs on another process: equal but for BLAS summation order.
            assert (value is None and other is None) or value == pytest.approx(other, rel=1e-9), (key, name)


# --- the grid ---------------------------------------------------------------------------------


def test_grid_forms(table1):
    grid = parse_grid(["k_oy=200e3:3e6:3", "rho_oy=0,10e3,5e3"], base=table1)
    assert grid.names == ("k_oy", "rho_oy") and grid.shape == (3, 3) and grid.size == 9
    assert grid.values[0] == (200e3, 1.6e6, 3e6)
    assert grid.values[1] == (0.0, 5e3, 10e3)  # a list is sorted
    first = next(grid.points())
    assert first == (0, {"k_oy": 200e3, "rho_oy": 0.0})
    log = parse_grid(["k_oy=1e5:1e7:3"], ["k_oy"], table1)
    assert log.values[0] == pytest.approx((1e5, 1e6, 1e7))  # geometric spacing


@pytest.mark.parametrize("specs, logs, message", [
    (["k_oy=1:2"], (), "three fields"),
    (["k_oy=a:2:3"], (), "'a' is not a number"),
    (["k_oy=1:2:1"], (), "at least 2"),
    (["k_oy=2:1:3"], (), "STOP > START"),
    (["k_oy"], (), "expected NAME=START:STOP:COUNT"),
    (["k_oy=nan,1"], (), "not finite"),
    (["k_oy=0:1e6:3"], ["k_oy"], "log spacing needs START > 0"),
    (["k_oy=1:2:3"], ["rho_oy"], "log rho_oy: not swept"),
    (["k_oy=1:2:3", "k_oy=1,2"], (), "more than once"),
    (["k_oyy=1:2:3"], (), "k_oy"),  # unknown name: the closest names are suggested
    (["m_o=-10,1410"], (), "m_o"),  # a negative mass
])
def test_grid_bad_input(table1, specs, logs, message):
    with pytest.raises(RailsimInputError, match=None) as info:
        parse_grid(specs, logs, table1)
    assert message in str(info.value)


# --- the engine ---------------------------------------------------------------------------------


@pytest.mark.faults
def test_dask_local_cluster_gives_the_local_pool_content(table1, tmp_path):
    """The same sweep on two spawned processes and on a two-worker Dask LocalCluster (loopback)."""
    spec = SweepSpec(table1, parse_grid(["rho_oy=0,2.5e3"], base=table1), ("linear", "nonlinear"))
    local, local_rows = _sweep(spec, tmp_path / "local.sqlite")
    dask, dask_rows = _sweep(spec, tmp_path / "dask.sqlite", scheduler="local")
    assert local.computed == dask.computed == 2 and local.failed == dask.failed == 0
    assert dask.workers == 2
    _same_results(_content(local_rows), _content(dask_rows))


@pytest.mark.faults
def test_killed_sweep_resumes_with_exactly_the_uninterrupted_rows(table1, tmp_path):
    """SIGKILL part-way, then the same command again: every point once, the same results."""
    store = tmp_path / "killed.sqlite"
    command = [sys.executable, "-m", "railsim.cli", "sweep", "--param", "k_oy=4e5:2e6:400", "--quantity", "linear",
               "--workers", "1", "--store", str(store)]
    process = subprocess.Popen(command, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    stored = 0
    while time.monotonic() < deadline and process.poll() is None:
        if store.exists():
            try:
                with Store.read(store) as partial:
                    stored = partial.count()
            except RailsimInputError:
                stored = 0  # not made yet
        if stored > 0:
            break
        time.sleep(0.02)
    assert process.poll() is None, "the sweep ended before it could be killed"
    process.send_signal(signal.SIGKILL)
    process.wait()
    with Store.read(store) as partial:
        interrupted = partial.count()
    assert 0 < interrupted < 400  # killed part-way (tasks of 100 points: 100, 200 or 300 stored)
    subprocess.run(command, cwd=ROOT, check=True, capture_output=True)
    with Store.read(store) as resumed:
        rows = resumed.rows()
    assert len(rows) == 400 and len({r["key"] for r in rows}) == 400  # each point once
    reference = parse_grid(["k_oy=4e5:2e6:400"], base=table1)
    for row, (index, values) in zip(rows, reference.points()):
        assert row["index"] == index and row["params"] == values
    for row in rows[::40]:  # against the linear critical speed computed here, uninterrupted
        expected = linear(table1.with_values(**row["params"]), "path")["linear_critical_speed_kmh"]
        assert row["results"]["linear_critical_speed_kmh"] == pytest.approx(expected, rel=1e-9)


@pytest.mark.faults
def test_sweep_survives_a_killed_dask_worker(table1, tmp_path):
    """A Dask worker killed mid-sweep: its tasks are rerun elsewhere and the sweep completes."""
    from distributed import Client, LocalCluster

    spec = SweepSpec(table1, parse_grid(["rho_oy=0,1e3,2e3,3e3"], base=table1), ("linear", "nonlinear"))
    path = tmp_path / "dask.sqlite"
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        outcome = {}

        def work():
            outcome["summary"], outcome["rows"] = _sweep(spec, path, scheduler=cluster.scheduler_address)

        thread = threading.Thread(target=work)
        thread.start()
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and not (path.exists() and _count(path) >= 1):
            time.sleep(0.05)
        victim = next(iter(client.run(os.getpid).values()))
        os.kill(victim, signal.SIGKILL)
        thread.join(timeout=300)
    assert not thread.is_alive()
    assert outcome["summary"].computed == 4 and len(outcome["rows"]) == 4
    assert all(r["status"] == "ok" for r in outcome["rows"])


def _count(path):
    try:
        with Store.read(path) as store:
            return store.count()
    except RailsimInputError:
        return 0


# --- the paper's trends (Figs. 10-13) ------------------------------------------------------------


@pytest.fixture(scope="module")
def studies(table1, tmp_path_factory):
    """rho_oy and k_oy studies, both critical speeds, on two local workers."""
    folder = tmp_path_factory.mktemp("studies")
    found = {}
    for name, spec in (("rho_oy", "rho_oy=0,5e3"), ("k_oy", "k_oy=5e5,8.85e5,3e6")):
        sweep = SweepSpec(table1, parse_grid([spec], base=table1), ("linear", "nonlinear"))
        _, rows = _sweep(sweep, folder / f"{name}.sqlite")
        found[name] = [r["results"] for r in rows]
    return found


def test_critical_speed_rises_with_primary_lateral_damping(studies):
    """Fig. 11: damping the wheelset's lateral motion against the bogie raises both critical speeds
    (measured 215.3 -> 227.6 km/h linear, 209.5 -> 217.4 km/h nonlinear for rho_oy 0 -> 5 kN s/m)."""
    low, high = studies["rho_oy"]
    assert high["linear_critical_speed_kmh"] > low["linear_critical_speed_kmh"] + 5
    assert high["nonlinear_critical_speed_kmh"] > low["nonlinear_critical_speed_kmh"] + 5


def test_gap_between_linear_and_nonlinear_against_primary_lateral_stiffness(studies):
    """The paper (Fig. 10) sees the two critical speeds approach as k_oy grows. This model says the
    opposite: the gap widens from 2.9 km/h at 500 kN/m to 5.7 at 885 kN/m and to about 89 km/h at
    3 MN/m, where a flange-contact cycle holds down to 191.6 km/h while the centred motion is stable
    up to 280.5 km/h (brute force agrees: 190.0 km/h). Recorded here; the issue's note explains."""
    gap = [r["linear_critical_speed_kmh"] - r["nonlinear_critical_speed_kmh"] for r in studies["k_oy"]]
    assert gap[0] == pytest.approx(2.86, abs=0.3)
    assert gap[1] == pytest.approx(5.74, abs=0.3)
    assert gap[2] == pytest.approx(88.9, abs=2.0)
    assert gap[0] < gap[1] < gap[2]


# --- the command line -------------------------------------------------------------------------


def test_cli_sweep_export_and_plot(run_cli, tmp_path):
    store = tmp_path / "s.sqlite"
    result = run_cli("sweep", "--param", "k_oy=5e5:1.5e6:3", "--quantity", "linear", "--workers", "1",
                     "--store", store)
    assert result.exit_code == 0, result.output
    assert "3 points computed (0 failed)" in result.stdout
    again = run_cli("sweep", "--param", "k_oy=5e5:1.5e6:3", "--quantity", "linear", "--workers", "1",
                    "--store", store)
    assert "0 points computed (0 failed), 3 skipped" in again.stdout  # resumed: nothing to do
    exported = run_cli("sweep", "export", store, "--csv", tmp_path / "s.csv", "--netcdf", tmp_path / "s.nc")
    assert exported.exit_code == 0, exported.output
    lines = (tmp_path / "s.csv").read_text().splitlines()
    assert len(lines) == 4 and "linear_critical_speed_kmh" in lines[0]
    plotted = run_cli("sweep", "plot", store, "--out", tmp_path / "s.png")
    assert plotted.exit_code == 0, plotted.output
    assert (tmp_path / "s.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_cli_sweep_refuses_a_store_of_another_base(run_cli, tmp_path):
    store = tmp_path / "s.sqlite"
    args = ("sweep", "--param", "k_oy=5e5,1e6", "--quantity", "linear", "--workers", "1", "--store", store)
    assert run_cli(*args).exit_code == 0
    before = store.read_bytes()
    refused = run_cli(*args, "--set", "rho_cy=30e3")
    assert refused.exit_code == 2 and "--restart" in refused.stderr
    assert store.read_bytes() == before  # untouched
    restarted = run_cli(*args, "--set", "rho_cy=30e3", "--restart")
    assert restarted.exit_code == 0 and "2 points computed" in restarted.stdout


@pytest.mark.parametrize("args, message", [
    (("--param", "k_oy=1:2"), "three fields"),
    (("--param", "nosuch=1:2:3"), "nosuch"),
    (("--param", "k_oy=1e5,2e5", "--quantity", "magic"), "--quantity magic"),
    (("--param", "k_oy=1e5,2e5", "--scheduler", "tcp://127.0.0.1:9"), "cannot reach a Dask scheduler"),
])
def test_cli_sweep_bad_input(run_cli, tmp_path, args, message):
    """One message, exit 2, and no store file made."""
    store = tmp_path / "s.sqlite"
    result = run_cli("sweep", *args, "--store", store)
    assert result.exit_code == 2, result.output
    assert message in result.stderr
    assert not store.exists()


def test_cli_sweep_store_in_missing_folder(run_cli, tmp_path):
    result = run_cli("sweep", "--param", "k_oy=1e5,2e5", "--store", tmp_path / "no" / "s.sqlite")
    assert result.exit_code == 2 and "does not exist" in result.stderr


def test_cli_grid_errors_speak_of_flags(run_cli, tmp_path):
    """The library names a grid axis; the command line shows it as the --param and --log it came from."""
    result = run_cli("sweep", "--param", "k_oy=a:2:3", "--store", tmp_path / "s.sqlite")
    assert result.exit_code == 2 and "--param k_oy=a:2:3: 'a' is not a number" in result.stderr
    result = run_cli("sweep", "--param", "k_oy=1e5:1e6:3", "--log", "rho_oy", "--store", tmp_path / "s.sqlite")
    assert result.exit_code == 2 and "--log rho_oy: not swept; add --param rho_oy=START:STOP:COUNT" in result.stderr
    assert not (tmp_path / "s.sqlite").exists()
