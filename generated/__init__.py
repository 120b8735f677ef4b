"""Code generated from ``model/`` by ``make generate``; never edited by hand.

``vehicle.py`` holds the numba functions, ``vehicle.json`` the parameter
vector's order, units and the hashes of the sources it came from.
"""

import railsim.numba_cache

railsim.numba_cache.configure()
