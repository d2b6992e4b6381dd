"""Geometric tooth defects for the potential-energy stiffness: a root crack, a spall, a missing
tooth. Each changes one tooth (a crack adds its own compliance or thins the sections, a spall
thins them and narrows the contact); the energy integrals of :mod:`gearcore.model.tooth_geometry`
then give its stiffness, so the effect follows from the size.

* :class:`ToothCrack`: a straight crack of length q (m) from the root of the loaded flank, at
  ``angle`` nu (degrees) to the centre line, towards it and the gear's centre. It starts at
  :attr:`~gearcore.model.tooth_geometry.Tooth.crack_origin` (x_0, h_0): the fillet's upper end
  with ``root="fillet"``, where the tooth is fixed with a straight root flank; its tip lies at
  x_q = x_0 - q cos(nu), h_q = h_0 - q sin(nu). Valid while the tip has not crossed the centre
  line (h_q >= 0). The stiffness model's ``crack_model`` says how it weakens the tooth:

  - ``"fracture"`` (the default): the crack adds the compliance its stress intensity factors
    give (:mod:`gearcore.model.crack_compliance`), the tooth's beam and body left whole. The
    cracked section is the one through the tip, normal to the centre line: a strip of the
    width of the tooth's load-carrying outline there, 2 h(x_q) with h from
    :meth:`~gearcore.model.tooth_geometry.Tooth.outline` (the profile down to the root's
    critical section, ISO 6336-3's 30-degree tangent point, then the tangent on into the
    body), with an edge crack from the loaded side to the tip, h(x_q) - h_q deep, under the
    moment, compression and shear the load puts on it. Unlike a weakened beam it also softens
    the tooth for a load low on the flank, where the body, not the beam, yields most, as
    elasticity does: against finite elements of 50 cracks, within 4.6 % while the tip stays
    outside the root circle and within 9.2 % up to half a module inside it. A tip more than
    :data:`CHECKED_INSIDE_ROOT` module inside the root circle, where the strip is narrower
    than the body around it and the model overstates the crack (up to 25 % low in the
    stiffness ratio), gives a UserWarning naming ``depth`` (docs/mesh_stiffness.md,
    section 7).
  - ``"sections"`` (Tian 2004; Chaari, Fakhfakh and Haddar 2009): sections thicker than the tip
    are taken as limited by the line through the tip parallel to the centre line (the material
    beyond it on the cracked side carries no bending or shear): for h(x) > h_q and x >= x_q,
    A = (h + h_q) L and I = (h + h_q)^3 L / 12, otherwise the intact 2 h L and (2h)^3 L / 12. The
    axial and body terms are left intact, as in both papers.
* :class:`ToothSpall`: a rectangular pit of ``length`` along the line of action (m, from
  ``start``, measured from the pitch point, positive towards the tip), ``width`` across the
  face and ``depth`` into the flank (m). While the contact point is on it, the contact width is
  L - width (Hertz term, Chaari, Fakhfakh and Haddar 2008); the sections under it lose a
  ``width`` x ``depth`` notch at the loaded surface (area and second moment about the shifted
  centroid, parallel-axis theorem).
* :class:`MissingTooth`: a broken-off tooth carries no load: its pairs' stiffness is 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Union

import numpy as np

from .. import _validate
from .crack_compliance import edge_crack_flexibility
from .tooth_geometry import Section, Tooth

GEARS = ("pinion", "wheel")

#: How deep inside the root circle (in modules) a crack's tip may lie where the fracture model
#: was checked against finite elements: tips outside the root circle within 4.6 %, inside it by
#: up to 0.44 m within 9.2 %; at 0.51 to 1.32 m inside, its cracked/healthy stiffness ratio was
#: 2 to 25 % low, six of nine cracks by more than 10 % (docs/mesh_stiffness.md, section 7).
CHECKED_INSIDE_ROOT = 0.5


def _gear_tooth(gear: str, tooth: int) -> None:
    _validate.choice("gear", gear, GEARS)
    _validate.integer("tooth", tooth, 0)


@dataclass(frozen=True)
class ToothCrack:
    """A straight root crack (module notes).

    Parameters
    ----------
    gear : {"pinion", "wheel"}
    tooth : int
        Index of the cracked tooth.
    depth : float
        Crack length q, m (> 0).
    angle : float
        Angle nu between the crack and the tooth centre line, degrees, in (0, 90].
    """

    gear: str = "pinion"
    tooth: int = 0
    depth: float = 1e-3
    angle: float = 45.0

    def __post_init__(self) -> None:
        _gear_tooth(self.gear, self.tooth)
        _validate.positive("depth", self.depth)
        angle = _validate.positive("angle", self.angle)
        if angle > 90.0:
            raise ValueError(f"angle: expected degrees in (0, 90], got {angle}")

    @classmethod
    def of_thickness(
        cls, fraction: float, gear: str = "pinion", tooth: int = 0, angle: float = 45.0, *, tooth_geometry: Tooth
    ) -> ToothCrack:
        """The crack whose depth across the tooth, q sin(nu), is ``fraction`` of the tooth
        thickness 2 h_0 where the tooth is fixed (0.5 reaches the centre line)."""
        fraction = _validate.positive("fraction", fraction)
        if fraction > 0.5:
            raise ValueError(f"fraction: expected at most 0.5 (the tip on the centre line), got {fraction}")
        h0 = tooth_geometry.crack_origin[1]
        return cls(gear, tooth, 2.0 * h0 * fraction / math.sin(math.radians(angle)), angle)

    def tip(self, tooth: Tooth) -> tuple[float, float]:
        """(x, h) of the crack's tip, m: ``depth`` from :attr:`Tooth.crack_origin` at ``angle`` to
        the centre line, towards it and the gear's centre."""
        x_origin, h_origin = tooth.crack_origin
        nu = math.radians(self.angle)
        h_q = h_origin - self.depth * math.sin(nu)
        if h_q < -1e-12 * tooth.module:
            raise ValueError(
                f"depth: the crack tip crosses the centre line (h_q = {h_q:.3e} m < 0); "
                f"expected q sin(angle) <= {h_origin:.4e} m"
            )
        return x_origin - self.depth * math.cos(nu), max(h_q, 0.0)

    def compliance(
        self, tooth: Tooth, x_c: np.ndarray, h_c: np.ndarray, a1: np.ndarray, young_modulus: float
    ) -> np.ndarray:
        """Compliance (m/N) the crack adds along the load at contact points (x_c, h_c, alpha1),
        by fracture mechanics (:mod:`gearcore.model.crack_compliance`): the section through the
        crack's tip, normal to the centre line, is a strip as wide as the tooth's outline there,
        2 h (:meth:`~gearcore.model.tooth_geometry.Tooth.outline`), with an edge crack from the
        loaded side to the tip, h - h_q deep; the load puts on it the moment
        (x_c - x_tip) cos a1 - h_c sin a1, the compression sin a1 and the shear cos a1 per
        newton."""
        x_tip, h_q = self.tip(tooth)
        inside = tooth.root_radius - math.hypot(x_tip, h_q)
        if inside > CHECKED_INSIDE_ROOT * tooth.module:
            _validate.warn(
                f"depth: the crack's tip lies {inside / tooth.module:.2f} module inside the {self.gear}'s root "
                f"circle, in the gear body, beyond the {CHECKED_INSIDE_ROOT} module up to which the fracture "
                "crack model was checked against finite elements (deeper, its cracked strip is narrower than the "
                "body around the tip, and its stiffness ratio was up to 25 % low)"
            )
        half = float(tooth.outline(np.array(x_tip)))
        c_mm, c_mn, c_nn, c_vv = edge_crack_flexibility(half - h_q, 2.0 * half, tooth.face_width, young_modulus)
        moment = (x_c - x_tip) * np.cos(a1) - h_c * np.sin(a1)
        normal, shear = np.sin(a1), np.cos(a1)
        return c_mm * moment**2 + 2.0 * c_mn * moment * normal + c_nn * normal**2 + c_vv * shear**2

    def breaks(self, tooth: Tooth) -> tuple[float, ...]:
        """Centre-line positions x (m) where :meth:`section` jumps: the crack tip's level and,
        when the tip lies off the centre line, where the thinning flank reaches its height."""
        x_origin = tooth.crack_origin[0]
        x_tip, h_q = self.tip(tooth)
        xs, hs = tooth._flank_table
        beyond = xs > x_origin  # the flank above the origin, thinning towards the tip
        crossing = np.interp(h_q, hs[beyond][::-1], xs[beyond][::-1]) if hs[beyond][-1] < h_q else xs[-1]
        return x_tip, float(crossing)

    def section(self, tooth: Tooth) -> Section:
        """The weakened sections of ``crack_model="sections"`` (module notes)."""
        # Sections below the tip's level are whole (with a straight root flank the tip lies
        # below the beam's fixed point, so every section of the beam is beyond it).
        x_tip, h_q = self.tip(tooth)
        width = tooth.face_width

        def section(x: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            height = np.where((h > h_q) & (x >= x_tip), h + h_q, 2.0 * h)
            return height * width, height**3 * width / 12.0

        return section


@dataclass(frozen=True)
class ToothSpall:
    """A rectangular spall on the loaded flank (module notes).

    Parameters
    ----------
    gear : {"pinion", "wheel"}
    tooth : int
    start : float
        Start of the spall along the line of action from the pitch point, m (negative towards
        the root).
    length : float
        Its extent along the line of action, m (> 0).
    width : float
        Its extent across the face, m, in (0, face width].
    depth : float
        Its depth into the flank, m (>= 0).
    """

    gear: str = "pinion"
    tooth: int = 0
    start: float = -1e-3
    length: float = 2e-3
    width: float = 5e-3
    depth: float = 1e-4

    def __post_init__(self) -> None:
        _gear_tooth(self.gear, self.tooth)
        _validate.real("start", self.start)
        _validate.positive("length", self.length)
        _validate.positive("width", self.width)
        _validate.non_negative("depth", self.depth)

    def covers(self, tooth: Tooth, roll: np.ndarray) -> np.ndarray:
        """Whether the contact at roll distances ``roll`` (m) is on the spall."""
        pitch_roll = tooth.base_radius * math.tan(tooth.pressure_angle)
        offset = np.asarray(roll) - pitch_roll
        return (offset >= self.start) & (offset <= self.start + self.length)

    def breaks(self, tooth: Tooth) -> tuple[float, ...]:
        """Centre-line positions x (m) where :meth:`section` jumps: the spall's two ends."""
        return tuple(float(x) for x in self._ends(tooth))

    def _ends(self, tooth: Tooth) -> np.ndarray:
        pitch_roll = tooth.base_radius * math.tan(tooth.pressure_angle)
        rolls = pitch_roll + np.array([self.start, self.start + self.length])
        return tooth.contact(np.clip(rolls, 1e-9, None))[0]

    def section(self, tooth: Tooth) -> Section:
        if self.width > tooth.face_width:
            raise ValueError(f"width: expected at most the face width {tooth.face_width} m, got {self.width}")
        x_lo, x_hi = self._ends(tooth)
        width, w, d = tooth.face_width, self.width, self.depth

        def section(x: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            full_area, full_inertia = 2.0 * h * width, (2.0 * h) ** 3 * width / 12.0
            depth = np.minimum(d, 2.0 * h)
            notch = w * depth
            area = full_area - notch
            # Centroid shift away from the notch, then the parallel-axis theorem.
            shift = -notch * (h - depth / 2.0) / area
            inertia = (
                full_inertia + full_area * shift**2 - (w * depth**3 / 12.0 + notch * (h - depth / 2.0 - shift) ** 2)
            )
            inside = (x >= x_lo) & (x <= x_hi)
            return np.where(inside, area, full_area), np.where(inside, inertia, full_inertia)

        return section


@dataclass(frozen=True)
class MissingTooth:
    """A missing (broken-off) tooth: its pairs carry no load."""

    gear: str = "pinion"
    tooth: int = 0

    def __post_init__(self) -> None:
        _gear_tooth(self.gear, self.tooth)


GeometricDefect = Union[ToothCrack, ToothSpall, MissingTooth]
GEOMETRIC = (ToothCrack, ToothSpall, MissingTooth)
