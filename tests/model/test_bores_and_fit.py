"""Per-gear bores, where the beam is fixed, and the validity of Sainsot et al. 2004's fits."""

import math
import warnings

import numpy as np
import pytest

import gearcore
from gearcore.model.tooth_geometry import FIT_DOMAIN, Tooth, fit_variables
from tests._helpers import ross_gear_modules

PAIR = gearcore.GearPair()  # 22/44, m = 2 mm: root radii 19.5 mm and 41.5 mm


def test_the_beam_follows_the_fillet_down_to_the_root_circle_by_default():
    model = gearcore.PotentialEnergyStiffness(PAIR)
    assert model.root == "fillet"
    for gear, z in (("pinion", 22), ("wheel", 44)):
        tooth = model.tooth(gear)
        assert tooth.start[2] == pytest.approx(2e-3 * (z / 2 - 1.25), rel=1e-12)
        assert math.hypot(*tooth.start[:2]) == pytest.approx(tooth.root_radius, rel=1e-12)


def test_each_gear_has_its_own_bore():
    """r_f / r_int by hand: 19.5 / 10 and 41.5 / 12.5 for bores of 20 and 25 mm; each bore
    moves only its own gear's fillet term."""
    model = gearcore.PotentialEnergyStiffness(PAIR, bore_diameter=(0.02, 0.025))
    assert fit_variables(model.tooth("pinion"))[0] == pytest.approx(1.95, rel=1e-12)
    assert fit_variables(model.tooth("wheel"))[0] == pytest.approx(41.5 / 12.5, rel=1e-12)
    same_pinion = gearcore.PotentialEnergyStiffness(PAIR, bore_diameter=(0.02, 0.02))
    same_wheel = gearcore.PotentialEnergyStiffness(PAIR, bore_diameter=(0.025, 0.025))
    s = model.positions()
    assert model.components("pinion", s)["fillet"] == pytest.approx(same_pinion.components("pinion", s)["fillet"])
    assert model.components("wheel", s)["fillet"] == pytest.approx(same_wheel.components("wheel", s)["fillet"])
    assert model.components("wheel", s)["fillet"] != pytest.approx(same_pinion.components("wheel", s)["fillet"])
    # One number is both bores.
    assert gearcore.PotentialEnergyStiffness(PAIR, bore_diameter=0.02).mean == same_pinion.mean


def test_the_body_between_tooth_and_clamped_bore_is_what_yields():
    """Sainsot's body is held on its bore: a smaller bore leaves more material between the tooth
    and the clamp, so the fillet term grows and the mesh softens."""
    means = [gearcore.PotentialEnergyStiffness(PAIR, bore_diameter=d).mean for d in (0.025, 0.02, 0.015, 0.012)]
    assert all(b < a for a, b in zip(means, means[1:]))


def test_the_default_bore_is_half_the_root_diameter():
    default = gearcore.PotentialEnergyStiffness(PAIR)
    for gear in ("pinion", "wheel"):
        assert fit_variables(default.tooth(gear))[0] == pytest.approx(2.0, rel=1e-12)


def test_bore_ratio_is_deprecated_but_still_means_what_it_meant():
    with pytest.warns(DeprecationWarning, match="bore_ratio"):
        old = gearcore.PotentialEnergyStiffness(PAIR, bore_ratio=0.5)
    # The beam fixed on the root circle (the default, along the fillet): r_int = 0.5 r_f is the default bore.
    assert old.mean == pytest.approx(gearcore.PotentialEnergyStiffness(PAIR).mean, rel=1e-12)
    with pytest.raises(ValueError, match="^bore_ratio"):
        gearcore.PotentialEnergyStiffness(PAIR, bore_ratio=0.5, bore_diameter=0.02)


def test_a_bore_outside_the_fit_is_named_in_a_warning():
    # A 35 mm bore leaves the 22-tooth pinion a rim of 2 mm: r_f / r_int = 1.11 < 1.4.
    with pytest.warns(UserWarning, match="^bore_diameter: the pinion's r_f / r_int = 1.11 is outside"):
        gearcore.PotentialEnergyStiffness(PAIR, bore_diameter=(0.035, 0.02))
    # 2.5 mm: 19.5 / 1.25 = 15.6, far outside.
    with pytest.raises(ValueError, match="^bore_diameter: the pinion's r_f / r_int = 15.6 is far outside"):
        gearcore.PotentialEnergyStiffness(PAIR, bore_diameter=0.0025)


def test_far_outside_the_fit_is_refused():
    """bore_ratio 0.02 (r_f / r_int = 50) gave a mean 100 times too soft; now an error names it."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        with pytest.raises(ValueError, match="^bore_ratio: the pinion's r_f / r_int = 50 is far outside"):
            gearcore.PotentialEnergyStiffness(PAIR, bore_ratio=0.02)
    with pytest.raises(ValueError, match="^bore_diameter: expected the pinion's bore below its root diameter"):
        gearcore.PotentialEnergyStiffness(PAIR, bore_diameter=0.04)
    # Without the fitted term the bore does not matter and nothing is refused.
    gearcore.PotentialEnergyStiffness(PAIR, bore_diameter=0.002, fillet_foundation=False)


def _fillet_theta_f(z, m=2e-3):
    """By hand: the trochoid reaches the root circle where the centre of the cutter's tip round
    passes, at the half angle b1 / r_p with b1 = pi m / 4 + h_aP tan(alpha) + rho cos(alpha)
    and rho = 0.25 m / (1 - sin(alpha)) (ISO 53 rack, a full tip round): 3.013 / z."""
    alpha = math.radians(20.0)
    rho = 0.25 * m / (1.0 - math.sin(alpha))
    return (math.pi * m / 4.0 + m * math.tan(alpha) + rho * math.cos(alpha)) / (m * z / 2.0)


def test_tooth_counts_outside_the_fit_are_named():
    """theta_f, the half angle of the root arc, falls as 1/z: for the default tooth (the
    fillet's) about 0.0151 rad for 200 teeth (outside [0.02, 0.2]) and 0.0091 for 330 (far
    outside, under 0.01); for the straight root flank, thinner at the root, 0.0122 and 0.0082
    already for 300 teeth."""
    lo, _ = FIT_DOMAIN["theta_f"]
    for z in (200, 330):
        tooth = gearcore.model.tooth_geometry.Tooth(z, 2e-3, math.radians(20.0), 0.02, root="fillet")
        assert fit_variables(tooth)[1] == pytest.approx(_fillet_theta_f(z), rel=1e-4)
    assert _fillet_theta_f(330) < 0.01 < _fillet_theta_f(300) < _fillet_theta_f(200) < lo
    with pytest.warns(UserWarning, match="^z2: the wheel's theta_f"):
        gearcore.PotentialEnergyStiffness(gearcore.GearPair(z1=22, z2=200))
    with pytest.raises(ValueError, match="^z2: the wheel's theta_f"):
        gearcore.PotentialEnergyStiffness(gearcore.GearPair(z1=30, z2=330))
    assert (math.pi / 2 + 2 * math.tan(math.radians(20)) - 1e-3) / 200 < 2 * lo  # a rough hand value
    with pytest.raises(ValueError, match="^z2: the wheel's theta_f"):
        gearcore.PotentialEnergyStiffness(gearcore.GearPair(z1=30, z2=300), root="root_circle")


@pytest.mark.parametrize("bad, error", [("0.02", TypeError), ((0.02, 0.02, 0.02), ValueError), (-0.02, ValueError)])
def test_bad_bores_are_named(bad, error):
    with pytest.raises(error, match="^bore_diameter"):
        gearcore.PotentialEnergyStiffness(PAIR, bore_diameter=bad)


def test_the_fillet_convention_follows_the_cutters_trochoid():
    """root="fillet": the beam starts on the root circle and its flank is the transition curve
    the cutter's tip round leaves, which meets the involute where both give the same half
    thickness (two independent formulas, the trochoid's and the involute's, agreeing there)."""
    tooth = gearcore.PotentialEnergyStiffness(PAIR, root="fillet").tooth("pinion")
    along, across = tooth._fillet_table
    assert math.hypot(along[0], across[0]) == pytest.approx(tooth.root_radius, rel=1e-12)
    r_form = math.hypot(along[-1], across[-1])
    _, h_involute = tooth.flank(np.array(r_form))
    assert across[-1] == pytest.approx(float(h_involute), rel=1e-4)
    x, h = tooth._flank_table
    assert np.all(np.diff(x) > 0) and tooth.start[:2] == (x[0], h[0])
    # The trochoid widens towards the root: thicker than the straight flank of the base circle.
    assert tooth.start[1] > gearcore.PotentialEnergyStiffness(PAIR, root="root_circle").tooth("pinion").start[1]


def _iso_critical_thickness(z, alpha, dedendum, rho):
    """s_Fn / m of ISO 6336-3:2006 (method B, external gear, no profile shift, no protuberance):
    the root chord between the 30-degree tangents, from the basic rack's h_fP / m = dedendum and
    rho_fP / m = rho, by the standard's fixed-point iteration for theta."""
    e = math.pi / 4 - dedendum * math.tan(alpha) - (1 - math.sin(alpha)) * rho / math.cos(alpha)
    g = rho - dedendum
    h = 2 / z * (math.pi / 2 - e) - math.pi / 3
    theta = math.pi / 6
    for _ in range(200):
        theta = 2 * g / z * math.tan(theta) - h
    return z * math.sin(math.pi / 3 - theta) + math.sqrt(3) * (g / math.cos(theta) - rho)


@pytest.mark.parametrize(
    "z, alpha, dedendum",
    [(8, 20, 1.25), (12, 14.5, 1.25), (22, 20, 1.25), (44, 20, 1.25), (90, 20, 1.4), (30, 25, 1.35), (400, 25, 1.25)],
)
def test_the_critical_section_is_iso_6336s(z, alpha, dedendum):
    """The fillet point whose tangent is inclined 30 degrees to the centre line, found on the
    trochoid table, gives ISO 6336-3's root chord s_Fn (its own closed form) within 1e-4, for
    undercut teeth too (8 teeth at 20 degrees, 12 at 14.5), whose trochoid turns back near the
    form circle: the crossing is the first one from the root."""
    alpha = math.radians(alpha)
    tooth = Tooth(z, 2e-3, alpha, 0.02, dedendum=dedendum, root="fillet")
    rho = (dedendum - 1.0) / (1.0 - math.sin(alpha))
    x, h = tooth.critical_section
    assert 2 * h / tooth.module == pytest.approx(_iso_critical_thickness(z, alpha, dedendum, rho), rel=1e-4)
    assert h == pytest.approx(float(tooth.profile(np.array(x))), rel=1e-6)


def test_a_fillet_without_a_30_degree_tangent_is_refused_naming_z():
    tooth = Tooth(2, 2e-3, math.radians(20.0), 0.02, root="fillet")
    with pytest.raises(ValueError, match="^z: the fillet of a 2-tooth gear"):
        _ = tooth.critical_section


def test_the_outline_leaves_the_fillet_along_its_30_degree_tangent():
    """Above the critical section the outline is the tooth's profile; below it, into the body,
    the tangent line, continuous there and widening by tan 30 degrees per metre of depth; with a
    straight root flank it is the profile."""
    tooth = gearcore.PotentialEnergyStiffness(PAIR).tooth("pinion")
    x_c, h_c = tooth.critical_section
    above = np.linspace(x_c, tooth.crack_origin[0], 7)
    np.testing.assert_array_equal(tooth.outline(above), tooth.profile(above))
    below = x_c - np.array([1e-9, 1e-4, 1e-3, 4e-3])
    np.testing.assert_allclose(tooth.outline(below), h_c + (x_c - below) / math.sqrt(3.0), rtol=1e-12)
    # The fillet's foot lies outside the tangent: the outline leaves it unloaded.
    foot = np.linspace(tooth.start[0], x_c, 9)[1:-1]
    assert np.all(tooth.outline(foot) < tooth.profile(foot))
    straight = gearcore.PotentialEnergyStiffness(PAIR, root="root_circle").tooth("pinion")
    xs = np.linspace(straight.start[0] - 2e-3, straight.start[0] + 2e-3, 9)
    np.testing.assert_array_equal(straight.outline(xs), straight.profile(xs))


@pytest.mark.slow
@pytest.mark.parametrize(
    "fillet, root", [(True, "root_circle"), (False, "root_circle"), (True, "fillet"), (False, "fillet")]
)
def test_ross_pair_stated_exactly(fillet, root, monkeypatch):
    """ROSS 2.3.0's GearElementTVMS on the issue's pair: 22/44, m 2 mm, b 20 mm, E 206.8 GPa,
    nu 0.3, both bores 20 mm. Measured with the default root="fillet", ROSS's own tooth (the
    trochoid the cutter leaves, down to the root circle): 3.68e8 against ROSS's 3.57e8 N/m
    (+2.9 %) with the fillet term, 9.19e8 against 1.004e9 (-8.5 %) without, within 10 %. With
    root="root_circle" (a straight flank of base-circle thickness below the base circle, thinner
    towards the root than the trochoid, so the softer beam): 3.15e8 (-11.9 %) and 8.88e8
    (-11.6 %)."""
    gear_element, materials = ross_gear_modules()
    if not fillet:
        monkeypatch.setattr(gear_element.GearElementTVMS, "_inv_kf", lambda self, beta: 0.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        steel = materials.Material(name="gear_steel_bores", rho=7800.0, E=2.068e11, Poisson=0.3)
        gears = [
            gear_element.GearElementTVMS(i, steel, 0.02, 0.02, 2e-3, z, pr_angle=math.radians(20.0))
            for i, z in enumerate((22, 44))
        ]
        _, k_ross = gear_element.Mesh(*gears).get_stiffness_for_mesh_period(n_points=400)
    ours = gearcore.PotentialEnergyStiffness(PAIR, bore_diameter=0.02, fillet_foundation=fillet, root=root).mean
    ross = sum(k_ross) / len(k_ross)
    if root == "fillet":
        assert ours == pytest.approx(ross, rel=0.10)
    else:
        assert ours == pytest.approx(ross, rel=0.15)
        assert ours < ross
