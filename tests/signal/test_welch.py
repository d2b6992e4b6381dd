"""Welch's estimate against scipy.signal.welch, and the accumulator of a streamed signal against
the one-shot estimate; the (axis, values) returns of the cepstra."""

import warnings

import numpy as np
import pytest
import scipy.signal as ss

import gearcore
import gearcore.signal
from gearcore.signal.averaging import WelchAccumulator, cepstrum_of_spectrum


@pytest.fixture
def rng():
    return np.random.default_rng(20261221)


def assert_close(got, want, rtol=1e-12):
    """Each bin to rtol of its own value (white noise has no bin near zero), shapes equal; the
    DC bin of a boxcar segment less its mean is rounding noise (1e-33 here), judged against
    the rounding of the largest bin."""
    assert got.shape == want.shape
    np.testing.assert_allclose(got, want, rtol=rtol, atol=1e-15 * np.max(np.abs(want)))


@pytest.mark.parametrize("window", ["hann", "boxcar", "hamming", "blackman", "flattop", ("kaiser", 8.6)])
@pytest.mark.parametrize(
    "n, nperseg, noverlap, nfft",
    [
        (1000, None, None, None),  # scipy's defaults: 256, 128
        (999, 101, 0, None),  # odd lengths, no overlap
        (1001, 64, 63, 100),  # the largest overlap, zero padding
        (777, 200, 50, 257),  # odd nfft
        (300, 300, None, None),  # one segment
    ],
)
@pytest.mark.parametrize("scaling", ["density", "spectrum"])
def test_welch_matches_scipy(rng, window, n, nperseg, noverlap, nfft, scaling):
    x = rng.normal(size=n) + 0.5
    kwargs = {"fs": 123.0, "window": window, "nperseg": nperseg, "noverlap": noverlap, "nfft": nfft, "scaling": scaling}
    f, P = gearcore.signal.welch(x, **kwargs)
    f_ref, P_ref = ss.welch(x, **kwargs)
    np.testing.assert_array_equal(f, f_ref)
    assert_close(P, P_ref)


@pytest.mark.parametrize("detrend", ["constant", "linear", False])
@pytest.mark.parametrize("average", ["mean", "median"])
def test_welch_detrends_and_averages_as_scipy(rng, detrend, average):
    x = rng.normal(size=5000) + 0.01 * np.arange(5000) + 3.0
    _, P = gearcore.signal.welch(x, fs=2.0, nperseg=500, detrend=detrend, average=average)
    _, P_ref = ss.welch(x, fs=2.0, nperseg=500, detrend=detrend, average=average)
    assert_close(P, P_ref)
    if average == "median":  # an even number of segments too (the middle pair's mean)
        _, P = gearcore.signal.welch(x[:4750], fs=2.0, nperseg=500, detrend=detrend, average=average)
        _, P_ref = ss.welch(x[:4750], fs=2.0, nperseg=500, detrend=detrend, average=average)
        assert_close(P, P_ref)


@pytest.mark.parametrize("axis", [0, 1, -1, -3])
def test_welch_along_any_axis_of_nd_arrays(rng, axis):
    x = rng.normal(size=(120, 111, 130))
    f, P = gearcore.signal.welch(x, fs=10.0, nperseg=50, axis=axis)
    f_ref, P_ref = ss.welch(x, fs=10.0, nperseg=50, axis=axis)
    np.testing.assert_array_equal(f, f_ref)
    assert_close(P, P_ref)


def test_welch_defaults_are_scipys(rng):
    x = rng.normal(size=100)
    f, P = gearcore.signal.welch(x)  # nperseg 256 capped at the length, silently
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # scipy warns of the cap even by default
        f_ref, P_ref = ss.welch(x)
    np.testing.assert_array_equal(f, f_ref)
    assert f.size == 51
    assert_close(P, P_ref)
    # A window's weights set nperseg; an explicit nperseg beyond the signal is capped with a warning.
    w = np.linspace(0.5, 1.0, 40)
    assert_close(gearcore.signal.welch(x, window=w)[1], ss.welch(x, window=w)[1])
    with pytest.warns(UserWarning, match="nperseg"):
        _, P = gearcore.signal.welch(x, nperseg=500)
    assert_close(P, P_ref)


@pytest.mark.parametrize(
    "call, kind, name",
    [
        (lambda x: gearcore.signal.welch(x, nperseg=64, noverlap=64), ValueError, "noverlap"),
        (lambda x: gearcore.signal.welch(x, nperseg=64, nfft=63), ValueError, "nfft"),
        (lambda x: gearcore.signal.welch(x, average="max"), ValueError, "average"),
        (lambda x: gearcore.signal.welch(x, scaling="psd"), ValueError, "scaling"),
        (lambda x: gearcore.signal.welch(x, window="hanm"), ValueError, "window"),
        (lambda x: gearcore.signal.welch(x, window=np.ones(10), nperseg=20), ValueError, "window"),
        (lambda x: gearcore.signal.welch(x, window=np.ones(1000)), ValueError, "window"),
        (lambda x: gearcore.signal.welch(x, window=np.zeros(64)), ValueError, "window"),
        (lambda x: gearcore.signal.welch(x, detrend="quadratic"), ValueError, "detrend"),
        (lambda x: gearcore.signal.welch(x, fs=-1.0), ValueError, "fs"),
        (lambda x: gearcore.signal.welch(x, nperseg=2.5), TypeError, "nperseg"),
        (lambda x: gearcore.signal.welch(np.where(x > 1, np.nan, x)), ValueError, "x"),
        (lambda x: gearcore.signal.welch(x[:0]), ValueError, "x"),
    ],
)
def test_welch_names_the_bad_parameter(rng, call, kind, name):
    with pytest.raises(kind, match=name):
        call(rng.normal(size=500))


def test_the_accumulator_and_welch_give_the_same_numbers(rng):
    x = rng.normal(size=20_000)
    settings = gearcore.Welch(nperseg=1000, noverlap=250, window="blackman", scaling="spectrum")
    acc = WelchAccumulator(50.0, settings)
    for piece in np.array_split(x, 13):
        acc.update(piece)
    f, P = gearcore.signal.welch(x, fs=50.0, window="blackman", nperseg=1000, noverlap=250, scaling="spectrum")
    spectrum = acc.result()
    np.testing.assert_array_equal(spectrum.f, f)
    np.testing.assert_array_equal(spectrum.pxx, P)
    assert spectrum.segments == (20_000 - 250) // 750
    tau, c = cepstrum_of_spectrum(P, 50.0, 1000)
    np.testing.assert_array_equal(spectrum.cepstrum, c)
    np.testing.assert_array_equal(spectrum.quefrency, tau)


def test_the_cepstrum_of_a_welch_spectrum_is_the_definition_on_scipys_two_sided_spectrum(rng):
    x = rng.normal(size=8000) + np.sin(np.arange(8000) * 0.3)
    _, P = gearcore.signal.welch(x, fs=4.0, nperseg=512, nfft=600)
    tau, c = cepstrum_of_spectrum(P, 4.0, 600)
    _, two_sided = ss.welch(x, fs=4.0, nperseg=512, nfft=600, return_onesided=False)
    two_sided[0] = two_sided[1]
    reference = np.fft.ifft(np.log(np.maximum(two_sided, 1e-16 * two_sided.max()))).real
    np.testing.assert_allclose(c, reference, rtol=0, atol=1e-12 * np.abs(reference).max())
    np.testing.assert_array_equal(tau, np.arange(600) / 4.0)


@pytest.mark.parametrize("n", [1000, 2**18])
def test_cepstra_return_their_quefrency_axis_first_as_a_plain_float_array(rng, n):
    x = rng.normal(size=n)
    fs = 250.0
    want = np.arange(n) / fs
    for call in (gearcore.power_cepstrum, gearcore.real_cepstrum, gearcore.complex_cepstrum):
        tau = call(x, fs=fs)[0]
        np.testing.assert_array_equal(tau, want)
        assert tau.dtype == np.float64 and tau.shape == (n,) and tau.flags.c_contiguous and tau.flags.writeable
        # Not a view into another array (the power cepstrum's used to be its complex work space).
        assert not isinstance(tau.base, np.ndarray)
    tau, c, _ = gearcore.complex_cepstrum(x, fs=fs, n=2 * n)
    assert tau.size == c.size == 2 * n and tau[-1] == (2 * n - 1) / fs
