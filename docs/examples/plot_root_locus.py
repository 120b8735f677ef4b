"""
Root locus of the paper's car
=============================

The eigenvalues of the linear model of the paper's car (Table 1) against speed:
the frequency and the real part of every mode, coloured by the body that holds
most of its energy. The car loses stability where a real part crosses zero, at
the linear critical speed.
"""

# %%
# The linear model at each speed
# ------------------------------
# `railsim.root_locus` takes speeds in m/s; the figure shows km/h.

import numpy as np

import railsim

params = railsim.load_parameter_set()  # Table 1 of the paper
speeds = railsim.kmh_to_ms(np.linspace(10, 400, 100))
locus = railsim.root_locus(params, speeds)

critical = locus.critical
print(f"linear critical speed: {critical.speed_kmh:.2f} km/h = {critical.speed:.3f} m/s")
print(f"hunting frequency there: {critical.mode.frequency_hz:.3f} Hz")
print("dominant bodies:", ", ".join(critical.mode.dominant_bodies))

# %%
# The root locus
# --------------
# `~railsim.RootLocus.plot` returns a matplotlib Figure; the vertical line marks the
# critical speed.

fig = locus.plot(title="The paper's car, Table 1")

# %%
# The least damped modes
# ----------------------
# Just above the critical speed, `railsim.modes` lists the modes with the
# unstable one first (a negative damping ratio).

above = railsim.modes(params, critical.speed + railsim.kmh_to_ms(5))
for mode in above[:3]:
    print(f"{mode.frequency_hz:6.3f} Hz, damping ratio {mode.damping_ratio:+.4f}: "
          f"{', '.join(mode.dominant_bodies)}")
