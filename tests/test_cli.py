"""The railsim command line: each command, and bad input answered with one message and exit 2."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import scipy.io

from railsim.linear.stability import linear_critical_speed

ROOT = Path(__file__).resolve().parent.parent


def test_critical_speed_json_matches_library(run_cli, table1):
    result = run_cli("critical-speed", "--linear", "--json")
    assert result.exit_code == 0
    data = json.loads(result.stdout)
    expected = linear_critical_speed(table1)
    assert data["linear_critical_speed_kmh"] == pytest.approx(expected.speed_kmh, abs=1e-9)
    assert data["linear_critical_speed_ms"] * 3.6 == pytest.approx(data["linear_critical_speed_kmh"], rel=1e-12)
    assert data["frequency_hz"] == pytest.approx(expected.mode.frequency_hz, rel=1e-9)
    assert data["dominant_bodies"] == list(expected.mode.dominant_bodies)


def test_critical_speed_text_and_stable_range(run_cli):
    assert "linear critical speed" in run_cli("critical-speed", "--linear").stdout
    result = run_cli("critical-speed", "--linear", "--vmax", "100")  # 215.27 km/h lies above the range: exit 3
    assert result.exit_code == 3 and "stable up to 100 km/h" in result.output and "raise --vmax" in result.output
    document = json.loads(run_cli("critical-speed", "--linear", "--vmax", "100", "--json").stdout)
    assert document["found"] is False and document["linear_critical_speed_kmh"] is None


def test_set_override_moves_the_answer(run_cli):
    base = json.loads(run_cli("critical-speed", "--json").stdout)["linear_critical_speed_kmh"]
    damped = json.loads(run_cli("critical-speed", "--json", "--set", "rho_oy=20e3").stdout)
    assert damped["linear_critical_speed_kmh"] != pytest.approx(base, abs=0.1)


def test_params_lists_units_and_defaults(run_cli):
    out = run_cli("params").stdout
    assert "k_oy" in out and "N/m" in out and "default: chi * Q" in out
    assert "1e+06" in run_cli("params", "--set", "k_oy=1e6").stdout


def test_eig_text_and_json(run_cli):
    text = run_cli("eig", "--speed", 250).stdout
    assert "UNSTABLE" in text  # above the linear critical speed
    data = json.loads(run_cli("eig", "--speed", 100, "--json").stdout)
    assert data["speed_ms"] == pytest.approx(100 / 3.6)
    assert all(m["real"] < 0 for m in data["modes"])  # below it


@pytest.mark.parametrize("suffix", [".npz", ".mat"])
def test_linearize_files(run_cli, tmp_path, suffix):
    path = tmp_path / f"lin{suffix}"
    assert run_cli("linearize", "--speed", 200, "--out", path).exit_code == 0
    data = dict(np.load(path)) if suffix == ".npz" else scipy.io.loadmat(path)
    assert data["M"].shape == data["K"].shape == data["C"].shape == (17, 17)
    # B: 4 track inputs, 2 damper forces, then a curvature and a cant under each of the 7 bodies
    assert data["A"].shape == (34, 34) and data["B"].shape == (17, 4 + 2 + 2 * 7)
    assert [str(s).strip() for s in data["dofs"]][:3] == ["y_c", "psi_c", "phi_c"]
    # A is assembled from M, C, K (Eq. 17) to round-off.
    Minv = np.linalg.inv(data["M"])
    np.testing.assert_allclose(data["A"][17:, :17], -Minv @ data["K"], rtol=1e-12, atol=1e-9)


def test_rootlocus_writes_a_png(run_cli, tmp_path):
    path = tmp_path / "rl.png"
    result = run_cli("rootlocus", "--vmin", 50, "--vmax", 300, "--points", 20, "--out", path)
    assert result.exit_code == 0
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


SPEED_RANGE = "expected a speed from 1 to 1000 km/h"
BAD = [
    (["eig", "--speed", "0"], SPEED_RANGE),
    (["eig", "--speed", "-50"], SPEED_RANGE),
    (["eig", "--speed", "nan"], SPEED_RANGE),
    (["critical-speed", "--vmin", "0"], SPEED_RANGE),
    (["critical-speed", "--vmin", "300", "--vmax", "100"], "vmax > vmin"),
    (["eig", "--speed", "100", "--set", "k_yo=1e6"], "did you mean"),
    (["eig", "--speed", "100", "--set", "k_oy=abc"], "not a number"),
    (["eig", "--speed", "100", "--set", "k_oy=nan"], "not finite"),
    (["eig", "--speed", "100", "--set", "k_oy=inf"], "not finite"),
    (["eig", "--speed", "100", "--set", "m_o=0"], "must be >= 1 kg"),
    (["eig", "--speed", "100", "--set", "I_bz=-1"], "must be >= 0.01 kg m^2"),
    (["eig", "--speed", "100", "--set", "k_cy=-1"], "plausible range of a stiffness"),
    (["eig", "--speed", "100", "--set", "Q=-1"], "plausible range of a wheel load"),
    (["eig", "--speed", "100", "--params", "missing.toml"], "does not exist"),
    # Absurd magnitudes: eigenvalues of 1e140..1e288 and matrix entries of 1e307 were printed.
    (["eig", "--speed", "1e300"], SPEED_RANGE),
    (["eig", "--speed", "1e-300"], SPEED_RANGE),
    (["eig", "--speed", "100", "--set", "k_oy=1e300"], "[0, 1e+10] N/m"),
    (["eig", "--speed", "100", "--set", "m_c=1e-300"], "must be >= 1 kg"),
    (["linearize", "--speed", "1e-300", "--out", "lin.npz"], SPEED_RANGE),
    (["rootlocus", "--vmax", "1e300", "--out", "rl.png"], SPEED_RANGE),
    (["critical-speed", "--vmax", "1e300"], SPEED_RANGE),
]
@pytest.mark.parametrize("args, fragment", BAD)
def test_bad_input_exit_2(run_cli, args, fragment):
    result = run_cli(*args)
    assert result.exit_code == 2
    assert fragment in result.stderr and "Traceback" not in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1  # one clear message


def test_malformed_parameter_file(run_cli, tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text("[parameters]\nm_c = = 3\n")
    result = run_cli("params", "--params", path)
    assert result.exit_code == 2 and "not valid TOML" in result.stderr


@pytest.mark.parametrize("name", ["lin.txt", "no/such/folder/lin.npz"])
def test_bad_output_leaves_nothing(run_cli, tmp_path, name):
    path = tmp_path / name
    result = run_cli("linearize", "--speed", 100, "--out", path)
    assert result.exit_code == 2 and not path.exists()


def test_failed_run_writes_no_file(run_cli, tmp_path):
    """A parameter error found after the output path is checked still leaves no file."""
    path = tmp_path / "lin.npz"
    result = run_cli("linearize", "--speed", 100, "--out", path, "--set", "m_c=-1")
    assert result.exit_code == 2 and not path.exists() and not list(tmp_path.iterdir())


def test_console_script_exit_status():
    """The installed entry point itself (a real process) exits 2 without a traceback."""
    result = subprocess.run([sys.executable, "-m", "railsim.cli", "eig", "--speed", "-1"],
                            cwd=ROOT, capture_output=True, text=True)
    assert result.returncode == 2
    assert result.stderr.startswith("railsim: error:") and "Traceback" not in result.stderr


def _modes_real_parts(table1, speed):
    """Real parts of the eigenvalues of M s^2 + C s + K at ``speed`` [m/s], from the linearised matrices
    by scipy's generalized eigensolver (not the state matrix the search uses)."""
    import scipy.linalg

    from railsim.linear.matrices import linearize

    system = linearize(table1, speed)
    n = system.mass.shape[0]
    zero, eye = np.zeros((n, n)), np.eye(n)
    left = np.block([[zero, eye], [-system.stiffness, -system.damping]])
    right = np.block([[eye, zero], [zero, system.mass]])
    return scipy.linalg.eigvals(left, right).real


def test_unstable_at_vmin_is_no_critical_speed(run_cli, table1):
    """220 km/h lies above the crossing: not a critical speed, but exit 3 with found false and a null speed."""
    assert _modes_real_parts(table1, 220 / 3.6).max() > 0  # independently: unstable at 220 km/h
    result = run_cli("critical-speed", "--linear", "--vmin", 220, "--json")
    assert result.exit_code == 3
    data = json.loads(result.stdout)
    assert data["found"] is False and data["linear_critical_speed_kmh"] is None and data["unstable_at_vmin"]
    assert "already unstable at 220 km/h" in result.stderr and "lower --vmin" in result.stderr
    text = run_cli("critical-speed", "--linear", "--vmin", 220)
    assert text.exit_code == 3 and "already unstable" in text.stderr and "Traceback" not in text.stderr


def test_params_states_plausible_ranges(run_cli):
    out = run_cli("params").stdout
    assert "plausible range" in out and "[0, 1e+10] N/m" in out and "1 to 1000 km/h" in out


def test_parameter_file_with_a_number_as_source(run_cli, tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('[parameters]\nk_oy = { value = 885e3, unit = "N/m", source = 5 }\n')
    result = run_cli("params", "--params", path, "--set", "m_c=30760")
    assert result.exit_code == 2 and "must be text in quotes" in result.stderr
    assert "Traceback" not in result.stderr


def test_output_onto_a_folder_is_refused(run_cli, tmp_path):
    folder = tmp_path / "lin.npz"
    folder.mkdir()
    result = run_cli("linearize", "--speed", 100, "--out", folder)
    assert result.exit_code == 2 and "is a folder" in result.stderr and not list(folder.iterdir())


@pytest.mark.parametrize("mask, mode", [(0o022, 0o644), (0o077, 0o600), (0o002, 0o664)])
def test_outputs_keep_the_umask(run_cli, tmp_path, mask, mode):
    """A written file has the mode a plain open() gives it: 0666 less the umask, also when it replaces one."""
    import os

    path = tmp_path / "lin.npz"
    path.write_bytes(b"old")
    path.chmod(0o644)
    old = os.umask(mask)
    try:
        assert run_cli("linearize", "--speed", 100, "--out", path).exit_code == 0
    finally:
        os.umask(old)
    assert path.stat().st_mode & 0o777 == mode


@pytest.mark.parametrize("method", ["path", "brute", "ramp"])
def test_nonlinear_without_wheel_load_is_refused(run_cli, method):
    """Q = 0: the adhesion limit mu Q is 0, there is no creep force to hunt with."""
    result = run_cli("critical-speed", "--nonlinear", "--method", method, "--set", "Q=0")
    assert result.exit_code == 2 and "needs mu > 0 and Q > 0" in result.stderr
