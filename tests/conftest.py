"""Shared fixtures: the Table 1 parameter set and a CLI runner."""

import pytest
from click.testing import CliRunner

from railsim.cli.main import cli
from railsim.parameters import load_parameter_set


@pytest.fixture(scope="session")
def table1():
    return load_parameter_set()


@pytest.fixture
def run_cli():
    """Run ``railsim ARGS...`` in-process; returns the click Result (exit_code, stdout, stderr)."""
    runner = CliRunner()

    def run(*args):
        return runner.invoke(cli, [str(a) for a in args], catch_exceptions=False)

    return run
