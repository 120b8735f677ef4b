"""Sweeps: 1000 linear points on two local workers; 40 nonlinear points on one and on two.

The overhead is what the wall time costs beyond the points' own compute:
(workers x wall - sum of point compute times) / sum of point compute times,
idle tails included. Worker start-up (spawn, numba cache load) is timed
apart: it is paid once per sweep, not per point.
"""

import tempfile
from pathlib import Path

from .core import Row, progress

LINEAR_POINTS, LINEAR_TARGET_S = 1000, 10.0
NONLINEAR_POINTS, SPEEDUP_TARGET, OVERHEAD_TARGET = 40, 1.7, 5.0


def _run(spec, folder, name, workers):
    from railsim.sweep.store import Store
    from railsim.sweep.run import make_runner, run_sweep, sweep_meta

    with make_runner(workers) as runner, Store.open(Path(folder) / f"{name}.sqlite", sweep_meta(spec)) as store:
        summary = run_sweep(spec, store, runner)
    if summary.computed != spec.grid.size:
        raise RuntimeError(f"{name}: {summary.computed} of {spec.grid.size} points computed")
    return summary


def _overhead(summary):
    return 100 * (summary.workers * summary.seconds - summary.compute_seconds) / summary.compute_seconds


def bench_sweep():
    """1000-point linear sweep; nonlinear sweep speed-up on 2 workers; overhead per point."""
    from railsim.sweep.grid import parse_grid
    from railsim.parameters import load_parameter_set
    from railsim.sweep.run import SweepSpec

    ps = load_parameter_set()
    linear = SweepSpec(ps, parse_grid([f"k_oy=2e5:3e6:{LINEAR_POINTS}"], base=ps), ("linear",))
    nonlinear = SweepSpec(ps, parse_grid([f"k_oy=5e5:1.5e6:{NONLINEAR_POINTS}"], base=ps), ("nonlinear",))
    with tempfile.TemporaryDirectory() as folder:
        lin = _run(linear, folder, "linear", 2)
        lin_total = lin.startup_seconds + lin.seconds
        progress(f"linear: {LINEAR_POINTS} points in {lin.seconds:.2f} s after {lin.startup_seconds:.2f} s start-up")
        one = _run(nonlinear, folder, "one", 1)
        progress(f"nonlinear, 1 worker: {one.seconds:.1f} s ({one.failed} failed)")
        two = _run(nonlinear, folder, "two", 2)
        progress(f"nonlinear, 2 workers: {two.seconds:.1f} s ({two.failed} failed)")
    note = f"k_oy 5e5..1.5e6 N/m, path method, 0.1 mm smoothing; {two.failed} failed points"
    return [
        Row(f"{LINEAR_POINTS}-point linear sweep, 2 workers, start-up included", lin_total, "s", "<",
            LINEAR_TARGET_S, f"start-up {lin.startup_seconds:.2f} s, points {lin.seconds:.2f} s"),
        Row("linear sweep overhead per point (of its compute)", _overhead(lin), "%", "<", OVERHEAD_TARGET,
            f"{1e3 * lin.compute_seconds / LINEAR_POINTS:.2f} ms compute per point"),
        Row(f"{NONLINEAR_POINTS}-point nonlinear sweep, 1 worker / 2 workers time", one.seconds / two.seconds, "x",
            ">=", SPEEDUP_TARGET, note),
        Row("nonlinear sweep overhead per point, 2 workers", _overhead(two), "%", "<", OVERHEAD_TARGET,
            f"{two.compute_seconds / NONLINEAR_POINTS:.2f} s compute per point"),
    ]
