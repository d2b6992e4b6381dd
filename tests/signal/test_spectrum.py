"""power_spectrum and zoom_spectrum against scipy.signal and the DFT on its bins."""

import numpy as np
import pytest
import scipy.signal as ss
from hypothesis import given, settings
from hypothesis import strategies as st

import gearcore
import gearcore.signal.cepstrum
import gearcore.signal.readings
import gearcore.signal.spectrum
from tests.signal._helpers import rel_err


@pytest.mark.parametrize("window", ["hann", "boxcar", "hamming", "blackman", "flattop", ("kaiser", 8.6)])
@pytest.mark.parametrize("detrend", ["constant", "linear", False])
@pytest.mark.parametrize("scaling", ["density", "spectrum"])
@pytest.mark.parametrize("n, nfft", [(1000, None), (999, None), (257, 512), (1000, 601), (1, None)])
def test_power_spectrum_matches_scipy_periodogram(rng, window, detrend, scaling, n, nfft):
    x = rng.normal(size=n) + 0.3 * np.arange(n) / n + 2.0
    f, S = gearcore.power_spectrum(x, fs=123.0, window=window, detrend=detrend, scaling=scaling, nfft=nfft)
    f_ref, S_ref = ss.periodogram(x, fs=123.0, window=window, detrend=detrend, scaling=scaling, nfft=nfft)
    np.testing.assert_array_equal(f, f_ref)
    # One sample with its trend removed is zero in both, up to scipy's rounding (1e-33).
    scale = max(np.max(np.abs(S_ref)), 1e-20)
    assert np.max(np.abs(S - S_ref)) <= 1e-10 * scale


def test_power_spectrum_along_any_axis_of_nd_arrays(rng):
    x = rng.normal(size=(3, 400, 2))
    for axis in (0, 1, -1, -2):
        f, S = gearcore.power_spectrum(x, fs=2.0, window="hann", axis=axis)
        f_ref, S_ref = ss.periodogram(x, fs=2.0, window="hann", axis=axis)
        assert S.shape == S_ref.shape
        assert rel_err(S, S_ref) < 1e-10


def test_large_prime_lengths(rng):
    n = 100_003  # prime: RustFFT's Rader / Bluestein paths
    x = rng.normal(size=n)
    _, S = gearcore.power_spectrum(x, fs=3.0, window="hann")
    _, S_ref = ss.periodogram(x, fs=3.0, window="hann")
    assert rel_err(S, S_ref) < 1e-10
    _, c = gearcore.power_cepstrum(x)
    log_s = np.log(np.abs(np.fft.rfft(x - x.mean())) ** 2 / n)
    log_s[0] = log_s[1]
    assert rel_err(c, np.fft.irfft(log_s, n)) < 1e-10
    _, Z = gearcore.zoom_spectrum(x, 3.0, 0.1, 0.2, 333)
    assert rel_err(Z, ss.zoom_fft(x, [0.1, 0.2], m=333, fs=3.0)) < 1e-10


def test_power_spectrum_takes_window_weights_and_integer_input(rng):
    x = rng.integers(-5, 5, size=300)
    w = rng.uniform(0.5, 1.0, size=300)
    _, S = gearcore.power_spectrum(x, window=w)
    _, S_ref = ss.periodogram(x.astype(float), window=w)
    assert rel_err(S, S_ref) < 1e-10


@settings(max_examples=40, deadline=None)
@given(
    n=st.integers(1, 300),
    extra=st.integers(-100, 100),
    window=st.sampled_from(["hann", "boxcar", "flattop"]),
    detrend=st.sampled_from(["constant", "linear", False]),
    seed=st.integers(0, 2**32 - 1),
)
def test_power_spectrum_matches_scipy_for_any_length(n, extra, window, detrend, seed):
    x = np.random.default_rng(seed).normal(size=n) + 1.0
    nfft = max(1, n + extra)
    _, S = gearcore.power_spectrum(x, window=window, detrend=detrend, nfft=nfft)
    _, S_ref = ss.periodogram(x, window=window, detrend=detrend, nfft=nfft)
    # n = 1 detrended: zero here, scipy's rounding residue (1e-30) there; judged against the
    # rounding of a signal of this power.
    scale = max(np.max(np.abs(S_ref)), 1e-12 * np.mean(x**2))
    assert np.max(np.abs(S - S_ref)) <= 1e-10 * scale


@pytest.mark.parametrize("n, m, endpoint", [(4000, 501, True), (4000, 500, False), (997, 2000, False), (1, 3, False)])
def test_zoom_spectrum_matches_scipy_zoom_fft(rng, n, m, endpoint):
    x = rng.normal(size=(2, n))
    f, Z = gearcore.zoom_spectrum(x, 20_000.0, 176.0, 226.0, m, endpoint=endpoint)
    Z_ref = ss.zoom_fft(x, [176.0, 226.0], m=m, fs=20_000.0, endpoint=endpoint)
    np.testing.assert_allclose(f, np.linspace(176.0, 226.0, m, endpoint=endpoint), rtol=1e-15)
    assert Z.dtype == np.complex128 and Z.shape == Z_ref.shape
    assert rel_err(Z, Z_ref) < 1e-10


def test_zoom_spectrum_equals_the_dft_on_its_bins(rng):
    # On the FFT's own grid the zoom is the FFT.
    x = rng.normal(size=1000)
    f, Z = gearcore.zoom_spectrum(x, 1000.0, 100.0, 200.0, 100)
    assert rel_err(Z, np.fft.fft(x)[100:200]) < 1e-11
