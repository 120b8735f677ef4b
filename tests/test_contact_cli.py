"""``railsim profile``, ``contact-geometry`` and ``conicity``: outputs, JSON shape, bad input exits 2."""

import csv
import json

import numpy as np
import pytest

from railsim.contact.profiles import read_profile


def test_conicity_json_from_the_builtin_pair(run_cli):
    result = run_cli("conicity", "--wheel", "S1002", "--rail", "UIC60-1:40", "--rail-inclination", "1:40",
                     "--gauge", 1435, "--flange-back", 1360, "--wheel-radius", 0.46, "--amplitudes", "1:5:1", "--json")
    assert result.exit_code == 0, result.stderr
    document = json.loads(result.stdout)
    assert document["amplitude_mm"] == [1.0, 2.0, 3.0, 4.0, 5.0]
    values = document["equivalent_conicity"]
    assert len(values) == 5 and all(isinstance(v, float) for v in values)
    assert document["at_3mm"]["integration"] == pytest.approx(document["equivalent_conicity"][2])


def test_conicity_from_a_delta_r_table_with_an_amplitude_beyond_it(run_cli, tmp_path):
    path = tmp_path / "dr.csv"
    y = np.linspace(-10, 10, 201)
    path.write_text("y_mm,delta_r_mm\n" + "\n".join(f"{a:.6f},{2 * 0.2 * a:.9f}" for a in y) + "\n")
    result = run_cli("conicity", "--delta-r", path, "--amplitudes", "2:12:5", "--json")
    assert result.exit_code == 0, result.stderr
    document = json.loads(result.stdout)
    assert document["amplitude_mm"] == [2.0, 7.0, 12.0]
    assert document["equivalent_conicity"][:2] == pytest.approx([0.2, 0.2], rel=1e-9)
    assert document["equivalent_conicity"][2] is None
    assert "amplitude 12 mm" in result.stderr and "leaves the Δr table" in result.stderr


def test_contact_geometry_writes_its_table_and_figure(run_cli, tmp_path):
    table, figure = tmp_path / "g.csv", tmp_path / "g.png"
    result = run_cli("contact-geometry", "--ymax", 8, "--step", 0.5, "--wheel-load", 56, "--out", table,
                     "--plot", figure)
    assert result.exit_code == 0, result.stderr
    assert figure.stat().st_size > 10000
    rows = list(csv.DictReader(line for line in table.read_text().splitlines() if not line.startswith("#")))
    assert len(rows) == 33
    for column in ("y_mm", "r_left_mm", "r_right_mm", "delta_r_mm", "contact_angle_left_rad",
                   "contact_angle_right_rad", "roll_rad", "two_point", "f11_left_N", "hertz_a_left_mm"):
        assert column in rows[0]
    centre = next(r for r in rows if float(r["y_mm"]) == 0)
    assert float(centre["delta_r_mm"]) == 0 and float(centre["r_left_mm"]) == pytest.approx(460, abs=1)
    assert "y positive to the left" in table.read_text().splitlines()[0]


def test_contact_geometry_netcdf(run_cli, tmp_path):
    import xarray as xr

    path = tmp_path / "g.nc"
    result = run_cli("contact-geometry", "--ymax", 2, "--step", 0.5, "--out", path)
    assert result.exit_code == 0, result.stderr
    ds = xr.open_dataset(path, engine="scipy")
    assert list(ds["y_mm"].values) == [-2, -1.5, -1, -0.5, 0, 0.5, 1, 1.5, 2]
    assert "delta_r_mm" in ds and "delta_r = r_left - r_right" in ds.attrs["sign_convention"]


def test_profile_summary_and_plot(run_cli, tmp_path):
    figure = tmp_path / "pair.png"
    result = run_cli("profile", "--plot", figure, "--json")
    assert result.exit_code == 0, result.stderr
    info = json.loads(result.stdout)
    assert info["rail"]["inclination"] == "1:40" and info["wheel"]["flange_height_mm"] == pytest.approx(28, abs=0.1)
    assert figure.stat().st_size > 5000


def wheel_csv(path, rows):
    path.write_text("lateral_mm,vertical_mm\n" + "\n".join(rows) + "\n")
    return path


@pytest.mark.parametrize("edit, fragment", [
    (lambda rows: rows[:4], "4 points; at least 10"),
    (lambda rows: rows[:30] + ["nan,1.0"] + rows[31:], "point 31 is not a finite number"),
    (lambda rows: rows[:50] + [rows[40]] + rows[51:], "turns back at point 51"),
])
def test_a_malformed_profile_exits_2_with_one_message(run_cli, tmp_path, edit, fragment):
    wheel = read_profile("S1002")
    rows = [f"{a * 1e3:.6f},{b * 1e3:.6f}" for a, b in zip(wheel.lateral, wheel.vertical)]
    out = tmp_path / "g.csv"
    result = run_cli("contact-geometry", "--wheel", wheel_csv(tmp_path / "bad.csv", edit(rows)), "--out", out)
    assert result.exit_code == 2
    assert fragment in result.stderr and result.stderr.count("\n") == 1
    assert not out.exists() and not [p for p in tmp_path.iterdir() if p.name.startswith(".")]


def test_profiles_in_metres_stated_as_mm_exit_2(run_cli, tmp_path):
    wheel = read_profile("S1002")
    path = wheel_csv(tmp_path / "m.csv", [f"{a:.9f},{b:.9f}" for a, b in zip(wheel.lateral, wheel.vertical)])
    result = run_cli("conicity", "--wheel", path, "--json")
    assert result.exit_code == 2 and "state --units m" in result.stderr
    assert run_cli("conicity", "--wheel", path, "--units", "m", "--amplitudes", "3:3:1", "--json").exit_code == 0


@pytest.mark.parametrize("args, fragment", [
    (("conicity", "--delta-r", "nosuch.csv"), "no such file"),
    (("conicity", "--amplitudes", "3:1:1"), "--amplitudes '3:1:1'"),
    (("conicity", "--gauge", 14.35), "--gauge 14.35"),
    (("contact-geometry", "--ymax", 10, "--step", 0.3), "the step must divide the range"),
    (("profile", "--wheel", "UIC60-1:40"), "built-in rail profile"),
])
def test_bad_options_exit_2(run_cli, args, fragment):
    result = run_cli(*args)
    assert result.exit_code == 2 and fragment in result.stderr


def test_delta_r_and_profiles_together_are_refused(run_cli, tmp_path):
    path = tmp_path / "dr.csv"
    path.write_text("y_mm,delta_r_mm\n-1,-0.1\n0,0\n1,0.1\n")
    result = run_cli("conicity", "--delta-r", path, "--wheel", "S1002")
    assert result.exit_code == 2 and "either a Δr table or a profile pair" in result.stderr


def test_every_linear_command_runs_on_the_profiles(run_cli, tmp_path):
    """eig, rootlocus and linearize take the same vehicle options as critical-speed: on S1002/UIC60 1:40
    the car's linear critical speed is the headline 145.41 km/h (tests/oracles/headline.py), its
    least damped mode at 130 km/h, below it, is stable and at 170 km/h, above it, unstable."""
    from tests.oracles.headline import S1002_LINEAR_CRITICAL

    locus = run_cli("rootlocus", "--contact", "--points", "20", "--out", tmp_path / "rl.png")
    assert locus.exit_code == 0 and f"linear critical speed {S1002_LINEAR_CRITICAL:.2f} km/h" in locus.output
    below = json.loads(run_cli("eig", "--speed", "130", "--contact", "--json").stdout)
    above = json.loads(run_cli("eig", "--speed", "170", "--contact", "--json").stdout)
    assert below["vehicle"] == "paper-contact" and "S1002" in below["contact_tables"]  # its provenance
    cone = json.loads(run_cli("eig", "--speed", "200", "--conicity-at", "3", "--json").stdout)
    assert cone["vehicle"] == "paper" and cone["contact_tables"] is None  # cones of the pair's conicity
    assert below["modes"][0]["real"] < 0 < above["modes"][0]["real"]
    written = run_cli("linearize", "--speed", "130", "--contact", "--out", tmp_path / "lin.npz")
    assert written.exit_code == 0
    saved = np.load(tmp_path / "lin.npz")
    assert str(saved["vehicle"]) == "paper-contact"
    assert np.max(np.linalg.eigvals(saved["A"]).real) < 0
    run_cli("linearize", "--speed", "130", "--out", tmp_path / "cones.npz")
    assert not np.allclose(np.load(tmp_path / "cones.npz")["K"], saved["K"])  # the tables' contact, not lam's


@pytest.mark.parametrize("command", [["simulate", "--speed", "100", "--duration", "0.5"],
                                     ["eig", "--speed", "100"], ["hopf", "--out", "{tmp}/hopf"],
                                     ["comfort", "--duration", "10"],
                                     ["linearize", "--speed", "100", "--out", "{tmp}/lin.npz"],
                                     ["rootlocus", "--out", "{tmp}/rl.png"], ["warm-up"]], ids=lambda c: c[0])
def test_profile_options_without_contact_are_refused_by_every_command(run_cli, tmp_path, command):
    """One definition of the vehicle options: a profile option alone does nothing, on any command, and
    nothing is written."""
    result = run_cli(*[arg.format(tmp=tmp_path) for arg in command], "--gauge", "1430")
    assert result.exit_code == 2 and "without --contact or --conicity-at do nothing" in result.output
    assert not any(tmp_path.iterdir())


@pytest.mark.slow  # the car's time loop on contact tables: its own kernels
def test_simulate_and_comfort_run_on_the_profiles(run_cli, tmp_path):
    """simulate and comfort take --contact too. A run records that it ran the car's contact-table form
    on S1002/UIC60; a wheelset displaced by 3 mm keeps hunting at 160 km/h, above the profiles'
    nonlinear critical speed (145.40 km/h by path, the linear one 145.41 km/h), and dies down at
    100 km/h, below it. (At 190 km/h the wheelsets strike their flanges and the run is not
    established against a tighter one: exit 3.)"""

    def last_second(kmh):
        out = tmp_path / f"run{kmh}.csv"
        run = run_cli("simulate", "--speed", kmh, "--duration", "5", "--contact", "--initial", "y_1=0.003",
                      "--out", out)
        assert run.exit_code == 0, run.output
        lines = out.read_text().splitlines()
        meta = json.loads(lines[1].lstrip("# "))
        assert meta["vehicle"] == "paper-contact" and "S1002" in meta["contact_tables"]
        y_1 = np.loadtxt(out, delimiter=",", skiprows=3)[-200:, lines[2].split(",").index("y_1")]  # 200 Hz
        return np.max(np.abs(y_1))

    assert last_second(160) > 1e-3  # 1.34 mm measured
    assert last_second(100) < 1e-3
    comfort = run_cli("comfort", "--contact", "--track", "psd", "--spectrum", "erri-low", "--seed", "1",
                      "--track-length", "600", "--duration", "10", "--damper", "passive", "--json")
    assert comfort.exit_code == 0, comfort.output
    assert json.loads(comfort.stdout)["rms_lateral_acc"] > 0
