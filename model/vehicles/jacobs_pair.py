"""An articulated pair of carbodies on a shared Jacobs bogie: two carbodies, three bogies, six
wheelsets; 27 coordinates.

x = 0 is the articulation. Carbody 1 (leading) has its centre at x = +l, carbody 2 at x = -l
(each carbody's bogie pivots at +-l from its centre). Bogie 1 sits under carbody 1's front end
(x = 2l), the Jacobs bogie 2 under the articulation (x = 0), bogie 3 under carbody 2's rear end
(x = -2l); wheelsets 1, 2 belong to bogie 1, 3, 4 to bogie 2, 5, 6 to bogie 3, at +-a along each.

As in an articulated trainset whose articulation ring is part of one carbody's end, the Jacobs
bogie's secondary suspension bears on carbody 1's rear end (x = -l on it), and carbody 2's front
end (x = +l on it) is tied to that end by the articulation: a lateral spring and damper between the
two end points, h_ca below the carbodies' centres of mass (k_ay, rho_ay), and the relative yaw and
roll between the carbodies (k_apsi, rho_apsi: the inter-car dampers; k_aphi, rho_aphi), each a single
element with the totals (no factor 2).
"""

from ..assembly import assemble, ride_sensors, symbols
from ..components import (Body, Spring, WheelsetOnTrack, controlled_lateral_damper, lateral_pair, relative_roll,
                          relative_yaw, roll_pair, yaw_pair)
from .paper import primary_suspension, wheelset_body

TITLE = "an articulated pair: two carbodies sharing a Jacobs bogie, three bogies, six wheelsets"
PARAMETER_SETS = ("jacobs-pair",)

CARBODIES = {1: 1, 2: -1}  # carbody k at x = s_k l
BOGIES = {1: (1, 1), 2: (1, -1), 3: (2, -1)}  # bogie j -> (its carbody, the end it is under: +1 front)
COORDINATES = (*(f"{c}_c{k}" for k in CARBODIES for c in ("y", "psi", "phi")),
               *(f"{c}_b{j}" for j in BOGIES for c in ("y", "psi", "phi")),
               *(f"{c}_{i}" for i in range(1, 7) for c in ("y", "psi")))
INPUTS = (*(f"eta_{i}" for i in range(1, 7)), *(f"F_d{j}" for j in BOGIES))


def bogie_position(p, j):
    """x of bogie j [m]: its carbody's centre plus the end it is under (2l, 0, -2l)."""
    k, end = BOGIES[j]
    return (CARBODIES[k] + end) * p["l"]


def secondary_suspension(carbody, bogie, j, end, p):
    """Bogie j's secondary pairs under the carbody's end x = end l: lateral (h_cc below the
    carbody's centre of mass, h_cb above the bogie's), longitudinal (yaw) and vertical (roll) at +-d_s."""
    at = {"upper_at": (end * p["l"], -p["h_cc"]), "lower_at": (0, p["h_cb"])}
    return [lateral_pair(f"secondary lateral, bogie {j}", carbody, bogie, p["k_cy"], p["rho_cy"], **at),
            yaw_pair(f"secondary longitudinal, bogie {j}", carbody, bogie, p["k_cx"], p["rho_cx"], p["d_s"]),
            roll_pair(f"secondary vertical, bogie {j}", carbody, bogie, p["k_cz"], p["rho_cz"], p["d_s"])]


def articulation(front, rear, p):
    """The joint between the front carbody's rear end (x = -l) and the rear carbody's front end
    (x = +l), h_ca below their centres of mass: lateral, relative yaw and relative roll, single elements."""
    return [lateral_pair("articulation lateral", front, rear, p["k_ay"], p["rho_ay"], upper_at=(-p["l"], -p["h_ca"]),
                         lower_at=(p["l"], -p["h_ca"]), count=1),
            Spring("articulation yaw", relative_yaw(front, rear), p["k_apsi"], p["rho_apsi"], count=1),
            Spring("articulation roll", relative_roll(front, rear), p["k_aphi"], p["rho_aphi"], count=1)]


def build(name="jacobs-pair"):
    t, v, q, p, u = symbols(COORDINATES, INPUTS)
    carbodies = {k: Body(f"carbody {k}", q[f"y_c{k}"], q[f"psi_c{k}"], q[f"phi_c{k}"], p["m_c"], p["I_cz"],
                         p["I_cx"], s * p["l"]) for k, s in CARBODIES.items()}
    bogies = {j: Body(f"bogie {j}", q[f"y_b{j}"], q[f"psi_b{j}"], q[f"phi_b{j}"], p["m_b"], p["I_bz"], p["I_bx"],
                      bogie_position(p, j)) for j in BOGIES}
    springs = articulation(carbodies[1], carbodies[2], p)
    dampers = []
    for j, (k, end) in BOGIES.items():
        springs += secondary_suspension(carbodies[k], bogies[j], j, end, p)
        dampers.append(controlled_lateral_damper(f"secondary lateral damper, bogie {j}", u[f"F_d{j}"], carbodies[k],
                                                 bogies[j], p["k_cy"], upper_at=(end * p["l"], -p["h_cc"]),
                                                 lower_at=(0, p["h_cb"])))
    wheelsets, frames = [], []
    for i in range(1, 7):
        j, sign = (i + 1) // 2, 1 if i % 2 else -1
        x = sign * p["a"]  # along the bogie
        wheelset = wheelset_body(q, p, i, bogie_position(p, j) + x)
        springs += primary_suspension(bogies[j], wheelset, i, x, p)
        wheelsets.append(WheelsetOnTrack(wheelset, i, u[f"eta_{i}"], f"bogie {j}"))
        frames.append((bogies[j], x))
    bodies = [*carbodies.values(), *bogies.values(), *(w.body for w in wheelsets)]
    return assemble(name, t, v, q, p, u, bodies, springs, wheelsets, dampers,
                    ride_sensors(t, carbodies[1], frames))
