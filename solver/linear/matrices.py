"""The linear model at the centred running position: M, C(v), K(v), B(v) and the state matrix."""

from dataclasses import dataclass

import numpy as np

from railsim.layout import DEFAULT_VEHICLE, check_parameters, coordinates, generated, input_names, sidecar
from railsim.parameters import check_speed  # noqa: F401  (importers take it from here)


@dataclass(frozen=True)
class LinearSystem:
    """M q'' + C q' + K q = B u at one speed, and its state matrix A (Eq. 16-17).

    A vehicle with internal coordinates z (yaw dampers with series stiffness) adds K_z z to the
    left-hand side and the rows z' = G x to A; M, C, K and B are then those of the internal
    coordinates held at 0, and only A is the whole linear model.

    Attributes
    ----------
    speed : float
        [m/s].
    mass, damping, stiffness : ndarray, shape (n, n)
    input : ndarray, shape (n, m)
    state : ndarray, shape (n_x, n_x)
        A = [[0, I], [-M^-1 K, -M^-1 C]] for x = [q, q'] (n_x = 2n), with z's rows and columns
        after them where the vehicle has internal coordinates (n_x = 2n + n_z).
    dofs : tuple of str, length n
    inputs : tuple of str, length m
    states : tuple of str, length n_x
        The names of A's rows: the coordinates, their rates (``y_c_d``), the internal coordinates.
    """

    speed: float
    mass: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray
    input: np.ndarray
    state: np.ndarray
    dofs: tuple
    inputs: tuple
    states: tuple


def filled(function, shape, *args):
    """Call a generated function on a new array of ``shape`` and return the array."""
    out = np.empty(shape)
    function(*args, out)
    return out


def state_matrix(speed, p, vehicle=DEFAULT_VEHICLE):
    """The state matrix A [1/s, 1/s^2] of ``vehicle`` for a parameter vector ``p``, ndarray (n_x, n_x).

    Raises
    ------
    RailsimInputError
        If ``p`` is not of the generated parameter vector's length.
    """
    return filled(generated(vehicle).state_matrix, tuple(sidecar(vehicle)["functions"]["state_matrix"]["out_shape"]),
                  float(speed), check_parameters(p, vehicle=vehicle))


def linearize(params, speed):
    """The linear system of Eq. 15-17 at ``speed`` [m/s] for a ParameterSet.

    Returns
    -------
    LinearSystem
    """
    from railsim.checks import parameter_set

    parameter_set(params)
    speed = check_speed(speed)
    vehicle, model = params.vehicle, generated(params.vehicle)
    p, v = check_parameters(params.vector(), vehicle=vehicle), float(speed)
    shape = {name: tuple(f["out_shape"]) for name, f in sidecar(vehicle)["functions"].items()}
    return LinearSystem(
        speed=v,
        mass=filled(model.mass_matrix, shape["mass_matrix"], p),
        damping=filled(model.damping_matrix, shape["damping_matrix"], v, p),
        stiffness=filled(model.stiffness_matrix, shape["stiffness_matrix"], v, p),
        input=filled(model.input_matrix, shape["input_matrix"], v, p),
        state=filled(model.state_matrix, shape["state_matrix"], v, p),
        dofs=coordinates(vehicle),
        inputs=input_names(vehicle),
        states=tuple(sidecar(vehicle)["states"]),
    )
