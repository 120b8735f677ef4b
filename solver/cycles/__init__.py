"""Limit cycles: shooting, continuation, the Hopf diagram and the nonlinear critical speed."""
