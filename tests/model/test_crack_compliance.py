"""The crack's compliance from its stress intensity factors: the factors' small-crack limit (an
edge crack in a half plane, 1.1215) and the energy integral against scipy's adaptive
quadrature. Against a finite-element strip: test_crack_strip_reference.py."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

import gearcore
from gearcore.model.crack_compliance import edge_crack_factors, edge_crack_flexibility


def test_a_shallow_crack_is_an_edge_crack_in_a_half_plane():
    f_b, f_t, f_s = edge_crack_factors(np.array([1e-6]))
    for factor in (f_b, f_t, f_s):
        assert factor[0] == pytest.approx(1.1215, abs=2e-3)


@pytest.mark.parametrize("xi", [0.05, 0.3, 0.55])
def test_the_energy_integral(xi):
    """dC = (2 L / E) int (K_I^2 + K_II^2) da per unit moment, compression and shear, integrated
    adaptively: the Gauss rule's coefficients within 1e-9, and the coupling negative (a
    compression closes the crack the moment opens)."""
    width, face, e = 5e-3, 0.02, 2.068e11
    c_mm, c_mn, c_nn, c_vv = edge_crack_flexibility(xi * width, width, face, e)

    def integral(kind_1, kind_2, scale):
        def integrand(a):
            factors = edge_crack_factors(np.array(a / width))
            return 2.0 * face / e * scale * factors[kind_1] * factors[kind_2] * math.pi * a

        return quad(integrand, 0.0, xi * width, epsabs=0.0, epsrel=1e-12)[0]

    bending, axial = 6.0 / (face * width**2), 1.0 / (face * width)
    assert c_mm == pytest.approx(integral(0, 0, bending**2), rel=1e-9)
    assert c_mn == pytest.approx(integral(0, 1, -bending * axial), rel=1e-9)
    assert c_nn == pytest.approx(integral(1, 1, axial**2), rel=1e-9)
    assert c_vv == pytest.approx(integral(2, 2, axial**2), rel=1e-9)
    assert c_mn < 0.0
    # A shallow crack: the half plane's factor 1.1215 for all three, so 1.1215^2 pi a^2 / 2.
    if xi == 0.05:
        shallow = 2.0 * face / e * axial**2 * 1.1215**2 * math.pi * (xi * width) ** 2 / 2.0
        assert c_nn == pytest.approx(shallow, rel=0.05)


def test_a_crack_deeper_than_the_fits_is_refused():
    edge_crack_flexibility(3e-3, 5e-3, 0.02, 2e11)  # a / W = 0.6, the fits' limit
    for depth in (3.01e-3, 0.0, -1e-3, float("nan")):
        with pytest.raises(ValueError, match="depth"):
            edge_crack_flexibility(depth, 5e-3, 0.02, 2e11)


def test_the_crack_models_differ_only_for_cracks():
    """With no crack the two crack models are one tooth; the fracture model's crack is a
    separate component and leaves the beam and the body whole."""
    pair = gearcore.GearPair()
    fracture = gearcore.PotentialEnergyStiffness(pair)
    sections = gearcore.PotentialEnergyStiffness(pair, crack_model="sections")
    s = fracture.positions()
    assert fracture.pair_curve(s) == pytest.approx(sections.pair_curve(s), rel=1e-14)
    crack = gearcore.ToothCrack.of_thickness(0.3, tooth_geometry=fracture.tooth("pinion"))
    cracked, whole = fracture.components("pinion", s, [crack]), fracture.components("pinion", s)
    for name in ("bending", "shear", "axial", "fillet"):
        assert cracked[name] == pytest.approx(whole[name], rel=1e-14)
    assert np.all(cracked["crack"] > 0.0) and np.all(whole["crack"] == 0.0)
    with pytest.raises(ValueError, match="crack_model"):
        gearcore.PotentialEnergyStiffness(pair, crack_model="tian")
