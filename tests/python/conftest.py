"""Shared by the Python package's tests: where the data and the executable are, and a way to
run the command line beside the package (ctest sets PYTHONPATH and LIGHTWELL_EXECUTABLE)."""

import os
import shutil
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


@pytest.fixture(scope="session", autouse=True)
def _keep_outputs_for_the_scan(tmp_path_factory):
    """Under ctest, what lightwell wrote is kept for the suite's NaN/Inf scan, as the C++
    tests keep theirs (tests/support/keep_outputs.h): every file of a folder that holds a
    report.json or a summary.json, and every image."""
    yield
    root = os.environ.get("LIGHTWELL_SCAN_OUTPUTS")
    if not root:
        return
    base = tmp_path_factory.getbasetemp()
    into = Path(root) / f"python-{os.getpid()}"
    for f in base.rglob("*"):
        if not f.is_file():
            continue
        dirs = [d for d in f.parents if d == base or base in d.parents]
        if f.suffix.lower() in (".exr", ".hdr") or any(
                (d / "report.json").exists() or (d / "summary.json").exists() for d in dirs):
            to = into / f.relative_to(base)
            to.parent.mkdir(parents=True, exist_ok=True)
            try:
                os.link(f, to)
            except OSError:
                shutil.copyfile(f, to)
