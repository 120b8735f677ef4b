"""The ``railsim`` command line. Speeds are given in km/h; outputs give km/h and m/s."""

import json
import sys

import click
import numpy as np

from railsim.cli.common import (RailsimGroup, SimulationFailed, build_track, load_params, parameter_options,
                                parse_assignment, speed_ms, track_options)
from railsim.cli.contact import vehicle_options, vehicle_parameters
from railsim.errors import RailsimInputError
from railsim.layout import coordinates
from railsim.units import KMH


@click.group(cls=RailsimGroup, context_settings={"help_option_names": ["-h", "--help"]})
def cli():
    """railsim: lateral dynamics, stability and ride comfort of railway vehicles (`railsim models` lists them)."""


@cli.command()
@click.option("--json", "as_json", is_flag=True, help="Print JSON.")
def models(as_json):
    """List the vehicle models: their coordinates, inputs and parameter sets (the built-in ones, then those
    installed packages register)."""
    from railsim.layout import check_vehicle, sidecar, summary, vehicles
    from railsim.parameters import load_parameter_set
    from railsim.vehicle_files import entry_point_vehicles

    for name in entry_point_vehicles():  # the packages' vehicles, generated on first use
        check_vehicle(name)

    def form(name, needs):
        info = summary(name)  # a user's form on contact tables is derived on its first run, not here
        return {"vehicle": name, "title": info["title"], "when": [f"{p} > 0" for p in needs],
                "internal_coordinates": info["internal"]}

    found = [{key: sidecar(name)[key] for key in ("vehicle", "title", "coordinates", "parameter_sets")}
             | {"inputs": [entry["name"] for entry in sidecar(name)["inputs"]], "bodies": list(sidecar(name)["bodies"]),
                "forms": [form(f, needs) for f, needs in sidecar(name)["variants"].items()],
                "own_set_title": load_parameter_set(vehicle=name).title}
             for name in vehicles()]
    if as_json:
        click.echo(json.dumps(found, indent=2))
        return
    for entry in found:
        click.echo(f"{entry['vehicle']}: {entry['title']}")
        click.echo(f"  {len(entry['coordinates'])} coordinates: {', '.join(entry['coordinates'])}")
        click.echo(f"  bodies: {', '.join(entry['bodies'])}; inputs: {', '.join(entry['inputs'])}")
        click.echo(f"  parameter sets: {', '.join(entry['parameter_sets'])}; its own: {entry['own_set_title']}")
        for f in entry["forms"]:
            internal = f"; internal coordinates {', '.join(f['internal_coordinates'])}" if f["internal_coordinates"] else ""
            click.echo(f"  with {' and '.join(f['when'])}: {f['vehicle']}, {f['title']}{internal}")


@cli.command()
@parameter_options
def params(params_file, assignments):
    """Print the parameter set with units and sources."""
    ps = load_params(params_file, assignments, any_vehicle=True)
    from railsim.model.parameters import SPEED_RANGE

    from railsim.layout import sidecar
    from railsim.parameters import plausible_range

    info_of = sidecar(ps.vehicle)
    meta = info_of["parameters"]
    click.echo(f"parameter set: {ps.name}  {ps.title}")
    click.echo(f"vehicle: {ps.vehicle}  {info_of['title']}")
    click.echo(f"source: {ps.source}\n")
    click.echo(f"{'name':<22} {'value':>14}  {'unit':<8} {'plausible range':<16} {'where from':<40} description")
    for name, info in meta.items():
        if name not in ps.values:
            continue
        origin = ps.sources.get(name, "default" if name in info_of["defaults"] else "")
        if name in info_of["defaults"] and name not in ps.given:
            rule = info_of["defaults"][name]
            origin = f"default: {' * '.join(rule)}" if isinstance(rule, list) else "default"
        used = "" if info["index"] is not None else " [not used by the equations]"
        click.echo(f"{name:<22} {ps.values[name]:>14.6g}  {info['unit']:<8} {plausible_range(name, ps.vehicle):<16} "
                   f"{origin[:40]:<40} {info['description']}{used}")
    low, high = SPEED_RANGE
    click.echo(f"\nspeeds (--speed, --vmin, --vmax, ...): {low * KMH:g} to {high * KMH:g} km/h; "
               "a value outside a plausible range is refused")


@cli.command()
@click.option("--speed", type=float, required=True, help="Speed [km/h].")
@click.option("--out", "out_file", required=True, help="Output file, .npz or .mat (MATLAB).")
@vehicle_options
def linearize(speed, out_file, params_file, assignments, contact):
    """Write M, C, K, B, A and the coordinate and state names of the linear model at a speed."""
    from railsim.linear.matrices import linearize as linearize_at
    from railsim.output import check_output_path, write_arrays

    path = check_output_path(out_file, (".npz", ".mat"))
    ps = vehicle_parameters(params_file, assignments, contact)
    system = linearize_at(ps, speed_ms(speed))
    arrays = {"M": system.mass, "C": system.damping, "K": system.stiffness, "B": system.input,
              "A": system.state, "dofs": np.array(system.dofs), "inputs": np.array(system.inputs),
              "states": np.array(system.states),
              "speed_ms": np.array(system.speed),
              **{key: np.array(str(value)) for key, value in ps.provenance().items()}}
    write_arrays(path, arrays)
    click.echo(f"wrote {path}: M, C, K, B, A at {speed:g} km/h ({system.speed:.3f} m/s), "
               f"{len(system.dofs)} coordinates")


@cli.command()
@click.option("--speed", type=float, required=True, help="Speed [km/h].")
@click.option("--json", "as_json", is_flag=True, help="Print JSON.")
@vehicle_options
def eig(speed, as_json, params_file, assignments, contact):
    """Print the modes of the linear model at a speed, least damped first."""
    from railsim.linear.stability import modes

    ps = vehicle_parameters(params_file, assignments, contact)
    v = speed_ms(speed)
    found = modes(ps, v)
    if as_json:
        click.echo(json.dumps({"speed_kmh": speed, "speed_ms": v, **ps.provenance(),
                               "modes": [m.to_dict() for m in found]}, indent=2))
        return
    click.echo(f"modes at {speed:g} km/h ({v:.3f} m/s), parameter set {ps.name}, vehicle {ps.vehicle}; "
               "one line per real eigenvalue or complex pair\n")
    click.echo(f"{'#':>3} {'real [1/s]':>12} {'imag [rad/s]':>13} {'freq [Hz]':>10} {'damping':>9}  dominant bodies")
    for k, m in enumerate(found, 1):
        flag = "  UNSTABLE" if m.eigenvalue.real > 0 else ""
        click.echo(f"{k:>3} {m.eigenvalue.real:>12.4f} {m.eigenvalue.imag:>13.4f} {m.frequency_hz:>10.4f} "
                   f"{m.damping_ratio:>9.4f}  {', '.join(m.dominant_bodies)}{flag}")


@cli.command("critical-speed")
@click.option("--linear", is_flag=True, help="The linear critical speed from the eigenvalues (the default).")
@click.option("--nonlinear", is_flag=True,
              help="The nonlinear critical speed: the lowest speed of a stable hunting cycle.")
@click.option("--method", type=click.Choice(["path", "brute", "ramp"]), default="path", show_default=True,
              help="--nonlinear: path-following of the limit cycles, brute-force speed steps, or a ramp.")
@click.option("--vmin", type=float, default=None,
              help="Lowest speed [km/h]. Default: 5 (linear), 0.5 x the linear critical speed (path).")
@click.option("--vmax", type=float, default=None,
              help="Highest speed [km/h]. Default: 600 (linear), 1.15 x the linear critical speed (path); "
                   "brute, ramp: the start speed (default 10 km/h above the highest Hopf point).")
@click.option("--smoothing", type=float, default=None,
              help="path: flange corner rounding [m] (default 1e-4) when the parameter set's is 0.")
@click.option("--rate", "rates", type=float, multiple=True,
              help="ramp: deceleration [m/s^2] (default 0.02); repeat for the rate dependence.")
@click.option("--step", type=float, default=1.0, show_default=True, help="brute: speed step [km/h].")
@click.option("--tolerance", type=float, default=0.1, show_default=True, help="brute: final bracket [km/h].")
@click.option("--min-amplitude", type=float, default=None, metavar="MM",
              help="--nonlinear: also the lowest speed of sustained cycles of at least this amplitude [mm] (on "
                   "real profiles the lowest stable cycle can be one of tenths of a millimetre).")
@click.option("--sum-y-criterion", is_flag=True,
              help="--nonlinear: also the lowest speed at which EN 14363's stability criterion on sum Y is exceeded "
                   "on an irregular straight track (time runs).")
@click.option("--json", "as_json", is_flag=True, help="Print JSON.")
@vehicle_options
def critical_speed(linear, nonlinear, method, vmin, vmax, smoothing, rates, step, tolerance, min_amplitude,
                   sum_y_criterion, as_json, contact, params_file, assignments):
    """Print the linear (default) or nonlinear critical speed; on real profiles with --contact.

    Every outcome without a critical speed (exit 3) prints, with --json, its document with found
    false and the reason."""
    from railsim.cli.common import in_cli_terms
    from railsim.cli.hopf import nonlinear_document, not_found, report_nonlinear_critical_speed
    from railsim.errors import NumericalError

    if linear and nonlinear:
        raise RailsimInputError("--linear and --nonlinear: give one of them (the linear critical speed is the "
                                "default)")
    if min_amplitude is not None and not nonlinear:
        raise RailsimInputError("--min-amplitude: the amplitude of sustained cycles is asked of --nonlinear")
    if sum_y_criterion and not nonlinear:
        raise RailsimInputError("--sum-y-criterion: the criterion's speed is reported beside --nonlinear")
    try:
        ps = vehicle_parameters(params_file, assignments, contact)
    except NumericalError as exc:  # contact tables not established
        document = nonlinear_document(method) if nonlinear else {"linear_critical_speed_kmh": None,
                                                                 "linear_critical_speed_ms": None}
        raise not_found(as_json, document, in_cli_terms(str(exc))) from None
    if nonlinear:
        report_nonlinear_critical_speed(ps, method, vmin, vmax, smoothing, rates, step, tolerance, as_json,
                                        min_amplitude, sum_y_criterion)
        return
    from railsim.linear.stability import linear_critical_speed

    vmin, vmax = 5.0 if vmin is None else vmin, 600.0 if vmax is None else vmax
    result = linear_critical_speed(ps, speed_ms(vmin, "--vmin"), speed_ms(vmax, "--vmax"))
    document = {**result.to_dict(), **ps.provenance()}
    if result.unstable_at_vmin:
        raise not_found(as_json, document, f"{result.outcome}; lower --vmin")
    if not result.found:  # stable in the whole range: the critical speed, if any, lies above it
        raise not_found(as_json, document, f"{result.outcome}; raise --vmax")
    if as_json:
        click.echo(json.dumps(document, indent=2))
        return
    click.echo(f"linear critical speed: {result.speed_kmh:.2f} km/h ({result.speed:.3f} m/s)")
    click.echo(f"hunting frequency: {result.mode.frequency_hz:.3f} Hz")
    click.echo(f"dominant bodies: {', '.join(result.mode.dominant_bodies)}")


@cli.command()
@click.option("--vmin", type=float, default=10.0, show_default=True, help="Lowest speed [km/h].")
@click.option("--vmax", type=float, default=400.0, show_default=True, help="Highest speed [km/h].")
@click.option("--points", type=click.IntRange(2, 5000), default=200, show_default=True,
              help="Number of speeds.")
@click.option("--out", "out_file", required=True, help="Figure file (.png, .pdf or .svg).")
@vehicle_options
def rootlocus(vmin, vmax, points, out_file, params_file, assignments, contact):
    """Plot the eigenvalues against speed (frequency and real part), the critical speed marked."""
    from railsim.output import check_output_path
    from railsim.report.plots import root_locus_figure, save_figure
    from railsim.linear.stability import linear_critical_speed, root_locus

    path = check_output_path(out_file, (".png", ".pdf", ".svg"))
    ps = vehicle_parameters(params_file, assignments, contact)
    low, high = speed_ms(vmin, "--vmin"), speed_ms(vmax, "--vmax")
    if not high > low:
        raise RailsimInputError(f"--vmin {vmin:g} --vmax {vmax:g}: expected vmax > vmin")
    speeds = np.linspace(low, high, points)
    eigenvalues, dominant = root_locus(ps, speeds)
    critical = linear_critical_speed(ps, low, high)
    fig = root_locus_figure(speeds, eigenvalues, dominant, critical,
                            title=f"Root locus, parameter set {ps.name}", vehicle=ps.vehicle)
    save_figure(fig, path)
    summary = critical.outcome
    click.echo(f"wrote {path}: {points} speeds from {vmin:g} to {vmax:g} km/h; {summary}")


@cli.command()
@click.option("--speed", type=float, required=True, help="Speed at the start [km/h].")
@click.option("--final-speed", type=float, default=None,
              help="Speed at the end [km/h]; the speed changes linearly in time. Default: constant.")
@click.option("--duration", type=float, required=True, help="Simulated time [s].")
@track_options
@click.option("--linear", is_flag=True, help="The linear model (no creep saturation, no flange).")
@click.option("--method", type=click.Choice(["auto", "dopri5", "dop853", "bdf", "rosenbrock", "rk4"]), default="auto",
              show_default=True,
              help="dopri5: explicit, adaptive; dop853: explicit, adaptive, order 8, for tight tolerances; "
                   "bdf: implicit multistep of order 1-5, adaptive, for stiff runs (low speeds); rosenbrock: "
                   "linearly implicit, adaptive, for stiff runs with a damper law; auto: bdf (rosenbrock with a "
                   "damper law) where dopri5's stability limit is below the step it needs, else dop853 at "
                   "rtol <= 1e-10, else dopri5; rk4: fixed steps inside its stability region.")
@click.option("--rtol", type=float, default=1e-6, show_default=True, help="Relative tolerance (adaptive methods).")
@click.option("--atol", type=float, default=1e-9, show_default=True, help="Absolute tolerance (adaptive methods).")
@click.option("--sample-rate", type=float, default=200.0, show_default=True, help="Output samples per second [Hz].")
@click.option("--initial", "initial", multiple=True, metavar="NAME=VALUE",
              help="Initial coordinate or velocity, e.g. y_1=0.005 [m]; repeatable.")
@click.option("--error-check/--no-error-check", default=True, show_default=True,
              help="Run again 10 x more accurately and refuse (exit 3) a result that differs by more "
                   "than 0.1 % of a coordinate's range.")
@click.option("--out", "out_file", help="Write the result: .csv, .npz or .mat.")
@click.option("--plot", "plot_file", help="Plot the response (Figs. 3-5): .png, .pdf or .svg.")
@click.option("--compare-speeds", help="Also run at these speeds [km/h], e.g. 200,215,230, and plot "
                                       "wheelset 1's lateral displacement at each (Figs. 6-8).")
@click.option("--compare-plot", "compare_file", help="Figure of the --compare-speeds runs (.png, .pdf, .svg).")
@click.option("--forces-plot", "forces_file",
              help="Figure of the wheel-rail forces (Y, Q, Y/Q, sum Y, T gamma) against distance (.png, .pdf, .svg).")
@click.option("--radius", type=float, default=None,
              help="A designed curve after a 50 m straight, left again onto 50 m: radius [m], negative to the "
                   "right (the vehicle's centre at its start at t = 0).")
@click.option("--cant", "cant_mm", type=float, default=None, help="The curve's cant [mm], 0 to 200, over 1500 mm.")
@click.option("--transition", type=float, default=None, help="Each clothoid transition's length [m].")
@click.option("--curve-length", type=float, default=None, help="The circular arc's length [m].")
@click.option("--geometry", "geometry_file", metavar="FILE",
              help="The designed track as CSV, s_m,curvature_1pm,cant_mm (linear between rows; instead of --radius).")
@click.option("--safety", "safety_table", is_flag=True,
              help="After the run, print its running-safety evaluation (EN 14363's processing; `railsim safety`).")
@vehicle_options
def simulate(speed, final_speed, duration, track, linear, method, rtol, atol, sample_rate, initial, error_check,
             out_file, plot_file, compare_speeds, compare_file, forces_file, radius, cant_mm, transition, curve_length,
             geometry_file, safety_table, params_file, assignments, contact):
    """Integrate the nonlinear (or linear) model over a track, straight or through a designed curve."""
    from dataclasses import replace

    from railsim.cli.curve_options import parse_curve_options
    from railsim.inputs.geometry import DesignedTrack
    from railsim.output import check_output_path, write_together
    from railsim.report.plots import response_figure, save_figure, wheel_rail_figure, wheelset_figure
    from railsim.time.results import EXPORT_BYTES_PER_SAMPLE, PLOT_BYTES_PER_SAMPLE, SUFFIXES
    from railsim.time.simulate import (SimulationOptions, check_error_checkable, check_memory, check_runnable,
                                       failure_advice, result_bytes_per_sample)
    from railsim.time.simulate import simulate as run
    if out_file:
        check_output_path(out_file, SUFFIXES)
    for figure in (plot_file, compare_file, forces_file):
        if figure:
            check_output_path(figure, (".png", ".pdf", ".svg"))
    _distinct_outputs({"--out": out_file, "--plot": plot_file, "--compare-plot": compare_file,
                       "--forces-plot": forces_file})
    geometry = parse_curve_options(radius, cant_mm, transition, curve_length)
    if geometry_file is not None:
        if geometry is not None:
            raise RailsimInputError("--geometry and --radius both give the designed track: give one of them")
        geometry = DesignedTrack.from_csv(geometry_file)
    if bool(compare_speeds) != bool(compare_file):
        raise RailsimInputError("--compare-speeds and --compare-plot go together: give both or neither")
    compare = []
    if compare_speeds:
        try:
            compare = [float(text) for text in compare_speeds.split(",")]
        except ValueError:
            raise RailsimInputError(f"--compare-speeds '{compare_speeds}': expected speeds in km/h "
                                    "separated by commas, e.g. 200,215,230") from None
        for kmh in compare:
            speed_ms(kmh, "--compare-speeds")
    ps = vehicle_parameters(params_file, assignments, contact)
    v0 = speed_ms(speed)
    v1 = v0 if final_speed is None else speed_ms(final_speed, "--final-speed")
    if not (np.isfinite(duration) and duration > 0):
        raise RailsimInputError(f"--duration {duration:g}: expected a time in seconds greater than 0")
    options = SimulationOptions(
        speed=v0, duration=duration, acceleration=(v1 - v0) / duration, linear=linear, method=method,
        rtol=rtol, atol=atol, sample_rate=sample_rate,
        initial=dict(parse_assignment(a, "--initial") for a in initial))
    track = build_track(**track)
    if safety_table and options.distance() < 2.0:
        raise RailsimInputError(f"--safety: the run covers {options.distance():.3g} m; the evaluation's 2 m sliding "
                                "mean needs at least 2 m (a longer --duration)")
    check_runnable(ps, options)
    if error_check:
        check_error_checkable(options)
    held = 1 + len(compare) + (1 if error_check else 0)  # results in memory at once
    check_memory(options.sample_count(), result_bytes_per_sample(held)
                 + (EXPORT_BYTES_PER_SAMPLE if out_file else 0) + (PLOT_BYTES_PER_SAMPLE if plot_file else 0),
                 f"--duration {duration:g} at --sample-rate {sample_rate:g}")
    compare_options = [replace(options, speed=speed_ms(kmh), acceleration=0.0) for kmh in compare]
    for each in [options, *compare_options]:
        track.check_run_length(each.distance())
    model = "linear" if linear else "nonlinear"
    with click.progressbar(length=int(round(duration * 1000)), label="simulating", file=sys.stderr,
                           show_eta=True, hidden=not sys.stderr.isatty()) as bar:
        state = {"done": 0}

        def progress(t_done, t_total):
            step = int(round(t_done * 1000)) - state["done"]
            state["done"] += step
            bar.update(step)

        result = run(ps, options, track, progress, geometry=geometry)
    if not result.success:
        raise SimulationFailed(f"{result.message} ({model} model at {speed:g} km/h); no output written. "
                               f"{failure_advice(result)}")
    result = _established(result, ps, options, track, error_check, f"{speed:g} km/h", geometry)
    runs = [run(ps, each, track, geometry=geometry) for each in compare_options]  # a diverged one is reported
    runs = [_established(other, ps, each, track, error_check, f"{kmh:g} km/h", geometry) if other.success
            else other for kmh, each, other in zip(compare, compare_options, runs)]
    y1 = result["y_1"]
    click.echo(f"{result.message}: {duration:g} s at {speed:g}"
               f"{'' if final_speed is None else f' to {final_speed:g}'} km/h, "
               f"{model} model, {result.options['method_used']}, {result.n_steps} steps")
    if result.options["method_choice"]:
        click.echo(result.options["method_choice"])
    if result.fixed_step:
        click.echo(f"rk4: {result.fixed_step['description']}")
    carbody = (f"; carbody lateral acceleration RMS = {np.sqrt(np.mean(result['y_c_dd'] ** 2)):.4f} m/s^2"
               if "y_c" in coordinates(ps.vehicle) else "")
    click.echo(f"wheelset 1 lateral: max |y_1| = {1e3 * np.abs(y1).max():.3f} mm{carbody}")
    click.echo(_wheel_rail_line(result.wheel_rail))
    if result.error_check:
        click.echo(f"error estimate: {_error_line(result.error_check)}")
    if safety_table:
        from railsim.acceptance import safety

        click.echo(safety(result).table())
    for kmh, other in zip(compare, runs):
        click.echo(f"  {kmh:g} km/h: {other.message}; max |y_1| over the last second "
                   f"{1e3 * np.abs(other['y_1'][-int(sample_rate):]).max():.3f} mm")
    jobs = []
    if out_file:
        jobs.append((out_file, result.save))
    if plot_file:
        jobs.append((plot_file, lambda path: save_figure(response_figure(result), path)))
    if compare:
        jobs.append((compare_file, lambda path: save_figure(wheelset_figure(runs), path)))
    if forces_file:
        jobs.append((forces_file, lambda path: save_figure(wheel_rail_figure(result), path)))
    for path in write_together(jobs):
        click.echo(f"wrote {path}")


def _distinct_outputs(outputs):
    """Refuse two options that name the same output file (the second would replace the first)."""
    from pathlib import Path

    seen = {}
    for option, name in outputs.items():
        if name:
            path = Path(name).resolve()
            if path in seen:
                raise RailsimInputError(f"{seen[path]} and {option} both name '{name}': give each output "
                                        "its own file")
            seen[path] = option


def _wheel_rail_line(signals):
    """One line: the largest Y/Q and |sum Y| of the run, where, and the range of the wheel loads."""
    yq = np.maximum(signals["YQ_left"], signals["YQ_right"])
    wheelset = int(np.argmax(yq.max(axis=0)))
    side = "left" if signals["YQ_left"][:, wheelset].max() >= signals["YQ_right"][:, wheelset].max() else "right"
    shift = np.abs(signals["sumY"]).max(axis=0)
    loads = np.concatenate([signals["Q_left"], signals["Q_right"]], axis=1)
    return (f"wheel-rail: max Y/Q = {yq.max():.3f} (wheelset {wheelset + 1}, {side} wheel), max |sum Y| = "
            f"{shift.max() / 1e3:.2f} kN (wheelset {int(np.argmax(shift)) + 1}), Q {loads.min() / 1e3:.1f} to "
            f"{loads.max() / 1e3:.1f} kN")


def _established(result, ps, options, track, error_check, where, geometry=None):
    """A successful result with its error estimate; SimulationFailed if the estimate shows that
    the tolerances do not establish it."""
    from dataclasses import replace

    from railsim.time.simulate import check_error

    if not error_check:
        return result
    check = check_error(ps, options, result, track, geometry=geometry)
    if not check.established:
        hint = ("use --method dopri5, whose error control adapts the step" if options.method == "rk4" else
                f"tighten --rtol and --atol (e.g. --rtol {max(options.rtol / 1e4, 1e-13):.0e} "
                f"--atol {max(options.atol / 1e4, 1e-16):.0e})")
        raise SimulationFailed(f"result at {where} not established: {check.describe()}, more than "
                               f"0.1 %; the motion amplifies small differences (flange impacts, "
                               f"chaotic motion): {hint}, or shorten the run; no output written")
    return replace(result, error_check=check.to_dict())


def _error_line(check):
    share = f"{100 * check['error'] / check['scale']:.2g} % of its range" if check["scale"] > 0 else "no motion"
    return (f"at most {check['error']:.3g} in {check['coordinate']} ({share}; against a run with "
            f"{check['companion']})")


@cli.command()
@click.option("--out", "out_dir", required=True, help="Folder for index.html, summary.json, figures and data.")
@click.option("--quick", is_flag=True, help="Coarser grids and shorter runs (about half a minute once compiled).")
@parameter_options
def reproduce(out_dir, quick, params_file, assignments):
    """Run every study of the paper and write DIR/index.html (Figs. 3-15, the paper's numbers beside ours)."""
    from railsim.output import check_output_folder
    from railsim.report.reproduce import reproduce as run_reproduction

    folder = check_output_folder(out_dir, "--out")
    ps = load_params(params_file, assignments)
    document = run_reproduction(folder, ps, quick, progress=lambda text: click.echo(text, err=True))
    failed = [s["title"] for s in document["studies"] if not s["ok"]]
    speeds = [("linear", document["linear_critical_speed_kmh"]), ("nonlinear", document["nonlinear_critical_speed_kmh"])]
    click.echo(f"wrote {folder}/index.html and summary.json in {document['seconds']:.0f} s; "
               + ", ".join(f"{name} critical speed " + ("none" if v is None else f"{v:.2f} km/h") for name, v in speeds))
    if failed:
        raise SimulationFailed(f"{len(failed)} of {len(document['studies'])} studies failed: {'; '.join(failed)} "
                               "(their messages are in the page)")


from railsim.cli.hopf import hopf  # noqa: E402  (after ``cli``: they import the shared pieces)
from railsim.cli.comfort import comfort  # noqa: E402
from railsim.cli.sweep import sweep  # noqa: E402
from railsim.cli.warmup import warm_up  # noqa: E402
from railsim.cli.generate import generate  # noqa: E402
from railsim.cli.curving import curving  # noqa: E402

cli.add_command(hopf)
cli.add_command(sweep)
cli.add_command(comfort)
cli.add_command(warm_up)
cli.add_command(generate)
cli.add_command(curving)
from railsim.cli.safety import safety_command  # noqa: E402
cli.add_command(safety_command)
from railsim.cli.contact import conicity, contact_geometry_command, profile  # noqa: E402

for _command in (profile, contact_geometry_command, conicity):
    cli.add_command(_command)


from railsim.cli.contact_forces import contact_forces  # noqa: E402
cli.add_command(contact_forces)


def main(argv=None):
    """Console-script entry point."""
    return cli.main(args=argv, prog_name="railsim")


if __name__ == "__main__":
    sys.exit(main())
