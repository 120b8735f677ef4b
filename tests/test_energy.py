"""Energy balance of the suspension alone: T + V never grows; without dampers it is constant."""

import numpy as np
import pytest

from railsim.linear.matrices import linearize
from railsim.time.simulate import SimulationOptions, simulate

DAMPERS = ["rho_cx", "rho_cy", "rho_cz", "rho_ox", "rho_oy", "rho_oz"]
WHEEL_RAIL_OFF = {"Q": 0.0, "f11": 0.0, "f12": 0.0, "f22": 0.0, "f33": 0.0, "I_oy": 0.0, "k_fl": 0.0}
# No net lateral or yaw momentum: with the wheel-rail forces off the vehicle is free to
# drift as a rigid body, which would carry the wheelsets out of the physical range.
INITIAL = {"y_1": 0.004, "psi_2": 0.002, "y_b1": -0.003, "phi_c": 0.001, "phi_c_d": 0.01}


def energies(params, result):
    """T + V [J] and the dissipation function D [W] at every sample (k,)."""
    system = linearize(params, result.speed[0])
    q, qd = result.q, result.qd
    T = 0.5 * np.einsum("ki,ij,kj->k", qd, system.mass, qd)
    V = 0.5 * np.einsum("ki,ij,kj->k", q, system.stiffness, q)
    D = 0.5 * np.einsum("ki,ij,kj->k", qd, system.damping, qd)
    return T + V, D


def run(params):
    # The linear model: with every wheel-rail force off the two models are the same.
    options = SimulationOptions(speed=50.0, duration=3.0, linear=True, rtol=1e-10, atol=1e-14, initial=INITIAL)
    result = simulate(params, options)
    assert result.success
    return result


def test_damped_energy_never_grows(table1):
    """With Table 1's dampers: D >= 0 at every sample and T + V falls (to 1e-9 of E0,
    the integrator's relative tolerance times a margin)."""
    params = table1.with_values(**WHEEL_RAIL_OFF)
    energy, dissipation = energies(params, run(params))
    assert (dissipation >= 0).all()
    assert (np.diff(energy) <= 1e-9 * energy[0]).all()
    assert energy[-1] < 0.9 * energy[0]  # and the dampers do take energy out


def test_undamped_energy_is_conserved(table1):
    """Dampers off as well: T + V stays at its initial value to 1e-7 relative
    (rtol 1e-10 over about 10^4 steps)."""
    params = table1.with_values(**WHEEL_RAIL_OFF, **dict.fromkeys(DAMPERS, 0.0))
    energy, dissipation = energies(params, run(params))
    assert np.abs(dissipation).max() == 0.0
    np.testing.assert_allclose(energy, energy[0], rtol=1e-7)


def test_wheel_rail_forces_do_break_the_balance(table1):
    """The check can fail: with the creep forces on, energy flows in from the rolling
    motion above the critical speed, so T + V does not stay below its start."""
    options = SimulationOptions(speed=80.0, duration=3.0, linear=True, rtol=1e-10, atol=1e-14, initial=INITIAL)
    result = simulate(table1, options)
    energy, _ = energies(table1, result)
    assert energy.max() > energy[0]
