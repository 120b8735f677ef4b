"""The paper's car with secondary yaw dampers: a longitudinal damper pair between each bogie and the
carbody at +-d_yd (four dampers), rate rho_yd each."""

from ..components import yaw_pair
from . import paper

TITLE = "the paper's car with secondary yaw dampers (a pair per bogie at +-d_yd)"
PARAMETER_SETS = ("paper-yaw-dampers",)


def yaw_dampers(carbody, bogie, j, p):
    """Bogie j's yaw damper pair: deflection d_yd (psi_c - psi_bj), no stiffness."""
    return yaw_pair(f"yaw dampers, bogie {j}", carbody, bogie, 0, p["rho_yd"], p["d_yd"])


def build(name="paper-yaw-dampers"):
    return paper.build(name, extra_springs=yaw_dampers)
