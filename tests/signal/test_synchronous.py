"""Time-synchronous average and the gear condition metrics (gearcore.signal.synchronous)."""

import numpy as np
import pytest

import gearcore

FS, F = 20_000.0, 9.1667  # fs / f = 2181.8 samples per turn: not an integer


def pulse_train(f=F, n=60_000, noise=0.5, seed=0):
    t = np.arange(n) / FS
    return np.exp(-((((t * f) % 1.0) - 0.25) ** 2) / 2e-5) + np.random.default_rng(seed).normal(0, noise, n)


def test_average_recovers_a_once_per_turn_pulse_under_noise():
    a = gearcore.tsa(pulse_train(), FS, F, points=1024)
    assert a.points == 1024 and a.revolutions == int((60_000 - 1) / FS * F)
    assert a.angle[np.argmax(a.average)] / (2 * np.pi) == pytest.approx(0.25, abs=2 / 1024)
    off = np.abs(a.angle / (2 * np.pi) - 0.25) > 0.05
    # noise falls as 1/sqrt(R): 0.5 / sqrt(27) = 0.096
    assert np.std(a.average[off]) == pytest.approx(0.5 / np.sqrt(a.revolutions), rel=0.3)


def test_refine_finds_the_period_when_the_speed_is_only_roughly_known():
    x = pulse_train(f=F * 1.015, noise=0.05)
    rough = gearcore.tsa(x, FS, F)
    refined = gearcore.tsa(x, FS, F, refine=0.03)
    assert refined.period == pytest.approx(1 / (F * 1.015), rel=1e-3)
    # 1.5 % off over 27 turns smears the pulse over 40 % of a turn; refined, it stays a peak
    assert refined.average.max() > 3 * rough.average.max()


def test_metrics_of_gaussian_noise_are_the_gaussian_moments():
    x = np.random.default_rng(3).normal(0, 1, 400_000)
    m = gearcore.condition_metrics(gearcore.tsa(x, FS, F, points=4096), teeth=22)
    assert m.fm4 == pytest.approx(3.0, rel=0.1)
    assert m.na4 == pytest.approx(3.0, rel=0.1)
    assert m.m6a == pytest.approx(15.0, rel=0.25)
    assert m.m8a == pytest.approx(105.0, rel=0.5)


def test_mesh_wave_metrics_in_closed_form():
    t = np.arange(60_000) / FS
    x = np.sin(2 * np.pi * 22 * F * t) + 0.5 * np.sin(2 * np.pi * 44 * F * t)
    a = gearcore.tsa(x, FS, F, points=2048)
    m = gearcore.condition_metrics(a, teeth=22)
    # FM0 = peak-to-peak / (1 + 0.5); the peak-to-peak of sin u + 0.5 sin 2u is 2.598
    assert m.fm0 == pytest.approx(2.598 / 1.5, rel=0.01)
    assert m.energy_ratio < 1e-3  # nothing but the regular signal
    np.testing.assert_allclose(gearcore.regular_signal(a, 22), a.average - a.average.mean(), atol=1e-3)


def test_a_cracked_tooth_raises_fm4_and_na4():
    healthy = gearcore.simulate(duration=2.0)
    cracked = gearcore.simulate(duration=2.0, defects=[gearcore.LocalizedDefect("pinion", 5, 0.3)])
    f1 = healthy.case.pair.shaft_frequencies(550.0)[0]
    mh = gearcore.condition_metrics(gearcore.tsa(healthy.q, FS, f1), 22)
    mc = gearcore.condition_metrics(gearcore.tsa(cracked.q, FS, f1), 22)
    assert mc.fm4 > 2 * mh.fm4 and mc.na4 > 2 * mh.na4 and mc.m6a > 4 * mh.m6a
    r = gearcore.residual_signal(gearcore.tsa(cracked.q, FS, f1), 22)
    d = gearcore.difference_signal(gearcore.tsa(cracked.q, FS, f1), 22)
    assert np.std(d) < np.std(r)  # the difference also loses the first-order sidebands


def test_bad_input():
    with pytest.raises(ValueError, match="two revolutions"):
        gearcore.tsa(np.ones(1000), FS, F)
    with pytest.raises(ValueError, match="points"):
        gearcore.tsa(pulse_train(), FS, F, points=4)
    with pytest.raises(ValueError, match="refine"):
        gearcore.tsa(pulse_train(), FS, F, refine=0.7)
    with pytest.raises(TypeError, match="average"):
        gearcore.condition_metrics(np.ones(10), 22)
