"""Linear stability: an analytic benchmark, the crossing itself, and an independent solver."""

import numpy as np
import pytest
import scipy.linalg
from scipy.optimize import linear_sum_assignment

from railsim.errors import RailsimInputError
from railsim.linear.matrices import linearize, state_matrix
from railsim.linear.stability import KMH, linear_critical_speed, max_real_part, modes, root_locus

SUSPENSION = ["k_cx", "k_cy", "k_cz", "k_ox", "k_oy", "k_oz",
              "rho_cx", "rho_cy", "rho_cz", "rho_ox", "rho_oy", "rho_oz"]


@pytest.fixture(scope="module")
def critical(table1):
    return linear_critical_speed(table1)


@pytest.mark.parametrize("speed", [0.5, 1.0, 2.0])
def test_free_wheelset_kinematic_frequency(table1, speed):
    """Klingel: a free wheelset oscillates at v sqrt(lam / (r0 e kappa)), kappa = 1 + r0 lam / e.

    No suspension, Q = 0 (no gravitational stiffness), I_oy = 0 (no gyroscopic
    coupling), f12 = f22 = 0; f11, f33 given explicitly since chi Q = 0. At low
    speed the creep forces dominate inertia, so the creep-only kinematic
    frequency is approached; the inertia correction is O(v^2) relative.
    """
    free = table1.with_values(**dict.fromkeys(SUSPENSION, 0.0), Q=0.0, I_oy=0.0,
                              f12=0.0, f22=0.0, f11=9.7e6, f33=9.7e6)
    lam, r0, e = table1["lam"], table1["r0"], table1["e"]
    expected = speed * np.sqrt(lam / (r0 * e * (1 + r0 * lam / e)))
    values, vectors = np.linalg.eig(state_matrix(speed, free.vector()))
    on_wheelsets = np.abs(vectors[9:17]).sum(axis=0) / np.abs(vectors[:17]).sum(axis=0) > 0.99
    oscillating = values[on_wheelsets & (values.imag > 1e-9)]
    assert len(oscillating) == 4  # one kinematic mode per wheelset
    # 1e-4 relative: the inertia correction at v <= 2 m/s is below 1e-5 here.
    np.testing.assert_allclose(oscillating.imag, expected, rtol=1e-4)


def test_crossing_brackets_zero(table1, critical):
    """The refined speed is where the largest real part changes sign, to 0.01 km/h."""
    p = table1.vector()
    half = 0.01 / KMH
    assert critical.found and not critical.unstable_at_vmin
    assert max_real_part(p, critical.speed - half) < 0 < max_real_part(p, critical.speed + half)


def test_critical_mode_is_hunting(critical):
    """A Hopf crossing: a complex pair, at a bogie/wheelset hunting frequency."""
    mode = critical.mode
    assert abs(mode.eigenvalue.real) < 1e-3  # it sits on the imaginary axis
    assert 1.0 < mode.frequency_hz < 15.0
    assert "carbody" not in mode.dominant_bodies
    assert sum(mode.energy_shares.values()) == pytest.approx(1.0, abs=1e-12)


def test_quadratic_eigenproblem_agrees(table1, critical):
    """An independent route: det(lam^2 M + lam C + K) = 0 from M, C, K as a generalized
    eigenproblem (scipy's QZ), not the generated state matrix. Same eigenvalues (1e-7
    relative, far above round-off for a 34x34 well-scaled pencil)."""
    for speed in (critical.speed * 0.5, critical.speed, critical.speed * 1.3):
        system = linearize(table1, speed)
        n = system.mass.shape[0]
        I, Z = np.eye(n), np.zeros((n, n))
        left = np.block([[Z, I], [-system.stiffness, -system.damping]])
        right = np.block([[I, Z], [Z, system.mass]])
        pencil = scipy.linalg.eigvals(left, right)
        direct = np.linalg.eigvals(system.state)
        # Pair each eigenvalue with its nearest twin (sorting would split close pairs).
        rows, cols = linear_sum_assignment(np.abs(pencil[:, None] - direct[None, :]))
        np.testing.assert_allclose(pencil[rows], direct[cols], rtol=1e-7, atol=1e-7)


def test_scan_finds_the_lowest_crossing(table1, critical):
    """A fine scan (1 km/h) finds no instability below the reported speed."""
    p = table1.vector()
    below = np.arange(5.0, critical.speed_kmh - 0.5, 1.0) / KMH
    assert max(max_real_part(p, v) for v in below) < 0


def test_stable_range_reported_plainly(table1, critical):
    result = linear_critical_speed(table1, vmax=critical.speed * 0.9)
    assert not result.found and result.speed is None
    assert result.to_dict()["linear_critical_speed_kmh"] is None


def test_swapped_inertia_hunts_earlier(table1, critical):
    """Swapped inertias: yaw inertia 980 instead of 100 kg m^2 on each wheelset lowers the
    critical speed (heavier yaw, slower kinematic restoring), by much (docs/model.md)."""
    from railsim.parameters import load_parameter_set

    swapped = linear_critical_speed(load_parameter_set("table1-swapped-inertia"))
    assert swapped.found and swapped.speed < 0.5 * critical.speed


def test_modes_sorted_and_conjugates_dropped(table1):
    found = modes(table1, 40.0)
    reals = [m.eigenvalue.real for m in found]
    assert reals == sorted(reals, reverse=True)
    assert all(m.eigenvalue.imag >= 0 for m in found)
    complex_pairs = sum(m.eigenvalue.imag > 0 for m in found)
    real_ones = len(found) - complex_pairs
    assert 2 * complex_pairs + real_ones == 34


def test_root_locus_shapes(table1):
    values, dominant = root_locus(table1, [20.0, 40.0, 60.0])
    assert values.shape == dominant.shape == (3, 34)
    np.testing.assert_allclose(np.sort_complex(values[1]),
                               np.sort_complex(np.linalg.eigvals(state_matrix(40.0, table1.vector()))))


@pytest.mark.parametrize("speed", [0.0, -10.0, float("nan")])
def test_bad_speed(table1, speed):
    with pytest.raises(RailsimInputError, match="speed"):
        modes(table1, speed)


def test_unstable_at_the_lower_bound_is_not_a_critical_speed(table1):
    """Without primary lateral stiffness a slow mode is unstable already at 5 km/h (found
    independently from M, C, K by scipy's generalized eigensolver): no critical speed in the
    range, and in a sweep a failed point with that reason, not 5.0 km/h."""
    from railsim.cycles.critical import NotFound
    from railsim.sweep.quantities import linear as linear_quantity

    loose = table1.with_values(k_oy=0.0)
    system = linearize(loose, 5 / KMH)
    n = system.mass.shape[0]
    zero, eye = np.zeros((n, n)), np.eye(n)
    pencil = scipy.linalg.eigvals(np.block([[zero, eye], [-system.stiffness, -system.damping]]),
                                  np.block([[eye, zero], [zero, system.mass]]))
    assert pencil.real.max() > 0
    result = linear_critical_speed(loose)
    assert not result.found and result.speed is None and result.unstable_at_vmin
    assert "already unstable at 5 km/h" in result.outcome
    with pytest.raises(NotFound, match="already unstable at 5 km/h"):
        linear_quantity(loose, "path")
