"""The Table 1 vehicle's limit cycles: the shooting flow's derivatives, the Hopf point, the
fold (nonlinear critical speed) by path-following against brute force and a ramp."""

import csv
import json
import time

import numpy as np
import pytest

from railsim.cycles.continuation import ContinuationOptions, continue_from_hopf
from railsim.cycles.critical import nonlinear_critical_speed
from railsim.errors import RailsimInputError
from railsim.cycles.hopf import (VehicleShooting, hopf_diagram, hopf_points, hopf_start, mirror_symmetric,
                                 path_parameters)
from railsim import Vehicle
from railsim.time.status import SUCCESS
from railsim.cycles.nonlinear import brute_force, end_state, ramp, settle
from railsim.linear.stability import KMH, linear_critical_speed
from tests.oracles import headline

SMOOTHING = 1e-4  # flange corner rounding for the path [m]


@pytest.fixture(scope="module")
def smoothed(table1):
    return path_parameters(table1, SMOOTHING)


@pytest.fixture(scope="module")
def on_cycle(smoothed):
    """A state on the hunting cycle at 225 km/h (flange contact included) and its period."""
    result, _ = settle(smoothed, 225 / KMH)
    return np.array(list(end_state(result).values())), 0.1725


@pytest.fixture(scope="module")
def diagram(table1):
    """Both Hopf branches and the branch through the simulated hunting cycle, each to its first fold."""
    return hopf_diagram(table1, smoothing=SMOOTHING, stop_at_fold=True)


def _end(x0, period, v, p, variational=False, rtol=1e-11):
    flow = Vehicle.load().kernels.shooting.flow
    status, x_end, _, monodromy, sensitivity, _, _ = flow(x0, period, v, p, rtol, rtol * 1e-3, variational,
                                                          0.05, 1_000_000)
    assert status == SUCCESS
    return x_end, monodromy, sensitivity


def test_monodromy_matches_finite_differences_of_the_flow(smoothed, on_cycle):
    """d x(T)/d x0 and d x(T)/dv from the variational equations against central differences."""
    x0, period = on_cycle
    p, v = smoothed.vector(), 225 / KMH
    _, monodromy, sensitivity = _end(x0, period, v, p, variational=True)
    fd = np.empty_like(monodromy)
    for j in range(x0.size):
        h = 1e-6 * max(1e-3, abs(x0[j]))  # relative step ~1e-6 of each state's size
        e = np.zeros_like(x0)
        e[j] = h
        fd[:, j] = (_end(x0 + e, period, v, p, rtol=1e-13)[0] - _end(x0 - e, period, v, p, rtol=1e-13)[0]) / (2 * h)
    dv = 1e-4
    fd_v = (_end(x0, period, v + dv, p, rtol=1e-13)[0] - _end(x0, period, v - dv, p, rtol=1e-13)[0]) / (2 * dv)
    # Central differences err by h^2 f''' plus their runs' integration error over h, which the
    # adaptive steps make noisy (it grows as h shrinks): the differences run at rtol 1e-13, two
    # decades below the variational flow's 1e-11. 1e-4 of the largest entry covers both; a wrong
    # Jacobian column would be off by O(1).
    assert np.max(np.abs(monodromy - fd)) < 1e-4 * np.max(np.abs(monodromy))
    assert np.max(np.abs(sensitivity - fd_v)) < 1e-4 * np.max(np.abs(sensitivity))


def test_hopf_points_are_the_eigenvalue_critical_speed(table1, diagram):
    """The first Hopf point is the linear critical speed; each branch extrapolates back to its Hopf point."""
    linear = linear_critical_speed(table1).speed
    assert diagram.hopf_speeds[0] == pytest.approx(linear, abs=0.001 / KMH)  # both refined to 1e-4 km/h
    for item in diagram.branches[:2]:
        # The zero-amplitude extrapolation of the first three orbits (10 um and up) lands on the
        # eigenvalue crossing; measured 1.5e-4 km/h off, a missed speed derivative would be km/h off.
        assert item.branch.hopf_speed == pytest.approx(item.start_speed, abs=0.01 / KMH)


def test_every_cycle_has_a_unit_floquet_multiplier(diagram, smoothed):
    """The phase shift along a periodic orbit is neutral: one multiplier is 1 on every cycle, with
    the orbit's rate x'(0) its eigenvector (M x'(0) = x'(T) = x'(0))."""
    folds = np.array([f.orbit.speed for b in diagram.branches for f in b.branch.folds])
    orbits = [o for b in diagram.branches for o in b.branch.orbits]
    near = [min(abs(folds - o.speed)) < 0.001 / KMH for o in orbits]
    errors = [o.trivial_multiplier_error for o, close in zip(orbits, near) if not close]
    assert len(errors) > 30
    # Newton stops at a scaled correction of 1e-5 and the flow at rtol 1e-7: measured up to 5e-5 on
    # the orbits next to the folds' 0.001 km/h; 1e-3 would mean a wrong monodromy.
    assert max(errors) < 1e-4
    # Within 0.001 km/h of a fold a second multiplier is next to 1, and the eigenvalues of the pair
    # split by far more than the monodromy's error (2.5e-4 measured 1e-4 km/h from the fold at
    # 209.2957 km/h): there the eigenvector is the check. The rate x'(0) from the generated rhs.
    closest = min(orbits, key=lambda o: min(abs(folds - o.speed)))
    vehicle, p = Vehicle.load(), smoothed.vector()
    rate = np.zeros_like(closest.state)
    vehicle.module.rhs(0.0, closest.state, closest.speed, p, np.zeros(vehicle.n_inputs), rate)
    _, monodromy, _ = _end(closest.state, closest.period, closest.speed, p, variational=True)
    # Measured 1.6e-6 of |x'(0)| (the orbit closes to 3e-8 of its state); a wrong column of M is O(1) off.
    assert np.linalg.norm(monodromy @ rate - rate) < 1e-4 * np.linalg.norm(rate)


def test_the_half_period_map_gives_the_full_orbit_and_its_monodromy(diagram, smoothed):
    """The lateral model's vector field is odd (the mirror changes the sign of every coordinate), so a
    Hopf branch's cycles are mirror symmetric, x(t + T/2) = -x(t), and the path shoots over half a
    period: x0 -> -x(T/2), whose Jacobian H = -Phi(T/2) gives the orbit's monodromy matrix H^2.
    Checked on a cycle in flange contact against the flow over the whole period (rtol 1e-11)."""
    p = smoothed.vector()
    assert mirror_symmetric(p)
    orbit = max(diagram.branches[1].branch.orbits, key=lambda o: o.amplitude)
    assert orbit.amplitude > 8e-3  # on the flanges
    x_half, half, _ = _end(orbit.state, orbit.period / 2, orbit.speed, p, variational=True)
    x_end, monodromy, _ = _end(orbit.state, orbit.period, orbit.speed, p, variational=True)
    scale = np.max(np.abs(orbit.state))
    # Newton's 1e-5 (scaled) leaves the orbit within about 1e-8 m and its rates' equivalent; measured
    # below; a cycle that were not symmetric would miss by its own size.
    assert np.max(np.abs(x_half + orbit.state)) < 1e-5 * scale
    assert np.max(np.abs(x_end - orbit.state)) < 1e-5 * scale
    # Phi(T) = Phi(T/2 at -x0) Phi(T/2 at x0) = (-Phi(T/2)) (-Phi(T/2)) on the orbit; off it by Newton's
    # tolerance, the product errs by that much times the monodromy's slope. A missing square or sign
    # is O(1) off.
    assert np.max(np.abs(monodromy - half @ half)) < 1e-4 * np.max(np.abs(monodromy))
    multipliers = np.sort(np.abs(np.linalg.eigvals(monodromy)))[::-1]
    np.testing.assert_allclose(np.abs(orbit.multipliers[:4]), multipliers[:4], rtol=1e-3)


def test_an_asymmetric_vehicle_is_not_shot_over_half_periods(table1):
    """Contact tables whose left wheel's radius is 0.1 mm larger throughout make the vector field
    no longer odd: the full period is shot."""
    from railsim.contact.geometry import contact_geometry
    from railsim.contact.tables import TABLE_QUANTITIES, from_geometry

    tables = from_geometry(contact_geometry(), creep=(table1["f11"], table1["f33"]))
    params = table1.with_contact(tables)
    p = params.vector().copy()
    assert mirror_symmetric(p, params.vehicle)
    n, start = tables.w.size, p.size - tables.block().size + 3
    first = start + 2 * n * TABLE_QUANTITIES.index("r_left")
    p[first:first + n] += 1e-4
    assert not mirror_symmetric(p, params.vehicle)


def test_subcritical_hopf_fold_below_the_linear_critical_speed(table1, diagram):
    """Fig. 9: the cycles born at the Hopf points are unstable and fold back below it, stable above the fold."""
    first = diagram.branches[0].branch
    assert not first.orbits[1].stable  # subcritical: the small cycles are unstable
    assert first.orbits[5].speed < first.orbits[0].speed  # ... and exist below the Hopf point
    fold = first.folds[0]
    assert fold.bounds_stable
    linear = linear_critical_speed(table1).speed
    nonlinear = diagram.nonlinear_critical_speed
    # Measured 209.44 km/h with 0.1 mm smoothing (this branch's fold: 209.53), 5.8 km/h below the
    # linear 215.27 km/h.
    assert linear - 8 / KMH < nonlinear < linear - 3 / KMH
    # The fold cycle runs in flange contact (clearance 9.1 mm) on the rear bogie's trailing wheelset.
    assert 8.5e-3 < fold.orbit.amplitude < 9.5e-3


def test_three_methods_agree_on_the_nonlinear_critical_speed(table1, diagram):
    """Path (0.1 mm smoothing), brute force and a 0.02 m/s^2 ramp (exact flange) within 2 km/h."""
    path = diagram.nonlinear_critical_speed
    start = max(diagram.hopf_speeds) + 10 / KMH
    brute = brute_force(table1, start)
    slow = ramp(table1, start, 0.02)
    # Measured: path 209.44, brute 209.36, ramp 208.26 km/h; the ramp lags by the slow passage
    # through the fold (0.7 km/h at this rate). The issue asks for 2 km/h.
    assert abs(brute.speed - path) < 2 / KMH
    assert abs(slow.speed - path) < 2 / KMH
    assert slow.speed < brute.speed  # a finite rate carries the cycle past the fold
    assert brute.bracket[1] - brute.bracket[0] <= 0.1 / KMH + 1e-12


def test_ramp_answer_rises_toward_the_fold_as_the_rate_falls(table1, diagram):
    """The slower the deceleration, the later the collapse lags: the answer rises toward the fold."""
    start = max(diagram.hopf_speeds) + 10 / KMH
    fast, slow = ramp(table1, start, 0.2), ramp(table1, start, 0.05)
    assert fast.speed < slow.speed < diagram.nonlinear_critical_speed + 1 / KMH


def test_orbit_leaving_the_physical_range_ends_the_branch(smoothed):
    """A branch that grows past max_amplitude stops with that outcome and says where."""
    p = smoothed.vector()
    speed = hopf_points(p, 200 / KMH, 230 / KMH)[0]
    x0, period, wheelset = hopf_start(p, speed, 1e-5)
    branch = continue_from_hopf(VehicleShooting(p, period, wheelset), x0, period, speed,
                                ContinuationOptions(speed_range=(190 / KMH, 240 / KMH), max_amplitude=3e-3))
    assert branch.outcome == "amplitude"
    assert "physical range" in branch.message and "km/h" in branch.message
    assert branch.orbits[-1].amplitude > 3e-3


def test_path_method_result(table1):
    """``nonlinear_critical_speed`` by path: the JSON fields the CLI prints."""
    result = nonlinear_critical_speed(table1, "path")
    summary = result.to_dict()
    assert summary["method"] == "path"
    assert summary["nonlinear_critical_speed_kmh"] < summary["linear_critical_speed_kmh"]
    assert summary["flange_smoothing_m"] == pytest.approx(1e-4)
    assert any(f["ends_stable_cycles"] for f in summary["folds"])


# --- command line -------------------------------------------------------------------------


def test_cli_nonlinear_json(run_cli):
    """``critical-speed --nonlinear --json`` carries the speeds and the method; with --min-amplitude 1
    also the lowest speed of sustained cycles of at least 1 mm, here the answer itself: on cones the
    stable cycle at the fold runs on the flanges, some 9 mm (the flange clearance), above 1 mm."""
    result = run_cli("critical-speed", "--nonlinear", "--json", "--min-amplitude", "1")
    assert result.exit_code == 0, result.output
    summary = json.loads(result.stdout)
    assert summary["method"] == "path"
    # The path's answer (0.1 mm smoothing): the fold that ends the second Hopf branch's stable cycles,
    # 209.437 km/h, 0.09 km/h below the first branch's fold (209.528). Brute force on the same model,
    # 120 s runs and a 0.02 km/h bracket (make bench), gives 209.443 km/h. Linear: 215.27 km/h.
    assert summary["nonlinear_critical_speed_kmh"] == pytest.approx(headline.NONLINEAR_PATH, abs=0.03)
    assert summary["linear_critical_speed_kmh"] == pytest.approx(headline.LINEAR_CRITICAL, abs=0.01)
    sustained = summary["sustained_cycles"]
    assert sustained["min_amplitude_mm"] == 1.0 and "on hopf 2" in sustained["what"]
    assert sustained["speed_kmh"] == pytest.approx(summary["nonlinear_critical_speed_kmh"], abs=1e-9)


@pytest.mark.parametrize("args", [("--nonlinear", "--min-amplitude", "0"), ("--nonlinear", "--min-amplitude", "nan"),
                                  ("--min-amplitude", "2")])
def test_cli_min_amplitude_is_checked(run_cli, args):
    """A zero or NaN amplitude, or one asked of the linear critical speed: exit 2 naming the option."""
    result = run_cli("critical-speed", *args)
    assert result.exit_code == 2 and "--min-amplitude" in result.stderr


def test_cli_hopf_writes_diagram(run_cli, tmp_path):
    """``railsim hopf --out DIR``: CSV rows of every orbit, the JSON summary and a PNG figure; with
    --min-amplitude the lowest speed of a stable cycle of that amplitude, the lowest of the CSV's
    stable rows that large (by hand from the rows)."""
    out = tmp_path / "diagram"
    result = run_cli("hopf", "--out", out, "--no-brute", "--rate", "0.2", "--max-points", "25",
                     "--vmin", "200", "--vmax", "240", "--min-amplitude", "5")
    assert result.exit_code == 0, result.output
    assert (out / "hopf.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with open(out / "hopf.csv") as handle:
        rows = list(csv.DictReader(handle))
    assert {"speed_kmh", "amplitude_y1_mm", "period_s", "stable", "method"} <= set(rows[0])
    assert {r["branch"] for r in rows} >= {"hopf 1", "hopf 2"}
    assert any(r["stable"] == "True" for r in rows) and any(r["stable"] == "False" for r in rows)
    summary = json.loads((out / "hopf.json").read_text())
    assert summary["linear_critical_speed_kmh"] == pytest.approx(headline.LINEAR_CRITICAL, abs=0.01)
    assert summary["ramps"][0]["rate"] == 0.2
    large = [float(r["speed_kmh"]) for r in rows if r["method"] == "path" and r["stable"] == "True"
             and float(r["amplitude_mm"]) >= 5]
    folds = [f["speed_kmh"] for f in summary["folds"] if f["ends_stable_cycles"] and f["amplitude_mm"] >= 5]
    assert summary["sustained_cycles"]["speed_kmh"] == pytest.approx(min(large + folds), abs=1e-9)


def test_cli_hopf_unconfirmed_critical_speed_exits_3(run_cli, tmp_path, monkeypatch):
    """The diagram is written, but a critical speed the time runs do not confirm is no answer: exit 3."""
    import railsim.cycles.critical

    def refuted(params, diagram, say):
        raise railsim.cycles.critical.NotFound("a run from the fold still hunts 1 km/h below it")

    monkeypatch.setattr(railsim.cycles.critical, "established_speed", refuted)
    out = tmp_path / "diagram"
    result = run_cli("hopf", "--out", out, "--no-brute", "--max-points", "25", "--vmin", "200", "--vmax", "240")
    assert result.exit_code == 3, result.output
    assert "not established: a run from the fold still hunts" in result.stderr
    assert json.loads((out / "hopf.json").read_text())["nonlinear_critical_speed_kmh"] is None


def test_cli_hopf_no_bifurcation_in_range(run_cli, tmp_path):
    """No Hopf point in the range is a result the method cannot give (exit 3), not bad input; the
    message says how to widen the range, in the command line's flags; no folder written."""
    out = tmp_path / "diagram"
    result = run_cli("hopf", "--out", out, "--no-brute", "--vmin", "100", "--vmax", "150")
    assert result.exit_code == 3, result.output
    assert "no Hopf bifurcation between 100 and 150 km/h" in result.stderr and "widen --vmin/--vmax" in result.stderr
    assert not out.exists()


@pytest.mark.parametrize("args, message", [
    (("--vmin", "230", "--vmax", "220"), "expected vmax > vmin"),
    (("--vmin", "-5"), "--vmin -5"),
    (("--smoothing", "-1e-4"), "flange smoothing -0.1 mm"),
    (("--smoothing", "0.02"), "below the flange clearance"),
    (("--rate", "0"), "--rate 0"),
    (("--smoothing-study", "1e-4,abc"), "--smoothing-study"),
    (("--set", "nosuch=1"), "nosuch"),
])
def test_cli_hopf_bad_input(run_cli, tmp_path, args, message):
    """Bad input: one message naming the value, exit 2, no folder written."""
    out = tmp_path / "diagram"
    result = run_cli("hopf", "--out", out, "--no-brute", *args)
    assert result.exit_code == 2, result.output
    assert message in result.stderr
    assert not out.exists()


def test_cli_hopf_out_in_missing_folder(run_cli, tmp_path):
    result = run_cli("hopf", "--out", tmp_path / "missing" / "diagram")
    assert result.exit_code == 2 and "does not exist" in result.stderr


def test_cli_nonlinear_no_hunting_at_start(run_cli):
    """Brute force started below the linear critical speed: no hunting to follow, so the search
    cannot begin (exit 3); the message says to start higher."""
    result = run_cli("critical-speed", "--nonlinear", "--method", "brute", "--vmax", "180")
    assert result.exit_code == 3
    assert "no hunting at the start speed 180.00 km/h" in result.stderr and "(--vmax)" in result.stderr


def test_cli_nonlinear_range_without_the_fold(run_cli):
    """The range cuts the branches before they fold: no stable cycle, exit 3, and where each branch ended."""
    result = run_cli("critical-speed", "--nonlinear", "--vmin", "212", "--vmax", "230")
    assert result.exit_code == 3
    assert "no stable limit cycle" in result.stderr and "left the speed range 212 to 230 km/h" in result.stderr


# --- where the simulated cycle is taken, the speed ceiling, the ramp's size -----------------


class _Run:
    """Just what ``cycle_start`` reads of a SimulationResult: time [s] and the state [q, q', z]."""

    def __init__(self, time, y4):
        self.time = time
        self.q = np.zeros((time.size, 17))
        self.q[:, 15] = y4  # y_4
        self.qd = np.zeros_like(self.q)
        self.qdd = np.zeros_like(self.q)
        self.internal = np.zeros((time.size, 0))


def test_cycle_start_takes_periodic_runs_only():
    """A sine of period 0.15 s gives that period (crossings interpolated between 2 kHz samples);
    two incommensurate frequencies (both bogies hunting apart) are refused as not periodic."""
    from railsim.cycles.hopf import cycle_start

    t = np.arange(0.0, 2.0, 5e-4)
    _, period, _ = cycle_start(_Run(t, 8e-3 * np.sin(2 * np.pi * t / 0.15 + 0.3)), 3)
    # Linear interpolation of a sine's zero crossing errs by ~(omega dt)^2 / 24 of dt: far below 1e-6 s.
    assert period == pytest.approx(0.15, abs=1e-6)
    beating = 8e-3 * np.sin(2 * np.pi * t / 0.15) + 6e-3 * np.sin(2 * np.pi * t / 0.11)
    with pytest.raises(ValueError, match="not periodic"):
        cycle_start(_Run(t, beating), 3)


def test_cycle_start_interpolates_the_crossing_state():
    """Every coordinate a sine of one period with its own amplitude and phase, sampled at 2 kHz:
    the start is the exact state where y_4 crosses zero upward, and its drift over a period 0; a
    slow creep e t of y_c adds a drift of e T / 1 mm in shooting's norm."""
    from railsim.cycles.hopf import cycle_start

    period, dt = 0.15, 5e-4
    omega = 2 * np.pi / period
    rng = np.random.default_rng(3)
    amplitude, phase = rng.uniform(1e-4, 8e-3, 17), rng.uniform(0, 2 * np.pi, 17)
    t = np.arange(0.0, 1.5, dt)
    run = _Run(t, 0.0)
    run.q = amplitude * np.sin(omega * t[:, None] + phase)
    run.qd = amplitude * omega * np.cos(omega * t[:, None] + phase)
    run.qdd = -omega ** 2 * run.q
    x0, found, drift = cycle_start(run, 3)
    assert found == pytest.approx(period, rel=1e-9)
    # At y_4's crossing the phase of every coordinate k is phase_k - phase_15 (mod 2 pi).
    at = phase - phase[15]
    exact = np.concatenate([amplitude * np.sin(at), amplitude * omega * np.cos(at)])
    exact[15] = 0.0
    # Cubic Hermite errs by at most (omega dt)^4 / 384 of the amplitude: 5e-10; the crossing time
    # (linear in y_4 at an inflection of the sine) by far less.
    scale = np.concatenate([np.full(17, 1.0), np.full(17, omega)])
    np.testing.assert_allclose(x0 / scale, exact / scale, rtol=0, atol=1e-11)
    assert drift < 1e-6
    creep = 2e-4  # [m/s]
    run.q[:, 0] += creep * t
    run.qd[:, 0] += creep
    _, _, drift = cycle_start(run, 3)
    assert drift == pytest.approx(creep * period / 1e-3, rel=1e-4)


def test_vmax_above_600_kmh_is_searched(table1):
    """With conicity 0.018 the centred motion loses stability at 642.4 km/h: a range up to 750 km/h
    finds that Hopf point (it was refused as stable up to 600 km/h)."""
    params = table1.with_values(lam=0.018)
    reference = linear_critical_speed(params, vmax=1000 / KMH).speed  # the eigenvalue scan, to 1000 km/h
    diagram = hopf_diagram(params, vmin=620 / KMH, vmax=750 / KMH, smoothing=SMOOTHING, max_points=3, seed=False)
    assert diagram.hopf_speeds[0] == pytest.approx(reference, abs=0.01 / KMH)  # both refined to <= 0.01 km/h
    assert diagram.linear_critical_speed == pytest.approx(reference, abs=0.01 / KMH)


def test_cli_brute_force_above_the_linear_critical_speed_is_no_answer(run_cli):
    """Above the linear critical speed (642.4 km/h at conicity 0.018) the vehicle must hunt; a brute-force
    "collapse" there (the cycle shrinking toward a supercritical Hopf point) is not reported: exit 3."""
    result = run_cli("critical-speed", "--nonlinear", "--method", "brute", "--set", "lam=0.018", "--vmax", "700",
                     "--step", "20", "--tolerance", "10")
    assert result.exit_code == 3, result.output
    assert "above the linear critical speed 642.41 km/h" in result.stderr


def test_ramp_size_limit_is_the_memory_of_its_samples():
    """The slowest rate allowed: 40 km/h at 100 Hz fills RAMP_MEMORY_LIMIT at the paper car's bytes per sample."""
    from railsim.cycles.nonlinear import RAMP_MEMORY_LIMIT, check_ramp_size, ramp_bytes_per_sample

    start = 225 / KMH
    slowest = (40 / KMH) * 100.0 * ramp_bytes_per_sample() / RAMP_MEMORY_LIMIT  # span / rate * rate_hz * bytes
    assert check_ramp_size(start, 1.01 * slowest) == pytest.approx(185 / KMH)
    with pytest.raises(RailsimInputError, match="give a rate of at least"):
        check_ramp_size(start, 0.99 * slowest)


@pytest.mark.parametrize("command", [("critical-speed", "--nonlinear", "--method", "ramp"), ("hopf", "--no-brute")])
def test_cli_ramp_too_slow_is_refused_up_front(run_cli, tmp_path, command):
    """--rate 1e-9: 40 km/h take 1.11e10 s, 1.11e12 samples at 100 Hz; refused with the size, exit 2,
    before any run (and no folder)."""
    out = tmp_path / "diagram"
    extra = ("--out", out) if command[0] == "hopf" else ()
    began = time.perf_counter()
    result = run_cli(*command, *extra, "--rate", "1e-9")
    assert result.exit_code == 2, result.output
    assert "1.11e+12 samples at 100 Hz" in result.stderr and "TiB" in result.stderr
    assert time.perf_counter() - began < 5  # the eigenvalues only: no settling run, no path
    assert not out.exists()


def test_cli_nonlinear_json_not_found(run_cli):
    """Not established: exit 3 and, with --json, found false, a null speed and the reason."""
    result = run_cli("critical-speed", "--nonlinear", "--vmin", "212", "--vmax", "230", "--json")
    assert result.exit_code == 3
    summary = json.loads(result.stdout)
    assert summary["found"] is False and summary["nonlinear_critical_speed_kmh"] is None
    assert "left the speed range 212 to 230 km/h" in summary["reason"]


def test_the_diagram_plots_itself(diagram, table1):
    """The API's figure: one line per branch at least, the amplitude axis in mm."""
    figure = diagram.plot(flange_clearance=table1["delta_fl"])
    ax = figure.axes[0]
    assert len(ax.lines) >= len(diagram.branches) and "mm" in ax.get_ylabel()
