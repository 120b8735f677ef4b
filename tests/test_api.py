"""The Python API: results with their data, xarray conversions, and errors in the library's terms."""

import numpy as np
import pytest

import railsim
from railsim.errors import NumericalError, RailsimInputError
from railsim.layout import bodies


@pytest.fixture(scope="module")
def run(table1_set):
    options = railsim.SimulationOptions(speed=50.0, duration=1.0, initial={"y_1": 0.003})
    return railsim.simulate(table1_set, options)


@pytest.fixture(scope="module")
def table1_set():
    return railsim.load_parameter_set()


def test_a_time_history_as_a_dataset(run):
    """Every signal of the result, under its name, with its unit; time the coordinate."""
    ds = run.to_xarray()
    np.testing.assert_array_equal(ds["time"].values, run.time)
    names = railsim.coordinates()
    for k, name in enumerate(names):
        np.testing.assert_array_equal(ds[name].values, run.q[:, k])
        np.testing.assert_array_equal(ds[f"{name}_dd"].values, run.qdd[:, k])
    assert ds["y_1"].attrs["units"] == "m" and ds["psi_1"].attrs["units"] == "rad"
    assert ds["y_1_d"].attrs["units"] == "m/s" and ds["phi_c_dd"].attrs["units"] == "rad/s^2"
    assert ds["eta_1"].attrs["units"] == "m" and ds["F_d1"].attrs["units"] == "N"
    assert ds["time"].attrs["units"] == "s" and ds.attrs["metadata"].startswith("{")


def test_root_locus_brackets_the_linear_critical_speed(table1_set):
    """The largest real part is negative below the critical speed and positive above it (the
    definition of the linear critical speed, checked on the locus's own eigenvalues)."""
    speeds = railsim.kmh_to_ms(np.array([150.0, 200.0, 214.0, 217.0, 260.0]))
    locus = railsim.root_locus(table1_set, speeds)
    largest = locus.eigenvalues.real.max(axis=1)
    assert np.all(largest[:3] < 0) and np.all(largest[3:] > 0)
    assert 214 < locus.critical.speed_kmh < 217
    ds = locus.to_xarray()
    assert ds["real"].shape == (5, 2 * len(railsim.coordinates())) and ds["frequency"].attrs["units"] == "Hz"
    assert set(np.unique(locus.dominant_body)) <= set(bodies())
    assert locus.plot().axes


@pytest.mark.parametrize("call, message", [
    (lambda ps: railsim.linear_critical_speed(ps, vmin=-3.0), "vmin = -3 m/s; expected a speed from"),
    (lambda ps: railsim.modes(ps, float("nan")), "speed = nan m/s; expected a speed from"),
    (lambda ps: railsim.parameter_sweep(ps, {"nosuch": [1.0, 2.0]}), "nosuch"),
    (lambda ps: railsim.parameter_sweep(ps, {"m_o": [1410.0, -5.0]}), "m_o = -5 kg"),  # every value, upfront
    (lambda ps: railsim.parameter_sweep(ps, {"k_oy": [1e6, float("nan")]}), "grid['k_oy']: expected finite values"),
    (lambda ps: railsim.parameter_sweep(ps, [1.0]), "grid: expected a dict"),
    (lambda ps: railsim.parameter_sweep(ps, {"k_oy": [1e6, 2e6]}, log=("k_cy",)), "log k_cy: not swept"),
    (lambda ps: railsim.root_locus(ps, [50.0]), "speeds: expected at least two"),
    (lambda ps: railsim.comfort(ps, duration=-1.0), "duration = -1 s; expected a number > 0 s"),
])
def test_bad_input_names_the_argument_in_library_terms(table1_set, call, message):
    with pytest.raises(RailsimInputError) as info:
        call(table1_set)
    assert message in str(info.value)
    assert "--" not in str(info.value)  # no command-line flag in a library message


def test_numerical_failures_are_not_input_errors():
    assert issubclass(NumericalError, RuntimeError) and not issubclass(NumericalError, ValueError)
    assert issubclass(RailsimInputError, ValueError)
    from railsim.cycles.continuation import NewtonFailure
    from railsim.cycles.critical import NotFound
    from railsim.cycles.hopf import NoBifurcation
    from railsim.cycles.nonlinear import HuntingNotFound, RunFailed

    for kind in (NewtonFailure, NotFound, NoBifurcation, HuntingNotFound, RunFailed, railsim.SimulationFailed):
        assert issubclass(kind, NumericalError) and not issubclass(kind, RailsimInputError), kind


def test_no_hopf_point_in_range_is_a_numerical_error(table1_set):
    with pytest.raises(NumericalError, match="no Hopf bifurcation between 100 and 150 km/h"):
        railsim.hopf_diagram(table1_set, vmin=railsim.kmh_to_ms(100), vmax=railsim.kmh_to_ms(150))


def test_every_cli_rewording_matches_a_library_message():
    """The command line shows library messages in its flags (cli/common.CLI_WORDING): each library
    phrase it rewrites must still occur in the library's source, or the rewording is dead."""
    import re
    from pathlib import Path

    from railsim.cli.common import CLI_WORDING

    package = Path(railsim.__file__).parent
    library = "\n".join(p.read_text() for p in package.rglob("*.py") if "cli" not in p.relative_to(package).parts)
    library = re.sub(r"\"\s*\n\s*f?\"", "", library)  # string literals continued on the next line, joined
    for phrase, _ in CLI_WORDING:
        plain = re.sub(r"(?<!\\)\((?:[^()\\]|\\.)*\)", "\0", phrase.lstrip("^"))  # groups cut out
        pieces = re.sub(r"\\(.)", r"\1", plain).split("\0")  # escapes undone: the plain text between groups
        core = max(pieces, key=len).strip()
        assert len(core) >= 4 and core in library, phrase


def test_comfort_result(table1_set):
    """A short passive run: the assessment's peak floor acceleration is the peak of the floor
    signal in the Dataset after the settling time (the same signal two ways)."""
    result = railsim.comfort(table1_set, dampers=("passive",), duration=8.0, settle=2.0)
    ds = result.to_xarray()
    assessment = result.assessments["passive"]
    floor = [name for name in ds.data_vars if name.startswith("passive: ") and "m/s^2" in name]
    assert len(floor) == 3
    after = ds["time"] >= 2.0
    peak = max(float(np.abs(ds[name].where(after, drop=True)).max()) for name in floor)
    assert assessment["peak_lateral_acc"] == pytest.approx(peak, rel=0.05)
    assert result.plot().axes


def test_the_library_neither_imports_the_cli_nor_speaks_in_flags():
    """Layers: nothing outside railsim.cli imports it, and no library error message names a flag."""
    import ast
    import re
    from pathlib import Path

    package = Path(railsim.__file__).parent
    for path in package.rglob("*.py"):
        if "cli" in path.relative_to(package).parts:
            continue
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom):
                assert not (node.module or "").startswith("railsim.cli"), path
            if isinstance(node, ast.Raise) and node.exc is not None:
                text = " ".join(c.value for c in ast.walk(node.exc)
                                if isinstance(c, ast.Constant) and isinstance(c.value, str))
                assert not re.search(r"(?<![\w`])--[a-z]", text.replace("--nthreads", "")), (path, node.lineno)
