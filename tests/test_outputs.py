"""Outputs into folders that cannot take them: read-only and full file systems (real tmpfs mounts).

root writes anywhere permission bits say no, so the folders here are file
systems that refuse the write themselves. Mounting needs root; elsewhere
these tests are skipped.
"""

import subprocess

import pytest


@pytest.fixture
def mounted(tmp_path):
    """``mounted(options)``: a fresh tmpfs with mount options, unmounted after the test."""
    folders = []

    def mount(options):
        folder = tmp_path / f"fs{len(folders)}"
        folder.mkdir()
        done = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(folder)], capture_output=True)
        if done.returncode != 0:
            pytest.skip(f"cannot mount a tmpfs here: {done.stderr.decode().strip()}")
        folders.append(folder)
        return folder

    yield mount
    for folder in folders:
        subprocess.run(["umount", str(folder)], capture_output=True)


def test_read_only_folder_refused_before_the_computation(run_cli, mounted):
    folder = mounted("ro,size=64k")
    result = run_cli("linearize", "--speed", 100, "--out", folder / "lin.npz")
    assert result.exit_code == 2
    assert "cannot write into folder" in result.stderr and "Read-only file system" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1


def test_full_disk_leaves_nothing(run_cli, mounted):
    """A 4 KiB file system takes the check's empty file but not the .mat file (about 25 KB)."""
    folder = mounted("size=4k")
    result = run_cli("linearize", "--speed", 100, "--out", folder / "lin.mat")
    assert result.exit_code == 2
    assert "No space left on device" in result.stderr and "nothing was written" in result.stderr
    assert list(folder.iterdir()) == []  # neither the file nor its temporary


def test_full_disk_keeps_the_old_file(run_cli, mounted):
    folder = mounted("size=4k")
    path = folder / "lin.mat"
    path.write_bytes(b"previous result")
    assert run_cli("linearize", "--speed", 100, "--out", path).exit_code == 2
    assert path.read_bytes() == b"previous result" and list(folder.iterdir()) == [path]
