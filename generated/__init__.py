"""Code generated from ``model/`` by ``make generate``; never edited by hand.

``vehicle.py`` holds the numba functions, ``vehicle.json`` the parameter
vector's order, units and the hashes of the sources it came from.
"""

import solver.numba_cache

solver.numba_cache.configure()
