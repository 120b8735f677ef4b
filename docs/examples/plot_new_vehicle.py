"""
A new vehicle from components
=============================

A vehicle in railsim is a short assembly of components
(`railsim.model.components`): rigid bodies, the springs and dampers between
them, the wheelsets on the track. This example assembles one that railsim does
not ship, the paper's bogie under a fixed carbody with a pair of secondary yaw
dampers, and analyses its linear stability.

What it does: it assembles the vehicle symbolically with
`railsim.model.assembly`, derives its Lagrange equations and linear matrices
M, C(v), K(v) with the same stages that generate the built-in vehicles
(`railsim.codegen.lagrange`, `railsim.codegen.linearize`), and finds its linear
critical speed from the eigenvalues of those matrices, evaluated with numpy. The
same route applied to the built-in ``bogie`` vehicle reproduces railsim's own
matrices and critical speed, which checks it.

What it does not do: it generates no numba code and registers no vehicle, so
`railsim.simulate`, `railsim.hopf_diagram`, `railsim.parameter_sweep` and
`railsim.comfort`, which run generated vehicles only, cannot run this one. For
that the vehicle becomes a module of ``model/vehicles/`` with a parameter set,
and ``make generate`` writes its code (:doc:`/guide/vehicles`).
"""

# %%
# The assembly
# ------------
# The bogie frame (lateral, yaw, roll) hangs from a fixed carbody by the
# secondary suspension and carries two wheelsets through the primary
# suspension; the paper's car module provides these pieces. The new vehicle adds
# a longitudinal damper pair at +-d_yd between the carbody and the frame
# (`railsim.model.components.yaw_pair`, no stiffness), which resists the
# frame's yaw.

import matplotlib.pyplot as plt
import numpy as np
import sympy
from scipy.optimize import brentq

import railsim
from railsim.codegen.lagrange import form_lagranges_equations
from railsim.codegen.linearize import linear_matrices
from railsim.model.assembly import assemble, ride_sensors, symbols
from railsim.model.components import Body, WheelsetOnTrack, fixed_frame, yaw_pair
from railsim.model.vehicles import build_model
from railsim.model.vehicles.paper import (primary_suspension, secondary_lateral_damper,
                                          secondary_suspension, wheelset_body)


def bogie(name, yaw_dampers=False):
    """The paper's bogie 1 under a fixed carbody, with or without yaw dampers."""
    coordinates = ("y_b1", "psi_b1", "phi_b1", "y_1", "psi_1", "y_2", "psi_2")
    t, v, q, p, u = symbols(coordinates, ("eta_1", "eta_2", "F_d1"))
    carbody = fixed_frame("carbody")
    frame = Body("bogie 1", q["y_b1"], q["psi_b1"], q["phi_b1"],
                 p["m_b"], p["I_bz"], p["I_bx"])
    springs = secondary_suspension(carbody, frame, 1, p)
    if yaw_dampers:
        springs.append(yaw_pair("yaw dampers", carbody, frame, 0, p["rho_yd"],
                                p["d_yd"]))
    wheelsets, frames = [], []
    for i, sign in ((1, 1), (2, -1)):
        x = sign * p["a"]  # along the bogie
        wheelset = wheelset_body(q, p, i, x)
        springs += primary_suspension(frame, wheelset, i, x, p)
        wheelsets.append(WheelsetOnTrack(wheelset, i, u[f"eta_{i}"], frame.name))
        frames.append((frame, x))
    dampers = [secondary_lateral_damper(carbody, frame, 1, p, u["F_d1"])]
    bodies = [frame, *(w.body for w in wheelsets)]
    sensors = ride_sensors(t, None, frames)
    return assemble(name, t, v, q, p, u, bodies, springs, wheelsets, dampers, sensors)


plain = bogie("bogie, assembled here")
damped = bogie("bogie with yaw dampers", yaw_dampers=True)
builtin = build_model("bogie")

# %%
# Energies
# --------
# The plain assembly has the built-in bogie's energies, term for term; the yaw
# dampers add only to the dissipation function D: a pair of dampers of rate
# rho_yd at +-d_yd, each stroked by d_yd psi_b1.

same = all(sympy.simplify(getattr(plain, e) - getattr(builtin, e)) == 0
           for e in ("kinetic_energy", "potential_energy", "dissipation"))
print("T, V and D as the built-in bogie's:", same)
added = sympy.simplify(damped.dissipation - plain.dissipation)
print("D added by the yaw dampers:", added)
print("coordinates:", ", ".join(str(c.func.__name__) for c in damped.q))

# %%
# Equations and matrices
# ----------------------
# Lagrange's equations, then the linear model M q'' + C(v) q' + K(v) q = B(v) u
# at the centred position. The mass matrix is diagonal here: each coordinate's
# mass or moment of inertia.

equations = form_lagranges_equations(damped)
matrices = linear_matrices(damped, equations)
print("diagonal of M:", list(matrices.mass.diagonal()))
rho_yd = damped.parameters["rho_yd"]
C = matrices.damping
print("entries of C(v) that hold rho_yd:",
      [(r, c) for r in range(C.rows) for c in range(C.cols) if C[r, c].has(rho_yd)])

# %%
# Numbers
# -------
# The bogie's own parameter set gives every value but the yaw dampers'; those
# come from the built-in set of the paper's car with yaw dampers.

bogie_set = railsim.load_parameter_set(vehicle="bogie")
yaw_set = railsim.load_parameter_set("paper-yaw-dampers")
values = dict(bogie_set.values, rho_yd=yaw_set["rho_yd"], d_yd=yaw_set["d_yd"])
for name in ("rho_yd", "d_yd"):
    print(f"{name} = {values[name]:g} {yaw_set.unit(name)}")


def numeric(model):
    """M, C(v), K(v) of ``model`` as a function of the speed [m/s], with ``values``."""
    eom = form_lagranges_equations(model)
    lin = linear_matrices(model, eom)
    MCK = [lin.mass, lin.damping, lin.stiffness]
    needed = sorted(set().union(*(m.free_symbols for m in MCK)) - {model.v}, key=str)
    evaluate = sympy.lambdify([model.v, *needed], MCK, "numpy")
    numbers = [values[s.name] for s in needed]
    return lambda speed: [np.array(m, dtype=float) for m in evaluate(speed, *numbers)]


def growth(matrices_at, speed):
    """The largest real part of the eigenvalues of A at ``speed`` [1/s]."""
    M, C, K = matrices_at(speed)
    n = len(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)],
                  [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    return np.linalg.eigvals(A).real.max()


plain_at, damped_at = numeric(plain), numeric(damped)

# %%
# The check against railsim
# -------------------------
# At 200 km/h the matrices of the plain assembly are railsim's own
# (`railsim.linearize` of the generated ``bogie``).

speed = railsim.kmh_to_ms(200)
reference = railsim.linearize(bogie_set, speed)
theirs = (reference.mass, reference.damping, reference.stiffness)
for name, ours, exact in zip(("M", "C", "K"), plain_at(speed), theirs):
    difference = np.abs(ours - exact).max() / np.abs(exact).max()
    print(f"{name}: largest difference {difference:.1e} of its largest entry")

# %%
# Linear critical speeds
# ----------------------
# The critical speed is the lowest speed at which the largest real part turns
# positive: located on a 1 km/h scan and refined by Brent's method.

scan = railsim.kmh_to_ms(np.arange(20.0, 1000.0, 1.0))


def critical_speed(matrices_at):
    rates = np.array([growth(matrices_at, v) for v in scan])
    k = int(np.argmax(rates > 0))
    speed = brentq(lambda v: growth(matrices_at, v), scan[k - 1], scan[k], xtol=1e-6)
    return speed, rates


plain_speed, plain_rates = critical_speed(plain_at)
damped_speed, damped_rates = critical_speed(damped_at)
railsim_speed = railsim.linear_critical_speed(bogie_set).speed
for what, v in (("built-in bogie (railsim.linear_critical_speed)", railsim_speed),
                ("bogie assembled here", plain_speed), ("with yaw dampers", damped_speed)):
    print(f"{what}: {railsim.ms_to_kmh(v):.2f} km/h")

fig, ax = plt.subplots(figsize=(8, 4), constrained_layout=True)
ax.plot(railsim.ms_to_kmh(scan), plain_rates, label="bogie (as the built-in)")
ax.plot(railsim.ms_to_kmh(scan), damped_rates, label="bogie with yaw dampers")
for v, colour in ((plain_speed, "C0"), (damped_speed, "C1")):
    ax.axvline(railsim.ms_to_kmh(v), color=colour, ls=":", lw=1)
ax.axhline(0, color="k", lw=0.8)
ax.set_xlabel("speed [km/h]")
ax.set_ylabel("largest real part of the eigenvalues [1/s]")
ax.set_ylim(-10, 5)
ax.legend()
ax.set_title("Linear stability of a bogie under a fixed carbody")
