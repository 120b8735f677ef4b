"""``railsim curving``: the quasi-static equilibrium in a circular curve, at one point or over a
sweep of radius or speed (``railsim.curving.steady``)."""

import json
import math

import click
import numpy as np

from railsim.cli.common import NoResult, in_cli_terms, speed_ms
from railsim.cli.contact import vehicle_options, vehicle_parameters
from railsim.errors import RailsimInputError
from railsim.units import KMH


def _values(text, option, unit):
    """A number, or START:STOP:COUNT (COUNT >= 2 evenly spaced values), from ``option``."""
    parts = text.split(":")
    try:
        numbers = [float(part) for part in parts]
    except ValueError:
        numbers = None
    if numbers is None or len(parts) not in (1, 3) or not all(math.isfinite(x) for x in numbers) or \
            (len(parts) == 3 and not (numbers[2] >= 2 and numbers[2] == int(numbers[2]))):
        raise RailsimInputError(f"{option} {text}: expected a number [{unit}] or START:STOP:COUNT (COUNT >= 2)")
    return numbers if len(parts) == 1 else list(np.linspace(numbers[0], numbers[1], int(numbers[2])))


def point_document(result):
    """The JSON of one equilibrium (``SteadyCurving``), wheelsets leading first."""
    return {
        "radius_m": result.radius, "cant_mm": result.cant * 1e3, "speed_kmh": result.speed * KMH,
        "cant_deficiency_mm": result.cant_deficiency * 1e3, "balance_speed_kmh": result.balance_speed * KMH,
        "found": True,
        "wheelsets": [{"lateral_mm": result.lateral[i] * 1e3, "attack_angle_mrad": result.attack_angle[i] * 1e3,
                       "y_left_kN": result.lateral_forces[i, 0] / 1e3, "y_right_kN": result.lateral_forces[i, 1] / 1e3,
                       "q_left_kN": result.wheel_loads[i, 0] / 1e3, "q_right_kN": result.wheel_loads[i, 1] / 1e3,
                       "sum_y_kN": result.sum_y[i] / 1e3, "y_over_q_max": float(np.max(result.y_over_q[i])),
                       "creep_x_left_kN": result.creep_forces[i, 0] / 1e3,
                       "creep_x_right_kN": result.creep_forces[i, 1] / 1e3,
                       "creep_y_left_kN": result.creep_forces[i, 2] / 1e3,
                       "creep_y_right_kN": result.creep_forces[i, 3] / 1e3,
                       "flange_force_kN": result.flange_force[i] / 1e3,
                       "t_gamma_left_N": result.t_gamma[i, 0], "t_gamma_right_N": result.t_gamma[i, 1],
                       "flange_contact": bool(result.flange_contact[i])} for i in range(result.lateral.size)],
    }


@click.command()
@click.option("--radius", required=True, metavar="R|START:STOP:COUNT",
              help="Curve radius [m], |R| >= 50, positive to the left (the right rail outer); a sweep as "
                   "START:STOP:COUNT.")
@click.option("--speed", required=True, metavar="V|START:STOP:COUNT", help="Speed [km/h], or a sweep.")
@click.option("--cant", type=float, default=0.0, show_default=True,
              help="Cant [mm], 0 to 200, raising the outer rail, over the 1500 mm between the rails' contact points.")
@click.option("--json", "as_json", is_flag=True, help="Print JSON: one document, or a list for a sweep.")
@click.option("--plot", "plot_file", metavar="FILE", help="Figure of a sweep (.png, .pdf, .svg).")
@vehicle_options
def curving(radius, speed, cant, as_json, plot_file, params_file, assignments, contact):
    """The vehicle's equilibrium in a circular curve: each wheelset's lateral displacement, angle of
    attack, creep forces, each wheel's lateral force Y and load Q, Y/Q, the wheelset's lateral force
    on the track and each wheel's wear number T gamma.

    Solved directly (Newton on the generated equations), not by a simulation; a sweep continues each
    point from the last one. A point without an equilibrium (Newton does not converge, a wheelset
    leaves the model's range) exits 3.
    """
    from railsim.curving.steady import NoEquilibrium, steady_curving
    from railsim.output import check_output_path

    radii, speeds = _values(radius, "--radius", "m"), _values(speed, "--speed", "km/h")
    if len(radii) > 1 and len(speeds) > 1:
        raise RailsimInputError("--radius and --speed both sweep: give one of them as a single value")
    if plot_file is not None:
        if len(radii) == len(speeds) == 1:
            raise RailsimInputError("--plot draws a sweep: give --radius or --speed as START:STOP:COUNT")
        check_output_path(plot_file, (".png", ".pdf", ".svg"))
    ps = vehicle_parameters(params_file, assignments, contact)
    points, documents, failures = [], [], []  # points: each equilibrium, or None where there is none
    for r in radii:
        for v in speeds:
            try:  # continuation: each point from the last one found
                start = next((p for p in reversed(points) if p is not None), None)
                point = steady_curving(ps, r, speed_ms(v), cant / 1e3, start=start)
                documents.append(point_document(point))
            except NoEquilibrium as exc:
                point = None
                failures.append(in_cli_terms(str(exc)))
                documents.append({"radius_m": r, "cant_mm": cant, "speed_kmh": v, "found": False,
                                  "reason": failures[-1]})
            points.append(point)
    if as_json:
        click.echo(json.dumps(documents[0] if len(documents) == 1 else documents, indent=2))
    else:
        _print(ps, points, documents)
    if plot_file is not None and any(p is not None for p in points):
        from railsim.report.plots import curving_figure

        axis = "radius" if len(radii) > 1 else "speed"
        curving_figure([p for p in points if p is not None], axis, plot_file)
        click.echo(f"wrote {plot_file}", err=True)
    if failures:
        raise NoResult(f"{len(failures)} of {len(points)} points without an equilibrium: {failures[0]}")


def _print(ps, points, documents):
    click.echo(f"equilibrium in a circular curve, parameter set {ps.name}, vehicle {ps.vehicle}; wheelsets "
               "leading first; the outer rail is the right one for R > 0")
    for point, document in zip(points, documents):
        head = f"\nR = {document['radius_m']:g} m, cant {document['cant_mm']:g} mm, {document['speed_kmh']:g} km/h"
        if point is None:
            click.echo(f"{head}: no equilibrium ({document['reason']})")
            continue
        click.echo(f"{head}: cant deficiency {document['cant_deficiency_mm']:.1f} mm "
                   f"(balance speed {document['balance_speed_kmh']:.1f} km/h)")
        click.echo(f"{'wheelset':>9} {'y [mm]':>8} {'attack [mrad]':>13} {'Y L/R [kN]':>15} {'Q L/R [kN]':>15} "
                   f"{'Y/Q max':>7} {'sum Y [kN]':>10} {'Tgamma L/R [N]':>15}  flange")
        for i, w in enumerate(document["wheelsets"], 1):
            click.echo(f"{i:>9} {w['lateral_mm']:>8.3f} {w['attack_angle_mrad']:>13.3f} "
                       f"{w['y_left_kN']:>7.2f}/{w['y_right_kN']:<7.2f} {w['q_left_kN']:>7.2f}/{w['q_right_kN']:<7.2f} "
                       f"{w['y_over_q_max']:>7.3f} {w['sum_y_kN']:>10.3f} "
                       f"{w['t_gamma_left_N']:>7.1f}/{w['t_gamma_right_N']:<7.1f}  {'yes' if w['flange_contact'] else 'no'}")
