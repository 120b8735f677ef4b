"""Issue 29: parameters that do nothing, the Python API's wrong types, the command line's one-line errors.

Each test here failed on the code before the fix it belongs to; the reason each expected behaviour is
right is in its docstring.
"""

import warnings

import numpy as np
import pytest

import railsim
from railsim.errors import ParameterError, RailsimInputError, RailsimWarning
from railsim.parameters import recorded_parameters, used_parameters

WHEELSET_FILE = """vehicle = "wheelset"
[parameters]
m_o = 1410
I_oy = 980
I_oz = 100
e = 0.7175
r0 = 0.46
Q = 51250
chi = 190
lam = 0.14
mu = 0.3
delta_fl = 9.1e-3
k_fl = 1.46e7
k_wy = 1.77e6
k_wpsi = 5.12e5
k_oy = 885e3
"""


def test_an_override_the_vehicles_equations_do_not_use_is_refused(run_cli):
    """The restrained wheelset is held by k_wy and k_wpsi (docs/model.md); it has no primary
    suspension, so k_oy changes nothing and `--set k_oy` is a mistake, not a study."""
    result = run_cli("critical-speed", "--model", "wheelset", "--set", "k_oy=1e6")
    assert result.exit_code == 2
    assert result.stderr.count("railsim: error:") == 1
    assert "parameter 'k_oy' is not used by vehicle 'wheelset'" in result.stderr
    with pytest.raises(ParameterError, match="'k_wy' is not used by vehicle 'paper'"):
        railsim.load_parameter_set().with_values(k_wy=2e6)


def test_a_sweep_axis_the_vehicle_ignores_is_refused_before_any_point():
    """A sweep of k_wy on the paper's car would be a flat curve: the car's wheelsets hang in
    bogie frames (k_oy, k_ox), and no term of its equations has k_wy."""
    with pytest.raises(RailsimInputError, match="'k_wy' is not used by vehicle 'paper'") as caught:
        railsim.parameter_sweep(railsim.load_parameter_set(), {"k_wy": [1e6, 2e6]}, workers=1)
    assert caught.value.argument == "grid"


def test_overrides_of_recorded_parameters_are_refused():
    """I_ox, chi_s and v_max are in Table 1 but in no equation (wheelset roll is no coordinate,
    f12 = f22 = 0, v_max is the test speed): docs/model.md. Overriding them changes nothing."""
    assert recorded_parameters() == {"I_ox", "chi_s", "v_max"}
    with pytest.raises(ParameterError, match="'v_max' is recorded only"):
        railsim.load_parameter_set(overrides={"v_max": 60.0})


def test_chi_is_used_only_while_a_creep_coefficient_defaults_to_it():
    """f11 = f33 = chi Q by default; with both given, chi multiplies nothing."""
    assert "chi" in used_parameters("paper")
    assert "chi" not in used_parameters("paper", given={"f11": 1e7, "f33": 1e7})


def test_an_unused_parameter_in_a_file_is_a_warning(tmp_path, run_cli):
    """A set's file may record a value its vehicle does not use (harmless), but the user is told."""
    path = tmp_path / "wheelset.toml"
    path.write_text(WHEELSET_FILE)
    with pytest.warns(RailsimWarning, match="'k_oy' is not used by vehicle 'wheelset'"):
        params = railsim.load_parameter_set(path)
    assert params["k_wy"] == 1.77e6
    result = run_cli("params", "--params", path)
    assert result.exit_code == 0
    assert [line for line in result.stderr.splitlines() if line.startswith("railsim: warning:")] == [
        line for line in result.stderr.splitlines() if line.strip()]
    assert "'k_oy' is not used by vehicle 'wheelset'" in result.stderr


def test_built_in_sets_load_without_a_warning():
    with warnings.catch_warnings():
        warnings.simplefilter("error", RailsimWarning)
        for name in railsim.BUILTIN_SETS:
            railsim.load_parameter_set(name)


@pytest.mark.parametrize("value", [np.int64(900_000), np.float32(900_000.0), np.float64(900_000.0)])
def test_with_values_takes_numpy_scalars(value):
    assert railsim.load_parameter_set().with_values(k_oy=value)["k_oy"] == 900_000.0


@pytest.mark.parametrize("call, argument", [
    (lambda: railsim.load_parameter_set(overrides=[1, 2]), "overrides"),
    (lambda: railsim.load_parameter_set(overrides={1: 2.0}), "overrides"),
    (lambda: railsim.load_parameter_set(3), "path_or_name"),
    (lambda: railsim.load_parameter_set(vehicle=3), "vehicle"),
    (lambda: railsim.load_parameter_set().with_values(k_oy=np.bool_(True)), "params"),
    (lambda: railsim.load_parameter_set().with_values(k_oy="1e6"), "params"),
])
def test_parameter_set_arguments_of_the_wrong_type(call, argument):
    with pytest.raises(RailsimInputError) as caught:
        call()
    assert caught.value.argument == argument


@pytest.mark.parametrize("args, names", [
    (("simulate", "--bogus"), ("railsim simulate", "--bogus", "railsim simulate -h")),
    (("--bogus",), ("railsim:", "--bogus", "railsim -h")),
    (("nosuch",), ("No such command 'nosuch'",)),
    (("simulate", "--speed", "x", "--duration", 1), ("'--speed'", "'x'")),
    (("simulate", "--duration", 1), ("Missing option '--speed'",)),
    (("sweep", "plot", "--bogus"), ("railsim sweep plot", "--bogus")),
])
def test_a_usage_error_is_one_line(run_cli, args, names):
    """Every error of the command line is one `railsim: error:` line (click's usage, hint, blank
    line and error before); the line names the command and its help."""
    result = run_cli(*args)
    assert result.exit_code == 2
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("railsim: error: "), result.stderr
    assert all(name in lines[0] for name in names), lines[0]


def test_railsim_alone_prints_its_help(run_cli):
    result = run_cli()
    assert "Commands:" in result.output and "railsim: error" not in result.output


@pytest.mark.parametrize("args, advice", [
    (("critical-speed", "--model", "paper-contact"), "give --model paper --contact"),
    (("eig", "--speed", 100, "--model", "paper-yaw-dampers-series-contact"),
     "give --model paper-yaw-dampers-series --contact"),
    (("params", "--model", "paper-yaw-dampers-series-contact"),
     "`railsim params` runs on cones of conicity lam only: give --model paper-yaw-dampers-series"),
])
def test_a_contact_form_by_name_says_how_to_run_on_profiles(run_cli, args, advice):
    """`railsim models` lists paper-contact as a form; its tables come from --contact, so the name
    alone is advice in flags, not in Python (ParameterSet.with_contact)."""
    result = run_cli(*args)
    assert result.exit_code == 2 and advice in result.stderr and "with_contact" not in result.stderr


@pytest.mark.parametrize("rtol, message", [
    ("1e-15", "--rtol 1e-15: expected a relative tolerance from 1e-14"),
    ("5e-14", "give --rtol >= 1e-13 or --no-error-check"),
])
def test_a_tolerance_the_error_check_cannot_check_is_refused_before_the_run(run_cli, rtol, message):
    """The error check's companion runs 10 x tighter; below 1e-14 rounding (2.2e-16 per operation,
    over thousands of steps) dominates, so the check would compare noise (it printed "at most 0 ...
    no motion" for a moving wheelset)."""
    result = run_cli("simulate", "--speed", 100, "--duration", 1, "--rtol", rtol)
    assert result.exit_code == 2 and message in result.stderr
    with pytest.raises(RailsimInputError, match="relative tolerance from 1e-14"):
        railsim.SimulationOptions(speed=30.0, duration=1.0, rtol=1e-15)


OPTIONS = {"speed": 50.0, "duration": 0.1}


@pytest.mark.parametrize("call, argument", [
    (lambda ps: railsim.simulate(ps, None), "options"),
    (lambda ps: railsim.simulate("table1", railsim.SimulationOptions(**OPTIONS)), "params"),
    (lambda ps: railsim.simulate(ps, railsim.SimulationOptions(**OPTIONS), track="periodic"), "track"),
    (lambda ps: railsim.simulate(ps, railsim.SimulationOptions(**OPTIONS), damper="skyhook"), "damper"),
    (lambda ps: railsim.SimulationOptions(**OPTIONS, initial=[1, 2]), None),
    (lambda ps: railsim.SimulationOptions(**OPTIONS, initial={"y_1": "a"}), None),
])
def test_simulate_arguments_of_the_wrong_type(table1, call, argument):
    with pytest.raises(RailsimInputError) as caught:
        call(table1)
    assert caught.value.argument == argument
