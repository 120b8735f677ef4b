"""One wheelset on the track, held by lateral and yaw springs (and optional dampers) to a fixed
frame: the elastically restrained wheelset of the classical stability analyses."""

from ..assembly import assemble, ride_sensors, symbols
from ..components import Body, Spring, WheelsetOnTrack, fixed_frame, lateral_pair, relative_yaw

TITLE = "one wheelset held by lateral and yaw springs to a fixed frame"
PARAMETER_SETS = ("wheelset",)


def build(name="wheelset"):
    t, v, q, p, u = symbols(("y_1", "psi_1"), ("eta_1",))
    frame = fixed_frame()
    wheelset = Body("wheelset 1", q["y_1"], q["psi_1"], None, p["m_o"], p["I_oz"])
    springs = [lateral_pair("lateral restraint", frame, wheelset, p["k_wy"], p["rho_wy"], count=1),
               Spring("yaw restraint", relative_yaw(frame, wheelset), p["k_wpsi"], p["rho_wpsi"], count=1)]
    wheelsets = [WheelsetOnTrack(wheelset, 1, u["eta_1"], frame.name)]
    return assemble(name, t, v, q, p, u, [wheelset], springs, wheelsets, [],
                    ride_sensors(t, None, [(frame, 0)]))
