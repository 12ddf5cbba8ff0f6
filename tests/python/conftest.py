"""Fixtures for the Python client's tests (docs/python-client.md, "Tests"): the farm suite's
daemons (tests/farm/conftest.py, loaded under another name so both suites keep their own
conftest), and `client_venv`: a fresh venv in a temporary folder with `pip install` of a copy of
python/ (a copy, so pip's in-tree build leaves the checkout clean), shared by the session;
`oldest_client_venv` the same with the lowest pyzmq and protobuf the package allows.
It skips with pip's last line when pip cannot reach the package index; any other pip failure
fails. `run_client(venv, *code)` runs Python code in that venv and returns what it printed as
JSON on its last line.
"""

from __future__ import annotations

import importlib.util
import json
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location("farm_conftest", ROOT / "tests" / "farm" / "conftest.py")
farm_conftest = importlib.util.module_from_spec(_spec)
sys.modules["farm_conftest"] = farm_conftest
_spec.loader.exec_module(farm_conftest)

slabfarm_bin = farm_conftest.slabfarm_bin  # re-exported fixtures
farm = farm_conftest.farm

PIP_TIMEOUT = 300
NETWORK_SIGNS = ("NewConnectionError", "Failed to establish a new connection", "Temporary failure in name resolution",
                 "Could not find a version that satisfies", "No matching distribution found", "Network is unreachable",
                 "ProxyError", "ConnectTimeoutError", "ReadTimeoutError")


OLDEST = ("pyzmq==24.0.1", "protobuf==3.20.3")  # the lower bounds of python/pyproject.toml


def make_venv(base: Path, *pins: str) -> Path:
    source = base / "python"
    shutil.copytree(ROOT / "python", source, ignore=shutil.ignore_patterns("build", "*.egg-info", "__pycache__"))
    venv = base / "venv"
    made = subprocess.run([sys.executable, "-m", "venv", str(venv)], capture_output=True, text=True, timeout=120)
    if made.returncode != 0:
        pytest.fail(f"python -m venv failed (scripts/setup installs python3-venv):\n{made.stderr}", pytrace=False)
    pip = subprocess.run([str(venv / "bin" / "pip"), "install", "--disable-pip-version-check", "-q", str(source), *pins],
                         capture_output=True, text=True, timeout=PIP_TIMEOUT)
    if pip.returncode != 0:
        last = (pip.stderr.strip().splitlines() or ["(no output)"])[-1]
        if any(sign in pip.stderr for sign in NETWORK_SIGNS):
            pytest.skip(f"pip cannot reach the package index for pyzmq and protobuf: {last}")
        pytest.fail(f"pip install ./python failed:\n{pip.stderr}", pytrace=False)
    return venv


@pytest.fixture(scope="session")
def client_venv(tmp_path_factory) -> Path:
    """The package with the newest dependencies pip finds."""
    return make_venv(tmp_path_factory.mktemp("python-client"))


@pytest.fixture(scope="session")
def oldest_client_venv(tmp_path_factory) -> Path:
    """The package with the oldest dependencies it allows."""
    return make_venv(tmp_path_factory.mktemp("python-client-oldest"), *OLDEST)


def run_client(venv: Path, *code: str, timeout: float = 120, cwd=None) -> object:
    """Runs the `code` parts (each dedented) with slabfarm imported; its last stdout line is
    JSON, returned."""
    script = "import json, slabfarm\n" + "".join(textwrap.dedent(part) for part in code)
    proc = subprocess.run([str(venv / "bin" / "python"), "-c", script], capture_output=True, text=True,
                          timeout=timeout, cwd=cwd)
    assert proc.returncode == 0, f"the client script failed ({proc.returncode}):\n{script}\n{proc.stderr}"
    lines = proc.stdout.strip().splitlines()
    assert lines, f"the client script printed nothing:\n{script}\n{proc.stderr}"
    return json.loads(lines[-1])
