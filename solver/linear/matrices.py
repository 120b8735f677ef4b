"""The linear model at the centred running position: M, C(v), K(v), B(v) and the state matrix."""

from dataclasses import dataclass

import numpy as np

from railsim.generated import paper as vehicle

from railsim.layout import check_parameters, coordinates, input_names, sidecar
from railsim.parameters import check_speed  # noqa: F401  (used here and by importers)


@dataclass(frozen=True)
class LinearSystem:
    """M q'' + C q' + K q = B u at one speed, and its state matrix A (Eq. 16-17).

    Attributes
    ----------
    speed : float
        [m/s].
    mass, damping, stiffness : ndarray, shape (n, n)
    input : ndarray, shape (n, m)
    state : ndarray, shape (2n, 2n)
        A = [[0, I], [-M^-1 K, -M^-1 C]].
    dofs : tuple of str, length n
    inputs : tuple of str, length m
    """

    speed: float
    mass: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray
    input: np.ndarray
    state: np.ndarray
    dofs: tuple
    inputs: tuple


def filled(function, shape, *args):
    """Call a generated function on a new array of ``shape`` and return the array."""
    out = np.empty(shape)
    function(*args, out)
    return out


def state_matrix(speed, p):
    """The state matrix A [1/s, 1/s^2] for a parameter vector ``p``, ndarray (2n, 2n).

    Raises
    ------
    RailsimInputError
        If ``p`` is not of the generated parameter vector's length.
    """
    return filled(vehicle.state_matrix, tuple(sidecar()["functions"]["state_matrix"]["out_shape"]),
                   float(speed), check_parameters(p))


def linearize(params, speed):
    """The linear system of Eq. 15-17 at ``speed`` [m/s] for a ParameterSet.

    Returns
    -------
    LinearSystem
    """
    check_speed(speed)
    p, v = check_parameters(params.vector()), float(speed)
    shape = {name: tuple(f["out_shape"]) for name, f in sidecar()["functions"].items()}
    return LinearSystem(
        speed=v,
        mass=filled(vehicle.mass_matrix, shape["mass_matrix"], p),
        damping=filled(vehicle.damping_matrix, shape["damping_matrix"], v, p),
        stiffness=filled(vehicle.stiffness_matrix, shape["stiffness_matrix"], v, p),
        input=filled(vehicle.input_matrix, shape["input_matrix"], v, p),
        state=filled(vehicle.state_matrix, shape["state_matrix"], v, p),
        dofs=coordinates(),
        inputs=input_names(),
    )
