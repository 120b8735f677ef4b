"""``railsim warm-up`` and the compile notices: kernels compiled ahead, in jobs, then only loaded."""

import os
import subprocess
import sys

import numpy as np
import pytest

from railsim.warmup import JOBS, estimate, jobs_for


def _railsim(args, cache):
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    return subprocess.run([sys.executable, "-m", "railsim.cli", *args], env=env, capture_output=True, text=True,
                          timeout=900)


def test_jobs_apply_to_the_vehicle():
    """The dampers' job only where the generated model has controlled dampers (the paper's car has
    two pairs, F_d1 and F_d2; the wheelset none)."""
    assert set(jobs_for("paper")) == set(JOBS)
    assert "dampers" not in jobs_for("wheelset") and "time" in jobs_for("wheelset")


def test_estimate_shares_the_jobs_among_the_processes():
    """Longest job first to the least loaded process: on one process the sum, on enough the longest."""
    jobs = ["time", "shooting"]
    assert estimate("paper", jobs, 1) == pytest.approx(JOBS["time"][1] + JOBS["shooting"][1])
    assert estimate("paper", jobs, 2) == pytest.approx(max(JOBS["time"][1], JOBS["shooting"][1]))


def test_bad_input_exits_2(run_cli):
    result = run_cli("warm-up", "--model", "no-such-car")
    assert result.exit_code == 2 and "no-such-car" in result.output
    assert run_cli("warm-up", "--jobs", "0").exit_code == 2


@pytest.mark.build
def test_warm_up_compiles_once_and_commands_then_compile_nothing(tmp_path):
    """From an empty cache: warm-up says what it compiles in one line; a second warm-up and a
    simulate (with its automatic choice of method, which uses the linear model) compile nothing
    and say nothing on stderr."""
    first = _railsim(["warm-up", "--model", "wheelset"], tmp_path)
    assert first.returncode == 0, first.stderr
    notices = first.stderr.splitlines()
    assert len(notices) == 1 and notices[0].startswith("railsim: compiling ") and "for wheelset" in notices[0]
    assert "wheelset: compiled: " in first.stdout
    again = _railsim(["warm-up", "--model", "wheelset"], tmp_path)
    assert again.returncode == 0 and again.stderr == "" and "already compiled" in again.stdout
    run = _railsim(["simulate", "--model", "wheelset", "--speed", "100", "--duration", "1", "--initial",
                    "y_1=0.001"], tmp_path)
    assert run.returncode == 0 and run.stderr == "", run.stderr


@pytest.mark.build
def test_a_cold_command_compiles_its_kernels_in_jobs_after_one_notice(tmp_path):
    """simulate on an empty cache: one line naming the time loop and the vehicle, then the run; the
    same run again loads everything and prints the same figures."""
    args = ["simulate", "--model", "wheelset", "--speed", "100", "--duration", "1", "--initial", "y_1=0.001"]
    cold = _railsim(args, tmp_path)
    assert cold.returncode == 0, cold.stderr
    notices = cold.stderr.splitlines()
    assert len(notices) == 1 and "the time loop" in notices[0] and "for wheelset" in notices[0], notices
    warm = _railsim(args, tmp_path)
    assert warm.returncode == 0 and warm.stderr == "" and warm.stdout == cold.stdout


HISTORY = """
import sys
import numpy as np
import railsim
from railsim.generated import wheelset

params = railsim.load_parameter_set(vehicle="wheelset")
if sys.argv[1] == "rhs":  # only the right-hand side, compiled and cached in this process
    wheelset.rhs(0.0, np.zeros(4), 50.0, params.vector(), np.zeros(1), np.zeros(4))
else:
    options = railsim.SimulationOptions(speed=50.0, duration=2.0, initial={"y_1": 0.001}, method="dopri5")
    np.save(sys.argv[2], railsim.simulate(params, options).q)
"""


@pytest.mark.build
def test_the_answer_does_not_depend_on_what_ran_before(tmp_path):
    """A time loop compiled where its right-hand side came from the cache differs in the last bits from
    one compiled with it; the loop's job compiles everything afresh, so a run after another that
    cached the right-hand side is bit for bit a run on an empty cache."""
    script = tmp_path / "history.py"
    script.write_text(HISTORY)

    def python(cache, *args):
        env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
        done = subprocess.run([sys.executable, str(script), *args], env=env, capture_output=True, text=True,
                              timeout=900)
        assert done.returncode == 0, done.stderr

    python(tmp_path / "used", "rhs")
    python(tmp_path / "used", "run", tmp_path / "after.npy")
    python(tmp_path / "empty", "run", tmp_path / "fresh.npy")
    assert np.array_equal(np.load(tmp_path / "after.npy"), np.load(tmp_path / "fresh.npy"))


@pytest.mark.build
def test_what_compiles_in_the_command_itself_says_so_once(tmp_path):
    """With the jobs off (as inside a job, or for a kernel no job covers) the first slow compilation
    in the process is announced, once; the linear model's small functions are not."""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path), "RAILSIM_WARMUP_JOB": "1"}
    linear = subprocess.run([sys.executable, "-m", "railsim.cli", "critical-speed", "--model", "wheelset",
                             "--vmax", "1000"], env=env, capture_output=True, text=True, timeout=900)
    assert linear.returncode == 0 and linear.stderr == "", linear.stderr
    run = subprocess.run([sys.executable, "-m", "railsim.cli", "simulate", "--model", "wheelset", "--speed", "100",
                          "--duration", "1", "--initial", "y_1=0.001"], env=env, capture_output=True, text=True,
                         timeout=900)
    notices = run.stderr.splitlines()
    assert run.returncode == 0 and len(notices) == 1, notices
    assert notices[0].startswith("railsim: compiling integrate of wheelset and what it calls"), notices


def test_a_family_that_did_not_compile_exits_3(run_cli, monkeypatch):
    """warm-up cannot establish its result when a job failed (its notice said why): exit 3, naming it."""
    import railsim.warmup as warmup

    monkeypatch.setattr(warmup, "pending", lambda params, jobs: [job for job in jobs if job == "shooting"])
    monkeypatch.setattr(warmup, "_run", lambda params, jobs, processes: None)  # the job died
    result = run_cli("warm-up", "--model", "wheelset")
    assert result.exit_code == 3 and "the shooting flow and its variational equations did not compile" in result.output
