"""The paper's car (Sebesan, Baiasu, Ghita): carbody, two bogies, four wheelsets; 17 coordinates."""

from ..assembly import assemble, ride_sensors, symbols
from ..components import Body, WheelsetOnTrack, controlled_lateral_damper, lateral_pair, roll_pair, yaw_pair
from ..coordinates import BOGIE_SIGN, COORDINATES, INPUTS, WHEELSET_BOGIE, WHEELSET_SIGN
from ..kinematics import bogie_position, wheelset_position

TITLE = "the paper's bogie passenger car: carbody, two bogies, four wheelsets"
PARAMETER_SETS = ("table1", "table1-swapped-inertia")


def carbody_and_bogies(q, p):
    """The carbody and its two bogie frames (lateral, yaw, roll each), bogie j at x = s_j l."""
    carbody = Body("carbody", q["y_c"], q["psi_c"], q["phi_c"], p["m_c"], p["I_cz"], p["I_cx"])
    bogies = {j: Body(f"bogie {j}", q[f"y_b{j}"], q[f"psi_b{j}"], q[f"phi_b{j}"], p["m_b"], p["I_bz"], p["I_bx"],
                      bogie_position(p, j)) for j in BOGIE_SIGN}
    return carbody, bogies


def secondary_suspension(carbody, bogie, j, p):
    """Bogie j's secondary pairs: lateral (h_cc below the carbody, h_cb above the bogie's centre of
    mass), longitudinal (yaw) and vertical (roll) at +-d_s."""
    at = {"upper_at": (BOGIE_SIGN[j] * p["l"], -p["h_cc"]), "lower_at": (0, p["h_cb"])}
    return [lateral_pair(f"secondary lateral, bogie {j}", carbody, bogie, p["k_cy"], p["rho_cy"], **at),
            yaw_pair(f"secondary longitudinal, bogie {j}", carbody, bogie, p["k_cx"], p["rho_cx"], p["d_s"]),
            roll_pair(f"secondary vertical, bogie {j}", carbody, bogie, p["k_cz"], p["rho_cz"], p["d_s"])]


def secondary_lateral_damper(carbody, bogie, j, p, force_input):
    """Bogie j's secondary lateral damper pair as a controlled damper (its force an input)."""
    return controlled_lateral_damper(f"secondary lateral damper, bogie {j}", force_input, carbody, bogie,
                                     p["k_cy"], upper_at=(BOGIE_SIGN[j] * p["l"], -p["h_cc"]),
                                     lower_at=(0, p["h_cb"]))


def wheelset_body(q, p, i, position):
    """Wheelset i (lateral and yaw); its roll is tied to y_i when ``wheelset_roll_primary`` is 1."""
    return Body(f"wheelset {i}", q[f"y_{i}"], q[f"psi_{i}"], p["wheelset_roll_primary"] * p["lam"] / p["e"] * q[f"y_{i}"],
                p["m_o"], p["I_oz"], 0, position)


def primary_suspension(frame, wheelset, i, x, p):
    """Wheelset i's axle boxes: lateral at x (along the frame) and h_ob below the frame's centre of
    mass, longitudinal (yaw) and vertical (roll) pairs at +-d_o."""
    return [lateral_pair(f"primary lateral, wheelset {i}", frame, wheelset, p["k_oy"], p["rho_oy"], upper_at=(x, -p["h_ob"])),
            yaw_pair(f"primary longitudinal, wheelset {i}", frame, wheelset, p["k_ox"], p["rho_ox"], p["d_o"]),
            roll_pair(f"primary vertical, wheelset {i}", frame, wheelset, p["k_oz"], p["rho_oz"], p["d_o"])]


def build(name="paper", extra_springs=None):
    """The paper's car as a VehicleModel (docs/model.md).

    ``extra_springs(carbody, bogie, j, p)``, if given, adds one more element between the carbody
    and each bogie j (the yaw dampers of ``paper_yaw_dampers``).
    """
    t, v, q, p, u = symbols(COORDINATES, INPUTS)
    carbody, bogies = carbody_and_bogies(q, p)
    springs = [s for j, bogie in bogies.items() for s in secondary_suspension(carbody, bogie, j, p)]
    if extra_springs is not None:
        springs += [extra_springs(carbody, bogie, j, p) for j, bogie in bogies.items()]
    wheelsets, frames = [], []
    for i, j in WHEELSET_BOGIE.items():
        wheelset = wheelset_body(q, p, i, wheelset_position(p, i))
        x = WHEELSET_SIGN[i] * p["a"]  # along the bogie
        springs += primary_suspension(bogies[j], wheelset, i, x, p)
        wheelsets.append(WheelsetOnTrack(wheelset, i, u[f"eta_{i}"], f"bogie {j}"))
        frames.append((bogies[j], x))
    dampers = [secondary_lateral_damper(carbody, bogie, j, p, u[f"F_d{j}"]) for j, bogie in bogies.items()]
    bodies = [carbody, *bogies.values(), *(w.body for w in wheelsets)]
    return assemble(name, t, v, q, p, u, bodies, springs, wheelsets, dampers, ride_sensors(t, carbody, frames))
