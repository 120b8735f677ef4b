"""
Response to a periodic track irregularity
=========================================

The paper's car at 200 km/h, below its linear critical speed, on a track whose
lateral alignment is a sine of 2 mm amplitude and 20 m wavelength (the paper's
Figs. 3-5). Each wheelset meets the same irregularity later than the one ahead
of it; the car settles into a forced motion at the frequency v / wavelength.
"""

# %%
# The run
# -------
# `railsim.simulate` integrates the nonlinear model (creep saturation, flange
# contact) from the centred position; the options hold the speed in m/s.

import matplotlib.pyplot as plt
import numpy as np

import railsim

params = railsim.load_parameter_set()
options = railsim.SimulationOptions(speed=railsim.kmh_to_ms(200), duration=10.0)
track = railsim.make_track("periodic", amplitude=0.002, wavelength=20.0)
run = railsim.simulate(params, options, track=track)
assert run.success, run.message

speed_kmh = railsim.ms_to_kmh(options.speed)
print(f"{run.message}: {run.time[-1]:g} s at {speed_kmh:g} km/h, {run.n_steps} steps")
print(f"excitation frequency v / wavelength = {options.speed / 20.0:.3f} Hz")
print(f"max |y_1| = {1e3 * np.abs(run['y_1']).max():.3f} mm")
rms = np.sqrt(np.mean(run["y_c_dd"] ** 2))
print(f"carbody lateral acceleration RMS = {rms:.4f} m/s^2")

# %%
# Wheelsets, bogies and carbody
# -----------------------------
# `~railsim.SimulationResult.plot` draws the lateral motion of every body against time.

fig = run.plot(title="200 km/h, periodic track: 2 mm, 20 m")

# %%
# A wheelset against the track under it
# -------------------------------------
# Any signal is available by name: a coordinate (``y_1``), its velocity
# (``y_1_d``) or acceleration (``y_1_dd``), or the track under a wheelset
# (``eta_1``). Over the last two seconds the leading wheelset follows the
# irregularity with an amplitude and a phase of its own.

last = run.time >= run.time[-1] - 2.0
t = run.time[last]
y_1, eta_1, y_c = (1e3 * run[name][last] for name in ("y_1", "eta_1", "y_c"))  # [mm]
fig, ax = plt.subplots(figsize=(8, 3.8), layout="constrained")
ax.plot(t, eta_1, "k--", lw=1, label="track under wheelset 1, eta_1")
ax.plot(t, y_1, label="wheelset 1, y_1")
ax.plot(t, y_c, label="carbody, y_c")
ax.set_xlabel("time [s]")
ax.set_ylabel("lateral displacement [mm]")
fig.legend(loc="outside upper center", ncol=3)

print(f"over the last 2 s: y_1 from {y_1.min():.3f} to {y_1.max():.3f} mm")
