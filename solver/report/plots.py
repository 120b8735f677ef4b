"""Figures: the root locus of the linear model, time responses (paper Figs. 3-8), the Hopf diagram (Fig. 9)."""

import io

import numpy as np
from matplotlib.figure import Figure

from railsim.layout import DEFAULT_VEHICLE, bodies
from railsim.units import KMH


def subplots(nrows=1, ncols=1, figsize=None, constrained_layout=True, **kwargs):
    """A figure and its axes by matplotlib's object API: no pyplot, no backend chosen.

    The figure is no pyplot window: it is saved with ``savefig`` and shown
    by a notebook as its value.
    """
    fig = Figure(figsize=figsize, layout="constrained" if constrained_layout else None)
    return fig, fig.subplots(nrows, ncols, **kwargs)


def root_locus_figure(speeds, eigenvalues, dominant_body, critical=None, title="", vehicle=DEFAULT_VEHICLE):
    """Frequency and real part of every eigenvalue against speed.

    Parameters
    ----------
    speeds : ndarray, shape (s,)
        [m/s].
    eigenvalues : ndarray of complex, shape (s, 2n)
    dominant_body : ndarray of int, shape (s, 2n)
        Index into ``list(bodies(vehicle))``; sets each point's colour.
    critical : CriticalSpeed, optional
        Marked by a vertical line when found.
    vehicle : str
        The vehicle whose bodies the indices name.

    Returns
    -------
    matplotlib.figure.Figure
    """
    kinds = [name.split()[0] for name in bodies(vehicle)]  # carbody, bogie, wheelset
    kind_names = list(dict.fromkeys(kinds))
    kind_of = np.array([kind_names.index(k) for k in kinds])[dominant_body]
    fig, (ax_f, ax_r) = subplots(2, 1, sharex=True, figsize=(8, 7), constrained_layout=True)
    upper = eigenvalues.imag >= 0  # one of each complex pair
    kmh = np.broadcast_to(speeds[:, None] * KMH, eigenvalues.shape)
    for b, name in enumerate(kind_names):
        mask = (kind_of == b) & upper
        ax_f.scatter(kmh[mask], eigenvalues.imag[mask] / (2 * np.pi), s=4, color=f"C{b}", label=name)
        ax_r.scatter(kmh[mask], eigenvalues.real[mask], s=4, color=f"C{b}")
    ax_r.axhline(0, color="k", lw=0.8)
    if critical is not None and critical.found:
        for ax in (ax_f, ax_r):
            ax.axvline(critical.speed_kmh, color="crimson", ls="--", lw=1)
        ax_r.annotate(f"linear critical speed {critical.speed_kmh:.1f} km/h\n"
                      f"{critical.mode.frequency_hz:.2f} Hz", (critical.speed_kmh, 0),
                      xytext=(8, 12), textcoords="offset points", color="crimson")
    # Show the least damped modes; the heavily damped wheelset modes would flatten the plot.
    least_damped = np.sort(eigenvalues.real, axis=1)[:, -12:]
    ax_r.set_ylim(min(least_damped.min() * 1.1, -1.0), max(1.0, eigenvalues.real.max() * 1.2))
    ax_f.set_ylabel("frequency [Hz]")
    ax_r.set_ylabel("real part [1/s]")
    ax_r.set_xlabel("speed [km/h]")
    ax_f.legend(title="body with most of the energy", markerscale=3, fontsize=8, loc="upper left")
    ax_f.set_title(title or "Root locus of the linear model")
    return fig


def response_figure(result, title=""):
    """Lateral displacement, yaw and roll of every body against time (paper Figs. 3-5).

    Parameters
    ----------
    result : SimulationResult

    Returns
    -------
    matplotlib.figure.Figure
    """
    owned = bodies(result.params.vehicle)  # body -> its coordinates, e.g. ("y_b1", "psi_b1", "phi_b1")
    panels = [(label, [(k, body, name) for k, (body, names) in enumerate(owned.items())
                       for name in names if name.split("_")[0] == kind])
              for label, kind in (("lateral displacement [mm]", "y"), ("yaw [mrad]", "psi"), ("roll [mrad]", "phi"))]
    panels = [panel for panel in panels if panel[1]]  # a vehicle without roll has no roll panel
    fig, axes = subplots(len(panels), 1, sharex=True, figsize=(9, 3 * len(panels)), constrained_layout=True,
                         squeeze=False)
    axes = axes[:, 0]
    for ax, (label, lines) in zip(axes, panels):
        for k, body, name in lines:
            ax.plot(result.time, 1e3 * result[name], lw=1.0 if k else 1.6, color=f"C{k}", label=body)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend(ncol=4, fontsize=8, loc="upper right")
    axes[-1].set_xlabel("time [s]")
    speed = result.speed[0] * KMH
    axes[0].set_title(title or f"Time response at {speed:.1f} km/h ({result.message})")
    return fig


def wheelset_figure(results, title=""):
    """Wheelset 1's lateral displacement against time at several speeds (paper Figs. 6-8).

    Parameters
    ----------
    results : list of SimulationResult

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = subplots(len(results), 1, sharex=True, figsize=(9, 2.4 * len(results)),
                             constrained_layout=True, squeeze=False)
    for ax, result in zip(axes[:, 0], results):
        ax.plot(result.time, 1e3 * result["y_1"], lw=1.0)
        ax.set_ylabel("y_1 [mm]")
        ax.set_title(f"{result.speed[0] * KMH:.1f} km/h: {result.message}", fontsize=10)
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time [s]")
    if title:
        fig.suptitle(title)
    return fig


def hopf_figure(diagram, flange_clearance=None, ramps=(), title="", nonlinear_critical_speed=None):
    """Limit-cycle amplitude against speed in the style of the paper's Fig. 9.

    Stable cycles solid, unstable dashed, one colour per branch; folds as
    crosses; brute-force runs as dots (filled: still hunting); the linear and
    nonlinear critical speeds as vertical lines. Ramp runs, if given, as thin
    envelope curves.

    Parameters
    ----------
    diagram : HopfDiagram
    flange_clearance : float, optional
        delta_fl [m], drawn as a horizontal line.
    ramps : sequence of TimeDomainResult
        Ramp runs (envelope against speed).
    nonlinear_critical_speed : float, optional
        [m/s] drawn as the nonlinear critical speed (the path's answer confirmed in the time
        domain, ``critical.established_speed``) instead of the diagram's lowest stable orbit.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = subplots(figsize=(9, 5.5), constrained_layout=True)
    for k, item in enumerate(diagram.branches):
        orbits = item.branch.orbits
        if not orbits:
            continue
        speed = np.array([o.speed for o in orbits]) * KMH
        amplitude = np.array([o.amplitude for o in orbits]) * 1e3
        stable = np.array([o.stable for o in orbits])
        colour = f"C{k}"
        for flag, style in ((True, "-"), (False, "--")):
            # A segment joins orbits i, i+1 drawn in the style of orbit i+1.
            masked = np.where(np.append(stable[1:] == flag, False) | (stable == flag), amplitude, np.nan)
            ax.plot(speed, masked, style, color=colour, lw=1.6 if flag else 1.0,
                    label=f"{item.label}: {'stable' if flag else 'unstable'}")
        for fold in item.branch.folds:
            ax.plot(fold.orbit.speed * KMH, fold.orbit.amplitude * 1e3, "x", color=colour, ms=8, mew=1.5)
    if diagram.brute is not None:
        runs = diagram.brute.runs
        hunting = np.array([r.hunting for r in runs])
        speed = np.array([r.speed for r in runs]) * KMH
        amplitude = np.array([r.amplitude for r in runs]) * 1e3
        ax.plot(speed[hunting], amplitude[hunting], "o", color="k", ms=4, label="brute force: hunting")
        ax.plot(speed[~hunting], amplitude[~hunting], "o", mfc="none", color="k", ms=4,
                label="brute force: dying out")
    for run in ramps:
        ax.plot(run.speed_history * KMH, run.envelope * 1e3, lw=0.6, alpha=0.7,
                label=f"ramp {run.rate:g} m/s$^2$")
    ax.axvline(diagram.linear_critical_speed * KMH, color="0.3", ls=":",
               label=f"linear critical speed {diagram.linear_critical_speed * KMH:.1f} km/h")
    nonlinear = nonlinear_critical_speed or diagram.nonlinear_critical_speed
    if nonlinear is not None:
        ax.axvline(nonlinear * KMH, color="C3", ls="-.", label=f"nonlinear critical speed {nonlinear * KMH:.1f} km/h")
    if flange_clearance is not None:
        ax.axhline(flange_clearance * 1e3, color="0.6", lw=0.8, label="flange clearance")
    speeds = [o.speed for b in diagram.branches for o in b.branch.orbits]
    speeds += [r.speed for r in diagram.brute.runs] if diagram.brute is not None else []
    low = min(speeds + [diagram.linear_critical_speed]) * KMH
    high = max(speeds + [diagram.linear_critical_speed]) * KMH
    ax.set_xlim(low - 0.05 * (high - low), high + 0.05 * (high - low))
    ax.set_ylim(bottom=0)
    ax.set_xlabel("speed [km/h]")
    ax.set_ylabel("largest wheelset lateral amplitude [mm]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="lower right", ncol=2)
    ax.set_title(title or f"Limit cycles (flange smoothing {diagram.smoothing * 1e3:g} mm; crosses: folds)",
                 fontsize=10)
    return fig


def comfort_figure(runs, floor, title=""):
    """Fig. 15: carbody floor lateral acceleration over bogie 1 for each damper law, and the figures.

    Parameters
    ----------
    runs : dict of str to (SimulationResult, dict)
        Damper law -> its run and ``railsim.ride.response.assess`` result.
    floor : FloorPoints

    Returns
    -------
    matplotlib.figure.Figure
    """
    from railsim.ride.response import carbody_floor_acceleration

    fig, (ax_t, ax_b) = subplots(2, 1, figsize=(9, 7), constrained_layout=True,
                                     gridspec_kw={"height_ratios": [3, 2]})
    x = floor.positions["over bogie 1"]
    for k, (name, (result, _)) in enumerate(runs.items()):
        ax_t.plot(result.time, carbody_floor_acceleration(result, floor.depth, x), lw=0.8, color=f"C{k}",
                  label=name, alpha=0.85)
    ax_t.axhline(2.5, color="C3", lw=0.8, ls="--", label="UIC 518 limit 2.5 m/s$^2$")
    ax_t.axhline(-2.5, color="C3", lw=0.8, ls="--")
    ax_t.set_xlabel("time [s]")
    ax_t.set_ylabel("lateral acceleration [m/s$^2$]")
    ax_t.set_title("carbody floor over bogie 1", fontsize=10)
    ax_t.grid(alpha=0.3)
    ax_t.legend(fontsize=8, loc="upper right")
    figures = (("peak_lateral_acc", "peak"), ("rms_lateral_acc", "RMS"), ("wd_rms_p95", "Wd 5 s RMS, p95"))
    width = 0.8 / len(runs)
    for k, (name, (_, assessment)) in enumerate(runs.items()):
        values = [assessment[key] for key, _ in figures]
        bars = ax_b.bar(np.arange(len(figures)) + (k - (len(runs) - 1) / 2) * width, values, width,
                        color=f"C{k}", label=name)
        ax_b.bar_label(bars, fmt="%.3f", fontsize=7)
    ax_b.set_xticks(np.arange(len(figures)), [label for _, label in figures])
    ax_b.set_ylabel("worst floor point [m/s$^2$]")
    ax_b.grid(alpha=0.3, axis="y")
    ax_b.legend(fontsize=8)
    if title:
        fig.suptitle(title, fontsize=11)
    return fig


def save_figure(fig, path):
    """Write a figure by its suffix (.png, .pdf, .svg), whole or not at all."""
    from railsim.output import atomic_write, check_output_path

    path = check_output_path(path, (".png", ".pdf", ".svg"))
    buffer = io.BytesIO()
    fig.savefig(buffer, format=path.suffix[1:].lower(), dpi=130)
    atomic_write(path, lambda handle: handle.write(buffer.getvalue()))
    return path


def curve_figure(x, curves, x_label, y_label, title, log_x=False):
    """One or more curves y(x) (None for a missing point); returns a Figure."""
    fig, ax = subplots(figsize=(7, 4.5), constrained_layout=True)
    for k, (label, values) in enumerate(curves.items()):
        points = [(a, b) for a, b in zip(x, values) if b is not None]
        ax.plot(*zip(*points), "o-", color=f"C{k}", label=label)
    if log_x:
        ax.set_xscale("symlog", linthresh=min(a for a in x if a > 0))
    ax.set_xlabel(x_label)
    ax.set_ylabel(y_label)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend()
    return fig


def curving_figure(points, axis, path):
    """Each wheelset's lateral displacement, angle of attack, Y/Q, larger wheel load, lateral force on
    the track and larger wear number against the swept radius or speed (``railsim.curving.steady``
    results, ``axis`` "radius" or "speed"); written to ``path``."""
    x = [abs(p.radius) if axis == "radius" else p.speed * KMH for p in points]
    panels = (("lateral displacement [mm]", lambda p: p.lateral * 1e3),
              ("angle of attack [mrad]", lambda p: p.attack_angle * 1e3),
              ("Y/Q, the larger wheel", lambda p: p.y_over_q.max(axis=1)),
              ("wheel load Q, the larger wheel [kN]", lambda p: p.wheel_loads.max(axis=1) / 1e3),
              ("lateral force on the track, sum Y [kN]", lambda p: p.sum_y / 1e3),
              ("T gamma, the larger wheel [N]", lambda p: p.t_gamma.max(axis=1)))
    fig, axes = subplots(3, 2, figsize=(10, 10))
    for ax, (label, value) in zip(axes.flat, panels):
        values = np.array([value(p) for p in points])
        for i in range(values.shape[1]):
            ax.plot(x, values[:, i], "o-", ms=3, color=f"C{i}", label=f"wheelset {i + 1}")
        ax.set_xlabel("radius [m]" if axis == "radius" else "speed [km/h]")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes.flat[0].legend()
    first = points[0]
    fig.suptitle(f"steady curving, cant {first.cant * 1e3:g} mm"
                 + (f", {first.speed * KMH:g} km/h" if axis == "radius" else f", R = {first.radius:g} m"))
    return save_figure(fig, path)


def wheel_rail_figure(result, title=""):
    """The wheel-rail forces of a time response against the distance travelled (and the time, on
    the top axis): Y and Q of the
    leading wheelset's wheels, each wheelset's larger Y/Q, sum Y and larger T gamma, and the designed
    track's curvature under the leading wheelset where there is one (``SimulationResult.wheel_rail``).

    Returns
    -------
    matplotlib.figure.Figure
    """
    s, signals = result.distance, result.wheel_rail
    n_w = signals["Y_left"].shape[1]
    fig, axes = subplots(5, 1, sharex=True, figsize=(9, 12))
    for side, style in (("left", "-"), ("right", "--")):
        axes[0].plot(s, signals[f"Y_{side}"][:, 0] / 1e3, style, color="C0", label=f"{side} wheel")
        axes[1].plot(s, signals[f"Q_{side}"][:, 0] / 1e3, style, color="C0", label=f"{side} wheel")
    for i in range(n_w):
        label = f"wheelset {i + 1}"
        axes[2].plot(s, np.maximum(signals["YQ_left"][:, i], signals["YQ_right"][:, i]), color=f"C{i}", label=label)
        axes[3].plot(s, signals["sumY"][:, i] / 1e3, color=f"C{i}", label=label)
        axes[4].plot(s, np.maximum(signals["Tgamma_left"][:, i], signals["Tgamma_right"][:, i]), color=f"C{i}",
                     label=label)
    for ax, label in zip(axes, ("Y, wheelset 1 [kN] (outward)", "Q, wheelset 1 [kN]", "Y/Q, the larger wheel",
                                "sum Y [kN] (to the left)", "T gamma, the larger wheel [N]")):
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    axes[2].legend(ncol=4, fontsize=8)
    try:
        kappa = result["kappa_1"]
    except KeyError:
        kappa = None
    if kappa is not None:
        twin = axes[0].twinx()
        twin.plot(s, kappa * 1e3, color="0.6", lw=0.8)
        twin.set_ylabel("curvature at wheelset 1 [1/km]", color="0.4")
    axes[-1].set_xlabel("distance travelled [m]")
    time = result.time  # the time on the top axis (the distance grows with it: the speed stays > 0)
    axes[0].secondary_xaxis("top", functions=(lambda x: np.interp(x, s, time), lambda t: np.interp(t, time, s)))
    axes[0].set_title(f"{title or f'Wheel-rail forces at {result.speed[0] * KMH:.1f} km/h ({result.message})'}"
                      "\n(top axis: time [s])")
    return fig
