"""Curving (issue 33, item 7): one steady-state equilibrium of the paper's car and a 40-radius sweep,
after warm-up, on cones and on S1002 / UIC60 1:40; and a time run through a curve with transitions
against the same run on straight track.

The dynamic run: 1 km at 120 km/h (30 s, 200 Hz output, the default tolerances) through a 600 m
curve of 100 mm cant with 80 m transitions and a 600 m arc, over an ERRI low-level random
irregularity, so that both runs, curved and straight, take their steps for the same motion; the
wheel-rail forces of every sample (``SimulationResult.wheel_rail``) are computed in it."""

import statistics

import numpy as np

from .core import Row, best_of, progress

REPEATS = 5
POINT_TARGET_S = 0.020  # one point, 600 m, 100 mm cant, 100 km/h
SWEEP_TARGET_S = 1.0  # 40 radii, 250 to 5000 m
RADII = np.linspace(250.0, 5000.0, 40)
DYNAMIC_TARGET_S = 1.0  # 1 km at 120 km/h through the curve
DYNAMIC_RATIO_TARGET = 1.3  # its time over the same run on straight track
DYNAMIC_SPEED = 120 / 3.6  # [m/s]


def bench_curving():
    """``steady_curving``: one point and a 40-radius sweep, on cones and on the contact tables."""
    from railsim.contact.geometry import contact_geometry
    from railsim.contact.tables import from_geometry
    from railsim.curving.steady import steady_curving
    from railsim.parameters import load_parameter_set

    cones = load_parameter_set()
    forms = {"cones": cones, "S1002 / UIC60 1:40": cones.with_contact(from_geometry(contact_geometry(),
                                                                                   wheel_load=cones["Q"]))}
    rows = []
    for name, params in forms.items():
        progress(f"{name}: warming up (compile / load cache)")
        steady_curving(params, 600.0, 100 / 3.6, cant=0.1)
        point = statistics.median(best_of(lambda: steady_curving(params, 600.0, 100 / 3.6, cant=0.1), REPEATS))
        sweep = statistics.median(best_of(lambda: _sweep(steady_curving, params), REPEATS))
        progress(f"{name}: one point {point * 1e3:.2f} ms, 40 radii {sweep * 1e3:.1f} ms")
        note = f"median of {REPEATS} runs after warm-up, 100 km/h, 100 mm cant"
        rows += [Row(f"steady curving, one point (600 m), {name}", point, "s", "<", POINT_TARGET_S, note),
                 Row(f"steady curving, 40 radii 250-5000 m, {name}", sweep, "s", "<", SWEEP_TARGET_S, note)]
    return rows + _dynamic(cones)


def _sweep(steady_curving, params):
    """RADII at 100 km/h and 100 mm cant, each point continued from the last (as ``railsim curving`` does)."""
    points = [steady_curving(params, RADII[0], 100 / 3.6, cant=0.1)]
    for radius in RADII[1:]:
        points.append(steady_curving(params, radius, 100 / 3.6, cant=0.1, start=points[-1]))
    return points


def _dynamic(params):
    """The time run through the curve and on straight track, best of ``REPEATS`` each, after warm-up."""
    from railsim.inputs.geometry import DesignedTrack
    from railsim.inputs.track import make_track
    from railsim.time.simulate import SimulationOptions, simulate

    geometry = DesignedTrack.curve(600.0, cant=0.1, transition=80.0, curve_length=600.0)
    options = SimulationOptions(speed=DYNAMIC_SPEED, duration=1000.0 / DYNAMIC_SPEED)
    track = make_track("psd", spectrum="erri-low", seed=1, track_length=1200.0)

    def run(design):
        return simulate(params, options, track, geometry=design).wheel_rail

    progress("dynamic curving: warming up")
    run(geometry)
    curved = min(best_of(lambda: run(geometry), REPEATS))
    straight = min(best_of(lambda: run(None), REPEATS))
    progress(f"dynamic curving: {curved * 1e3:.0f} ms through the curve, {straight * 1e3:.0f} ms straight")
    note = (f"1 km at 120 km/h, R 600 m, 100 mm cant, 80 m transitions, ERRI low-level irregularity, "
            f"wheel-rail forces included; best of {REPEATS}")
    return [Row("dynamic curving, 1 km at 120 km/h", curved, "s", "<", DYNAMIC_TARGET_S, note),
            Row("dynamic curving / the same run on straight track", curved / straight, "x", "<=",
                DYNAMIC_RATIO_TARGET, f"{curved * 1e3:.0f} ms against {straight * 1e3:.0f} ms, in one process")]
