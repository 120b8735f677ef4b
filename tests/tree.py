"""A copy of railsim's sources in the layout of an installed wheel, for tests that edit or lock it."""

import shutil
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
# The folder of each package, as pyproject.toml's package-dir maps it.
LAYOUT = {"railsim": "solver", "railsim/model": "model", "railsim/codegen": "codegen",
          "railsim/generated": "generated"}


def copy_installed_layout(target):
    """Copy the sources into ``target/railsim`` as a wheel installs them; returns that folder.

    With ``target`` first on PYTHONPATH, ``import railsim`` runs the copy."""
    for package, folder in LAYOUT.items():
        shutil.copytree(ROOT / folder, Path(target) / package, dirs_exist_ok=True,
                        ignore=shutil.ignore_patterns("__pycache__"))
    return Path(target) / "railsim"
