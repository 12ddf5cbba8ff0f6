"""Fixtures for the PSD conformance suite (the document model lives in psd_doc.py).

The suite holds the ten checks of docs/psd-format.md §8 against files our writer produced:
test_structure (1, own walker), test_names_tree (2, 3), test_names_both_ways (2, also
psd-tools' files read by inspect), test_properties (4, 5), test_pixels
(6), test_composite (7, and the `slabfarm sample` document), test_psb (8), test_depth_matrix
(9), test_limits and test_imagemagick (10), test_encoded (planes vs pre-encoded rows).
test_editors: GIMP and Krita as readers, psd-tools' rebuild of the composite
(docs/editors.md; its own ctest, editors_conformance).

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


