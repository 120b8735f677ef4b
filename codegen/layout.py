"""The model's layout for the generated module: sizes, names, indices and the small kernels
that describe where things are (wheelset positions, damper attachments, ride sensors)."""

import textwrap
from dataclasses import dataclass

import sympy

from railsim.model.kinematics import GRAVITY
from railsim.model.wheel_rail import CONTACT_OUTPUTS, TABLE_FLAGS, TABLE_NAMES


@dataclass(frozen=True)
class Layout:
    """What the solver reads from the generated module besides the equations of motion.

    Attributes
    ----------
    coordinates, states, inputs_names : tuple of str
    qdd : tuple of sympy.Symbol
        The accelerations q'' as plain symbols (``y_c_dd``), for the ride functions.
    wheelset_lateral, wheelset_yaw, track_inputs, damper_inputs : tuple of int
        State index of y_i and psi_i, input index of eta_i (leading wheelset first) and input
        index of each controlled damper's force.
    curvature_inputs, cant_inputs : tuple of int
        Input index of each moving body's curvature and cant ratio (``VehicleModel.curves``).
    positions, damper_state, stiffness, floor, frames, body_positions, contact : list of (str, sympy.Expr)
        Assignments of the layout kernels (``codegen.printer.function_source``).
    inputs, wheelsets, dampers, curves : list of dict
        The sidecar's description of them.
    table_quantities : tuple of str
        The contact quantities tabulated against w = y - eta (``model.wheel_rail.TABLE_NAMES``)
        where the wheelsets run on tables, else empty.
    table_flags : tuple of str
        The contact points the tables flag per interval (``model.wheel_rail.TABLE_FLAGS``), or empty.
    """

    coordinates: tuple
    states: tuple
    input_names: tuple
    qdd: tuple
    wheelset_lateral: tuple
    wheelset_yaw: tuple
    track_inputs: tuple
    damper_inputs: tuple
    curvature_inputs: tuple
    cant_inputs: tuple
    positions: list
    damper_state: list
    stiffness: list
    floor: list
    frames: list
    inputs: list
    wheelsets: list
    dampers: list
    table_quantities: tuple
    table_flags: tuple
    body_positions: list
    curves: list
    contact: list

    def assignments(self):
        """Every layout kernel's (target, expression), for the parameter vector's contents."""
        return [*self.positions, *self.damper_state, *self.stiffness, *self.floor, *self.frames, *self.body_positions,
                *self.contact]

    def constants(self, n, n_parameters, vector):
        """Python source of the module constants."""
        def names(values):
            lines = textwrap.wrap(" ".join(f'"{v}",' for v in values), 96, break_long_words=False)
            return "(\n" + "".join(f"    {line}\n" for line in lines) + ")"

        def indices(values):
            return f"np.array([{', '.join(map(str, values))}], dtype=np.int64)"

        return (
            "# Layout: every size and index the solver needs (docs/model.md).\n"
            f"N_COORDINATES = {n}\n"
            f"N_STATES = {len(self.states)}  # x = [q, q', z]\n"
            f"N_INTERNAL = {len(self.states) - 2 * n}  # internal first-order coordinates z (massless elements)\n"
            f"N_INPUTS = {len(self.input_names)}\n"
            f"N_PARAMETERS = {n_parameters}\n"
            f"N_WHEELSETS = {len(self.wheelset_lateral)}\n"
            f"N_DAMPERS = {len(self.damper_inputs)}\n"
            f"COORDINATES = {names(self.coordinates)}\n"
            f"STATES = {names(self.states)}\n"
            f"INPUTS = {names(self.input_names)}\n"
            f"PARAMETER_VECTOR = {names(vector)}\n"
            f"WHEELSET_LATERAL = {indices(self.wheelset_lateral)}  # state index of y_i, leading wheelset first\n"
            f"WHEELSET_YAW = {indices(self.wheelset_yaw)}  # state index of psi_i\n"
            f"TRACK_INPUTS = {indices(self.track_inputs)}  # u index of the track deviation under each wheelset\n"
            f"DAMPER_INPUTS = {indices(self.damper_inputs)}  # u index of each controlled damper pair's force\n"
            f"N_CURVE_BODIES = {len(self.curvature_inputs)}  # moving bodies, each with the designed track under it\n"
            f"CURVATURE_INPUTS = {indices(self.curvature_inputs)}  # u index of each body's track curvature [1/m]\n"
            f"CANT_INPUTS = {indices(self.cant_inputs)}  # u index of each body's cant ratio, cant / gauge [1]\n"
            f"GRAVITY = {GRAVITY!r}  # [m/s^2], in the accelerometers' specific force y'' + g phi\n"
            f"TABLE_QUANTITIES = {names(self.table_quantities)}  # contact tables of w = y - eta, if any\n"
            f"TABLE_FLAGS = {names(self.table_flags)}  # contact points flagged per interval (1: loaded)\n"
            f"TABLE_OFFSET = {n_parameters}  # p[TABLE_OFFSET:]: n, w0, dw, each table's values and slopes, the flags\n"
            f"CONTACT_OUTPUTS = {names(CONTACT_OUTPUTS)}  # the columns of wheel_rail_contact's rows\n"
        )


def _plain(eom, second, expr):
    """expr with the model's functions of time and their first two derivatives as plain symbols."""
    return eom.to_plain(expr.xreplace(second))


def build_layout(model, eom):
    """The layout of ``model`` whose equations of motion are ``eom``.

    Parameters
    ----------
    model : model.assembly.VehicleModel
    eom : codegen.lagrange.EquationsOfMotion

    Returns
    -------
    Layout
    """
    t = model.t
    coordinates = tuple(qi.func.__name__ for qi in model.q)
    qdd = tuple(sympy.Symbol(f"{name}_dd", real=True) for name in coordinates)
    second = {qi.diff(t, 2): s for qi, s in zip(model.q, qdd)}
    inputs = list(model.inputs)
    on_tables = any(w.contact == "tables" for w in model.wheelsets)

    def plain(expr):
        return _plain(eom, second, sympy.sympify(expr))

    # A controlled damper's law reads its deflection on straight track: the curve's chord offsets
    # (inputs, not in the state) are left out of damper_state (docs/model.md, "Curves").
    straight = {symbol: 0 for _, kappa, cant, _ in model.curves for symbol in (kappa, cant)}
    damper_state = []
    for j, d in enumerate(model.dampers):
        upper, lower = sympy.sympify(d.upper).xreplace(straight), sympy.sympify(d.lower).xreplace(straight)
        rows = (upper - lower, (upper - lower).diff(t), upper.diff(t), lower.diff(t))
        damper_state += [(f"out[{j}, {c}]", plain(expr)) for c, expr in enumerate(rows)]

    input_info = []
    for symbol in inputs:
        entry = {"name": str(symbol)}
        for i, w in enumerate(model.wheelsets, start=1):
            if w.track_input == symbol:
                entry.update(kind="track", wheelset=i, unit="m")
        for d in model.dampers:
            if d.force_input == symbol:
                entry.update(kind="damper force", element=d.element, unit="N")
        for body, kappa, cant, _ in model.curves:
            if symbol == kappa:
                entry.update(kind="curvature", body=body, unit="1/m")
            elif symbol == cant:
                entry.update(kind="cant", body=body, unit="1")
        if "kind" not in entry:
            raise ValueError(f"input {symbol} is neither a track input, a damper force nor a curve input")
        input_info.append(entry)

    return Layout(
        coordinates=coordinates,
        states=tuple(map(str, eom.states)),
        input_names=tuple(map(str, inputs)),
        qdd=qdd,
        wheelset_lateral=tuple(coordinates.index(w.lateral.func.__name__) for w in model.wheelsets),
        wheelset_yaw=tuple(coordinates.index(w.yaw.func.__name__) for w in model.wheelsets),
        track_inputs=tuple(inputs.index(w.track_input) for w in model.wheelsets),
        damper_inputs=tuple(inputs.index(d.force_input) for d in model.dampers),
        curvature_inputs=tuple(inputs.index(kappa) for _, kappa, _, _ in model.curves),
        cant_inputs=tuple(inputs.index(cant) for _, _, cant, _ in model.curves),
        positions=[(f"out[{i}]", plain(w.position)) for i, w in enumerate(model.wheelsets)],
        damper_state=damper_state,
        stiffness=[(f"out[{j}]", plain(d.parallel_stiffness)) for j, d in enumerate(model.dampers)],
        floor=[] if model.sensors.floor is None else [("out[:]", plain(model.sensors.floor))],
        frames=[(f"out[:, {i}]", plain(expr)) for i, expr in enumerate(model.sensors.frames)],
        inputs=input_info,
        wheelsets=[{"name": w.name, "bogie": w.bogie, "lateral": coordinates.index(w.lateral.func.__name__),
                    "yaw": coordinates.index(w.yaw.func.__name__), "track_input": inputs.index(w.track_input)}
                   for w in model.wheelsets],
        dampers=[{"element": d.element, "input": inputs.index(d.force_input), "upper_body": d.upper_body,
                  "lower_body": d.lower_body} for d in model.dampers],
        table_quantities=TABLE_NAMES if on_tables else (),
        table_flags=TABLE_FLAGS if on_tables else (),
        body_positions=[(f"out[{k}]", plain(position)) for k, (_, _, _, position) in enumerate(model.curves)],
        curves=[{"body": body, "curvature_input": inputs.index(kappa), "cant_input": inputs.index(cant)}
                for body, kappa, cant, _ in model.curves],
        contact=[(f"out[{i}, {k}]", plain(expr)) for i, w in enumerate(model.wheelsets)
                 for k, expr in enumerate(w.contact_outputs(model.v, model.parameters, t, model.roll_moments[i]))],
    )
