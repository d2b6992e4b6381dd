"""The potential-energy tooth against finite-element references (plane stress, quadratic
triangles on a gmsh mesh, the whole gear clamped on its bore, 20 mm for the paper's pair, the
trochoidal fillet the rack cutter leaves): the numbers in tests/reference/fem_tooth*.json, made by
tests/reference/fem_tooth.py (scikit-fem and gmsh, the [fem] extra). The FEM deflection is read
along the load where the line of action crosses the tooth's centre line, so it holds the
bending, shear, axial, body and crack parts, the sum of ``components`` (no Hertz).

fem_tooth.json (the pinion, 45-degree cracks) is the case the crack model was first compared
with; the wheel's 44-tooth gear and the pinion's 30- and 60-degree cracks were computed after
that model was written, and the pinion's 35-degree and the wheel's 50-degree cracks after the
strip was bounded by the critical section's tangents, as were the 17-tooth pinion and the
80-tooth wheel of a 17/80 pair (held out of both)."""

import json
from pathlib import Path

import numpy as np
import pytest

import gearcore

FOLDER = Path(__file__).parent.parent / "reference"
REFERENCES = {path.stem: json.loads(path.read_text()) for path in sorted(FOLDER.glob("fem_tooth*.json"))}
PAIR = gearcore.GearPair()
PINION = REFERENCES["fem_tooth"]


def _finest(levels):
    return levels[max(levels, key=int)]


def _model(reference, **kwargs):
    """The model of the reference's pair and bores (one, or one per gear)."""
    z1, z2 = reference["pair"]
    pair = gearcore.GearPair(z1=z1, z2=z2)
    return gearcore.PotentialEnergyStiffness(pair, bore_diameter=reference["bore_diameter"], **kwargs)


def _tooth_compliance(reference, fraction=None, **kwargs):
    model = _model(reference, **kwargs)
    gear = reference["gear_role"]
    s = np.asarray(reference["positions"])
    assert model.rolls(s)[0 if gear == "pinion" else 1] == pytest.approx(reference["rolls"], rel=1e-12)
    defects = []
    if fraction is not None:
        angle = reference["crack"]["angle_deg"]
        defects = [gearcore.ToothCrack.of_thickness(fraction, gear, 0, angle, tooth_geometry=model.tooth(gear))]
    return sum(model.components(gear, s, defects).values())


def _fem_ratio(reference, fraction, level=None):
    """FEM cracked over healthy tooth stiffness at the finest level (or at ``level``)."""
    level = level or max(reference["crack"]["compliance"], key=int)
    cracked = np.asarray(reference["crack"]["compliance"][level][str(fraction)])
    return np.asarray(reference["compliance"][level]) / cracked


def _pe_ratio(reference, fraction, **kwargs):
    return _tooth_compliance(reference, **kwargs) / _tooth_compliance(reference, fraction, **kwargs)


@pytest.mark.parametrize("name", REFERENCES)
def test_the_references_are_converged(name):
    """Halving every element size (level 1 to 2; 2 to 3 for fem_tooth.json) moves the healthy
    compliance by under 0.05 % and every crack's stiffness ratio by under 0.1 %: the crack is a
    straight line of the mesh with elements shrinking towards its tip."""
    reference = REFERENCES[name]
    levels = sorted(reference["compliance"], key=int)
    finest, coarser = levels[-1], levels[-2]
    assert reference["compliance"][finest] == pytest.approx(reference["compliance"][coarser], rel=5e-4)
    for fraction in reference["crack"]["fractions"]:
        assert _fem_ratio(reference, fraction, finest) == pytest.approx(
            _fem_ratio(reference, fraction, coarser), rel=1e-3
        ), fraction


def test_where_the_straight_flank_conventions_stand_against_elasticity():
    """Measured: the beam fixed on the root circle with a straight flank is 31-43 % too
    compliant, fixed on the base circle 12-24 % too stiff, at every contact position. Below the
    base circle that tooth is a straight flank of base-circle thickness, thinner than the real
    fillet, and Sainsot's body term was fitted for a body whose fillet is already elastic: the
    beam and the body count the fillet region inconsistently, one way or the other."""
    fem = np.asarray(_finest(PINION["compliance"]))
    root = _tooth_compliance(PINION, root="root_circle") / fem - 1.0
    base = _tooth_compliance(PINION, root="base_circle") / fem - 1.0
    assert np.all((0.25 < root) & (root < 0.50)), root
    assert np.all((-0.30 < base) & (base < -0.05)), base


#: One reference per gear (the healthy tooth is the same in all the files of a gear).
ONE_PER_GEAR = {(*ref["pair"], ref["gear_role"]): name for name, ref in reversed(REFERENCES.items())}


@pytest.mark.parametrize("name", sorted(ONE_PER_GEAR.values()))
def test_the_default_tooth_within_15_percent_of_elasticity(name):
    """The default, root="fillet" (the beam over the cutter's trochoid down to the root circle,
    as ROSS has it), against FEM at every contact: measured +6.6 to +13.9 % for the paper's
    pinion, +3.4 to +5.1 % for its wheel, +5.7 to +12.3 % and +4.6 to +6.4 % for the 17-tooth
    pinion and the 80-tooth wheel of a 17/80 pair; on the compliant side (the beam's plane
    sections and the body term's own fit leave it softer)."""
    assert gearcore.PotentialEnergyStiffness(PAIR).root == "fillet"
    reference = REFERENCES[name]
    ratio = _tooth_compliance(reference) / np.asarray(_finest(reference["compliance"]))
    assert np.all((1.0 < ratio) & (ratio < 1.15)), ratio


def _tip_inside_root_circle(reference, fraction):
    """How far the crack's tip lies inside the root circle, in modules (negative: outside)."""
    model = _model(reference)
    gear = reference["gear_role"]
    tooth = model.tooth(gear)
    crack = gearcore.ToothCrack.of_thickness(fraction, gear, 0, reference["crack"]["angle_deg"], tooth_geometry=tooth)
    return (tooth.root_radius - float(np.hypot(*crack.tip(tooth)))) / tooth.module


def _cases(low, high, failing=None):
    """(reference, fraction) of the cracks whose tip lies between ``low`` and ``high`` modules
    inside the root circle; those in ``failing`` strict expected failures."""
    failing = failing or {}
    return [
        pytest.param(
            name,
            fraction,
            id=f"{name}-{fraction}",
            marks=[pytest.mark.xfail(strict=True, reason=failing[name, fraction])]
            if (name, fraction) in failing
            else [],
        )
        for name, reference in REFERENCES.items()
        for fraction in reference["crack"]["fractions"]
        if low < _tip_inside_root_circle(reference, fraction) <= high
    ]


def _fracture_against_fem(name, fraction, tolerance):
    reference = REFERENCES[name]
    assert _pe_ratio(reference, fraction) == pytest.approx(_fem_ratio(reference, fraction), rel=tolerance)


@pytest.mark.parametrize(("name", "fraction"), _cases(-np.inf, 0.0))
def test_a_crack_in_the_tooth_within_6_percent(name, fraction):
    """The default crack model (fracture) for the 24 cracks whose tip stays outside the root
    circle (the pinion's 60-degree ones, the 45-degree pinion's up to 30 %, ...): the
    cracked/healthy stiffness ratio measured within 4.6 % of FEM at every contact
    (tests/reference/compare_fem.py), with nothing set on these references."""
    _fracture_against_fem(name, fraction, 0.06)


@pytest.mark.parametrize("name, fraction", _cases(0.0, gearcore.model.tooth_defects.CHECKED_INSIDE_ROOT))
def test_a_crack_just_inside_the_root_circle_within_10_percent(name, fraction):
    """Tips up to half a module inside the root circle, into the gear body (17 cracks, 0.02 to
    0.44 module inside): measured within 9.2 % (the wheel's 50 % crack at 50 degrees), the
    others within 6.0 %. The strip through the tip is bounded by the 30-degree tangents of the
    root's critical section: the fillet's foot outside them carries little, as in the FEM (with
    the strip as wide as the tooth's profile the three just past the root circle were 11-14 %
    too stiff)."""
    _fracture_against_fem(name, fraction, 0.10)


@pytest.mark.parametrize(
    ("name", "fraction"),
    _cases(
        gearcore.model.tooth_defects.CHECKED_INSIDE_ROOT,
        np.inf,
        {
            ("fem_tooth_wheel_45", 0.5): "0.59 module inside: -12.1 to -6.9 %",
            ("fem_tooth_pinion_35", 0.5): "0.69 module inside: -13.4 to -4.0 %",
            ("fem_tooth_z80_wheel_45", 0.5): "0.73 module inside: -14.5 to -9.6 %",
            ("fem_tooth_pinion_30", 0.5): "0.96 module inside: -20.0 to -7.7 %",
            ("fem_tooth_wheel_30", 0.4): "0.97 module inside: -13.2 to -8.8 %",
            ("fem_tooth_wheel_30", 0.5): "1.32 module inside: -25.0 to -16.6 %",
        },
    ),
)
def test_a_crack_deep_in_the_body(name, fraction):
    """Tips more than half a module inside the root circle (9 cracks, 0.51 to 1.32 module): the
    strip through the tip, widening along the 30-degree tangents, stays narrower than the body
    the FEM has around the tip. Three within 6.9 % (0.51 to 0.65 module inside), the six whose
    tip reaches the centre line or lies a module deep 4 to 25 % low, each beyond 10 % somewhere
    (strict expected failures). All warn."""
    with pytest.warns(UserWarning):
        _fracture_against_fem(name, fraction, 0.10)


def test_a_tip_deeper_than_checked_warns_naming_depth():
    """The model says so where it was found wrong: a UserWarning naming ``depth`` for a tip more
    than CHECKED_INSIDE_ROOT module inside the root circle, none up to it."""
    reference = REFERENCES["fem_tooth_pinion_30"]
    with pytest.warns(UserWarning, match=r"depth: the crack's tip lies 0\.96 module inside the pinion's root"):
        _tooth_compliance(reference, 0.5)
    _tooth_compliance(PINION, 0.5)  # 0.31 module inside: no warning (warnings are errors here)


def test_the_sections_model_parts_from_elasticity_past_20_percent():
    """Tian's thinned sections (crack_model="sections"), the earlier default: measured within
    6.5 % of FEM for 10 and 20 % cracks, but -4.5 to +19 % at 30 % and -32 to +57 % at 50 %, too
    stiff low on the flank and too soft at the tip (docs/mesh_stiffness.md, section 7)."""
    for fraction, tolerance in ((0.1, 0.02), (0.2, 0.07)):
        assert _pe_ratio(PINION, fraction, crack_model="sections") == pytest.approx(
            _fem_ratio(PINION, fraction), rel=tolerance
        )
    deep = _pe_ratio(PINION, 0.5, crack_model="sections") / _fem_ratio(PINION, 0.5) - 1.0
    assert deep[0] > 0.25 and deep[-1] < -0.25, deep
