"""Sweeps on contact tables: the track gauge and flange-back spacing as axes (the tables made again at
each point), the wheel load's Hertz-Kalker creep coefficients following Q, and the store telling
sweeps on different tables apart."""

import numpy as np
import pytest

import railsim
from railsim.contact.geometry import contact_geometry
from railsim.contact.tables import from_geometry
from railsim.errors import RailsimInputError
from railsim.sweep.grid import make_grid
from railsim.sweep.points import point_parameters
from railsim.sweep.run import SweepSpec, sweep_meta

pytestmark = pytest.mark.slow  # sweeps on contact tables of several gauges


@pytest.fixture(scope="module")
def bogie():
    return railsim.load_parameter_set("bogie")


@pytest.fixture(scope="module")
def on_tables(bogie):
    """The bogie on S1002/UIC60 1:40 at 1435/1360 mm."""
    return bogie.with_contact(from_geometry(contact_geometry(), wheel_load=bogie["Q"]))


def test_a_wider_gauge_moves_the_flange_out_by_half_the_widening(on_tables):
    """Widening the gauge by 10 mm moves each rail's gauge face 5 mm out: the flange touches 5 mm
    later (to two table steps of 0.05 mm, where the contact angle passes tan = 0.5)."""
    narrow = point_parameters(on_tables, {"gauge_mm": 1430.0}).contact
    wide = point_parameters(on_tables, {"gauge_mm": 1440.0}).contact
    assert wide.flange_clearance() - narrow.flange_clearance() == pytest.approx(5e-3, abs=1e-4)
    # And a wider flange-back spacing brings the flanges 2.5 mm nearer each rail.
    spaced = point_parameters(on_tables, {"flange_back_mm": 1365.0}).contact
    assert on_tables.contact.flange_clearance() - spaced.flange_clearance() == pytest.approx(2.5e-3, abs=1e-4)


def test_a_gauge_sweep_runs_on_the_tables_of_each_gauge(on_tables):
    """The sweep's linear critical speeds are those of the tables made directly at each gauge."""
    result = railsim.parameter_sweep(on_tables, {"gauge_mm": [1432.5, 1437.5]}, workers=1)
    found = {row["params"]["gauge_mm"]: row["results"]["linear_critical_speed_kmh"] for row in result.rows}
    for gauge, speed in found.items():
        direct = on_tables.with_contact(from_geometry(contact_geometry(gauge=gauge * 1e-3), wheel_load=on_tables["Q"]))
        assert speed == pytest.approx(railsim.linear_critical_speed(direct).speed_kmh, rel=1e-9)
    assert found[1432.5] != pytest.approx(found[1437.5], rel=0.01)  # the tables did change


def test_creep_coefficients_follow_the_wheel_load(on_tables):
    """Hertz: both semi-axes grow as N^(1/3) at fixed curvatures, so a/b and Kalker's C stay and
    f = C G a b grows as Q^(2/3): twice the load, 2^(2/3) the coefficients, where each wheel's patch
    stays on a tread of nearly constant curvature (2 to 3 mm toward its field side), to 1 % (0.64 %
    measured: the semi-Hertzian patch at twice the load is 26 % wider). Toward the flange, at 2 to
    3 mm, the wider patch reaches the root's curvature and the coefficients grow 4 % more."""
    w = on_tables.contact.w
    rows = {"left": (w <= -2e-3) & (w >= -3e-3), "right": (w >= 2e-3) & (w <= 3e-3)}
    for doubled in (point_parameters(on_tables, {"Q": 2 * on_tables["Q"]}).contact,
                    on_tables.with_values(Q=2 * on_tables["Q"]).contact):
        for name, side in (("f_lateral_left", "left"), ("f_longitudinal_right", "right")):
            ratio = doubled.values[name][rows[side]] / on_tables.contact.values[name][rows[side]]
            np.testing.assert_allclose(ratio, 2 ** (2 / 3), rtol=1e-2)


def test_stores_of_sweeps_on_different_tables_differ(bogie, on_tables):
    wide = bogie.with_contact(from_geometry(contact_geometry(gauge=1.440), wheel_load=bogie["Q"]))
    metas = [sweep_meta(SweepSpec(base, make_grid({"k_oy": (1e6, 2e6)}), ("linear",))) for base in (on_tables, wide)]
    assert metas[0]["base_parameters_sha256"] != metas[1]["base_parameters_sha256"]
    assert metas[1]["contact"]["gauge_mm"] == pytest.approx(1440.0)


@pytest.mark.parametrize("base, axes, message", [
    ("cones", {"gauge_mm": (1430.0, 1440.0)}, "sweep it on contact tables"),
    ("tables", {"gauge_mm": (500.0, 1440.0)}, "axis gauge_mm"),
    ("tables", {"flange_back_mm": (1360.0, 2500.0)}, "axis flange_back_mm"),
])
def test_contact_axes_bad_input(bogie, on_tables, base, axes, message):
    with pytest.raises(RailsimInputError, match=message):
        make_grid(axes, base=bogie if base == "cones" else on_tables)


def test_cli_gauge_sweep(run_cli, tmp_path):
    store = tmp_path / "g.sqlite"
    refused = run_cli("sweep", "--params", "bogie", "--param", "gauge_mm=1430,1440", "--quantity", "linear",
                      "--store", store)
    assert refused.exit_code == 2 and "--contact" in refused.stderr and not store.exists()
    result = run_cli("sweep", "--params", "bogie", "--contact", "--param", "gauge_mm=1430,1440", "--quantity",
                     "linear", "--workers", "1", "--store", store)
    assert result.exit_code == 0, result.output
    assert "2 points computed (0 failed)" in result.stdout
