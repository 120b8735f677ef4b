"""What a sweep can compute at each point: name -> function of the parameter set.

Each quantity returns a dict of named results (floats, None where there is
none) and raises on failure; adding one is a function and an entry in
``QUANTITIES``. ``COST`` is a rough compute time per point [s], used to batch
points into tasks.
"""

from railsim.cycles.critical import NotFound, nonlinear_critical_speed
from railsim.errors import RailsimInputError
from railsim.linear.stability import linear_critical_speed
from railsim.units import KMH

# The comfort quantity's run: the paper's test speed on a fixed random track (ERRI B176 low level).
COMFORT_SPEED = 50.0  # [m/s]
COMFORT_DURATION, COMFORT_SETTLE = 22.0, 2.0  # [s]
COMFORT_TRACK = {"spectrum": "erri-low", "seed": 1, "band": (3.0, 150.0), "track_length": 1300.0}


def linear(params, method):
    """The linear critical speed [km/h] and the hunting frequency [Hz] there (None: stable up to 600 km/h).

    Raises
    ------
    NotFound
        If already unstable at the bottom of the range (no critical speed: a failed point).
    """
    result = linear_critical_speed(params)
    if result.unstable_at_vmin:
        raise NotFound(result.outcome)
    if not result.found:
        return {"linear_critical_speed_kmh": None, "linear_frequency_hz": None}
    return {"linear_critical_speed_kmh": result.speed * KMH, "linear_frequency_hz": result.mode.frequency_hz}


def nonlinear(params, method):
    """The nonlinear critical speed [km/h] by ``method`` (path, brute or ramp).

    Raises
    ------
    NotFound
        When the method does not establish it (the path's fold unconfirmed, a branch stopped on its
        budget, a run failed): a failed point, with the reason.
    """
    return {"nonlinear_critical_speed_kmh": nonlinear_critical_speed(params, method).speed * KMH}


def comfort(params, method):
    """Carbody floor lateral acceleration [m/s^2] at 50 m/s on the fixed ERRI-low track, the set's own
    passive damper: the worst floor point's peak, RMS and Wd-weighted 5 s RMS 95th percentile (Fig. 14)."""
    from railsim.ride.response import FloorPoints, assess
    from railsim.time.simulate import SimulationOptions, simulate
    from railsim.inputs.track import make_track

    result = simulate(params, SimulationOptions(speed=COMFORT_SPEED, duration=COMFORT_DURATION),
                      make_track("psd", **COMFORT_TRACK))
    if not result.success:
        raise RailsimInputError(f"the comfort run {result.message}")
    figures = assess(result, params, FloorPoints.standard(params), COMFORT_SETTLE)
    return {"comfort_peak_lateral_acc_ms2": figures["peak_lateral_acc"],
            "comfort_rms_lateral_acc_ms2": figures["rms_lateral_acc"],
            "comfort_wd_rms_p95_ms2": figures["wd_rms_p95"]}


QUANTITIES = {"linear": linear, "nonlinear": nonlinear, "comfort": comfort}
COST = {"linear": 0.005, "nonlinear": {"path": 4.0, "brute": 6.0, "ramp": 3.0}, "comfort": 0.5}


def point_cost(quantities, method):
    """Estimated compute time of one point [s]."""
    total = 0.0
    for name in quantities:
        cost = COST[name]
        total += cost[method] if isinstance(cost, dict) else cost
    return total
