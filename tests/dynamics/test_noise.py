"""Measurement noise: reproducible per seed, at the requested level."""

from __future__ import annotations

import numpy as np
import pytest

import gearcore
from tests._helpers import CRACK


def test_noise_is_reproducible_per_seed_and_has_the_requested_level():
    kwargs = dict(duration=0.2, defects=CRACK)
    clean = gearcore.simulate(**kwargs)
    a = gearcore.simulate(**kwargs, noise={"q": 2e-7}, seed=11)
    b = gearcore.simulate(**kwargs, noise={"q": 2e-7}, seed=11)
    c = gearcore.simulate(**kwargs, noise={"q": 2e-7}, seed=12)
    both = gearcore.simulate(**kwargs, noise={"q": 2e-7, "acceleration": 1.0}, seed=11)
    assert np.array_equal(a.q, b.q) and not np.array_equal(a.q, c.q)
    assert np.array_equal(both.q, a.q)  # one stream per quantity
    assert np.array_equal(a.acceleration, clean.acceleration)
    assert np.std(a.q - clean.q) == pytest.approx(2e-7, rel=0.05)
    unseeded = gearcore.simulate(**kwargs, noise={"q": 2e-7})
    assert unseeded.record.seed is not None
    assert np.array_equal(gearcore.simulate(**kwargs, noise={"q": 2e-7}, seed=unseeded.record.seed).q, unseeded.q)
