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

Measured with the module's factors, Brown and Srawley's fits: c_MM within 0.55 % and c_MN within
0.9 % at every x; c_NN within 1.15 % (the tension fit's 1.12 at x -> 0 against the half plane's
1.1215 shows at x = 0.05-0.1). The factors themselves, from the FEM's dC/da (``factors`` in the
json), within 0.3 % (bending) and 0.7 % (tension). The closed form often quoted for Tada's
bending factor, which the module first used, was 2.1-3.9 % low in c_MM for x >= 0.2.
"""

import json
from pathlib import Path

import pytest

from gearcore.model.crack_compliance import edge_crack_factors, edge_crack_flexibility

REFERENCE = json.loads((Path(__file__).parent.parent / "reference" / "fem_strip.json").read_text())
STRIP = REFERENCE["strip"]
W, L, E = STRIP["width"], STRIP["face_width"], STRIP["young_modulus"]
XS = REFERENCE["relative_depths"]
TOLERANCE = 0.015


def _fem(x):
    return REFERENCE["extrapolated"][str(x)]


def _module(x):
    c_mm, c_mn, c_nn, _ = edge_crack_flexibility(x * W, W, L, E)
    return c_mm, c_mn, c_nn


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


@pytest.mark.parametrize("x", XS)
def test_bending_compliance(x):
    assert _module(x)[0] == pytest.approx(_fem(x)["c_MM"], rel=0.006)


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


@pytest.mark.parametrize("x", XS)
def test_coupling_size(x):
    assert -_module(x)[1] == pytest.approx(_fem(x)["c_MT"], rel=0.009)


@pytest.mark.parametrize("x", XS)
def test_bending_factor(x):
    # Tolerance 1 %: the claimed 0.5 % of the fit and the FEM derivative's few 0.1 %
    # (measured within 0.3 % at every x).
    assert edge_crack_factors(x)[0] == pytest.approx(REFERENCE["factors"][str(x)]["F_b"], rel=0.01)


@pytest.mark.parametrize("x", XS)
def test_tension_factor(x):
    assert edge_crack_factors(x)[1] == pytest.approx(REFERENCE["factors"][str(x)]["F_t"], rel=0.01)
