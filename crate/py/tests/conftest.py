"""Shared fixtures: the repository, the `sttw` binary the CLI tests drive."""

import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[3]


@pytest.fixture(scope="session")
def repo() -> pathlib.Path:
    return REPO


@pytest.fixture(scope="session")
def sttw_bin() -> pathlib.Path:
    """$STTW_BIN (scripts/test.sh sets it), else target/debug/sttw built now."""
    path = os.environ.get("STTW_BIN")
    if path:
        return pathlib.Path(path)
    subprocess.run(["cargo", "build", "-q", "-p", "sttw-cli"], cwd=REPO, check=True)
    return REPO / "target" / "debug" / "sttw"
