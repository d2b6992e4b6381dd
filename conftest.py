"""Test configuration shared by tests/ and the package's doctests (pytest --doctest-modules)."""

from __future__ import annotations

import importlib.util
import os
import sys

import numpy as np
import pytest

# gearcore.plot imports pyplot, whose default backend may want a display (none in CI).
os.environ.setdefault("MPLBACKEND", "Agg")


@pytest.fixture(autouse=True)
def _doctest_scope(request: pytest.FixtureRequest):
    test = getattr(request.node, "dtest", None)  # a DoctestItem's doctest.DocTest
    if test is None:
        yield
        return
    # numpy as np in every example, as numpy's and scipy's own doctests have it.
    test.globs.setdefault("np", np)
    yield
    # The plot examples leave their figures open; pyplot warns (an error here) past 20 of them.
    if "matplotlib.pyplot" in sys.modules:
        sys.modules["matplotlib.pyplot"].close("all")


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    h5py = importlib.util.find_spec("h5py") is not None
    for item in items:
        test = getattr(item, "dtest", None)
        if test is None:
            continue
        if not h5py and test.name.startswith("gearcore.io.hdf5."):
            item.add_marker(pytest.mark.skip(reason="h5py is not installed (optional: pip install h5py)"))
