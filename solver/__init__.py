"""Numerical analyses off the generated code: parameters, linearisation, stability.

Never imports sympy: everything runs from ``generated/``.
"""

from railsim.numba_cache import configure as _configure_numba_cache

_configure_numba_cache()
