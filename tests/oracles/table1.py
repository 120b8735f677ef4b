"""Table 1 for the tests: docs/model.md's values re-typed, and the parameter file read without the solver."""

import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

# docs/model.md "Table 1 as a parameter set", written out independently of the file.
TABLE1_MODEL_MD = dict(
    m_c=30760.0, m_b=2300.0, m_o=1410.0, I_cx=53596.0, I_cz=1661732.0, I_bx=2240.0,
    I_bz=2965.0, I_oy=980.0, I_ox=100.0, I_oz=100.0,
    k_cx=133e3, k_cy=133e3, k_cz=473e3, k_ox=256e3, k_oy=885e3, k_oz=904e3,
    rho_cx=0.0, rho_cy=25e3, rho_cz=18e3, rho_ox=0.0, rho_oy=0.0, rho_oz=3.67e3,
    l=8.6, d_s=1.0, d_o=1.0, e=0.7175, a=1.28, h_cc=1.24, h_ob=0.01, h_cb=0.06, r0=0.46,
    Q=51250.0, chi=190.0, chi_s=0.83, lam=0.14, v_max=50.0,
    mu=0.3, delta_fl=9.1e-3, k_fl=1.46e7,
)


def table1_file_values():
    """The values of model/parameter_sets/table1.toml by name [SI]."""
    with (ROOT / "model" / "parameter_sets" / "table1.toml").open("rb") as f:
        data = tomllib.load(f)
    return {name: float(entry["value"] if isinstance(entry, dict) else entry)
            for name, entry in data["parameters"].items()}


def table1_values():
    """Table 1 from the file, with docs/model.md's defaults: f11 = f33 = chi Q, f12 = f22 = 0, switches off
    (Polach's creep law among them)."""
    values = table1_file_values()
    values.setdefault("f11", values["chi"] * values["Q"])
    values.setdefault("f33", values["chi"] * values["Q"])
    for name in ("f12", "f22", "flange_smoothing", "gyro_lateral", "wheelset_roll_primary", "polach"):
        values.setdefault(name, 0.0)
    return values
