"""The report's running-safety study: the curve entry of the curving study evaluated as EN 14363
processes a run (``railsim.safety``), Y/Q of the leading outer wheel against the curve radius on
S1002/UIC60 1:40 with Nadal's limit (``railsim.curving.steady``), and the Y/Q at which a flanging wheel
climbs against its angle of attack (``railsim.contact.multipoint``)."""

from pathlib import Path

import numpy as np

from railsim.output import write_csv
from railsim.report.curving_study import CANT, ENTRY, ENTRY_SPEED, _save, _speed, curve_entry_run
from railsim.units import KMH

DEFICIENCIES = (0.0, 0.1, 0.15)  # [m] of cant deficiency in the radius sweep
CLIMB_SHIFTS = np.arange(6.3, 8.01, 0.1) * 1e-3  # [m]: where the left wheel's flange contact is steepest
ATTACK = np.array([0.0, 0.25, 0.5, 1, 2, 3, 5, 7, 10, 15, 20, 30, 40]) * 1e-3  # [rad] angles of attack


def study_safety(ps, folder, quick, outcome):
    """Fill ``outcome`` (``railsim.report.reproduce.Outcome``) with the figures, tables and their data."""
    from railsim.contact.geometry import contact_geometry
    from railsim.contact.tables import from_geometry

    tables = ps.with_contact(from_geometry(contact_geometry(), wheel_load=ps["Q"]))
    _y_over_q_against_radius(tables, folder, quick, outcome)
    _flange_climb(ps, folder, outcome)
    _curve_entry_evaluation(ps, folder, outcome)
    return outcome


def _y_over_q_against_radius(tables, folder, quick, outcome):
    """Steady Y/Q of the leading outer wheel against the radius at each of DEFICIENCIES, with Nadal's
    limit for the tables' steepest contact angle and the set's friction coefficient."""
    from railsim.curving.steady import NoEquilibrium, nadal_limit, steady_curving
    from railsim.report.plots import subplots

    radii = np.geomspace(150.0, 3000.0, 8 if quick else 20)
    angle = tables.contact.steepest_angle()
    limit = float(nadal_limit(angle, tables["mu"]))
    fig, ax = subplots(figsize=(8, 5))
    rows, refused = [], []
    for k, deficiency in enumerate(DEFICIENCIES):
        values, start = [], None
        for radius in radii:
            try:
                point = steady_curving(tables, radius, _speed(radius, deficiency), CANT, start=start)
            except NoEquilibrium:  # the wheel climbs (Nadal reached) or no equilibrium: left out, said
                refused.append((deficiency, radius))
                values.append(np.nan)
                start = None
                continue
            start = point
            values.append(point.y_over_q[0, 1])  # the outer (right) wheel of the leading wheelset
            rows.append((deficiency * 1e3, radius, point.speed * KMH, point.y_over_q[0, 1], point.y_over_q[0, 0],
                         bool(point.flange_contact[0])))
        ax.plot(radii, values, "o-", ms=3, color=f"C{k}", label=f"{deficiency * 1e3:g} mm cant deficiency")
    ax.axhline(limit, color="C3", lw=1.2, ls="--",
               label=f"Nadal: {limit:.3f} (flange {np.degrees(angle):.1f}°, μ {tables['mu']:g})")
    ax.axhline(0.8, color="0.4", lw=1.0, ls=":", label="0.8, the fixed limit UIC 518 gives (railsim.acceptance.limits)")
    ax.set_xscale("log")
    ax.set_xticks([150, 300, 600, 1000, 3000], ["150", "300", "600", "1000", "3000"])
    ax.minorticks_off()
    ax.set_xlabel("curve radius [m]")
    ax.set_ylabel("Y/Q, leading outer wheel")
    ax.set_ylim(bottom=min(0.0, np.nanmin([r[3] for r in rows]) - 0.02) if rows else 0.0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(f"The paper's car on S1002/UIC60 1:40 in curves of {CANT * 1e3:g} mm cant: steady Y/Q")
    write_csv(Path(folder) / "safety_y_over_q_radius.csv",
              ["deficiency_mm", "radius_m", "speed_kmh", "y_over_q_outer", "y_over_q_inner", "flange_contact"], rows)
    tightest = min(rows, key=lambda r: (r[1], -r[0]))
    sentence = (f"The leading outer wheel's steady Y/Q rises as the curve tightens, to {tightest[3]:.3f} in "
                f"{tightest[1]:.0f} m at {tightest[0]:g} mm of cant deficiency, against Nadal's {limit:.3f} "
                f"for the tables' steepest contact angle ({np.degrees(angle):.1f}°) and μ {tables['mu']:g}"
                + (f"; no equilibrium at {len(refused)} points (the tightest radii at the largest deficiency)"
                   if refused else "") + ".")
    outcome.figures.append((_save(fig, folder, "safety_y_over_q_radius.png"), sentence))
    outcome.data.append("safety_y_over_q_radius.csv")
    outcome.numbers["y_over_q_radius"] = {"nadal_limit": limit, "flange_angle_deg": float(np.degrees(angle)),
                                          "tightest": {"radius_m": tightest[1], "deficiency_mm": tightest[0],
                                                       "y_over_q_outer": tightest[3]}}


def _flange_climb(ps, folder, outcome):
    """Y/Q of a wheel on its flange against the angle of attack, with Nadal's line.

    The wheelset stands at the shift where the left wheel's flange contact is steepest, yawed toward
    the left rail by the angle of attack, rolling freely with the set's wheel load. The flange
    point's Y/Q, (tan d - T/N) / (1 + (T/N) tan d) with T the creep force up the flange, is the
    ratio at which the wheel climbs; it meets Nadal's limit, where T = mu N, only as the creep force
    saturates at large angles of attack (Nadal is conservative at small ones)."""
    from railsim.contact.multipoint import LAWS, contact_forces
    from railsim.curving.steady import nadal_limit
    from railsim.report.plots import subplots

    scan = contact_forces(CLIMB_SHIFTS, 0.0, ps["Q"], mu=ps["mu"], rolling_radius="free")
    shift = float(CLIMB_SHIFTS[np.nanargmax(scan.left.points["angle"][:, 0])])
    fig, ax = subplots(figsize=(8, 5))
    rows, climb = [], {}
    for k, law in enumerate(LAWS):
        found = contact_forces(np.full(ATTACK.size, shift), ATTACK, ps["Q"], mu=ps["mu"], law=law,
                               rolling_radius="free")
        climb[law] = np.abs(found.left.fy / found.left.fz)
        angle = float(found.left.points["angle"][0, 0])
        ax.plot(ATTACK * 1e3, climb[law], "o-", ms=3, color=f"C{k}", label=f"flange point, {law}")
        rows += [(law, shift * 1e3, a * 1e3, np.degrees(angle), q) for a, q in zip(ATTACK, climb[law])]
    limit = float(nadal_limit(angle, ps["mu"]))
    ax.axhline(limit, color="C3", ls="--", lw=1.2, label=f"Nadal: {limit:.3f} ({np.degrees(angle):.1f}°, μ {ps['mu']:g})")
    ax.axhline(np.tan(angle), color="0.5", ls=":", lw=1.0, label=f"tan δ = {np.tan(angle):.3f} (no friction)")
    ax.set_xlabel("angle of attack [mrad]")
    ax.set_ylabel("Y/Q at flange climb")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(f"S1002 on UIC60 1:40, left wheel on its flange ({shift * 1e3:.1f} mm shift), {ps['Q'] / 1e3:g} kN")
    write_csv(Path(folder) / "safety_flange_climb.csv", ["law", "shift_mm", "attack_mrad", "contact_angle_deg",
                                                         "y_over_q_climb"], rows)
    kalker = climb[LAWS[0]]
    sentence = (f"At {shift * 1e3:.1f} mm the left wheel touches its rail at {np.degrees(angle):.1f}° on the flange. "
                f"Its Y/Q at climb falls from {kalker[1]:.3f} at {ATTACK[1] * 1e3:g} mrad of attack to "
                f"{kalker[-1]:.3f} at {ATTACK[-1] * 1e3:g} mrad (railsim's law), toward Nadal's {limit:.3f}: "
                "Nadal's limit assumes a saturated creep force up the flange, reached only at large angles of "
                "attack, so it is conservative at small ones.")
    outcome.figures.append((_save(fig, folder, "safety_flange_climb.png"), sentence))
    outcome.data.append("safety_flange_climb.csv")
    outcome.numbers["flange_climb"] = {"shift_mm": shift * 1e3, "contact_angle_deg": float(np.degrees(angle)),
                                       "nadal_limit": limit, "y_over_q_at_40_mrad": float(kalker[-1])}


def _curve_entry_evaluation(ps, folder, outcome):
    """The curving study's curve entry, run again, evaluated; the table in the page and as CSV."""
    from railsim.acceptance import safety

    evaluation = safety(curve_entry_run(ps))
    document = evaluation.to_dict()
    rows = [(q["quantity"], q["where"], q["value"], q["limit"], q["unit"], q["verdict"], q["source"])
            for q in document["quantities"]]
    header = ["quantity", "where", "value", "limit", "unit", "verdict", "source"]
    write_csv(Path(folder) / "safety_curve_entry.csv", header, rows)
    outcome.tables.append((f"The curve entry ({ENTRY['radius']:g} m, {ENTRY['cant'] * 1e3:g} mm cant, "
                           f"{ENTRY_SPEED * KMH:g} km/h, ERRI low) evaluated as EN 14363 processes a run: "
                           f"verdict {document['verdict']}.", header, rows))
    outcome.data.append("safety_curve_entry.csv")
    outcome.numbers["curve_entry_verdict"] = document["verdict"]
