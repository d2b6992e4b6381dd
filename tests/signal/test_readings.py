"""Gear frequencies and the sideband and rahmonic readings; the readings on a measured gearbox
(tests/data, SpectraQuest rig, CC BY 4.0).
"""

from pathlib import Path

import numpy as np
import pytest

import gearcore
import gearcore.signal.cepstrum
import gearcore.signal.readings
import gearcore.signal.spectrum


def test_gear_frequencies_of_the_paper():
    g = gearcore.gear_frequencies(gearcore.GearPair(), 550.0)
    assert (g.f1, g.f2) == pytest.approx((550 / 60, 550 / 120))
    assert g.fe == pytest.approx(201.6667, rel=1e-6)
    assert g.hunting == pytest.approx(g.fe / 44)  # lcm(22, 44) = 44 meshes
    assert g.periods == pytest.approx((0.10909, 0.21818, 4.9587e-3), rel=1e-4)
    assert gearcore.gear_frequencies(gearcore.GearPair(z1=21, z2=40), 600.0).hunting == pytest.approx(210.0 / 840)


def test_sideband_and_rahmonic_readings_search_around_the_expected_place():
    f = np.arange(0.0, 400.0, 0.25)
    S = np.zeros((2, f.size))
    S[0, np.searchsorted(f, [183.25, 192.5, 201.75, 211.0])] = [1.0, 2.0, 3.0, 4.0]
    S[1] = 2 * S[0]
    r = gearcore.sideband_amplitudes(f, S, 201.667, 9.1667, [-2, -1, 0, 1], tolerance=0.5)
    np.testing.assert_allclose(r.expected, 201.667 + 9.1667 * np.array([-2, -1, 0, 1]))
    np.testing.assert_array_equal(r.value, [[1, 2, 3, 4], [2, 4, 6, 8]])
    np.testing.assert_array_equal(r.position[0], [183.25, 192.5, 201.75, 211.0])
    # A slipping shaft: the k-th rahmonic is k times as far from k T as the first.
    tau = np.arange(2000) / 1000.0
    c = np.zeros(2000)
    c[[101, 202, 303]] = [0.3, 0.2, 0.1]
    r = gearcore.rahmonic_amplitudes(tau, c, 0.1, 3)
    np.testing.assert_array_equal(r.value, [0.3, 0.2, 0.1])
    np.testing.assert_allclose(r.position, [0.101, 0.202, 0.303])
    assert gearcore.strongest_period(tau, c, 0.05, 0.15) == pytest.approx(0.101)
    np.testing.assert_allclose(gearcore.order_axis([0.0, 64.5, 129.0], 2.015625), [0.0, 32.0, 64.0])


DATA = Path(__file__).parent.parent / "data"


@pytest.fixture(scope="module")
def gearbox():
    load = lambda name: np.loadtxt(DATA / name, delimiter=",", skiprows=1)  # noqa: E731
    return {"healthy": load("h30hz0.csv.gz"), "broken": load("b30hz0.csv.gz")}


def test_measured_cepstra_have_the_shaft_family_near_431_samples(gearbox):
    for name, x in gearbox.items():
        assert x.shape[1] == 4
        lag, c = gearcore.power_cepstrum(x, fs=1.0, axis=0)  # quefrency in samples
        for channel in range(4):
            period = gearcore.strongest_period(lag, c[:, channel], 380.0, 480.0)
            assert 429.5 < period < 432.0, (name, channel, period)  # measured 430.3 .. 431.1
        period = gearcore.strongest_period(lag, c[:, 0], 380.0, 480.0)
        family = gearcore.rahmonic_amplitudes(lag, c, period, 3, axis=0)
        background = np.median(np.abs(c[300:2200]), axis=0)
        # Measured 7.6 to 15 times the background, on every channel of both files.
        assert np.all(family.value > 4.0 * background[:, None]), name
        expected = np.broadcast_to(period * np.arange(1, 4), family.position.shape)
        np.testing.assert_allclose(family.position, expected, atol=6.0)


def test_measured_spectra_have_mesh_lines_at_orders_32k_and_the_broken_tooth_moves_energy(gearbox):
    mesh = {}
    for name, x in gearbox.items():
        lag, c = gearcore.power_cepstrum(x[:, 0], fs=1.0)
        shaft = 1.0 / gearcore.strongest_period(lag, c, 380.0, 480.0)  # cycles per sample
        f, S = gearcore.power_spectrum(x, fs=1.0, window="hann", axis=0)
        orders = gearcore.order_axis(f, shaft)
        mesh[name] = gearcore.sideband_amplitudes(orders, S, 0.0, 32.0, [1, 2, 3, 4], tolerance=0.5, axis=0).value
        # The mesh lines stand far above the spectrum's median on every channel (measured
        # 1.3e3 to 7e4 times).
        assert np.all(mesh[name].max(axis=1) > 300.0 * np.median(S, axis=0)), name
        # On a1 the strongest line above order 10 is a mesh order (128 healthy, 32 broken).
        start = np.searchsorted(orders, 10.0)
        top = orders[start + np.argmax(S[start:, 0])]
        assert abs(top / 32.0 - round(top / 32.0)) * 32.0 < 0.5, (name, top)
    # Channel a1: order 32 against the harmonics 64..128 (measured 0.044 healthy, 5.2 broken).
    share = {name: m[0, 0] / m[0, 1:].sum() for name, m in mesh.items()}
    assert share["broken"] > 10.0 * share["healthy"]
