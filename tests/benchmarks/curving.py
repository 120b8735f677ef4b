"""Steady-state curving (issue 33, item 7): one equilibrium of the paper's car, and a 40-radius sweep,
after warm-up, on cones and on S1002 / UIC60 1:40."""

import statistics

import numpy as np

from .core import Row, best_of, progress

REPEATS = 5
POINT_TARGET_S = 0.020  # one point, 600 m, 100 mm cant, 100 km/h
SWEEP_TARGET_S = 1.0  # 40 radii, 250 to 5000 m
RADII = np.linspace(250.0, 5000.0, 40)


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
        sweep = statistics.median(best_of(lambda: [steady_curving(params, r, 100 / 3.6, cant=0.1) for r in RADII],
                                          REPEATS))
        progress(f"{name}: one point {point * 1e3:.2f} ms, 40 radii {sweep * 1e3:.1f} ms")
        note = f"median of {REPEATS} runs after warm-up, 100 km/h, 100 mm cant"
        rows += [Row(f"steady curving, one point (600 m), {name}", point, "s", "<", POINT_TARGET_S, note),
                 Row(f"steady curving, 40 radii 250-5000 m, {name}", sweep, "s", "<", SWEEP_TARGET_S, note)]
    return rows
