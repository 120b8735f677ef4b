"""Outputs that fail part-way (issue 29, item 9): a full disk on one file of a folder, the folders
a failed command made, the store's file mode, the full disk's message.

A full disk is simulated: `railsim.output.atomic_write`, through which every output file goes,
is wrapped so that its N-th file is refused with ENOSPC while it is being written (a real
``atomic_write`` call, so the real temporary file, clean-up and message are exercised).
"""

import errno
import os
from pathlib import Path

import pytest

import railsim.output
from railsim.errors import RailsimOutputError

HOPF = ("hopf", "--no-brute", "--rate", "0.2", "--max-points", "10", "--vmin", "200", "--vmax", "240")
COMFORT = ("comfort", "--duration", "6", "--settle", "0.5", "--no-error-check")


@pytest.fixture
def full_disk(monkeypatch):
    """``full_disk(n)``: the n-th file written (1 = the first) finds the disk full, halfway through."""
    real = railsim.output.atomic_write

    def fill_at(n):
        count = [0]

        def atomic_write(path, write):
            count[0] += 1
            if count[0] != n:
                return real(path, write)

            def half_then_full(handle):
                handle.write(b"half a file")
                raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

            return real(path, half_then_full)

        monkeypatch.setattr(railsim.output, "atomic_write", atomic_write)

    return fill_at


def names(folder):
    return sorted(p.name for p in Path(folder).iterdir())


def one_disk_full_line(stderr, file):
    """The message of a full disk: one line, naming the file once and the system's reason once, with the fix."""
    assert len(stderr.strip().splitlines()) == 1, stderr
    assert stderr.count("No space left on device") == 1 and stderr.count("cannot write") == 1, stderr
    assert f"{file}'" in stderr and "free some space" in stderr, stderr


# --------------------------------------------------------------------------------------------
# hopf --out DIR: the folder's files together, the folder only if it was made
# --------------------------------------------------------------------------------------------

@pytest.mark.parametrize("n, file", [(2, "hopf.json"), (3, "hopf.png")])
def test_hopf_full_disk_writes_no_file_and_removes_its_folder(run_cli, tmp_path, full_disk, n, file):
    """hopf.csv, hopf.json, hopf.png are written in this order; the disk fills on the n-th: exit 2,
    the message says nothing was written, and nothing is: the folder the command made is gone too."""
    out = tmp_path / "diagram"
    full_disk(n)
    result = run_cli(*HOPF, "--out", out)
    assert result.exit_code == 2, result.output
    one_disk_full_line(result.stderr, file)
    assert "none of the outputs was written" in result.stderr
    assert not out.exists()
    assert names(tmp_path) == []  # no temporary file beside it either


def test_hopf_full_disk_leaves_an_existing_folder_as_it_was(run_cli, tmp_path, full_disk):
    out = tmp_path / "diagram"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    (out / "hopf.csv").write_text("previous diagram")
    full_disk(3)
    result = run_cli(*HOPF, "--out", out)
    assert result.exit_code == 2, result.output
    assert names(out) == ["hopf.csv", "notes.txt"]
    assert (out / "hopf.csv").read_text() == "previous diagram" and (out / "notes.txt").read_text() == "mine"


def test_hopf_not_established_keeps_the_written_diagram(run_cli, tmp_path):
    """A speed the path does not establish (10 orbits a branch reach no fold) is exit 3 after the
    diagram is written on purpose: the folder and its three files stay."""
    out = tmp_path / "diagram"
    result = run_cli(*HOPF, "--out", out)
    assert result.exit_code == 3, result.output
    assert "the diagram is written" in result.stderr
    assert names(out) == ["hopf.csv", "hopf.json", "hopf.png"]


# --------------------------------------------------------------------------------------------
# comfort --out DIR
# --------------------------------------------------------------------------------------------

@pytest.mark.parametrize("n, file", [(2, "accelerations.csv"), (3, "comfort.png")])
def test_comfort_full_disk_removes_the_folder_it_made(run_cli, tmp_path, full_disk, n, file):
    out = tmp_path / "ride"
    full_disk(n)
    result = run_cli(*COMFORT, "--out", out)
    assert result.exit_code == 2, result.output
    one_disk_full_line(result.stderr, file)
    assert "none of the outputs was written" in result.stderr
    assert not out.exists() and names(tmp_path) == []


def test_comfort_full_disk_leaves_an_existing_folder_as_it_was(run_cli, tmp_path, full_disk):
    out = tmp_path / "ride"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    full_disk(3)
    assert run_cli(*COMFORT, "--out", out).exit_code == 2
    assert names(out) == ["notes.txt"] and (out / "notes.txt").read_text() == "mine"


def test_comfort_writes_its_folder(run_cli, tmp_path):
    out = tmp_path / "ride"
    result = run_cli(*COMFORT, "--out", out)
    assert result.exit_code == 0, result.output
    assert names(out) == ["accelerations.csv", "comfort.json", "comfort.png"]


# --------------------------------------------------------------------------------------------
# The full disk's message
# --------------------------------------------------------------------------------------------

def test_a_full_disk_in_write_together_is_said_once(tmp_path, full_disk):
    """A file of several written together through atomic_write: one sentence, the target's name
    (not its temporary's), the reason once, the fix; and neither file is left."""
    full_disk(2)
    first, second = tmp_path / "a.csv", tmp_path / "b.json"
    jobs = [(path, lambda p: railsim.output.atomic_write(p, lambda h: h.write(b"x"))) for path in (first, second)]
    with pytest.raises(RailsimOutputError) as caught:
        railsim.output.write_together(jobs)
    message = str(caught.value)
    one_disk_full_line(message, second)
    assert ".partial" not in message and names(tmp_path) == []


def test_a_full_disk_on_one_file_names_the_fix(tmp_path, full_disk):
    full_disk(1)
    path = tmp_path / "a.csv"
    with pytest.raises(RailsimOutputError) as caught:
        railsim.output.write_csv(path, ["x"], [[1.0]])
    one_disk_full_line(str(caught.value), path)
    assert "nothing was written" in str(caught.value) and names(tmp_path) == []


# --------------------------------------------------------------------------------------------
# Sweep stores: 0666 less the umask, like every other output (docs/guide/getting-started.md,
# "Exit statuses and outputs")
# --------------------------------------------------------------------------------------------

@pytest.mark.parametrize("mask, mode", [(0o022, 0o644), (0o077, 0o600), (0o002, 0o664)])
def test_a_new_store_has_the_mode_of_a_plain_open(tmp_path, mask, mode):
    from railsim.sweep.store import Store
    from tests.test_store import make_meta

    path = tmp_path / "sweep.db"
    old = os.umask(mask)
    try:
        Store.open(path, make_meta()).close()
    finally:
        os.umask(old)
    assert path.stat().st_mode & 0o777 == mode


def test_a_folder_the_full_disk_cannot_take_is_one_message(run_cli, tmp_path, monkeypatch):
    """The disk fills before the folder itself is made: exit 2, one line naming it, and the fix."""
    out = tmp_path / "ride"
    real = Path.mkdir

    def mkdir(self, *args, **kwargs):
        if self == out:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real(self, *args, **kwargs)

    monkeypatch.setattr(Path, "mkdir", mkdir)
    result = run_cli(*COMFORT, "--out", out)
    assert result.exit_code == 2, result.output
    one_disk_full_line(result.stderr, out)
    assert names(tmp_path) == []


def test_a_move_that_fails_after_another_says_which_was_written(tmp_path, monkeypatch):
    """All files are written before any is moved into place; should the second move fail, the
    message does not claim that nothing was written: it names the file that was."""
    real, count = os.replace, [0]

    def replace(source, target):
        count[0] += 1
        if count[0] == 2:
            raise OSError(errno.EIO, os.strerror(errno.EIO))
        return real(source, target)

    monkeypatch.setattr(railsim.output.os, "replace", replace)
    first, second = tmp_path / "a.csv", tmp_path / "b.csv"
    with pytest.raises(RailsimOutputError) as caught:
        railsim.output.write_together([(p, lambda q: Path(q).write_text("x")) for p in (first, second)])
    message = str(caught.value)
    assert f"cannot write '{second}'" in message and f"only {first} written" in message
    assert "none of the outputs" not in message and names(tmp_path) == ["a.csv"]


def test_comfort_failing_late_makes_no_folder(run_cli, tmp_path, monkeypatch):
    """A verdict the tolerance check does not establish (exit 3), found after the runs: no folder."""
    import railsim.cli.comfort
    from railsim.errors import SimulationFailed

    def flipped(*args, **kwargs):
        raise SimulationFailed("with the passive damper the verdict uic518_ok changes with the tolerances")

    monkeypatch.setattr(railsim.cli.comfort, "tolerance_check", flipped)
    out = tmp_path / "ride"
    result = run_cli(*COMFORT[:-1], "--out", out)  # with the tolerance check
    assert result.exit_code == 3, result.output
    assert "changes with the tolerances" in result.stderr and names(tmp_path) == []
