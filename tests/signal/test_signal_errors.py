"""Bad input to the analysis functions: each is a ValueError or TypeError that names the
parameter to fix, never a NaN result or a PanicException."""

import numpy as np
import pytest

import gearcore

X = np.random.default_rng(1).normal(size=256)
TAU = np.arange(256) / 100.0
PAIR = gearcore.GearPair()
F = np.arange(129) * 0.5


def with_nan():
    x = X.copy()
    x[17] = np.nan
    return x


def with_inf():
    x = X.copy()
    x[3] = -np.inf
    return x


CASES = [
    # (call, exception, parameter named in the message)
    (lambda: gearcore.power_spectrum([]), ValueError, "x"),
    (lambda: gearcore.power_spectrum(np.zeros((3, 0))), ValueError, "x"),
    (lambda: gearcore.power_spectrum(3.0), ValueError, "x"),
    (lambda: gearcore.power_spectrum(with_nan()), ValueError, "x"),
    (lambda: gearcore.power_spectrum(with_inf()), ValueError, "x"),
    (lambda: gearcore.power_spectrum(X + 1j), TypeError, "x"),
    (lambda: gearcore.power_spectrum(["a", "b"]), TypeError, "x"),
    (lambda: gearcore.power_spectrum(X, axis=1), ValueError, "axis"),
    (lambda: gearcore.power_spectrum(X, axis=0.5), TypeError, "axis"),
    (lambda: gearcore.power_spectrum(X, fs=0.0), ValueError, "fs"),
    (lambda: gearcore.power_spectrum(X, fs=np.nan), ValueError, "fs"),
    (lambda: gearcore.power_spectrum(X, window="hanm"), ValueError, "window"),
    (lambda: gearcore.power_spectrum(X, window=np.ones(100)), ValueError, "window"),  # too short
    (lambda: gearcore.power_spectrum(X, window=np.zeros(256)), ValueError, "window"),
    (lambda: gearcore.power_spectrum(X, window=("kaiser", -1.0)), ValueError, "window"),
    (lambda: gearcore.power_spectrum(X, detrend="quadratic"), ValueError, "detrend"),
    (lambda: gearcore.power_spectrum(X, scaling="psd"), ValueError, "scaling"),
    (lambda: gearcore.power_spectrum(X, nfft=0), ValueError, "nfft"),
    (lambda: gearcore.power_spectrum(X, nfft=12.5), TypeError, "nfft"),
    (lambda: gearcore.power_cepstrum([1.0]), ValueError, "x"),  # too short to remove the mean
    (lambda: gearcore.power_cepstrum(np.full(64, 2.0)), ValueError, "x"),  # nothing left
    (lambda: gearcore.power_cepstrum(with_nan()), ValueError, "x"),
    (lambda: gearcore.power_cepstrum(X, floor=0.0), ValueError, "floor"),
    (lambda: gearcore.power_cepstrum(X, floor=1.5), ValueError, "floor"),
    (lambda: gearcore.power_cepstrum(X, window="hann", fs=-2.0), ValueError, "fs"),
    (lambda: gearcore.power_cepstrum(np.full(8, 1e200), detrend=False), ValueError, "x"),  # S overflows
    (lambda: gearcore.power_cepstrum(X, threads=0), ValueError, "threads"),
    (lambda: gearcore.power_cepstrum(X, threads=1.5), TypeError, "threads"),
    (lambda: gearcore.real_cepstrum(np.zeros(16)), ValueError, "x"),
    (lambda: gearcore.real_cepstrum(X, n=0), ValueError, "n"),
    (lambda: gearcore.complex_cepstrum(with_inf()), ValueError, "x"),
    (lambda: gearcore.complex_cepstrum(X, n=True), TypeError, "n"),
    (lambda: gearcore.inverse_complex_cepstrum(X, 0.5), TypeError, "nd"),
    (lambda: gearcore.inverse_complex_cepstrum(np.ones((2, 8)), 0), ValueError, "nd"),
    (lambda: gearcore.inverse_complex_cepstrum(np.full(8, 900.0), 0), ValueError, "c"),  # exp overflows
    (lambda: gearcore.zoom_spectrum(X, 100.0, 30.0, 20.0), ValueError, "f_lo"),
    (lambda: gearcore.zoom_spectrum(X, 100.0, 20.0, 20.0), ValueError, "f_lo"),
    (lambda: gearcore.zoom_spectrum(X, 100.0, np.inf, 20.0), ValueError, "f_lo"),
    (lambda: gearcore.zoom_spectrum(X, 100.0, 10.0, 20.0, 0), ValueError, "n"),
    (lambda: gearcore.zoom_spectrum(X, 100.0, 10.0, 20.0, 1, endpoint=True), ValueError, "n"),
    (lambda: gearcore.zoom_spectrum(X, 0.0, 10.0, 20.0), ValueError, "fs"),
    (lambda: gearcore.zoom_spectrum(with_nan(), 100.0, 10.0, 20.0), ValueError, "x"),
    (lambda: gearcore.lifter(TAU, X, [(0.0, 3, 0.01)]), ValueError, "period"),
    (lambda: gearcore.lifter(TAU, X, [(0.1, 0, 0.01)]), ValueError, "count"),
    (lambda: gearcore.lifter(TAU, X, [(0.1, 3, -0.01)]), ValueError, "width"),
    (lambda: gearcore.lifter(TAU, X, [(0.1, 3)]), TypeError, "remove"),
    (lambda: gearcore.lifter(TAU, X, [(0.001, 3, 0.0)]), ValueError, "period"),  # below the step
    (lambda: gearcore.lifter(TAU, X, [(0.1, 10**18, 0.2)]), ValueError, "width"),  # wider than the period
    (lambda: gearcore.lifter(TAU[:100], X), ValueError, "tau"),
    (lambda: gearcore.lifter(TAU + 1.0, X), ValueError, "tau"),
    (lambda: gearcore.lifter(TAU[::-1], X), ValueError, "tau"),
    (lambda: gearcore.lifter(TAU, with_nan()), ValueError, "c"),
    (lambda: gearcore.lifter(TAU, X, keep_below=-1.0), ValueError, "keep_below"),
    (lambda: gearcore.cepstral_edit(X, 0.0), ValueError, "fs"),
    (lambda: gearcore.cepstral_edit(np.zeros(32)), ValueError, "x"),
    (lambda: gearcore.gear_frequencies("22/44", 550.0), TypeError, "pair"),
    (lambda: gearcore.gear_frequencies(PAIR, -1.0), ValueError, "speed_rpm"),
    (lambda: gearcore.sideband_amplitudes(F, X[:129], 60.0, 9.0, [-1, 1]), ValueError, "orders"),  # 69 Hz > 64 Hz
    (lambda: gearcore.sideband_amplitudes(F, X[:129], 30.0, 0.0, [1]), ValueError, "spacing"),
    (lambda: gearcore.sideband_amplitudes(F, X[:129], 30.0, 2.0, [0.5]), TypeError, "orders"),
    (lambda: gearcore.sideband_amplitudes(F[:50], X[:129], 30.0, 2.0, [1]), ValueError, "f"),
    (lambda: gearcore.sideband_amplitudes(F, with_nan()[:129], 30.0, 2.0, [1]), ValueError, "S"),
    (lambda: gearcore.sideband_amplitudes(F, X[:129], 30.0, 2.0, [1], tolerance=-1.0), ValueError, "tolerance"),
    (lambda: gearcore.rahmonic_amplitudes(TAU, X, 0.5, 5), ValueError, "count"),  # 2.5 s > half (1.28 s)
    (lambda: gearcore.rahmonic_amplitudes(TAU, X, -0.5, 1), ValueError, "period"),
    (lambda: gearcore.strongest_period(TAU, X, 0.5, 0.2), ValueError, "tau_max"),
    (lambda: gearcore.order_axis(F, 0.0), ValueError, "shaft_frequency"),
]


@pytest.mark.parametrize("call, exception, name", CASES, ids=[f"{i}-{c[2]}" for i, c in enumerate(CASES)])
def test_bad_input_names_the_parameter(call, exception, name):
    with pytest.raises(exception) as info:
        call()
    assert str(info.value).startswith(f"{name}:"), str(info.value)


def test_input_is_not_modified_and_odd_layouts_work():
    x = np.asfortranarray(np.random.default_rng(2).normal(size=(64, 3)))
    before = x.copy()
    _, c = gearcore.power_cepstrum(x, axis=0)
    _, c_ref = gearcore.power_cepstrum(np.ascontiguousarray(x.T))
    np.testing.assert_array_equal(x, before)
    np.testing.assert_allclose(c, c_ref.T, rtol=0, atol=1e-15)
    _, s = gearcore.power_spectrum(x[::2, 1])  # a strided view
    _, s_ref = gearcore.power_spectrum(np.ascontiguousarray(x[::2, 1]))
    np.testing.assert_array_equal(s, s_ref)


def test_lifter_with_a_huge_count_stops_at_the_end_of_the_cepstrum():
    edited = gearcore.lifter(TAU, np.ones(256), [(0.1, 10**18, 0.0)])
    removed = np.flatnonzero(edited == 0.0)
    np.testing.assert_array_equal(removed[removed <= 128], np.arange(10, 129, 10))


@pytest.mark.parametrize(
    "call",
    [
        lambda: gearcore.power_spectrum(X, nfft=2**60),
        lambda: gearcore.real_cepstrum(X, n=2**60),
        lambda: gearcore.complex_cepstrum(X, n=2**60),
    ],
)
def test_a_transform_too_large_for_memory_is_a_memory_error(call):
    with pytest.raises(MemoryError):
        call()


def test_a_zoom_too_long_for_exact_chirp_phases_is_refused():
    with pytest.raises(ValueError, match="^n:"):
        gearcore.zoom_spectrum(X, 100.0, 10.0, 20.0, 2**27)
