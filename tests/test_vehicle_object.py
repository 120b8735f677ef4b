"""railsim.Vehicle: one object per generated model, with its layout, forms and kernels."""

import pickle

import pytest

import railsim
from railsim import Vehicle
from railsim.numba_cache import VEHICLE_KEY

# docs/model.md's coordinate order of the paper's car (the paper's 17 degrees of freedom)
PAPER = ("y_c", "psi_c", "phi_c", "y_b1", "psi_b1", "phi_b1", "y_b2", "psi_b2", "phi_b2",
         "y_1", "psi_1", "y_2", "psi_2", "y_3", "psi_3", "y_4", "psi_4")


def test_the_papers_car_as_the_paper_has_it():
    """17 coordinates (carbody and bogies: lateral, yaw, roll; wheelsets: lateral, yaw), 34 states,
    the track under each of 4 wheelsets, 2 damper forces and the curve under each of 7 bodies as inputs."""
    car = Vehicle.load("paper")
    assert car.coordinates == PAPER and car.n_coordinates == 17 and car.n_states == 34
    curves = tuple(f"{kind}_{b}" for b in ("c", "b1", "b2", "1", "2", "3", "4") for kind in ("kappa", "cant"))
    assert car.inputs == ("eta_1", "eta_2", "eta_3", "eta_4", "F_d1", "F_d2", *curves) and car.n_inputs == 20
    assert [w["name"] for w in car.wheelsets] == ["wheelset 1", "wheelset 2", "wheelset 3", "wheelset 4"]
    assert car.bodies["bogie 1"] == ("y_b1", "psi_b1", "phi_b1") and car.bodies["wheelset 4"] == ("y_4", "psi_4")
    assert car.parameter_sets == ("table1", "table1-swapped-inertia") and "k_oy" in car.parameters


@pytest.mark.parametrize("name, n", [("bogie", 7), ("two-axle-wagon", 7), ("wheelset", 2)])
def test_the_smaller_vehicles(name, n):
    """A bogie (frame: 3, two wheelsets: 2 each), a wagon body (3) on two wheelsets, one wheelset."""
    vehicle = Vehicle.load(name)
    assert vehicle.n_coordinates == n and vehicle.n_states == 2 * n and vehicle.base is vehicle


def test_forms_and_how_a_set_selects_one():
    """Yaw dampers with their series stiffness add each damper's own stroke (z_yd1, z_yd2: 2 states
    beyond 2 x 17); every form also runs on contact tables."""
    yaw = Vehicle.load("paper-yaw-dampers")
    series = yaw.form_for({"k_yd": 1e6, "rho_yd": 1e4})
    assert series == "paper-yaw-dampers-series" and series.base is yaw and series.n_states == 36
    assert yaw.form_for({"k_yd": 0.0, "rho_yd": 1e4}) is yaw
    assert yaw.form_for({"k_yd": 1e6, "rho_yd": 1e4, "contact_tables": 1.0}) == "paper-yaw-dampers-series-contact"
    assert set(yaw.forms) == {"paper-yaw-dampers-series", "paper-yaw-dampers-contact",
                              "paper-yaw-dampers-series-contact"}


def test_a_vehicle_is_its_name_and_one_per_process():
    """Code written for a vehicle's name takes a Vehicle; a set's vehicle is one, and pickling (the
    sweep's workers) gives back the process's own."""
    car = Vehicle.load("paper")
    assert car == "paper" and {"paper": 1}[car] == 1 and Vehicle.load(car) is car
    params = railsim.load_parameter_set()
    assert params.vehicle is car and params.with_values(k_oy=1e6).vehicle is car
    assert pickle.loads(pickle.dumps(params)).vehicle is car
    assert railsim.coordinates(car) == PAPER


def test_its_kernels_are_compiled_for_it():
    assert Vehicle.load("wheelset").kernels.integrate.__dict__[VEHICLE_KEY] == "wheelset"


def test_an_unknown_vehicle_is_refused_naming_the_vehicles():
    with pytest.raises(railsim.RailsimInputError, match="expected one of paper"):
        Vehicle.load("tram")


@pytest.mark.parametrize("template", ["railsim.time.integrate", "railsim.cycles.shooting", "railsim.inputs.dampers"])
def test_a_kernel_template_imported_directly_says_where_its_instances_are(template):
    """A template compiled for no vehicle would be the paper's car's in disguise: a plain import is an
    ImportError naming Vehicle.kernels (a fresh interpreter: nothing imported before)."""
    import subprocess
    import sys

    result = subprocess.run([sys.executable, "-c", f"import {template}"], capture_output=True, text=True, timeout=120)
    assert result.returncode == 1
    assert f"{template} is a kernel template" in result.stderr and ".kernels." in result.stderr
