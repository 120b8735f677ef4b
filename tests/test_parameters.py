"""Parameter sets: the files, defaults and every kind of bad value."""

import math

import pytest

from railsim.errors import ParameterError, RailsimInputError
from railsim.cli.common import parse_assignment
from railsim.parameters import load_parameter_set


def test_table1_values_and_defaults(table1):
    # docs/model.md: values as printed in Table 1, f11 = f33 = chi Q, f12 = f22 = 0, switches off.
    assert table1["m_c"] == 30760 and table1["k_oy"] == 885e3 and table1["e"] == 0.7175
    assert table1["f11"] == table1["f33"] == 190 * 51250
    assert table1["f12"] == table1["f22"] == 0
    assert table1["gyro_lateral"] == table1["wheelset_roll_primary"] == 0
    assert table1["I_oy"] == 980  # the table taken literally (docs/model.md)


def test_swapped_inertia_set_is_labelled_and_swapped():
    swapped = load_parameter_set("table1-swapped-inertia")
    assert swapped["I_oy"] == 100 and swapped["I_oz"] == 980
    assert "swapped" in swapped.title.lower() and "NOT" in swapped.title


def test_defaults_follow_overrides():
    # f11 is derived after the overrides: a new Q moves it unless f11 is given.
    assert load_parameter_set(overrides={"Q": 50000})["f11"] == 190 * 50000
    assert load_parameter_set(overrides={"Q": 50000, "f11": 1e6})["f11"] == 1e6


def test_vector_follows_sidecar_order(table1):
    from railsim.layout import sidecar

    order = sidecar()["parameter_vector"]
    vector = table1.vector()
    assert vector.shape == (len(order),)
    assert vector[order.index("k_cy")] == 133e3


@pytest.mark.parametrize("overrides, fragment", [
    ({"k_yo": 1.0}, "did you mean"),
    ({"m_c": 0.0}, "mass of a coordinate must be >= 1 kg"),
    ({"I_oz": -5.0}, "inertia of a coordinate must be >= 0.01"),   # on the mass matrix's diagonal
    ({"I_oy": -5.0}, "plausible range of a inertia, [0, 1e+08]"),  # an inertia not on the diagonal
    ({"k_oy": -1.0}, "plausible range of a stiffness, [0, 1e+10] N/m"),
    ({"rho_cy": -1.0}, "plausible range of a damping, [0, 1e+08]"),
    ({"Q": -1.0}, "plausible range of a wheel load, [0, 1e+06] N"),
    ({"e": 0.0}, "plausible range of a length, [0.0001, 100] m"),
    ({"gyro_lateral": 0.5}, "must be 0 or 1"),
    ({"k_oy": math.nan}, "not finite"),
    ({"k_oy": math.inf}, "not finite"),
    # Absurd magnitudes give eigenvalues of 1e140 and more: refused with the range, not computed.
    ({"k_oy": 1e300}, "plausible range of a stiffness"),
    ({"m_c": 1e-300}, "mass of a coordinate must be >= 1 kg"),
    ({"m_c": 1e7}, "plausible range of a mass, [0, 1e+06] kg"),
    ({"Q": 1e7}, "plausible range of a wheel load"),
    ({"mu": 0.0}, "plausible range of a friction, (0, 2]"),
])
def test_bad_values_are_named(overrides, fragment):
    with pytest.raises(ParameterError) as info:
        load_parameter_set(overrides=overrides)
    assert fragment in str(info.value) and next(iter(overrides)) in str(info.value)


def test_unknown_name_suggests_the_closest():
    with pytest.raises(ParameterError, match="did you mean .*k_oy"):
        load_parameter_set(overrides={"k_yo": 1.0})


def test_every_problem_reported_at_once():
    with pytest.raises(ParameterError) as info:
        load_parameter_set(overrides={"m_c": -1.0, "k_oy": -1.0, "zzz": 1.0})
    assert len(info.value.problems) == 3


def test_file_problems(tmp_path):
    bad_toml = tmp_path / "bad.toml"
    bad_toml.write_text("[parameters\nm_c = 1")
    with pytest.raises(RailsimInputError, match="not valid TOML"):
        load_parameter_set(bad_toml)
    with pytest.raises(RailsimInputError, match="does not exist"):
        load_parameter_set(tmp_path / "missing.toml")
    incomplete = tmp_path / "incomplete.toml"
    incomplete.write_text("[parameters]\nm_c = 30760\n")
    with pytest.raises(ParameterError, match="'m_b' .* is missing"):
        load_parameter_set(incomplete)
    wrong_unit = tmp_path / "unit.toml"
    wrong_unit.write_text('[parameters]\nm_c = { value = 30.76, unit = "t" }\n')
    with pytest.raises(ParameterError, match="expected 'kg'"):
        load_parameter_set(wrong_unit)
    text_value = tmp_path / "text.toml"
    text_value.write_text('[parameters]\nm_c = "heavy"\n')
    with pytest.raises(ParameterError, match="not a number"):
        load_parameter_set(text_value)


def test_complete_user_file_round_trip(tmp_path, table1):
    # A complete set written as plain numbers loads to the same vector.
    path = tmp_path / "mine.toml"
    path.write_text("[parameters]\n" + "\n".join(f"{k} = {v!r}" for k, v in table1.given.items()))
    assert (load_parameter_set(path).vector() == table1.vector()).all()


@pytest.mark.parametrize("text", ["k_oy", "=3", "k_oy=abc"])
def test_bad_assignment(text):
    with pytest.raises(RailsimInputError, match="--set"):
        parse_assignment(text)
