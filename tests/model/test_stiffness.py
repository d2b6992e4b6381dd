"""The rectangular and Fourier mesh stiffness, healthy and with defects, against the mesh stiffness rule
of docs/theory.md section 2 written out independently (tests/_helpers.py).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import gearcore
from gearcore import (
    DistributedDefect,
    FourierStiffness,
    LocalizedDefect,
    mesh_stiffness,
)
from tests._helpers import EPS, K_M, K_MAX, K_MIN, N1, T_E, Z1, Z2, segment_level, segment_start, tooth_mult

# --------------------------------------------------------------------------------------------
# Mesh stiffness (docs/theory.md section 2)

FRACTIONS = np.array([0.01, 0.2, 0.5, 0.659, 0.661, 0.8, 0.99])


def probe_times(n_cycles, first_cycle=0):
    cycles = np.arange(first_cycle, first_cycle + n_cycles)
    times = ((cycles[:, None] + FRACTIONS[None, :]) * T_E).ravel()
    return times, np.repeat(cycles, FRACTIONS.size), np.tile(FRACTIONS, n_cycles)


def expected_levels(cycles, fractions, mult):
    return np.array([segment_level(2 * n + (f >= EPS - 1), mult) for n, f in zip(cycles, fractions)])


def test_healthy_wave_levels_and_mean():
    t, cycles, frac = probe_times(50)
    k = mesh_stiffness(t)
    np.testing.assert_array_equal(k, np.where(frac < EPS - 1, K_MAX, K_MIN))
    fine = (np.arange(200_000) + 0.5) * (10 * T_E / 200_000)
    assert mesh_stiffness(fine).mean() == pytest.approx(K_M, rel=1e-4)


def test_breakpoints_are_at_n_te_and_n_plus_eps_minus_one_te_half_open():
    defects = [LocalizedDefect("pinion", tooth=3, severity=0.3), LocalizedDefect("wheel", tooth=7, severity=0.2)]
    pinion = np.ones(Z1)
    pinion[3] = 0.7
    wheel = np.ones(Z2)
    wheel[7] = 0.8
    mult = tooth_mult(pinion, wheel)
    delta = 1e-7 * T_E
    for j in range(1, 2 * 2 * Z2 + 3):
        tb = segment_start(j)
        k = mesh_stiffness(np.array([tb - delta, tb, tb + delta]), defects=defects)
        assert k[0] == pytest.approx(segment_level(j - 1, mult), rel=1e-15), f"before breakpoint {j}"
        assert k[1] == pytest.approx(segment_level(j, mult), rel=1e-15), f"on breakpoint {j}"
        assert k[2] == pytest.approx(segment_level(j, mult), rel=1e-15), f"after breakpoint {j}"


def test_pinion_localized_defect_is_periodic_with_the_pinion_and_not_the_mesh():
    defect = LocalizedDefect("pinion", tooth=5, severity=0.3)
    t, cycles, frac = probe_times(3 * Z1)
    pinion = np.ones(Z1)
    pinion[5] = 0.7
    mult = tooth_mult(pinion, np.ones(Z2))
    k = mesh_stiffness(t, defects=[defect])
    np.testing.assert_allclose(k, expected_levels(cycles, frac, mult), rtol=1e-15)
    assert k.min() == pytest.approx(0.7 * K_MIN)  # single contact of the cracked tooth
    assert np.any(np.isclose(k, 0.85 * K_MAX))  # both its double contacts
    period = 60.0 / N1  # 1 / f1 = Z1 T_e
    assert period == pytest.approx(Z1 * T_E, rel=1e-15)
    np.testing.assert_array_equal(mesh_stiffness(t + period, defects=[defect]), k)
    assert not np.array_equal(mesh_stiffness(t + T_E, defects=[defect]), k)
    for shift in range(1, Z1):  # no shorter period
        assert not np.array_equal(mesh_stiffness(t + shift * T_E, defects=[defect]), k)


def test_wheel_localized_defect_is_periodic_with_the_wheel_and_not_the_pinion():
    defect = LocalizedDefect("wheel", tooth=30, severity=0.25)
    t, cycles, frac = probe_times(2 * Z2)
    wheel = np.ones(Z2)
    wheel[30] = 0.75
    k = mesh_stiffness(t, defects=[defect])
    np.testing.assert_allclose(k, expected_levels(cycles, frac, tooth_mult(np.ones(Z1), wheel)), rtol=1e-15)
    period = 60.0 / N1 * Z2 / Z1  # 1 / f2
    np.testing.assert_array_equal(mesh_stiffness(t + period, defects=[defect]), k)
    assert not np.array_equal(mesh_stiffness(t + 60.0 / N1, defects=[defect]), k)  # 1 / f1
    assert not np.array_equal(mesh_stiffness(t + T_E, defects=[defect]), k)


def test_cycle_zero_shares_its_double_contact_with_the_last_teeth():
    k = mesh_stiffness(np.array([0.1 * T_E]), defects=[LocalizedDefect("pinion", tooth=Z1 - 1, severity=0.4)])
    assert k[0] == pytest.approx(K_MAX * (0.6 + 1.0) / 2)
    k = mesh_stiffness(np.array([0.1 * T_E]), defects=[LocalizedDefect("wheel", tooth=Z2 - 1, severity=0.4)])
    assert k[0] == pytest.approx(K_MAX * (0.6 + 1.0) / 2)


def test_distributed_defect_on_all_teeth_is_periodic_with_the_mesh_and_lower_by_its_factor():
    defect = DistributedDefect("pinion", severity=0.1)
    t, cycles, frac = probe_times(2 * Z2)
    k = mesh_stiffness(t, defects=[defect])
    np.testing.assert_allclose(k, 0.9 * mesh_stiffness(t), rtol=1e-15)
    np.testing.assert_allclose(k, 0.9 * np.where(frac < EPS - 1, K_MAX, K_MIN), rtol=1e-15)
    np.testing.assert_array_equal(mesh_stiffness(t + T_E, defects=[defect]), k)
    wheel = mesh_stiffness(t, defects=[DistributedDefect("wheel", severity=0.1)])
    np.testing.assert_allclose(wheel, k, rtol=1e-15)


def test_distributed_half_sine_defect_and_combined_gears_follow_the_product_rule():
    spall = DistributedDefect.half_sine("pinion", first_tooth=8, count=5, peak=0.1)
    crack = LocalizedDefect("wheel", tooth=12, severity=0.3)
    pinion = np.ones(Z1)
    for i in range(5):
        pinion[8 + i] = 1 - 0.1 * math.sin(math.pi * (i + 1) / 6)
    wheel = np.ones(Z2)
    wheel[12] = 0.7
    t, cycles, frac = probe_times(2 * Z2)
    k = mesh_stiffness(t, defects=[spall, crack])
    np.testing.assert_allclose(k, expected_levels(cycles, frac, tooth_mult(pinion, wheel)), rtol=1e-14)
    # lcm(Z1, Z2) = Z2 cycles: periodic with 1 / f2.
    np.testing.assert_array_equal(mesh_stiffness(t + Z2 * T_E, defects=[spall, crack]), k)


def test_levels_stay_exact_ten_minutes_in():
    defect = LocalizedDefect("pinion", tooth=2, severity=0.3)
    first = int(600.0 / T_E)  # cycle ~ 121000
    t, cycles, frac = probe_times(Z1, first_cycle=first)
    pinion = np.ones(Z1)
    pinion[2] = 0.7
    k = mesh_stiffness(t, defects=[defect])
    np.testing.assert_allclose(k, expected_levels(cycles, frac, tooth_mult(pinion, np.ones(Z2))), rtol=1e-15)


def test_fourier_stiffness_is_paper_eq_4():
    harmonics = 15
    t = np.linspace(0, 3 * T_E, 301)
    dk = K_MAX - K_MIN
    i = np.arange(1, harmonics + 1)[:, None]
    phase = 2 * np.pi * i * t[None, :] / T_E
    angle = 2 * np.pi * i * (EPS - 1)
    terms = (np.sin(angle) * np.cos(phase) + (1 - np.cos(angle)) * np.sin(phase)) / i
    series = K_M + dk / np.pi * np.sum(terms, axis=0)
    np.testing.assert_allclose(mesh_stiffness(t, stiffness=FourierStiffness(harmonics=harmonics)), series, rtol=1e-12)


def test_fourier_stiffness_approaches_the_rectangular_response_with_more_harmonics():
    rect = gearcore.simulate(duration=0.05, substeps=50, discard=0.05)
    errors = []
    for n in (5, 50):
        smooth = gearcore.simulate(
            stiffness=gearcore.FourierStiffness(harmonics=n), duration=0.05, substeps=50, discard=0.05
        )
        errors.append(np.abs(smooth.q - rect.q).max() / rect.static_deflection)
    assert errors[1] < errors[0] / 3


def test_fourier_stiffness_mean_is_the_rectangular_mean():
    t = np.linspace(0, 60 / (22 * 550), 100_000, endpoint=False)
    k = gearcore.mesh_stiffness(t, stiffness=gearcore.FourierStiffness(harmonics=40))
    assert k.mean() == pytest.approx(gearcore.RectangularStiffness().mean, rel=1e-6)


def test_mesh_stiffness_keeps_the_shape_of_its_input():
    t = np.linspace(0.0, 0.01, 12).reshape(3, 4)
    assert gearcore.mesh_stiffness(t).shape == (3, 4)
