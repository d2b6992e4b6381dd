"""Involute spur-gear tooth as a non-uniform cantilever, and its compliances along the line of
action by the potential-energy method.

Each tooth is a beam along its centre line, fixed at the start of its working flank (the base
circle, Tian 2004; the root circle with a straight flank below the base circle; or the root
circle with the trochoidal fillet the rack cutter leaves, Chen and Shao 2011), loaded at
the contact point by the mesh force F along the line of action. With x the distance from the
gear centre along the centre line, h(x) the half-thickness, L the face width, E Young's modulus,
G = E / (2 (1 + nu)), alpha1 the angle between F and the normal to the centre line, and
(x_c, h_c) the contact point (Yang and Lin 1987; Tian 2004, eqs. 2.11-2.13), in m/N:

    1/k_b = int_{x0}^{x_c} [(x_c - x) cos a1 - h_c sin a1]^2 / (E I(x)) dx   bending
    1/k_s = int_{x0}^{x_c} 1.2 cos^2 a1 / (G A(x)) dx                       shear
    1/k_a = int_{x0}^{x_c} sin^2 a1 / (E A(x)) dx                           axial compression

with I = (2h)^3 L / 12 and A = 2 h L for the intact section. The gear body below the tooth adds
the fillet-foundation compliance of Sainsot, Velex and Duverger 2004 (eq. 13):

    1/k_f = cos^2 a1 / (E L) [L* (u_f/S_f)^2 + M* (u_f/S_f) + P* (1 + Q* tan^2 a1)]

where u_f is the distance from the root circle r_f to the point where the line of action
crosses the centre line, S_f = 2 r_f theta_f the root arc of the tooth, and X* = A/theta_f^2 +
B h_fi^2 + C h_fi/theta_f + D/theta_f + E h_fi + F the paper's fits in theta_f (rad) and
h_fi = r_f / r_int (r_int the bore radius). The gear body behind the formula is a plain annulus,
a rim from the bore r_int (clamped) to the root circle r_f with no web or spokes. The fits are
least-squares surfaces over finite-element cases, so they are trusted only on the domain
:data:`FIT_DOMAIN` (1.4 <= h_fi <= 7, a rim from 0.29 r_f to 0.86 r_f thick) and meaningless far
outside it: :func:`fit_validity` sorts a tooth into inside, outside (warn) and far outside
(refuse). The Hertzian contact stiffness of the pair is constant along the path (Yang and Lin
1987): k_h = pi E L / (4 (1 - nu^2)).

Geometry (standard involute, zero backlash): base radius r_b = (m z / 2) cos alpha0, half tooth
angle at the base circle alpha2 = pi / (2 z) + inv(alpha0); on the flank at radius r with
pressure angle phi = arccos(r_b / r) the half angle is beta = alpha2 - inv(phi), so
h = r sin beta, x = r cos beta, and alpha1 = phi - beta = tan(phi) - alpha2.

The root's critical section is ISO 6336-3's: the fillet point whose tangent is inclined 30
degrees to the centre line (:attr:`Tooth.critical_section`). Below it :meth:`Tooth.outline`
follows that tangent into the body, the width of material a cracked section is taken to have.

A section may be weakened (a crack, a spall): :func:`compliances` takes a function that
returns the area and second moment of each section, so the defects live elsewhere.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Callable, Optional

import numpy as np

#: Sainsot, Velex, Duverger 2004, Table 1: coefficients (A, B, C, D, E, F) of L*, M*, P*, Q*.
SAINSOT = {
    "L": (-5.574e-5, -1.9986e-3, -2.3015e-4, 4.7702e-3, 0.0271, 6.8045),
    "M": (60.111e-5, 28.100e-3, -83.431e-4, -9.9256e-3, 0.1624, 0.9086),
    "P": (-50.952e-5, 185.50e-3, 0.0538e-4, 53.300e-3, 0.2895, 0.9236),
    "Q": (-6.2042e-5, 9.0889e-3, -4.0964e-4, 7.8297e-3, -0.1472, 0.6904),
}

#: Where the fits of :data:`SAINSOT` are trusted: h_fi = r_f / r_int in [1.4, 7], the range the
#: fit is cited for (over it P* spans 2.6 to 13.5, the extremes an independent implementation,
#: ROSS 2.3.0, checks), and theta_f in [0.02, 0.2] rad (about 10 to 120 teeth: below 0.02 the
#: A / theta_f^2 terms take over, halving P* by 0.01 and turning it negative near 0.0075). Outside, the result is an
#: extrapolation (a warning); beyond :data:`FIT_LIMITS` it is refused.
FIT_DOMAIN = {"h_fi": (1.4, 7.0), "theta_f": (0.02, 0.2)}

#: Far outside the fit: h_fi above 14 (the bore under r_f / 14; at h_fi = 50 the term is 100
#: times the body's compliance, the B h_fi^2 terms growing without bound) or at most 1 (no rim
#: left), theta_f under 0.01 rad (about 240 teeth, where P* is falling to zero) or above 0.4 rad
#: (fewer than 5 teeth).
FIT_LIMITS = {"h_fi": (1.0, 14.0), "theta_f": (0.01, 0.4)}

#: Inclination to the centre line of the fillet tangent that marks the root's critical section,
#: rad (ISO 6336-3's 30 degrees for external gears).
CRITICAL_TANGENT = math.radians(30.0)

#: Gauss-Legendre nodes per integral: the integrands are smooth, 48 nodes give 1e-10.
_NODES, _WEIGHTS = np.polynomial.legendre.leggauss(48)

#: section(x, h) -> (A, I): area (m^2) and second moment (m^4) of the sections at x (m) of
#: half-thickness h (m), arrays of one shape.
Section = Callable[[np.ndarray, np.ndarray], "tuple[np.ndarray, np.ndarray]"]


def involute(angle: Any) -> Any:
    """inv(a) = tan(a) - a, rad."""
    return np.tan(angle) - angle


@dataclass(frozen=True)
class Tooth:
    """The tooth of one gear: z teeth, module m (m), pressure angle (rad), face width (m),
    addendum and dedendum coefficients, bore radius (m) and where the beam starts."""

    z: int
    module: float
    pressure_angle: float
    face_width: float
    addendum: float = 1.0
    dedendum: float = 1.25
    bore_radius: Optional[float] = None
    root: str = "base_circle"

    @property
    def pitch_radius(self) -> float:
        return self.module * self.z / 2.0

    @property
    def base_radius(self) -> float:
        return self.pitch_radius * math.cos(self.pressure_angle)

    @property
    def tip_radius(self) -> float:
        return self.pitch_radius + self.addendum * self.module

    @property
    def root_radius(self) -> float:
        return self.pitch_radius - self.dedendum * self.module

    @property
    def alpha2(self) -> float:
        """Half tooth angle at the base circle, rad."""
        return math.pi / (2.0 * self.z) + float(involute(np.float64(self.pressure_angle)))

    def flank(self, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(x, h) of the involute flank at radii r >= r_b, m."""
        phi = np.arccos(np.clip(self.base_radius / r, -1.0, 1.0))
        beta = self.alpha2 - involute(phi)
        return r * np.cos(beta), r * np.sin(beta)

    @functools.cached_property
    def start(self) -> tuple[float, float, float]:
        """(x0, h0, r0): where the beam is fixed, and the radius of the root used by the
        fillet-foundation term. ``"base_circle"`` (Tian 2004; Chaari et al. 2009) fixes it at
        the base circle or at the root circle where that is larger; ``"root_circle"`` extends
        it down to the root circle with the base-circle thickness (a straight flank below the
        involute, as in Ma et al. 2015's simplification); ``"fillet"`` extends it down to the
        root circle along the cutter's trochoid (:attr:`_fillet_table`)."""
        rb, rf = self.base_radius, self.root_radius
        if self.root == "fillet":
            xs, hs = self._fillet_table
            return float(xs[0]), float(hs[0]), rf
        if rf >= rb:
            x, h = self.flank(np.array(rf))
            return float(x), float(h), rf
        x, h = self.flank(np.array(rb))
        if self.root == "base_circle":
            return float(x), float(h), rb
        return float(x) - (rb - rf), float(h), rf

    @property
    def crack_origin(self) -> tuple[float, float]:
        """(x, h) where a root crack starts on the loaded flank: the beam's fixed point with a
        straight root flank; with ``"fillet"``, the fillet's upper end, where it meets the
        involute (below it the trochoid widens, and a crack from the root circle would start
        in material no real crack reaches first)."""
        if self.root == "fillet":
            xs, hs = self._fillet_table
            return float(xs[-1]), float(hs[-1])
        x0, h0, _ = self.start
        return x0, h0

    @functools.cached_property
    def _fillet_table(self) -> tuple[np.ndarray, np.ndarray]:
        """(x, h) of the trochoidal fillet a rack cutter with a full tip round leaves, from the
        root circle up to where it meets the involute (the form circle): the transition curve
        of Chen and Shao 2011 for a cutter of addendum ``dedendum`` m and tip radius
        rho = (dedendum - addendum) m / (1 - sin alpha0), with gamma from pi/2 to alpha0."""
        m, alpha, rp = self.module, self.pressure_angle, self.pitch_radius
        rho = (self.dedendum - self.addendum) * m / (1.0 - math.sin(alpha))
        a1 = self.dedendum * m - rho
        b1 = math.pi * m / 4.0 + self.addendum * m * math.tan(alpha) + rho * math.cos(alpha)
        gamma = np.linspace(math.pi / 2.0, alpha, 801)
        phi = (a1 / np.tan(gamma) + b1) / rp
        across = rp * np.sin(phi) - (a1 / np.sin(gamma) + rho) * np.cos(gamma - phi)
        along = rp * np.cos(phi) - (a1 / np.sin(gamma) + rho) * np.sin(gamma - phi)
        return along, across

    def contact(self, roll: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Contact points (x_c, h_c, alpha1) at roll distances ``roll`` = r_b tan(phi) along the
        line of action from this gear's base tangent point, m and rad."""
        phi = np.arctan(roll / self.base_radius)
        r = self.base_radius / np.cos(phi)
        x, h = self.flank(r)
        return x, h, np.tan(phi) - self.alpha2

    @functools.cached_property
    def _flank_table(self) -> tuple[np.ndarray, np.ndarray]:
        r_start = max(self.base_radius, self.root_radius)
        if self.root == "fillet":
            xs, hs = self._fillet_table
            r_start = max(r_start, float(np.hypot(xs[-1], hs[-1])))
        # Radii crowded near the start of the involute, where h(x) bends most.
        radii = r_start + (self.tip_radius - r_start) * np.linspace(0.0, 1.0, 4001) ** 2
        x, h = self.flank(radii)
        if self.root == "fillet":
            xs, hs = self._fillet_table
            keep = xs < x[0]
            x, h = np.concatenate([xs[keep], x]), np.concatenate([hs[keep], h])
        return x, h

    @property
    def profile_breaks(self) -> tuple[float, ...]:
        """Centre-line positions x (m) where h(x) has a kink: the start of the involute, where
        the straight root flank or the trochoid meets it (at the beam's fixed point with
        ``"base_circle"``, where it is no break)."""
        return (float(self._flank_table[0][0]) if self.root != "fillet" else self._form_x,)

    @functools.cached_property
    def _form_x(self) -> float:
        xs, _ = self._fillet_table
        return float(xs[-1])

    def profile(self, x: np.ndarray) -> np.ndarray:
        """Half-thickness h(x) of the intact tooth at centre-line positions x >= x0, m."""
        xs, hs = self._flank_table
        # Below the involute (the straight root flank) the thickness is the base circle's.
        return np.where(x < xs[0], hs[0], np.interp(x, xs, hs))

    @functools.cached_property
    def critical_section(self) -> tuple[float, float]:
        """(x, h) of the root's critical section, m: with ``root="fillet"``, the point of the
        fillet whose tangent is inclined :data:`CRITICAL_TANGENT` (30 degrees) to the centre line
        (Hofer's construction, ISO 6336-3 method B); with a straight root flank, the beam's
        fixed point."""
        if self.root != "fillet":
            x0, h0, _ = self.start
            return x0, h0
        xs, hs = self._fillet_table
        # The trochoid turns from the root circle's tangent (nearly across the centre line)
        # towards the involute's (nearly along it): the first point from the root where its
        # inclination falls below 30 degrees, between two table points.
        inclination = np.arctan(np.abs(np.gradient(hs, xs)))
        below = np.flatnonzero(inclination < CRITICAL_TANGENT)
        if below.size == 0 or below[0] == 0:
            # Seen only for 2 teeth, whose fillet leaves the root circle already flatter.
            raise ValueError(
                f"z: the fillet of a {self.z}-tooth gear has no point whose tangent is inclined "
                f"{math.degrees(CRITICAL_TANGENT):g} degrees to its centre line: no critical section"
            )
        i = below[0]
        w = (inclination[i - 1] - CRITICAL_TANGENT) / (inclination[i - 1] - inclination[i])
        return float(xs[i - 1] + w * (xs[i] - xs[i - 1])), float(hs[i - 1] + w * (hs[i] - hs[i - 1]))

    def outline(self, x: np.ndarray) -> np.ndarray:
        """Half-thickness (m) of the material that carries the tooth's load across the section
        at x: the profile down to the critical section, then its 30-degree tangent on into the
        gear body, where no free surface bounds the section any more (the fillet's foot, below
        the tangent, carries little). With a straight root flank, :meth:`profile`."""
        if self.root != "fillet":
            return self.profile(x)
        x_c, h_c = self.critical_section
        return np.where(x < x_c, h_c + (x_c - x) * math.tan(CRITICAL_TANGENT), self.profile(x))


def intact_section(tooth: Tooth) -> Section:
    """The uncracked rectangular section: A = 2 h L, I = (2h)^3 L / 12."""
    width = tooth.face_width

    def section(x: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        thickness = 2.0 * h
        # Products, not a power: numpy's float power is a pow call per element.
        return thickness * width, thickness * thickness * thickness * (width / 12.0)

    return section


def beam_compliances(
    tooth: Tooth,
    roll: np.ndarray,
    young_modulus: float,
    poisson: float,
    section: Optional[Section] = None,
    breaks: Sequence[float] = (),
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Bending, shear and axial compliances (m/N) of the tooth loaded at roll distances
    ``roll`` (m): the three integrals of the module notes, by Gauss-Legendre in x on each
    stretch between the points where the integrand is not smooth (the profile's kink,
    :attr:`Tooth.profile_breaks`, and ``breaks``, the x (m) where ``section`` jumps). A rule
    spanning a jump would converge slowly and, worse, move in steps as the contact moves and
    its nodes cross the jump: the tabulated curve would not be the quadrature between samples."""
    section = section or intact_section(tooth)
    x_c, h_c, a1 = tooth.contact(np.asarray(roll, dtype=float))
    x0 = tooth.start[0]
    inner = np.sort(np.clip(np.asarray([*tooth.profile_breaks, *breaks], dtype=float), x0, x_c[..., None]), axis=-1)
    edges = np.concatenate([np.broadcast_to(x0, x_c.shape)[..., None], inner, x_c[..., None]], axis=-1)
    lo, half = edges[..., :-1], np.diff(edges, axis=-1) / 2.0  # (positions, stretches)
    x = (lo + half)[..., None] + half[..., None] * _NODES  # (positions, stretches, nodes)
    dx = half[..., None] * _WEIGHTS
    x, dx = x.reshape(*x_c.shape, -1), dx.reshape(*x_c.shape, -1)
    area, inertia = section(x, tooth.profile(x))
    e, g = young_modulus, young_modulus / (2.0 * (1.0 + poisson))
    cos1, sin1 = np.cos(a1)[..., None], np.sin(a1)[..., None]
    arm = (x_c[..., None] - x) * cos1 - h_c[..., None] * sin1
    bending = np.sum(arm * arm / (e * inertia) * dx, axis=-1)
    over_area = dx / area
    shear = 1.2 * cos1[..., 0] ** 2 / g * np.sum(over_area, axis=-1)
    axial = sin1[..., 0] ** 2 / e * np.sum(over_area, axis=-1)
    return bending, shear, axial


def fit_variables(tooth: Tooth) -> tuple[float, float]:
    """(h_fi, theta_f): the two variables of Sainsot's fits for this tooth, r_f / r_int and the
    half angle (rad) of the tooth's root arc, r_f being the radius where the beam is fixed."""
    _, h0, rf = tooth.start
    theta_f = math.asin(h0 / rf) if h0 < rf else tooth.alpha2
    bore = tooth.bore_radius if tooth.bore_radius is not None else 0.5 * rf
    return rf / bore, theta_f


def fit_validity(tooth: Tooth) -> dict[str, str]:
    """Each variable of :func:`fit_variables` by where it lies: ``"inside"`` :data:`FIT_DOMAIN`,
    ``"outside"`` it, or ``"far outside"`` (beyond :data:`FIT_LIMITS`)."""
    verdict = {}
    for name, value in zip(("h_fi", "theta_f"), fit_variables(tooth)):
        (lo, hi), (lo_far, hi_far) = FIT_DOMAIN[name], FIT_LIMITS[name]
        if not lo_far < value <= hi_far if name == "h_fi" else not lo_far <= value <= hi_far:
            verdict[name] = "far outside"
        elif not lo <= value <= hi:
            verdict[name] = "outside"
        else:
            verdict[name] = "inside"
    return verdict


def fillet_compliance(tooth: Tooth, roll: np.ndarray, young_modulus: float) -> np.ndarray:
    """Fillet-foundation compliance of Sainsot et al. 2004 (module notes), m/N."""
    x_c, h_c, a1 = tooth.contact(np.asarray(roll, dtype=float))
    x0, h0, rf = tooth.start
    hfi, theta_f = fit_variables(tooth)
    coef = {
        k: a / theta_f**2 + b * hfi**2 + c * hfi / theta_f + d / theta_f + e * hfi + f
        for k, (a, b, c, d, e, f) in SAINSOT.items()
    }
    u_f = x_c - h_c * np.tan(a1) - rf
    s_f = 2.0 * rf * theta_f
    ratio = u_f / s_f
    return (
        np.cos(a1) ** 2
        / (young_modulus * tooth.face_width)
        * (coef["L"] * ratio**2 + coef["M"] * ratio + coef["P"] * (1.0 + coef["Q"] * np.tan(a1) ** 2))
    )


def hertz_stiffness(young_modulus: float, poisson: float, width: float) -> float:
    """Hertzian contact stiffness of Yang and Lin 1987, pi E L / (4 (1 - nu^2)), N/m; constant
    along the path and independent of the radii of curvature."""
    return math.pi * young_modulus * width / (4.0 * (1.0 - poisson**2))
