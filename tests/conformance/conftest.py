"""Fixtures for the PSD conformance suite (the document model lives in psd_doc.py).

Environment: PSDGEN_BIN (required: the suite fails, it does not skip, without it),
SLABFARM_BIN, CONVERT_BIN (ImageMagick 6, /usr/bin/convert; identify is looked up beside
it).
"""

from __future__ import annotations

import os

import pytest

from psd_doc import Generator

# --- running psdgen ------------------------------------------------------------------------

def _required_bin(var: str) -> str:
    path = os.environ.get(var)
    if not path:
        pytest.fail(f"{var} is not set: the conformance suite needs it (see conftest.py)",
                    pytrace=False)
    if not os.access(path, os.X_OK):
        pytest.fail(f"{var}={path} is not an executable file", pytrace=False)
    return path


@pytest.fixture(scope="session")
def psdgen_bin() -> str:
    return _required_bin("PSDGEN_BIN")


@pytest.fixture(scope="session")
def slabfarm_bin() -> str:
    return _required_bin("SLABFARM_BIN")


@pytest.fixture(scope="session")
def convert_bin() -> str:
    return _required_bin("CONVERT_BIN")


@pytest.fixture
def psdgen(psdgen_bin, tmp_path) -> Generator:
    return Generator(psdgen_bin, tmp_path)


@pytest.fixture(scope="module")
def module_psdgen(psdgen_bin, tmp_path_factory) -> Generator:
    """For module-scoped documents shared by several tests."""
    return Generator(psdgen_bin, tmp_path_factory.mktemp("docs"))


