"""A nonlinear time run against a newcomer's sympy ``lambdify`` + scipy ``solve_ivp`` baseline (issue 3).

The case: 10 s at 200 km/h over a periodic track (eta0 = 3 mm, L = 20 m),
output at 200 Hz, y_1(0) = 3 mm, dopri5 / RK45 at rtol 1e-6, atol 1e-9.

The baseline is written the way a newcomer would: the symbolic nonlinear
x' = [q', M^-1 F] (34 x 1) with the numeric parameters substituted, turned
into a numpy function by ``sympy.lambdify``, wrapped in a Python function that
computes the track input eta_i(t) = eta0 cos(2 pi (v t + x_i) / L), and handed
to ``scipy.integrate.solve_ivp(method="RK45")``. Building it (Lagrange's
equations, ``subs``, ``lambdify``) takes seconds and is not timed: only the
``solve_ivp`` call is.
"""

import time

import numpy as np

from .core import BenchmarkError, Row, best_of, progress

SPEED_KMH = 200.0
DURATION = 10.0          # [s]
SAMPLE_RATE = 200.0      # [Hz]
RTOL, ATOL = 1e-6, 1e-9
Y1_0 = 0.003             # [m] initial lateral displacement of wheelset 1
AMPLITUDE, WAVELENGTH = 0.003, 20.0   # [m] periodic track
REPEATS = 5              # railsim runs after warm-up
SHORT_DURATION = 1.0     # [s] baseline probe; also the scaled figure if the full run is too long
BASELINE_BUDGET_S = 60.0  # at most this long on full 10 s baseline runs (else scale the 1 s run)
# Both integrators hold the local error of every step to rtol |x| + atol (rtol 1e-6 of a
# y_1 of ~ 9 mm is ~ 1e-8 m, atol 1e-9 m). The run is damped (below the critical speed,
# forced by the track), so local errors do not grow: the two answers differ by far less
# than 1e-5 m. 1e-5 m is ~ 0.1 % of the motion, well below what a different model or a
# wrong track input (phase, offsets, a parameter) would give (millimetres).
Y1_TOLERANCE = 1e-5      # [m] max |y_1 railsim - y_1 baseline|
RATIO_TARGET = 100.0     # baseline / railsim
TIME_TARGET_S = 0.1


def _baseline(ps, speed):
    """The newcomer's x'(t, x) for solve_ivp and the state names in its order."""
    import sympy

    from railsim.codegen.lagrange import form_lagranges_equations
    from railsim.codegen.linearize import first_order, nonlinear_forcing
    from railsim.model.functions import safe_hypot
    from railsim.model.vehicles import build_model

    model = build_model()
    eom = form_lagranges_equations(model)
    f = first_order(eom, nonlinear_forcing(model, eom))
    numeric = {symbol: ps.values[name] for name, symbol in model.parameters.items() if name in ps.values}
    numeric[model.v] = speed                       # constant speed: substituted as well
    curve = [symbol for _, kappa, cant, _ in model.curves for symbol in (kappa, cant)]
    numeric.update(dict.fromkeys(curve, 0))         # straight track: the curve's inputs are 0
    f = f.subs(numeric)
    states, inputs = [*eom.q, *eom.qd], [u for u in model.inputs if u not in curve]
    left = f.free_symbols - set(states) - set(inputs)
    if left:
        raise BenchmarkError(f"baseline x' still holds symbols after substitution: {sorted(map(str, left))}")
    f_numeric = sympy.lambdify([*states, *inputs], f, modules=[{"SafeHypot": safe_hypot}, "numpy"])

    l, a = ps["l"], ps["a"]
    x_i = np.array([l + a, l - a, -l + a, -l - a])

    def rhs(t, x):
        eta = AMPLITUDE * np.cos(2.0 * np.pi * (speed * t + x_i) / WAVELENGTH)
        return np.ravel(f_numeric(*x, *eta, 0.0, 0.0))

    return rhs, [str(s) for s in states]


def _solve_baseline(rhs, x0, duration):
    """One solve_ivp run; (wall time [s], solution)."""
    from scipy.integrate import solve_ivp

    count = int(round(duration * SAMPLE_RATE))
    t_eval = np.linspace(0.0, count / SAMPLE_RATE, count + 1)
    start = time.perf_counter()
    solution = solve_ivp(rhs, (0.0, t_eval[-1]), x0, method="RK45", rtol=RTOL, atol=ATOL, t_eval=t_eval)
    seconds = time.perf_counter() - start
    if solution.status != 0:
        raise BenchmarkError(f"baseline solve_ivp over {duration:g} s failed: {solution.message}")
    return seconds, solution


def _agreement(result, solution, index):
    """Max |y_1| difference [m] of railsim and the baseline over the baseline's samples."""
    k = solution.t.size
    if not np.allclose(result.time[:k], solution.t, rtol=0.0, atol=1e-12):
        raise BenchmarkError("railsim and the baseline were sampled at different times")
    return float(np.max(np.abs(result.q[:k, index] - solution.y[index])))


def bench_simulation():
    """Nonlinear 10 s run at 200 km/h, periodic track: railsim against lambdify + solve_ivp RK45."""
    from railsim.layout import sidecar
    from railsim.parameters import load_parameter_set
    from railsim.time.simulate import SimulationOptions, simulate
    from railsim.inputs.track import PeriodicTrack

    ps = load_parameter_set()
    speed = SPEED_KMH / 3.6
    options = SimulationOptions(speed=speed, duration=DURATION, sample_rate=SAMPLE_RATE, rtol=RTOL, atol=ATOL,
                                initial={"y_1": Y1_0})
    track = PeriodicTrack(amplitude=AMPLITUDE, wavelength=WAVELENGTH)

    progress("warming up railsim (compile / load cache)")
    result = simulate(ps, options, track)
    if result.status != 0:
        raise BenchmarkError(f"railsim run did not finish: {result.message}")
    times = best_of(lambda: simulate(ps, options, track), REPEATS)
    railsim = min(times)
    progress(f"railsim best {railsim * 1e3:.1f} ms over {REPEATS} runs ({result.n_steps} steps, "
             f"{result.n_fev} rhs calls)")

    progress("building the baseline: Lagrange's equations, subs, lambdify (not timed)")
    start = time.perf_counter()
    rhs, names = _baseline(ps, speed)
    build = time.perf_counter() - start
    if names != list(sidecar()["states"]):
        raise BenchmarkError("baseline state order differs from railsim's")
    x0 = options.initial_state()
    index = names.index("y_1")
    progress(f"built in {build:.1f} s; probing solve_ivp over {SHORT_DURATION:g} s")
    short, solution = _solve_baseline(rhs, x0, SHORT_DURATION)
    estimate = short * DURATION / SHORT_DURATION
    progress(f"{short:.2f} s for {SHORT_DURATION:g} s ({solution.nfev} rhs calls): ~{estimate:.0f} s expected "
             f"for {DURATION:g} s")
    if estimate <= BASELINE_BUDGET_S:
        runs = 2 if 2 * estimate <= BASELINE_BUDGET_S else 1
        baseline = float("inf")
        for _ in range(runs):
            seconds, solution = _solve_baseline(rhs, x0, DURATION)
            baseline = min(baseline, seconds)
        how = f"best of {runs} solve_ivp run{'s' if runs > 1 else ''} over {DURATION:g} s"
        label = f"{DURATION:g} s"
    else:
        baseline = estimate
        how = f"one {SHORT_DURATION:g} s solve_ivp run scaled linearly to {DURATION:g} s"
        label = f"{SHORT_DURATION:g} s run scaled to {DURATION:g} s"
    progress(f"baseline {baseline:.2f} s ({how}, {solution.nfev} rhs calls)")

    worst = _agreement(result, solution, index)
    progress(f"max |y_1 railsim - y_1 baseline| = {worst:.2e} m over {solution.t[-1]:g} s "
             f"(allowed {Y1_TOLERANCE:g} m)")
    if not worst <= Y1_TOLERANCE:
        raise BenchmarkError(f"railsim and the baseline disagree: max |y_1 difference| {worst:.3e} m > "
                             f"{Y1_TOLERANCE:g} m; they do not solve the same problem, no ratio is reported")

    ratio = baseline / railsim
    progress(f"ratio {ratio:.0f}")
    case = (f"{SPEED_KMH:g} km/h, periodic track {AMPLITUDE * 1e3:g} mm / {WAVELENGTH:g} m, "
            f"{SAMPLE_RATE:g} Hz output, rtol {RTOL:g}, atol {ATOL:g}")
    note_railsim = f"best of {REPEATS} runs after warm-up; {case}"
    note_baseline = (f"{how}; sympy build + lambdify ({build:.1f} s) not timed; y_1 agrees with railsim "
                     f"to {worst:.1e} m; {case}")
    return [
        Row("nonlinear 10 s run, baseline (lambdify + solve_ivp RK45, build not timed) / railsim",
            ratio, "x", ">=", RATIO_TARGET, f"railsim {note_railsim}; baseline {note_baseline}"),
        Row("nonlinear 10 s run, railsim (after warm-up)", railsim, "s", "<", TIME_TARGET_S, note_railsim),
        Row(f"nonlinear 10 s run, baseline lambdify + solve_ivp RK45 ({label}, build not timed)",
            baseline, "s", note=note_baseline),
    ]
