"""
A parameter sweep of the linear critical speed
==============================================

How the linear critical speed of the paper's car depends on the stiffness of
its primary suspension: first the lateral stiffness ``k_oy`` alone (the paper's
Fig. 10), then a map over ``k_oy`` and the longitudinal stiffness ``k_ox``, which
sets how firmly the wheelsets are held in yaw.
"""

# %%
# One parameter
# -------------
# `railsim.parameter_sweep` computes the quantities at every point of a grid
# around the parameter set, in worker processes. The workers import this
# script when they start, so a script runs the sweep under
# ``if __name__ == "__main__":``.

import numpy as np

import railsim

params = railsim.load_parameter_set()

if __name__ == "__main__":
    for name in ("k_oy", "k_ox"):
        print(f"Table 1: {name} = {params[name]:.3g} {params.unit(name)}")
    k_oy = np.geomspace(2e5, 3e6, 9)
    study = railsim.parameter_sweep(params, {"k_oy": k_oy}, quantities=("linear",),
                                    log=("k_oy",), workers=2)
    speeds = study.to_xarray()["linear_critical_speed_kmh"]
    for value, speed in zip(speeds["k_oy"].values, speeds.values):
        print(f"k_oy = {value:9.4g} N/m: {speed:6.1f} km/h")
    fig = study.plot()

# %%
# Two parameters
# --------------
# A grid over two names is a map. A point where the car stays stable up to the
# top of the search (600 km/h) has no critical speed and is left blank; a point
# that failed would be kept with its reason in `~railsim.SweepResult.failed`.

if __name__ == "__main__":
    grid = {"k_oy": np.geomspace(2e5, 3e6, 9), "k_ox": np.geomspace(1e5, 2e6, 9)}
    study = railsim.parameter_sweep(params, grid, quantities=("linear",),
                                    log=("k_oy", "k_ox"), workers=2)
    speeds = study.to_xarray()["linear_critical_speed_kmh"]
    stable = int(np.isnan(speeds.values).sum())
    print(f"{len(study.rows)} points, {len(study.failed)} failed, "
          f"{stable} stable up to 600 km/h")
    best = speeds.where(speeds == speeds.max(), drop=True)
    print(f"highest critical speed on the grid: {float(speeds.max()):.1f} km/h at "
          f"k_oy = {float(best['k_oy'][0]):.3g} N/m, "
          f"k_ox = {float(best['k_ox'][0]):.3g} N/m")
    fig = study.plot()
