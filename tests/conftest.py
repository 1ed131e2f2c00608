"""Shared fixtures: the kinecorr binary under test and the repository's paths."""

import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parent.parent


@pytest.fixture(scope="session")
def kinecorr_bin() -> str:
    path = os.environ.get("KINECORR_BIN")
    if not path or not os.access(path, os.X_OK):
        pytest.fail("set KINECORR_BIN to the built kinecorr binary (scripts/test.sh does)")
    return path


@pytest.fixture
def run(kinecorr_bin):
    def _run(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run([kinecorr_bin, *args], cwd=ROOT, capture_output=True, text=True, timeout=60)

    return _run
