"""The gear pair: the paper's data set (docs/theory.md section 1 and 4) against formulas written out
independently of the package, its overrides and its frequencies.
"""

from __future__ import annotations

import math

import pytest

import gearcore
from gearcore import (
    GearPair,
    RectangularStiffness,
    simulate,
)
from tests._helpers import (
    ALPHA,
    J1,
    J2,
    K_M,
    K_MAX,
    K_MIN,
    M_E,
    MODULE,
    N1,
    R1,
    R2,
    STATIC,
    Z1,
    Z2,
    F,
)


def test_gear_pair_inertias_can_be_overridden_and_change_the_equivalent_mass():
    pair = gearcore.GearPair(inertia1=1e-4, inertia2=2e-3)
    r1, r2 = pair.base_radius1, pair.base_radius2
    assert pair.inertia1 == 1e-4
    assert pair.equivalent_mass == pytest.approx(1.0 / (r1**2 / 1e-4 + r2**2 / 2e-3), rel=1e-14)


def test_gear_pair_is_frozen():
    with pytest.raises(AttributeError):
        gearcore.GearPair().z1 = 30  # type: ignore[misc]


def test_shaft_frequencies_follow_the_tooth_ratio():
    f1, f2 = gearcore.GearPair(z1=17, z2=51).shaft_frequencies(1200.0)
    assert f1 == 20.0 and f2 == pytest.approx(20.0 / 3.0)


# --------------------------------------------------------------------------------------------
# docs/theory.md section 1


def test_paper_data_set_numbers():
    pair = GearPair()
    assert pair.base_radius1 == pytest.approx(20.673e-3, abs=1e-6)
    assert pair.base_radius2 == pytest.approx(41.346e-3, abs=1e-6)
    assert pair.inertia1 == pytest.approx(5.7403e-5, rel=1e-4)
    assert pair.inertia2 == pytest.approx(9.1845e-4, rel=1e-4)
    assert pair.equivalent_mass == pytest.approx(0.10745, abs=1e-5)
    assert pair.contact_ratio == pytest.approx(1.656, abs=5e-4)
    assert pair.mesh_frequency(N1) == pytest.approx(201.667, abs=1e-3)
    assert 1 / pair.mesh_frequency(N1) == pytest.approx(4.9587e-3, abs=1e-7)
    f1, f2 = pair.shaft_frequencies(N1)
    assert (f1, f2) == (pytest.approx(9.1667, abs=1e-4), pytest.approx(4.5833, abs=1e-4))
    assert pair.transmission_ratio == pytest.approx(0.5)
    k_m = RectangularStiffness().mean
    assert k_m == pytest.approx(4.98e7, rel=1e-12)
    f0 = math.sqrt(k_m / pair.equivalent_mass) / (2 * math.pi)
    assert f0 == pytest.approx(3426, abs=1)
    assert F == pytest.approx(967, abs=1)
    assert STATIC == pytest.approx(19.4e-6, abs=0.1e-6)


def test_paper_numbers_agree_with_the_formulas_written_out_here():
    pair = GearPair()
    assert pair.base_radius1 == pytest.approx(R1, rel=1e-14)
    assert pair.base_radius2 == pytest.approx(R2, rel=1e-14)
    assert pair.inertia1 == pytest.approx(J1, rel=1e-14)
    assert pair.inertia2 == pytest.approx(J2, rel=1e-14)
    assert pair.equivalent_mass == pytest.approx(M_E, rel=1e-14)
    # Standard full-depth teeth (addendum = module): length of action over the base pitch.
    ra1, ra2 = MODULE * Z1 / 2 + MODULE, MODULE * Z2 / 2 + MODULE
    a = MODULE * (Z1 + Z2) / 2
    length = math.sqrt(ra1**2 - R1**2) + math.sqrt(ra2**2 - R2**2) - a * math.sin(ALPHA)
    assert pair.contact_ratio == pytest.approx(length / (math.pi * MODULE * math.cos(ALPHA)), rel=1e-12)
    result = simulate(duration=1e-3, discard=0.0)
    assert result.static_deflection == pytest.approx(STATIC, rel=1e-12)
    assert result.mesh_frequency == pytest.approx(Z1 * N1 / 60, rel=1e-14)


def test_local_natural_frequencies_and_damping_ratios_of_model_section_4():
    # docs/theory.md section 4 quotes 3763 Hz at k_max and 2661 Hz at k_min; sqrt(k / m_e) / 2 pi
    # with m_e = 0.10745 kg gives 3760.9 and 2659.4 Hz (0.06 % lower, see the report).
    assert math.sqrt(K_MAX / M_E) / (2 * math.pi) == pytest.approx(3763, rel=1e-3)
    assert math.sqrt(K_MIN / M_E) / (2 * math.pi) == pytest.approx(2661, rel=1e-3)
    # Proportional damping with mu from k_m: effective ratios 0.039 at k_min, 0.055 at k_max.
    mu = 2 * 0.05 * math.sqrt(M_E / K_M)
    assert mu * K_MIN / (2 * math.sqrt(K_MIN * M_E)) == pytest.approx(0.039, abs=5e-4)
    assert mu * K_MAX / (2 * math.sqrt(K_MAX * M_E)) == pytest.approx(0.055, abs=5e-4)
    result = simulate(duration=0.01, damping_ratio=0.05)
    # Default discard: 20 time constants at the smallest stiffness (31 ms for the paper's case).
    assert result.record.discard == pytest.approx(20 / (mu * K_MIN / (2 * M_E)), abs=1 / result.fs)
