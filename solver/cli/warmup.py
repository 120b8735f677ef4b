"""``railsim warm-up``: compile a vehicle's kernels ahead of its first run."""

import click

from railsim.cli.common import NoResult
from railsim.cli.contact import vehicle_options, vehicle_parameters


@click.command("warm-up")
@click.option("--jobs", "processes", type=click.IntRange(1, 64), default=None,
              help="Processes compiling at once. Default: one per kernel family, at most the machine's cores.")
@vehicle_options
def warm_up(processes, contact, params_file, assignments):
    """Compile the numerical kernels of a vehicle (default: the paper's car), so that no later command
    waits for numba: the time loops (explicit, Rosenbrock, with semi-active dampers) and the shooting
    flow, each in a fresh process, in parallel. With --contact, the vehicle's form on contact tables.
    Kernels already compiled are left as they are; the compiled code is cached until railsim or the
    model changes."""
    from railsim.numba_cache import configure
    from railsim.warmup import JOBS, jobs_for, pending, warm_up as compile_all

    ps = vehicle_parameters(params_file, assignments, contact)
    if configure() is None:  # no writable cache: nothing can be kept for later processes
        click.echo(f"{ps.vehicle}: no compiled-code cache to fill (see the notice above); each run compiles "
                   "what it uses")
        return
    ran = compile_all(ps, processes)
    left = pending(ps, jobs_for(ps.vehicle))
    if left:
        raise NoResult(f"{ps.vehicle}: {', '.join(JOBS[job][0] for job in left)} did not compile (the notice "
                       "above says why); the commands compile them as they are reached")
    done = [JOBS[job][0] for job in jobs_for(ps.vehicle)]
    click.echo(f"{ps.vehicle}: {'compiled' if ran else 'already compiled'}: {'; '.join(done)}")
