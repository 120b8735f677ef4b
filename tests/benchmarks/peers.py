"""Work-precision of railsim's time integrator against peer solvers (issue 15, item 3; issue 32, item 1).

Every solver integrates the same generated right-hand side of the paper's car
(nonlinear model) with the same track input (``peer_cases``) over four cases:
``periodic`` (200 km/h over a 3 mm / 20 m periodic track, y_1(0) = 3 mm),
``hunting`` (230 km/h on a perfect track from y_1(0) = 5 mm), the two of issue 15,
``stiff`` (30 km/h over the periodic track, where the creep forces' fast modes
hold an explicit method to 0.27 ms steps) and ``curving`` (40 km/h over a random
track of the ERRI low spectrum, until the car runs through curves). The accuracy is
the largest |y_1 - y_1 ref| over the 2001 output samples (10 s at 200 Hz),
against DOP853 (scipy) at rtol 1e-13, atol 1e-15; CyRK's DOP853 at the same
tolerances checks the reference.

Solvers, each scanned over rtol 1e-3 ... 1e-9 with atol = ATOL_FACTOR * rtol:

- railsim: its time loops called once over the output times (``run_time_loop``): every
  method of ``railsim.time.simulate.METHODS`` but the fixed-step rk4;
- CyRK: ``nbsolve_ivp`` (numba; RK45, DOP853; it interpolates t_eval linearly
  between steps) and ``nbsolve2_ivp`` (its C++ solvers called from numba, with dense
  output: RK45, Tsit5, DOP853, Vern7, Vern8 and the implicit BDF, LSODA and Radau), the
  field as njit function or C callback. CyRK 0.20's ``nbsolve2_ivp`` (and ``pysolve_ivp``)
  take no Jacobian (its numba bridge passes none to the C++ solvers), so its implicit
  methods estimate theirs by finite differences;
- SUNDIALS CVODE through scikit-sundae: BDF and Adams, both with the generated
  Jacobian (dense linear solver);
- scipy ``solve_ivp``: LSODA, Radau and BDF with the njit field and the generated Jacobian.

Every solver is warmed up once before any timing (JIT compilation is never
timed); the runs are interleaved (one run of each solver in turn at a setting)
and each time is the median of REPEATS runs, of one only where a run takes
longer than SLOW_RUN_S. Rows: railsim's time / the fastest peer's, each solver
taking its fastest run with max |dy_1| <= ACCURACY, on every case; on the periodic
case dopri5's time / (its rhs calls x one rhs call's cost), the target row against
the rhs compiled into the loop (as dopri5's stage loop evaluates it, without a call),
and for information the same over one call of the rhs from a loop and over one call
of its vector field (the rhs with the track input, which every peer's field computes too).
"""

import time

import numpy as np

from railsim.layout import DEFAULT_VEHICLE

from .core import ROOT, BenchmarkError, Row, progress
from .rhs_cost import loop_calling
from .peer_cases import Y1, cases, field_address, field_counted, field_new, jacobian_new, python_field

RTOLS = [10.0 ** -k for k in range(3, 10)]
ATOL_FACTOR = 1e-3        # atol = 1e-3 rtol [m, rad, m/s, rad/s] for every solver
REF_RTOL, REF_ATOL = 1e-13, 1e-15
ACCURACY = 1e-6           # [m] max |dy_1| a run must reach to be compared
REPEATS = 3
SLOW_RUN_S = 1.0          # a run longer than this is not repeated at its setting
PEER_TARGET = 0.8         # railsim / best peer
OVERHEAD_TARGET = 1.3     # railsim / (rhs calls x the inlined rhs's cost)
RHS_CALLS = 300_000       # calls in the rhs cost loop
FIGURES = ("integrator_vs_best_peer_periodic", "integrator_vs_best_peer_hunting",
           "integrator_vs_best_peer_stiff", "integrator_vs_best_peer_curving", "integrator_overhead_over_rhs")
FIGURE_PATH = ROOT / "out" / "work_precision.png"


def railsim_solve(case, rtol, method):
    """railsim's kernel ``integrate`` (its passive form, as ``simulate`` runs without a damper law) over the
    case's output times, arguments as ``_run_chunks`` builds them.

    Parameters
    ----------
    case : peer_cases.Case
    rtol : float
        atol is ``ATOL_FACTOR * rtol``.
    method : str
        A key of ``railsim.time.simulate.METHODS``.

    Returns
    -------
    y1 : ndarray, shape (k,)
        y_1 at the output times reached [m].
    n_fev : int
    ok : bool
    """
    from railsim.inputs.damper_laws import no_law
    from railsim.kernels import time_loops
    from railsim.time.simulate import flange_corners, run_time_loop, step_bound

    loops = time_loops(case.params.vehicle, passive=True)
    x0, p, offsets = loops.integrate.check_run_arguments(case.x0(), case.p(), case.offsets)
    options = case.options
    status, count, _, states, _, _, _, _, n_fev = run_time_loop(
        loops, method, case.t_out(), x0, options.linear, p, options.speed, options.acceleration, case.track, offsets,
        no_law(), rtol, ATOL_FACTOR * rtol, options.substeps, options.max_wheelset_displacement, 10_000_000,
        flange_corners(case.params, options), 0.0, step_bound(p, options, method), case.design)[:9]   # h0 = 0
    return states[:count, Y1], int(n_fev), status == 0


def _cyrk(rk_method):
    """CyRK's numba ``nbsolve_ivp`` (0 RK23, 1 RK45, 2 DOP853)."""
    from CyRK import nbsolve_ivp

    from railsim.generated.paper import N_INPUTS

    def solve(case, rtol, atol=None):
        count = np.zeros(1, dtype=np.int64)
        result = nbsolve_ivp(field_counted, (0.0, case.t_out()[-1]), case.x0(),
                             args=(*case.field_args(), np.zeros(N_INPUTS), count), rtol=rtol,
                             atol=ATOL_FACTOR * rtol if atol is None else atol, rk_method=rk_method,
                             t_eval=case.t_out(), warnings=False)
        return result.y[Y1], int(count[0]), bool(result.success)
    return solve


def _cyrk_cpp(method):
    """CyRK's C++ solver called from numba (``nbsolve2_ivp``), by method name; the implicit ones (BDF, LSODA,
    Radau) with their finite-difference Jacobian, as nbsolve2_ivp passes them none."""
    from CyRK import nbsolve2_ivp

    def solve(case, rtol, atol=None):
        result = nbsolve2_ivp(field_address(), (0.0, case.t_out()[-1]), case.x0(), method=method,
                              t_eval=case.t_out(), args=case.packed_args(), rtol=rtol,
                              atol=ATOL_FACTOR * rtol if atol is None else atol)
        try:
            return result.y[Y1].copy(), None, bool(result.success)   # rhs calls not reported
        finally:
            result.free()
    return solve


def _cvode(method):
    """SUNDIALS CVODE (scikit-sundae), dense linear solver with the generated Jacobian."""
    from sksundae.cvode import CVODE

    def solve(case, rtol):
        rhsfn, jacfn = python_field(case)
        solver = CVODE(rhsfn, method=method, rtol=rtol, atol=ATOL_FACTOR * rtol, jacfn=jacfn,
                       linsolver="dense", max_num_steps=100_000)
        result = solver.solve(case.t_out(), case.x0())
        return result.y[:, Y1], int(result.nfev), bool(result.success)
    return solve


def _scipy(method, states=False):
    """scipy ``solve_ivp`` with the njit field (and its Jacobian for the implicit methods); ``states``:
    return every state, (k, n), instead of y_1."""
    from scipy.integrate import solve_ivp

    def solve(case, rtol, atol=None):
        t_out = case.t_out()
        jac = {} if method in ("RK45", "DOP853") else {"jac": jacobian_new}
        result = solve_ivp(field_new, (0.0, t_out[-1]), case.x0(), method=method, t_eval=t_out,
                           args=case.field_args(), rtol=rtol, atol=ATOL_FACTOR * rtol if atol is None else atol,
                           **jac)
        return result.y.T if states else result.y[Y1], int(result.nfev), result.status == 0
    return solve


def solvers():
    """Every solver of the scan by label: (family, solve(case, rtol) -> (y1, rhs calls or None, ok))."""
    from railsim.time.simulate import METHODS

    try:
        import CyRK  # noqa: F401
        import sksundae  # noqa: F401
    except ImportError as error:
        raise BenchmarkError(f"a peer solver is not installed ({error}): pip install -e '.[bench]' "
                             "(make bench does)") from error
    out = {f"railsim {name}": ("railsim", lambda case, rtol, name=name: railsim_solve(case, rtol, name))
           for name in METHODS if name != "rk4"}
    out.update({
        "CyRK RK45 (numba)": ("CyRK", _cyrk(1)),
        "CyRK DOP853 (numba)": ("CyRK", _cyrk(2)),
        "CyRK RK45 (C++)": ("CyRK", _cyrk_cpp("RK45")),
        "CyRK Tsit5 (C++)": ("CyRK", _cyrk_cpp("Tsit5")),
        "CyRK DOP853 (C++)": ("CyRK", _cyrk_cpp("DOP853")),
        "CyRK Vern7 (C++)": ("CyRK", _cyrk_cpp("Vern7")),
        "CyRK Vern8 (C++)": ("CyRK", _cyrk_cpp("Vern8")),
        "CyRK BDF (C++)": ("CyRK", _cyrk_cpp("BDF")),
        "CyRK LSODA (C++)": ("CyRK", _cyrk_cpp("LSODA")),
        "CyRK Radau (C++)": ("CyRK", _cyrk_cpp("Radau")),
        "CVODE BDF": ("SUNDIALS", _cvode("BDF")),
        "CVODE Adams": ("SUNDIALS", _cvode("Adams")),
        "scipy LSODA": ("scipy", _scipy("LSODA")),
        "scipy Radau": ("scipy", _scipy("Radau")),
        "scipy BDF": ("scipy", _scipy("BDF")),
    })
    return out


def references(case):
    """DOP853 at rtol 1e-13: every state by scipy (the reference), (2001, n), and y_1 by CyRK (its
    check), (2001,)."""
    ref, _, ok = _scipy("DOP853", states=True)(case, REF_RTOL, REF_ATOL)
    check, _, ok_check = _cyrk_cpp("DOP853")(case, REF_RTOL, REF_ATOL)
    if not (ok and ok_check and ref.shape[0] == check.size == case.t_out().size):
        raise BenchmarkError(f"{case.name}: a DOP853 reference run did not finish")
    return ref, check


def _timed(solve, case, rtol, ref):
    """One run: (wall time [s], max |dy_1| [m] (inf if it failed), rhs calls or None)."""
    start = time.perf_counter()
    y1, calls, ok = solve(case, rtol)
    seconds = time.perf_counter() - start
    error = float(np.max(np.abs(y1 - ref))) if ok and y1.size == ref.size else float("inf")
    return seconds, error, calls


def scan(case, table, ref):
    """Every solver at every rtol on ``case``, interleaved; a list of run dicts."""
    runs = []
    for rtol in RTOLS:
        times = {label: [] for label in table}
        results = {}
        for repeat in range(REPEATS):
            for label, (_, solve) in table.items():
                if repeat and times[label][0] > SLOW_RUN_S:
                    continue
                seconds, error, calls = _timed(solve, case, rtol, ref)
                times[label].append(seconds)
                results[label] = (error, calls)
        for label in table:
            error, calls = results[label]
            run = {"case": case.name, "solver": label, "family": table[label][0], "rtol": rtol, "error": error,
                   "seconds": float(np.median(times[label])), "repeats": len(times[label]), "rhs_calls": calls}
            runs.append(run)
            progress(f"{case.name:8s} {label:18s} rtol {rtol:7.0e}  max|dy_1| {error:9.2e} m  "
                     f"{run['seconds'] * 1e3:9.1f} ms  rhs calls {calls if calls is not None else '-':>9}"
                     f"  ({run['repeats']} run{'s' if run['repeats'] > 1 else ''})")
    return runs


def fastest_accurate(runs):
    """Each solver's fastest run with max |dy_1| <= ACCURACY, by label (solvers that reach it)."""
    best = {}
    for run in runs:
        if run["error"] <= ACCURACY and (run["solver"] not in best or run["seconds"] < best[run["solver"]]["seconds"]):
            best[run["solver"]] = run
    return best


def rhs_cost(case, ref_states, inlined=False):
    """Seconds per call of the generated rhs in an njit loop over the reference run's states: called,
    or compiled into the loop (``inlined``, as dopri5's stage loop has it, ``integrate.stage_field``)."""
    import numba

    from railsim.generated.paper import N_INPUTS, rhs

    from .peer_cases import inputs_at

    t_out = case.t_out()
    inputs = np.zeros((t_out.size, N_INPUTS))
    for k, t in enumerate(t_out):  # railsim's inputs at the output times (track, designed curve)
        inputs_at(t, case.speed, case.track.kind, case.track.coeffs, case.track.samples, case.places(), inputs[k])
    states, out, p = np.ascontiguousarray(ref_states), np.empty(ref_states.shape[1]), case.p()
    loop = loop_calling(numba.njit(error_model="numpy", inline="always")(rhs.py_func), error_model="numpy") \
        if inlined else loop_calling(rhs)
    return _seconds_per_call(loop, (states, np.full(t_out.size, case.speed), inputs, p, out))


def _seconds_per_call(loop, args):
    """Best of 5 runs of ``loop(*args, RHS_CALLS)`` after a compiling call, per call [s]."""
    loop(*args, 1000)   # compile
    best = float("inf")
    for _ in range(5):
        start = time.perf_counter()
        loop(*args, RHS_CALLS)
        best = min(best, time.perf_counter() - start)
    return best / RHS_CALLS


def field_cost(case, ref_states):
    """Seconds per call of railsim's vector field (the generated rhs with the track input under every
    wheelset, ``integrate.vector_field``) in an njit loop over the reference run's states and times."""
    import numba

    from railsim.generated.paper import N_DAMPERS, N_INPUTS
    from railsim.inputs.damper_laws import no_law, work_array
    from railsim.kernels import passive_integrator
    from railsim.refcount import borrowed

    vector_field = passive_integrator(case.params.vehicle).vector_field
    law_kind = no_law()[0]

    @numba.njit
    def loop(times, states, p, v, kind, coeffs, samples, places, rates, work, u, out, calls):
        # Views without reference counts, as the time loop passes them (railsim.refcount); Python holds
        # the owners through the call.
        states, p, coeffs, samples, places = borrowed(states), borrowed(p), borrowed(coeffs), borrowed(samples), \
            borrowed(places)
        rates, work, u, out = borrowed(rates), borrowed(work), borrowed(u), borrowed(out)
        acc = 0.0
        m = states.shape[0]
        for k in range(calls):
            s = k % m
            vector_field(times[s], states[s], False, p, v, 0.0, kind, coeffs, samples, places, law_kind, rates, work,
                         u, out)
            acc += out[17 + k % 17]
        return acc

    track = case.track
    args = (case.t_out(), np.ascontiguousarray(ref_states), case.p(), case.speed, track.kind, track.coeffs,
            track.samples, case.places(), np.zeros(N_DAMPERS),
            work_array(DEFAULT_VEHICLE),
            np.zeros(N_INPUTS), np.empty(ref_states.shape[1]))
    return _seconds_per_call(loop, args)


def figure(all_runs, path=FIGURE_PATH):
    """Error against time, log-log, one line per solver, one panel per case."""
    from matplotlib import colormaps

    from railsim.report.plots import save_figure, subplots

    colours = colormaps["tab20"]  # a colour for each peer

    names = list(dict.fromkeys(run["case"] for run in all_runs))
    fig, axes = subplots(1, len(names), figsize=(6 * len(names), 4.8), squeeze=False)
    for ax, name in zip(axes[0], names):
        runs = [run for run in all_runs if run["case"] == name]
        ours = theirs = 0
        for label in dict.fromkeys(run["solver"] for run in runs):
            mine = [run for run in runs if run["solver"] == label and np.isfinite(run["error"])]
            if mine and mine[0]["family"] == "railsim":   # railsim's methods: black, one dash pattern each
                style, ours = {"lw": 2.5, "color": "k", "ls": ("-", "--", ":", "-.")[ours % 4]}, ours + 1
            else:
                style, theirs = {"lw": 1.2, "ls": "-", "color": colours(theirs % 20)}, theirs + 1
            ax.loglog([run["seconds"] * 1e3 for run in mine], [run["error"] for run in mine], marker="o", ms=3,
                      label=label, **style)
        ax.axhline(ACCURACY, color="0.5", ls="--", lw=0.8)
        ax.set(title=name, xlabel="wall time of one run [ms]", ylabel="max |y_1 - y_1 ref| [m]")
        ax.grid(True, which="major", lw=0.3)
    axes[0][0].legend(fontsize=8)
    path.parent.mkdir(parents=True, exist_ok=True)
    return save_figure(fig, path)


def overhead_rows(case, railsim, reference):
    """dopri5's fastest run over its rhs calls x one rhs evaluation (the explicit loop, whose cost
    besides the rhs is the loop's own; an implicit method's goes to its linear algebra): the target row
    ``integrator_overhead_over_rhs`` against the rhs compiled into an njit loop (as dopri5's stage loop
    evaluates it, without a call), and for information against the rhs called from a loop and against
    one call of the vector field.

    Parameters
    ----------
    case : peer_cases.Case
    railsim : dict
        dopri5's fastest accurate run (``fastest_accurate``).
    reference : ndarray, shape (k, n)
        The reference run's states, over which the cost loops evaluate.

    Returns
    -------
    list of Row
    """
    calls = railsim["rhs_calls"]
    rows = []
    for figure_name, target, per_call, what in (
            ("integrator_overhead_over_rhs", ("<=", OVERHEAD_TARGET), rhs_cost(case, reference, inlined=True),
             "the generated rhs compiled into an njit loop, as into dopri5's stage loop, without a call's cost"),
            ("integrator overhead over the rhs called in a loop", ("", None), rhs_cost(case, reference),
             "the generated rhs called from an njit loop, one call per evaluation (dopri5's stage loop inlines it)"),
            ("integrator overhead over the vector field (rhs and track input)", ("", None),
             field_cost(case, reference), "the rhs with the four wheelsets' track input, as every peer's field "
             "computes it too")):
        over = railsim["seconds"] / (calls * per_call)
        progress(f"periodic: {figure_name}: {per_call * 1e9:.0f} ns a call -> overhead {over:.2f}")
        rows.append(Row(figure_name, over, "x", *target,
                        note=f"{_describe(railsim)}, {calls} rhs calls x {per_call * 1e9:.0f} ns: {what} (over the "
                             f"reference run's {reference.shape[0]} states)"))
    return rows


def _describe(run):
    return f"{run['solver']} at rtol {run['rtol']:.0e} ({run['seconds'] * 1e3:.1f} ms, max|dy_1| {run['error']:.1e} m)"


def bench_peers():
    """Work-precision of railsim's integrator against CyRK, SUNDIALS CVODE and scipy on four cases."""
    start = time.perf_counter()
    table = solvers()
    every = cases()
    progress(f"warming up {len(table)} solvers (JIT compilation, not timed)")
    for label, (_, solve) in table.items():
        solve(every["periodic"], RTOLS[0])
    all_runs, rows = [], []
    rule = f"atol = {ATOL_FACTOR:g} rtol; median of up to {REPEATS} interleaved runs after warm-up"
    for name, case in every.items():
        reference, check = references(case)
        ref = reference[:, Y1]
        progress(f"{name}: {case.description}; reference DOP853 rtol {REF_RTOL:g}: scipy and CyRK differ by "
                 f"{np.max(np.abs(ref - check)):.1e} m in y_1")
        runs = scan(case, table, ref)
        all_runs += runs
        best = fastest_accurate(runs)
        ours = [run for run in best.values() if run["family"] == "railsim"]
        peers = [run for run in best.values() if run["family"] != "railsim"]
        unreached = [label for label in table if label not in best]
        if unreached:
            progress(f"{name}: never within {ACCURACY:g} m: {', '.join(unreached)}")
        if not ours or not peers:
            raise BenchmarkError(f"{name}: {'railsim' if not ours else 'no peer'} reached max |dy_1| <= "
                                 f"{ACCURACY:g} m at rtol >= {RTOLS[-1]:g}")
        railsim, peer = min(ours, key=lambda r: r["seconds"]), min(peers, key=lambda r: r["seconds"])
        ratio = railsim["seconds"] / peer["seconds"]
        progress(f"{name}: {_describe(railsim)} / best peer {_describe(peer)} = {ratio:.2f}")
        rows.append(Row(f"integrator_vs_best_peer_{name}", ratio, "x", "<=", PEER_TARGET,
                        f"{case.description}; fastest runs with max |dy_1| <= {ACCURACY:g} m: "
                        f"{_describe(railsim)} against the best peer, {_describe(peer)}; {rule}"))
        if name == "periodic":
            rows += overhead_rows(case, best["railsim dopri5"], reference)
    path = figure(all_runs)
    progress(f"wrote {path.relative_to(ROOT)}; {time.perf_counter() - start:.0f} s in all")
    return rows

