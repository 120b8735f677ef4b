"""The Python examples of the README and of the user guide (docs/guide/) run as written, in order,
in one namespace per page (so they cannot rot)."""

import re
from pathlib import Path

import pytest

from tests.oracles import headline

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
GUIDE = sorted((ROOT / "docs" / "guide").glob("*.md"))


def python_blocks(page):
    """The page's ```python blocks, in order."""
    return re.findall(r"^```python\n(.*?)^```", page.read_text(), flags=re.MULTILINE | re.DOTALL)


BLOCKS = python_blocks(README)
GUIDE_WITH_EXAMPLES = [page for page in GUIDE if python_blocks(page)]
# What a guide page's examples print of the headline numbers; every page with examples has to run.
GUIDE_PRINTS = {
    "linear-stability.md": [f"linear critical speed {headline.LINEAR_CRITICAL:.2f} km/h"],
    "hunting.md": [f"nonlinear critical speed (path): {headline.NONLINEAR_PATH:.2f} km/h",
                   f"linear critical speed: {headline.LINEAR_CRITICAL:.2f} km/h"],
    "profiles.md": [f"at 3 mm: {headline.S1002_CONICITY_3MM:.4f}",
                    f"on S1002/UIC60 1:40: {headline.S1002_LINEAR_CRITICAL:.2f} km/h"],
    # The worked example's coach equals the paper's car with k_cz + k_arb / (2 d_s^2) (the page says why):
    # 215.26 km/h, the built-in car's at k_cz = 973 kN/m (tests/test_vehicle_files.py holds it to 1e-9).
    "your-own-vehicle.md": ["coach 17 N m/rad", "215.26 km/h"],
}
# Files a page's examples work on, copied into the folder they run in (a reader has them beside them).
GUIDE_FILES = {"your-own-vehicle.md": sorted((ROOT / "docs" / "guide" / "own-vehicle").iterdir())}


def test_the_readme_has_python_examples():
    assert len(BLOCKS) >= 3  # a critical speed, a simulation to xarray, a sweep


@pytest.fixture(scope="module")
def namespace(tmp_path_factory):
    return {"__name__": "readme"}, tmp_path_factory.mktemp("readme")


@pytest.mark.parametrize("index", range(len(BLOCKS)))
def test_readme_example(index, namespace, monkeypatch, capsys):
    scope, folder = namespace
    monkeypatch.chdir(folder)  # the figures they save land here
    exec(compile(BLOCKS[index], f"README.md python block {index + 1}", "exec"), scope)
    printed = capsys.readouterr().out
    if index == 0:  # Table 1's linear critical speed, as the paper's Table 1 reproduction gives it
        assert f"linear critical speed {headline.LINEAR_CRITICAL:.2f} km/h" in printed
    if index == 1:
        assert (folder / "response.png").stat().st_size > 10_000
        assert scope["history"]["y_1"].attrs["units"] == "m"
    if index == 2:
        assert (folder / "k_oy.png").exists()
        assert scope["speeds"].dims == ("k_oy",) and scope["speeds"].size == 5


def test_the_guide_pages_checked_have_examples():
    assert set(GUIDE_PRINTS) <= {page.name for page in GUIDE_WITH_EXAMPLES}


@pytest.mark.parametrize("page", GUIDE_WITH_EXAMPLES, ids=lambda page: page.name)
def test_guide_examples(page, tmp_path, monkeypatch, capsys, own_registry):
    """A page's examples run in order in one namespace, as a reader pastes them one after another."""
    monkeypatch.chdir(tmp_path)  # the figures and files they save land here
    monkeypatch.setenv("RAILSIM_CACHE_DIR", str(tmp_path / "cache"))  # vehicles of users' files
    for file in GUIDE_FILES.get(page.name, ()):
        (tmp_path / file.name).write_bytes(file.read_bytes())
    scope = {"__name__": "guide"}
    for index, block in enumerate(python_blocks(page)):
        exec(compile(block, f"docs/guide/{page.name} python block {index + 1}", "exec"), scope)
    printed = capsys.readouterr().out
    for expected in GUIDE_PRINTS.get(page.name, ()):
        assert expected in printed, f"docs/guide/{page.name}: {expected!r} not printed; printed:\n{printed}"
    for figure in tmp_path.glob("*.png"):
        assert figure.stat().st_size > 10_000, figure.name
