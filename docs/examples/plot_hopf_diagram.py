"""
The Hopf diagram
================

The limit cycles of the paper's car against speed (the paper's Fig. 9). Above
the linear critical speed the centred motion is unstable; the cycles born at
the Hopf points there are unstable at first, grow as the speed falls, and fold
back where the wheel flanges take over. The lowest speed of a stable cycle is
the nonlinear critical speed: below it the car cannot hunt.
"""

# %%
# Path-following from the Hopf points
# -----------------------------------
# `railsim.hopf_diagram` finds every complex pair of eigenvalues that crosses
# into the right half plane in the speed range (the Hopf points) and follows
# the cycles born there by pseudo-arclength continuation of a shooting problem,
# with the flange's corners rounded over 0.1 mm (``smoothing``). The speed range
# is 150-250 km/h here; ``seed=False`` leaves out the further branch through the
# cycle a simulation settles on at the top of the range.

import railsim

params = railsim.load_parameter_set()
vmin, vmax = railsim.kmh_to_ms(150), railsim.kmh_to_ms(250)
diagram = railsim.hopf_diagram(params, vmin=vmin, vmax=vmax, seed=False)
kmh = railsim.ms_to_kmh

print(f"linear critical speed: {kmh(diagram.linear_critical_speed):.2f} km/h")
print("Hopf points:", ", ".join(f"{kmh(v):.2f}" for v in diagram.hopf_speeds), "km/h")
for b in diagram.branches:
    print(f"{b.label}: {len(b.branch.orbits)} orbits; {b.branch.message}")

# %%
# The folds of cycles
# -------------------
# A fold is where a branch turns back in speed; the one that ends the lowest
# stable cycles gives the nonlinear critical speed.

for label, fold in diagram.folds():
    above = ", stable cycles above" if fold.bounds_stable else ""
    print(f"{label}: fold at {kmh(fold.orbit.speed):.3f} km/h, "
          f"amplitude {1e3 * fold.orbit.amplitude:.2f} mm{above}")
print(f"nonlinear critical speed: {kmh(diagram.nonlinear_critical_speed):.2f} km/h")

# %%
# The diagram
# -----------
# Stable cycles are solid, unstable ones dashed; the horizontal line is the
# flange clearance ``delta_fl``.

fig = diagram.plot(flange_clearance=params["delta_fl"], title="Table 1")

# %%
# The answer, confirmed
# ---------------------
# `railsim.nonlinear_critical_speed` follows the branches only to their first
# fold next to stable cycles and confirms the answer with time runs of the exact
# (unrounded) flange: hunting just above it, dying out just below.

answer = railsim.nonlinear_critical_speed(params, method="path")
print(f"nonlinear critical speed (path, confirmed): {kmh(answer.speed):.2f} km/h")
