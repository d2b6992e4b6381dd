"""Helpers shared by the spectrum and cepstrum tests (their rng fixture is in conftest.py)."""

import numpy as np


def rel_err(a, b):
    """Largest difference relative to the largest reference value (bins near zero included)."""
    return np.max(np.abs(np.asarray(a) - np.asarray(b))) / np.max(np.abs(b))
