"""What the generated code expects: read from the sidecar ``generated/vehicle.json``."""

import json
from functools import cache
from importlib import resources

from railsim.generated import vehicle


@cache
def sidecar():
    """The sidecar as a dict (parameter vector order, units, coordinates, hashes).

    Raises
    ------
    RuntimeError
        If the sidecar and the generated module come from different runs of
        ``make generate``.
    """
    info = json.loads(resources.files("railsim.generated").joinpath("vehicle.json").read_text())
    if info["model_sha256"] != vehicle.MODEL_SHA256:
        raise RuntimeError("generated/vehicle.json and generated/vehicle.py disagree: run `make generate`")
    return info


def coordinates():
    """The 17 coordinate names in docs/model.md's order."""
    return tuple(sidecar()["coordinates"])


def bodies():
    """Body name -> its coordinate names."""
    return {body: tuple(names) for body, names in sidecar()["bodies"].items()}


def body_of_coordinate():
    """Index of each coordinate -> the name of its body, as a tuple of length n."""
    owner = {name: body for body, names in bodies().items() for name in names}
    return tuple(owner[name] for name in coordinates())
