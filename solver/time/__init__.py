"""Time integration: the numba integrators, simulations and their results."""
