"""The Hopf diagram by path-following, and the nonlinear critical speed by path against brute force.

Both methods see the same model: Table 1 with the flange corners rounded by
0.1 mm. "The same accuracy": the path locates the fold to well under 0.01
km/h, following every branch to its first fold next to stable cycles below
those of the branches before it (the second Hopf branch's, 209.437 km/h,
after 94 orbits; the first branch's 18 end at 209.528 km/h); brute force is given
its most accurate setting measured here, 120 s runs (near the fold a dying
cycle lingers, and shorter runs read it as hunting: against the path's fold,
30 s runs end 0.06 km/h low, 60 s 0.01, 120 s runs agree within the bracket)
and a 0.02 km/h final bracket. Its error against the path is printed with it.
"""

import time

import numpy as np

from .core import Row, progress

DIAGRAM_TARGET_S = 30.0
RATIO_TARGET = 5.0
# make bench's figures when the integrator was rebuilt (the full diagram, brute force) [s], and
# the speed-up asked over them; that diagram's branches had 150 orbits at most (190 in all).
BEFORE_S = {"diagram": 8.7, "brute": 10.6}
BEFORE_POINTS = 150
SPEEDUP_TARGET = 2.0
SMOOTHING = 1e-4  # [m]
BRUTE_RUN_S = 120.0
BRUTE_BRACKET_KMH = 0.02
ROUNDS = 3  # path and brute force, alternating; each one's best time is its figure


def bench_hopf():
    """Full Hopf diagram (both branches) and the path's speed-up over brute force."""
    from railsim.cycles.critical import nonlinear_critical_speed
    from railsim.cycles.hopf import hopf_diagram, path_parameters
    from railsim.cycles.nonlinear import brute_force
    from railsim.parameters import load_parameter_set
    from railsim.linear.stability import KMH

    ps = load_parameter_set()
    progress("warming up (compile / load cache)")
    hopf_diagram(ps, smoothing=SMOOTHING, max_points=12, stop_at_fold=True)

    start = time.perf_counter()
    diagram = hopf_diagram(ps, smoothing=SMOOTHING)
    full = time.perf_counter() - start
    orbits = sum(len(b.branch.orbits) for b in diagram.branches)
    progress(f"full diagram: {orbits} orbits on {len(diagram.branches)} branches in {full:.2f} s")
    start = time.perf_counter()
    as_before = hopf_diagram(ps, smoothing=SMOOTHING, max_points=BEFORE_POINTS)
    before_s = time.perf_counter() - start
    before_orbits = sum(len(b.branch.orbits) for b in as_before.branches)

    smoothed = path_parameters(ps, SMOOTHING)
    begin = max(diagram.hopf_speeds) + 10 / KMH
    path_s = brute_s = np.inf
    for _ in range(ROUNDS):  # alternating, so that both see the machine alike; the best of each
        start = time.perf_counter()
        path = nonlinear_critical_speed(ps, "path", smoothing=SMOOTHING)
        path_s = min(path_s, time.perf_counter() - start)
        start = time.perf_counter()
        brute = brute_force(smoothed, begin, tolerance=BRUTE_BRACKET_KMH / KMH, duration=BRUTE_RUN_S)
        brute_s = min(brute_s, time.perf_counter() - start)
    progress(f"path: {path.speed * KMH:.3f} km/h in {path_s:.2f} s")
    error = (brute.speed - path.speed) * KMH
    progress(f"brute force: {brute.speed_kmh:.3f} km/h ({error:+.3f} km/h against the path) in {brute_s:.2f} s")

    return [
        Row("Hopf diagram by path-following, all branches", full, "s", "<", DIAGRAM_TARGET_S,
            f"{orbits} orbits, Hopf points and the hunting cycle's branch, 0.1 mm smoothing"),
        Row("nonlinear critical speed: brute force / path time", brute_s / path_s, "x", ">=", RATIO_TARGET,
            f"path {path.speed * KMH:.3f} km/h in {path_s:.2f} s; brute force {brute.speed_kmh:.3f} km/h "
            f"({error:+.3f}) in {brute_s:.2f} s, {BRUTE_RUN_S:g} s runs, {BRUTE_BRACKET_KMH} km/h bracket; best of "
            f"{ROUNDS} each, alternating"),
        Row("Hopf diagram: before the integrator's rebuild / now", BEFORE_S["diagram"] / before_s, "x", ">=",
            SPEEDUP_TARGET, f"{BEFORE_S['diagram']:g} s then, {before_s:.2f} s now, both {BEFORE_POINTS} orbits "
                            f"per branch at most ({before_orbits} in all)"),
        Row("brute-force critical speed: before the integrator's rebuild / now", BEFORE_S["brute"] / brute_s, "x",
            ">=", SPEEDUP_TARGET, f"{BEFORE_S['brute']:g} s then, {brute_s:.2f} s now"),
    ]
