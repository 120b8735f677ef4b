"""Whole-process timings: code generation from scratch, a fresh process to the first rhs."""

import filecmp
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from .core import ROOT, BenchmarkError, Row, progress

GENERATE_TARGET_S = 60.0
GENERATE_EDIT_TARGET_S = 15.0
EDITED = ("paper", "paper_contact")  # an edit of the paper's car (model/vehicles/paper.py) touches these two
FIRST_RHS_TARGET_S = 3.0
FIRST_RHS_REPEATS = 3

FIRST_RHS = """
import numpy as np
from railsim.generated import paper as vehicle
from railsim.parameters import load_parameter_set
p = load_parameter_set().vector()
x = np.full(34, 1e-3)
out = np.empty(34)
vehicle.rhs(0.0, x, 30.0, p, np.zeros(vehicle.N_INPUTS), out)
assert np.isfinite(out).all()
print(repr(out[26]))
"""


def _run(args, env=None):
    """Wall time [s] of a subprocess in the project root; its stdout."""
    start = time.perf_counter()
    done = subprocess.run(args, cwd=ROOT, env=env, capture_output=True, text=True)
    elapsed = time.perf_counter() - start
    if done.returncode != 0:
        raise BenchmarkError(f"{' '.join(map(str, args[:3]))} ... exited {done.returncode}:\n{done.stderr[-2000:]}")
    return elapsed, done.stdout


def bench_generate():
    """``make generate`` from scratch, written to a temporary folder (generated/ untouched)."""
    env = {**os.environ, "PYTHONHASHSEED": "0"}
    with tempfile.TemporaryDirectory(prefix="railsim-generate-") as folder:
        progress(f"PYTHONHASHSEED=0 python -m railsim.codegen {folder}")
        seconds, _ = _run([sys.executable, "-m", "railsim.codegen", folder], env)
        names = [p.name for p in Path(folder).iterdir() if p.suffix in (".py", ".json")]
        same = all(filecmp.cmp(Path(folder) / name, ROOT / "generated" / name, shallow=False) for name in names)
        for name in EDITED:  # as if model/vehicles/paper.py had changed: its two models are stale
            sidecar = Path(folder) / f"{name}.json"
            sidecar.write_text(sidecar.read_text().replace('"model_sha256": "', '"model_sha256": "edited-'))
        progress("the same, after an edit of the paper's car")
        edit_seconds, out = _run([sys.executable, "-m", "railsim.codegen", folder], env)
        if "generated 2 models" not in out:
            raise BenchmarkError(f"after an edit of one vehicle, expected its 2 models regenerated; got {out!r}")
    progress(f"{seconds:.1f} s, {edit_seconds:.1f} s after an edit; output {'identical to' if same else 'DIFFERS from'} "
             "generated/")
    note = "one run in a subprocess, interpreter start included; " + (
        "output identical to generated/" if same else "output differs from generated/ (run make generate)")
    return [Row("make generate from scratch", seconds, "s", "<", GENERATE_TARGET_S, note),
            Row("make generate after an edit of one vehicle (the paper's car: 2 models)", edit_seconds, "s", "<",
                GENERATE_EDIT_TARGET_S, "the largest vehicle; every other model found current")]


def bench_first_rhs():
    """A fresh process, numba cache warm, to the first right-hand-side value."""
    args = [sys.executable, "-c", FIRST_RHS]
    progress("warming the numba cache (one run, not timed)")
    _, first = _run(args)
    times = []
    for _ in range(FIRST_RHS_REPEATS):
        seconds, value = _run(args)
        if value != first:
            raise BenchmarkError(f"first rhs value changed between runs: {first!r} vs {value!r}")
        times.append(seconds)
    progress("runs: " + ", ".join(f"{s:.2f} s" for s in times))
    note = (f"best of {FIRST_RHS_REPEATS} (median {statistics.median(times):.2f} s): "
            "interpreter start, imports, cached njit load, one rhs call")
    return [Row("fresh process to first rhs (warm cache)", min(times), "s", "<", FIRST_RHS_TARGET_S, note)]


IMPORT_TARGET_S = 0.3
FIRST_COMMAND_TARGET_S = 1.5
STARTUP_REPEATS = 5


def _median_runs(args, repeats=STARTUP_REPEATS, cwd=None):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        subprocess.run(args, cwd=cwd or ROOT, check=True, capture_output=True)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def bench_startup():
    """``import railsim`` over ``python -c pass``, and the first ``railsim critical-speed --linear``
    in a fresh process with a warm numba cache, from another folder."""
    railsim = str(Path(sys.executable).with_name("railsim"))
    with tempfile.TemporaryDirectory(prefix="railsim-startup-") as elsewhere:
        progress("warming the numba cache (one run, not timed)")
        _run([railsim, "critical-speed", "--linear"])
        bare = _median_runs([sys.executable, "-c", "pass"], cwd=elsewhere)
        imported = _median_runs([sys.executable, "-c", "import railsim"], cwd=elsewhere)
        command = _median_runs([railsim, "critical-speed", "--linear"], cwd=elsewhere)
    progress(f"python -c pass {bare:.3f} s, import railsim {imported:.3f} s, critical-speed --linear {command:.2f} s")
    return [
        Row("import railsim, over python -c pass", imported - bare, "s", "<", IMPORT_TARGET_S,
            f"medians of {STARTUP_REPEATS} fresh processes each: {imported:.3f} s against {bare:.3f} s"),
        Row("first railsim critical-speed --linear (warm cache)", command, "s", "<", FIRST_COMMAND_TARGET_S,
            f"median of {STARTUP_REPEATS} fresh processes, console script to exit"),
    ]


# Cold start: a fresh process on an empty numba cache (as after an install without `railsim warm-up`,
# or after an edit of the kernels), against the same command once its kernels are cached.
COLD_COMMANDS = {
    "simulate": ["simulate", "--speed", "200", "--duration", "10", "--track", "periodic", "--amplitude", "0.002",
                 "--wavelength", "20"],
    "critical-speed --nonlinear": ["critical-speed", "--nonlinear"],
}
# Targets from the measurements on the 2-core machine: cold 16.9 s and 19.1 s (the compilation in parallel
# jobs, railsim.warmup), warm 1.0 s and 1.6 s.
COLD_TARGET_S = {"simulate": 20.0, "critical-speed --nonlinear": 25.0}
WARM_TARGET_S = {"simulate": 2.0, "critical-speed --nonlinear": 3.0}
WARM_REPEATS = 3


def bench_cold_start():
    """Each command of ``COLD_COMMANDS`` in a fresh process on an empty numba cache (its compile notice
    and the compilation in parallel jobs included), then warm (best of ``WARM_REPEATS``)."""
    railsim = str(Path(sys.executable).with_name("railsim"))
    rows = []
    for name, args in COLD_COMMANDS.items():
        with tempfile.TemporaryDirectory(prefix="railsim-cold-") as cache:
            env = {**os.environ, "NUMBA_CACHE_DIR": cache}
            progress(f"railsim {name}, empty numba cache")
            cold, _ = _run([railsim, *args], env)
            warm = min(_run([railsim, *args], env)[0] for _ in range(WARM_REPEATS))
        progress(f"cold {cold:.1f} s, warm {warm:.2f} s")
        rows += [Row(f"cold start: railsim {name}", cold, "s", "<", COLD_TARGET_S[name],
                     f"fresh process, empty numba cache, compilation included (warm: {warm:.2f} s, "
                     f"{cold / warm:.0f}x faster)"),
                 Row(f"warm start: railsim {name}", warm, "s", "<", WARM_TARGET_S[name],
                     f"best of {WARM_REPEATS} fresh processes on the cache the cold run filled")]
    return rows
