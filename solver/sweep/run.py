"""The sweep engine: every grid point's quantities, in parallel, into the store.

Points are batched into tasks of about ``TASK_SECONDS`` of compute and run on
a local process pool (the default) or a Dask distributed cluster. Workers
import the generated code from its numba cache; a warm-up task loads it on
each before the clock of the sweep starts. The main process alone writes the
store, one committed transaction per task as it returns; points already in the
store are skipped, so an interrupted sweep resumes where it stopped. Points are
claimed in the store before they are computed, so several sweeps on one store
share the work. Local workers end when the sweep's process is gone, even
killed; on an error or an interruption the sweep stops them at once.
"""

import hashlib
import json
import logging
import math
import multiprocessing
import os
import signal
import threading
import time
import traceback
from collections import deque
from concurrent.futures import FIRST_COMPLETED, CancelledError, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from contextlib import suppress
from dataclasses import dataclass
from datetime import datetime, timezone

from railsim import checks
from railsim.errors import NumericalError, RailsimInputError
from railsim.sweep.points import contact_identity, point_parameters
from railsim.sweep.quantities import QUANTITIES, point_cost

TASK_SECONDS = 1.0  # compute per task the batching aims at [s]
MAX_WORKERS = 1024  # local worker processes at most


@dataclass(frozen=True)
class SweepSpec:
    """What to sweep.

    Attributes
    ----------
    base : ParameterSet
        The parameter set the swept values replace values of.
    grid : Grid
    quantities : tuple of str
        Names in ``railsim.sweep.quantities.QUANTITIES``.
    method : str
        Method of the nonlinear critical speed.
    """

    base: object
    grid: object
    quantities: tuple
    method: str = "path"

    def __post_init__(self):
        check_quantities(self.quantities, self.method)
        if "comfort" in self.quantities:  # before any worker starts
            from railsim.ride.response import check_carbody

            check_carbody(self.base, "the comfort quantity")


def check_quantities(quantities, method):
    """Refuse quantities that are not names of ``QUANTITIES``, and a nonlinear method not in ``METHODS``
    (even where no nonlinear quantity is asked for: a wrong value is never ignored)."""
    from railsim.cycles.critical import check_method

    checks.names(quantities, "quantities", "('linear', 'nonlinear')")
    unknown = [q for q in quantities if q not in QUANTITIES]
    if unknown or not quantities:
        raise RailsimInputError(f"quantities {','.join(quantities) or '(none)'}: expected a comma list "
                                f"of {', '.join(QUANTITIES)}", "quantities")
    check_method(method)


def check_workers(workers):
    """``workers`` as an int from 1 to MAX_WORKERS, or None (the machine's cores)."""
    if workers is not None and checks.count(workers, "workers") > MAX_WORKERS:
        raise RailsimInputError(f"workers = {workers}: expected a whole number from 1 to {MAX_WORKERS}", "workers")
    return workers


@dataclass(frozen=True)
class SweepSummary:
    """What a sweep did.

    Attributes
    ----------
    total, skipped, computed, failed : int
        Grid points; already in the store; computed now; of those, failed.
    seconds : float
        Wall time after the workers were warm [s].
    compute_seconds : float
        Sum of the computed points' own compute times [s].
    startup_seconds : float
        Starting and warming the workers [s].
    workers : int
    shared : int
        Points of this sweep that another sweep on the same store computed meanwhile.
    """

    total: int
    skipped: int
    computed: int
    failed: int
    seconds: float
    compute_seconds: float
    startup_seconds: float
    workers: int
    shared: int = 0


def _digest(document):
    return hashlib.sha256(json.dumps(document, sort_keys=True).encode()).hexdigest()


def _model_hashes(vehicle):
    """(model, codegen) hashes of the generated model of ``vehicle``."""
    from railsim.layout import generated

    model = generated(vehicle)
    return model.MODEL_SHA256, model.CODEGEN_SHA256


def point_key(grid, values):
    """The store key of a point: its values in grid order, as JSON (exact float repr)."""
    return json.dumps([values[name] for name in grid.names])


def sweep_meta(spec):
    """The store's meta for this sweep (``railsim.sweep.store.IDENTITY_KEYS`` and more)."""
    model, codegen = _model_hashes(spec.base.vehicle)
    base = {k: v for k, v in spec.base.values.items() if k not in spec.grid.names}
    contact = contact_identity(spec.base)
    identity = base if contact is None else {**base, "contact": contact}
    return {
        "model_sha256": model, "codegen_sha256": codegen,
        "parameter_set": spec.base.name, "vehicle": spec.base.vehicle, "base_parameters_sha256": _digest(identity),
        **({} if contact is None else {"contact": contact}),
        "parameters": list(spec.grid.names), "grid": spec.grid.to_dict(), "log": list(spec.grid.log),
        "quantities": list(spec.quantities), "method": spec.method,
        "base_parameters": base, "created": datetime.now(timezone.utc).isoformat(timespec="seconds"),
    }


def warm_worker(base=None):
    """Load the generated code and the solvers from the numba cache: one tiny evaluation of the
    linear model and of the nonlinear kernels (time integration, shooting) of the sweep's
    vehicle, on ``base`` (default Table 1) so that a parameter set whose switches change the
    compiled code is warm too.

    Returns
    -------
    int
        The worker's pid.
    """
    from railsim.parameters import load_parameter_set
    from railsim.warmup import CYCLE_JOBS, ensure_compiled, exercise

    params = base if base is not None else load_parameter_set()
    ensure_compiled(params, CYCLE_JOBS)  # where this machine has not yet (railsim.warmup)
    for job in CYCLE_JOBS:
        exercise(params, job)
    return os.getpid()


def evaluate_batch(base, points, quantities, method):
    """Compute the quantities at each point; runs on a worker.

    Parameters
    ----------
    base : ParameterSet
    points : list of (int, str, dict)
        Index, key and swept values of each point.
    quantities : sequence of str
    method : str

    Returns
    -------
    list of dict
        Store rows (``railsim.sweep.store``), one per point, failures included.
    """
    model, _ = _model_hashes(base.vehicle)
    rows = []
    for index, key, values in points:
        start = time.perf_counter()
        results, problems = {}, []
        try:
            params = point_parameters(base, values)
        except (RailsimInputError, NumericalError) as exc:  # a bad value, or no contact at this gauge
            params, problems = None, [str(exc)]
        for name in quantities if params is not None else ():
            try:
                results.update(QUANTITIES[name](params, method))
            except (RailsimInputError, NumericalError) as exc:  # a failed point is recorded; the sweep goes on
                problems.append(f"{name}: {exc}")
            except Exception as exc:  # so is an unexpected error, with where it happened
                problems.append(f"{name}: {type(exc).__name__}: {exc} ({_where(exc)})")
        rows.append({
            "key": key, "index": index, "params": values, "results": results,
            "status": "failed" if problems else "ok", "message": "; ".join(problems),
            "seconds": time.perf_counter() - start, "model_sha256": model,
            "parameters_sha256": _digest({**params.values, **values} if params is not None else values),
        })
    return rows


def _where(exc):
    frame = traceback.extract_tb(exc.__traceback__)[-1]
    return f"{os.path.basename(frame.filename)}:{frame.lineno}"


def task_size(remaining, cost, workers):
    """Points in the next task: at most about TASK_SECONDS of compute, and shrinking toward the end
    (guided self-scheduling: a task takes 1/(2 workers) of what is left) so that the workers
    finish together.

    Parameters
    ----------
    remaining : int
        Points not yet given out.
    cost : float
        Estimated compute time of a point [s].
    workers : int
    """
    cap = max(1, math.ceil(TASK_SECONDS / cost))
    return max(1, min(cap, math.ceil(remaining / (2 * workers))))


class RunnerFailed(RuntimeError):
    """The workers were lost or never came (exit status 3 in the CLI); the store keeps its points."""


class NoWorkers(RunnerFailed):
    """A Dask scheduler without workers."""


def check_scheduler(scheduler, workers=None, name="the scheduler address"):
    """Refuse a scheduler address Dask cannot use, and a worker count it would ignore.

    Parameters
    ----------
    scheduler : str or None
        None, "local", or an address such as "tcp://host:8786".
    workers : int, optional
    name : str
        How the messages name the address (e.g. "--scheduler" on the command line).

    Raises
    ------
    RailsimInputError
    """
    expected = "expected tcp://HOST:PORT (a Dask scheduler's address; port 8786 unless it was started with another)"
    if scheduler is not None and not isinstance(scheduler, str):
        raise RailsimInputError(f"{name} {scheduler!r}: {expected}, 'local' or None", "scheduler")
    if scheduler is None or scheduler == "local":
        return
    scheme, sep, rest = scheduler.partition("://")
    if scheme.lower() in ("http", "https"):
        raise RailsimInputError(f"{name} {scheduler}: a web address, such as the dashboard's (port 8787); "
                                f"{expected}, or 'local'", "scheduler")
    if not sep or scheme.lower() not in SCHEDULER_PROTOCOLS or not rest.strip("/"):
        raise RailsimInputError(f"{name} '{scheduler}': {expected}, or 'local' for a Dask cluster on this machine",
                                "scheduler")
    if workers is not None:
        count = "--workers" if name.startswith("--") else "a worker count"
        raise RailsimInputError(f"{count} {workers} with {name} {scheduler}: the cluster's own workers run the "
                                "sweep; start more with `dask worker ADDRESS --nthreads 1`, or leave "
                                f"{count} out", "workers")


SCHEDULER_PROTOCOLS = ("tcp", "tls", "ucx", "ws", "wss", "inproc")
WORKER_WAIT = 60.0  # [s] to wait for a Dask scheduler's first worker


def make_runner(workers=None, scheduler=None, base=None, worker_wait=WORKER_WAIT):
    """Where the tasks run; a context manager that starts and warms the workers.

    Parameters
    ----------
    workers : int, optional
        Worker processes (default: all cores); not used with a scheduler
        address, whose cluster's own workers run the tasks.
    scheduler : str, optional
        None: a local process pool. "local": a Dask LocalCluster. Otherwise
        the address of a Dask scheduler ("tcp://host:8786").
    base : ParameterSet, optional
        The sweep's base set, to warm the workers on (default Table 1).
    worker_wait : float
        How long to wait for a scheduler's first worker [s], then raise `NoWorkers`.

    Raises
    ------
    RailsimInputError
        For a scheduler address Dask cannot use or cannot reach.
    """
    check_scheduler(scheduler)
    if scheduler is None:
        return _LocalPool(workers or os.cpu_count() or 1, base)
    return _DaskRunner(scheduler, workers, base, worker_wait)


@dataclass
class _Progress:
    computed: int = 0
    failed: int = 0
    shared: int = 0
    compute_seconds: float = 0.0


def run_sweep(spec, store, runner, progress=None, poll=1.0):
    """Compute every point of the grid not yet in ``store``.

    The points are claimed in the store a task at a time, so that other sweeps on the same store
    share the work; at the end the sweep waits for the points other sweeps still compute, and
    takes over those of a sweep that died.

    Parameters
    ----------
    spec : SweepSpec
    store : railsim.sweep.store.Store
        Opened for this sweep (``sweep_meta``).
    runner : entered ``make_runner`` object
    progress : callable, optional
        Called as ``progress(computed, pending, row)`` after each point this sweep stores.
    poll : float
        Period of the checks on other sweeps and on the runner while waiting [s].

    Returns
    -------
    SweepSummary

    Raises
    ------
    RunnerFailed
        If the workers were lost; the points stored so far stay.
    """
    done = store.done_keys()
    points = {point_key(spec.grid, values): (index, values) for index, values in spec.grid.points()}
    queue = deque(key for key in points if key not in done)
    pending = len(queue)
    cost = point_cost(spec.quantities, spec.method)
    tally = _Progress()
    in_flight, elsewhere = {}, set()
    begin = time.perf_counter()
    try:
        while queue or in_flight or elsewhere:
            while queue and len(in_flight) < 2 * runner.workers:
                claimed, taken, stored = store.claim(queue, task_size(len(queue), cost, runner.workers))
                elsewhere.update(taken)
                tally.shared += len(stored)
                if claimed:
                    task = [(points[key][0], key, points[key][1]) for key in claimed]
                    in_flight[runner.submit(evaluate_batch, spec.base, task, spec.quantities, spec.method)] = claimed
            if in_flight:
                for future in runner.wait(in_flight, poll):
                    in_flight.pop(future)
                    _store_rows(store, runner.result(future), tally, pending, progress)
                store.refresh_claims()
            elif elsewhere:
                time.sleep(poll)
            if elsewhere and not in_flight:
                stored, claimed = store.claimed_elsewhere(elsewhere)
                tally.shared += len(stored)
                queue.extend(sorted(elsewhere - stored - claimed, key=lambda key: points[key][0]))  # claimer died
                elsewhere = claimed
    finally:
        runner.cancel(in_flight)
        with suppress(RailsimInputError):  # a store that cannot be written: its claims go stale instead
            store.release_claims()
    return SweepSummary(spec.grid.size, spec.grid.size - pending, tally.computed, tally.failed,
                        time.perf_counter() - begin, tally.compute_seconds, runner.startup_seconds, runner.workers,
                        tally.shared)


def _store_rows(store, rows, tally, pending, progress):
    for row, added in zip(rows, store.add_rows(rows)):
        if not added:
            tally.shared += 1  # another sweep stored it first
            continue
        tally.computed += 1
        tally.failed += row["status"] != "ok"
        tally.compute_seconds += row["seconds"]
        if progress:
            progress(tally.computed, pending, row)


def _worker_start(parent):
    """Initialiser of a local worker: leave Ctrl-C to the sweep (which stops the workers), and end
    when the sweep's process is gone, even killed with SIGKILL."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    threading.Thread(target=_watch_parent, args=(parent,), name="railsim-parent-watch", daemon=True).start()


def _watch_parent(parent, period=0.5):
    while os.getppid() == parent:
        time.sleep(period)
    os._exit(1)  # the parent died: nobody wants this worker's results


class _LocalPool:
    """A process pool on this machine (spawned, so workers start clean)."""

    def __init__(self, workers, base=None):
        self.workers, self.base = workers, base
        self.pool = None

    def __enter__(self):
        from railsim.parameters import load_parameter_set
        from railsim.warmup import CYCLE_JOBS, ensure_compiled

        start = time.perf_counter()
        try:
            # once here, in parallel jobs, rather than by every worker at once (warm_worker then loads)
            base = self.base if self.base is not None else load_parameter_set()
            ensure_compiled(base, CYCLE_JOBS)
            self.pool = ProcessPoolExecutor(self.workers, mp_context=multiprocessing.get_context("spawn"),
                                            initializer=_worker_start, initargs=(os.getpid(),))
            for future in [self.pool.submit(warm_worker, self.base) for _ in range(self.workers)]:
                self.result(future)
        except BaseException:
            self._stop()
            raise
        self.startup_seconds = time.perf_counter() - start
        return self

    def submit(self, function, *args):
        try:
            return self.pool.submit(function, *args)
        except BrokenProcessPool:
            raise self._lost() from None

    def wait(self, futures, timeout):
        """The futures among ``futures`` done within ``timeout`` [s] (at least one, or none on timeout)."""
        return wait(list(futures), timeout=timeout, return_when=FIRST_COMPLETED).done

    def result(self, future):
        try:
            return future.result()
        except BrokenProcessPool:
            raise self._lost() from None

    def cancel(self, futures):
        for future in futures:
            future.cancel()

    def _lost(self):
        return RunnerFailed("a worker process died (killed, or out of memory); the points stored so far are kept")

    def _stop(self):
        """Stop the workers now, whatever they are computing."""
        if self.pool is None:
            return
        processes = list((getattr(self.pool, "_processes", None) or {}).values())
        manager = getattr(self.pool, "_executor_manager_thread", None)  # shutdown() forgets it
        self.pool.shutdown(wait=False, cancel_futures=True)
        for process in processes:
            process.terminate()
        for process in processes:
            process.join(5)
            if process.is_alive():
                process.kill()
                process.join(5)
        # The pool's manager thread closes its wake-up pipe as it ends; left running, it races the
        # interpreter's exit hook, which writes to that pipe (EBADF traceback on Python < 3.12).
        if manager is not None:
            manager.join(5)
        self.pool = None

    def __exit__(self, exc_type, *exc):
        if exc_type is None:
            self.pool.shutdown(wait=True)
            self.pool = None
        else:  # an error or an interruption: the tasks in flight are not wanted
            self._stop()


_DASK_LOGGERS = ("distributed.client", "distributed.core", "distributed.comm", "distributed.batched")


class _DaskRunner:
    """A Dask distributed cluster: an existing scheduler, or a LocalCluster started here."""

    def __init__(self, scheduler, workers, base=None, worker_wait=WORKER_WAIT):
        self.scheduler, self.requested, self.base, self.worker_wait = scheduler, workers, base, worker_wait
        self.cluster = self.client = None
        self._workerless_since = None

    def __enter__(self):
        start = time.perf_counter()
        import distributed  # noqa: F401  (its import sets its loggers' levels)

        # Dask's own log of a lost connection is a traceback per retry; the sweep says it once.
        self._log_levels = {name: logging.getLogger(name).level for name in _DASK_LOGGERS}
        for name in _DASK_LOGGERS:
            logging.getLogger(name).setLevel(logging.CRITICAL)
        try:
            self._connect()
            try:
                self.client.wait_for_workers(1, timeout=self.worker_wait)
            except TimeoutError:
                raise NoWorkers(f"the Dask scheduler at {self.scheduler} has no workers (waited "
                                f"{self.worker_wait:g} s); start some with `dask worker {self.scheduler} "
                                "--nthreads 1`, with railsim installed where they run") from None
            self.client.run(warm_worker, self.base)
            self.workers = max(1, len(self.client.scheduler_info()["workers"]))
        except BaseException:
            self._close()
            raise
        self.startup_seconds = time.perf_counter() - start
        return self

    def _connect(self):
        from distributed import Client, LocalCluster

        if self.scheduler == "local":
            self.cluster = LocalCluster(n_workers=self.requested or os.cpu_count() or 1, threads_per_worker=1,
                                        processes=True, dashboard_address=None)
            self.client = Client(self.cluster)
            return
        try:
            self.client = Client(self.scheduler, timeout="10s")
        except (OSError, TimeoutError, ValueError) as exc:
            raise RailsimInputError(f"scheduler {self.scheduler}: cannot reach a Dask scheduler there "
                                    f"({exc}); start one (`dask scheduler`) or use scheduler=None "
                                    "(this machine's cores)", "scheduler") from None

    def submit(self, function, *args):
        try:
            return self.client.submit(function, *args, pure=False)
        except Exception as exc:
            raise self._lost(exc) from None

    def wait(self, futures, timeout):
        """The futures among ``futures`` done within ``timeout`` [s]; checks the cluster on a timeout."""
        from distributed import wait as dask_wait

        try:
            return dask_wait(list(futures), timeout=timeout, return_when="FIRST_COMPLETED").done
        except TimeoutError:
            self._check_workers()
            return set()
        except (CancelledError, OSError) as exc:  # the scheduler's connection lost
            raise self._lost(exc) from None

    def _check_workers(self):
        """Raise if the scheduler is gone, or has had no worker for ``worker_wait``."""
        if self.client.status not in ("running", "connecting"):
            raise self._lost(f"client {self.client.status}")
        try:
            count = len(self.client.scheduler_info()["workers"])
        except Exception as exc:
            raise self._lost(exc) from None
        if count:
            self._workerless_since = None
        elif self._workerless_since is None:
            self._workerless_since = time.monotonic()
        elif time.monotonic() - self._workerless_since > self.worker_wait:
            raise NoWorkers(f"the Dask scheduler at {self.scheduler} has had no workers for "
                            f"{self.worker_wait:g} s; the points stored so far are kept")

    def result(self, future):
        from distributed.scheduler import KilledWorker

        try:
            return future.result()
        except (CancelledError, KilledWorker, OSError) as exc:
            raise self._lost(exc) from None

    def cancel(self, futures):
        if futures and self.client is not None and self.client.status == "running":
            try:
                self.client.cancel(list(futures))
            except Exception:
                pass  # the scheduler is gone: nothing to cancel there

    def _lost(self, cause):
        where = "the Dask LocalCluster" if self.scheduler == "local" else f"the Dask scheduler at {self.scheduler}"
        if isinstance(cause, CancelledError):
            detail = "the connection to it was lost"
        elif isinstance(cause, BaseException):
            detail = f"{type(cause).__name__}: {str(cause).splitlines()[0] if str(cause) else ''}".rstrip(": ")
        else:
            detail = cause
        return RunnerFailed(f"lost {where} or its workers ({detail}); the points stored so far are kept")

    def _close(self):
        if self.client is not None:
            try:
                self.client.close(timeout=5)
            except Exception:
                pass  # a scheduler already gone
        if self.cluster is not None:
            self.cluster.close()
        for name, level in getattr(self, "_log_levels", {}).items():
            logging.getLogger(name).setLevel(level)

    def __exit__(self, *exc):
        self._close()
