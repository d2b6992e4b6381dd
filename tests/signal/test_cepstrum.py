"""Power, real and complex cepstra against numpy FFT formulas, scipy, MATLAB's formulas, closed forms
and round trips; liftering and cepstral editing.
"""

import numpy as np
import pytest
import scipy.fft as sfft
import scipy.signal as ss

import gearcore
import gearcore.signal.cepstrum
import gearcore.signal.readings
import gearcore.signal.spectrum
from tests.signal._helpers import rel_err


def test_power_cepstrum_is_the_fft_formula_with_the_dc_bin_excluded(rng):
    x = rng.normal(size=(2, 4097)) + 5.0
    fs = 512.0
    tau, c = gearcore.power_cepstrum(x, fs=fs)
    centred = x - x.mean(axis=-1, keepdims=True)
    log_s = np.log(np.abs(sfft.rfft(centred)) ** 2 / (fs * x.shape[-1]))  # two-sided density
    log_s[:, 0] = log_s[:, 1]
    np.testing.assert_array_equal(tau, np.arange(4097) / fs)
    assert rel_err(c, sfft.irfft(log_s, 4097)) < 1e-12
    # Left in, the rounding-noise DC bin would shift every coefficient by the same amount.
    raw = sfft.irfft(np.log(np.abs(sfft.rfft(centred)) ** 2 / (fs * 4097)), 4097)
    shift = (raw - c)[:, 1:]
    assert np.ptp(shift, axis=1).max() < 1e-12 and np.abs(shift).min() > 1e-4


@pytest.mark.parametrize("n", [2**17, 2**17 + 4, 3 * 2**16 + 2, 2**17 + 1])
def test_long_power_cepstra_on_one_thread_and_two_are_scipys(rng, n):
    # Lengths divisible by 4 split their transforms between two threads (2^17 + 4: quarters
    # of 32769 = 3^2 11 331 points); the others take one real transform.
    x = rng.normal(size=(2, n)) + 1.0
    centred = x - x.mean(axis=-1, keepdims=True)
    log_s = np.log(np.abs(sfft.rfft(centred)) ** 2 / n**2)
    log_s[:, 0] = log_s[:, 1]
    expected = sfft.irfft(log_s, n)
    _, one = gearcore.power_cepstrum(x, scaling="spectrum", threads=1)
    _, two = gearcore.power_cepstrum(x, scaling="spectrum", threads=2)
    assert rel_err(one, expected) < 1e-12
    np.testing.assert_array_equal(one, two)


def test_power_cepstrum_window_scaling_and_detrend(rng):
    x = rng.normal(size=2000) + np.linspace(0.0, 3.0, 2000)
    w = ss.get_window("hann", 2000)
    tau, c = gearcore.power_cepstrum(x, fs=10.0, window="hann", detrend="linear", scaling="spectrum")
    line = ss.detrend(x, type="linear")
    log_s = np.log(np.abs(np.fft.rfft(line * w)) ** 2 / w.sum() ** 2)
    log_s[0] = log_s[1]
    assert rel_err(c, np.fft.irfft(log_s, 2000)) < 1e-10
    # The scaling is a constant factor of S: only c[0] moves, by its logarithm.
    _, c_density = gearcore.power_cepstrum(x, fs=10.0, window="hann", detrend="linear")
    np.testing.assert_allclose(c_density[1:], c[1:], rtol=0, atol=1e-13)
    assert c_density[0] - c[0] == pytest.approx(np.log(w.sum() ** 2 / (10.0 * (w**2).sum())), abs=1e-12)


def test_power_cepstrum_floor_is_documented_and_settable():
    # A sine on a bin: every other bin is rounding noise, or exactly zero.
    x = np.sin(2 * np.pi * 8 * np.arange(64) / 64)
    for floor in (1e-16, 1e-6):
        _, c = gearcore.power_cepstrum(x, detrend=False, scaling="spectrum", floor=floor)
        s = np.abs(np.fft.rfft(x)) ** 2 / 64**2
        expected = np.fft.irfft(np.log(np.maximum(s, floor * s.max())), 64)
        assert rel_err(c, expected) < 1e-12
    assert np.all(np.isfinite(c))


@pytest.mark.parametrize("floor", [1e-16, 1e-8])
def test_pulse_train_rahmonics_are_set_by_the_floor(floor):
    # Pulses every P = 50 samples in n = 1000: lines every M = 20 bins, all of the same power,
    # and exact zeros (rounding noise) between them, which the floor raises to floor * max.
    # ln S is then B + (A - B) comb_M with A - B = -ln(floor), the DC tooth set to B (mean
    # removed): c_j = (A - B) ([j = 0 mod P] / M - 1 / n) for j != 0.
    n, period = 1000, 50
    x = np.zeros(n)
    x[::period] = 1.0
    _, c = gearcore.power_cepstrum(x, scaling="spectrum", floor=floor)
    step = -np.log(floor)
    expected = np.full(n, -step / n)
    expected[::period] += step / (n // period)
    np.testing.assert_allclose(c[1:], expected[1:], rtol=0, atol=1e-12)
    r = gearcore.rahmonic_amplitudes(np.arange(n), c, period, 9)
    np.testing.assert_array_equal(r.position, period * np.arange(1, 10))


def test_single_echo_gives_the_analytic_cepstra():
    # x = delta_0 + a delta_N: ln(1 + a z^-N) = sum_m (-1)^(m+1) a^m / m z^-mN.
    n, lag, a = 4096, 40, 0.6
    x = np.zeros(n)
    x[0], x[lag] = 1.0, a
    coeff = {m: -((-a) ** m) / m for m in range(1, 300)}  # a^m / m < 1e-60 beyond
    causal, even = np.zeros(n), np.zeros(n)
    for m, value in coeff.items():  # the DFT aliases quefrencies modulo n
        causal[m * lag % n] += value
        even[m * lag % n] += value
        even[-m * lag % n] += value
    _, c_power = gearcore.power_cepstrum(x, detrend=False, scaling="spectrum")
    _, c_real = gearcore.real_cepstrum(x)
    _, c_complex, nd = gearcore.complex_cepstrum(x)
    assert nd == 0
    np.testing.assert_allclose(c_power[1:], even[1:], rtol=0, atol=1e-13)
    np.testing.assert_allclose(c_real[1:], even[1:] / 2, rtol=0, atol=1e-13)
    np.testing.assert_allclose(c_complex[1:], causal[1:], rtol=0, atol=1e-13)  # minimum phase
    # The spectrum scaling 1 / n^2 moves c[0] only, by its logarithm.
    assert c_power[0] == pytest.approx(-2 * np.log(n), abs=1e-12)
    assert abs(c_real[0]) < 1e-13 and abs(c_complex[0]) < 1e-13
    assert abs(c_power[lag] - a) < 1e-13 and abs(c_power[2 * lag] + a**2 / 2) < 1e-13


def test_real_cepstrum_matches_the_matlab_formula(rng):
    x = rng.normal(size=(3, 500))
    for n in (None, 500, 777, 300):
        _, c = gearcore.real_cepstrum(x, n=n)
        ref = np.real(np.fft.ifft(np.log(np.abs(np.fft.fft(x, n=n))), axis=-1))
        assert rel_err(c, ref) < 1e-12


def matlab_cceps(x):
    """MATLAB's cceps, transcribed: valid reference for even lengths and positive sums."""
    n = len(x)
    h = np.fft.fft(x)
    phase = np.unwrap(np.angle(h))
    half = (n + 1) // 2
    nd = int(np.round(phase[half] / np.pi))
    phase = phase - np.pi * nd * np.arange(n) / half
    return np.real(np.fft.ifft(np.log(np.abs(h)) + 1j * phase)), nd


@pytest.mark.parametrize("n", [2, 16, 100, 1024])
def test_complex_cepstrum_agrees_with_matlab_for_even_lengths(rng, n):
    for _ in range(5):
        x = rng.normal(size=n)
        x *= np.sign(x.sum())
        _, c, nd = gearcore.complex_cepstrum(x)
        c_ref, nd_ref = matlab_cceps(x)
        assert nd == nd_ref
        np.testing.assert_allclose(c, c_ref, rtol=0, atol=1e-11 * np.abs(c_ref).max())


@pytest.mark.parametrize("n", [1, 2, 3, 7, 64, 101, 1000, 65_537])
def test_complex_cepstrum_round_trip(rng, n):
    x = rng.normal(size=n) + 0.2
    _, c, nd = gearcore.complex_cepstrum(x)
    back = gearcore.inverse_complex_cepstrum(c, nd)
    sign = -1.0 if x.sum() < 0 else 1.0  # a negative sum gives the cepstrum of -x (documented)
    np.testing.assert_allclose(back, sign * x, rtol=0, atol=1e-10 * np.abs(x).max())


def test_complex_cepstrum_of_several_signals_and_a_delayed_pulse():
    x = np.zeros((2, 3, 50))
    x[..., 7] = 3.0
    _, c, nd = gearcore.complex_cepstrum(x, n=64)
    assert nd.shape == (2, 3) and np.all(nd == -7)
    np.testing.assert_allclose(c[..., 0], np.log(3.0), atol=1e-14)
    np.testing.assert_allclose(c[..., 1:], 0.0, atol=1e-14)
    np.testing.assert_allclose(gearcore.inverse_complex_cepstrum(c, nd)[..., :50], x, atol=1e-13)


def test_lifter_removes_a_family_on_both_halves():
    fs, n = 100.0, 1000
    tau = np.arange(n) / fs
    c = np.ones((2, n))
    edited = gearcore.lifter(tau, c, [(0.5, 3, 0.021)])
    removed = np.flatnonzero(edited[0] == 0.0)
    expected = np.concatenate([[k * 50 - 1, k * 50, k * 50 + 1] for k in (1, 2, 3)])
    np.testing.assert_array_equal(removed, np.sort(np.r_[expected, n - expected]))
    np.testing.assert_array_equal(edited[1], edited[0])
    assert np.all(c == 1.0)  # the input is not modified
    short = gearcore.lifter(tau, c[0], keep_below=1.0)
    assert np.all(short[1:101] == 1.0) and np.all(short[101:900] == 0.0) and np.all(short[900:] == 1.0)


def test_cepstral_edit_separates_two_shaft_families(rng):
    # Two impulse trains (periods 0.2 s and 0.053 s, whose first multiples stay apart) in
    # noise: removing the 0.2 s family leaves the 0.053 s family intact.
    fs, n = 1000.0, 20_000
    x = rng.normal(0.0, 0.05, n)
    x[::200] += 1.0
    x[::53] += 0.7
    tau, c = gearcore.power_cepstrum(x, fs)
    edited = gearcore.cepstral_edit(x, fs, [(0.2, 40, 0.004)])
    _, c_edit = gearcore.power_cepstrum(edited, fs)

    def family(c, period, count):
        return gearcore.rahmonic_amplitudes(tau, c, period, count, tolerance=0.001).value

    slow_before, slow_after = family(c, 0.2, 5), family(c_edit, 0.2, 5)
    fast_before, fast_after = family(c, 0.053, 3), family(c_edit, 0.053, 3)
    assert np.all(slow_before > 0.04)
    assert np.all(np.abs(slow_after) < 0.05 * slow_before)
    np.testing.assert_allclose(fast_after, fast_before, rtol=0.02)
    # Nothing removed: the signal itself.
    np.testing.assert_allclose(gearcore.cepstral_edit(x, fs), x, rtol=0, atol=1e-12)
