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
    with pytest.raises(ParameterError, match="'k_wy' is not used by vehicle 'paper'"):
        railsim.parameter_sweep(railsim.load_parameter_set(), {"k_wy": [1e6, 2e6]}, workers=1)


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
