"""The four cases of the peer benchmark (issues 15 and 32) and the vector field every peer solver gets.

Each case is the paper's car (Table 1), nonlinear model, 10 s with output at
200 Hz; the field is the generated ``railsim.generated.paper.rhs`` with the
track input under wheelset i, eta(v t + offsets[i]), and on a designed track
each body's curvature and cant, computed by railsim's own ``wheelset_inputs``
and ``designed_inputs`` from the run's placement rows (the same inputs
railsim's integrator computes in ``vector_field``); the damper inputs stay 0
(the passive car). The functions
below wrap that one field for each peer's calling convention: numba for CyRK,
Python-callable njit functions for scipy and SUNDIALS.
"""

from dataclasses import dataclass

import numba
import numpy as np
from numba import carray

import railsim.generated.paper as model
from railsim.inputs.geometry import designed_inputs
from railsim.inputs.track import placement, wheelset_inputs
from railsim.time.records import STRAIGHT

N = model.N_STATES
DURATION = 10.0        # [s]
SAMPLE_RATE = 200.0    # [Hz]: 2001 output samples
Y1 = list(model.STATES).index("y_1")   # the accuracy measure: the leading wheelset's lateral displacement
ARG_HEAD = 6           # CyRK's C++ solver takes doubles only: [v, kind, c0, c1, n_samples, n_rows, places, p, samples]
CURVING_SPEED = 40.0   # [km/h]
CURVING_TRACK = {"spectrum": "erri-low", "seed": 1, "track_length": 200.0}   # [m]: the 111 m run and more
# The 250 m curve the 111 m run enters: 15 m of straight, 30 m transitions, 60 m of arc, 60 mm of cant
# (balance at 36 km/h); the wheelsets run on the flange in the arc (pure rolling needs 9.4 mm, the flange
# is at 9.1 mm).
CURVING_CURVE = {"radius": 250.0, "cant": 0.06, "transition": 30.0, "curve_length": 60.0, "straight_before": 15.0}


@dataclass(frozen=True)
class Case:
    """One benchmark run: the car, its speed, track and initial state.

    Attributes
    ----------
    name : str
    params : ParameterSet
    options : SimulationOptions
        Speed, duration, sample rate, initial state and the nonlinear model.
    track : track object of ``railsim.inputs.track``
    offsets : ndarray, shape (n_wheelsets,)
        The track's offsets of the wheelsets [m].
    description : str
    design : ndarray, shape (d, 3)
        The designed track's rows (``railsim.inputs.geometry.design_rows``; none on straight track).
    """

    name: str
    params: object
    options: object
    track: object
    offsets: np.ndarray
    description: str
    design: np.ndarray

    @property
    def speed(self):
        return self.options.speed

    def t_out(self):
        """Output times [s], ndarray (2001,)."""
        return self.options.output_times()

    def x0(self):
        return self.options.initial_state()

    def p(self):
        return self.params.vector()

    def places(self):
        """The run's placement rows, ndarray (w + d, 4) (``railsim.inputs.track.placement``)."""
        return placement(self.track.kind, self.track.coeffs, self.offsets, self.design)

    def field_args(self):
        """The arguments of ``field`` after (t, x): (v, kind, coeffs, samples, places, p)."""
        return (float(self.speed), int(self.track.kind), self.track.coeffs, self.track.samples, self.places(),
                self.p())

    def packed_args(self):
        """``field_args`` as one float64 array for CyRK's C++ solver: [v, kind, coeffs (2, zero-padded),
        number of samples, number of placement rows], the rows, p, then the track's samples (none but a
        sampled track's)."""
        coeffs = np.zeros(2)
        coeffs[:self.track.coeffs.size] = self.track.coeffs
        places = self.places()
        head = [self.speed, self.track.kind, *coeffs, self.track.samples.size, places.shape[0]]
        return np.concatenate([head, places.ravel(), self.p(), self.track.samples])


def cases():
    """The cases by name: ``periodic`` and ``hunting`` (issue 15's), ``stiff`` and ``curving`` (issue 32's:
    40 km/h into a 250 m curve with transitions over a random track from the ERRI low spectrum)."""
    from railsim.inputs.geometry import DesignedTrack, design_rows
    from railsim.inputs.track import FlatTrack, PeriodicTrack, make_track
    from railsim.layout import generated, wheelset_positions
    from railsim.parameters import load_parameter_set
    from railsim.time.simulate import SimulationOptions

    ps = load_parameter_set()
    runs = {
        "periodic": (200.0, PeriodicTrack(amplitude=0.003, wavelength=20.0), 0.003,
                     "200 km/h, periodic track 3 mm / 20 m, y_1(0) = 3 mm"),
        "hunting": (230.0, FlatTrack(), 0.005,
                    "230 km/h (above the 215 km/h linear critical speed), straight perfect track, y_1(0) = 5 mm"),
        "stiff": (30.0, PeriodicTrack(amplitude=0.003, wavelength=20.0), 0.003,
                  "30 km/h (creep forces' fastest mode -1.2e4 1/s), periodic track 3 mm / 20 m, y_1(0) = 3 mm"),
        "curving": (CURVING_SPEED, make_track("psd", **CURVING_TRACK), 0.0,
                    f"{CURVING_SPEED:g} km/h into a {CURVING_CURVE['radius']:g} m curve "
                    f"({CURVING_CURVE['cant'] * 1e3:g} mm cant, {CURVING_CURVE['transition']:g} m transitions) "
                    f"over a random track (ERRI low, seed {CURVING_TRACK['seed']}), y_1(0) = 0"),
    }
    positions = np.empty(model.N_CURVE_BODIES)
    generated(ps.vehicle).body_positions(ps.vector(), positions)
    curve = design_rows(DesignedTrack.curve(**CURVING_CURVE), positions)
    out = {}
    for name, (kmh, track, y1, description) in runs.items():
        options = SimulationOptions(speed=kmh / 3.6, duration=DURATION, sample_rate=SAMPLE_RATE,
                                    initial={"y_1": y1})
        offsets = np.asarray(track.offsets(wheelset_positions(ps)), dtype=float)
        if track.samples.size:
            track.check_run_length(options.speed * DURATION)
        out[name] = Case(name, ps, options, track, offsets, description, curve if name == "curving" else STRAIGHT)
    return out


@numba.njit
def inputs_at(t, v, kind, coeffs, samples, places, u):
    """The track's inputs at t into ``u``: railsim's own, as ``vector_field`` computes them."""
    wheelset_inputs(kind, coeffs, samples, places, v * t, model.TRACK_INPUTS, u)
    if places.shape[0] > model.N_WHEELSETS:
        designed_inputs(places, model.N_WHEELSETS, model.N_CURVE_BODIES, v * t, model.CURVATURE_INPUTS,
                        model.CANT_INPUTS, u)


@numba.njit
def field(t, x, v, kind, coeffs, samples, places, p, u, out):
    """x' of the nonlinear model into ``out``; ``u`` (n_inputs,) receives the track inputs
    (its damper entries stay as given: 0)."""
    inputs_at(t, v, kind, coeffs, samples, places, u)
    model.rhs(t, x, v, p, u, out)


@numba.njit
def field_jacobian(t, x, v, kind, coeffs, samples, places, p, u, J):
    """d(x')/dx of the nonlinear model into ``J`` (n, n)."""
    inputs_at(t, v, kind, coeffs, samples, places, u)
    model.jacobian(t, x, v, p, u, J)


@numba.njit
def field_new(t, x, v, kind, coeffs, samples, places, p):
    """x' as a new array: ``fun(t, y, *args)`` of scipy's ``solve_ivp``."""
    out = np.empty(N)
    field(t, x, v, kind, coeffs, samples, places, p, np.zeros(model.N_INPUTS), out)
    return out


@numba.njit
def jacobian_new(t, x, v, kind, coeffs, samples, places, p):
    """d(x')/dx as a new array: ``jac(t, y, *args)`` of scipy's ``solve_ivp``."""
    J = np.empty((N, N))
    field_jacobian(t, x, v, kind, coeffs, samples, places, p, np.zeros(model.N_INPUTS), J)
    return J


@numba.njit
def field_counted(t, x, v, kind, coeffs, samples, places, p, u, count):
    """x' as a new array for CyRK's ``nbsolve_ivp`` (``diffeq(t, y, *args)``); counts its calls in
    ``count[0]`` (nbsolve_ivp does not report them)."""
    count[0] += 1
    out = np.empty(N)
    field(t, x, v, kind, coeffs, samples, places, p, u, out)
    return out


def _field_cfunc(dy, t, y, args):
    """x' for CyRK's C++ solver: ``void(double* dy, double t, double* y, double* args)``, the
    arguments packed by ``Case.packed_args``."""
    head = carray(args, (ARG_HEAD,))
    n_samples, rows = int(head[4]), int(head[5])
    start = ARG_HEAD + 4 * rows  # the parameters' first index
    a = carray(args, (start + model.N_PARAMETERS + n_samples,))
    u = np.zeros(model.N_INPUTS)
    field(t, carray(y, (N,)), a[0], int(a[1]), a[2:4], a[start + model.N_PARAMETERS:],
          a[ARG_HEAD:start].reshape((rows, 4)), a[start:start + model.N_PARAMETERS], u, carray(dy, (N,)))


_address = []


def field_address():
    """Address of ``_field_cfunc`` compiled as CyRK's C callback (compiled on first use)."""
    if not _address:
        from CyRK import nb_diffeq_addr
        _address.append(nb_diffeq_addr(_field_cfunc))
    return _address[0]


def python_field(case):
    """(rhsfn(t, y, yp), jacfn(t, y, yp, J)) for SUNDIALS through scikit-sundae: Python functions
    calling the njit field in place."""
    args = case.field_args()
    u = np.zeros(model.N_INPUTS)

    def rhsfn(t, y, yp):
        field(t, y, *args, u, yp)

    def jacfn(t, y, yp, J):
        field_jacobian(t, y, *args, u, J)

    return rhsfn, jacfn
