"""Contact geometry and equivalent conicity of S1002 / UIC60 1:40 (issue 14's speed targets), after warm-up."""

import statistics

import numpy as np

from .core import Row, best_of, progress

REPEATS = 5
GEOMETRY_TARGET_S = 2.0   # +-15 mm at 0.05 mm steps
CONICITY_TARGET_S = 0.2   # the command's default amplitudes, 0.5 to 10 mm in 0.5 mm steps


def bench_contact():
    """``contact_geometry`` over +-15 mm at 0.05 mm steps, and the EN 15302 curve from its table."""
    from railsim.contact.conicity import equivalent_conicity, parse_amplitudes
    from railsim.contact.geometry import contact_geometry

    progress("warming up (compile / load cache)")
    geometry = contact_geometry()
    amplitudes = parse_amplitudes("0.5:10:0.5")

    def conicity():
        return equivalent_conicity(geometry.y, geometry.delta_r, amplitudes, "integration", geometry.e0,
                                   geometry.radius)

    curve = conicity()
    geometry_s = statistics.median(best_of(contact_geometry, REPEATS))
    conicity_s = statistics.median(best_of(conicity, REPEATS))
    at_3mm = float(np.interp(3e-3, amplitudes, curve.conicity))
    progress(f"geometry {geometry_s:.3f} s ({geometry.y.size} positions), conicity {conicity_s * 1e3:.1f} ms "
             f"({amplitudes.size} amplitudes; tan gamma_e at 3 mm {at_3mm:.4f})")
    note = f"median of {REPEATS} runs after warm-up, 1435 / 1360 mm"
    return [
        Row("contact geometry, S1002 / UIC60 1:40, +-15 mm at 0.05 mm", geometry_s, "s", "<", GEOMETRY_TARGET_S,
            note),
        Row("equivalent conicity curve (EN 15302 integration, 20 amplitudes)", conicity_s, "s", "<",
            CONICITY_TARGET_S, note),
    ]
