"""Compile a vehicle's kernels before their first use: each family in a process of its own, from scratch.

numba compiles a kernel at its first call and ``railsim.numba_cache`` keeps the machine code. A
kernel compiled in a process that loaded its callees from that cache is not the same code as one
compiled with them (the callees' loaded machine code is linked, not optimised with the caller), and
its results differ in the last bits (4.7e-16 m in a wheelset's displacement after 3 s of the paper's
car at 200 km/h, from a cache holding the right-hand side alone): a run's answer would depend on
what ran before it since the install. So the big kernels compile here in a fresh process each (a
*job*), with the cache's loading switched off, every callee compiled with them, always in the same
way; the jobs run in parallel, and a marker per job and vehicle in the cache's folder records each
as done.

`ensure_compiled` runs the jobs a computation needs that are not done, after one line on stderr
saying what compiles and about how long it takes; ``railsim warm-up`` (`warm_up`) runs them all.
What else takes seconds to compile in a command's own process says so too (`announce_compiles`).
Where there is no writable cache (``railsim.numba_cache``), or inside a job, no job runs: the
kernels compile in the process that calls them, as they are reached.
"""

import os
import pickle
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from numba.core import event

import railsim.numba_cache as numba_cache
from railsim.layout import DEFAULT_VEHICLE, cache_name, generated

IN_JOB = "RAILSIM_WARMUP_JOB"  # set in a job's process: no jobs of its own
_said = {"notice": False}  # a compile notice printed in this process: no second one

# What each job compiles, and its compile time [s] for the paper's car, one job at a time on the 2-core
# machine (the notice's estimate, scaled by the model's size).
JOBS = {
    "linear": ("the linear model", 2.0),
    "time": ("the time loop (dopri5, dop853)", 16.0),
    "stiff": ("the implicit time loops (bdf, rosenbrock)", 30.0),
    "shooting": ("the shooting flow and its variational equations", 12.0),
    "dampers": ("the time loop with semi-active dampers", 18.0),
}


CYCLE_JOBS = ("linear", "time", "shooting")  # what limit cycles and the sweep need: their runs check the path


def jobs_for(vehicle):
    """The jobs that apply to ``vehicle`` (a generated model's name): all but ``dampers`` on a vehicle
    without controlled dampers."""
    from railsim.inputs.damper_laws import has_controlled_dampers

    return tuple(job for job in JOBS if job != "dampers" or has_controlled_dampers(vehicle))


def _marker(vehicle, job):
    """The file saying ``job`` compiled for ``vehicle``, in the folder of its kernels."""
    return Path(numba_cache.folder_for(vehicle)) / "warm" / f"{cache_name(vehicle)}.{job}"


def pending(params, jobs):
    """The jobs of ``jobs`` not yet compiled for ``params``'s vehicle into the cache (all of them
    when there is no cache folder)."""
    if numba_cache.configure() is None:
        return list(jobs)
    return [job for job in jobs if not _marker(params.vehicle, job).exists()]


def estimate(vehicle, jobs, processes):
    """Rough wall time [s] of ``jobs`` for ``vehicle`` on ``processes`` processes: the paper car's
    measured times (``JOBS``) scaled by the size of the vehicle's generated module."""
    def size_of(name):
        return Path(generated(name).__file__).stat().st_size

    size = size_of(vehicle) / size_of(DEFAULT_VEHICLE)
    seconds = sorted((JOBS[job][1] * max(0.3, size) for job in jobs), reverse=True)
    # longest first, each to the least loaded process
    loads = [0.0] * max(1, processes)
    for s in seconds:
        loads[loads.index(min(loads))] += s
    return max(loads)


def ensure_compiled(params, jobs, processes=None, notice=None):
    """Compile the kernels ``jobs`` (keys of ``JOBS``) of ``params``'s vehicle if they are not cached.

    Parameters
    ----------
    params : ParameterSet
        The set the computation runs (its vehicle, its form, its contact tables' shapes).
    jobs : sequence of str
        Jobs that do not apply to the vehicle (`jobs_for`) are left out.
    processes : int, optional
        Jobs at once; default: one per job, at most the machine's cores.
    notice : callable, optional
        Called with the one-line notice before compiling; default: printed on stderr.

    Returns
    -------
    list of str
        The jobs that ran (empty when all were cached, or when the kernels compile in this process).
    """
    applicable = jobs_for(params.vehicle)
    jobs = [job for job in jobs if job in applicable]
    if os.environ.get(IN_JOB) or numba_cache.configure() is None:
        return []
    todo = pending(params, jobs)
    if not todo:
        return []
    processes = min(len(todo), processes or os.cpu_count() or 1)
    what = ", ".join(JOBS[job][0] for job in todo)
    message = (f"railsim: compiling {what} for {params.vehicle}, in {processes} process"
               f"{'es' if processes > 1 else ''} (first use since the install or an edit: about "
               f"{estimate(params.vehicle, todo, processes):.0f} s; cached afterwards)")
    (notice or (lambda text: print(text, file=sys.stderr, flush=True)))(message)
    _said["notice"] = True
    _run(params, todo, processes)
    return todo


def warm_up(params, processes=None, notice=None):
    """Compile every kernel of ``params``'s vehicle that applies to it ahead of use (`ensure_compiled`
    of all of `jobs_for`); returns the jobs that ran."""
    return ensure_compiled(params, jobs_for(params.vehicle), processes, notice)


def _run(params, jobs, processes):
    """Each job in a fresh interpreter (``python -m railsim.warmup JOB``, the parameter set pickled on its
    stdin: nothing compiled is inherited, and the caller's script is not run again, as a spawned
    multiprocessing child would), ``processes`` at once."""
    payload = pickle.dumps(params)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(path for path in sys.path if path)}
    waiting, running, failed = list(jobs), [], []
    try:
        while waiting or running:
            while waiting and len(running) < processes:
                job = waiting.pop(0)
                errors = tempfile.TemporaryFile()
                process = subprocess.Popen([sys.executable, "-m", "railsim.warmup", job], stdin=subprocess.PIPE,
                                           stdout=subprocess.DEVNULL, stderr=errors, env=env)
                process.stdin.write(payload)
                process.stdin.close()
                running.append((job, process, errors))
            time.sleep(0.05)
            for entry in [entry for entry in running if entry[1].poll() is not None]:
                running.remove(entry)
                job, process, errors = entry
                if process.returncode != 0:
                    errors.seek(0)
                    lines = errors.read().decode(errors="replace").strip().splitlines()
                    failed.append(f"{job}: {lines[-1] if lines else f'exit status {process.returncode}'}")
                errors.close()
    finally:
        for _, process, _ in running:  # interrupted: stop the rest
            process.kill()
            process.wait()
    if failed:  # what did not compile ahead compiles where it is called
        print(f"railsim: notice: compiling ahead failed ({'; '.join(failed)}); the kernels compile as they are "
              "reached", file=sys.stderr, flush=True)


def run_job(params, job):
    """Compile job ``job`` for ``params`` in this process, from scratch, and mark it done; its seconds.

    Runs in the job's own process (`ensure_compiled`): the numba cache is written, never read, so
    that every function the job's kernels call compiles with them.
    """
    os.environ[IN_JOB] = "1"
    from numba.core import caching

    caching.Cache.load_overload = lambda self, *args, **kwargs: None
    start = time.perf_counter()
    exercise(params, job)
    seconds = time.perf_counter() - start
    marker = _marker(params.vehicle, job)
    marker.parent.mkdir(parents=True, exist_ok=True)
    marker.write_text(f"{seconds:.1f}\n")
    return seconds


def _simulate(params, method, damper=None):
    from railsim.time.simulate import SimulationOptions, simulate

    options = SimulationOptions(speed=50.0, duration=0.01, method=method, initial={"y_1": 1e-4})  # every vehicle's
    simulate(params, options, damper=damper)


def _shooting(params):
    from railsim.kernels import kernels
    from railsim.time.simulate import SimulationOptions

    x0 = SimulationOptions(speed=50.0, duration=0.01, initial={"y_1": 1e-4}).initial_state(params.vehicle)
    shooting = kernels(params.vehicle).shooting
    x0, p = shooting.check_flow_arguments(x0, params.vector())
    shooting.flow(x0, 1e-3, 50.0, p, 1e-6, 1e-9, True, 0.05, 100)


def _dampers(params):
    from railsim.inputs.damper_laws import DamperLaw

    law = DamperLaw("balance-logic")
    _simulate(law.model_parameters(params), "dopri5", law)


def _linear(params):
    from railsim.linear.stability import linear_critical_speed, modes

    linear_critical_speed(params)
    modes(params, 50.0)


def exercise(params, job):
    """One tiny computation with each kernel of job ``job`` for ``params``: it compiles them in a job's
    process (`run_job`), and elsewhere loads them from the cache (a sweep's workers, before their
    first point)."""
    _EXERCISES[job](params)


_EXERCISES = {
    "linear": _linear,
    "time": lambda params: _simulate(params, "dopri5"),
    "stiff": lambda params: (_simulate(params, "bdf"), _simulate(params, "rosenbrock")),
    "shooting": _shooting,
    "dampers": _dampers,
}


# The functions whose compilation takes seconds (the others, a second or less, go unannounced)
SLOW_TO_COMPILE = {"integrate", "integrate_dopri5", "integrate_dop853", "integrate_rk4", "integrate_rosenbrock",
                   "integrate_bdf", "flow", "rhs", "rhs_linear", "jacobian_nonzeros"}


class _CompileNotice(event.Listener):
    """numba's compile events (after a cache miss): one line on stderr at the first of railsim's
    ``SLOW_TO_COMPILE``."""

    def on_start(self, data):
        function = data.data["dispatcher"].py_func
        if (_said["notice"] or not function.__module__.startswith("railsim")
                or function.__name__ not in SLOW_TO_COMPILE):
            return
        _said["notice"] = True
        module = function.__module__
        vehicle = module.rsplit(".", 1)[1] if module.startswith("railsim.generated.") else \
            function.__globals__.get(numba_cache.VEHICLE_KEY, DEFAULT_VEHICLE)
        print(f"railsim: compiling {function.__name__} of {vehicle} and what it calls (first use since the "
              "install or an edit: up to a minute; cached afterwards)", file=sys.stderr, flush=True)

    def on_end(self, data):
        pass


def announce_compiles():
    """Say on stderr, once per process, when railsim's kernels compile in it (the command line's); not
    where they compile in memory, which ``railsim.numba_cache`` has said already. Returns the listener
    (None then)."""
    if numba_cache.configure() is None:
        return None
    listener = _CompileNotice()
    event.register("numba:compile", listener)
    return listener


if __name__ == "__main__":  # a job: python -m railsim.warmup JOB < pickled ParameterSet
    run_job(pickle.loads(sys.stdin.buffer.read()), sys.argv[1])
