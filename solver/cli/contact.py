"""``railsim profile``, ``railsim contact-geometry`` and ``railsim conicity``: wheel-rail contact; and the
options that put another command's vehicle on a profile pair (``--contact``, ``--conicity-at``).

Lengths on the command line are in mm (the rolling radius in m, as the issue names it); y is
positive to the left and Δr = r_L - r_R > 0 for y > 0.
"""

import functools
import json
import math

import click

from railsim.checks import in_range
from railsim.cli.common import load_params, parameter_options, status
from railsim.errors import RailsimInputError

FIGURE_SUFFIXES = (".png", ".pdf", ".svg")
PAIR_OPTIONS = ("wheel", "rail", "rail_inclination", "gauge", "flange_back", "wheel_radius", "units", "rail_mirror")


def given_options(names):
    """The flags, among the parameters ``names`` of the running command, given on the command line."""
    from click.core import ParameterSource

    ctx = click.get_current_context()
    return [f"--{name.replace('_', '-')}" for name in names
            if ctx.get_parameter_source(name) not in (None, ParameterSource.DEFAULT)]


def profile_pair_options(command):
    """``--wheel``, ``--rail``, ``--rail-inclination``, ``--gauge``, ``--flange-back``, ``--wheel-radius`` and
    the reading options, gathered into one ``pair`` argument (a dict)."""
    options = [
        click.option("--wheel", metavar="FILE|NAME", default=None,
                     help="Wheel profile: a SIMPACK .prw, a CSV (lateral, vertical) or a built-in name "
                          "(S1002). Default: S1002."),
        click.option("--rail", metavar="FILE|NAME", default=None,
                     help="Rail profile: a SIMPACK .prr, a CSV or a built-in name (UIC60-1:40, the UIC60 "
                          "inclined 1:40). Default: UIC60-1:40."),
        click.option("--rail-inclination", type=click.Choice(["none", "1:20", "1:40"]), default=None,
                     help="The rail's inclination in the track. A file is taken as drawn upright and is "
                          "turned to this; UIC60-1:40 (and a file identical to it) is already at 1:40 and "
                          "is never inclined twice. Default: the profile as it is."),
        click.option("--gauge", type=float, default=1435.0, show_default=True,
                     help="Track gauge [mm], 14 mm below the top of the rails."),
        click.option("--flange-back", type=float, default=1360.0, show_default=True,
                     help="Flange-back spacing of the wheelset [mm]."),
        click.option("--wheel-radius", type=float, default=0.46, show_default=True,
                     help="Nominal rolling radius at the measuring circle [m]."),
        click.option("--units", type=click.Choice(["mm", "m"]), default=None,
                     help="Units of CSV profile files (default mm; SIMPACK files state their own)."),
        click.option("--rail-mirror", is_flag=True,
                     help="The rail file's lateral axis points to the track centre (gauge face at positive "
                          "lateral coordinates): mirror it. Needed only for an upright, symmetric head: an "
                          "inclined head is oriented by its shape, as wheels are by their flange."),
    ]
    def gathered(*args, **kwargs):
        kwargs["pair"] = {name: kwargs.pop(name) for name in PAIR_OPTIONS}
        kwargs["pair"]["given"] = given_options(PAIR_OPTIONS)
        return command(*args, **kwargs)

    gathered = functools.update_wrapper(gathered, command)
    for option in reversed(options):
        gathered = option(gathered)
    return gathered


def _geometry_arguments(pair):
    """Keyword arguments of `contact_geometry` from the command line's profile options (SI)."""
    return {"wheel": pair["wheel"] or "S1002", "rail": pair["rail"] or "UIC60-1:40",
            "rail_inclination": pair["rail_inclination"], "units": pair["units"], "rail_mirror": pair["rail_mirror"],
            "gauge": in_range(pair["gauge"], "--gauge", 1000, 2000, "mm (1435 for standard gauge)") * 1e-3,
            "flange_back": in_range(pair["flange_back"], "--flange-back", 900, 1900,
                                   "mm (1360 for standard gauge)") * 1e-3,
            "radius": in_range(pair["wheel_radius"], "--wheel-radius", 0.2, 0.8, "m (0.46 for a 920 mm wheel)")}


def _outputs(out_file, out_suffixes, plot_file):
    """Check the output paths before any work; refuse one file named twice."""
    from pathlib import Path

    from railsim.output import check_output_path

    out = check_output_path(out_file, out_suffixes) if out_file else None
    plot = check_output_path(plot_file, FIGURE_SUFFIXES) if plot_file else None
    if out and plot and Path(out).resolve() == Path(plot).resolve():
        raise RailsimInputError(f"--out and --plot both name '{out_file}': give each output its own file")
    return out, plot


def _write(jobs, quiet_stdout=False):
    """Write the outputs together; "wrote PATH" on stdout, or on stderr when stdout carries JSON."""
    from railsim.output import write_together

    for path in write_together(jobs):
        click.echo(f"wrote {path}", err=quiet_stdout)


@click.command("profile")
@profile_pair_options
@click.option("--plot", "plot_file", metavar="FILE", help="Figure of the pair in the track (.png, .pdf, .svg).")
@click.option("--json", "as_json", is_flag=True, help="Print JSON.")
def profile(pair, plot_file, as_json):
    """Read, check and describe a wheel and rail profile pair (and plot it)."""
    from railsim.contact.geometry import check_fit, prepare_profiles

    _, plot = _outputs(None, (), plot_file)
    args = _geometry_arguments(pair)
    wheel, rail = prepare_profiles(args["wheel"], args["rail"], args["rail_inclination"], args["units"],
                                   args["rail_mirror"])
    check_fit(wheel, rail, args["gauge"], args["flange_back"], args["radius"])
    info = {"wheel": wheel.summary(), "rail": rail.summary(), "gauge_mm": args["gauge"] * 1e3,
            "flange_back_mm": args["flange_back"] * 1e3, "radius_m": args["radius"]}
    if as_json:
        click.echo(json.dumps(info, indent=2))
    else:
        w, r = info["wheel"], info["rail"]
        click.echo(f"wheel {w['name']}: {w['points']} points, {w['lateral_range_mm'][0]:.2f} to "
                   f"{w['lateral_range_mm'][1]:.2f} mm from the measuring circle (positive outward), flange "
                   f"{w['flange_height_mm']:.2f} mm high at {w['flange_tip_lateral_mm']:.2f} mm; "
                   + "; ".join(w["notes"]))
        click.echo(f"rail {r['name']}: {r['points']} points, inclination {r['inclination']}, gauge point "
                   f"{r['gauge_point_lateral_mm']:.3f} mm, top at {r['top_lateral_mm']:.3f} mm; "
                   + "; ".join(r["notes"]))
        click.echo(f"gauge {info['gauge_mm']:g} mm (14 mm below the top), flange back {info['flange_back_mm']:g} mm, "
                   f"nominal radius {info['radius_m']:g} m")
    if plot:
        from railsim.contact.plots import profile_figure
        from railsim.report.plots import save_figure

        _write([(plot, lambda path: save_figure(profile_figure(wheel, rail, args["gauge"], args["flange_back"]),
                                                path))], as_json)


@click.command("contact-geometry")
@profile_pair_options
@click.option("--ymax", type=float, default=15.0, show_default=True, help="Largest |y| [mm].")
@click.option("--step", type=float, default=0.05, show_default=True, help="Step of y [mm].")
@click.option("--wheel-load", type=float, default=None,
              help="Vertical load per wheel [kN]: adds the Hertz ellipse and Kalker's f11, f22, f23, f33 per wheel.")
@click.option("--poisson", type=float, default=0.28, show_default=True, help="Poisson's ratio of wheel and rail.")
@click.option("--young", type=float, default=210.0, show_default=True, help="Young's modulus [GPa].")
@click.option("--out", "out_file", metavar="FILE", help="The table: .csv or .nc (netCDF).")
@click.option("--plot", "plot_file", metavar="FILE", help="Δr, contact angles, roll and the contact points "
                                                          "(.png, .pdf, .svg).")
@click.option("--json", "as_json", is_flag=True, help="Print the summary as JSON.")
def contact_geometry_command(pair, ymax, step, wheel_load, poisson, young, out_file, plot_file, as_json):
    """Rigid contact geometry of the wheelset against its lateral displacement y (positive to the left)."""
    from railsim.contact.geometry import contact_geometry

    out, plot = _outputs(out_file, (".csv", ".nc"), plot_file)
    in_range(ymax, "--ymax", 0.1, 40, "mm")
    in_range(step, "--step", 0.001, ymax, "mm")
    if wheel_load is not None:
        in_range(wheel_load, "--wheel-load", 0.1, 1000, "kN")
        in_range(poisson, "--poisson", 0.0, 0.5, "")
        in_range(young, "--young", 1, 1000, "GPa")
    if abs(round(ymax / step) * step - ymax) > 1e-9 * ymax:
        raise RailsimInputError(f"--ymax {ymax:g} --step {step:g}: the step must divide the range")
    geometry = contact_geometry(**_geometry_arguments(pair), y_max=ymax * 1e-3, step=step * 1e-3)
    columns = geometry.columns()
    if wheel_load is not None:
        from railsim.contact.hertz import contact_creep_table

        creep = contact_creep_table(geometry, wheel_load * 1e3, young * 1e9, poisson)
        for side in ("left", "right"):
            columns[f"normal_{side}_N"] = creep[f"normal_{side}"]
            columns[f"hertz_a_{side}_mm"] = creep[f"a_{side}"] * 1e3
            columns[f"hertz_b_{side}_mm"] = creep[f"b_{side}"] * 1e3
            for name, unit in (("f11", "N"), ("f22", "N"), ("f23", "Nm"), ("f33", "Nm2")):
                columns[f"{name}_{side}_{unit}"] = creep[f"{name}_{side}"]
    summary = geometry.summary()
    if as_json:
        click.echo(json.dumps(summary, indent=2))
    else:
        click.echo(f"{geometry.wheel.name} on {geometry.rail.name} (inclination "
                   f"{summary_inclination(geometry)}), gauge {geometry.gauge * 1e3:g} mm, flange back "
                   f"{geometry.flange_back * 1e3:g} mm: {summary['points']} positions from "
                   f"{summary['y_range_mm'][0]:g} to {summary['y_range_mm'][1]:g} mm")
        click.echo(f"contact points {2 * summary['e0_mm']:.2f} mm apart when centred; mean Δr slope over +-1 mm "
                   f"{summary['delta_r_slope_within_1mm']:.4f} (half of it {summary['half_slope_within_1mm']:.4f})")
        flange = summary["flange_contact_from_y_mm"]
        click.echo("flange contact (angle > 0.5 rad): " + ("none in the range" if flange is None else
                                                            f"from y = {flange:.2f} mm"))
        click.echo("contact point jumps at y = " + (", ".join(f"{v:.2f}" for v in summary["jump_y_mm"]) or "none")
                   + " mm; two-point contact at " + _ranges(summary["two_point_y_mm"], step))
    jobs = []
    if out:
        jobs.append((out, lambda path: _write_table(path, columns, geometry)))
    if plot:
        from railsim.contact.plots import geometry_figure
        from railsim.report.plots import save_figure

        jobs.append((plot, lambda path: save_figure(geometry_figure(geometry), path)))
    if jobs:
        _write(jobs, as_json)


def summary_inclination(geometry):
    from railsim.contact.profiles import format_inclination

    return format_inclination(geometry.rail.inclination)


def _ranges(values, step):
    """"a to b, c to d mm" for sorted values on a grid of ``step`` [mm]."""
    if not values:
        return "none"
    runs, start, last = [], values[0], values[0]
    for v in values[1:]:
        if v - last > 1.5 * step:
            runs.append((start, last))
            start = v
        last = v
    runs.append((start, last))
    return ", ".join(f"{a:.2f}" if a == b else f"{a:.2f} to {b:.2f}" for a, b in runs) + " mm"


def _write_table(path, columns, geometry):
    """The table as CSV (with the conventions in comment lines) or netCDF, by the suffix."""
    import numpy as np

    from railsim.output import atomic_write, write_csv

    if str(path).lower().endswith(".nc"):
        import xarray as xr

        y = columns["y_mm"]
        ds = xr.Dataset({k: ("y_mm", v) for k, v in columns.items() if k != "y_mm"}, coords={"y_mm": y})
        ds.attrs.update(geometry.to_xarray().attrs)
        content = ds.to_netcdf(engine="scipy")
        atomic_write(path, lambda handle: handle.write(content))
        return
    header = list(columns)
    rows = np.column_stack([np.asarray(columns[name], dtype=float) for name in header])
    comments = [("railsim contact-geometry: y positive to the left (x forward, z up); "
                 "delta_r = r_left - r_right > 0 for y > 0"),
                (f"wheel {geometry.wheel.name}, rail {geometry.rail.name} "
                 f"(inclination {summary_inclination(geometry)}), "
                 f"gauge {geometry.gauge * 1e3:g} mm, flange back {geometry.flange_back * 1e3:g} mm, "
                 f"r0 {geometry.radius:g} m"),
                ("contact angles positive toward flange contact on each wheel; wheel/rail contact positions from "
                 "the measuring circle / the rail top, positive toward the field side; curvatures convex positive")]
    write_csv(path, header, rows, comments, number_format="%.10g")


@click.command("conicity")
@profile_pair_options
@click.option("--delta-r", "delta_r_file", metavar="FILE",
              help="Δr table instead of a profile pair: CSV with header y_mm,delta_r_mm.")
@click.option("--amplitudes", default="0.5:10:0.5", show_default=True, metavar="START:STOP:STEP",
              help="Amplitudes (half the peak-to-peak lateral motion) [mm].")
@click.option("--ymax", type=float, default=15.0, show_default=True,
              help="Profile pair: largest |y| of the Δr table [mm].")
@click.option("--out", "out_file", metavar="FILE", help="The curve as CSV.")
@click.option("--plot", "plot_file", metavar="FILE", help="Figure of the curve (.png, .pdf, .svg).")
@click.option("--json", "as_json", is_flag=True,
              help='Print {"amplitude_mm": [...], "equivalent_conicity": [...], ...} (null: no value).')
def conicity(pair, delta_r_file, amplitudes, ymax, out_file, plot_file, as_json):
    """Equivalent conicity tan(gamma_e) against amplitude (EN 15302: Annex B integration, Annex C regression)."""
    import numpy as np

    from railsim.contact.conicity import equivalent_conicity, parse_amplitudes, read_delta_r

    out, plot = _outputs(out_file, (".csv",), plot_file)
    amps = parse_amplitudes(amplitudes)
    if delta_r_file:
        given = [flag for flag in pair["given"] if flag != "--wheel-radius"] + given_options(["ymax"])
        if given:
            raise RailsimInputError(f"--delta-r and {', '.join(given)}: give either a Δr table or a profile pair "
                                    "(--wheel-radius, r0, is the table's too)")
        y, delta_r = read_delta_r(delta_r_file)
        e0, r0 = 0.75, in_range(pair["wheel_radius"], "--wheel-radius", 0.2, 0.8, "m")
        source = f"Δr table {delta_r_file}"
    else:
        from railsim.contact.geometry import contact_geometry

        in_range(ymax, "--ymax", 1, 40, "mm")
        geometry = contact_geometry(**_geometry_arguments(pair), y_max=ymax * 1e-3, step=5e-5)
        y, delta_r, e0, r0 = geometry.y, geometry.delta_r, geometry.e0, geometry.radius
        source = (f"{geometry.wheel.name} on {geometry.rail.name} (inclination {summary_inclination(geometry)}), "
                  f"gauge {geometry.gauge * 1e3:g} mm, flange back {geometry.flange_back * 1e3:g} mm")
    integration = equivalent_conicity(y, delta_r, amps, "integration", e0, r0)
    regression = equivalent_conicity(y, delta_r, amps, "regression", e0, r0)
    at3 = {"integration": _number(equivalent_conicity(y, delta_r, [0.003], "integration", e0, r0).conicity[0]),
           "regression": _number(equivalent_conicity(y, delta_r, [0.003], "regression", e0, r0).conicity[0])}
    messages = list(integration.messages)
    if as_json:
        document = integration.to_json()
        document["equivalent_conicity_regression"] = regression.to_json()["equivalent_conicity"]
        document["centre_mm"] = [_number(round(c * 1e3, 9) + 0.0) for c in integration.centre]
        document.update({"at_3mm": at3, "e0_mm": e0 * 1e3, "r0_m": r0, "source": source,
                         "method": "EN 15302 Annex B (integration); regression: Annex C", "messages": messages})
        click.echo(json.dumps(document, indent=2))
    else:
        click.echo(f"equivalent conicity of {source}; e0 {e0 * 1e3:.1f} mm, r0 {r0:g} m")
        click.echo(f"{'amplitude [mm]':>15} {'tan(gamma_e)':>13} {'regression':>11} {'centre [mm]':>12}")
        for a, c, rg, centre in zip(amps, integration.conicity, regression.conicity, integration.centre):
            click.echo(f"{a * 1e3:>15.3f} {_cell(c):>13} {_cell(rg):>11} {_cell(centre * 1e3, '.3f'):>12}")
        click.echo(f"tan(gamma_e) at 3 mm: {_cell(at3['integration'])} (regression {_cell(at3['regression'])})")
    for message in messages:
        click.echo(f"railsim: {message}", err=True)
    if not np.isfinite(integration.conicity).any():
        from railsim.cli.common import NoResult

        raise NoResult("no equivalent conicity established at any amplitude asked for; give smaller --amplitudes"
                       + ("" if delta_r_file else " or a larger --ymax"))
    jobs = []
    if out:
        rows = np.column_stack([amps * 1e3, integration.conicity, regression.conicity, integration.centre * 1e3,
                                integration.wavelength])
        from railsim.output import write_csv

        header = ["amplitude_mm", "equivalent_conicity", "equivalent_conicity_regression", "centre_mm",
                  "wavelength_m"]
        note = (f"railsim conicity: {source}; EN 15302 Annex B integration, Annex C regression; "
                f"e0 {e0 * 1e3:.1f} mm, r0 {r0:g} m; nan: the amplitude leaves the table")
        jobs.append((out, lambda path: write_csv(path, header, rows, [note], "%.10g")))
    if plot:
        from railsim.contact.plots import conicity_figure
        from railsim.report.plots import save_figure

        jobs.append((plot, lambda path: save_figure(conicity_figure([integration, regression],
                                                                    title=f"Equivalent conicity (EN 15302)\n{source}"), path)))
    if jobs:
        _write(jobs, as_json)


def _number(value):
    import math

    return None if value is None or not math.isfinite(value) else float(value)


def _cell(value, spec=".4f"):
    value = _number(value)
    return "-" if value is None else format(value, spec)


def contact_options(command):
    """``--contact`` and ``--conicity-at`` with the profile pair's options, gathered into one
    ``contact`` argument (a dict; ``pair`` the profile options)."""
    @profile_pair_options
    @click.option("--contact", "on_tables", is_flag=True,
                  help="Run on the real profiles (--wheel, --rail, ...): contact tables of Δr, contact angles, roll "
                       "and Hertz-Kalker creep coefficients instead of cones of conicity lam.")
    @click.option("--conicity-at", type=float, default=None, metavar="MM",
                  help="Instead of the tables: cones of the profile pair's equivalent conicity (EN 15302, "
                       "Annex B) at this amplitude [mm], as lam.")
    @functools.wraps(command)
    def gathered(*args, pair, on_tables, conicity_at, **kwargs):
        kwargs["contact"] = {"pair": pair, "tables": on_tables, "conicity_at": conicity_at}
        return command(*args, **kwargs)

    return gathered


def vehicle_options(command):
    """The options that choose the vehicle a command runs, one definition for every such command:
    ``--model``, ``--params``, ``--set`` (``parameter_options``) and the profile options
    (`contact_options`); the command gets ``params_file``, ``assignments`` and ``contact``, which
    `vehicle_parameters` turns into its parameter set."""
    return contact_options(parameter_options(command))


def vehicle_parameters(params_file, assignments, contact, say=None):
    """The parameter set of `vehicle_options`: ``--params`` and ``--set`` for ``--model``, on the profile
    pair ``--contact`` or ``--conicity-at`` ask for (`with_contact`; ``say``, default stderr, reports
    the equivalent conicity)."""
    return with_contact(load_params(params_file, assignments, any_vehicle=True), contact, say or status)


def with_contact(ps, contact, say=None):
    """The parameter set on the profile pair ``contact`` asks for (`contact_options`), or ``ps``.

    ``--contact``: the wheelsets on contact tables (the set's wheel load Q for Hertz and Kalker);
    ``--conicity-at A``: lam = tan(gamma_e) at amplitude A [mm].
    """
    from railsim.contact.geometry import contact_geometry
    from railsim.contact.tables import from_geometry

    if contact["tables"] and contact["conicity_at"] is not None:
        raise RailsimInputError("give --contact (the tables) or --conicity-at (an equivalent cone), not both")
    if not contact["tables"] and contact["conicity_at"] is None:
        given = contact["pair"]["given"]
        if given:
            raise RailsimInputError(f"{', '.join(given)}: profile options without --contact or --conicity-at do "
                                    "nothing (the wheelsets run on cones of conicity lam); add one of them or leave "
                                    "the profile options out")
        return ps
    if contact["conicity_at"] is not None and ps.sources.get("lam") == "override":
        raise RailsimInputError(f"--set lam={ps.given['lam']:g} and --conicity-at {contact['conicity_at']:g}: "
                                "--conicity-at sets lam to the profile pair's equivalent conicity; give one of them")
    geometry = contact_geometry(**_geometry_arguments(contact["pair"]))
    if contact["tables"]:
        return ps.with_contact(from_geometry(geometry, wheel_load=ps["Q"]))
    from railsim.contact.conicity import equivalent_conicity

    amplitude = in_range(contact["conicity_at"], "--conicity-at", 0.1, 14.0, "mm")
    curve = equivalent_conicity(geometry.y, geometry.delta_r, [amplitude * 1e-3], "integration", geometry.e0,
                                geometry.radius)
    lam = float(curve.conicity[0])
    if not math.isfinite(lam):
        raise RailsimInputError(f"--conicity-at {amplitude:g}: the amplitude leaves the Δr table; give a smaller one")
    if say:
        say(f"equivalent conicity at {amplitude:g} mm: {lam:.4f} (EN 15302 Annex B) as lam")
    return ps.with_values(lam=lam)
