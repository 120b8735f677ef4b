"""The README's Python examples run as written, in order, in one namespace (so they cannot rot)."""

import re
from pathlib import Path

import pytest

from tests.oracles import headline

README = Path(__file__).resolve().parent.parent / "README.md"
BLOCKS = re.findall(r"^```python\n(.*?)^```", README.read_text(), flags=re.MULTILINE | re.DOTALL)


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
