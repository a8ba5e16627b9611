"""Shared by the Python package's tests: where the data and the executable are, and a way to
run the command line beside the package (ctest sets PYTHONPATH and LIGHTWELL_EXECUTABLE)."""

import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "data"


@pytest.fixture(scope="session")
def data() -> Path:
    return DATA


@pytest.fixture(scope="session")
def cli():
    """Runs `lightwell ARGS...` quietly; fails the test on a non-zero exit."""
    import lightwell

    exe = lightwell.executable()

    def run(*args, check=True):
        r = subprocess.run([exe, "--quiet", *map(str, args)], capture_output=True, text=True)
        if check and r.returncode != 0:
            pytest.fail(f"lightwell {' '.join(map(str, args))} exited {r.returncode}:\n{r.stderr}")
        return r

    return run
