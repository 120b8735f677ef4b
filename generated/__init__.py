"""Code generated from ``model/`` by ``make generate``; never edited by hand.

Each vehicle of ``model.vehicles`` has ``<module>.py``, its numba functions and layout,
and ``<module>.json``, the parameter vector's order, units, the layout and the hashes of
the sources it came from.
"""

import railsim.numba_cache

railsim.numba_cache.configure()
