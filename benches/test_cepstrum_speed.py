"""pytest-benchmark suite of the power cepstrum against numpy.fft and scipy.fft compositions,
one group per size. Not part of the default test run:

    python -m pytest benches/test_cepstrum_speed.py --benchmark-columns=min,mean,rounds
"""

from __future__ import annotations

import os

import numpy as np
import pytest
import scipy.fft as sfft

import gearcore


def composition(fft, x, **workers):
    return fft.irfft(np.log(np.abs(fft.rfft(x - x.mean(), **workers)) ** 2), len(x), **workers)


IMPLEMENTATIONS = {
    "gearcore": lambda x: gearcore.power_cepstrum(x, scaling="spectrum")[1],
    "gearcore 1 thread": lambda x: gearcore.power_cepstrum(x, scaling="spectrum", threads=1)[1],
    "numpy.fft": lambda x: composition(np.fft, x),
    "scipy.fft workers=1": lambda x: composition(sfft, x, workers=1),
    f"scipy.fft workers={os.cpu_count()}": lambda x: composition(sfft, x, workers=-1),
}


@pytest.mark.parametrize("n", [2**16, 2**20, 2**24, 1_000_003])
@pytest.mark.parametrize("impl", list(IMPLEMENTATIONS))
def test_power_cepstrum(benchmark, impl, n):
    benchmark.group = f"power cepstrum n={n}"
    x = np.random.default_rng(0).normal(size=n)
    run = IMPLEMENTATIONS[impl]
    c = benchmark.pedantic(run, args=(x,), rounds=3 if n >= 2**24 else 5, warmup_rounds=1)
    # Same numbers up to the constant that the DC bin and the floor shift every coefficient by.
    reference = composition(sfft, x, workers=1)
    shift = (c - reference)[1:]
    assert np.max(np.abs(shift - shift.mean())) < 1e-9
