"""``railsim curving``: the library's equilibrium on the command line, its sweeps and its refusals."""

import json

import numpy as np
import pytest

from railsim.curving.steady import steady_curving
from railsim.parameters import load_parameter_set


def test_one_point_as_json_is_the_librarys(run_cli):
    # The same call twice: the JSON carries the library's numbers (exact up to the printing).
    result = run_cli("curving", "--radius", 600, "--speed", 100, "--cant", 100, "--json")
    assert result.exit_code == 0, result.stderr
    document = json.loads(result.stdout)
    expected = steady_curving(load_parameter_set(), 600.0, 100 / 3.6, 0.1)
    assert document["radius_m"] == 600 and document["cant_mm"] == pytest.approx(100)
    assert document["cant_deficiency_mm"] == pytest.approx(expected.cant_deficiency * 1e3, rel=1e-12)
    wheelsets = document["wheelsets"]
    assert len(wheelsets) == 4
    np.testing.assert_allclose([w["lateral_mm"] for w in wheelsets], expected.lateral * 1e3, rtol=1e-12)
    np.testing.assert_allclose([w["attack_angle_mrad"] for w in wheelsets], expected.attack_angle * 1e3, rtol=1e-12)
    np.testing.assert_allclose([w["sum_y_kN"] for w in wheelsets], expected.sum_y / 1e3, rtol=1e-12)
    np.testing.assert_allclose([[w["q_left_kN"], w["q_right_kN"]] for w in wheelsets], expected.wheel_loads / 1e3,
                               rtol=1e-12)
    np.testing.assert_allclose([[w["y_left_kN"], w["y_right_kN"]] for w in wheelsets],
                               expected.lateral_forces / 1e3, rtol=1e-12)
    np.testing.assert_allclose([w["y_over_q_max"] for w in wheelsets], np.max(expected.y_over_q, axis=1), rtol=1e-12)
    assert {"t_gamma_left_N", "t_gamma_right_N", "flange_contact"} <= set(wheelsets[0])


def test_a_radius_sweep_gives_every_point_and_its_figure(run_cli, tmp_path):
    plot = tmp_path / "curving.png"
    result = run_cli("curving", "--radius", "250:5000:40", "--speed", 100, "--cant", 100, "--json", "--plot", plot)
    assert result.exit_code == 0, result.stderr
    documents = json.loads(result.stdout)
    assert [d["radius_m"] for d in documents] == pytest.approx(np.linspace(250, 5000, 40).tolist())
    # Outward and shrinking with the radius (the cant deficiency falls from 215 to -69 mm).
    lateral = [d["wheelsets"][0]["lateral_mm"] for d in documents]
    assert all(y < 0 for y in lateral) and lateral[0] < lateral[-1]
    assert plot.stat().st_size > 10_000


@pytest.mark.parametrize("args, message", [
    (("--radius", 30, "--speed", 100), "--radius 30: expected |radius| >= 50 m"),
    (("--radius", "600:700", "--speed", 100), "--radius 600:700: expected a number [m] or START:STOP:COUNT"),
    (("--radius", "300:900:4", "--speed", "60:120:3"), "--radius and --speed both sweep"),
    (("--radius", 600, "--speed", 100, "--cant", 300), "--cant 300: expected 0 to 200 mm"),
    (("--radius", 600, "--speed", 100, "--plot", "x.png"), "--plot draws a sweep"),
    (("--radius", 600, "--speed", 0), "--speed 0 km/h: expected a speed from"),
])
def test_bad_input_exits_2_with_one_line(run_cli, args, message):
    result = run_cli("curving", *args)
    assert result.exit_code == 2 and message in result.stderr, result.stderr
    assert len(result.stderr.strip().splitlines()) == 1


def test_no_equilibrium_exits_3_and_says_why(run_cli):
    # A free wheelset on a soft flange cannot be held 200 km/h through an uncanted 50 m curve
    # (test_steady_curving): exit 3, the JSON saying found false, no last iterate.
    result = run_cli("curving", "--model", "wheelset", "--set", "k_wy=0", "--set", "k_wpsi=0", "--set", "k_fl=1e5",
                     "--radius", 50, "--speed", 200, "--json")
    assert result.exit_code == 3
    assert json.loads(result.stdout)["found"] is False
    assert "no equilibrium at radius 50 m" in result.stderr
