"""One bogie: its frame and two wheelsets, the frame held by the secondary suspension to a fixed
carbody (the paper's bogie 1, alone)."""

from ..assembly import assemble, ride_sensors, symbols
from ..components import Body, WheelsetOnTrack, fixed_frame
from .paper import primary_suspension, secondary_lateral_damper, secondary_suspension, wheelset_body

TITLE = "one bogie frame and two wheelsets under a fixed carbody"
PARAMETER_SETS = ("bogie",)


def build(name="bogie"):
    coordinates = ("y_b1", "psi_b1", "phi_b1", "y_1", "psi_1", "y_2", "psi_2")
    t, v, q, p, u = symbols(coordinates, ("eta_1", "eta_2", "F_d1"))
    carbody = fixed_frame("carbody")
    bogie = Body("bogie 1", q["y_b1"], q["psi_b1"], q["phi_b1"], p["m_b"], p["I_bz"], p["I_bx"])
    springs = secondary_suspension(carbody, bogie, 1, p)
    wheelsets, frames = [], []
    for i, sign in ((1, 1), (2, -1)):
        x = sign * p["a"]
        wheelset = wheelset_body(q, p, i, x)
        springs += primary_suspension(bogie, wheelset, i, x, p)
        wheelsets.append(WheelsetOnTrack(wheelset, i, u[f"eta_{i}"], bogie.name))
        frames.append((bogie, x))
    dampers = [secondary_lateral_damper(carbody, bogie, 1, p, u["F_d1"])]
    bodies = [bogie, *(w.body for w in wheelsets)]
    return assemble(name, t, v, q, p, u, bodies, springs, wheelsets, dampers, ride_sensors(t, None, frames))
