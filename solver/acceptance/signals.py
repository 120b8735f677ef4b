"""What the running-safety evaluation reads of a run: a `RunSignals`, from a result or a saved file.

From a `SimulationResult` (`RunSignals.from_result`) or from the .csv, .npz or .mat that
``SimulationResult.save`` writes (`read_run`): the distance, each wheel's Y and Q and each wheelset's
sum Y (``railsim.time.wheel_rail``), the designed curvature under each body, each bogie frame's
lateral acceleration over its wheelsets, and of the parameter set the static wheel load, mu, the
bogies' masses and, on contact tables, their steepest contact angle.
"""

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from railsim.errors import RailsimInputError
from railsim.layout import generated, sidecar

FORCES = ("Y_left", "Y_right", "Q_left", "Q_right", "sumY")


@dataclass(frozen=True)
class RunSignals:
    """The signals of one run that the evaluation needs, k samples at a constant time step.

    Attributes
    ----------
    vehicle : str
        The vehicle's form (``railsim.layout``).
    time, distance : ndarray, shape (k,)
        [s], [m] (increasing).
    forces : dict of str to ndarray, shape (k, n_wheelsets)
        ``Y_left``, ``Y_right`` (outward), ``Q_left``, ``Q_right``, ``sumY`` (to the left) [N].
    curvature : dict of str to ndarray, shape (k,)
        The designed curvature under each body [1/m] by body name ("wheelset 1"); empty on straight track.
    bogie_acceleration : dict of str to ndarray, shape (k, m)
        What a lateral accelerometer on each bogie frame over each of its m wheelsets reads [m/s^2].
    bogie_mass : dict of str to float
        Each bogie's mass, frame and wheelsets [kg].
    wheel_load : float
        Q0, the parameter set's static wheel load [N].
    mu : float
        The parameter set's friction coefficient.
    flange_angle : float or None
        On contact tables their steepest contact angle [rad], None where unknown (cones, or a file,
        which does not hold the tables).
    contact_tables : str or None
        The source of the contact tables, None on cones.
    where : str
        What the signals come from.
    """

    vehicle: str
    time: np.ndarray
    distance: np.ndarray
    forces: dict
    curvature: dict = field(default_factory=dict)
    bogie_acceleration: dict = field(default_factory=dict)
    bogie_mass: dict = field(default_factory=dict)
    wheel_load: float = 0.0
    mu: float = 0.3
    flange_angle: float = None
    contact_tables: str = None
    where: str = "the run"

    @property
    def sample_rate(self):
        """Samples per second [Hz], from the median time step."""
        return 1.0 / float(np.median(np.diff(self.time))) if self.time.size > 1 else 0.0

    @classmethod
    def from_result(cls, result):
        """The signals of a `SimulationResult`; RailsimInputError if it ended early (diverged) or carries
        no wheel-rail forces."""
        if not result.success:
            raise RailsimInputError(f"the result ended early ({result.message}): its forces stop where the run "
                                    "diverged, so no verdict holds for the track; evaluate a run that finished",
                                    "result")
        signals = result.wheel_rail
        if not signals:
            raise RailsimInputError("the result carries no wheel-rail forces (it was made without its recorded "
                                    "inputs); evaluate a result of railsim.simulate", "result")
        params = result.params
        flange = None if params.contact is None else params.contact.steepest_angle()
        return _assemble(cls, str(params.vehicle), params.values, result.time, result.distance,
                         lambda name: result[name], {name: signals[name] for name in FORCES},
                         "design" in result.track_description, flange, params.sources.get("contact_tables"),
                         "the result", params.vector())


def read_run(path):
    """The `RunSignals` of a run saved by ``SimulationResult.save`` (.csv, .npz or .mat).

    Raises
    ------
    RailsimInputError
        A file that cannot be read, without railsim's metadata or the wheel-rail forces, or of a run
        that ended early.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".csv", ".npz", ".mat"):
        raise RailsimInputError(f"'{path}': expected a run saved as .csv, .npz or .mat", "path")
    if not path.is_file():
        raise RailsimInputError(f"'{path}': no such file; give a run saved by railsim's simulate", "path")
    try:
        columns, meta = _read_columns(path, suffix)
    except (OSError, ValueError, KeyError, json.JSONDecodeError) as exc:
        raise RailsimInputError(f"'{path}': not a run saved by railsim's simulate ({exc})", "path") from None
    if not isinstance(meta, dict) or "parameters" not in meta or "vehicle" not in meta:
        raise RailsimInputError(f"'{path}': no railsim metadata (parameters, vehicle); give a run saved by "
                                "railsim's simulate", "path")
    if meta.get("status", 0) != 0:
        raise RailsimInputError(f"'{path}': the run ended early ({meta.get('message')}): its forces stop where it "
                                "diverged, so no verdict holds for the track; evaluate a run that finished", "path")
    for name in ("time", "distance"):
        if name not in columns:
            raise RailsimInputError(f"'{path}': no '{name}' column; give a run saved by railsim's simulate", "path")
    vehicle, values = meta["vehicle"], meta["parameters"]
    n_wheelsets = len(sidecar(vehicle)["wheelsets"])
    missing = [f"{name}_{i}" for name in FORCES for i in range(1, n_wheelsets + 1) if f"{name}_{i}" not in columns]
    if missing:
        raise RailsimInputError(f"'{path}': no wheel-rail forces ({', '.join(missing[:3])}"
                                f"{', ...' if len(missing) > 3 else ''} missing); save the run of a model with "
                                "contact outputs, with its forces", "path")
    forces = {name: np.column_stack([columns[f"{name}_{i}"] for i in range(1, n_wheelsets + 1)]) for name in FORCES}

    def column(name):
        if name not in columns:
            raise KeyError(name)
        return columns[name]

    scalars = np.array([float(values.get(name, 0.0)) for name in sidecar(vehicle)["parameter_vector"]])
    try:
        return _assemble(RunSignals, vehicle, values, columns["time"], columns["distance"], column, forces,
                         "design" in (meta.get("track") or {}), None, meta.get("contact_tables"), f"'{path}'",
                         scalars)
    except KeyError as exc:
        raise RailsimInputError(f"'{path}': its metadata has no parameter {exc}; give a run saved by railsim's "
                                "simulate", "path") from None


def _read_columns(path, suffix):
    """(dict of column name to ndarray shape (k,), metadata dict) of a saved run."""
    if suffix == ".csv":
        meta, header, body = None, None, []
        with open(path, encoding="utf-8") as handle:
            for line in handle:
                if header is None and line.startswith("#"):
                    text = line[1:].strip()
                    if text.startswith("{"):
                        meta = json.loads(text)
                elif header is None:
                    header = line.strip().split(",")
                else:
                    body.append(line)
        if header is None:
            raise ValueError("no header line")
        table = np.loadtxt(body, delimiter=",", ndmin=2)
        return {name: table[:, k] for k, name in enumerate(header)}, meta
    if suffix == ".npz":
        with np.load(path, allow_pickle=False) as data:
            arrays = {name: data[name] for name in data.files}
    else:
        from scipy.io import loadmat

        arrays = {k: v for k, v in loadmat(path).items() if not k.startswith("__")}
    meta = arrays.pop("metadata", None)
    meta = None if meta is None else json.loads(str(np.asarray(meta).ravel()[0]))
    return {name: np.asarray(values, dtype=float).ravel() for name, values in arrays.items()}, meta


def _assemble(cls, vehicle, values, time, distance, column, forces, designed, flange, contact, where, p):
    """A `RunSignals` of a vehicle's signals, ``column(name)`` giving a named one."""
    info = sidecar(vehicle)
    curvature = {}
    for entry in info["curves"] if designed else ():
        try:
            curvature[entry["body"]] = np.asarray(column(info["inputs"][entry["curvature_input"]]["name"]), float)
        except KeyError:
            continue
    accelerations, masses = _bogies(vehicle, info, values, column, p)
    return cls(vehicle=vehicle, time=np.asarray(time, float), distance=np.asarray(distance, float),
               forces={k: np.asarray(v, float) for k, v in forces.items()}, curvature=curvature,
               bogie_acceleration=accelerations, bogie_mass=masses, wheel_load=float(values["Q"]),
               mu=float(values["mu"]), flange_angle=flange, contact_tables=contact, where=where)


def _bogies(vehicle, info, values, column, p):
    """Each bogie frame's lateral acceleration over each of its wheelsets, what an accelerometer there
    reads (the generated ``bogie_frame_accelerations``: y'' + x psi'' + g phi), and each bogie's mass:
    its frame's and its wheelsets' lateral entries of the mass matrix (``railsim.ride.response.frame_mass``)."""
    frames = {}
    for k, wheelset in enumerate(info["wheelsets"]):
        if str(wheelset.get("bogie", "")).startswith("bogie"):
            frames.setdefault(wheelset["bogie"], []).append(k)
    names = info["coordinates"]
    try:
        q = np.column_stack([column(name) for name in names])
        qdd = np.column_stack([column(f"{name}_dd") for name in names])
    except KeyError:
        return {}, {}
    if not frames:
        return {}, {}
    from railsim.ride.response import frame_mass

    model = generated(vehicle)
    p = np.asarray(p, float)
    over = np.empty((q.shape[0], model.N_WHEELSETS))
    model.bogie_frame_accelerations(np.ascontiguousarray(q), np.ascontiguousarray(qdd), p, over)
    accelerations = {bogie: over[:, indices] for bogie, indices in frames.items()}
    return accelerations, {bogie: frame_mass(vehicle, p, bogie) for bogie in frames}
