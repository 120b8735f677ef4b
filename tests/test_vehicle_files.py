"""Vehicles from users' own files (railsim.vehicle_files): generated into a cache keyed by content,
run like the built-in ones, regenerated after an edit, refused with one message when malformed.

The oracle: a user's file that assembles the built-in two-axle wagon from the public component
library must give the built-in wagon's answers (the built-in model is generated from model/ by
make generate, independently of the user's file); an edit that doubles a stiffness in the file
must give the built-in wagon with that parameter doubled.
"""

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

# The built-in two-axle wagon (model/vehicles/two_axle_wagon.py), written as a user would, from the
# public component library only.
WAGON = textwrap.dedent('''\
    """A carbody on two wheelsets: the built-in two-axle wagon, as a user's file."""

    from railsim.model.assembly import assemble, ride_sensors, symbols
    from railsim.model.components import Body, WheelsetOnTrack, lateral_pair, roll_pair, yaw_pair

    TITLE = "a carbody on two wheelsets, from a user's file"
    PARAMETERS = {"k_extra": ("N/m", "stiffness", "a further longitudinal axle-box spring")}


    def build(name):
        coordinates = ("y_c", "psi_c", "phi_c", "y_1", "psi_1", "y_2", "psi_2")
        t, v, q, p, u = symbols(coordinates, ("eta_1", "eta_2"), PARAMETERS)
        carbody = Body("carbody", q["y_c"], q["psi_c"], q["phi_c"], p["m_c"], p["I_cz"], p["I_cx"])
        springs, wheelsets, frames = [], [], []
        for i, sign in ((1, 1), (2, -1)):
            x = sign * p["a"]
            roll = p["wheelset_roll_primary"] * p["lam"] / p["e"] * q[f"y_{i}"]
            wheelset = Body(f"wheelset {i}", q[f"y_{i}"], q[f"psi_{i}"], roll, p["m_o"], p["I_oz"], 0, x)
            springs += [
                lateral_pair(f"lateral {i}", carbody, wheelset, p["k_oy"], p["rho_oy"], upper_at=(x, -p["h_co"])),
                yaw_pair(f"longitudinal {i}", carbody, wheelset, p["k_ox"] + p["k_extra"], p["rho_ox"], p["d_o"]),
                roll_pair(f"vertical {i}", carbody, wheelset, p["k_oz"], p["rho_oz"], p["d_o"]),
            ]
            wheelsets.append(WheelsetOnTrack(wheelset, i, u[f"eta_{i}"], carbody.name))
            frames.append((carbody, x))
        bodies = [carbody, *(w.body for w in wheelsets)]
        return assemble(name, t, v, q, p, u, bodies, springs, wheelsets, [], ride_sensors(t, carbody, frames))
    ''')


def _wagon_set(vehicle="wagon.py", k_extra=0.0):
    """The built-in wagon's set, for the user's file, with k_extra."""
    text = (ROOT / "model" / "parameter_sets" / "two_axle_wagon.toml").read_text()
    text = text.replace('vehicle = "two-axle-wagon"', f'vehicle = "{vehicle}"')
    return text + f"k_extra = {k_extra!r}\n"


def write_wagon(folder, source=WAGON, vehicle="wagon.py", k_extra=0.0, stem="wagon"):
    folder.mkdir(parents=True, exist_ok=True)
    (folder / f"{stem}.py").write_text(source)
    (folder / f"{stem}.toml").write_text(_wagon_set(vehicle, k_extra))
    return folder / f"{stem}.py"


def railsim(args, cwd, cache, **env):
    """The command line in a fresh process, its generated vehicles in ``cache``."""
    environment = {**os.environ, "RAILSIM_CACHE_DIR": str(cache), **env}
    return subprocess.run([sys.executable, "-m", "railsim.cli", *args], cwd=cwd, env=environment, capture_output=True,
                          text=True, timeout=600)


def linear_kmh(result):
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout)["linear_critical_speed_kmh"]


@pytest.fixture(scope="module")
def builtin_wagon_kmh():
    from railsim.linear.stability import linear_critical_speed
    from railsim.parameters import load_parameter_set

    params = load_parameter_set("two-axle-wagon")
    return (linear_critical_speed(params).speed_kmh,
            linear_critical_speed(params.with_values(k_ox=2 * params["k_ox"])).speed_kmh)


def test_a_file_vehicle_is_the_builtin_it_copies_and_an_edit_reaches_the_next_run(tmp_path, builtin_wagon_kmh):
    """The user's wagon gives the built-in wagon's linear critical speed (same equations, other code:
    1e-9); with k_extra = k_ox in the TOML and then 2 k_ox written into the file instead, the built-in
    wagon's with k_ox doubled; the edited file is regenerated on the next run with a notice."""
    path = write_wagon(tmp_path / "work")
    cache = tmp_path / "cache"
    first = railsim(["critical-speed", "--linear", "--model", str(path), "--json"], tmp_path, cache)
    assert first.returncode == 0, first.stderr
    assert "generated vehicle 'wagon'" in first.stderr
    assert linear_kmh(first) == pytest.approx(builtin_wagon_kmh[0], rel=1e-9)
    again = railsim(["critical-speed", "--linear", "--model", str(path), "--json"], tmp_path, cache)
    assert "generat" not in again.stderr  # cached
    assert linear_kmh(again) == linear_kmh(first)
    path.write_text(WAGON.replace('p["k_ox"] + p["k_extra"]', '2 * p["k_ox"] + p["k_extra"]'))
    edited = railsim(["critical-speed", "--linear", "--model", str(path), "--json"], tmp_path, cache)
    assert "generated vehicle 'wagon'" in edited.stderr
    assert linear_kmh(edited) == pytest.approx(builtin_wagon_kmh[1], rel=1e-9)
    assert len([p for p in (cache / "vehicles").iterdir() if not p.name.startswith(".")]) == 2


@pytest.mark.slow  # four generations
def test_two_files_of_one_name_do_not_collide(tmp_path, builtin_wagon_kmh):
    """wagon.py in two folders, one with the stiffer axle boxes: each run gets its own answer from
    warm caches (the content hash keys the generated code and the compiled kernels)."""
    cache = tmp_path / "cache"
    plain = write_wagon(tmp_path / "a")
    stiff = write_wagon(tmp_path / "b", WAGON.replace('p["k_ox"] + p["k_extra"]', '2 * p["k_ox"] + p["k_extra"]'))
    for _ in range(2):
        assert linear_kmh(railsim(["critical-speed", "--linear", "--model", str(plain), "--json"], tmp_path,
                                  cache)) == pytest.approx(builtin_wagon_kmh[0], rel=1e-9)
        assert linear_kmh(railsim(["critical-speed", "--linear", "--model", str(stiff), "--json"], tmp_path,
                                  cache)) == pytest.approx(builtin_wagon_kmh[1], rel=1e-9)


@pytest.mark.slow  # a generation (the command line's test above is the fast tier's)
def test_the_api_loads_a_file_and_its_set(tmp_path, monkeypatch, builtin_wagon_kmh, own_registry):
    """Vehicle.from_file and load_parameter_set(PATH.toml): the set names its vehicle by file, the
    extra parameter is in the vehicle's catalogue, and the set's k_extra acts as k_ox does."""
    from railsim import RailsimInputError, Vehicle, load_parameter_set
    from railsim.linear.stability import linear_critical_speed

    monkeypatch.setenv("RAILSIM_CACHE_DIR", str(tmp_path / "cache"))
    path = write_wagon(tmp_path / "work", k_extra=256e3)  # k_extra = k_ox: the doubled stiffness
    vehicle = Vehicle.from_file(path)
    assert vehicle.name == "wagon" and vehicle.file == path and "wagon-contact" in vehicle.forms
    assert vehicle.parameter_sets == (str(path.with_suffix(".toml")),)
    params = load_parameter_set(path.with_suffix(".toml"))
    assert params.vehicle is vehicle and params.unit("k_extra") == "N/m"
    assert linear_critical_speed(params).speed_kmh == pytest.approx(builtin_wagon_kmh[1], rel=1e-9)
    assert vehicle.default_parameters().values == params.values
    path.write_text(WAGON.replace('p["k_ox"] + p["k_extra"]', '2 * p["k_ox"] + p["k_extra"]'))
    with pytest.raises(RailsimInputError, match="has changed since this process loaded its vehicle 'wagon'"):
        Vehicle.from_file(path)  # one version per process: its kernels are loaded


def test_the_contact_form_waits_for_its_first_run_and_an_edit_before_it_is_refused(tmp_path, monkeypatch,
                                                                                   own_registry):
    """`railsim generate` derives the forms off the tables alone and says when the contact form
    follows; the catalogue of parameters and the forms' titles are known without it (from the symbolic
    model: the summary the slow test below checks against the derived sidecar); a file edited before
    the contact form's first run is refused, with nothing written."""
    from railsim import RailsimInputError, Vehicle, layout
    from railsim.parameters import load_parameter_set, unused_parameters

    path = write_wagon(tmp_path / "work")
    cache = tmp_path / "cache"
    made = railsim(["generate", str(path)], tmp_path, cache)
    assert made.returncode == 0, made.stderr
    assert "deriving the equations of wagon, some seconds each (the forms on contact tables on their first run)" \
        in made.stderr
    assert "derived on their first run (or now: --contact): wagon-contact" in made.stdout
    (folder,) = (cache / "vehicles").iterdir()
    assert not (folder / "contact").exists()

    monkeypatch.setenv("RAILSIM_CACHE_DIR", str(cache))
    vehicle = Vehicle.from_file(path)
    assert layout.pending("wagon-contact") and not layout.pending("wagon")
    assert layout.summary("wagon-contact")["title"].endswith("on tabulated wheel-rail contact")
    params = load_parameter_set(path.with_suffix(".toml"))
    assert unused_parameters(["k_extra", "mu", "k_oy"], vehicle.name) == []  # the contact form's mu counts
    assert not (folder / "contact").exists()
    path.write_text(WAGON.replace('p["k_ox"] + p["k_extra"]', '2 * p["k_ox"] + p["k_extra"]'))
    with pytest.raises(RailsimInputError, match="has changed since this process loaded its vehicle 'wagon'"):
        layout.generated("wagon-contact")
    assert not (folder / "contact").exists() and params.vehicle is vehicle
    assert [p.name for p in folder.iterdir() if p.name.startswith(".")] == []  # no staging left


@pytest.mark.slow  # derives the wagon's contact form (two points per wheel: two to three minutes)
def test_the_contact_form_is_derived_on_its_first_run_as_the_builtin_one(tmp_path):
    """The first run on contact tables derives the contact form, once, with a notice; it gives the
    built-in two-axle wagon's answer on the same tables (1e-9), and its derived parameter vector is
    the summary's the catalogue used before."""
    path = write_wagon(tmp_path / "work")
    cache = tmp_path / "cache"
    args = ["critical-speed", "--linear", "--model", str(path), "--contact", "--json"]
    first = railsim(args, tmp_path, cache)
    assert first.returncode == 0, first.stderr
    assert "generating wagon-contact of vehicle 'wagon' (its first run on contact tables" in first.stderr
    again = railsim(args, tmp_path, cache)
    assert "generat" not in again.stderr and linear_kmh(again) == linear_kmh(first)
    builtin = railsim(["critical-speed", "--linear", "--model", "two-axle-wagon", "--contact", "--json"], tmp_path, cache)
    assert linear_kmh(first) == pytest.approx(linear_kmh(builtin), rel=1e-9)
    (folder,) = (cache / "vehicles").iterdir()
    summary = json.loads((folder / "vehicle.json").read_text())["deferred"]["wagon-contact"]
    derived = json.loads((folder / "contact" / "wagon_contact.json").read_text())
    assert summary["parameter_vector"] == derived["parameter_vector"]
    assert summary["title"] == derived["title"] and summary["internal"] == derived["internal"]


@pytest.mark.slow  # compiles the time loop and the shooting flow for the user's vehicle (about a minute)
def test_a_file_vehicle_runs_simulate_nonlinear_and_a_sweep(tmp_path, builtin_wagon_kmh):
    """simulate, the nonlinear critical speed and a sweep (workers in fresh processes, which must
    find the user's vehicle from its pickled name) run on the user's file; the sweep's linear
    critical speeds are the built-in wagon's at the same k_ox."""
    path = write_wagon(tmp_path / "work")
    cache = tmp_path / "cache"
    run = railsim(["simulate", "--model", str(path), "--speed", "30", "--duration", "2", "--initial", "y_1=0.003"],
                  tmp_path, cache)
    assert run.returncode == 0, run.stderr
    nonlinear = railsim(["critical-speed", "--nonlinear", "--model", str(path), "--json"], tmp_path, cache)
    assert nonlinear.returncode in (0, 3), nonlinear.stderr
    assert json.loads(nonlinear.stdout)["vehicle"] == "wagon"
    store = str(tmp_path / "s.sqlite")
    sweep = railsim(["sweep", "--model", str(path), "--param", "k_ox=256e3:512e3:2", "--quantity", "linear",
                     "--workers", "2", "--store", store], tmp_path, cache)
    assert sweep.returncode == 0, sweep.stderr
    export = railsim(["sweep", "export", store, "--csv", str(tmp_path / "s.csv")], tmp_path, cache)
    assert export.returncode == 0, export.stderr
    header, *rows = (line.split(",") for line in (tmp_path / "s.csv").read_text().splitlines())
    speeds = [float(row[header.index("linear_critical_speed_kmh")]) for row in rows]
    assert speeds == pytest.approx(builtin_wagon_kmh, rel=1e-9)  # k_ox and 2 k_ox


BAD = {
    "a syntax error": (WAGON.replace("def build(name):", "def build(name)"), "line 10", "SyntaxError"),
    "a body with no mass": (WAGON.replace('p["m_c"], p["I_cz"]', '0, p["I_cz"]'), "line 27",
                            "body 'carbody' has coordinate y_c but no mass"),
    "a coordinate owned twice": (WAGON.replace('q[f"psi_{i}"], roll', 'q["psi_c"], roll'), "line 27",
                                 "coordinate psi_c is owned by two bodies"),
    "an undeclared parameter": (WAGON.replace('p["k_ox"] + p["k_extra"]', 'p["k_ox"] + p["k_other"]'), "line 21",
                                "parameter 'k_other' is not declared"),
    "a file that is not a vehicle": ('"""Notes."""\nX = 1\n', "wagon.py", "is not a vehicle file"),
    "a built-in vehicle's name": (WAGON, "bogie.py", "vehicle name 'bogie'"),
}


@pytest.mark.parametrize("case", BAD)
def test_a_malformed_file_is_one_message_exit_2_and_nothing_cached(tmp_path, case):
    source, where, says = BAD[case]
    path = write_wagon(tmp_path / "work", source, stem="bogie" if case == "a built-in vehicle's name" else "wagon")
    cache = tmp_path / "cache"
    result = railsim(["critical-speed", "--linear", "--model", str(path)], tmp_path, cache)
    assert result.returncode == 2, result.stderr
    error = [line for line in result.stderr.splitlines() if line.startswith("railsim: error")]
    assert len(error) == 1 and str(path) in error[0] and where in error[0] and says in error[0], result.stderr
    assert result.stderr.count("\n") == 1, "one message, no notice of a generation"
    assert not (cache / "vehicles").exists() or not any((cache / "vehicles").iterdir()), "nothing is cached"


@pytest.mark.slow  # a generation: the file's vehicle is known only then
def test_a_set_naming_another_vehicle_is_refused(tmp_path):
    path = write_wagon(tmp_path / "work", vehicle="paper")
    result = railsim(["critical-speed", "--linear", "--model", str(path)], tmp_path, tmp_path / "cache")
    assert result.returncode == 2
    assert "is a parameter set for vehicle 'paper', not for 'wagon'" in result.stderr


@pytest.mark.slow  # a generation
def test_a_read_only_cache_falls_back_and_says_where(tmp_path, builtin_wagon_kmh):
    """No RAILSIM_CACHE_DIR, a home cache that cannot be made: the temporary folder, with a notice."""
    path = write_wagon(tmp_path / "work")
    environment = {k: v for k, v in os.environ.items() if k != "RAILSIM_CACHE_DIR"}
    environment.update(XDG_CACHE_HOME="/proc/railsim-no-such-cache", TMPDIR=str(tmp_path / "tmp"))
    (tmp_path / "tmp").mkdir()
    result = subprocess.run([sys.executable, "-m", "railsim.cli", "critical-speed", "--linear", "--model", str(path),
                             "--json"], cwd=tmp_path, env=environment, capture_output=True, text=True, timeout=600)
    assert linear_kmh(result) == pytest.approx(builtin_wagon_kmh[0], rel=1e-9)
    assert f"generated vehicles go to {tmp_path / 'tmp'}" in result.stderr


@pytest.mark.slow  # a generation
def test_a_package_registers_vehicles_by_entry_point(tmp_path, builtin_wagon_kmh):
    """A distribution with entry point railsim.vehicles: my-wagon = fleet.wagon is found by name on
    every command and listed by railsim models."""
    site = tmp_path / "site"
    write_wagon(site / "fleet", vehicle="my-wagon")
    (site / "fleet" / "__init__.py").write_text("")
    info = site / "fleet-1.0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: fleet\nVersion: 1.0\n")
    (info / "entry_points.txt").write_text("[railsim.vehicles]\nmy-wagon = fleet.wagon\n")
    cache, env = tmp_path / "cache", {"PYTHONPATH": str(site)}
    result = railsim(["critical-speed", "--linear", "--model", "my-wagon", "--json"], tmp_path, cache, **env)
    assert linear_kmh(result) == pytest.approx(builtin_wagon_kmh[0], rel=1e-9)
    listed = railsim(["models", "--json"], tmp_path, cache, **env)
    assert listed.returncode == 0, listed.stderr
    assert "my-wagon" in [entry["vehicle"] for entry in json.loads(listed.stdout)]


@pytest.mark.slow  # two generations (about 3 min); the guide page's own example runs the coach in the fast tier
def test_the_guides_coach_is_the_paper_car_with_stiffer_vertical_secondary_springs(tmp_path, monkeypatch,
                                                                                   own_registry):
    """docs/guide/your-own-vehicle.md's coach: Table 1's car with an anti-roll bar k_arb per bogie.
    The bar's V = 1/2 k_arb (phi_c - phi_b)^2 equals that of the vertical secondary pair's
    2 * 1/2 k (d_s (phi_c - phi_b))^2 at k = k_arb / (2 d_s^2): the coach is the built-in car with k_cz
    raised by that much (same equations, generated apart: 1e-9), and at k_arb = 0 it is Table 1's."""
    from railsim import Vehicle, linear_critical_speed, load_parameter_set
    from tests.oracles import headline

    monkeypatch.setenv("RAILSIM_CACHE_DIR", str(tmp_path / "cache"))
    for file in (ROOT / "docs" / "guide" / "own-vehicle").iterdir():
        (tmp_path / file.name).write_bytes(file.read_bytes())
    coach = Vehicle.from_file(tmp_path / "coach.py").default_parameters()
    table1 = load_parameter_set()
    stiffer = table1.with_values(k_cz=table1["k_cz"] + coach["k_arb"] / (2 * table1["d_s"] ** 2))
    assert coach["k_arb"] == 1e6
    assert linear_critical_speed(coach).speed_kmh == pytest.approx(linear_critical_speed(stiffer).speed_kmh, rel=1e-9)
    bare = linear_critical_speed(coach.with_values(k_arb=0.0)).speed_kmh
    assert round(bare, 2) == headline.LINEAR_CRITICAL
