"""The README and the documentation name only paths that exist and commands that railsim has, and link
only to files and headings that exist."""

import re
from pathlib import Path

import pytest

from railsim.cli.main import cli

ROOT = Path(__file__).resolve().parent.parent
DOCUMENTS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")), *sorted((ROOT / "docs" / "guide").glob("*.md")),
             *sorted(ROOT.glob("solver/**/README.md"))]
FOLDERS = ("model", "codegen", "generated", "solver", "tests", "docs", ".ci")
PATH = re.compile(r"`((?:" + "|".join(re.escape(f) for f in FOLDERS) + r")/[^`\s]*)`")
COMMAND = re.compile(r"`railsim ([a-z][\w-]*)")
# A relative Markdown link or image, [text](target#anchor): its target and anchor.
LINK = re.compile(r"\]\((?![a-z]+:)([^)\s#]*)(?:#([^)\s]*))?\)")
FENCE = re.compile(r"^ *```.*?^ *```", flags=re.MULTILINE | re.DOTALL)


def _paths(text):
    """Repository paths in backticks, less placeholders (``generated/<vehicle>.py``) and globs."""
    found = (m.group(1).rstrip(".,;:)") for m in PATH.finditer(text))
    return sorted({p.split("::")[0] for p in found if not re.search(r"[<>*{]", p)})


def _anchors(text):
    """The anchors of a page's headings, as GitHub and MyST (``myst_heading_anchors``) make them."""
    headings = re.findall(r"^#{1,6} +(.+?) *$", FENCE.sub("", text), flags=re.MULTILINE)
    return {re.sub(r"[^\w\- ]", "", h.strip().lower()).replace(" ", "-") for h in headings}


def _broken_links(document):
    """The relative links of a document, outside code, whose file or heading does not exist. A target
    without a suffix is a Sphinx document name (``guide/getting-started``), which the site's build checks."""
    broken = []
    for target, anchor in LINK.findall(FENCE.sub("", document.read_text())):
        page = (document.parent / target) if target else document
        if target and not page.suffix:
            continue
        if not page.exists():
            broken.append(target)
        elif anchor and page.suffix == ".md" and anchor not in _anchors(page.read_text()):
            broken.append(f"{target}#{anchor}")
    return broken


@pytest.mark.parametrize("document", DOCUMENTS, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_path_named_exists(document):
    missing = [p for p in _paths(document.read_text()) if not (ROOT / p).exists()]
    assert not missing, f"{document.relative_to(ROOT)} names paths that do not exist: {missing}"


@pytest.mark.parametrize("document", DOCUMENTS, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_command_named_exists(document):
    named = set(COMMAND.findall(document.read_text()))
    assert named <= set(cli.commands), f"{document.relative_to(ROOT)} names commands railsim lacks: {named - set(cli.commands)}"


@pytest.mark.parametrize("document", DOCUMENTS, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_link_leads_somewhere(document):
    broken = _broken_links(document)
    assert not broken, f"{document.relative_to(ROOT)} links to files or headings that do not exist: {broken}"


def test_the_checks_find_what_they_look_for():
    """The patterns see a path, a command, a link and a heading's anchor as the documents write them."""
    assert _paths("see `model/components.py`, `generated/<vehicle>.py` and `solver/cli/main.py`.") == [
        "model/components.py", "solver/cli/main.py"]
    assert COMMAND.findall("run `railsim sweep plot STORE` or `railsim critical-speed --linear`") == [
        "sweep", "critical-speed"]
    assert _anchors("# Getting started\n```sh\n# a comment\n```\n## Exit statuses and outputs\n"
                    "### dop853's step bound\n## `make bench`\n## The Hopf diagram (Fig. 9)\n") == {
        "getting-started", "exit-statuses-and-outputs", "dop853s-step-bound", "make-bench",
        "the-hopf-diagram-fig-9"}
    assert LINK.findall("[a](guide/x.md#y-z), ![b](../_static/p.png), [c](#here), [d](https://x.org/a)") == [
        ("guide/x.md", "y-z"), ("../_static/p.png", ""), ("", "here")]
