"""Write each vehicle's ``generated/<module>.py`` and its sidecar ``generated/<module>.json`` from ``model/``.

The output is deterministic: the same model and sympy version give
byte-identical files. Each file records the hashes of the ``model/`` and
``codegen/`` sources it came from, so a stale ``generated/`` is detectable.
"""

import json
import os
from concurrent.futures import ProcessPoolExecutor
from contextlib import nullcontext
from functools import partial
from pathlib import Path

import sympy

from railsim.model.functions import ContactTable
from railsim.model.kinematics import GRAVITY
from railsim.model.parameters import DEFAULTS, PARAMETERS
from railsim.model.wheel_rail import CONTACT_OUTPUTS
from railsim.model.vehicles import (all_forms, build_model, forms, generated_module, source_files, title, variant_of,
                                    vehicle_module)

from .chain import chained_forms
from .hashing import files_hash, source_hash
from .lagrange import form_lagranges_equations
from .layout import build_layout
from .linearize import first_order, linear_forcing, linear_matrices, nonlinear_forcing
from .printer import HELPERS, TABLE_HELPERS, function_source

ROOT = Path(__file__).resolve().parent.parent


_file_hashes = {}  # a vehicle from a user's file -> its MODEL_SHA256 (`set_file_hash`)


def set_file_hash(vehicle, digest):
    """Give vehicle or form ``vehicle``, from a user's file, its ``MODEL_SHA256``: the content hash
    ``railsim.vehicle_files`` keys its cache folder by."""
    _file_hashes[vehicle] = digest


def model_hash(vehicle):
    """sha256 of the ``model/`` files vehicle or form ``vehicle`` is derived from
    (``model.vehicles.source_files``), hex: its generated code's ``MODEL_SHA256``."""
    if vehicle in _file_hashes:
        return _file_hashes[vehicle]
    return files_hash(source_files(vehicle), ROOT / "model")


def _matrix_assignments(matrix):
    return [(f"out[{r}, {c}]", matrix[r, c]) for r in range(matrix.rows) for c in range(matrix.cols)]


def _vector_assignments(vector):
    return [(f"out[{k}]", vector[k]) for k in range(len(vector))]


def _jacobian_product(jacobian):
    """The body of ``jacobian_product``: out = J Y from a filled J, only its structural nonzeros (the
    entries the printer would not skip) multiplied; per row, its entries read into locals (they stay
    in registers), then a loop over the columns of Y."""
    lines = []
    for r in range(jacobian.rows):
        columns = [c for c in range(jacobian.cols) if jacobian[r, c] != 0]
        lines += [f"j{c} = J[{r}, {c}]" for c in columns]
        terms = " + ".join(f"j{c} * Y[{c}, k]" for c in columns) or "0.0"
        lines += ["for k in range(Y.shape[1]):", f"    out[{r}, k] = {terms}"]
    return lines


def build_sources(vehicle="paper"):
    """Derive everything for one vehicle and return (module text, sidecar dict)."""
    model = build_model(vehicle)
    declared = {**PARAMETERS, **getattr(vehicle_module(vehicle), "PARAMETERS", {})}
    eom = form_lagranges_equations(model)
    lin = linear_matrices(model, eom)
    states = list(eom.states)
    n, n_x = len(eom.q), len(eom.states)

    f_nonlinear = first_order(eom, nonlinear_forcing(model, eom))
    f_linear = first_order(eom, linear_forcing(model, eom))
    state_matrix = f_linear.jacobian(states)
    # On tables, the saturation factors of each contact point are intermediates (codegen.chain).
    chained = chained_forms(model, eom, model.v) if eom.forcing.has(ContactTable) else None
    if chained:
        jac_nonlinear, speed_nonlinear = chained.jacobian, chained.speed
        inner = {"rhs": chained.factors, "jacobian_nonzeros": chained.factors + chained.jacobian_terms,
                 "rhs_speed": chained.factors + chained.speed_terms}
    else:
        jac_nonlinear, speed_nonlinear = f_nonlinear.jacobian(states), f_nonlinear.diff(model.v)
        inner = {}

    layout = build_layout(model, eom)
    COORDINATES, INPUTS = layout.coordinates, layout.input_names
    used = set().union(*(m.free_symbols for m in (f_nonlinear, lin.input)),
                       *(expr.free_symbols for _, expr in layout.assignments()),
                       *(expr.free_symbols for terms in inner.values() for _, expr in terms),
                       set() if chained else jac_nonlinear.free_symbols)
    vector = [name for name in declared if model.parameters[name] in used]
    parameter_sources = {model.parameters[name]: f"p[{k}]" for k, name in enumerate(vector)}
    sources = dict(parameter_sources)
    sources.update({s: f"x[{k}]" for k, s in enumerate(states)})
    sources.update({s: f"u[{k}]" for k, s in enumerate(model.inputs)})
    sources[model.v] = "v"
    # The ride functions read rows of samples: q, q'' of shape (k, n).
    ride_sources = dict(parameter_sources)
    ride_sources.update({s: f"q[:, {k}]" for k, s in enumerate(eom.q)})
    ride_sources.update({s: f"qdd[:, {k}]" for k, s in enumerate(layout.qdd)})
    sensors = model.sensors
    ride_sources.update({sensors.depth: "depth", sensors.position: "position", sensors.gravity: "GRAVITY"})

    order = ", ".join(vector)
    p_doc = f"p : ndarray, shape ({len(vector)},)\n        Parameters, in order: {order}."
    state_doc = (f"x : ndarray, shape ({n_x},)\n        State [q, q'{', z' if eom.z else ''}], q in order: "
                 f"{', '.join(COORDINATES)}{'; z: ' + ', '.join(map(str, eom.z)) if eom.z else ''}.")
    units = ", ".join(entry["unit"] for entry in layout.inputs)
    u_doc = f"u : ndarray, shape ({len(INPUTS)},)\n        Inputs: {', '.join(INPUTS)} [{units}]."
    rows_doc = (f"q, qdd : ndarray, shape (k, {n})\n        Coordinates and their accelerations at k samples "
                f"[m, rad, m/s^2, rad/s^2].")
    n_w, n_d = len(model.wheelsets), len(model.dampers)

    def doc(summary, *params):
        body = "\n    ".join(params)
        return f"{summary}\n\n    Parameters\n    ----------\n    {body}\n    "

    v_doc = "v : float\n        Speed [m/s]."
    t_doc = "t : float\n        Time [s] (the model is autonomous; kept for a fixed signature)."
    functions = [
        ("mass_matrix", "p, out", doc("Fill out (n, n) with the mass matrix M [kg, kg m^2].", p_doc),
         _matrix_assignments(lin.mass), "out[:, :] = 0.0", [n, n]),
        ("damping_matrix", "v, p, out", doc("Fill out (n, n) with C(v) of the linear model (Eq. 15).", v_doc, p_doc),
         _matrix_assignments(lin.damping), "out[:, :] = 0.0", [n, n]),
        ("stiffness_matrix", "v, p, out", doc("Fill out (n, n) with K(v) of the linear model (Eq. 15).", v_doc, p_doc),
         _matrix_assignments(lin.stiffness), "out[:, :] = 0.0", [n, n]),
        ("input_matrix", "v, p, out", doc("Fill out (n, m) with B(v): generalized force per unit input.", v_doc, p_doc),
         _matrix_assignments(lin.input), "out[:, :] = 0.0", [n, len(INPUTS)]),
        ("state_matrix", "v, p, out", doc("Fill out (n_x, n_x) with the state matrix E of Eq. 16-17.", v_doc, p_doc),
         _matrix_assignments(state_matrix), "out[:, :] = 0.0", [n_x, n_x]),
        ("rhs", "t, x, v, p, u, out", doc("Fill out (n_x,) with x' of the nonlinear model.", t_doc, state_doc, v_doc, p_doc, u_doc),
         _vector_assignments(chained.rhs if chained else f_nonlinear), "out[:] = 0.0", [n_x]),
        ("jacobian", "t, x, v, p, u, out", doc("Fill out (n_x, n_x) with d(x')/dx of the nonlinear model.", t_doc, state_doc, v_doc, p_doc, u_doc),
         [], "out[:, :] = 0.0", [n_x, n_x]),
        ("jacobian_nonzeros", "t, x, v, p, u, out",
         doc("Fill the structural nonzeros of out (n_x, n_x) with those of d(x')/dx of the nonlinear\n"
             "    model; its other entries stay as they are (zero from ``jacobian`` or np.zeros: a loop\n"
             "    calling it on one array zeroes it once).", t_doc, state_doc, v_doc, p_doc, u_doc),
         _matrix_assignments(jac_nonlinear), None, [n_x, n_x]),
        ("jacobian_product", "J, Y, out",
         doc("Fill out (n_x, m) with J Y, J filled by ``jacobian``, only its structural nonzeros\n"
             "    multiplied: the variational equations of shooting.", f"J : ndarray, shape ({n_x}, {n_x})",
             f"Y : ndarray, shape ({n_x}, m)"),
         [], None, [n_x, "m"]),
        ("rhs_speed", "t, x, v, p, u, out", doc("Fill out (n_x,) with d(x')/dv of the nonlinear model [per m/s].", t_doc, state_doc, v_doc, p_doc, u_doc),
         _vector_assignments(speed_nonlinear), "out[:] = 0.0", [n_x]),
        ("rhs_linear", "t, x, v, p, u, out", doc("Fill out (n_x,) with x' of the linear model (Eq. 16).", t_doc, state_doc, v_doc, p_doc, u_doc),
         _vector_assignments(f_linear), "out[:] = 0.0", [n_x]),
        ("wheelset_positions", "p, out",
         doc(f"Fill out ({n_w},) with x of each wheelset along the car [m], leading first.", p_doc),
         layout.positions, "out[:] = 0.0", [n_w]),
        ("body_positions", "p, out",
         doc(f"Fill out ({len(model.curves)},) with x of each moving body's centre of mass along the car [m], in "
             "the order of CURVATURE_INPUTS.", p_doc),
         layout.body_positions, "out[:] = 0.0", [len(model.curves)]),
        ("wheel_rail_contact", "x, v, p, u, out",
         doc(f"Fill out ({n_w}, {len(CONTACT_OUTPUTS)}) with each wheelset's CONTACT_OUTPUTS (creepages; creep forces on "
             "each wheel [N],\n    forward and to the left; the flange force, the rails' lateral forces on it and on each wheel, "
             "to the left,\n    and each wheel's vertical load [N]).",
             state_doc, v_doc, p_doc, u_doc),
         layout.contact, "out[:, :] = 0.0", [n_w, len(CONTACT_OUTPUTS)]),
        ("damper_state", "x, p, out",
         doc(f"Fill out ({n_d}, 4) with each controlled damper's deflection dy [m], its rate dy' [m/s] and "
             "the lateral velocities of its upper and lower attachment points [m/s].", state_doc, p_doc),
         layout.damper_state, "out[:, :] = 0.0", [n_d, 4]),
        ("damper_parallel_stiffness", "p, out",
         doc(f"Fill out ({n_d},) with the stiffness of one spring in parallel with each damper [N/m].", p_doc),
         layout.stiffness, "out[:] = 0.0", [n_d]),
        ("carbody_floor_acceleration", "q, qdd, p, depth, position, out",
         doc("Fill out (k,) with what a lateral accelerometer on the carbody floor reads [m/s^2]: "
             "y'' + g phi of the point\n    ``depth`` [m] below the carbody's centre of mass at x = "
             "``position`` [m] along the car.", rows_doc, p_doc),
         layout.floor, "out[:] = 0.0", ["k"]),
        ("bogie_frame_accelerations", "q, qdd, p, out",
         doc(f"Fill out (k, {n_w}) with what a lateral accelerometer on the bogie frame over each wheelset "
             "reads [m/s^2],\n    at the frame's centre of mass height: y'' + g phi.", rows_doc, p_doc),
         layout.frames, "out[:, :] = 0.0", ["k", n_w]),
    ]
    if not layout.floor:  # no carbody: no floor to assess
        functions = [f for f in functions if f[0] != "carbody_floor_acceleration"]
    ride = {"carbody_floor_acceleration", "bogie_frame_accelerations"}

    model_sha, codegen_sha = model_hash(vehicle), source_hash(ROOT / "codegen")
    header = (
        f"# Generated by `make generate` (python -m railsim.codegen) from model/. Do not edit.\n"
        f"# model sha256: {model_sha}\n"
        f"# codegen sha256: {codegen_sha}\n"
        f"# sympy {sympy.__version__}\n"
    )
    parameter_lines = "\n".join(f"    {k:2d} {name:<22s} [{declared[name][0]}] {declared[name][2]}"
                                for k, name in enumerate(vector))
    docstring = (
        f'"""Equations of motion of vehicle \'{vehicle}\' ({n} coordinates), generated from model/.\n\n'
        f"{title(vehicle)}.\n\n"
        f"Every function fills a preallocated ``out`` array. n = {n} coordinates, state\n"
        f"x = [q, q'{', z' if eom.z else ''}] of length {n_x}, m = {len(INPUTS)} inputs. The constants below the hashes\n"
        f"describe the layout; the solver reads every size and index from them.\n\n"
        f"Coordinates: {', '.join(COORDINATES)}.\n"
        + (f"Internal coordinates z: {', '.join(map(str, eom.z))}.\n" if eom.z else "") +
        f"Inputs u: {', '.join(INPUTS)}.\n\n"
        f"Parameter vector p:\n{parameter_lines}\n"
        f'"""\n'
    )
    tails = {"jacobian": ["jacobian_nonzeros(t, x, v, p, u, out)"], "jacobian_product": _jacobian_product(jac_nonlinear)}
    body = "\n\n".join(function_source(name, args, fdoc, assignments,
                                       ride_sources if name in ride else sources, zero_fill,
                                       tails.get(name, ()), inner.get(name, ()))
                       for name, args, fdoc, assignments, zero_fill, _ in functions)
    constants = layout.constants(n, len(vector), vector)
    helpers = HELPERS + (TABLE_HELPERS if layout.table_quantities else "")
    text = f"{header}{docstring}\nimport math\n\nimport numba\nimport numpy as np\n\n" \
           f"MODEL_SHA256 = \"{model_sha}\"\nCODEGEN_SHA256 = \"{codegen_sha}\"\n\n{constants}\n{helpers}\n\n{body}"

    mass_parameters = sorted({str(s) for s in lin.mass.diagonal().free_symbols},
                             key=list(declared).index)
    sidecar = {
        "model_sha256": model_sha,
        "codegen_sha256": codegen_sha,
        "sympy_version": sympy.__version__,
        "vehicle": vehicle,
        "title": title(vehicle),
        "parameter_sets": list(getattr(vehicle_module(vehicle), "PARAMETER_SETS", ())),
        "variant_of": variant_of(vehicle),
        "variants": {name: list(needs) for name, needs in forms(vehicle).items()} if variant_of(vehicle) == vehicle
        else {},
        "table_quantities": list(layout.table_quantities),
        "table_flags": list(layout.table_flags),
        "floor_body": model.sensors.floor_body,
        "coordinates": list(COORDINATES),
        "internal": [str(z) for z in eom.z],
        "bodies": {body: list(names) for body, names in model.bodies.items()},
        "states": [str(s) for s in states],
        "sizes": {"coordinates": n, "internal": len(eom.z), "states": n_x, "inputs": len(INPUTS), "parameters": len(vector),
                  "wheelsets": n_w, "dampers": n_d},
        "inputs": layout.inputs,
        "wheelsets": layout.wheelsets,
        "dampers": layout.dampers,
        "curves": layout.curves,
        "parameter_vector": vector,
        "parameters": {name: {"unit": unit, "kind": kind, "description": text_,
                              "index": vector.index(name) if name in vector else None}
                       for name, (unit, kind, text_) in declared.items()},
        "defaults": DEFAULTS,
        "mass_parameters": mass_parameters,
        "gravity": GRAVITY,
        "functions": {name: {"args": args.split(", "), "out_shape": shape}
                      for name, args, _, _, _, shape in functions},
    }
    return text, sidecar


def _write_one(folder, vehicle):
    """Write one vehicle's module and sidecar into ``folder``, each file atomically."""
    text, sidecar = build_sources(vehicle)
    module = generated_module(vehicle)
    for name, content in ((f"{module}.py", text), (f"{module}.json", json.dumps(sidecar, indent=2) + "\n")):
        tmp = folder / f".{name}.tmp"
        tmp.write_text(content)
        tmp.replace(folder / name)
    return vehicle


def _expected_work(vehicle):
    """The size of the vehicle's committed generated module [bytes], a measure of its derivation's time."""
    committed = ROOT / "generated" / f"{generated_module(vehicle)}.py"
    return committed.stat().st_size if committed.exists() else 0


def is_current(folder, vehicle):
    """Whether ``folder`` holds vehicle ``vehicle``'s sidecar from today's sources (its ``model/``
    files, ``codegen/`` and sympy version) and the module beside it."""
    module = Path(folder) / generated_module(vehicle)
    try:
        info = json.loads(module.with_suffix(".json").read_text())
    except (OSError, ValueError):
        return False
    return (module.with_suffix(".py").exists() and info.get("model_sha256") == model_hash(vehicle)
            and info.get("codegen_sha256") == source_hash(ROOT / "codegen")
            and info.get("sympy_version") == sympy.__version__)


def write(folder=ROOT / "generated", vehicles=None, progress=None, workers=None, everything=False,
          initializer=None, initargs=()):
    """Regenerate each vehicle's module and sidecar (``<module>.py``, ``<module>.json``) in
    ``folder``, each file written atomically; default: every vehicle and form of ``model.vehicles``
    whose files there do not come from today's sources (`is_current`), all of them if ``everything``.

    The vehicles are derived in ``workers`` processes (default: the machine's cores), each started
    with ``initializer(*initargs)`` if given; each file depends on its own model alone, so the output
    is the same for any number.

    Returns
    -------
    list of str
        The vehicles and forms written.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    names = [name for name in (vehicles or all_forms()) if everything or not is_current(folder, name)]
    names.sort(key=_expected_work, reverse=True)  # the largest first: no long model left alone at the end
    workers = max(1, min(len(names), workers or os.cpu_count() or 1))
    pool = ProcessPoolExecutor(workers, initializer=initializer, initargs=initargs) if workers > 1 else nullcontext()
    with pool as pool:
        for vehicle in (pool.map if pool else map)(partial(_write_one, folder), names):
            if progress:
                progress(vehicle)
    return names
