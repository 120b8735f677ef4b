"""Curving: the vehicle's quasi-static equilibrium in a curve (``railsim.curving.steady``)."""
