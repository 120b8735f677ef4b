"""Every public function of ``railsim`` refuses a wrong type or value with `RailsimInputError` naming
the argument (issue 29, item 7), fed random wrong values by hypothesis.

Each case replaces one argument of a cheap valid call by a value drawn from a strategy of values that
are wrong for it: of another type, not finite, out of the argument's range. None of them is a
valid input, so the only right answer is the input error; an AttributeError, TypeError, KeyError,
ZeroDivisionError or numpy's errors from deep inside is the defect this test finds. The draws are
derandomized, so a run is the same run everywhere.
"""

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import railsim
from railsim.errors import RailsimInputError

NAN, INF = math.nan, math.inf

# Values no numeric argument takes.
NOT_A_NUMBER = st.one_of(st.none(), st.booleans(), st.text(max_size=4), st.lists(st.integers(), max_size=2),
                         st.dictionaries(st.text(max_size=2), st.integers(), max_size=1),
                         st.complex_numbers(allow_nan=False, allow_infinity=False, min_magnitude=1e-3),
                         st.builds(object))
NOT_FINITE = st.sampled_from([NAN, INF, -INF])
NOT_POSITIVE = st.one_of(NOT_A_NUMBER, NOT_FINITE, st.floats(max_value=0.0, allow_nan=False),
                         st.integers(max_value=0))
NEGATIVE = st.one_of(NOT_A_NUMBER, NOT_FINITE, st.floats(max_value=-1e-9, allow_nan=False),
                     st.integers(max_value=-1))
# For arguments that take arrays of positive numbers: lists of wrong elements only.
NOT_POSITIVE_ELEMENTS = st.one_of(NOT_POSITIVE.filter(lambda v: not isinstance(v, list)),
                                  st.lists(NOT_POSITIVE.filter(lambda v: not isinstance(v, list)), min_size=1,
                                           max_size=2))
# Speeds [m/s]: railsim takes 1 to 1000 km/h.
NOT_A_SPEED = st.one_of(NOT_POSITIVE, st.floats(min_value=300.0, allow_infinity=False), st.floats(0.0, 0.2))
NOT_A_FLAG = st.one_of(st.none(), st.integers(), st.floats(), st.text(max_size=3), st.lists(st.booleans(), max_size=2))
NOT_CALLABLE = st.one_of(st.integers(), st.text(max_size=3), st.lists(st.integers(), max_size=2), st.booleans())
NOT_TEXT = st.one_of(st.integers(), st.floats(), st.booleans(), st.lists(st.text(max_size=2), max_size=2),
                     st.builds(object))


def not_one_of(*names):
    """Any non-text value, or text that is none of ``names``."""
    return st.one_of(NOT_TEXT, st.text(max_size=8).filter(lambda text: text not in names))


def not_a_count(low=1):
    return st.one_of(st.none(), st.booleans(), st.text(max_size=3), st.floats(), st.integers(max_value=low - 1))


NOT_SPEEDS = st.one_of(NOT_A_NUMBER.filter(lambda v: not isinstance(v, list)), st.lists(NOT_A_SPEED, min_size=2,
                                                                                         max_size=3))
NOT_A_PARAMETER_SET = st.one_of(NOT_A_NUMBER, st.sampled_from(["table1", "paper", Path("table1.toml")]))
NOT_A_PATH = NOT_TEXT  # a random text is a valid path: only other types are certainly wrong
NOT_A_TRACK = st.one_of(NOT_A_NUMBER, st.sampled_from(["periodic", "psd"]))


@pytest.fixture(scope="module")
def p():
    return railsim.load_parameter_set()


def _options(**changes):
    return railsim.SimulationOptions(**({"speed": 50.0, "duration": 0.05} | changes))


def _geometry():
    return railsim.contact_geometry(y_max=0.002, step=1e-3)


# (label, call(params, **{argument: value}), argument, strategy of wrong values)
CASES = [
    ("load_parameter_set", lambda p, **kw: railsim.load_parameter_set(**kw), "path_or_name",
     st.one_of(NOT_TEXT.filter(lambda v: v is not None), st.text(min_size=1, max_size=6).map(lambda t: f"/nonexistent/{t}"))),
    ("load_parameter_set", lambda p, **kw: railsim.load_parameter_set(**kw), "overrides",
     st.one_of(st.lists(st.integers(), max_size=2), st.text(min_size=1, max_size=3), st.integers(),
               st.dictionaries(st.sampled_from(["k_oy", "m_c"]), NEGATIVE, min_size=1, max_size=1))),
    ("load_parameter_set", lambda p, **kw: railsim.load_parameter_set(**kw), "vehicle",
     not_one_of(*railsim.vehicles()).filter(lambda v: v is not None)),
    ("with_values", lambda p, **kw: p.with_values(**kw), "k_oy", NEGATIVE),
    ("with_contact", lambda p, **kw: p.with_contact(**kw), "tables", NOT_A_NUMBER.filter(lambda v: v is not None)),
    ("linearize", lambda p, **kw: railsim.linearize(**({"params": p, "speed": 50.0} | kw)), "params", NOT_A_PARAMETER_SET),
    ("linearize", lambda p, **kw: railsim.linearize(p, **kw), "speed", NOT_A_SPEED),
    ("modes", lambda p, **kw: railsim.modes(**({"params": p, "speed": 50.0} | kw)), "params", NOT_A_PARAMETER_SET),
    ("modes", lambda p, **kw: railsim.modes(p, **kw), "speed", NOT_A_SPEED),
    ("linear_critical_speed", lambda p, **kw: railsim.linear_critical_speed(**({"params": p} | kw)), "params",
     NOT_A_PARAMETER_SET),
    ("linear_critical_speed", lambda p, **kw: railsim.linear_critical_speed(p, **kw), "vmin", NOT_A_SPEED),
    ("linear_critical_speed", lambda p, **kw: railsim.linear_critical_speed(p, **kw), "vmax", NOT_A_SPEED),
    ("linear_critical_speed", lambda p, **kw: railsim.linear_critical_speed(p, **kw), "step",
     st.one_of(NOT_POSITIVE, st.floats(1e-12, 1e-6))),
    ("linear_critical_speed", lambda p, **kw: railsim.linear_critical_speed(p, **kw), "tolerance",
     st.one_of(NOT_POSITIVE, st.floats(1e-15, 1e-12))),
    ("root_locus", lambda p, **kw: railsim.root_locus(**({"params": p, "speeds": [40.0, 50.0]} | kw)), "params",
     NOT_A_PARAMETER_SET),
    ("root_locus", lambda p, **kw: railsim.root_locus(p, **kw), "speeds", NOT_SPEEDS),
    ("SimulationOptions", lambda p, **kw: _options(**kw), "speed", NOT_A_SPEED),
    ("SimulationOptions", lambda p, **kw: _options(**kw), "duration", NOT_POSITIVE),
    ("SimulationOptions", lambda p, **kw: _options(**kw), "rtol", st.one_of(NOT_POSITIVE, st.floats(1.0, 1e9))),
    ("SimulationOptions", lambda p, **kw: _options(**kw), "atol", NOT_POSITIVE),
    ("SimulationOptions", lambda p, **kw: _options(**kw), "sample_rate", NOT_POSITIVE),
    ("SimulationOptions", lambda p, **kw: _options(**kw), "method", not_one_of("auto", "dopri5", "dop853", "bdf",
                                                                               "rosenbrock", "rk4")),
    ("SimulationOptions", lambda p, **kw: _options(**kw), "linear", NOT_A_FLAG),
    ("SimulationOptions", lambda p, **kw: _options(**kw), "substeps", not_a_count()),
    ("SimulationOptions", lambda p, **kw: _options(**kw), "initial",
     st.one_of(st.lists(st.integers(), max_size=2), st.integers(), st.text(min_size=1, max_size=2),
               st.dictionaries(st.just("y_1"), st.one_of(NOT_A_NUMBER, NOT_FINITE), min_size=1))),
    ("simulate", lambda p, **kw: railsim.simulate(**({"params": p, "options": _options()} | kw)), "params",
     NOT_A_PARAMETER_SET),
    ("simulate", lambda p, **kw: railsim.simulate(p, **({"options": _options()} | kw)), "options", NOT_A_NUMBER),
    ("simulate", lambda p, **kw: railsim.simulate(p, _options(), **kw), "track", NOT_A_TRACK.filter(lambda v: v is not None)),
    ("simulate", lambda p, **kw: railsim.simulate(p, _options(), **kw), "damper",
     st.one_of(NOT_A_TRACK.filter(lambda v: v is not None), st.just("skyhook"))),
    ("simulate", lambda p, **kw: railsim.simulate(p, _options(), **kw), "progress", NOT_CALLABLE),
    ("make_track", lambda p, **kw: railsim.make_track(**kw), "kind", not_one_of("none", "periodic", "bump", "psd", "file")),
    ("make_track", lambda p, **kw: railsim.make_track("periodic", wavelength=20.0, **kw), "amplitude", NEGATIVE),
    ("make_track", lambda p, **kw: railsim.make_track("periodic", amplitude=1e-3, **kw), "wavelength", NOT_POSITIVE),
    ("DamperLaw", lambda p, **kw: railsim.DamperLaw(**kw), "name", not_one_of(
        "passive", "balance-logic", "skyhook", "skyhook-continuous", "groundhook")),
    ("DamperLaw", lambda p, **kw: railsim.DamperLaw("skyhook", **kw), "c_sky", NOT_POSITIVE),
    ("nonlinear_critical_speed", lambda p, **kw: railsim.nonlinear_critical_speed(**({"params": p} | kw)), "params",
     NOT_A_PARAMETER_SET),
    ("nonlinear_critical_speed", lambda p, **kw: railsim.nonlinear_critical_speed(p, **kw), "method",
     not_one_of("path", "brute", "ramp")),
    ("nonlinear_critical_speed", lambda p, **kw: railsim.nonlinear_critical_speed(p, **kw), "vmin",
     NOT_A_SPEED.filter(lambda v: v is not None)),
    ("nonlinear_critical_speed", lambda p, **kw: railsim.nonlinear_critical_speed(p, **kw), "vmax",
     NOT_A_SPEED.filter(lambda v: v is not None)),
    ("nonlinear_critical_speed", lambda p, **kw: railsim.nonlinear_critical_speed(p, **kw), "smoothing", NEGATIVE),
    ("nonlinear_critical_speed", lambda p, **kw: railsim.nonlinear_critical_speed(p, "ramp", **kw), "rates",
     st.one_of(NOT_POSITIVE.filter(lambda v: not isinstance(v, list)), st.lists(NOT_POSITIVE, min_size=1, max_size=2))),
    ("nonlinear_critical_speed", lambda p, **kw: railsim.nonlinear_critical_speed(p, "brute", **kw), "step",
     st.one_of(NOT_POSITIVE, st.floats(1e-12, 1e-7))),
    ("nonlinear_critical_speed", lambda p, **kw: railsim.nonlinear_critical_speed(p, "brute", **kw), "tolerance",
     st.one_of(NOT_POSITIVE, st.floats(1e-15, 1e-12))),
    ("nonlinear_critical_speed", lambda p, **kw: railsim.nonlinear_critical_speed(p, **kw), "progress", NOT_CALLABLE),
    ("hopf_diagram", lambda p, **kw: railsim.hopf_diagram(**({"params": p} | kw)), "params", NOT_A_PARAMETER_SET),
    ("hopf_diagram", lambda p, **kw: railsim.hopf_diagram(p, **kw), "vmin", NOT_A_SPEED.filter(lambda v: v is not None)),
    ("hopf_diagram", lambda p, **kw: railsim.hopf_diagram(p, **kw), "vmax", NOT_A_SPEED.filter(lambda v: v is not None)),
    ("hopf_diagram", lambda p, **kw: railsim.hopf_diagram(p, **kw), "smoothing", NEGATIVE),
    ("hopf_diagram", lambda p, **kw: railsim.hopf_diagram(p, **kw), "max_points", not_a_count(2)),
    ("hopf_diagram", lambda p, **kw: railsim.hopf_diagram(p, **kw), "seed", NOT_A_FLAG),
    ("hopf_diagram", lambda p, **kw: railsim.hopf_diagram(p, **kw), "stop_at_fold", NOT_A_FLAG),
    ("hopf_diagram", lambda p, **kw: railsim.hopf_diagram(p, **kw), "follow_seed", NOT_A_FLAG),
    ("hopf_diagram", lambda p, **kw: railsim.hopf_diagram(p, **kw), "progress", NOT_CALLABLE),
    ("parameter_sweep", lambda p, **kw: railsim.parameter_sweep(**({"params": p, "grid": {"k_oy": [1e6, 2e6]}} | kw)),
     "params", NOT_A_PARAMETER_SET),
    ("parameter_sweep", lambda p, **kw: railsim.parameter_sweep(p, **kw), "grid",
     st.one_of(NOT_A_NUMBER.filter(lambda v: v != {}), st.just({}),
               st.dictionaries(st.sampled_from(["k_oy", "nosuch"]), st.lists(NOT_POSITIVE, min_size=1, max_size=2),
                               min_size=1, max_size=1))),
    ("parameter_sweep", lambda p, **kw: railsim.parameter_sweep(p, {"k_oy": [1e6, 2e6]}, **kw), "quantities",
     st.one_of(NOT_TEXT.filter(lambda v: not isinstance(v, list)), st.lists(not_one_of("linear", "nonlinear", "comfort"),
                                                                        min_size=1, max_size=2))),
    ("parameter_sweep", lambda p, **kw: railsim.parameter_sweep(p, {"k_oy": [1e6, 2e6]}, **kw), "method",
     not_one_of("path", "brute", "ramp")),
    ("parameter_sweep", lambda p, **kw: railsim.parameter_sweep(p, {"k_oy": [1e6, 2e6]}, **kw), "log",
     st.one_of(st.integers(), st.lists(st.integers(), min_size=1, max_size=2), st.just(("m_c",)))),
    ("parameter_sweep", lambda p, **kw: railsim.parameter_sweep(p, {"k_oy": [1e6, 2e6]}, **kw), "workers",
     not_a_count().filter(lambda v: v is not None)),
    ("parameter_sweep", lambda p, **kw: railsim.parameter_sweep(p, {"k_oy": [1e6, 2e6]}, **kw), "scheduler",
     NOT_TEXT.filter(lambda v: v is not None)),
    ("parameter_sweep", lambda p, **kw: railsim.parameter_sweep(p, {"k_oy": [1e6, 2e6]}, **kw), "store",
     st.one_of(st.integers(), st.lists(st.integers(), max_size=2), st.booleans())),
    ("parameter_sweep", lambda p, **kw: railsim.parameter_sweep(p, {"k_oy": [1e6, 2e6]}, **kw), "restart", NOT_A_FLAG),
    ("parameter_sweep", lambda p, **kw: railsim.parameter_sweep(p, {"k_oy": [1e6, 2e6]}, **kw), "progress",
     NOT_CALLABLE),
    ("comfort", lambda p, **kw: railsim.comfort(**({"params": p, "duration": 0.5, "settle": 0.1} | kw)), "params",
     NOT_A_PARAMETER_SET),
    ("comfort", lambda p, **kw: railsim.comfort(p, **({"duration": 0.5, "settle": 0.1} | kw)), "dampers",
     st.one_of(st.integers(), st.lists(not_one_of("passive", "balance-logic", "skyhook", "skyhook-continuous",
                                                  "groundhook"), min_size=1, max_size=2))),
    ("comfort", lambda p, **kw: railsim.comfort(p, **({"duration": 0.5, "settle": 0.1} | kw)), "speed", NOT_A_SPEED),
    ("comfort", lambda p, **kw: railsim.comfort(p, **({"settle": 0.1} | kw)), "duration", NOT_POSITIVE),
    ("comfort", lambda p, **kw: railsim.comfort(p, **({"duration": 0.5, "settle": 0.1} | kw)), "track",
     NOT_A_TRACK.filter(lambda v: v is not None)),
    ("comfort", lambda p, **kw: railsim.comfort(p, **({"duration": 0.5, "settle": 0.1} | kw)), "floor",
     NOT_A_TRACK.filter(lambda v: v is not None)),
    ("comfort", lambda p, **kw: railsim.comfort(p, **({"duration": 0.5} | kw)), "settle", NEGATIVE),
    ("comfort", lambda p, **kw: railsim.comfort(p, **({"duration": 0.5, "settle": 0.1} | kw)), "sample_rate",
     NOT_POSITIVE),
    ("comfort", lambda p, **kw: railsim.comfort(p, **({"duration": 0.5, "settle": 0.1} | kw)), "check_tolerances",
     NOT_A_FLAG),
    ("comfort", lambda p, **kw: railsim.comfort(p, **({"duration": 0.5, "settle": 0.1} | kw)), "progress",
     NOT_CALLABLE),
    ("reproduce", lambda p, **kw: railsim.reproduce(**({"folder": "/nonexistent/railsim"} | kw)), "folder", NOT_A_PATH),
    ("reproduce", lambda p, **kw: railsim.reproduce("/nonexistent/railsim", **kw), "params",
     NOT_A_PARAMETER_SET.filter(lambda v: v is not None)),
    ("reproduce", lambda p, **kw: railsim.reproduce("/nonexistent/railsim", **kw), "quick", NOT_A_FLAG),
    ("reproduce", lambda p, **kw: railsim.reproduce("/nonexistent/railsim", **kw), "progress", NOT_CALLABLE),
    ("read_profile", lambda p, **kw: railsim.read_profile(**kw), "source",
     st.one_of(NOT_TEXT, st.text(min_size=1, max_size=6).map(lambda t: f"/nonexistent/{t}.csv"))),
    ("read_profile", lambda p, **kw: railsim.read_profile("S1002", **kw), "kind", not_one_of("wheel", "rail").filter(
        lambda v: v is not None)),
    ("read_profile", lambda p, **kw: railsim.read_profile("S1002", **kw), "units", not_one_of("mm", "m").filter(
        lambda v: v is not None)),
    ("read_profile", lambda p, **kw: railsim.read_profile("S1002", **kw), "mirror", NOT_A_FLAG),
    ("contact_geometry", lambda p, **kw: railsim.contact_geometry(**kw), "wheel",
     st.one_of(NOT_TEXT, st.text(min_size=1, max_size=4).map(lambda t: f"/nonexistent/{t}.csv"))),
    ("contact_geometry", lambda p, **kw: railsim.contact_geometry(**kw), "rail", NOT_TEXT),
    ("contact_geometry", lambda p, **kw: railsim.contact_geometry(**kw), "rail_inclination",
     st.one_of(st.text(max_size=3), st.lists(st.integers(), max_size=2), st.floats(min_value=0.5), NOT_FINITE)),
    ("contact_geometry", lambda p, **kw: railsim.contact_geometry(**kw), "gauge",
     st.one_of(NOT_POSITIVE, st.sampled_from(["1.435", 1435.0, 14.35]))),
    ("contact_geometry", lambda p, **kw: railsim.contact_geometry(**kw), "flange_back",
     st.one_of(NOT_POSITIVE, st.sampled_from(["1.36", 1360.0]))),
    ("contact_geometry", lambda p, **kw: railsim.contact_geometry(**kw), "radius",
     st.one_of(NOT_POSITIVE, st.floats(min_value=5.0, allow_infinity=False))),
    ("contact_geometry", lambda p, **kw: railsim.contact_geometry(**kw), "y_max", NOT_POSITIVE),
    ("contact_geometry", lambda p, **kw: railsim.contact_geometry(**kw), "step", NOT_POSITIVE),
    ("contact_geometry", lambda p, **kw: railsim.contact_geometry(**kw), "sample_step",
     st.one_of(NOT_POSITIVE, st.floats(1e-12, 1e-8))),
    ("contact_geometry", lambda p, **kw: railsim.contact_geometry(**kw), "rail_mirror", NOT_A_FLAG),
    ("equivalent_conicity", lambda p, **kw: railsim.equivalent_conicity(**({"y": np.linspace(-0.01, 0.01, 41),
                                                                          "delta_r": 0.3 * np.linspace(-0.01, 0.01, 41),
                                                                          "amplitudes": [0.003]} | kw)), "y",
     st.one_of(NOT_A_NUMBER.filter(lambda v: not isinstance(v, list)), st.lists(NOT_FINITE, min_size=2, max_size=3))),
    ("equivalent_conicity", lambda p, **kw: railsim.equivalent_conicity(np.linspace(-0.01, 0.01, 41), **(
        {"delta_r": 0.3 * np.linspace(-0.01, 0.01, 41)} | kw)), "amplitudes",
     st.one_of(NOT_A_NUMBER.filter(lambda v: not isinstance(v, list)), st.lists(NOT_POSITIVE, min_size=1, max_size=2))),
    ("equivalent_conicity", lambda p, **kw: railsim.equivalent_conicity(
        np.linspace(-0.01, 0.01, 41), 0.3 * np.linspace(-0.01, 0.01, 41), [0.003], **kw), "method",
     not_one_of("integration", "regression")),
    ("hertz_ellipse", lambda p, **kw: railsim.hertz_ellipse(**({"a_curvature": 3.0, "b_curvature": 2.0,
                                                               "normal_force": 5e4} | kw)), "a_curvature",
     NOT_POSITIVE_ELEMENTS),
    ("hertz_ellipse", lambda p, **kw: railsim.hertz_ellipse(3.0, 2.0, **({"normal_force": 5e4} | kw)), "normal_force",
     NOT_POSITIVE_ELEMENTS),
    ("hertz_ellipse", lambda p, **kw: railsim.hertz_ellipse(3.0, 2.0, 5e4, **kw), "poisson",
     st.one_of(NEGATIVE, st.floats(0.5, 10.0, exclude_min=True))),
    ("hertz_ellipse", lambda p, **kw: railsim.hertz_ellipse(3.0, 2.0, 5e4, **kw), "young", NOT_POSITIVE),
    ("kalker_coefficients", lambda p, **kw: railsim.kalker_coefficients(**({"a_over_b": 1.0} | kw)), "a_over_b",
     NOT_POSITIVE_ELEMENTS),
    ("kalker_coefficients", lambda p, **kw: railsim.kalker_coefficients(1.0, **kw), "poisson",
     st.one_of(NEGATIVE, st.floats(0.5, 10.0, exclude_min=True))),
    ("coordinates", lambda p, **kw: railsim.coordinates(**kw), "vehicle", not_one_of(*railsim.vehicles())),
    ("kmh_to_ms", lambda p, **kw: railsim.kmh_to_ms(**kw), "kmh", st.one_of(st.none(), st.text(min_size=1, max_size=3),
                                                                          st.builds(object), st.booleans())),
    ("ms_to_kmh", lambda p, **kw: railsim.ms_to_kmh(**kw), "ms", st.one_of(st.none(), st.text(min_size=1, max_size=3),
                                                                        st.builds(object), st.booleans())),
]


def _from_geometry_case():
    from railsim.contact.tables import from_geometry

    geometry = {}

    def call(p, **kw):
        if "g" not in geometry:
            geometry["g"] = _geometry()
        return from_geometry(**({"geometry": geometry["g"]} | kw))

    return [("from_geometry", call, "geometry", NOT_A_NUMBER),
            ("from_geometry", call, "wheel_load", NOT_POSITIVE.filter(lambda v: v is not None)),
            ("from_geometry", call, "young", NOT_POSITIVE.filter(lambda v: v is not None)),
            ("from_geometry", call, "poisson", st.one_of(NEGATIVE.filter(lambda v: v is not None),
                                                         st.floats(0.5, 10.0, exclude_min=True)))]


CASES += _from_geometry_case()


# Arguments whose messages name them in other words: the file, the parameter at fault.
NAMED_AS = {"path_or_name": ("parameter file",), "overrides": ("k_oy", "m_c"), "dampers": ("damper law",)}


@pytest.mark.parametrize("label, call, argument, wrong", CASES, ids=[f"{c[0]}-{c[2]}" for c in CASES])
def test_a_wrong_argument_is_an_input_error_naming_it(p, label, call, argument, wrong):
    @settings(max_examples=25, deadline=None, derandomize=True, database=None,
              suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])
    @given(value=wrong)
    def check(value):
        with pytest.raises(RailsimInputError) as caught:
            call(p, **{argument: value})
        named = caught.value.argument == argument or any(name in str(caught.value)
                                                        for name in (argument, *NAMED_AS.get(argument, ())))
        assert named, f"{label}({argument}={value!r}): the message does not name {argument}: {caught.value}"

    check()
