"""The nonlinear critical speed by one of three methods, as one result.

- ``path``: the lowest speed of a stable limit cycle on the branches followed
  from the Hopf points and through the hunting cycle a simulation settles
  on, each down to its first fold next to stable cycles below those of the
  branches before it (``railsim.cycles.hopf``),
  confirmed by time runs either side of it (``established_speed``);
- ``brute``: stepping the speed down until the hunting dies out
  (``railsim.cycles.nonlinear.brute_force``);
- ``ramp``: the collapse speed of one slowly decelerating run
  (``railsim.cycles.nonlinear.ramp``); with several rates, the slowest gives the
  answer and the others show the rate dependence.
"""

import reprlib
import time
from dataclasses import dataclass, field

import numpy as np

from railsim.checks import callback, flag, number, parameter_set, positive
from railsim.cycles.continuation import ContinuationOptions
from railsim.errors import NumericalError, RailsimInputError
from railsim.cycles.hopf import (BRANCH_POINTS, LINEAR_CEILING, SEED_ABOVE_HOPF, cycle_branch,
                                 hopf_diagram, hopf_points, path_parameters)
from railsim.layout import generated, sidecar
from railsim.cycles.nonlinear import (RunFailed, brute_force, check_ramp_size, hunting_run, ramp, ramp_stop,
                                      step_down)
from railsim.time.simulate import check_adhesion
from railsim.linear.stability import linear_critical_speed
from railsim.parameters import check_speed_range
from railsim.units import KMH

METHODS = ("path", "brute", "ramp")
DEFAULT_SMOOTHING = 1e-4  # flange corner rounding for path-following [m]
DEFAULT_RATE = 0.02  # ramp deceleration [m/s^2]
CONFIRM_MARGIN = 1 / KMH  # the path's fold is confirmed by runs this far above and below it [m/s]
CRITERION_FROM = 0.9  # the sum Y criterion's speeds are stepped up from this share of the answer
CONFIRM_ROUNDS = 3  # simulated cycles that outlive the path's fold followed at most
LINEAR_TOLERANCE = 0.1 / KMH  # well above linear_critical_speed's bracket (0.01 km/h) [m/s]


class NotFound(NumericalError):
    """The method ran but found no nonlinear critical speed; ``str`` says why."""


@dataclass
class NonlinearCriticalSpeed:
    """Outcome of ``nonlinear_critical_speed``.

    Attributes
    ----------
    method : str
    speed : float
        [m/s].
    linear_speed : float
        The linear critical speed [m/s] of the same parameter set (None if
        stable up to the ceiling of the search).
    details : dict
        Method-specific, JSON-ready.
    compute_seconds : float
    """

    method: str
    speed: float
    linear_speed: float | None
    details: dict = field(default_factory=dict)
    compute_seconds: float = 0.0

    def to_dict(self):
        """The JSON of ``railsim critical-speed --nonlinear --json``."""
        return {"method": self.method, "found": True, "nonlinear_critical_speed_kmh": self.speed * KMH,
                "nonlinear_critical_speed_ms": self.speed,
                "linear_critical_speed_kmh": None if self.linear_speed is None else self.linear_speed * KMH,
                **self.details,
                "compute_seconds": self.compute_seconds}


def start_speed(params, vmax=None):
    """Where the time-domain methods start: 10 km/h above the highest Hopf point
    within 1.2 times the linear critical speed, or ``vmax`` [m/s]."""
    if vmax is not None:
        return vmax
    critical = linear_critical_speed(params)
    if not critical.found:
        raise RailsimInputError(f"{critical.outcome}: no hunting to start from")
    hopf = hopf_points(params.vector(), critical.speed, 1.2 * critical.speed, vehicle=params.vehicle)
    if not hopf:  # the linear search's answer lies just past the crossing (within its tolerance)
        hopf = hopf_points(params.vector(), critical.speed - LINEAR_TOLERANCE, 1.2 * critical.speed,
                           vehicle=params.vehicle)
    return max(hopf) + SEED_ABOVE_HOPF


def nonlinear_critical_speed(params, method="path", vmin=None, vmax=None, smoothing=DEFAULT_SMOOTHING,
                             rates=(DEFAULT_RATE,), step=1 / KMH, tolerance=0.1 / KMH, progress=None,
                             min_amplitude=None, sum_y_criterion=False):
    """The lowest speed at which the vehicle can hunt on a stable limit cycle.

    The answer lies in the speed range, or is not found: where the centred motion is already
    unstable at vmin, where a branch of the path leaves the range through its bottom (its
    stable cycles below are not followed), or where the answer falls outside the range, the
    lowest speed of a stable cycle may lie outside it.

    Parameters
    ----------
    params : ParameterSet
    method : {"path", "brute", "ramp"}
    vmin, vmax : float, optional
        path: the speed range [m/s]; brute, ramp: vmax is the start speed, vmin the lowest speed
        run (brute) or where the ramp ends at the latest.
    smoothing : float
        path: flange smoothing width [m] when the set's own is 0.
    rates : sequence of float
        ramp: decelerations [m/s^2].
    step, tolerance : float
        brute: speed step and final bracket [m/s].
    progress : callable, optional
        Called with a line of text as the work goes on.
    min_amplitude : float, optional
        Also report the lowest speed of sustained cycles of at least this amplitude (the largest
        wheelset's) [m], in ``details["sustained_cycles"]``: on real profiles the lowest stable
        cycle may be one of tenths of a millimetre about the contact point's jumps, which no
        acceptance test calls hunting. path: on the branches followed (the simulated cycle's too);
        brute: the lowest run that still hunted that much.
    sum_y_criterion : bool
        Also report the lowest speed at which EN 14363's stability criterion on sum Y is exceeded
        on an irregular straight track (`railsim.acceptance.criterion_speed`), stepped up from 0.9
        times the answer to the top of the range (path) or the start speed, in
        ``details["sum_y_criterion"]``.

    Returns
    -------
    NonlinearCriticalSpeed

    Raises
    ------
    RailsimInputError
        Bad options (naming the argument), a search too long to run, no hunting at the start.
    NotFound
        No stable cycle on the branches, the hunting never died out, or the range may cut the answer.
    NoBifurcation
        No Hopf point in the range (path).
    """
    vmin, vmax = _check_search(params, method, vmin, vmax, smoothing, rates, step, tolerance, progress)
    if min_amplitude is not None:
        positive(min_amplitude, "min_amplitude", "m", kind="an amplitude")
    check_adhesion(params)
    began = time.perf_counter()
    linear = linear_critical_speed(params, vmax=max(LINEAR_CEILING, vmax or 0.0))
    check_stable_at_bottom(vmin, linear.speed)
    say = progress or (lambda text: None)
    if method == "path":
        diagram = hopf_diagram(params, vmin, vmax, smoothing, BRANCH_POINTS, stop_at_fold=True,
                               progress=lambda label, o: say(f"{label}: {o.speed * KMH:.3f} km/h, "
                                                             f"{o.amplitude * 1e3:.2f} mm"),
                               follow_seed=False)
        speed, confirmation = established_speed(params, diagram, say)
        summary = diagram.to_dict()
        details = {key: summary[key] for key in ("hopf_speeds_kmh", "flange_smoothing_m", "folds", "branches")}
        details["confirmation"] = confirmation
        if min_amplitude is not None:
            details["sustained_cycles"] = _sustained_on_path(params, diagram, min_amplitude, say)
    elif method == "brute":
        start = start_speed(params, vmax)
        floor = None if vmax is not None or not linear.found else linear.speed - SEED_ABOVE_HOPF
        result = _numerical(brute_force, params, start, step=step, tolerance=tolerance, lowest=vmin, floor=floor,
                            say=say, progress=lambda run: say(f"{run.speed * KMH:.3f} km/h: "
                                                              f"{'hunting' if run.hunting else 'dying out'}, "
                                                              f"{run.amplitude * 1e3:.2f} mm"))
        if result.speed is None:
            raise NotFound(f"the hunting did not die out down to {result.bracket[0] * KMH:.1f} km/h"
                           + (_WIDEN_BOTTOM if vmin is not None else ""))
        details = {"start_speed_kmh": result.runs[0].speed * KMH, "bracket_kmh": [b * KMH for b in result.bracket],
                   "runs": len(result.runs), "flange_smoothing_m": params["flange_smoothing"]}
        if min_amplitude is not None:
            held = [run.speed for run in result.runs if run.hunting and run.amplitude >= min_amplitude]
            details["sustained_cycles"] = _sustained(
                min_amplitude, min(held) if held else None,
                "the lowest brute-force run that still hunted with that amplitude (to the runs' spacing)",
                None if held else "no run hunted with that amplitude")
        speed = result.speed
    else:
        start = start_speed(params, vmax)
        stop = ramp_stop(start) if vmin is None else max(ramp_stop(start), vmin)
        for rate in rates:  # every rate's run is sized before any runs
            check_ramp_size(start, rate, stop, vehicle=params.vehicle)
        found = []
        for rate in sorted(rates, reverse=True):
            say(f"ramp at {rate:g} m/s^2 from {start * KMH:.1f} km/h")
            run = _numerical(ramp, params, start, rate, stop)
            if run.speed is None:
                raise NotFound(f"the hunting held down to {run.speed_history[-1] * KMH:.1f} km/h "
                               f"at {rate:g} m/s^2" + (_WIDEN_BOTTOM if stop == vmin else ""))
            found.append((rate, run.speed))
        details = {"start_speed_kmh": start * KMH, "ramp_rate": found[-1][0],
                   "by_rate": [{"rate": r, "speed_kmh": v * KMH} for r, v in found],
                   "flange_smoothing_m": params["flange_smoothing"]}
        if len(found) >= 2:
            details["zero_rate_extrapolation_kmh"] = zero_rate_limit(*zip(*found)) * KMH
        if min_amplitude is not None:
            details["sustained_cycles"] = _sustained(min_amplitude, None, "not evaluated",
                                                     "a ramp's speed changes along the run: use the path or brute force")
        speed = found[-1][1]
    if method != "path" and linear.found and speed > linear.speed:
        raise NotFound(f"the hunting amplitude fell at {speed * KMH:.2f} km/h, above the linear critical speed "
                       f"{linear.speed_kmh:.2f} km/h, where the centred motion is unstable and the vehicle "
                       "hunts: the cycle shrinks with the speed (toward a supercritical Hopf point), it does "
                       "not die out at a fold; the lowest speed of a stable cycle is not established")
    check_in_range(speed, vmin, vmax, method)
    if flag(sum_y_criterion, "sum_y_criterion"):
        top = diagram.speed_range[1] if method == "path" else start
        details["sum_y_criterion"] = sum_y_criterion_record(params, speed, top, say)
    return NonlinearCriticalSpeed(method, speed, linear.speed, details, time.perf_counter() - began)


_WIDEN = "widen the speed range (vmin, vmax)"
_WIDEN_BOTTOM = f", the bottom of the speed range: {_WIDEN}"


def _check_search(params, method, vmin, vmax, smoothing, rates, step, tolerance, progress):
    """Refuse a wrong argument of ``nonlinear_critical_speed``, naming it; returns (vmin, vmax) as floats."""
    parameter_set(params)
    check_method(method)
    number(smoothing, "smoothing", "m")
    if isinstance(rates, (str, bytes)) or not hasattr(rates, "__len__") or len(rates) == 0:
        raise RailsimInputError(f"rates: expected a sequence of decelerations in m/s^2, e.g. (0.02,), got "
                                f"{reprlib.repr(rates)}", "rates")
    for rate in rates:
        positive(rate, "rates", "m/s^2")
    positive(step, "step", "m/s")
    positive(tolerance, "tolerance", "m/s")
    callback(progress, call="progress(text)")
    return check_speed_range(vmin, vmax)


def check_method(method):
    """``method`` if it is one of ``METHODS``, else RailsimInputError naming it."""
    if not isinstance(method, str) or method not in METHODS:
        raise RailsimInputError(f"method {method!r}: expected one of {', '.join(METHODS)}", "method")
    return method


def check_stable_at_bottom(vmin, linear_speed):
    """Refuse a range whose bottom ``vmin`` [m/s] lies above the linear critical speed [m/s] (None:
    either not given): the centred motion is already unstable there, and the lowest stable cycle
    lies below the range (at or below the first Hopf point).

    Raises
    ------
    NotFound
    """
    if vmin is not None and linear_speed is not None and linear_speed < vmin:
        raise NotFound(f"the centred motion is already unstable at vmin = {vmin * KMH:.2f} km/h (linear critical "
                       f"speed {linear_speed * KMH:.2f} km/h): the lowest speed of a stable cycle lies below the "
                       f"speed range; {_WIDEN}")


def check_in_range(speed, vmin, vmax, method):
    """``speed`` [m/s], a method's answer, if inside [vmin, vmax] [m/s] (None: that side open).

    Raises
    ------
    NotFound
        Outside it: a fold located past the range's edge, a search that went on below it.
    """
    if (vmin is not None and speed < vmin) or (vmax is not None and speed > vmax):
        bounds = (f"{vmin * KMH:g} to {vmax * KMH:g} km/h" if vmin is not None and vmax is not None else
                  f"from {vmin * KMH:g} km/h" if vmin is not None else f"up to {vmax * KMH:g} km/h")
        raise NotFound(f"the {method} answer {speed * KMH:.2f} km/h lies outside the speed range {bounds}; "
                       f"{_WIDEN}")
    return speed


def _check_not_cut(diagram, item, speed):
    """Refuse the path's lowest stable cycle (at ``speed`` [m/s], on ``item``) where a branch left
    the range through its bottom: stable cycles below it are not followed.

    Raises
    ------
    NotFound
    """
    vmin = diagram.speed_range[0]
    cut = [b for b in diagram.branches if b.branch.left_below(vmin)]
    if cut:
        raise NotFound(f"the lowest stable cycle found, {speed * KMH:.2f} km/h on {item.label}, may not be the "
                       "lowest: " + "; ".join(f"{b.label}: {b.branch.message}" for b in cut)
                       + f", through the bottom of the range, and its cycles below are not followed; {_WIDEN}")


def established_speed(params, diagram, say):
    """The path's nonlinear critical speed, confirmed in the time domain.

    The branch through the cycle a simulation settles on at the top
    (``diagram.hunting``) is followed only when needed: when the Hopf
    branches hold no stable cycle, or a cycle still hunts below their
    answer. The lowest stable cycle is at a fold of a branch or, where a branch
    stopped or turned without locating one, at its lowest stable orbit. A run
    from the stable cycle there must hunt CONFIRM_MARGIN above it, and die
    out CONFIRM_MARGIN below it (so a fold lies within CONFIRM_MARGIN below
    the answer); the cycle a simulation settles on at the top
    (``diagram.hunting``), stepped down, must die out there too. Where a
    cycle still hunts below the answer, the path missed it: its branch is
    followed from there to its fold (added to the diagram), and that answer
    is confirmed in turn; where its branch gives no lower stable cycle,
    brute force from that hunting state completes the answer.

    Parameters
    ----------
    params : ParameterSet
        As given (the confirming runs use its own flange, as brute force does).
    diagram : HopfDiagram
        Followed with ``stop_at_fold``; branches are added to it.
    say : callable
        Progress, called with a line of text.

    Returns
    -------
    speed : float
        [m/s].
    confirmation : dict
        The confirming runs, JSON-ready.

    Raises
    ------
    NotFound
        When the speed is not established, with the reason; where the diagram's range may cut it
        (``check_stable_at_bottom``, a branch that left it through its bottom, an answer outside it).
    """
    check_stable_at_bottom(diagram.speed_range[0], diagram.linear_critical_speed)
    smoothed = path_parameters(params, diagram.smoothing)
    options = ContinuationOptions(speed_range=diagram.speed_range, max_points=BRANCH_POINTS, stop_at_fold=True)
    seeded = any(item.label == "cycle" for item in diagram.branches)
    if diagram.nonlinear_critical_speed is None and diagram.hunting is not None and not seeded:
        say(f"no stable cycle on the Hopf branches: following the cycle hunting at "
            f"{diagram.hunting.speed * KMH:.2f} km/h")
        diagram.branches.append(cycle_branch(smoothed, diagram.hunting, options, "cycle"))
    for round_ in range(CONFIRM_ROUNDS + 1):
        item, orbit, start, at_fold = _lowest_stable(diagram)
        speed = orbit.speed
        _check_not_cut(diagram, item, speed)
        say(f"confirming the lowest stable cycle, {speed * KMH:.2f} km/h on {item.label}")
        above, below = _confirm(params, item, orbit, start, at_fold)
        confirmation = {"margin_kmh": CONFIRM_MARGIN * KMH, "fold_branch": item.label, "at_fold": at_fold,
                        "above": _run_dict(above), "below": _run_dict(below), "simulated_cycle": None}
        lower = below if below.hunting else None  # a cycle that holds below the answer
        if lower is None and diagram.hunting is not None:
            last = _confirming(step_down, params, diagram.hunting, speed - CONFIRM_MARGIN, 2 * CONFIRM_MARGIN)[-1]
            confirmation["simulated_cycle"] = {"from_kmh": diagram.hunting.speed * KMH, **_run_dict(last)}
            lower = last if last.hunting else None
        if lower is None:
            return check_in_range(speed, *diagram.speed_range, "path"), confirmation
        if round_ == CONFIRM_ROUNDS:
            break
        found = []
        if not seeded and diagram.hunting is not None:  # the simulated cycle's branch, first
            seeded = True
            say(f"a cycle still hunts at {lower.speed * KMH:.2f} km/h: following the cycle hunting at "
                f"{diagram.hunting.speed * KMH:.2f} km/h")
            found.append(cycle_branch(smoothed, diagram.hunting, options, "cycle"))
        if not found or not _holds_below(found[-1], speed):
            say(f"a cycle still hunts at {lower.speed * KMH:.2f} km/h: following it")
            found.append(cycle_branch(smoothed, lower, options, f"cycle {round_ + 2}"))
        diagram.branches.extend(found)
        item = found[-1]
        if not _holds_below(item, speed):
            break
    speed, confirmation = _complete_by_brute_force(params, lower, speed, item, confirmation, say)
    return check_in_range(speed, *diagram.speed_range, "path"), confirmation


def sum_y_criterion_record(params, answer, top, say=None):
    """``details["sum_y_criterion"]``: `railsim.acceptance.criterion_speed` stepped up from CRITERION_FROM
    times ``answer`` (a critical speed [m/s]) to ``top`` [m/s] (at least the answer), JSON-ready."""
    from railsim.acceptance.criterion_speed import criterion_speed

    return criterion_speed(params, CRITERION_FROM * answer, max(top, answer), progress=say).to_dict()


def _sustained_on_path(params, diagram, min_amplitude, say):
    """``details["sustained_cycles"]`` of the path: the simulated cycle's branch followed first (the
    large cycles are on it where the Hopf branches' lowest stable cycle is a small one)."""
    if diagram.hunting is not None and not any(b.label == "cycle" for b in diagram.branches):
        say(f"following the cycle hunting at {diagram.hunting.speed * KMH:.2f} km/h for cycles of at least "
            f"{min_amplitude * 1e3:g} mm")
        options = ContinuationOptions(speed_range=diagram.speed_range, max_points=BRANCH_POINTS, stop_at_fold=True)
        diagram.branches.append(cycle_branch(path_parameters(params, diagram.smoothing), diagram.hunting, options,
                                             "cycle"))
    return sustained_on_diagram(diagram, min_amplitude)


def sustained_on_diagram(diagram, min_amplitude):
    """The `_sustained` record of the lowest stable cycle of at least ``min_amplitude`` [m] on the
    diagram's branches."""
    speed, label = diagram.lowest_sustained_speed(min_amplitude)
    labels = ", ".join(b.label for b in diagram.branches)
    return _sustained(min_amplitude, speed, f"the lowest stable cycle of that amplitude on the branches followed "
                                            f"({labels})" + (f": on {label}" if label else ""),
                      None if speed is not None else "no stable cycle of that amplitude on them")


def _sustained(min_amplitude, speed, what, missing):
    """The JSON-ready record of the lowest speed of sustained cycles of at least ``min_amplitude`` [m]."""
    return {"min_amplitude_mm": min_amplitude * 1e3, "speed_kmh": None if speed is None else speed * KMH,
            "what": f"lowest speed of sustained cycles of at least {min_amplitude * 1e3:g} mm: {what}",
            "why_missing": missing}


def _holds_below(item, speed):
    """True if the branch ``item`` has a stable cycle below ``speed`` [m/s]."""
    lowest = item.branch.lowest_stable_speed()
    return lowest is not None and lowest < speed


def _complete_by_brute_force(params, lower, speed, item, confirmation, say):
    """Brute force from a cycle that still hunts below the path's answer (``established_speed``).

    Returns
    -------
    speed : float
        Where that cycle dies out [m/s].
    confirmation : dict
        With ``completed_by_brute_force``: where it started, its bracket and why.

    Raises
    ------
    NotFound
        If the hunting does not die out down to half the start speed, or a run fails.
    """
    say(f"brute force from the cycle hunting at {lower.speed * KMH:.2f} km/h")
    result = _confirming(brute_force, params, lower.speed, 1 / KMH, 0.1 / KMH, 30.0, 1.0, 0.9, None, None, lower)
    if result.speed is None:
        raise NotFound(f"a cycle hunts at {lower.speed * KMH:.2f} km/h, below the path's lowest stable cycle at "
                       f"{speed * KMH:.2f} km/h, and still down to {result.bracket[0] * KMH:.1f} km/h: the lowest "
                       "speed of a stable cycle is not established")
    confirmation["completed_by_brute_force"] = {
        "from_kmh": lower.speed * KMH, "bracket_kmh": [b * KMH for b in result.bracket], "runs": len(result.runs),
        "why": f"a cycle still hunts {CONFIRM_MARGIN * KMH:g} km/h below the path's {speed * KMH:.2f} km/h "
               f"and its branch gives no lower stable cycle ({item.label}: {item.branch.message})"}
    return result.speed, confirmation


def _lowest_stable(diagram):
    """Where the lowest stable cycle of the diagram is.

    Returns
    -------
    item : DiagramBranch
    orbit : Orbit
        The fold that ends the stable cycles, or, where the branch stopped
        (or turned) without one, the lowest stable orbit itself.
    start : Orbit
        The stable orbit next to it, where the confirming runs start.
    at_fold : bool

    Raises
    ------
    NotFound
        If no branch holds a stable cycle.
    """
    speed = diagram.nonlinear_critical_speed
    n = generated(diagram.vehicle).N_COORDINATES  # orbits compared by their coordinates q
    if speed is None:
        endings = "; ".join(f"{b.label}: {b.branch.message}" for b in diagram.branches)
        raise NotFound(f"no stable limit cycle on the branches followed ({endings})")
    for item in diagram.branches:
        for fold in item.branch.folds:
            if fold.bounds_stable and fold.orbit.speed == speed:
                distance = [np.linalg.norm(o.state[:n] - fold.orbit.state[:n]) for o in item.branch.orbits]
                nearest = (item.branch.orbits[k] for k in np.argsort(distance))
                start = next((o for o in nearest if o.stable), fold.orbit)  # the nearest stable orbit
                return item, fold.orbit, start, True
    item = next(b for b in diagram.branches if b.branch.lowest_stable_speed() == speed)
    orbit = next(o for o in item.branch.orbits if o.stable and o.speed == speed)
    return item, orbit, orbit, False


def _confirm(params, item, orbit, start, at_fold):
    """Runs CONFIRM_MARGIN above (must hunt) and below (should die out) the lowest stable cycle.

    Both start from the stable cycle ``start`` (the one below from the end of the one above).

    Returns
    -------
    above, below : HuntingRun

    Raises
    ------
    NotFound
        If the run above does not hunt.
    """
    state = dict(zip(sidecar(params.vehicle)["states"], map(float, start.state)))
    speed = orbit.speed
    where = (f"the fold at {speed * KMH:.2f} km/h on {item.label}" if at_fold else
             f"the lowest stable cycle on {item.label}, at {speed * KMH:.2f} km/h (not a fold: "
             f"{item.branch.message})")
    above = _confirming(hunting_run, params, speed + CONFIRM_MARGIN, state, start.amplitude)
    if not above.hunting:
        raise NotFound(f"a run from {where} does not hunt {CONFIRM_MARGIN * KMH:g} km/h above it (amplitude "
                       f"{start.amplitude * 1e3:.2f} -> {above.amplitude * 1e3:.2f} mm): the path's answer is not "
                       "confirmed, the lowest speed of a stable cycle is not established")
    below = _confirming(hunting_run, params, speed - CONFIRM_MARGIN, above.state, above.amplitude)
    return above, below


def _confirming(function, *args):
    """``function(*args)``, a confirming run; NotFound if a run fails."""
    try:
        return function(*args)
    except RunFailed as exc:
        raise NotFound(f"a confirming run failed ({exc}): the path's fold is not confirmed") from None


def _numerical(function, *args, **kwargs):
    """``function(*args, **kwargs)``, a time-domain search; NotFound (a numerical failure) if a run fails."""
    try:
        return function(*args, **kwargs)
    except RunFailed as exc:
        raise NotFound(str(exc)) from None


def _run_dict(run):
    return {"speed_kmh": run.speed * KMH, "amplitude_mm": run.amplitude * 1e3, "hunting": run.hunting}


def zero_rate_limit(rates, speeds):
    """The collapse speed at zero rate [m/s], fitting v = v0 - c a^(2/3).

    The delay of a slow passage through a fold of cycles grows as the 2/3
    power of the rate (the saddle-node scaling); least squares over all rates.
    """
    a = np.asarray(rates, dtype=float) ** (2 / 3)
    design = np.column_stack([np.ones_like(a), -a])
    v0, _ = np.linalg.lstsq(design, np.asarray(speeds, dtype=float), rcond=None)[0]
    return float(v0)


def smoothing_study(params, widths, vmin=None, vmax=None, progress=None):
    """The nonlinear critical speed by path-following for several flange smoothing widths.

    Each width's answer is confirmed as ``nonlinear_critical_speed`` confirms
    it (``established_speed``).

    Returns
    -------
    list of dict
        ``width_m``, ``nonlinear_critical_speed_kmh`` (None if not
        established, with the reason in ``not_established``) and the
        ``folds`` of each width.
    """
    exact = params.with_values(flange_smoothing=0.0)
    rows = []
    for width in widths:
        if progress:
            progress(f"flange smoothing {width * 1e3:g} mm")
        diagram = hopf_diagram(path_parameters(exact, width), vmin, vmax, max_points=BRANCH_POINTS,
                               stop_at_fold=True)
        try:
            speed, reason = established_speed(exact, diagram, progress or (lambda text: None))[0], None
        except NotFound as exc:
            speed, reason = None, str(exc)
        rows.append({"width_m": width, "nonlinear_critical_speed_kmh": None if speed is None else speed * KMH,
                     "not_established": reason, "folds": diagram.to_dict()["folds"]})
    return rows
