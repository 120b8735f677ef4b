"""Time responses through a designed curve (simulate(..., geometry=...)) against the steady state and
closed forms."""

import numpy as np
import pytest

from railsim.curving.steady import steady_curving
from railsim.inputs.geometry import DesignedTrack
from railsim.inputs.track import PeriodicTrack
from railsim.parameters import load_parameter_set
from railsim.time.simulate import SimulationOptions, simulate

SPEED = 100 / 3.6  # [m/s]
CURVE = dict(radius=600.0, cant=0.1, transition=80.0, curve_length=600.0)  # the circle: s = 130 ... 730 m


@pytest.fixture(scope="module")
def through_the_curve():
    params = load_parameter_set()
    geometry = DesignedTrack.curve(**CURVE)
    return params, simulate(params, SimulationOptions(speed=SPEED, duration=720 / SPEED), geometry=geometry)


def test_the_run_settles_to_the_steady_state_in_the_circle(through_the_curve):
    # 570 m into the circle (20 s at 100 km/h) the run is the quasi-static equilibrium that
    # railsim.curving.steady solves directly, by Newton on the same equations: the two agree to what
    # is left of the entry's transient. Measured: y 9e-6, attack angle 9e-5, Q 3e-6, Y and sum Y
    # 2e-5, T gamma 4e-5 relative; the tolerances are 10x those.
    params, result = through_the_curve
    steady = steady_curving(params, CURVE["radius"], SPEED, CURVE["cant"])
    k = int(np.argmin(np.abs(result.distance - 700.0)))
    lateral = np.array([result[f"y_{i}"][k] for i in range(1, 5)])
    np.testing.assert_allclose(lateral, steady.lateral, rtol=1e-4)
    attack = -np.array([result[f"psi_{i}"][k] for i in range(1, 5)])  # a curve to the left
    np.testing.assert_allclose(attack, steady.attack_angle, rtol=1e-3)
    signals = result.wheel_rail
    for side, column in (("left", 0), ("right", 1)):
        np.testing.assert_allclose(signals[f"Q_{side}"][k], steady.wheel_loads[:, column], rtol=3e-5)
        np.testing.assert_allclose(signals[f"Y_{side}"][k], steady.lateral_forces[:, column], rtol=2e-4)
        np.testing.assert_allclose(signals[f"Tgamma_{side}"][k], steady.t_gamma[:, column], rtol=5e-4)
    np.testing.assert_allclose(-signals["sumY"][k], steady.sum_y, rtol=2e-4)  # toward the outer (right) rail


def test_each_body_reads_the_curve_at_its_own_place(through_the_curve):
    # In the entry transition the curvature rises linearly, kappa(s) = (s - 50) / (80 R) for
    # 50 <= s <= 130 m: bogie 1 at x = +l reads it at s + l, bogie 2 at s - l (Table 1's l = 8.6 m),
    # the cant ratio likewise (cant / 1.5 m). Exact up to rounding.
    params, result = through_the_curve
    s, l = result.distance, params["l"]
    inside = (s - l > 50) & (s + l < 130)
    for name, x in (("b1", l), ("b2", -l)):
        np.testing.assert_allclose(result[f"kappa_{name}"][inside], (s[inside] + x - 50) / (80 * 600.0), rtol=1e-12)
        np.testing.assert_allclose(result[f"cant_{name}"][inside], (s[inside] + x - 50) / 80 * 0.1 / 1.5, rtol=1e-12)


def test_a_flat_designed_track_is_the_straight_track():
    # A designed track of zero curvature and cant sets every curve input to 0, which is what the
    # straight track leaves in them: the same run, bit for bit (over a periodic irregularity).
    params = load_parameter_set()
    options = SimulationOptions(speed=150 / 3.6, duration=2.0)
    track = PeriodicTrack(amplitude=0.002, wavelength=30.0)
    flat = DesignedTrack(np.array([0.0, 100.0]), np.zeros(2), np.zeros(2))
    straight, designed = simulate(params, options, track), simulate(params, options, track, geometry=flat)
    np.testing.assert_array_equal(designed.q, straight.q)
    np.testing.assert_array_equal(designed.qd, straight.qd)


def test_a_curve_to_the_right_mirrors_one_to_the_left():
    # The lateral model is odd: the mirrored curve gives -q, and each wheel's loads and outward Y
    # change sides (rtol 1e-9: the same arithmetic up to signs, rounding apart).
    params = load_parameter_set()
    options = SimulationOptions(speed=SPEED, duration=6.0)
    left = simulate(params, options, geometry=DesignedTrack.curve(300.0, 0.05, 40.0, 100.0, straight_before=10.0))
    right = simulate(params, options, geometry=DesignedTrack.curve(300.0, 0.05, 40.0, 100.0, straight_before=10.0,
                                                                   direction="right"))
    np.testing.assert_allclose(right.q, -left.q, rtol=1e-9, atol=1e-13)
    np.testing.assert_allclose(right.wheel_rail["Q_left"], left.wheel_rail["Q_right"], rtol=1e-9)
    np.testing.assert_allclose(right.wheel_rail["Y_left"], left.wheel_rail["Y_right"], rtol=1e-9, atol=1e-6)


def test_at_rest_on_straight_track_each_wheel_carries_its_static_load():
    # Centred and at rest there is no creep and no transfer: Q = Q of Table 1 on every wheel, and the
    # cone's normal force pushes each rail outward by Q lam (Y/Q = lam = 0.14), exact up to rounding.
    params = load_parameter_set()
    result = simulate(params, SimulationOptions(speed=SPEED, duration=0.1))
    signals = result.wheel_rail
    for side in ("left", "right"):
        np.testing.assert_allclose(signals[f"Q_{side}"], params["Q"], rtol=1e-12)
        np.testing.assert_allclose(signals[f"YQ_{side}"], params["lam"], rtol=1e-12)
    assert np.max(np.abs(signals["sumY"])) < 1e-9


def test_simulate_runs_through_the_curve_of_the_command_line(run_cli, tmp_path):
    # The command line's curve is DesignedTrack.curve with 50 m straights: the CSV carries each
    # wheel's forces and each body's curve inputs, the same numbers as the library's run.
    out, figure = tmp_path / "run.csv", tmp_path / "forces.png"
    result = run_cli("simulate", "--speed", 100, "--duration", 8, "--radius", 600, "--cant", 100, "--transition", 80,
                     "--curve-length", 600, "--no-error-check", "--out", out, "--forces-plot", figure)
    assert result.exit_code == 0, result.stderr
    assert "wheel-rail: max Y/Q" in result.stdout and figure.stat().st_size > 0
    lines = [line for line in out.read_text().splitlines() if not line.startswith("#")]
    header = lines[0].split(",")
    table = np.loadtxt(lines[1:], delimiter=",")
    library = simulate(load_parameter_set(), SimulationOptions(speed=SPEED, duration=8.0),
                       geometry=DesignedTrack.curve(**CURVE))
    for name in ("Y_right_1", "Q_right_1", "YQ_left_4", "sumY_2", "Tgamma_left_1", "kappa_1", "cant_c", "distance"):
        np.testing.assert_allclose(table[:, header.index(name)], library[name], rtol=1e-9, atol=1e-12)


def test_simulate_reads_the_designed_track_from_a_file(run_cli, tmp_path):
    # A CSV with the curve of the command line's breakpoints gives the same run (exactly: the same
    # breakpoints), and bad geometry is refused with the line that holds it.
    path = tmp_path / "curve.csv"
    path.write_text("s_m,curvature_1pm,cant_mm\n0,0,0\n50,0,0\n130,0.0016666666666666668,100\n"
                    "730,0.0016666666666666668,100\n810,0,0\n860,0,0\n")
    args = ("simulate", "--speed", 100, "--duration", 3, "--no-error-check")
    from_file = run_cli(*args, "--geometry", path, "--out", tmp_path / "a.npz")
    from_options = run_cli(*args, "--radius", 600, "--cant", 100, "--transition", 80, "--curve-length", 600,
                           "--out", tmp_path / "b.npz")
    assert from_file.exit_code == from_options.exit_code == 0, from_file.stderr + from_options.stderr
    a, b = np.load(tmp_path / "a.npz"), np.load(tmp_path / "b.npz")
    np.testing.assert_array_equal(a["y_1"], b["y_1"])
    path.write_text("s_m,curvature_1pm,cant_mm\n0,0,0\n50,0.03,0\n")
    refused = run_cli(*args, "--geometry", path)
    assert refused.exit_code == 2 and "line 3" in refused.stderr, refused.stderr


@pytest.mark.parametrize("args, message", [
    (("--cant", 100), "--cant without --radius"),
    (("--radius", 20, "--curve-length", 100), "--radius 20: expected |radius| >= 50 m"),
    (("--radius", 600), "without --curve-length or --transition"),
    (("--radius", 600, "--curve-length", 100, "--cant", 250), "--cant 250: expected 0 to 200 mm"),
])
def test_simulate_refuses_a_bad_curve(run_cli, args, message):
    result = run_cli("simulate", "--speed", 100, "--duration", 1, *args)
    assert result.exit_code == 2 and message in result.stderr, result.stderr


def _held_in_the_circle(params, radius=800.0, kmh=90.0, cant=0.08):
    """A run in a circle (the whole track one arc) that starts at steady_curving's equilibrium; its
    largest drift [m, rad] from that equilibrium over 1 s."""
    from railsim.layout import sidecar

    steady = steady_curving(params, radius, kmh / 3.6, cant)
    names = sidecar(params.vehicle)
    circle = DesignedTrack(np.array([-100.0, 500.0]), np.full(2, 1 / radius), np.full(2, cant))
    initial = {**dict(zip(names["coordinates"], steady.q)), **dict(zip(names["internal"], steady.z))}
    run = simulate(params, SimulationOptions(speed=kmh / 3.6, duration=1.0, initial=initial), geometry=circle)
    assert run.success, run.message
    return float(np.max(np.abs(run.q - steady.q)))


# Each vehicle but the paper's car compiles its own time loop: those run in the full suite.
@pytest.mark.parametrize("vehicle", ["paper", *(pytest.param(name, marks=pytest.mark.slow) for name in (
    "paper-yaw-dampers", "bogie", "wheelset", "two-axle-wagon", "coco-locomotive", "jacobs-pair"))])
def test_every_vehicle_stays_at_its_equilibrium_in_the_circle(vehicle):
    # The time layer feeds each body its curvature and cant at its own place: started at the
    # steady state that Newton finds on the same equations, a run in an endless circle stays there
    # (x' = 0 at the equilibrium, to Newton's 1e-12 residual): drift below 1e-8 m over 1 s.
    assert _held_in_the_circle(load_parameter_set(vehicle=vehicle)) < 1e-8


@pytest.mark.slow  # compiles the car's time loop on contact tables
def test_the_car_on_real_profiles_stays_at_its_equilibrium_in_the_circle():
    # The same on S1002/UIC60 1:40 (the contact tables' form).
    from railsim.contact.geometry import contact_geometry
    from railsim.contact.tables import from_geometry

    params = load_parameter_set()
    assert _held_in_the_circle(params.with_contact(from_geometry(contact_geometry(), wheel_load=params["Q"]))) < 1e-8


def test_a_run_that_speeds_up_reads_the_curve_where_it_is():
    # With an acceleration the distance is s = v0 t + a t^2 / 2 (the time layer's), and each body
    # reads the designed track at s + x_b: the leading wheelset's curvature input is the clothoid's
    # kappa at that place, exactly up to rounding (R 400 m, transition 60 m from s = 20 m).
    params = load_parameter_set()
    curve = DesignedTrack.curve(400.0, cant=0.05, transition=60.0, curve_length=100.0, straight_before=20.0)
    options = SimulationOptions(speed=10.0, duration=6.0, acceleration=2.0)
    result = simulate(params, options, geometry=curve)
    s = 10.0 * result.time + result.time ** 2
    np.testing.assert_allclose(result.distance, s, rtol=1e-14)
    x1 = params["l"] + params["a"]  # the leading wheelset ahead of the carbody's centre
    np.testing.assert_allclose(result["kappa_1"], np.clip((s + x1 - 20.0) / 60.0, 0.0, 1.0) / 400.0, rtol=1e-12,
                               atol=1e-18)
