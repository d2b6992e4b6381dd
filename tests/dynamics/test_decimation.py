"""Decimated runs: the anti-alias filter is scipy's, and the output is the filtered full-rate record."""

from __future__ import annotations

import numpy as np
import pytest

import gearcore
from tests._helpers import CRACK


def test_antialias_taps_are_scipys_decimation_filter():
    signal_ = pytest.importorskip("scipy.signal")
    for d in (2, 5, 10):
        taps = gearcore.dynamics.decimation.antialias_taps(d)
        assert np.allclose(taps, signal_.firwin(20 * d + 1, 1.0 / d, window="hamming"), rtol=0, atol=1e-15)


def test_decimated_output_is_the_filtered_full_rate_record():
    d = 5
    full = gearcore.simulate(duration=0.05, defects=CRACK, discard=0.05)
    decimated = gearcore.simulate(duration=0.05, defects=CRACK, discard=0.05, decimate=d)
    picked = gearcore.simulate(duration=0.05, defects=CRACK, discard=0.05, decimate=d, antialias=False)
    assert decimated.fs == full.fs / d and np.array_equal(decimated.t, full.t[::d])
    assert np.array_equal(picked.q, full.q[::d]) and np.array_equal(decimated.stiffness, full.stiffness[::d])
    # An independent reference: the longer full-rate run convolved with the taps, centred.
    half = 10 * d
    longer = gearcore.simulate(duration=0.05 + 2 * half / full.fs, defects=CRACK, discard=0.05 - half / full.fs)
    assert longer.t[half] == pytest.approx(full.t[0], abs=1e-12)
    taps = gearcore.dynamics.decimation.antialias_taps(d)
    reference = np.convolve(longer.q, taps, mode="valid")[::d][: decimated.q.size]
    assert np.allclose(decimated.q, reference, rtol=0, atol=1e-12 * np.abs(full.q).max())
    # The filter removes the content above the new Nyquist frequency that picking aliases.
    assert not np.allclose(decimated.q, picked.q, rtol=0, atol=1e-3 * full.static_deflection)
