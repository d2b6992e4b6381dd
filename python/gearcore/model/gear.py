"""The spur gear pair: tooth counts, involute geometry, inertias and the derived quantities of
the paper's section 2 (MODEL.md section 1)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Optional

from .. import _validate


@dataclass(frozen=True)
class GearPair:
    """A one-stage spur gear pair; the pinion (gear 1) drives the wheel (gear 2).

    Parameters
    ----------
    z1, z2 : int
        Tooth counts of pinion and wheel (at least 5 each).
    module : float
        Module m, m (pitch diameter = m z).
    pressure_angle : float
        Pressure angle alpha, degrees (in (0, 45)).
    face_width : float
        Face width b, m.
    density : float
        Density of the gear material, kg/m^3, for the solid-disc inertias.
    inertia1, inertia2 : float, optional
        Polar moments of inertia, kg m^2. Default: solid discs at the pitch radius,
        ``J = rho pi b R^4 / 2``.

    Examples
    --------
    >>> pair = GearPair()
    >>> round(pair.equivalent_mass, 5), round(pair.mesh_frequency(550.0), 3)
    (0.10745, 201.667)
    """

    z1: int = 22
    z2: int = 44
    module: float = 2e-3
    pressure_angle: float = 20.0
    face_width: float = 0.02
    density: float = 7800.0
    inertia1: Optional[float] = field(default=None)
    inertia2: Optional[float] = field(default=None)

    def __post_init__(self) -> None:
        _validate.integer("z1", self.z1, 5)
        _validate.integer("z2", self.z2, 5)
        _validate.positive("module", self.module)
        angle = _validate.positive("pressure_angle", self.pressure_angle)
        if angle >= 45.0:
            raise ValueError(f"pressure_angle: expected degrees in (0, 45), got {angle}")
        _validate.positive("face_width", self.face_width)
        _validate.positive("density", self.density)
        for name, radius in (("inertia1", self.pitch_radius1), ("inertia2", self.pitch_radius2)):
            value = getattr(self, name)
            if value is None:
                value = self.density * math.pi * self.face_width * radius**4 / 2.0
            object.__setattr__(self, name, _validate.positive(name, value))

    @property
    def pitch_radius1(self) -> float:
        """Pitch radius of the pinion R1 = m z1 / 2, m."""
        return self.module * self.z1 / 2.0

    @property
    def pitch_radius2(self) -> float:
        """Pitch radius of the wheel R2 = m z2 / 2, m."""
        return self.module * self.z2 / 2.0

    @property
    def base_radius1(self) -> float:
        """Base radius of the pinion r1 = R1 cos(alpha), m."""
        return self.pitch_radius1 * math.cos(math.radians(self.pressure_angle))

    @property
    def base_radius2(self) -> float:
        """Base radius of the wheel r2 = R2 cos(alpha), m."""
        return self.pitch_radius2 * math.cos(math.radians(self.pressure_angle))

    @property
    def transmission_ratio(self) -> float:
        """r1 / r2 = z1 / z2 (the paper's tau)."""
        return self.z1 / self.z2

    @property
    def equivalent_mass(self) -> float:
        """Mass of the elastic mode m_e = J1 J2 / (J1 r2^2 + J2 r1^2), kg (paper eq. 14)."""
        j1, j2 = self.inertia1, self.inertia2
        assert j1 is not None and j2 is not None
        return j1 * j2 / (j1 * self.base_radius2**2 + j2 * self.base_radius1**2)

    @property
    def contact_ratio(self) -> float:
        """Geometric contact ratio of standard full-depth teeth (addendum = module)."""
        alpha = math.radians(self.pressure_angle)
        path = 0.0
        for pitch, base in ((self.pitch_radius1, self.base_radius1), (self.pitch_radius2, self.base_radius2)):
            path += math.sqrt((pitch + self.module) ** 2 - base**2)
        path -= (self.pitch_radius1 + self.pitch_radius2) * math.sin(alpha)
        return path / (math.pi * self.module * math.cos(alpha))

    def mesh_frequency(self, speed_rpm: float) -> float:
        """Mesh frequency f_e = z1 N1 / 60, Hz, for a pinion speed N1 in rpm."""
        return self.z1 * _validate.positive("speed_rpm", speed_rpm) / 60.0

    def shaft_frequencies(self, speed_rpm: float) -> tuple[float, float]:
        """Rotation frequencies (f1, f2) of pinion and wheel, Hz, for a pinion speed in rpm."""
        f1 = _validate.positive("speed_rpm", speed_rpm) / 60.0
        return f1, f1 * self.z1 / self.z2
