"""``railsim simulate`` through the command line: track kinds, result files, speed and initial
conditions, a diverging run (exit 3), and bad input answered with one message and exit 2."""

import json
import re

import numpy as np
import pytest
import scipy.io

from railsim.layout import coordinates
from railsim.time.wheel_rail import SIGNALS

SHORT = ("simulate", "--speed", 150, "--duration", 1)  # ~1 s simulated: ~50 ms a run once numba is cached
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
SUMMARY = re.compile(r"^finished: 1 s at 150 km/h, nonlinear model, dopri5, \d+ steps$")
MAX_Y1 = re.compile(r"max \|y_1\| = ([0-9.]+) mm")


def write_track_csv(path, positions, deviations, header="position_m,deviation_m"):
    lines = [header] + [f"{x},{eta}" for x, eta in zip(positions, deviations)]
    path.write_text("\n".join(lines) + "\n")
    return path


def measured_track(path):
    """A 3 mm, 20 m sine from 0 to 200 m every 0.5 m: the whole run at 150 km/h stays on the record."""
    x = np.arange(0.0, 200.5, 0.5)
    return write_track_csv(path, x, 0.003 * np.sin(2 * np.pi * x / 20.0))


def all_files(folder):
    return sorted(p.relative_to(folder) for p in folder.rglob("*"))


def expected_columns():
    names = coordinates()
    wheel_rail = {f"{signal}_{i}" for signal in SIGNALS for i in range(1, 5)}
    return ({"time", "speed", "distance"} | set(names) | {f"{n}_d" for n in names} | {f"{n}_dd" for n in names}
            | {f"eta_{i}" for i in range(1, 5)} | wheel_rail)


def load_result(path):
    """(columns: dict name -> array, metadata: dict) from a result file of any suffix."""
    suffix = path.suffix
    if suffix == ".csv":
        lines = path.read_text().splitlines()
        comments = [line for line in lines if line.startswith("#")]
        body = [line for line in lines if not line.startswith("#")]
        header = body[0].split(",")
        table = np.loadtxt(body[1:], delimiter=",", ndmin=2)
        meta = json.loads(comments[1][2:])  # "# {json}" follows the title comment
        return {name: table[:, k] for k, name in enumerate(header)}, meta
    if suffix == ".npz":
        with np.load(path) as data:
            arrays = {name: data[name] for name in data.files}
        meta = json.loads(str(arrays.pop("metadata")))
        return {k: v.ravel() for k, v in arrays.items()}, meta
    data = scipy.io.loadmat(path)
    meta = json.loads(str(data.pop("metadata")[0]))
    return {k: np.asarray(v).ravel() for k, v in data.items() if not k.startswith("__")}, meta


# --------------------------------------------------------------------------------------------
# Runs on each track kind
# --------------------------------------------------------------------------------------------

TRACKS = {
    "straight": [],
    "periodic": ["--track", "periodic", "--amplitude", 0.003, "--wavelength", 20],
    "bump": ["--track", "bump", "--height", 0.005, "--length", 10, "--distance", 5],
    "psd": ["--track", "psd", "--spectrum", "erri-low", "--seed", 1, "--track-length", 200],
    "file": ["--track", "file", "--track-file", "{csv}"],
}


@pytest.mark.parametrize("kind", TRACKS)
def test_each_track_kind_runs(run_cli, tmp_path, kind):
    csv = measured_track(tmp_path / "track.csv")
    args = [str(csv) if a == "{csv}" else a for a in TRACKS[kind]]
    result = run_cli(*SHORT, *args)
    assert result.exit_code == 0, result.stderr
    lines = result.stdout.splitlines()
    assert SUMMARY.match(lines[0]), lines[0]
    y1_mm = float(MAX_Y1.search(result.stdout).group(1))
    if kind == "straight":
        assert y1_mm == 0.0  # a perfect track, centred start: nothing moves
    else:
        assert y1_mm > 0.1  # the irregularity reaches the wheelsets (each is a few mm)
    assert "Traceback" not in result.stderr


# --------------------------------------------------------------------------------------------
# Result files and the figure
# --------------------------------------------------------------------------------------------

@pytest.mark.parametrize("suffix", [".csv", ".npz", ".mat"])
def test_out_writes_every_signal_and_metadata(run_cli, tmp_path, suffix):
    path = tmp_path / f"run{suffix}"
    result = run_cli(*SHORT, *TRACKS["periodic"], "--out", path)
    assert result.exit_code == 0, result.stderr
    assert f"wrote {path}" in result.stdout
    columns, meta = load_result(path)
    assert len(coordinates()) == 17
    assert set(columns) == expected_columns()  # time, speed, 17 q, 17 q_d, 17 q_dd, eta_1..eta_4, distance, Y_left_1 ...
    assert {"y_c", "psi_c", "phi_c", "y_1", "psi_1", "y_4"} <= set(columns)
    time = columns["time"]
    assert time[0] == 0.0  # the first data row is the initial state
    assert time[-1] == pytest.approx(1.0)
    assert len(time) == 201  # 200 Hz default sample rate over 1 s, both ends included
    assert all(len(v) == len(time) for v in columns.values())
    assert np.all(np.isfinite(np.column_stack(list(columns.values()))))
    # The track under the leading wheelset is the periodic input, 3 mm amplitude.
    assert np.max(np.abs(columns["eta_1"])) == pytest.approx(0.003, rel=1e-3)
    assert {"parameters", "options", "track", "status"} <= set(meta)
    assert meta["parameter_set"] == "table1"
    assert meta["track"]["kind"] == "periodic"
    assert meta["status"] == 0
    assert meta["parameters"]["mu"] == pytest.approx(0.3)
    assert meta["options"]["speed"] == pytest.approx(150 / 3.6)
    assert meta["options"]["duration"] == 1.0
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]  # atomic write cleaned up


def test_npz_metadata_names_parameter_set_and_track(run_cli, tmp_path):
    path = tmp_path / "bump.npz"
    assert run_cli(*SHORT, *TRACKS["bump"], "--out", path).exit_code == 0
    with np.load(path) as data:
        meta = json.loads(str(data["metadata"]))  # a JSON string, no pickle needed
    assert meta["parameter_set"] == "table1"
    assert meta["track"]["kind"] == "bump"
    assert meta["track"]["height_m"] == 0.005 and meta["track"]["distance_m"] == 5.0


def test_plot_writes_a_png(run_cli, tmp_path):
    path = tmp_path / "response.png"
    result = run_cli(*SHORT, *TRACKS["periodic"], "--plot", path)
    assert result.exit_code == 0, result.stderr
    assert f"wrote {path}" in result.stdout
    assert path.read_bytes()[:8] == PNG_SIGNATURE


# --------------------------------------------------------------------------------------------
# Speed and initial conditions
# --------------------------------------------------------------------------------------------

@pytest.mark.parametrize("start, end", [(150, 100), (100, 150)])
def test_final_speed_changes_the_speed_linearly(run_cli, tmp_path, start, end):
    path = tmp_path / "ramp.npz"
    result = run_cli("simulate", "--speed", start, "--final-speed", end, "--duration", 1, "--out", path)
    assert result.exit_code == 0, result.stderr
    assert f"at {start} to {end} km/h" in result.stdout
    columns, _ = load_result(path)
    time, speed = columns["time"], columns["speed"]
    v0, v1 = start / 3.6, end / 3.6  # the speed column is in m/s
    assert speed[0] == pytest.approx(v0, rel=1e-12)
    assert speed[-1] == pytest.approx(v1, rel=1e-12)
    np.testing.assert_allclose(speed, v0 + (v1 - v0) * time / 1.0, rtol=1e-12)


def test_constant_speed_by_default(run_cli, tmp_path):
    path = tmp_path / "constant.npz"
    assert run_cli(*SHORT, "--out", path).exit_code == 0
    columns, _ = load_result(path)
    assert np.all(columns["speed"] == pytest.approx(150 / 3.6, rel=1e-12))


def test_initial_offset_of_wheelset_1(run_cli, tmp_path):
    path = tmp_path / "hunt.npz"
    result = run_cli(*SHORT, "--initial", "y_1=0.005", "--out", path)
    assert result.exit_code == 0, result.stderr
    columns, meta = load_result(path)
    assert columns["y_1"][0] == 0.005  # the given value, stored as is
    assert columns["y_2"][0] == 0.0 and columns["y_1_d"][0] == 0.0  # the others start at 0
    assert meta["options"]["initial"] == {"y_1": 0.005}
    assert not np.allclose(columns["y_1"], 0.005)  # it was free to move: a real initial condition
    assert float(MAX_Y1.search(result.stdout).group(1)) == pytest.approx(5.0, abs=0.5)


# --------------------------------------------------------------------------------------------
# A diverging run: exit 3, its status and time, nothing written
# --------------------------------------------------------------------------------------------

def test_linear_above_critical_speed_diverges(run_cli, tmp_path):
    # Table 1's linear critical speed is about 215 km/h: at 300 km/h the linear model grows without bound.
    out, plot = tmp_path / "run.npz", tmp_path / "run.png"
    result = run_cli("simulate", "--speed", 300, "--duration", 10, "--linear", "--initial", "y_1=0.005",
                     "--out", out, "--plot", plot)
    assert result.exit_code == 3
    assert "diverged" in result.stderr and "t =" in result.stderr
    when = float(re.search(r"t = ([0-9.]+) s", result.stderr).group(1))
    assert 0 < when < 10  # it stopped before the end of the run
    assert "Traceback" not in result.stderr
    assert "wrote" not in result.stdout
    assert not out.exists() and not plot.exists()
    assert list(tmp_path.iterdir()) == []  # no temporary file left either


def test_nonlinear_at_the_same_speed_does_not_diverge(run_cli):
    """The flange holds the nonlinear model above the critical speed: the same start finishes."""
    result = run_cli("simulate", "--speed", 300, "--duration", 1, "--initial", "y_1=0.005")
    assert result.exit_code == 0, result.stderr
    assert result.stdout.startswith("finished")


# --------------------------------------------------------------------------------------------
# Bad input: exit 2, one message naming the value, no traceback, no file
# --------------------------------------------------------------------------------------------

BAD_CSV = {
    "unsorted.csv": "x,eta\n0,0\n1,0.001\n3,0.002\n2,0.001\n4,0\n",
    "nan.csv": "x,eta\n0,0\n1,nan\n2,0.002\n3,0.001\n4,0\n",
    "few.csv": "x,eta\n0,0\n1,0.001\n2,0\n",
}

BAD = [
    (["--duration", 0], "--duration 0"),
    (["--duration", -1], "--duration -1"),
    (["--duration", "nan"], "--duration nan"),
    (["--speed", 0], "--speed 0"),
    (["--speed", -100], "--speed -100"),
    (["--final-speed", -10], "--final-speed -10"),
    (["--speed", 100, "--final-speed", 0], "--final-speed 0"),  # decelerating to a stop within the run
    (["--initial", "nosuch=1"], "nosuch"),
    (["--initial", "y_1=abc"], "abc"),
    (["--initial", "y_1=nan"], "y_1 = nan"),
    (["--rtol", 0], "rtol = 0"),
    (["--atol", -1], "atol = -1"),
    (["--sample-rate", 0], "sample_rate = 0"),
    (["--track", "periodic", "--amplitude", 0.003], "missing wavelength"),
    (["--track", "periodic", "--amplitude", 0.003, "--wavelength", 0], "wavelength = 0"),
    (["--track", "bump", "--height", 0.005, "--length", 10, "--amplitude", 0.01], "'amplitude'"),
    (["--track", "psd", "--spectrum", "nosuch"], "'nosuch'"),
    (["--track", "psd", "--spectrum", "erri-low", "--band", "3,x"], "'3,x'"),
    (["--track", "file", "--track-file", "{tmp}/missing.csv"], "missing.csv' does not exist"),
    (["--track", "file", "--track-file", "{tmp}/unsorted.csv"], "position 2 m comes after 3 m"),
    (["--track", "file", "--track-file", "{tmp}/nan.csv"], "is nan"),
    (["--track", "file", "--track-file", "{tmp}/few.csv"], "has 3 data points"),
    (["--out", "{tmp}/x.txt"], "x.txt"),
    (["--out", "{tmp}/no/such/folder/x.csv"], "does not exist"),
    (["--plot", "{tmp}/x.jpg"], "x.jpg"),
    (["--set", "mu=0"], "mu = 0"),  # the nonlinear model needs mu > 0
    # Q = 0 passes the parameter checks but not the nonlinear model's (adhesion limit mu Q): refused
    # before the progress bar starts, so its label does not make a second line.
    (["--set", "Q=0"], "Q = 0"),
]


def _bad_args(args, tmp_path):
    args = [str(a).replace("{tmp}", str(tmp_path)) for a in args]
    base = [] if "--speed" in args else ["--speed", 150]
    base += [] if "--duration" in args else ["--duration", 1]
    writes = [] if ("--out" in args or "--plot" in args) else [
        "--out", str(tmp_path / "result.npz"), "--plot", str(tmp_path / "result.png")]
    return ["simulate", *base, *args, *writes]


@pytest.mark.parametrize("args, fragment", BAD, ids=lambda v: " ".join(map(str, v)) if isinstance(v, list) else None)
def test_bad_input_exit_2(run_cli, tmp_path, args, fragment):
    for name, text in BAD_CSV.items():
        (tmp_path / name).write_text(text)
    before = all_files(tmp_path)
    result = run_cli(*_bad_args(args, tmp_path))
    assert result.exit_code == 2, (result.stdout, result.stderr)
    assert fragment in result.stderr  # the message names the offending value
    assert result.stderr.startswith("railsim: error:") and "Traceback" not in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1  # one clear message
    assert result.stdout == ""  # no summary of a run that did not happen
    assert all_files(tmp_path) == before  # nothing written, not even a temporary file


@pytest.mark.parametrize("args", [["--duration", 0.001], ["--sample-rate", 0.1]])
def test_run_shorter_than_one_sample_is_refused(run_cli, tmp_path, args):
    """No output interval after t = 0 (it once crashed in np.concatenate with a traceback)."""
    result = run_cli(*_bad_args(args, tmp_path))
    assert result.exit_code == 2
    assert "sample" in result.stderr and "Traceback" not in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
    assert all_files(tmp_path) == []


@pytest.mark.parametrize("value", ["y_1=abc", "y_1"])
def test_initial_message_names_its_option(run_cli, value):
    result = run_cli(*SHORT, "--initial", value)
    assert result.exit_code == 2
    assert "--initial" in result.stderr and "--set" not in result.stderr  # the option the user typed


def test_track_option_without_its_track_is_refused(run_cli):
    # Forgetting "--track periodic" must not give a silent run on a perfect track.
    result = run_cli(*SHORT, "--amplitude", 0.003, "--wavelength", 20)
    assert result.exit_code == 2
    assert "amplitude" in result.stderr


def test_bad_input_is_cheap(run_cli, tmp_path):
    """The output paths are checked before the run: a bad --out costs no simulation (and no file)."""
    out = tmp_path / "x.txt"
    result = run_cli("simulate", "--speed", 150, "--duration", 600, "--out", out)
    assert result.exit_code == 2 and not out.exists()
    assert "simulating" not in result.stderr  # refused before the progress bar started
