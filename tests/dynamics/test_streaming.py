"""The Welch spectrum accumulated while a run streams, against scipy, and its cepstrum against the
definition; the accumulator does not depend on the chunking.
"""

from __future__ import annotations

import numpy as np
import pytest

import gearcore
from tests._helpers import CRACK


def test_welch_spectrum_of_a_run_matches_scipy_and_its_cepstrum_the_definition():
    signal_ = pytest.importorskip("scipy.signal")
    settings = gearcore.Welch(nperseg=1024, noverlap=300, window="hann")
    result = gearcore.simulate(duration=0.5, defects=CRACK, spectrum=settings)
    f, pxx = signal_.welch(result.q, fs=result.fs, nperseg=1024, noverlap=300, window="hann")
    assert np.array_equal(result.spectrum.f, f)
    assert np.allclose(result.spectrum.pxx, pxx, rtol=1e-10, atol=0)
    assert result.spectrum.segments == (result.q.size - 1024) // (1024 - 300) + 1
    # Power cepstrum from scipy's two-sided spectrum, DC bin from its neighbour, floored.
    _, two_sided = signal_.welch(result.q, fs=result.fs, nperseg=1024, noverlap=300, return_onesided=False)
    two_sided[0] = two_sided[1]
    two_sided = np.maximum(two_sided, 1e-16 * two_sided.max())
    reference = np.fft.ifft(np.log(two_sided)).real
    assert np.allclose(result.spectrum.cepstrum, reference, rtol=0, atol=1e-10)
    assert np.array_equal(result.spectrum.quefrency, np.arange(1024) / result.fs)


def test_one_segment_cepstrum_is_that_of_gearcore_power_cepstrum():
    # One boxcar segment of the whole record: the Welch estimate is the periodogram.
    q = gearcore.simulate(duration=0.2, defects=CRACK).q
    acc = gearcore.signal.averaging.WelchAccumulator(20_000.0, gearcore.Welch(nperseg=q.size, window="boxcar"))
    acc.update(q)
    tau, c = gearcore.power_cepstrum(q, fs=20_000.0)
    assert np.array_equal(acc.result().quefrency, tau)
    assert np.allclose(acc.result().cepstrum, c, rtol=0, atol=1e-10)


def test_welch_accumulator_does_not_depend_on_the_chunking():
    x = np.random.default_rng(1).standard_normal(10_000)
    results = []
    for pieces in (1, 3, 997):
        settings = gearcore.Welch(nperseg=256, scaling="spectrum", window="hamming")
        acc = gearcore.signal.averaging.WelchAccumulator(1000.0, settings)
        for piece in np.array_split(x, pieces):
            acc.update(piece)
        results.append(acc.result())
    assert all(
        np.array_equal(r.pxx, results[0].pxx) and np.array_equal(r.cepstrum, results[0].cepstrum) for r in results
    )
    signal_ = pytest.importorskip("scipy.signal")
    _, pxx = signal_.welch(x, fs=1000.0, nperseg=256, window="hamming", scaling="spectrum")
    assert np.allclose(results[0].pxx, pxx, rtol=1e-10, atol=0)


def test_welch_settings_are_checked():
    with pytest.raises(ValueError, match="noverlap"):
        gearcore.Welch(nperseg=64, noverlap=64)
    with pytest.raises(ValueError, match="window"):
        gearcore.Welch(window="kaiser")
    with pytest.raises(ValueError, match="spectrum"):
        gearcore.simulate(duration=0.1, spectrum=gearcore.Welch(signal="theta1"))
    with pytest.raises(TypeError, match="spectrum"):
        gearcore.simulate(duration=0.1, spectrum=1024)
    with pytest.raises(ValueError, match="nperseg"):
        gearcore.simulate(duration=0.01, spectrum=gearcore.Welch(nperseg=4096))
