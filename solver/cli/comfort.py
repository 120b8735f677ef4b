"""``railsim comfort``: carbody accelerations, comfort and bogie stability with a damper law (Figs. 14-15)."""

import csv
import io
import json
import math

import click
import numpy as np

from railsim.cli.common import (SimulationFailed, build_track, load_params, parameter_options, speed_ms, status,
                         status_done, track_options)
from railsim.errors import RailsimInputError

PAPER_SPEED_KMH = 180.0  # the paper's test speed, 50 m/s


def _laws(text, alpha, f_max, c_min, c_max, c_sky):
    from railsim.inputs.dampers import DamperLaw

    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        raise RailsimInputError(f"--damper '{text}': expected a law or a comma list of laws")
    return [DamperLaw(name, alpha=alpha, f_max=f_max, c_min=c_min, c_max=c_max, c_sky=c_sky) for name in names]


ASSESSMENT_BYTES_PER_SAMPLE = 8 * 40  # a law's floor accelerations, filtered signals, windows [B]
CSV_BYTES_PER_VALUE = 60  # accelerations.csv: a value as a Python float in a row list, and its text [B]


def comfort_bytes_per_sample(n_laws, n_points, export):
    """Peak memory of ``comfort`` per output sample [B]: every law's result and assessment at once,
    one run's recorded chunks, a tolerance check's run and assessment, and the CSV of
    accelerations and damper forces if written."""
    from railsim.time.simulate import SAMPLE_BYTES

    per_law = SAMPLE_BYTES + ASSESSMENT_BYTES_PER_SAMPLE
    table = (1 + n_laws * (n_points + 2)) * CSV_BYTES_PER_VALUE if export else 0
    return n_laws * per_law + 2 * SAMPLE_BYTES + ASSESSMENT_BYTES_PER_SAMPLE + table  # + a tolerance check


def run_comfort(ps, laws, speed, duration, track, floor, settle, sample_rate, progress=None, export=False):
    """Simulate each law on the same track and assess it. Returns {law name: (result, assessment)}.

    Refuses (RailsimInputError) a settling time that is negative or not finite, a sample rate
    too low for Sperling's band, an assessment shorter than one EN 12299 window, and runs whose
    results would not fit in memory (``export``: the accelerations CSV is written too).
    """
    from railsim.ride.comfort import SPERLING_BAND
    from railsim.ride.response import assess
    from railsim.time.simulate import SimulationOptions, check_memory, simulate

    if not (math.isfinite(settle) and settle >= 0):
        raise RailsimInputError(f"--settle {settle:g} s: expected the seconds left out at the start of the "
                                "run, a finite number >= 0")
    if not sample_rate > 2 * SPERLING_BAND[1]:
        raise RailsimInputError(f"--sample-rate {sample_rate:g} Hz: the assessment needs more than "
                                f"{2 * SPERLING_BAND[1]:g} Hz (Sperling's Wz combines the lines up to "
                                f"{SPERLING_BAND[1]:g} Hz); the default is 500 Hz")
    if not settle < duration - 5.0:
        raise RailsimInputError(f"--duration {duration:g} s with --settle {settle:g} s: the assessment needs "
                                "at least 5 s after the settling time (one EN 12299 window)")
    options = SimulationOptions(speed=speed, duration=duration, sample_rate=sample_rate)
    check_memory(options.sample_count(), comfort_bytes_per_sample(len(laws), len(floor.positions), export),
                 f"--duration {duration:g} at --sample-rate {sample_rate:g} with {len(laws)} damper law(s)")
    track.check_run_length(options.distance(), ps["l"], ps["a"])
    runs = {}
    for law in laws:
        if progress:
            progress(f"simulating with the {law.name} damper")
        result = simulate(ps, options, track, damper=law)
        if not result.success:
            raise SimulationFailed(f"{result.message} with the {law.name} damper at {speed * 3.6:g} km/h; "
                                   "nothing written")
        runs[law.name] = (result, assess(result, ps, floor, settle))
    return runs


FIGURES = ("peak_lateral_acc", "rms_lateral_acc", "wd_rms_p95", "sperling_wz")
VERDICTS = ("uic518_ok", "bogie_instability_ok")


def _headline(assessment):
    """The figures a tolerance check compares: the table's accelerations, Wz and the bogie's RMS."""
    figures = {name: assessment[name] for name in FIGURES}
    figures["bogie_sliding_rms"] = max(b["max_sliding_rms"] for b in assessment["bogies"].values())
    return figures


def tolerance_check(ps, laws, runs, speed, duration, track, floor, settle, sample_rate, progress=None):
    """Run each law again at 10 x tighter tolerances and compare its assessment.

    A switching damper law can make the motion chaotic, so that the time history is not fixed
    by the tolerances while its statistics are, to some per cent. Each law's assessment gets
    ``tolerance_check``: the companion's tolerances and the relative change of each headline
    figure. A verdict (UIC 518, EN 14363) that differs between the two runs is not established:
    SimulationFailed.

    Returns
    -------
    (float, str, str)
        The largest relative change, its figure and its law.
    """
    from railsim.ride.response import assess
    from railsim.time.simulate import ERROR_CHECK_FACTOR, SimulationOptions, simulate

    base = SimulationOptions(speed=speed, duration=duration, sample_rate=sample_rate)
    options = SimulationOptions(speed=speed, duration=duration, sample_rate=sample_rate,
                                rtol=base.rtol / ERROR_CHECK_FACTOR, atol=base.atol / ERROR_CHECK_FACTOR)
    how = f"rtol {options.rtol:.3g}, atol {options.atol:.3g}"
    worst = (0.0, "", "")
    for law in laws:
        if progress:
            progress(f"checking the {law.name} damper at tighter tolerances")
        other = simulate(ps, options, track, damper=law)
        assessment = runs[law.name][1]
        if not other.success:
            raise SimulationFailed(f"with the {law.name} damper a run at {how} {other.message} where the "
                                   "run at the default tolerances finished: the result is not established; "
                                   "nothing written")
        again = assess(other, ps, floor, settle)
        flipped = [name for name in VERDICTS if assessment[name] != again[name]]
        if flipped:
            raise SimulationFailed(f"with the {law.name} damper the verdict {', '.join(flipped)} changes with "
                                   f"the tolerances (default and {how}): the figures lie on the limit within "
                                   "their numerical spread; nothing written")
        mine, theirs = _headline(assessment), _headline(again)
        change = {name: abs(mine[name] - theirs[name]) / max(abs(theirs[name]), 1e-300) for name in mine}
        assessment["tolerance_check"] = {"companion": how, "relative_change": change}
        name = max(change, key=change.get)
        if change[name] >= worst[0]:
            worst = (change[name], name, law.name)
    return worst


def _csv(runs, floor):
    from railsim.ride.response import carbody_floor_acceleration

    names = list(runs)
    first = runs[names[0]][0]
    header, columns = ["time"], [first.time]
    for law in names:
        result = runs[law][0]
        for point, x in floor.positions.items():
            header.append(f"{law}: {point} [m/s^2]")
            columns.append(carbody_floor_acceleration(result, floor.depth, x))
        for j in (1, 2):
            header.append(f"{law}: damper force bogie {j} [N]")
            columns.append(result.damper_force[:, j - 1])
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(header)
    writer.writerows(np.column_stack(columns).tolist())
    return buffer.getvalue()


@click.command()
@click.option("--speed", type=float, default=PAPER_SPEED_KMH, show_default=True, help="Speed [km/h].")
@click.option("--duration", type=float, default=30.0, show_default=True, help="Simulated time [s].")
@track_options
@click.option("--damper", "damper_text", default="passive", show_default=True,
              help="Secondary lateral damper law: passive, balance-logic, skyhook, skyhook-continuous, "
                   "groundhook; a comma list compares them on the same track (Fig. 15).")
@click.option("--alpha", type=float, default=0.5, show_default=True, help="balance-logic: alpha of Eq. 18.")
@click.option("--f-max", type=float, default=10e3, show_default=True, help="Largest force of one damper [N].")
@click.option("--c-min", type=float, default=1e3, show_default=True, help="Off-state rate of one damper [N s/m].")
@click.option("--c-max", type=float, default=50e3, show_default=True, help="On-state rate of one damper [N s/m].")
@click.option("--c-sky", type=float, default=50e3, show_default=True, help="skyhook-continuous rate [N s/m].")
@click.option("--floor-depth", type=float, default=0.5, show_default=True,
              help="Floor below the carbody's centre of mass [m].")
@click.option("--floor-point", "floor_points", type=float, multiple=True,
              help="Another floor point, x along the car from its centre toward bogie 1 [m]; repeatable.")
@click.option("--settle", type=float, default=2.0, show_default=True, help="Initial seconds left out [s].")
@click.option("--sample-rate", type=float, default=500.0, show_default=True,
              help="Output samples per second, also the damper controller's sample rate [Hz].")
@click.option("--error-check/--no-error-check", default=True, show_default=True,
              help="Run each law again 10 x more accurately: report how much the figures move, and refuse "
                   "(exit 3) a verdict that changes.")
@click.option("--json", "as_json", is_flag=True, help="Print JSON.")
@click.option("--out", "out_dir", default=None, help="Folder for comfort.json, accelerations.csv, comfort.png.")
@parameter_options
def comfort(speed, duration, track, damper_text, alpha, f_max, c_min, c_max, c_sky, floor_depth, floor_points,
            settle, sample_rate, error_check, as_json, out_dir, params_file, assignments):
    """Carbody lateral accelerations, ride comfort and bogie stability with a damper law."""
    from railsim.ride.response import FloorPoints

    folder = None
    if out_dir is not None:
        from railsim.output import check_output_folder

        folder = check_output_folder(out_dir)
    ps = load_params(params_file, assignments)
    laws = _laws(damper_text, alpha, f_max, c_min, c_max, c_sky)
    floor = FloorPoints.standard(ps, floor_depth, floor_points)
    v = speed_ms(speed)
    if not (np.isfinite(duration) and duration > 0):
        raise RailsimInputError(f"--duration {duration:g}: expected a time in seconds greater than 0")
    track = build_track(**track)
    try:
        runs = run_comfort(ps, laws, v, duration, track, floor, settle, sample_rate, status,
                           export=folder is not None)
        spread = (tolerance_check(ps, laws, runs, v, duration, track, floor, settle, sample_rate, status)
                  if error_check else None)
    finally:
        status_done()
    summary = {name: assessment for name, (_, assessment) in runs.items()}
    document = summary[laws[0].name] if len(laws) == 1 else {"dampers": summary}
    if folder is not None:
        from railsim.output import atomic_write
        from railsim.report.plots import comfort_figure, save_figure

        figure = comfort_figure(runs, floor, title=f"Carbody lateral acceleration at {speed:g} km/h, "
                                                    f"parameter set {ps.name}")
        from railsim.output import write_together

        folder.mkdir(exist_ok=True)
        text = json.dumps(document, indent=2) + "\n"
        table = _csv(runs, floor)
        write_together([
            (folder / "comfort.json", lambda path: atomic_write(path, lambda h: h.write(text.encode()))),
            (folder / "accelerations.csv", lambda path: atomic_write(path, lambda h: h.write(table.encode()))),
            (folder / "comfort.png", lambda path: save_figure(figure, path)),
        ])
    if as_json:
        click.echo(json.dumps(document, indent=2))
        return
    click.echo(f"{speed:g} km/h, {duration:g} s ({settle:g} s left out), floor {floor.depth:g} m below the "
               f"carbody's centre of mass; worst floor point of each figure")
    header = f"{'damper':<20} {'peak':>7} {'RMS':>7} {'Wd p95':>7} {'N_MV,y':>7} {'Wz':>6}  UIC 518  bogie (EN 14363)"
    click.echo(header)
    for name, a in summary.items():
        bogie = max(a["bogies"].values(), key=lambda b: b["max_sliding_rms"] / b["limit"])
        click.echo(f"{name:<20} {a['peak_lateral_acc']:>7.3f} {a['rms_lateral_acc']:>7.3f} {a['wd_rms_p95']:>7.3f} "
                   f"{a['n_mv_lateral']:>7.2f} {a['sperling_wz']:>6.2f}  "
                   f"{'ok' if a['uic518_ok'] else 'EXCEEDED'} ({2.5 - a['peak_lateral_acc']:+.2f})  "
                   f"{'ok' if a['bogie_instability_ok'] else 'UNSTABLE'} "
                   f"({bogie['max_sliding_rms']:.2f} of {bogie['limit']:.2f} m/s^2)")
    click.echo("accelerations in m/s^2 (peak, RMS, Wd-weighted 5 s RMS 95th percentile); N_MV,y = 6 x Wd p95; "
               "Wz: Sperling, lateral")
    if spread is not None:
        change, figure, law = spread
        click.echo(f"tolerance check (each law again at 10 x tighter tolerances): the figures move by at most "
                   f"{100 * change:.2g} % ({figure.replace('_', ' ')}, {law}); the verdicts hold")
    if folder is not None:
        click.echo(f"wrote {folder}/comfort.json, accelerations.csv, comfort.png")
