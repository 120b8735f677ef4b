"""``railsim sweep``: parametric studies into an SQLite store; ``sweep export`` and ``sweep plot``."""

import signal
import sys
from contextlib import ExitStack, contextmanager
from pathlib import Path

import click

from railsim.cli.common import NoResult
from railsim.cli.contact import vehicle_options, vehicle_parameters
from railsim.sweep.grid import MAX_POINTS


def _store_path(path):
    if path is None:
        raise click.UsageError("--store FILE is required: the SQLite file the results go into")
    path = Path(path)
    if not path.parent.is_dir():
        from railsim.errors import RailsimInputError

        raise RailsimInputError(f"--store {path}: folder '{path.parent}' does not exist; create it first")
    return path


class _Terminated(BaseException):
    """SIGTERM arrived during a sweep (raised in the main thread, so that the sweep unwinds)."""

    def __init__(self, signum):
        super().__init__(signum)
        self.signum = signum


@contextmanager
def _stop_on_sigterm():
    """Turn SIGTERM into `_Terminated` while the sweep runs (main thread only)."""
    def handler(signum, frame):
        raise _Terminated(signum)

    try:
        previous = signal.signal(signal.SIGTERM, handler)
    except ValueError:  # not the main thread: leave the signal alone
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


@click.group(invoke_without_command=True)
@click.option("--param", "param_specs", multiple=True, metavar="NAME=START:STOP:COUNT|A,B,C",
              help="A swept parameter (SI units); repeat for a full grid over several. With --contact also "
                   "gauge_mm and flange_back_mm [mm], the profile pair's tables made again at each point.")
@click.option("--log", "log_names", multiple=True, metavar="NAME", help="Space this parameter logarithmically.")
@click.option("--quantity", "quantity_list", default="linear,nonlinear", show_default=True,
              help="Comma list of what to compute at each point: linear, nonlinear, comfort (carbody "
                   "accelerations at 50 m/s on a fixed ERRI-low track).")
@click.option("--method", type=click.Choice(["path", "brute", "ramp"]), default="path", show_default=True,
              help="Method of the nonlinear critical speed.")
@click.option("--store", "store_file", default=None, metavar="FILE", help="SQLite store of the results.")
@click.option("--workers", type=click.IntRange(1, 1024), default=None,
              help="Worker processes (default: all cores; with --scheduler local, the cluster's). "
                   "Not with a scheduler address: that cluster's workers run the sweep.")
@click.option("--scheduler", default=None, metavar="ADDRESS",
              help="A Dask scheduler address (tcp://host:8786), or 'local' for a Dask LocalCluster.")
@click.option("--worker-wait", type=click.FloatRange(min=0, min_open=True), default=60.0, show_default=True,
              metavar="SECONDS", help="With --scheduler: how long to wait for a worker before giving up.")
@click.option("--restart", is_flag=True, help="Discard a store made by another sweep or model and start anew.")
@click.option("--max-points", type=click.IntRange(min=1), default=MAX_POINTS, show_default=True,
              help="Grid points at most: a larger grid is refused, with its size and what it would take.")
@vehicle_options
@click.pass_context
def sweep(ctx, param_specs, log_names, quantity_list, method, store_file, workers, scheduler, worker_wait,
          restart, max_points, params_file, assignments, contact):
    """Compute critical speeds over a grid of parameter values (Figs. 10-13); resumable.

    Several sweeps may run at once on one store: they share its points. Ctrl-C or SIGTERM stops the
    workers and keeps the points stored; the same command resumes.

    Subcommands: ``sweep export STORE`` and ``sweep plot STORE``.
    """
    if ctx.invoked_subcommand is not None:
        return
    from railsim.sweep.grid import parse_grid
    from railsim.sweep.quantities import point_cost
    from railsim.sweep.store import Store
    from railsim.sweep.run import (RunnerFailed, SweepSpec, check_quantities, check_scheduler, make_runner, point_key,
                                   run_sweep, sweep_meta)

    base = vehicle_parameters(params_file, assignments, contact, lambda text: click.echo(text, err=True))
    quantities = tuple(q.strip() for q in quantity_list.split(",") if q.strip())
    check_quantities(quantities, method)  # before the grid: its size is checked with their cost
    grid = parse_grid(param_specs, log_names, base, max_points, point_cost(quantities, method), "--max-points")
    spec = SweepSpec(base, grid, quantities, method)
    path = _store_path(store_file)
    check_scheduler(scheduler, workers if scheduler not in (None, "local") else None, name="--scheduler")
    meta = sweep_meta(spec)
    # Everything about the store is checked before the workers start; a new store is made only
    # once they run (an unreachable scheduler must leave no file behind).
    Store.check(path, meta, restart=restart)
    stored, store = {"count": 0}, None
    try:
        with _stop_on_sigterm(), ExitStack() as stack:
            runner = stack.enter_context(make_runner(workers, scheduler, base, worker_wait))
            store = stack.enter_context(Store.open(path, meta, restart=restart))
            done = store.done_keys()
            stored["count"] = len(done)
            remaining = sum(point_key(grid, values) not in done for _, values in grid.points())
            click.echo(f"sweep of {', '.join(grid.names)}: {grid.size} points, {grid.size - remaining} already "
                       f"in {path}; computing {remaining} ({', '.join(spec.quantities)}"
                       f"{', ' + method if 'nonlinear' in spec.quantities else ''}) on {runner.workers} workers",
                       err=True)

            def advance(computed, total, row):
                stored["count"] += 1
                bar.update(1)

            with click.progressbar(length=remaining, label="points", show_pos=True, show_eta=True,
                                   file=sys.stderr, hidden=not sys.stderr.isatty()) as bar:
                summary = run_sweep(spec, store, runner, progress=advance)
    except RunnerFailed as exc:
        if store is None:  # the workers never came: no store was made
            raise NoResult(f"{exc}; then run the same command again") from None
        raise NoResult(f"{exc}: run the same command again to resume ({_kept(stored, path)})") from None
    except KeyboardInterrupt:
        click.echo(f"railsim: interrupted; workers stopped; {_kept(stored, path)}: run the same command "
                   "again to resume", err=True)
        raise
    except _Terminated as exc:
        click.echo(f"railsim: stopped by {signal.Signals(exc.signum).name}; workers stopped; "
                   f"{_kept(stored, path)}: run the same command again to resume", err=True)
        ctx.exit(128 + exc.signum)
    rate = summary.computed / summary.seconds if summary.seconds > 0 else 0.0
    shared = f", {summary.shared} computed by another sweep on this store" if summary.shared else ""
    click.echo(f"{summary.computed} points computed ({summary.failed} failed), {summary.skipped} skipped{shared}, "
               f"in {summary.seconds:.1f} s on {summary.workers} workers ({rate:.1f} points/s; "
               f"start-up {summary.startup_seconds:.1f} s); store {path}")


def _kept(stored, path):
    count = stored["count"]
    return f"{count} point{'' if count == 1 else 's'} stored in {path}"


@sweep.command("export")
@click.argument("store_file", metavar="STORE")
@click.option("--csv", "csv_file", default=None, help="Write a CSV table, one row per point.")
@click.option("--netcdf", "netcdf_file", default=None,
              help="Write a netCDF file: an xarray Dataset with one dimension per swept parameter.")
def export(store_file, csv_file, netcdf_file):
    """Export a sweep store as CSV and/or netCDF."""
    from railsim.output import check_output_path
    from railsim.sweep.store import Store
    from railsim.sweep.export import export_csv, export_netcdf

    if not (csv_file or netcdf_file):
        raise click.UsageError("give --csv FILE and/or --netcdf FILE")
    # Every output is checked before any is written.
    outputs = [(check_output_path(name, suffixes), write) for name, suffixes, write in
               ((csv_file, (".csv",), export_csv), (netcdf_file, (".nc",), export_netcdf)) if name]
    with Store.read(store_file) as store:
        meta, rows = store.meta, store.rows()
    for path, write in outputs:
        write(meta, rows, path)
        click.echo(f"wrote {path}: {len(rows)} points" if write is export_csv
                   else f"wrote {path}: dimensions {', '.join(meta['parameters'])}")


@sweep.command("plot")
@click.argument("store_file", metavar="STORE")
@click.option("--out", "out_file", required=True, help="Figure file (.png, .pdf or .svg).")
def plot(store_file, out_file):
    """Plot critical speed against the swept parameter(s): curves for one, a map for two."""
    from railsim.output import check_output_path
    from railsim.report.plots import save_figure
    from railsim.sweep.store import Store
    from railsim.sweep.export import sweep_figure

    path = check_output_path(out_file, (".png", ".pdf", ".svg"))
    with Store.read(store_file) as store:
        figure = sweep_figure(store.meta, store.rows())
    save_figure(figure, path)
    click.echo(f"wrote {path}")
