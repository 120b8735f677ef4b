"""``python -m tests.bitwise``: fingerprints of the time loops' results, to show a restructuring
changes no bit.

Prints one line per run: the method, the damper law, the track and the sha256 of the states (or of
the shooting flow's end state and monodromy matrix). Run it before and after a change, each time
from a fresh compiled-code cache (``NUMBA_CACHE_DIR`` pointing to an empty folder: the compiled code
must not depend on what an earlier process cached), and compare the two outputs with ``diff``. The
fingerprints are of this machine: another CPU may vectorize the sums in another order, so they are
not kept as test oracles.
"""

import hashlib

import numpy as np

from railsim import Vehicle
from railsim.inputs.damper_laws import DamperLaw
from railsim.inputs.track import make_track
from railsim.parameters import load_parameter_set
from railsim.time.simulate import SimulationOptions, simulate

METHODS = ("dopri5", "dop853", "rk4", "rosenbrock", "bdf")
TRACKS = {"psd": {"spectrum": "erri-low", "seed": 1, "track_length": 600.0},
          "periodic": {"amplitude": 0.003, "wavelength": 20.0}}


def fingerprint(*arrays):
    """sha256 (16 hex digits) of the arrays' bytes, in order."""
    digest = hashlib.sha256()
    for array in arrays:
        digest.update(np.ascontiguousarray(array).tobytes())
    return digest.hexdigest()[:16]


def runs():
    """(label, fingerprint) of every run: each method passive and with balance logic on each track, on
    cones and on flange contact (y_1(0) = 12 mm), and the shooting flow with its variational equations."""
    params = load_parameter_set()
    for track_kind, options in TRACKS.items():
        track = make_track(track_kind, **options)
        for method in METHODS:
            for damper in (None, DamperLaw("balance-logic")):
                for y0 in (0.003, 0.012):
                    run = simulate(params, SimulationOptions(speed=50.0, duration=2.0, method=method,
                                                             initial={"y_1": y0}), track=track, damper=damper)
                    label = f"{method} {'balance-logic' if damper else 'passive'} {track_kind} y_1(0)={y0}"
                    yield label, fingerprint(run.q, run.time)
    x0 = SimulationOptions(speed=58.0, duration=1.0, initial={"y_1": 0.004}).initial_state(params.vehicle)
    flow = params.vehicle.kernels.shooting.flow
    status, x_end, _, monodromy, sensitivity, _, _ = flow(x0, 0.17, 58.0, params.vector(), 1e-9, 1e-12, True, 0.05,
                                                          1_000_000)
    yield f"shooting flow (status {status})", fingerprint(x_end, monodromy, sensitivity)


def main():
    Vehicle.load()  # the paper's car
    for label, value in runs():
        print(f"{value}  {label}", flush=True)


if __name__ == "__main__":
    main()
