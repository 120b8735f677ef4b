"""The README and the documentation name only paths that exist and commands that railsim has."""

import re
from pathlib import Path

import pytest

from railsim.cli.main import cli

ROOT = Path(__file__).resolve().parent.parent
DOCUMENTS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")), *sorted(ROOT.glob("solver/**/README.md"))]
FOLDERS = ("model", "codegen", "generated", "solver", "tests", "docs", ".ci")
PATH = re.compile(r"`((?:" + "|".join(re.escape(f) for f in FOLDERS) + r")/[^`\s]*)`")
COMMAND = re.compile(r"`railsim ([a-z][\w-]*)")


def _paths(text):
    """Repository paths in backticks, less placeholders (``generated/<vehicle>.py``) and globs."""
    found = (m.group(1).rstrip(".,;:)") for m in PATH.finditer(text))
    return sorted({p.split("::")[0] for p in found if not re.search(r"[<>*{]", p)})


@pytest.mark.parametrize("document", DOCUMENTS, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_path_named_exists(document):
    missing = [p for p in _paths(document.read_text()) if not (ROOT / p).exists()]
    assert not missing, f"{document.relative_to(ROOT)} names paths that do not exist: {missing}"


@pytest.mark.parametrize("document", DOCUMENTS, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_command_named_exists(document):
    named = set(COMMAND.findall(document.read_text()))
    assert named <= set(cli.commands), f"{document.relative_to(ROOT)} names commands railsim lacks: {named - set(cli.commands)}"


def test_the_checks_find_what_they_look_for():
    """The patterns see a path and a command as the documents write them."""
    assert _paths("see `model/components.py`, `generated/<vehicle>.py` and `solver/cli/main.py`.") == [
        "model/components.py", "solver/cli/main.py"]
    assert COMMAND.findall("run `railsim sweep plot STORE` or `railsim critical-speed --linear`") == [
        "sweep", "critical-speed"]
