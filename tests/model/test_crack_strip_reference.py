"""The compliance an edge crack adds to a strip (gearcore.model.crack_compliance) against a
finite-element reference: tests/reference/fem_strip.json, made by tests/reference/fem_strip.py
(plane stress, P2 triangles, W = L = E = 1, end tractions, crack depths x = a / W from 0.05 to 0.6).

The FEM numbers used are the Richardson extrapolation of three meshes (tip elements halved twice).
How well the reference is known, from the json: the finest mesh is within 0.075 % of the
extrapolation for every x and load, the whole strip with a slit and the half strip on the crack's
symmetry plane agree within 0.03 %, and a strip 1.5 times longer changes nothing beyond 0.01 %;
so the reference is good to about 0.1 %. The handbook factors the module integrates claim 0.5 %
on K, i.e. 1 % on K^2 and on the compliance; the tolerance, 1.5 %, is that plus the FEM's 0.1 %
and a margin, and it holds the largest disagreement measured where the factors are right
(c_NN: 1.23 % at x = 0.1).

Measured: the module's c_NN (Tada's f_t) is within 1.23 % at every x; its c_MM (Tada's f_b as
coded) is within 0.4 % for x <= 0.1 but 2.1 % to 3.9 % below the FEM for x from 0.2 to 0.6, and
the Brown-Srawley pure-bending polynomial integrated the same way is within 0.55 % at every x:
the bending factor in the module is the one that is off. The factors themselves, from the FEM's
dC/da (``factors`` in the json), say the same point by point: the module's f_b is 1.5 % to 2.3 %
below the FEM for x from 0.2 to 0.5 (1.1239 against 1.0978 at x = 0.3), Brown-Srawley's within
0.3 % at every x; the module's f_t is within 0.7 %. Those cases are strict xfails, so that a
corrected f_b turns them into failures to remove.
"""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from gearcore.model.crack_compliance import edge_crack_factors, edge_crack_flexibility

REFERENCE = json.loads((Path(__file__).parent.parent / "reference" / "fem_strip.json").read_text())
STRIP = REFERENCE["strip"]
W, L, E = STRIP["width"], STRIP["face_width"], STRIP["young_modulus"]
XS = REFERENCE["relative_depths"]
TOLERANCE = 0.015

_BENDING_OFF = (
    "the module's f_b (Tada, as coded) gives c_MM 2-4 % below the FEM for x >= 0.2; Brown-Srawley is within 0.55 %"
)


def _fem(x):
    return REFERENCE["extrapolated"][str(x)]


def _module(x):
    c_mm, c_mn, c_nn, _ = edge_crack_flexibility(x * W, W, L, E)
    return c_mm, c_mn, c_nn


def _brown_srawley(x):
    """(c_MM, c_MN, c_NN) from the same energy integral with the Brown-Srawley polynomials
    (pure bending and tension of the single edge-cracked strip, a / W <= 0.6)."""
    nodes, weights = np.polynomial.legendre.leggauss(64)
    s = x * W / 2 * (nodes + 1)
    ds = x * W / 2 * weights
    xi = s / W
    f_b = 1.122 - 1.40 * xi + 7.33 * xi**2 - 13.08 * xi**3 + 14.0 * xi**4
    f_t = 1.12 - 0.231 * xi + 10.55 * xi**2 - 21.72 * xi**3 + 30.39 * xi**4
    k_m, k_n = 6 / (L * W**2) * f_b, -1 / (L * W) * f_t
    weight = 2 * L / E * math.pi * s * ds
    return np.sum(weight * k_m * k_m), np.sum(weight * k_m * k_n), np.sum(weight * k_n * k_n)


def _xfail_where(failing, reason):
    return [pytest.param(x, marks=pytest.mark.xfail(strict=True, reason=reason)) if x in failing else x for x in XS]


def test_reference_is_converged_and_consistent():
    h = STRIP["half_length"]
    for level in REFERENCE["half_model"].values():
        for r in level.values():
            # The uncracked strip under end tractions is exactly beam theory.
            assert r["healthy_MM"] == pytest.approx(2 * h * 12 / (E * L * W**3), rel=1e-9)
            assert r["healthy_TT"] == pytest.approx(2 * h / (E * L * W), rel=1e-9)
            assert r["c_MT"] == pytest.approx(r["c_TM"], rel=1e-8)  # reciprocity
    finest = REFERENCE["half_model"][max(REFERENCE["half_model"], key=int)]
    for x in XS:
        e = _fem(x)
        for key in ("c_MM", "c_TT", "c_MT"):
            assert abs(e[key + "_finest_error"]) < 1e-3
            assert 0.9 < e[key + "_order"] < 1.5  # the h^1 energy error of the tip singularity
            assert REFERENCE["full_model_level2"][str(x)][key] == pytest.approx(finest[str(x)][key], rel=1e-3)
    for x, r in REFERENCE["longer_strip_level2"]["results"].items():
        for key in ("c_MM", "c_TT", "c_MT"):
            assert r[key] == pytest.approx(REFERENCE["half_model"]["2"][x][key], rel=2e-4)


@pytest.mark.parametrize("x", _xfail_where({0.2, 0.3, 0.4, 0.5, 0.6}, _BENDING_OFF))
def test_bending_compliance(x):
    assert _module(x)[0] == pytest.approx(_fem(x)["c_MM"], rel=TOLERANCE)


@pytest.mark.parametrize("x", XS)
def test_tension_compliance(x):
    assert _module(x)[2] == pytest.approx(_fem(x)["c_TT"], rel=TOLERANCE)


@pytest.mark.parametrize("x", XS)
def test_coupling_sign(x):
    # The FEM's c_MT is the rotation, in the sense of the M that opens the crack, under a tension:
    # tension opens it too, so c_MT > 0. The module's N is compression-positive, N = -T, and its
    # K_I has -N f_t: the rotation under N is -c_MT N, so c_MN = -c_MT < 0.
    assert _fem(x)["c_MT"] > 0
    assert _module(x)[1] < 0


@pytest.mark.parametrize("x", _xfail_where({0.3, 0.4, 0.5}, _BENDING_OFF + " (c_MN: 1.8-2.1 % at x 0.3-0.5)"))
def test_coupling_size(x):
    assert -_module(x)[1] == pytest.approx(_fem(x)["c_MT"], rel=TOLERANCE)


@pytest.mark.parametrize("x", _xfail_where({0.2, 0.3, 0.4, 0.5}, _BENDING_OFF + " (f_b: 1.5-2.3 % low at x 0.2-0.5)"))
def test_bending_factor(x):
    # Tolerance 1 %: the claimed 0.5 % of the fit and the FEM derivative's few 0.1 %
    # (Brown-Srawley's polynomial is within 0.3 % of it at every x).
    assert edge_crack_factors(x)[0] == pytest.approx(REFERENCE["factors"][str(x)]["F_b"], rel=0.01)


@pytest.mark.parametrize("x", XS)
def test_tension_factor(x):
    assert edge_crack_factors(x)[1] == pytest.approx(REFERENCE["factors"][str(x)]["F_t"], rel=0.01)


@pytest.mark.parametrize("x", XS)
def test_brown_srawley_integral_matches_the_fem(x):
    # Which handbook fit the FEM supports: the same energy integral with the Brown-Srawley
    # polynomials. Within 0.6 % for c_MM and -c_MN; c_NN as the module's tolerance (1.15 % at 0.05-0.1).
    c_mm, c_mn, c_nn = _brown_srawley(x)
    assert c_mm == pytest.approx(_fem(x)["c_MM"], rel=0.006)
    assert -c_mn == pytest.approx(_fem(x)["c_MT"], rel=0.009)
    assert c_nn == pytest.approx(_fem(x)["c_TT"], rel=TOLERANCE)
