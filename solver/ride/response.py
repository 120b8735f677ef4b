"""Ride comfort and running safety of a time response: accelerometer signals and their figures.

Accelerometer convention: an accelerometer fixed to a body, its sensitive
axis along the body's lateral axis, measures the specific force along that
axis, a = y'' + g phi to first order. The model's roll phi is positive when
the body's top moves toward -y (a point z above the centre of mass moves
laterally by -z phi), so a rolled body's lateral axis tilts up toward +y and
picks up the component g phi of gravity. Carbody floor points lie at depth
``floor_depth`` below the carbody's centre of mass, at x along the car (+l
over bogie 1, 0 at the centre, -l over bogie 2); bogie frame points lie
over each wheelset at the frame's centre of mass height:

    carbody floor:  a = y_c'' + depth phi_c'' + x psi_c'' + g phi_c
    bogie frame j over wheelset i:  a = y_bj'' + s_i a psi_bj'' + g phi_bj

Both are the generated model's ``carbody_floor_acceleration`` and
``bogie_frame_accelerations``, derived from the point kinematics of ``model/``.
"""

from dataclasses import dataclass, field

import numpy as np

from railsim.generated import paper as vehicle
from railsim.ride.comfort import UIC518_LIMIT, bogie_instability, lateral_comfort, peak_and_rms, sperling_wz
from railsim.errors import RailsimInputError
from railsim.units import KMH
from railsim.layout import wheelsets
from railsim.linear.stability import modes

G = vehicle.GRAVITY  # [m/s^2]
CARBODY_HALF_LENGTH = 13.2  # [m], a 26.4 m UIC passenger coach: floor points must lie on it


@dataclass(frozen=True)
class FloorPoints:
    """Where the carbody's accelerations are read.

    Attributes
    ----------
    depth : float
        Below the carbody's centre of mass [m], between 0 and h_cc (the
        secondary suspension's attachment on the underframe).
    positions : dict of str to float
        Name -> x along the car from its centre [m], toward bogie 1 positive.
    """

    depth: float
    positions: dict = field(default_factory=dict)

    @classmethod
    def standard(cls, params, depth=0.5, extra=()):
        """Over bogie 1, the centre and over bogie 2, plus any ``extra`` x positions [m]."""
        positions = {"over bogie 1": params["l"], "centre": 0.0, "over bogie 2": -params["l"]}
        positions.update({f"x = {x:g} m": float(x) for x in extra})
        points = cls(float(depth), positions)
        points.check(params)
        return points

    def check(self, params):
        if not 0 <= self.depth <= params["h_cc"]:
            raise RailsimInputError(
                f"floor depth {self.depth:g} m below the carbody's centre of mass: outside the carbody, "
                f"whose underframe (the secondary suspension's attachment) is h_cc = {params['h_cc']:g} m "
                f"below it; expected 0 to {params['h_cc']:g} m")
        for name, x in self.positions.items():
            if not abs(x) <= CARBODY_HALF_LENGTH:
                raise RailsimInputError(f"floor point at x = {x:g} m: outside the carbody, which reaches "
                                        f"+-{CARBODY_HALF_LENGTH:g} m from its centre (a 26.4 m coach)")


def carbody_floor_acceleration(result, depth, x):
    """Lateral acceleration an accelerometer on the carbody floor reads [m/s^2], shape (k,).

    Parameters
    ----------
    result : SimulationResult
    depth : float
        Below the carbody's centre of mass [m].
    x : float
        Along the car from its centre [m], toward bogie 1 positive.
    """
    out = np.empty(result.time.shape[0])
    vehicle.carbody_floor_acceleration(result.q, result.qdd, result.params.vector(), float(depth), float(x), out)
    return out


def bogie_frame_accelerations(result):
    """Lateral acceleration of the bogie frame over each wheelset [m/s^2], shape (k, n_wheelsets),
    leading wheelset first."""
    out = np.empty((result.time.shape[0], vehicle.N_WHEELSETS))
    vehicle.bogie_frame_accelerations(result.q, result.qdd, result.params.vector(), out)
    return out


def hunting_frequency(params, speed):
    """Frequency of the least damped bogie or wheelset mode at ``speed`` [Hz] (the instability band)."""
    for mode in modes(params, speed):
        if mode.frequency_hz > 3.0 and not mode.dominant_bodies[0].startswith("carbody"):
            return mode.frequency_hz
    raise RailsimInputError(f"no bogie or wheelset mode above 3 Hz at {speed * KMH:g} km/h")


def assess(result, params, floor, settle=0.0):
    """The figures of merit of a run.

    Parameters
    ----------
    result : SimulationResult
        At constant speed.
    params : ParameterSet
        Of the vehicle (with its passive rho_cy, even if a law replaced it).
    floor : FloorPoints
    settle : float
        Seconds at the start left out (the initial transient) [s].

    Returns
    -------
    dict
        JSON-ready: per floor point ``peak_lateral_acc``, ``rms_lateral_acc``,
        ``uic518_margin`` (2.5 m/s^2 minus the peak), ``wd_rms_p95``,
        ``n_mv_lateral``, ``sperling_wz``; the worst of them at the top level
        with ``uic518_ok``; per bogie the EN 14363 sliding RMS against its
        limit (for the whole bogie's mass, frame and two wheelsets) and
        ``bogie_instability_ok``.
    """
    keep = result.time >= result.time[0] + settle
    fs = 1.0 / (result.time[1] - result.time[0])
    speed = float(result.speed[0])
    points = {}
    for name, x in floor.positions.items():
        acc = carbody_floor_acceleration(result, floor.depth, x)[keep]
        peak = peak_and_rms(acc)
        comfort = lateral_comfort(acc, fs)
        points[name] = {
            "x_m": x, "peak_lateral_acc": peak["peak"], "rms_lateral_acc": peak["rms"],
            "uic518_margin": UIC518_LIMIT - peak["peak"], "wd_rms_p95": comfort["wd_rms_p95"],
            "n_mv_lateral": comfort["n_mv_lateral"], "sperling_wz": sperling_wz(acc, fs),
        }
    frequency = hunting_frequency(params, speed)
    bogies = {}
    frames = bogie_frame_accelerations(result)[keep]
    layout = wheelsets()
    for i, wheelset in enumerate(layout):
        bogie = wheelset["bogie"]
        axles = sum(1 for other in layout if other["bogie"] == bogie)
        check = bogie_instability(frames[:, i], fs, speed, frequency, params["m_b"] + axles * params["m_o"])
        worst = bogies.get(bogie)
        if worst is None or check["max_sliding_rms"] > worst["max_sliding_rms"]:
            bogies[bogie] = {"over_wheelset": i + 1, "max_sliding_rms": check["max_sliding_rms"],
                             "limit": check["limit"], "band_hz": check["band_hz"], "ok": check["ok"]}
    worst = {key: max(p[key] for p in points.values())
             for key in ("peak_lateral_acc", "rms_lateral_acc", "wd_rms_p95", "n_mv_lateral", "sperling_wz")}
    return {
        **worst, "uic518_limit": UIC518_LIMIT, "uic518_ok": worst["peak_lateral_acc"] < UIC518_LIMIT,
        "bogie_instability_ok": all(b["ok"] for b in bogies.values()),
        "floor_depth_m": floor.depth, "floor_points": points, "bogies": bogies,
        "hunting_frequency_hz": frequency, "speed_kmh": speed * KMH, "damper": result.damper,
    }
