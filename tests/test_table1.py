"""The default parameter file is docs/model.md's Table 1 (tests/oracles/table1.py)."""

from tests.oracles.table1 import TABLE1_MODEL_MD, table1_file_values


def test_table1_file_is_model_md():
    """The default parameter file holds exactly docs/model.md's Table 1 (no typo in the TOML)."""
    assert table1_file_values() == TABLE1_MODEL_MD
