"""Issue 29, contact inputs: bad wheel-rail input is refused at once (exit 2) with one message naming it.

The expectations are derived here, independently of railsim.contact: S1002's nominal flange is
32.5 mm thick 10 mm above its measuring circle (EN 13715), so its wheelset at a flange-back
spacing B is B + 65 mm across its flanges; a profile pair and its mirror image are the same
pair; no wheelset has |Δr| beyond 2 tan(80 degrees) |y| + 1 mm.
"""

import json
import math

import numpy as np
import pytest

from railsim.contact.conicity import DeltaR, equivalent_conicity
from railsim.contact.geometry import contact_geometry
from railsim.contact.hertz import contact_creep_table, hertz_ellipse, kalker_coefficients
from railsim.contact.profiles import read_profile
from railsim.errors import RailsimInputError
from tests.oracles import headline

S1002_FLANGE = 32.5  # mm, EN 13715's nominal S1002 flange thickness
S1002_BUILTIN_CONICITY_3MM = headline.S1002_CONICITY_3MM  # the shipped pair at 3 mm, the right answer for its mirror image


def one_error(result, status=2):
    """The result's exit status is ``status`` and stderr is one ``railsim: error:`` line; that line."""
    assert result.exit_code == status, (result.stdout, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("railsim: error: "), result.stderr
    return lines[0]


def write_points(path, lateral, vertical):
    """A two-column CSV at full precision."""
    path.write_text("lateral,vertical\n" + "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in zip(lateral, vertical)))
    return path


@pytest.fixture(scope="module")
def small_geometry():
    return contact_geometry(y_max=0.002, step=0.001)


# --- 1. a wheelset that does not fit the track ------------------------------------------------------

@pytest.mark.parametrize("args", [
    ("conicity", "--gauge", 1380),
    ("critical-speed", "--linear", "--conicity-at", 3, "--gauge", 1380),
    ("critical-speed", "--linear", "--conicity-at", 3, "--gauge", 1360),
    ("contact-geometry", "--gauge", 1420),
    ("contact-geometry", "--gauge", 1300),
    ("profile", "--gauge", 1300),
    ("profile", "--flange-back", 1500),
])
def test_a_wheelset_wider_across_its_flanges_than_the_gauge_is_refused(run_cli, args):
    def option(flag, default):
        return float(args[args.index(flag) + 1]) if flag in args else default

    gauge, flange_back = option("--gauge", 1435.0), option("--flange-back", 1360.0)
    clearance = gauge - (flange_back + 2 * S1002_FLANGE)
    assert clearance < 0  # each case of the issue: the flanges do not fit between the rails
    line = one_error(run_cli(*args))
    assert f"gauge {gauge:g} mm, flange back {flange_back:g} mm" in line
    assert f"flange clearance {clearance:.1f} mm" in line
    assert f"{flange_back + 2 * S1002_FLANGE:.1f} mm across its flanges" in line


def test_the_library_refuses_the_pair_before_any_geometry():
    with pytest.raises(RailsimInputError, match=r"flange clearance -5\.0 mm") as error:
        contact_geometry(gauge=1.420)
    assert error.value.argument == "gauge"


# --- 2. a rail drawn the other way round ---------------------------------------------------------

@pytest.fixture
def reversed_rail(tmp_path):
    """The shipped rail drawn with its gauge face at positive lateral coordinates."""
    rail = read_profile("UIC60-1:40")
    return write_points(tmp_path / "reversed.csv", -rail.lateral * 1e3, rail.vertical * 1e3)


@pytest.mark.parametrize("flags", [(), ("--rail-mirror",)])
def test_a_rail_drawn_the_other_way_round_is_oriented_by_its_gauge_face(run_cli, reversed_rail, flags):
    result = run_cli("conicity", "--rail", reversed_rail, *flags, "--amplitudes", "3:3:1", "--json")
    assert result.exit_code == 0, result.stderr
    assert json.loads(result.stdout)["equivalent_conicity"][0] == pytest.approx(S1002_BUILTIN_CONICITY_3MM,
                                                                                abs=1e-4)


def test_the_linear_critical_speed_on_a_reversed_rail_is_that_of_the_pair(run_cli, reversed_rail):
    # The shipped pair's linear critical speed (tests/oracles/headline.py): the right answer (wrong today: 173.30).
    result = run_cli("critical-speed", "--linear", "--contact", "--rail", reversed_rail, "--json")
    assert result.exit_code == 0, result.stderr
    assert json.loads(result.stdout)["linear_critical_speed_kmh"] == pytest.approx(headline.S1002_LINEAR_CRITICAL, abs=0.01)


def test_rail_mirror_of_a_rail_already_the_right_way_round_is_refused(run_cli, tmp_path):
    rail = read_profile("UIC60-1:40")
    path = write_points(tmp_path / "rail.csv", rail.lateral * 1e3, rail.vertical * 1e3)
    line = one_error(run_cli("conicity", "--rail", path, "--rail-mirror", "--amplitudes", "3:3:1"))
    assert "already at negative lateral coordinates" in line and "leave out --rail-mirror" in line


# --- 3. profile options that do nothing ------------------------------------------------------------

def test_profile_options_without_contact_are_refused(run_cli, tmp_path):
    empty = tmp_path / "empty.csv"
    empty.write_text("")
    line = one_error(run_cli("critical-speed", "--linear", "--gauge", 1300, "--wheel", empty))
    assert "--wheel, --gauge: profile options without --contact or --conicity-at do nothing" in line


def test_lam_set_with_conicity_at_is_refused(run_cli):
    line = one_error(run_cli("critical-speed", "--linear", "--conicity-at", 3, "--set", "lam=0.4"))
    assert "--set lam=0.4 and --conicity-at 3" in line


@pytest.mark.parametrize("flag, value", [("--gauge", 1435), ("--flange-back", 1360), ("--ymax", 10)])
def test_a_delta_r_table_with_profile_pair_options_is_refused(run_cli, tmp_path, flag, value):
    path = tmp_path / "dr.csv"
    path.write_text("y_mm,delta_r_mm\n-1,-0.4\n0,0\n1,0.4\n")
    line = one_error(run_cli("conicity", "--delta-r", path, flag, value))
    assert f"--delta-r and {flag}" in line


# --- 5. tables no wheel could have ---------------------------------------------------------------------

Y = np.linspace(-0.010, 0.010, 201)


@pytest.mark.parametrize("delta_r, fragment", [
    (2 * 0.2 * Y * 1e6, "no wheelset has more than"),      # a cone's Δr scaled by 1e6
    (-2 * 0.2 * Y, "is the table's sign reversed"),       # Δr = r_R - r_L
])
def test_a_delta_r_table_no_wheelset_could_have_is_refused(run_cli, tmp_path, delta_r, fragment):
    for method in ("integration", "regression"):
        with pytest.raises(RailsimInputError, match=fragment) as error:
            equivalent_conicity(Y, delta_r, [0.003], method)
        assert error.value.argument == "delta_r"
    path = tmp_path / "dr.csv"
    path.write_text("y_mm,delta_r_mm\n" + "".join(f"{float(a) * 1e3!r},{float(b) * 1e3!r}\n" for a, b in zip(Y, delta_r)))
    assert fragment in one_error(run_cli("conicity", "--delta-r", path, "--amplitudes", "3:3:1"))


def test_the_plausible_delta_r_bound_admits_a_steep_flange():
    # 2 tan(80 deg) |y| + 1 mm: a Δr of slope 11 (both contact angles near 80 degrees) is a wheelset's.
    y = np.linspace(-0.004, 0.004, 81)
    steep = 2 * math.tan(math.radians(79.9)) * y
    assert np.array_equal(DeltaR(y, steep).dr, steep)


@pytest.mark.parametrize("call, argument", [
    (lambda: hertz_ellipse(1.0, 2.0, 5e4, poisson=0.6), "poisson"),
    (lambda: hertz_ellipse(1.0, -2.0, 5e4), "b_curvature"),
    (lambda: hertz_ellipse(-1.0, 2.0, 5e4), "a_curvature"),
    (lambda: hertz_ellipse(1.0, 2.0, 5e4, young=-2.1e11), "young"),
    (lambda: kalker_coefficients(-0.5), "a_over_b"),
])
def test_hertz_and_kalker_refuse_what_gives_no_ellipse(call, argument):
    with pytest.raises(RailsimInputError) as error:
        call()
    assert error.value.argument == argument


def test_the_creep_table_refuses_material_constants_out_of_range(small_geometry):
    with pytest.raises(RailsimInputError) as error:
        contact_creep_table(small_geometry, 56e3, young=2.1e11, poisson=1.2)
    assert error.value.argument == "poisson"


# --- 6. exit status ------------------------------------------------------------------------------------

def test_conicity_with_no_amplitude_established_exits_3_and_prints_its_json(run_cli, tmp_path):
    path = tmp_path / "dr.csv"
    path.write_text("y_mm,delta_r_mm\n-1,-0.4\n0,0\n1,0.4\n")  # a table of +-1 mm: no 3 mm oscillation
    result = run_cli("conicity", "--delta-r", path, "--amplitudes", "3:4:1", "--json")
    assert result.exit_code == 3
    assert json.loads(result.stdout)["equivalent_conicity"] == [None, None]
    assert "no equivalent conicity established" in result.stderr.strip().splitlines()[-1]


def test_a_wheel_given_as_the_rail_is_refused_by_profile_at_once(run_cli, tmp_path):
    wheel = read_profile("S1002")
    path = write_points(tmp_path / "wheel.csv", wheel.lateral * 1e3, wheel.vertical * 1e3)
    for command in ("profile", "conicity"):
        line = one_error(run_cli(command, "--rail", path))
        assert "a rail head falls on both sides of its top" in line


# --- 7. the Python API's errors -------------------------------------------------------------------------

@pytest.mark.parametrize("call, argument", [
    (lambda g: contact_geometry(gauge="1.435"), "gauge"),
    (lambda g: contact_geometry(wheel=123), "wheel"),
    (lambda g: contact_geometry(sample_step=0), "sample_step"),
    (lambda g: contact_geometry(rail_mirror="yes"), "rail_mirror"),
    (lambda g: __import__("railsim.contact.tables").contact.tables.from_geometry(g, wheel_load="a"),
     "wheel_load"),
    (lambda g: __import__("railsim.contact.tables").contact.tables.from_geometry("G", wheel_load=5e4),
     "geometry"),
    (lambda g: __import__("railsim.contact.tables").contact.tables.check_tables("tables"), "tables"),
    (lambda g: read_profile(123), "source"),
    (lambda g: read_profile("S1002", kind="tyre"), "kind"),
    (lambda g: equivalent_conicity("abc", [0, 1, 2], [0.003]), "y"),
    (lambda g: equivalent_conicity(Y, 0.4 * Y, "3"), "amplitudes"),
    (lambda g: equivalent_conicity(Y, 0.4 * Y, [0.003], method=3), "method"),
    (lambda g: equivalent_conicity(Y, 0.4 * Y, [0.003], e0="0.75"), "e0"),
    (lambda g: hertz_ellipse("a", 1.0, 5e4), "a_curvature"),
    (lambda g: hertz_ellipse(1.0, 1.0, None), "normal_force"),
    (lambda g: kalker_coefficients("x"), "a_over_b"),
    (lambda g: kalker_coefficients(1.0, poisson="0.3"), "poisson"),
])
def test_the_api_refuses_wrong_types_naming_the_argument(small_geometry, call, argument):
    with pytest.raises(RailsimInputError) as error:
        call(small_geometry)
    assert error.value.argument == argument


# --- 8. runaway work --------------------------------------------------------------------------------------

def test_an_absurdly_fine_sampling_is_refused_before_it_starts():
    # S1002's profile is some 150 mm long: 1.5e8 samples at 1 nm, against 601 positions.
    with pytest.raises(RailsimInputError, match=r"601 positions on 1\.\d+e\+08 wheel samples.*limit of 4 GB") as error:
        contact_geometry(sample_step=1e-9)
    assert error.value.argument == "sample_step"


# --- 10. messages -------------------------------------------------------------------------------------------

def test_messages_show_plain_numbers_in_the_files_units(tmp_path):
    wheel = read_profile("S1002")
    lateral, vertical = list(wheel.lateral), list(wheel.vertical)
    lateral[30] = float("nan")
    path = write_points(tmp_path / "nan.csv", np.array(lateral) * 1e3, np.array(vertical) * 1e3)
    with pytest.raises(RailsimInputError) as error:
        read_profile(path, "wheel")
    assert f"point 31 is not a finite number (nan, {vertical[30] * 1e3:g})" in str(error.value)
    # In metres, the turning point is shown in metres.
    back = write_points(tmp_path / "m.csv", np.r_[wheel.lateral[:50], wheel.lateral[40], wheel.lateral[51:]],
                        np.r_[wheel.vertical[:50], wheel.vertical[40], wheel.vertical[51:]])
    with pytest.raises(RailsimInputError) as error:
        read_profile(back, "wheel", units="m")
    assert (f"turns back at point 51 ({wheel.lateral[40]:.6g} m after {wheel.lateral[49]:.6g} m)"
            in str(error.value))
    with pytest.raises(RailsimInputError) as error:
        DeltaR([0.0, 0.001, 0.002], [0.0, float("nan"), 0.001])
    assert "row 2 is not finite (y 1 mm, delta_r nan mm)" in str(error.value)


def test_the_point_named_of_a_descending_profile_is_the_files(tmp_path):
    wheel = read_profile("S1002")
    s, v = wheel.lateral[::-1] * 1e3, wheel.vertical[::-1] * 1e3  # drawn from the field side inward
    s = np.r_[s[:50], s[40], s[51:]]  # the file's point 51 goes back to its point 41
    v = np.r_[v[:50], v[40], v[51:]]
    with pytest.raises(RailsimInputError, match=r"turns back at point 51 \(.* mm after .* mm\).*descending"):
        read_profile(write_points(tmp_path / "down.csv", s, v), "wheel")


@pytest.mark.slow  # the car's time loop on contact tables: its own kernels
def test_friction_at_which_the_flange_wedges_is_refused(run_cli, table1):
    """On the tables each wheel's normal force carries its load with its creep force's vertical part,
    N (cos(delta) - mu sin(delta)) = Q where the saturated creep force pulls the wheel down its flange:
    no solution once mu tan(delta) >= 1. S1002/UIC60 1:40's steepest contact angle (about 70 deg,
    from the geometry here) sets the largest mu: refused above it (exit 2, naming mu and that bound),
    run below it."""
    from railsim.contact.tables import from_geometry
    from railsim.time.simulate import SimulationOptions, simulate

    geometry = contact_geometry()
    steepest = max(np.max(np.abs(np.tan(geometry.angle_left))), np.max(np.abs(np.tan(geometry.angle_right))))
    assert 60 < math.degrees(math.atan(steepest)) < 80
    bound = 1 / steepest
    line = one_error(run_cli("simulate", "--contact", "--speed", 100, "--duration", 0.1, "--set",
                             f"mu={bound * 1.02:.4f}"))
    assert "mu = " in line and f"{bound:.3f}" in line and "wedges" in line
    params = table1.with_contact(from_geometry(geometry, wheel_load=table1["Q"]))
    with pytest.raises(RailsimInputError, match="wedges"):
        simulate(params.with_values(mu=1.02 * bound), SimulationOptions(speed=30.0, duration=0.1))
    assert simulate(params.with_values(mu=0.98 * bound), SimulationOptions(speed=30.0, duration=0.1)).success


def test_tables_with_a_roll_beyond_the_models_small_angle_are_refused():
    """The models take cos and sin of the tabulated roll by Taylor polynomials
    (`model.wheel_rail.small_angle_cos_sin`), exact to 3e-14 below 0.2 rad (the 10th-power term,
    0.2^10 / 10! = 2.8e-14): checked against math.cos and math.sin, and tables with a roll beyond
    that are refused with the value."""
    import sympy

    from railsim.contact.tables import ROLL_LIMIT, TABLE_QUANTITIES, ContactTables
    from railsim.model.wheel_rail import SMALL_ANGLE, small_angle_cos_sin

    assert ROLL_LIMIT == SMALL_ANGLE
    phi = sympy.Symbol("phi")
    cos, sin = (sympy.lambdify(phi, f) for f in small_angle_cos_sin(phi))
    for angle in np.linspace(-SMALL_ANGLE, SMALL_ANGLE, 41):
        assert abs(cos(angle) - math.cos(angle)) < 3e-14 and abs(sin(angle) - math.sin(angle)) < 1e-15
    w = np.linspace(-1e-3, 1e-3, 21)
    values = {name: np.zeros_like(w) for name in TABLE_QUANTITIES}
    values["roll"] = np.where(np.abs(w) > 9e-4, 0.3 * np.sign(w), 0.0)
    with pytest.raises(RailsimInputError, match="a roll of 0.3 rad, beyond the models' 0.2 rad"):
        ContactTables(w, values, "a steep pair", 0.75)
