import pytest

from hostile_cli import Cli


@pytest.fixture
def cli(capsys, tmp_path):
    """The command line in this process (hostile_cli.Cli)."""
    return Cli(capsys, tmp_path)
