"""Random states of the vehicle for comparing right-hand sides.

Scales are those of hunting: displacements of millimetres to centimetres,
angles of milliradians, so that states fall inside and outside the flange
clearance (9.1 mm) and on both sides of full creep saturation.
"""

import numpy as np

N = 17
WHEELSET_Y = (9, 11, 13, 15)   # index of y_i in q; psi_i follows


def random_states(rng, count, v_range=(10.0, 100.0)):
    """(states (count, 34), speeds (count,), inputs (count, 20)).

    The inputs: eta_1..eta_4, F_d1, F_d2, then the curvature (up to 1/150 m) and cant ratio
    (up to 0.13) under each body (carbody, bogies, wheelsets). Every 7th state is a centred,
    creep-free wheelset state on straight track (y_i = eta_i, psi_i = y_i' = psi_i' = 0) so
    the 0/0 of the saturation factor is hit.
    """
    q_scale = np.array([5e-3, 1e-3, 2e-3,  5e-3, 3e-3, 3e-3,  5e-3, 3e-3, 3e-3]
                       + [1.5e-2, 6e-3] * 4)
    states = np.empty((count, 2 * N))
    states[:, :N] = rng.uniform(-1.0, 1.0, (count, N)) * q_scale
    states[:, N:] = rng.uniform(-1.0, 1.0, (count, N)) * q_scale * 20.0   # ~ 3 Hz motion
    speeds = rng.uniform(*v_range, count)
    inputs = np.empty((count, 20))
    inputs[:, :4] = rng.uniform(-5e-3, 5e-3, (count, 4))
    inputs[:, 4:6] = rng.uniform(-2e3, 2e3, (count, 2))
    inputs[:, 6::2] = rng.uniform(-1 / 150, 1 / 150, (count, 7))
    inputs[:, 7::2] = rng.uniform(-0.13, 0.13, (count, 7))
    for k in range(0, count, 7):
        inputs[k, 6:] = 0.0
        for i, iy in enumerate(WHEELSET_Y):
            states[k, iy] = inputs[k, i]
            states[k, iy + 1] = states[k, N + iy] = states[k, N + iy + 1] = 0.0
    return states, speeds, inputs


def regimes(values, states, speeds, inputs):
    """Count wheelset states per regime: flange (left/right/none), creep (zero/partial/full slip)."""
    e, r0, lam = values["e"], values["r0"], values["lam"]
    kappa = 1.0 + r0 * lam / e
    mu_q = values["mu"] * values["Q"]
    counts = dict.fromkeys(("flange_left", "flange_right", "in_clearance",
                            "zero_creep", "partial_slip", "full_slip"), 0)
    for x, v, u in zip(states, speeds, inputs):
        for i, iy in enumerate(WHEELSET_Y):
            w = x[iy] - u[i]
            if w > values["delta_fl"]:
                counts["flange_left"] += 1
            elif w < -values["delta_fl"]:
                counts["flange_right"] += 1
            else:
                counts["in_clearance"] += 1
            fx = values["f33"] * (e * x[N + iy + 1] / v + lam * w / r0)
            fy = values["f11"] * (kappa * x[N + iy] / v - x[iy + 1])
            ratio = np.hypot(fx, fy) / mu_q
            key = "zero_creep" if ratio == 0 else "partial_slip" if ratio < 3 else "full_slip"
            counts[key] += 1
    return counts
