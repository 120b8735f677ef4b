"""The nonlinear critical speed by path-following against brute force: over the primary lateral
stiffness, and on real profiles.

Brute force (``railsim.cycles.nonlinear.brute_force``) is the independent reference:
it only steps the speed down from the hunting a simulation settles on, with
the exact flange, and never solves for a cycle. Over k_oy the hunting cycle
that sets the critical speed changes: up to about 1.1 MN/m it is the one born
at the Hopf points (their branches fold in flange contact); from about
2.8 MN/m it is a flange-contact cycle 90 km/h below the Hopf branches' folds,
reached only through the cycle the simulation settles on.
"""

import pytest

from railsim.contact.geometry import contact_geometry
from railsim.contact.tables import from_geometry
from railsim.cycles.critical import established_speed, nonlinear_critical_speed, start_speed
from railsim.cycles.hopf import hopf_diagram, settled_hunting
from railsim.cycles.nonlinear import brute_force
from railsim.linear.stability import KMH
from tests.oracles import headline

# k_oy [N/m]: both ends of 0.2..5 MN/m (Table 1's 0.885 MN/m is in test_hopf), two points of the
# 40-point sweep 0.2..3 MN/m (where the path gave the Hopf branches' 278.6 km/h; at the first of them
# two flange cycles fold 1 km/h apart) and a rigid primary (1e9 N/m).
K_OY = [2e5, 2856410.2564102565, 2928205.1282051285, 5e6, 1e9]
AGREEMENT = 2 / KMH  # path (0.1 mm flange smoothing) and brute force (exact flange) [m/s]


@pytest.fixture(scope="module")
def with_k_oy(table1):
    return lambda k_oy: table1.with_values(k_oy=k_oy)


@pytest.fixture(scope="module")
def brute_speed(with_k_oy):
    """Brute force's nonlinear critical speed [m/s] by k_oy, each computed once.

    5 km/h steps from the same start as the command's brute force, bisected to
    0.25 km/h: the bracket is far inside the 2 km/h asked, and a 5 km/h step
    carries a flange-contact cycle (its amplitude changes by a few %).
    """
    speeds = {}

    def speed(k_oy):
        if k_oy not in speeds:
            params = with_k_oy(k_oy)
            result = brute_force(params, start_speed(params), step=5 / KMH, tolerance=0.25 / KMH)
            assert result.speed is not None
            speeds[k_oy] = result.speed
        return speeds[k_oy]

    return speed


@pytest.mark.parametrize("k_oy", K_OY)
def test_path_agrees_with_brute_force(with_k_oy, brute_speed, k_oy):
    """Path and brute force within 2 km/h, and the path's fold confirmed by runs either side of it."""
    path = nonlinear_critical_speed(with_k_oy(k_oy), "path")
    brute = brute_speed(k_oy)
    # Measured differences 0.0 to 0.7 km/h (the path's 0.1 mm smoothing and the bracket).
    assert abs(path.speed - brute) < AGREEMENT, (path.speed * KMH, brute * KMH)
    check = path.details["confirmation"]
    assert check["above"]["hunting"] and not check["below"]["hunting"]
    # The simulated cycle has died out 1 km/h below the answer, or it outlived every branch's stable
    # cycles and brute force from it gave the answer.
    simulated = check["simulated_cycle"]
    assert simulated is None or not simulated["hunting"] or "completed_by_brute_force" in check


def test_branch_stopped_on_its_budget_is_not_an_answer(with_k_oy, brute_speed):
    """k_oy = 1e9 N/m: the flange-contact cycle runs from 278 km/h down to its fold at 191 km/h; its
    branch cut at 20 orbits ends high above its fold, still stable (hopf 1 reaches its own fold at
    193.47 km/h after 29). That orbit is no answer: a run from it still hunts 1 km/h lower, and the
    cycle is followed from there to its fold."""
    rigid = with_k_oy(1e9)
    diagram = hopf_diagram(rigid, stop_at_fold=True, max_points=20)
    assert all(b.branch.outcome == "points" for b in diagram.branches)
    budget_end = diagram.nonlinear_critical_speed  # where the budget cut the branch
    speed, check = established_speed(rigid, diagram, lambda text: None)
    assert check["below"]["hunting"] is False and check["fold_branch"] != "cycle"
    assert budget_end > speed + 40 / KMH
    assert abs(speed - brute_speed(1e9)) < AGREEMENT  # measured 191.2 km/h


def test_simulated_cycle_below_the_path_fold_is_followed(with_k_oy, brute_speed):
    """Without the seeded branch and with hopf 2 cut at 38 orbits (unstable still: its first stable
    orbit, at 189.64 km/h, is its 40th), hopf 1's fold (191.7 km/h at 5 MN/m) is refuted by the
    simulated cycle, which still hunts 1 km/h below it; its branch (followed from the top of the
    range, or from where it still hunts) gives the fold."""
    params = with_k_oy(5e6)
    diagram = hopf_diagram(params, stop_at_fold=True, max_points=38, seed=False)
    assert diagram.branches[1].branch.lowest_stable_speed() is None
    hopf_fold = diagram.nonlinear_critical_speed
    diagram.hunting = settled_hunting(params.with_values(flange_smoothing=1e-4), diagram.hunting_start)
    speed, check = established_speed(params, diagram, lambda text: None)
    assert check["fold_branch"] in ("cycle", "cycle 2")
    assert speed < hopf_fold - 1 / KMH
    # Brute force from the simulated cycle: measured 189.25 km/h (1 km/h steps), 189.24 (5 km/h).
    assert abs(speed - brute_speed(5e6)) < AGREEMENT


def test_brute_force_steps_through_irregular_hunting(with_k_oy):
    """At 3 MN/m the hunting above about 255 km/h is irregular (the bogies' cycles beat, the amplitude
    swings by more than 10 %): brute force in 1 km/h steps must carry on through it to the fold
    (it stopped at 264.6 km/h). Reference: the confirmed path, 190.63 km/h."""
    params = with_k_oy(3e6)
    brute = nonlinear_critical_speed(params, "brute")
    path = nonlinear_critical_speed(params, "path")
    assert abs(brute.speed - path.speed) < AGREEMENT, (brute.speed * KMH, path.speed * KMH)


@pytest.mark.slow
def test_the_cars_path_on_real_profiles_meets_brute_force(table1):
    """Table 1's car on S1002/UIC60 1:40 (1435/1360 mm, Hertz-Kalker creep, the semi-Hertzian
    contact's tread and flange points). The rolling-radius difference is smooth through the centre
    (where the rigid contact point jumps, the patch's load moves continuously between its dips), so
    there is no small cycle about a jump below the Hopf point any more: the branch folds 0.013 km/h
    below it, at 0.04 mm. The path's answer must be confirmed by runs either side (or brute force's
    bracket of at most 0.1 km/h), meet brute force (5 km/h steps, time domain only) within 2 km/h,
    and lie within 0.5 km/h of the linear critical speed, 145.41 km/h (tests/oracles/headline.py).
    Measured: path 145.40 km/h, runs hunting at 146.40 (0.29 mm) and dying out at 144.40. With the
    rigid contact point, a small cycle of 0.4-1 mm about its jumps set it far lower: path 118.13 km/h
    (brute force from 122.22 km/h: 118.10-118.16), 115.19-115.21 before each wheel's forces acted at
    its own contact point."""
    params = table1.with_contact(from_geometry(contact_geometry(), wheel_load=table1["Q"]))
    path = nonlinear_critical_speed(params, "path")
    check = path.details["confirmation"]
    endings = [(b["label"], b["orbits"], b["message"]) for b in path.details["branches"]]
    completed = check.get("completed_by_brute_force")
    if completed is None:
        assert check["above"]["hunting"] and not check["below"]["hunting"], endings
    else:
        low, high = completed["bracket_kmh"]
        assert low <= path.speed * KMH <= high and high - low <= 0.1 + 1e-9, (completed, endings)
        assert check["above"]["hunting"], endings  # the path's own lowest stable cycle hunts
    brute = brute_force(params, start_speed(params), step=5 / KMH, tolerance=0.5 / KMH)
    assert brute.speed is not None
    assert abs(path.speed - brute.speed) < AGREEMENT, (path.speed * KMH, brute.speed * KMH, endings)
    assert abs(path.speed * KMH - headline.S1002_LINEAR_CRITICAL) < 0.5, endings  # the Hopf point's fold


def test_a_run_that_has_decayed_below_the_linear_critical_speed_stops_with_the_full_runs_verdict(table1):
    """Table 1 (0.1 mm smoothing) from its hunting cycle at 205 km/h, below the fold (209.4 km/h) and the
    linear critical speed (215.3 km/h): the 120 s run and its 120 s continuation die out, and so does
    the run that stops once every wheelset moves less than DECAYED (within 60 s: 1 cm -> 3e-8 m)."""
    from railsim.cycles.hopf import path_parameters
    from railsim.cycles.nonlinear import DECAYED, _decaying_run, hunting_run

    params = path_parameters(table1, 1e-4)
    start = settled_hunting(params, 225 / KMH)
    linear = headline.LINEAR_CRITICAL / KMH  # linear_critical_speed(table1)
    full = hunting_run(params, 205 / KMH, start.state, start.amplitude, duration=120.0)
    stopped = hunting_run(params, 205 / KMH, start.state, start.amplitude, duration=120.0, stable_below=linear)
    assert not full.hunting and not stopped.hunting
    assert full.amplitude < stopped.amplitude < DECAYED  # stopped early; the full run decayed on
    result, decayed = _decaying_run(params, 205 / KMH, 120.0, start.state, 1.0, linear)
    assert decayed and result.time[-1] - result.time[0] <= 20.0 + 1e-9  # the last 20 s piece
    # Above the linear critical speed nothing stops early (the centred motion is unstable there).
    assert _decaying_run(params, 216 / KMH, 30.0, start.state, 1.0, linear)[1] is False
