"""The documentation site builds as ``make docs`` builds it: warnings are errors, the examples run.

The build works on a copy of docs/ beside links to the rest of the repository (the pages include
its files by relative paths), so that what it generates beside the sources (the gallery's pages,
the API reference's stubs) stays out of the checkout.
"""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.build

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
GENERATED = ("_build", "auto_examples", "api/generated", "sg_execution_times.rst")

if not os.environ.get("CI"):  # CI installs the docs extra (make test-all): there the build must run
    pytest.importorskip("sphinx", reason="the docs extra is not installed (make docs installs it)")


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    """The built site: (source copy, html folder)."""
    folder = tmp_path_factory.mktemp("site")
    repository, html = folder / "repository", folder / "html"
    repository.mkdir()
    for entry in ROOT.iterdir():
        if entry.name not in ("docs", ".git", ".venv"):
            (repository / entry.name).symlink_to(entry)
    source = repository / "docs"
    shutil.copytree(DOCS, source, ignore=shutil.ignore_patterns(*(Path(g).name for g in GENERATED)))
    run = subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-b", "html", str(source), str(html)],
                         capture_output=True, text=True, timeout=900, env={**os.environ, "MPLBACKEND": "agg"})
    assert run.returncode == 0, f"sphinx-build failed:\n{run.stdout[-4000:]}\n{run.stderr[-8000:]}"
    return source, html


def test_pages_exist(site):
    _, html = site
    for page in ("index", "model", "api/index", "auto_examples/index"):
        assert (html / f"{page}.html").is_file(), page
    guide = sorted(p.stem for p in (DOCS / "guide").glob("*.md"))
    assert guide and all((html / "guide" / f"{name}.html").is_file() for name in guide)


def test_api_reference_has_every_public_name(site):
    import railsim

    _, html = site
    assert {p.stem for p in (DOCS / "api").glob("*.rst")} <= {p.stem for p in (html / "api").glob("*.html")}
    missing = [name for name in railsim.__all__ if not (html / "api" / "generated" / f"railsim.{name}.html").is_file()]
    assert not missing, f"no API page for {missing}"
    for module in ("model.components.Body", "model.assembly.VehicleModel", "model.vehicles.paper"):
        assert (html / "api" / "generated" / f"railsim.{module}.html").is_file(), module


def test_every_example_ran_and_drew(site):
    source, html = site
    examples = sorted(p.stem for p in (DOCS / "examples").glob("plot_*.py"))
    assert len(examples) >= 6
    for name in examples:
        assert (html / "auto_examples" / f"{name}.html").is_file(), name
        figures = sorted((source / "auto_examples" / "images").glob(f"sphx_glr_{name}_*.png"))
        assert figures, f"{name} drew no figure"
        assert all((html / "_images" / f.name).is_file() for f in figures), name
