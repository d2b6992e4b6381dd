"""Tooth defects: where they overlap their factors multiply; the half-sine profile."""

from __future__ import annotations

import math

import pytest

import gearcore


def test_tooth_factors_multiply_where_defects_overlap():
    pair = gearcore.GearPair()
    pinion, wheel = gearcore.model.defects.tooth_factors(
        pair,
        [
            gearcore.LocalizedDefect("pinion", 2, 0.5),
            gearcore.DistributedDefect("pinion", severity=0.1),
            gearcore.DistributedDefect("wheel", severity=[0.2, 0.4], teeth=[0, 43]),
        ],
    )
    assert pinion[2] == pytest.approx(0.45) and pinion[0] == pytest.approx(0.9)
    assert wheel[0] == pytest.approx(0.8) and wheel[43] == pytest.approx(0.6) and wheel[1] == 1.0


def test_half_sine_profile_peaks_in_the_middle():
    d = gearcore.DistributedDefect.half_sine("pinion", first_tooth=10, count=5, peak=0.2)
    assert d.teeth == (10, 11, 12, 13, 14)
    assert d.severity == pytest.approx([0.1, 0.2 * math.sin(math.pi / 3), 0.2, 0.2 * math.sin(math.pi / 3), 0.1])
