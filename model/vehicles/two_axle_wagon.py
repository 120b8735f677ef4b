"""A two-axle freight wagon: a carbody on two wheelsets through the primary suspension, no bogies."""

from ..assembly import assemble, ride_sensors, symbols
from ..components import Body, WheelsetOnTrack, lateral_pair, roll_pair, yaw_pair
from .paper import wheelset_body

TITLE = "a carbody on two wheelsets through the primary suspension (no bogies)"
PARAMETER_SETS = ("two-axle-wagon",)


def build(name="two-axle-wagon"):
    coordinates = ("y_c", "psi_c", "phi_c", "y_1", "psi_1", "y_2", "psi_2")
    t, v, q, p, u = symbols(coordinates, ("eta_1", "eta_2"))
    carbody = Body("carbody", q["y_c"], q["psi_c"], q["phi_c"], p["m_c"], p["I_cz"], p["I_cx"])
    springs, wheelsets, frames = [], [], []
    for i, sign in ((1, 1), (2, -1)):
        x = sign * p["a"]  # a: half the wagon's wheelbase
        wheelset = wheelset_body(q, p, i, x)
        springs += [
            lateral_pair(f"primary lateral, wheelset {i}", carbody, wheelset, p["k_oy"], p["rho_oy"],
                         upper_at=(x, -p["h_co"])),
            yaw_pair(f"primary longitudinal, wheelset {i}", carbody, wheelset, p["k_ox"], p["rho_ox"], p["d_o"]),
            roll_pair(f"primary vertical, wheelset {i}", carbody, wheelset, p["k_oz"], p["rho_oz"], p["d_o"]),
        ]
        wheelsets.append(WheelsetOnTrack(wheelset, i, u[f"eta_{i}"], carbody.name))
        frames.append((carbody, x))
    bodies = [carbody, *(w.body for w in wheelsets)]
    return assemble(name, t, v, q, p, u, bodies, springs, wheelsets, [], ride_sensors(t, carbody, frames))
