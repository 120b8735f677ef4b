"""Designed track geometry: the curve's pieces, clothoid closed forms, balance speed, numba = numpy, CSV."""

import math

import numpy as np
import pytest

from railsim.errors import RailsimInputError
from railsim.cli.curve_options import parse_curve_options
from railsim.inputs.geometry import DesignedTrack, designed_at

G = 9.81
R, CANT, T, LC, SB, SA = 600.0, 0.150, 80.0, 300.0, 50.0, 40.0  # the curve the tests look at [m]
K = 1 / R


@pytest.fixture(scope="module")
def track():
    return DesignedTrack.curve(R, cant=CANT, transition=T, curve_length=LC, straight_before=SB,
                               straight_after=SA)


def test_curve_pieces(track):
    # Piece ends by the layout straight | transition | arc | transition | straight; exact up to rounding.
    ends = {0.0: (0, 0), SB: (0, 0), SB + T: (K, CANT), SB + T + LC: (K, CANT), SB + 2 * T + LC: (0, 0),
            SB + 2 * T + LC + SA: (0, 0)}
    for s, (kappa, cant) in ends.items():
        np.testing.assert_allclose(track.at(s), (kappa, cant), rtol=1e-12, atol=1e-15)
    # Linear in the transitions: the midpoints carry half the arc's values.
    np.testing.assert_allclose(track.at(SB + T / 2), (K / 2, CANT / 2), rtol=1e-12)
    np.testing.assert_allclose(track.at(SB + 1.5 * T + LC), (K / 2, CANT / 2), rtol=1e-12)
    # The end values hold beyond the ends.
    np.testing.assert_array_equal(track.at([-10.0, 1e4]), ([0, 0], [0, 0]))
    assert track.length == pytest.approx(SB + SA + 2 * T + LC, rel=1e-15)  # straights + 2 transitions + arc
    np.testing.assert_allclose(track.cant_angle(SB + T), math.asin(CANT / 1.5), rtol=1e-14)  # asin(cant/gauge)


def test_heading_and_offset(track):
    # Each clothoid turns kappa L/2, the arc kappa Lc: kappa (Lc + T) in all; rounding only.
    assert track.heading(track.s[-1] + 10) == pytest.approx(K * (LC + T), rel=1e-13)
    u = np.array([0.0, T / 3, T / 2, T])
    # Clothoid at small angles from its start: heading kappa u^2/(2T), offset kappa u^3/(6T) (exact cubic).
    np.testing.assert_allclose(track.heading(SB + u), K * u ** 2 / (2 * T), rtol=1e-12, atol=1e-16)
    np.testing.assert_allclose(track.lateral_offset(SB + u), K * u ** 3 / (6 * T), rtol=1e-12, atol=1e-16)
    # Arc: the parabola from the clothoid's end (offset kT^2/6, heading kT/2) with y'' = kappa.
    u = np.linspace(0, LC, 7)
    y = K * T ** 2 / 6 + K * T / 2 * u + K * u ** 2 / 2
    np.testing.assert_allclose(track.lateral_offset(SB + T + u), y, rtol=1e-12)
    # On the straights: 0 before, a straight line at the final heading after.
    np.testing.assert_array_equal(track.lateral_offset([-5.0, 0.0, SB]), 0.0)
    end = SB + 2 * T + LC
    y_end = track.lateral_offset(end)
    np.testing.assert_allclose(track.lateral_offset(end + 30.0), y_end + 30.0 * K * (LC + T), rtol=1e-12)


def test_zero_transition_is_a_step():
    step = DesignedTrack.curve(R, cant=CANT, curve_length=LC, straight_before=SB, straight_after=SA)
    np.testing.assert_array_equal(step.s, [0, SB, SB, SB + LC, SB + LC, SB + LC + SA])  # s given twice
    # Right-continuous: the arc's values from SB on, the straight's just before; back to 0 at SB + LC.
    np.testing.assert_array_equal(step.at([SB - 1e-9, SB, SB + LC - 1e-9, SB + LC]),
                                  ([0, K, K, 0], [0, CANT, CANT, 0]))
    assert step.heading(SB + LC + SA) == pytest.approx(K * LC, rel=1e-13)  # the arc alone turns kappa Lc
    u = np.linspace(0, LC, 5)
    np.testing.assert_allclose(step.lateral_offset(SB + u), K * u ** 2 / 2, rtol=1e-12)  # y'' = kappa from 0
    # No straights: the steps sit at the ends (values before s[0] are the first, 0).
    bare = DesignedTrack.curve(R, curve_length=LC, straight_before=0.0, straight_after=0.0)
    np.testing.assert_array_equal(bare.at([-1.0, 0.0, LC - 1e-9, LC]), ([0, K, K, 0], [0, 0, 0, 0]))


def test_balance_speed_and_deficiency(track):
    v_balance = math.sqrt(G * math.sin(math.asin(CANT / 1.5)) / K)  # v^2 kappa = g sin(theta): 87.3 km/h
    assert track.balance_speed(SB + T + 10) == pytest.approx(v_balance, rel=1e-13)
    v = 100 / 3.6
    deficiency = 1.5 * v ** 2 / (G * R) - CANT  # 46.6 mm at 100 km/h
    assert track.cant_deficiency(SB + T + 10, v) == pytest.approx(deficiency, rel=1e-12)
    assert track.cant_deficiency(SB + T + 10, v_balance) == pytest.approx(0.0, abs=1e-15)  # balanced
    assert track.cant_deficiency(10.0, v) == 0.0  # a straight
    assert np.isnan(track.balance_speed(10.0))  # no balance speed on a straight

    right = DesignedTrack.curve(R, cant=CANT, transition=T, curve_length=LC, straight_before=SB,
                                straight_after=SA, direction="right")
    s = np.linspace(-10, track.s[-1] + 10, 41)
    for a, b in zip(right.at(s), track.at(s)):
        np.testing.assert_array_equal(a, -b)  # mirror: kappa and cant negated exactly
    np.testing.assert_array_equal(right.lateral_offset(s), -track.lateral_offset(s))
    np.testing.assert_array_equal(right.balance_speed(s), track.balance_speed(s))  # nan on straights too
    np.testing.assert_array_equal(right.cant_deficiency(s, v), track.cant_deficiency(s, v))

    # Uncanted curve: balanced standing still (0); a cant leaning out of the curve: none (nan).
    flat = DesignedTrack([0, 100], [K, K], [0, 0])
    reverse = DesignedTrack([0, 100], [K, K], [-0.05, -0.05])
    assert flat.balance_speed(50.0) == 0.0 and np.isnan(reverse.balance_speed(50.0))
    assert reverse.cant_deficiency(50.0, 0.0) == pytest.approx(0.05, rel=1e-15)  # -cant at v = 0


def test_numba_agrees_with_numpy():
    rng = np.random.default_rng(3)
    tracks = [DesignedTrack.curve(R, cant=CANT, transition=T, curve_length=LC),
              DesignedTrack.curve(R, cant=CANT, curve_length=LC, straight_before=0.0),  # steps, one at s[0]
              DesignedTrack(np.cumsum(rng.uniform(0.5, 20, 40)), rng.uniform(-0.02, 0.02, 40),
                            rng.uniform(-0.2, 0.2, 40))]
    for track in tracks:
        arrays = track.arrays()
        s = np.concatenate([track.s, rng.uniform(track.s[0] - 50, track.s[-1] + 50, 300),
                            [track.s[0] - 1e-9, track.s[-1] + 1e-9, -1e9, 1e9]])
        got = np.array([designed_at(*arrays, x) for x in s]).T
        # Same segment and formula up to the order of operations: a few ulps.
        np.testing.assert_allclose(got, track.at(s), rtol=1e-12, atol=1e-17)
    assert np.isnan(designed_at(*tracks[0].arrays(), math.nan)).all()


def test_csv_round_trip(tmp_path):
    track = DesignedTrack.curve(R, cant=CANT, transition=T, curve_length=LC, direction="right")
    lines = ["# designed curve", "s_m,curvature_1pm,cant_mm", ""]
    lines += [f"{float(s)!r},{float(k)!r},{float(c) * 1e3!r}" for s, k, c in zip(*track.arrays())]
    path = tmp_path / "curve.csv"
    path.write_text("\n".join(lines) + "\n")
    read = DesignedTrack.from_csv(path)
    np.testing.assert_array_equal(read.s, track.s)
    np.testing.assert_array_equal(read.curvature, track.curvature)
    np.testing.assert_allclose(read.cant, track.cant, rtol=1e-15)  # mm -> m: at most one rounding
    assert read.gauge == track.gauge


def test_parse_curve_options():
    assert parse_curve_options(None) is None
    curve = parse_curve_options(-600.0, 150.0, 80.0, 300.0)  # --radius -600: a curve to the right
    np.testing.assert_allclose(curve.at(50 + 80 + 1), (-K, -CANT), rtol=1e-12)
    assert curve.length == pytest.approx(50 + 80 + 300 + 80 + 50, rel=1e-15)


@pytest.mark.parametrize("kwargs, match", [
    (dict(s=[0, 20, 10], curvature=[0, 0, 0], cant=[0, 0, 0]), r"s = 10 m comes after s = 20 m"),
    (dict(s=[0, 10, 10], curvature=[0, 0, 0], cant=[0, 0, 0]), r"s = 10 m repeats .*remove the duplicate"),
    (dict(s=[0, 10, 10, 10], curvature=[0, 0, 0.001, 0], cant=[0] * 4), r"s = 10 m is given a third time"),
    (dict(s=[0, 10], curvature=[0, math.nan], cant=[0, 0]), r"breakpoint 1: curvature is nan"),
    (dict(s=[0, math.inf], curvature=[0, 0], cant=[0, 0]), r"breakpoint 1: s is inf"),
    (dict(s=[0, 10], curvature=[0, 0.025], cant=[0, 0]), r"curvature = 0.025 1/m is a radius of 40 m"),
    (dict(s=[0, 10], curvature=[0, 0], cant=[0, -0.25]), r"cant = -0.25 m \(-250 mm\)"),
    (dict(s=[0, 10], curvature=[0, 0], cant=[0, 0.1], gauge=0.1), r"cant = 0.1 m .*not below the gauge 0.1"),
    (dict(s=[0, 10], curvature=[0, 0], cant=[0, 0], gauge=1435), r"gauge = 1435 m"),
    (dict(s=[0], curvature=[0], cant=[0]), r"has 1 breakpoint; expected at least 2"),
    (dict(s=[0, 10], curvature=[0, 0, 0], cant=[0, 0]), r"2, 3 and 2 values"),
    (dict(s=[[0, 10]], curvature=[0, 0], cant=[0, 0]), r"s has shape \(1, 2\)"),
    (dict(s=["a", "b"], curvature=[0, 0], cant=[0, 0]), r"s = \['a', 'b'\]"),
])
def test_bad_breakpoints(kwargs, match):
    with pytest.raises(RailsimInputError, match=match):
        DesignedTrack(**kwargs)


@pytest.mark.parametrize("kwargs, match", [
    (dict(radius=40.0), r"radius = 40 m; expected a radius >= 50 m"),
    (dict(radius=-600.0), r"radius = -600 m.*direction='right'"),
    (dict(radius=math.nan), r"radius = nan"),
    (dict(cant=0.25), r"cant = 0.25 m \(250 mm\)"),
    (dict(cant=150.0), r"cant = 150 m .*150 mm is 0.15"),
    (dict(cant=-0.1), r"cant = -0.1 m"),
    (dict(transition=-1.0), r"transition = -1 m; expected a length >= 0"),
    (dict(curve_length=math.inf), r"curve_length = inf"),
    (dict(straight_before=-5.0), r"straight_before = -5 m"),
    (dict(straight_after="10"), r"straight_after = '10' is not a number"),
    (dict(curve_length=0.0, transition=0.0), r"leave no curve"),
    (dict(direction="up"), r"direction = 'up'; expected 'left' or 'right'"),
    (dict(gauge=0.0), r"gauge = 0 m"),
])
def test_bad_curve(kwargs, match):
    args = dict(radius=R, cant=CANT, transition=T, curve_length=LC) | kwargs
    with pytest.raises(RailsimInputError, match=match):
        DesignedTrack.curve(**args)


@pytest.mark.parametrize("text, match", [
    ("s,kappa,cant\n0,0,0\n10,0,0\n", r"line 1: header 's,kappa,cant'; expected .*header s_m,curvature_1pm,cant_mm"),
    ("s_m,curvature_1pm,cant_mm\n0,0,0\n", r"has 1 breakpoint; expected at least 2"),
    ("", r"is empty; expected .*s_m,curvature_1pm,cant_mm"),
    ("s_m,curvature_1pm,cant_mm\n0,0,0\n10,abc,0\n", r"line 3: '10,abc,0' is not numeric"),
    ("s_m,curvature_1pm,cant_mm\n0,0,0\n10,,0\n", r"line 3: '10,,0' is missing values"),
    ("# c\ns_m,curvature_1pm,cant_mm\n0,0,0\n10,0\n", r"line 4: '10,0' is missing values"),
    ("s_m,curvature_1pm,cant_mm\n0,0,0\n10,0,nan\n", r"line 3: cant is nan"),
    ("s_m,curvature_1pm,cant_mm\n0,0,0\n20,0,0\n10,0,0\n", r"line 4: s = 10 m comes after s = 20 m"),
    ("s_m,curvature_1pm,cant_mm\n0,0,0\n10,0,0\n10,0,0\n", r"line 4: s = 10 m repeats"),
    ("s_m,curvature_1pm,cant_mm\n0,0,0\n10,0.03,0\n", r"line 3: curvature = 0.03 1/m is a radius of 33.33 m"),
    ("s_m,curvature_1pm,cant_mm\n0,0,0\n10,0.001,250\n", r"line 3: cant = 0.25 m \(250 mm\)"),
])
def test_bad_csv(tmp_path, text, match):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(RailsimInputError, match=match) as info:
        DesignedTrack.from_csv(path)
    assert "bad.csv" in str(info.value)  # names the file


def test_missing_csv(tmp_path):
    with pytest.raises(RailsimInputError, match=r"none.csv' does not exist"):
        DesignedTrack.from_csv(tmp_path / "none.csv")


@pytest.mark.parametrize("args, match", [
    ((30.0, 150.0, 80.0, 300.0), r"--radius 30: expected \|radius\| >= 50 m"),
    ((600.0, 250.0, 80.0, 300.0), r"--cant 250: expected 0 to 200 mm"),
    ((600.0, -10.0, 80.0, 300.0), r"--cant -10: expected 0 to 200 mm"),
    ((600.0, 150.0, -1.0, 300.0), r"--transition -1: expected a length >= 0 m"),
    ((600.0, 150.0, 80.0, math.nan), r"--curve-length = nan"),
    ((600.0, 150.0, None, None), r"--radius 600 without --curve-length or --transition"),
    ((None, 150.0, None, 300.0), r"--cant, --curve-length without --radius"),
])
def test_bad_curve_options(args, match):
    with pytest.raises(RailsimInputError, match=match):
        parse_curve_options(*args)


def test_bad_queries(track):
    with pytest.raises(RailsimInputError, match=r"speed = -1.0; expected finite speeds >= 0"):
        track.cant_deficiency(100.0, -1.0)
    with pytest.raises(RailsimInputError, match=r"s = 'x'"):
        track.at("x")
