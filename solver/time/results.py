"""The result of a time response: named signals, exports (CSV, .npz, .mat) and figures."""

import json
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from railsim.layout import coordinates, sidecar
from railsim.output import check_output_path, write_arrays, write_csv
from railsim.time.wheel_rail import SIGNALS, contact_columns, wheel_rail_signals

SUFFIXES = (".csv", ".npz", ".mat")
EXPORT_BYTES_PER_SAMPLE = 6000  # peak memory of ``save`` per sample: the table (up to 150 columns), CSV text, bytes [B]
PLOT_BYTES_PER_SAMPLE = 1000  # ... of a response figure's lines [B]


@dataclass(frozen=True)
class SimulationResult:
    """Time, the vehicle's n coordinates, their velocities and accelerations, inputs and provenance.

    Attributes
    ----------
    time : ndarray, shape (k,)
        [s].
    q, qd, qdd : ndarray, shape (k, n)
        Coordinates [m, rad], velocities and accelerations, in the vehicle's order
        (``railsim.coordinates(vehicle)``; the paper's 17 of docs/model.md).
    internal : ndarray, shape (k, n_z)
        The internal coordinates [m] (a yaw damper's own stroke, ``z_yd1``); n_z = 0 for most vehicles.
    track : ndarray, shape (k, n_wheelsets)
        Track lateral deviation under each wheelset [m].
    damper_force : ndarray, shape (k, n_dampers)
        Force of each bogie's secondary lateral damper pair from its control law [N]
        (0 with the model's own passive damper, which acts through rho_cy).
    damper : str
        The damper law's name, or "model".
    speed : ndarray, shape (k,)
        [m/s].
    status : int
        0 on success (``railsim.time.status``).
    message : str
    t_end : float
        The end of the run, or the time it diverged [s].
    params : ParameterSet
    options : dict
        The SimulationOptions that produced it.
    track_description : dict
    n_steps, n_rejected, n_fev : int
        Accepted and rejected steps (a step retried to end on a flange corner counts as
        rejected), right-hand-side evaluations.
    fixed_step : dict or None
        rk4: its substeps per sample, step [s] and stability limit (``railsim.time.simulate.FixedStep``).
    error_check : dict or None
        The estimate of the global error by a more accurate run (``railsim.time.simulate.ErrorCheck``).
    inputs : ndarray, shape (k, n_inputs) or None
        Every input of the generated model at each sample (the track, the dampers' forces, the
        designed track under each body): what `wheel_rail` evaluates the wheel-rail forces with.
    """

    time: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    internal: np.ndarray
    track: np.ndarray
    damper_force: np.ndarray
    damper: str
    speed: np.ndarray
    status: int
    message: str
    t_end: float
    params: object
    options: dict
    track_description: dict
    n_steps: int = 0
    n_rejected: int = 0
    n_fev: int = 0
    fixed_step: dict = None
    error_check: dict = None
    inputs: np.ndarray = None

    @cached_property
    def wheel_rail(self):
        """Each wheel's forces at every sample (``railsim.time.wheel_rail.SIGNALS``): dict of name to
        ndarray, shape (k, n_wheelsets); empty without recorded inputs."""
        if self.inputs is None:
            return {}
        states = np.column_stack([self.q, self.qd, self.internal])
        return wheel_rail_signals(contact_columns(self.params, states, self.speed, self.inputs))

    @property
    def distance(self):
        """s = v0 t + a t^2 / 2 [m] at each sample, where the run reads the track (shape (k,))."""
        t = self.time
        return self.options["speed"] * t + 0.5 * self.options["acceleration"] * t * t

    def _curve_inputs(self):
        """(name, unit, column) of each body's curvature and cant inputs, where a designed track was run."""
        if self.inputs is None or "design" not in self.track_description:
            return []
        return [(entry["name"], entry["unit"], k) for k, entry in enumerate(sidecar(self.params.vehicle)["inputs"])
                if entry["kind"] in ("curvature", "cant")]

    def _wheel_rail_columns(self):
        """(name, unit, description, values) of every wheel-rail signal, wheelset by wheelset."""
        signals = self.wheel_rail
        return [(f"{name}_{i + 1}", unit, f"{what}, wheelset {i + 1}", signals[name][:, i])
                for i in range(self.track.shape[1]) if signals for name, (unit, what) in SIGNALS.items()]

    @property
    def success(self):
        """True if the run reached its end (``status`` 0)."""
        return self.status == 0

    def __getitem__(self, name):
        """A signal by name: ``"y_1"``, ``"y_1_d"`` (velocity), ``"y_1_dd"`` (acceleration), ``"eta_1"``."""
        names = coordinates(self.params.vehicle)
        for suffix, array in (("_dd", self.qdd), ("_d", self.qd), ("", self.q)):
            base = name[: -len(suffix)] if suffix and name.endswith(suffix) else name
            if (suffix == "" or name.endswith(suffix)) and base in names:
                return array[:, names.index(base)]
        if name in self._internal_names():
            return self.internal[:, self._internal_names().index(name)]
        if name.startswith("eta_") and name[4:].isdigit() and 1 <= int(name[4:]) <= self.track.shape[1]:
            return self.track[:, int(name[4:]) - 1]
        if name == "distance":
            return self.distance
        for signal, _, _, values in self._wheel_rail_columns():
            if signal == name:
                return values
        for signal, _, k in self._curve_inputs():
            if signal == name:
                return self.inputs[:, k]
        raise KeyError(f"no signal '{name}'; expected a coordinate (y_1), velocity (y_1_d), "
                       "acceleration (y_1_dd), track input (eta_1), distance or a wheel-rail force (Y_left_1)")

    def columns(self):
        """Column names and the (k, c) table used by every export."""
        names = coordinates(self.params.vehicle)
        wheel_rail, curve = self._wheel_rail_columns(), self._curve_inputs()
        header = (["time", "speed"] + list(names) + [f"{n}_d" for n in names] + [f"{n}_dd" for n in names]
                  + self._internal_names() + [f"eta_{i}" for i in range(1, self.track.shape[1] + 1)]
                  + ["distance"] + [c[0] for c in wheel_rail] + [c[0] for c in curve])
        table = np.column_stack([self.time, self.speed, self.q, self.qd, self.qdd, self.internal, self.track,
                                 self.distance, *(c[3] for c in wheel_rail), *(self.inputs[:, c[2]] for c in curve)])
        return header, table

    def _internal_names(self):
        return list(sidecar(self.params.vehicle)["internal"])

    def metadata(self):
        """JSON-ready provenance: parameters, the vehicle's form and its contact tables, options, track, status."""
        return {
            **self.params.provenance(), "parameters": self.params.values,
            "options": self.options, "track": self.track_description,
            "status": self.status, "message": self.message, "t_end": self.t_end,
            "n_steps": self.n_steps, "n_rejected": self.n_rejected, "n_fev": self.n_fev,
            "fixed_step": self.fixed_step, "error_check": self.error_check,
        }

    def save(self, path):
        """Write CSV, .npz or .mat by the suffix, whole or not at all.

        The CSV carries the metadata as ``#`` comment lines; .npz and .mat
        carry it as a JSON string ``metadata``.
        """
        path = check_output_path(path, SUFFIXES)
        header, table = self.columns()
        meta = json.dumps(self.metadata())
        if path.suffix.lower() == ".csv":
            write_csv(path, header, table, [f"railsim time response; units SI (m, rad, s); {self.message}",
                                                     meta], "%.10g")
        else:
            arrays = {name: table[:, k] for k, name in enumerate(header)}
            arrays["metadata"] = np.array(meta)
            write_arrays(path, arrays)
        return path

    def to_xarray(self):
        """The time history as an ``xarray.Dataset``: coordinate ``time`` [s], one variable per signal.

        Variables: each coordinate (``y_1``), its velocity (``y_1_d``) and acceleration
        (``y_1_dd``), the internal coordinates (``z_yd1``, where the vehicle has them), the track
        deviation under each wheelset (``eta_1``), each damper law's
        force (``F_d1``), the speed, the distance, each wheel's forces (``Y_left_1``, ``Q_left_1``,
        ``YQ_left_1``, ``sumY_1``, ``Tgamma_left_1``: ``railsim.time.wheel_rail``) and, on a designed
        track, each body's curvature and cant inputs (``kappa_1``, ``cant_1``); each with ``units``
        and ``long_name`` attributes. The
        Dataset's attributes hold the provenance (`metadata`, as JSON).
        """
        import xarray as xr

        variables = {}
        names = coordinates(self.params.vehicle)
        for names, array, rate in ((names, self.q, ""), (names, self.qd, "_d"),
                                   (names, self.qdd, "_dd")):
            for k, name in enumerate(names):
                unit = _coordinate_unit(name) + {"": "", "_d": "/s", "_dd": "/s^2"}[rate]
                what = {"": "", "_d": "velocity of ", "_dd": "acceleration of "}[rate]
                variables[name + rate] = ("time", array[:, k], {"units": unit, "long_name": what + name})
        for k, name in enumerate(self._internal_names()):
            variables[name] = ("time", self.internal[:, k], {"units": "m", "long_name": f"internal coordinate {name}"})
        for i in range(self.track.shape[1]):
            variables[f"eta_{i + 1}"] = ("time", self.track[:, i],
                                         {"units": "m", "long_name": f"track lateral deviation under wheelset {i + 1}"})
        for j in range(self.damper_force.shape[1]):
            variables[f"F_d{j + 1}"] = ("time", self.damper_force[:, j],
                                        {"units": "N", "long_name": f"damper law force, bogie {j + 1} ({self.damper})"})
        variables["speed"] = ("time", self.speed, {"units": "m/s", "long_name": "running speed"})
        variables["distance"] = ("time", self.distance, {"units": "m", "long_name": "distance travelled"})
        for name, unit, what, values in self._wheel_rail_columns():
            variables[name] = ("time", values, {"units": unit, "long_name": what})
        for name, unit, k in self._curve_inputs():
            what = "designed track curvature" if name.startswith("kappa") else "designed track cant / gauge"
            variables[name] = ("time", self.inputs[:, k], {"units": unit, "long_name": f"{what} ({name})"})
        return xr.Dataset(variables, coords={"time": ("time", self.time, {"units": "s", "long_name": "time"})},
                          attrs={"title": f"railsim time response: {self.message}",
                                 "metadata": json.dumps(self.metadata())})

    def plot(self, title=""):
        """The wheelsets', bogies' and carbody's lateral motion against time (paper Figs. 3-5).

        Returns
        -------
        matplotlib.figure.Figure
        """
        from railsim.report.plots import response_figure

        return response_figure(self, title=title)


def _coordinate_unit(name):
    """A lateral displacement (y_...) is in m, a yaw or roll angle in rad."""
    return "m" if name.startswith("y") else "rad"
