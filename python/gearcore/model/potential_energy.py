"""Mesh stiffness from the tooth geometry by the potential-energy method.

One tooth pair in contact is a chain of springs along the line of action: the Hertzian contact,
and for each tooth its bending, shear, axial and fillet-foundation compliances
(:mod:`gearcore.model.tooth_geometry`), so ``1/k_pair = 1/k_h + sum over both teeth of (1/k_b + 1/k_s
+ 1/k_a + 1/k_f)``. Pairs in contact act in parallel. The path of contact runs from where the
wheel's tip circle cuts the line of action to where the pinion's does; its length over the base
pitch p_b = 2 pi r_b1 / z1 is the contact ratio eps, and the contact position s (mesh periods,
0 <= s <= eps) of a pair puts the contact at roll distance ``l1 = l_A + s p_b`` from the pinion's
base tangent point (``l2 = C sin alpha0 - l1`` on the wheel). Pair n enters at n T_e; the
jumps fall at n T_e (a pair enters) and (n + eps - 1) T_e (one leaves), as for the rectangular
wave, whose per-tooth interface this model keeps: severity factors of
:class:`~gearcore.LocalizedDefect` / :class:`~gearcore.DistributedDefect` scale a tooth's pairs,
and the geometric defects of :mod:`gearcore.model.tooth_defects` change the tooth itself.

The integrals are evaluated once per distinct tooth, on ``samples`` contact positions, and the
Rust core interpolates the tabulated pair curves at every integration step
(``_gearcore.TabulatedMesh``). The curves depend on the geometry and the defects only, not on
the run: each is computed once per model and kept (a model is a frozen value, so equal models
share them), and the mean, largest and smallest mesh stiffness are those of the tabulated
mesh the integrator follows, read from it over one cycle.
"""

from __future__ import annotations

import functools
import math
import numbers
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Optional, Union

import numpy as np

from .. import _gearcore, _validate
from .defects import DistributedDefect, LocalizedDefect
from .gear import GearPair
from .tooth_defects import GEOMETRIC, MissingTooth, ToothCrack, ToothSpall
from .tooth_geometry import (
    FIT_DOMAIN,
    FIT_LIMITS,
    Tooth,
    beam_compliances,
    fillet_compliance,
    fit_validity,
    fit_variables,
    hertz_stiffness,
)

ROOTS = ("root_circle", "base_circle", "fillet")
CRACK_MODELS = ("fracture", "sections")


@dataclass(frozen=True)
class PotentialEnergyStiffness:
    """Time-varying mesh stiffness of a spur pair from its tooth geometry (module notes).

    Parameters
    ----------
    pair : GearPair
        The gear pair (tooth counts, module, pressure angle, face width).
    young_modulus : float
        E, Pa (default steel, 206.8 GPa).
    poisson : float
        Poisson's ratio nu, in [0, 0.5).
    fillet_foundation : bool
        Include the gear-body (fillet-foundation) compliance of Sainsot et al. 2004.
    hertz : bool
        Include the Hertzian contact compliance of Yang and Lin 1987.
    addendum, dedendum : float
        Addendum and dedendum coefficients (x module), both gears.
    bore_diameter : float or (float, float), optional
        Bore diameters of pinion and wheel, m (one value: both). Each gear body is taken as a
        plain annulus, a rim from its bore (where it sits on the shaft, held fixed) out to its
        root circle, as in Sainsot et al. 2004's fillet-foundation term; a bore must be smaller
        than its gear's root diameter. Held on its bore, the body yields the more the more
        material lies between tooth and bore: a smaller bore gives a softer mesh (a thin rim on a
        web or spokes, which this annulus does not describe, is softer instead: ISO 6336's C_R,
        :func:`gearcore.model.iso6336.iso6336_stiffness`). Default: half the root diameter of each gear
        (r_f / r_int = 2, inside the fit). The fitted term is trusted for 1.4 <= r_f / r_int <= 7
        (:data:`gearcore.model.tooth_geometry.FIT_DOMAIN`): outside it a UserWarning names
        ``bore_diameter``, and beyond r_f / r_int = 14 (the term then exceeds anything the body can
        give, 100 times at r_f / r_int = 50) a ValueError does. The tooth counts enter the same
        fit through the root angle theta_f, with their own range (warning or error naming ``z1``
        or ``z2``). Only with ``fillet_foundation=True``.
    root : {"fillet", "root_circle", "base_circle"}
        Where each tooth beam is fixed and what its flank is below the involute
        (:attr:`gearcore.model.tooth_geometry.Tooth.start`). Default ``"fillet"``: the beam runs
        down to the root circle along the trochoid that a rack cutter with a full tip round
        leaves, the tooth as it is cut, and Sainsot et al. 2004's fillet-foundation term is
        applied on the root circle, where they derived it. It follows elasticity: against a
        finite-element model of the whole pinion clamped on its bore the tooth compliance is
        7-14 % too high at every contact position, where the straight-flank conventions miss by
        12-43 %; and it is ROSS's tooth (GearElementTVMS, after Ma et al. 2014), whose
        mean it gives within 3 % for the issue's pair (docs/mesh_stiffness.md). A root crack
        starts at the fillet's upper end, as in the finite-element model.
        ``"root_circle"`` fixes the beam on the root circle too, but with a straight flank of
        base-circle thickness below the base circle (the simplification most of the
        potential-energy literature joins to Sainsot's term): 31-43 % too compliant against the
        finite elements, 12-14 % below ROSS's mean, and its crack starts on the root circle.
        ``"base_circle"`` (Tian 2004) fixes the beam at the base circle and applies the same
        body term there: 12-24 % too stiff. The three bracket elasticity as 0.76-0.88 (base),
        1.07-1.14 (fillet) and 1.31-1.43 (root circle) times the finite-element compliance.
    crack_model : {"fracture", "sections"}
        How a :class:`~gearcore.ToothCrack` weakens its tooth
        (:mod:`gearcore.model.tooth_defects`). Default ``"fracture"``: the crack adds the
        compliance its stress intensity factors give (the energy it releases, Castigliano),
        beam and body left whole. Against finite elements of the cracked gear (50 cracks of
        10-50 % of the thickness at 30-60 degrees, on gears of 17 to 80 teeth) its
        cracked/healthy ratio is within 4.6 % while the crack's tip stays outside the root
        circle, within 9.2 % up to half a module inside it, and parts as the tip goes deeper
        into the gear body (a warning past half a module; docs/mesh_stiffness.md, section 7).
        ``"sections"``: the crack thins the beam's sections (Tian 2004, as Chaari, Fakhfakh and
        Haddar 2009 use it), which leaves the body whole and, past 20 % of the thickness, parts
        from elasticity (too stiff low on the flank, too soft at the tip).
    samples : int
        Contact positions tabulated over the path (>= 16).
    bore_ratio : float, optional
        Deprecated (a DeprecationWarning): one r_int / r_f for both gears, relative to the radius
        where the beam is fixed. Use ``bore_diameter``.

    Examples
    --------
    >>> model = PotentialEnergyStiffness(GearPair())
    >>> round(model.contact_ratio, 3)
    1.656
    """

    pair: GearPair = field(default_factory=GearPair)
    young_modulus: float = 2.068e11
    poisson: float = 0.3
    fillet_foundation: bool = True
    hertz: bool = True
    addendum: float = 1.0
    dedendum: float = 1.25
    bore_diameter: Union[None, float, tuple[float, float]] = None
    root: str = "fillet"
    crack_model: str = "fracture"
    samples: int = 257
    bore_ratio: Optional[float] = None

    def __post_init__(self) -> None:
        if not isinstance(self.pair, GearPair):
            raise TypeError(f"pair: expected a GearPair, got {type(self.pair).__name__}")
        _validate.positive("young_modulus", self.young_modulus)
        nu = _validate.non_negative("poisson", self.poisson)
        if nu >= 0.5:
            raise ValueError(f"poisson: expected a value in [0, 0.5), got {nu}")
        for name in ("fillet_foundation", "hertz"):
            if not isinstance(getattr(self, name), bool):
                raise TypeError(f"{name}: expected a bool, got {type(getattr(self, name)).__name__}")
        _validate.positive("addendum", self.addendum)
        _validate.positive("dedendum", self.dedendum)
        _validate.choice("root", self.root, ROOTS)
        _validate.choice("crack_model", self.crack_model, CRACK_MODELS)
        _validate.integer("samples", self.samples, 16)
        if self.bore_ratio is not None:
            if self.bore_diameter is not None:
                raise ValueError("bore_ratio: expected None when bore_diameter is given (bore_ratio is deprecated)")
            ratio = _validate.positive("bore_ratio", self.bore_ratio)
            if ratio >= 1.0:
                raise ValueError(f"bore_ratio: expected a value in (0, 1), got {ratio}")
            _validate.warn(
                "bore_ratio is deprecated: give the bores in metres, bore_diameter=(pinion, wheel)", DeprecationWarning
            )
        if self.bore_diameter is not None:
            object.__setattr__(self, "bore_diameter", _bores(self.bore_diameter))
        eps = self.contact_ratio
        if not 1.0 < eps < 2.0:
            raise ValueError(f"addendum: the contact ratio {eps:.3f} is outside (1, 2), which this model covers")
        if self.fillet_foundation:
            self._check_fit()

    def _check_fit(self) -> None:
        """Sainsot's fits used outside the domain they were fitted on: a warning; far outside,
        where they mean nothing, an error naming the parameter that put them there."""
        for gear, count in (("pinion", "z1"), ("wheel", "z2")):
            tooth = self.tooth(gear)
            h_fi, theta_f = fit_variables(tooth)
            cause = {"h_fi": "bore_diameter", "theta_f": count}
            if self.bore_ratio is not None:
                cause["h_fi"] = "bore_ratio"
            shown = {"h_fi": f"r_f / r_int = {h_fi:.3g}", "theta_f": f"theta_f = {theta_f:.3g} rad"}
            for name, verdict in fit_validity(tooth).items():
                lo, hi = (FIT_LIMITS if verdict == "far outside" else FIT_DOMAIN)[name]
                message = (
                    f"{cause[name]}: the {gear}'s {shown[name]} is {verdict} [{lo}, {hi}], the range of "
                    "Sainsot et al. 2004's fillet-foundation fit"
                )
                if verdict == "far outside":
                    raise ValueError(message + " (its result would be meaningless); or fillet_foundation=False")
                if verdict == "outside":
                    _validate.warn(message + ": its result is an extrapolation")

    # Geometry -----------------------------------------------------------------------------

    def tooth(self, gear: str) -> Tooth:
        """The tooth of the pinion or the wheel."""
        _validate.choice("gear", gear, ("pinion", "wheel"))
        return self._teeth[gear]

    @functools.cached_property
    def _teeth(self) -> dict[str, Tooth]:
        return {gear: self._make_tooth(gear) for gear in ("pinion", "wheel")}

    def _make_tooth(self, gear: str) -> Tooth:
        z = self.pair.z1 if gear == "pinion" else self.pair.z2
        geometry = Tooth(
            z,
            self.pair.module,
            math.radians(self.pair.pressure_angle),
            self.pair.face_width,
            self.addendum,
            self.dedendum,
            None,
            self.root,
        )
        if self.bore_ratio is not None:
            bore = self.bore_ratio * geometry.start[2]
        elif self.bore_diameter is None:
            bore = 0.5 * geometry.root_radius
        else:
            bore = 0.5 * _bores(self.bore_diameter)[0 if gear == "pinion" else 1]
            if bore >= geometry.root_radius:
                raise ValueError(
                    f"bore_diameter: expected the {gear}'s bore below its root diameter "
                    f"{2.0 * geometry.root_radius:.6g} m, got {2.0 * bore:.6g} m"
                )
        return Tooth(
            z,
            geometry.module,
            geometry.pressure_angle,
            geometry.face_width,
            self.addendum,
            self.dedendum,
            bore,
            self.root,
        )

    @functools.cached_property
    def _path_lengths(self) -> tuple[float, float, float]:
        p, w = self.tooth("pinion"), self.tooth("wheel")
        along = (p.pitch_radius + w.pitch_radius) * math.sin(p.pressure_angle)
        l_end = math.sqrt(p.tip_radius**2 - p.base_radius**2)
        l_start = along - math.sqrt(w.tip_radius**2 - w.base_radius**2)
        return l_start, l_end - l_start, along

    def _path(self) -> tuple[float, float, float]:
        """(l_A, path length, C sin alpha0): start of contact on the pinion's line of action and
        the path's length, m."""
        return self._path_lengths

    @property
    def base_pitch(self) -> float:
        """p_b = 2 pi r_b1 / z1, m."""
        p = self.tooth("pinion")
        return 2.0 * math.pi * p.base_radius / p.z

    @property
    def contact_ratio(self) -> float:
        """Path of contact over the base pitch."""
        return self._path()[1] / self.base_pitch

    def positions(self) -> np.ndarray:
        """The tabulated contact positions s, mesh periods from entry into contact."""
        return np.linspace(0.0, self.contact_ratio, self.samples)

    def rolls(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Roll distances (m) on pinion and wheel of the contact at positions s."""
        l_start, _, along = self._path()
        l1 = l_start + np.asarray(s, dtype=float) * self.base_pitch
        return l1, along - l1

    # Stiffness of one tooth and one pair -----------------------------------------------------

    def components(self, gear: str, s: np.ndarray, defects: Sequence[object] = ()) -> dict[str, np.ndarray]:
        """Compliances (m/N) of one tooth of ``gear`` at contact positions s: ``bending``,
        ``shear``, ``axial``, ``fillet`` (zero when switched off) and ``crack`` (what its cracks
        add with ``crack_model="fracture"``, else zero), with the tooth's geometric defects
        applied."""
        tooth = self.tooth(gear)
        roll = self.rolls(s)[0 if gear == "pinion" else 1]
        fracture = self.crack_model == "fracture"
        weakening = [d for d in defects if isinstance(d, ToothSpall) or (isinstance(d, ToothCrack) and not fracture)]
        sections = [d.section(tooth) for d in weakening]
        section = None
        if sections:

            def section(x: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
                # Several defects on one tooth: the weakest section of them at each x.
                parts = [f(x, h) for f in sections]
                return np.min([a for a, _ in parts], axis=0), np.min([i for _, i in parts], axis=0)

        breaks = [x for d in weakening for x in d.breaks(tooth)]
        bending, shear, axial = beam_compliances(tooth, roll, self.young_modulus, self.poisson, section, breaks)
        fillet = fillet_compliance(tooth, roll, self.young_modulus) if self.fillet_foundation else np.zeros_like(roll)
        crack = np.zeros_like(roll)
        if fracture:
            contact = tooth.contact(roll)
            for d in defects:
                if isinstance(d, ToothCrack):
                    crack = crack + d.compliance(tooth, *contact, self.young_modulus)
        return dict(bending=bending, shear=shear, axial=axial, fillet=fillet, crack=crack)

    def _lost_width(self, gear: str, s: np.ndarray, defects: Sequence[object]) -> np.ndarray:
        tooth = self.tooth(gear)
        roll = self.rolls(s)[0 if gear == "pinion" else 1]
        lost = np.zeros_like(roll)
        for d in defects:
            if isinstance(d, ToothSpall):
                lost = np.maximum(lost, np.where(d.covers(tooth, roll), d.width, 0.0))
        return lost

    def pair_curve(
        self,
        s: Optional[np.ndarray] = None,
        pinion_defects: Sequence[object] = (),
        wheel_defects: Sequence[object] = (),
    ) -> np.ndarray:
        """Stiffness of one tooth pair (N/m) at contact positions s (default: the tabulated
        ones), with the geometric defects of its two teeth."""
        s = self.positions() if s is None else np.asarray(s, dtype=float)
        if any(isinstance(d, MissingTooth) for d in (*pinion_defects, *wheel_defects)):
            return np.zeros_like(s)
        compliance = sum(
            sum(self.components(g, s, d).values()) for g, d in (("pinion", pinion_defects), ("wheel", wheel_defects))
        )
        if self.hertz:
            width = (
                self.pair.face_width
                - self._lost_width("pinion", s, pinion_defects)
                - self._lost_width("wheel", s, wheel_defects)
            )
            contact = np.where(
                width > 0.0,
                1.0 / hertz_stiffness(self.young_modulus, self.poisson, 1.0) / np.maximum(width, 1e-300),
                np.inf,
            )
            compliance = compliance + contact
        return np.where(np.isfinite(compliance), 1.0 / compliance, 0.0)

    # The mesh ----------------------------------------------------------------------------------

    def cycle(
        self, points: int = 1000, defects: Iterable[object] = (), cycles: int = 1
    ) -> tuple[np.ndarray, np.ndarray]:
        """The mesh stiffness over ``cycles`` mesh cycles from the entry of pair 0, with the
        defects applied, without building a simulation.

        Parameters
        ----------
        points : int
            Positions per mesh cycle (>= 2), evenly spaced, the cycle's end left out.
        defects : iterable
            As for :meth:`timeline`: ToothCrack, ToothSpall, MissingTooth (the tooth itself
            changes) and LocalizedDefect, DistributedDefect (its pairs are scaled).
        cycles : int
            Mesh cycles (>= 1). Pair n joins pinion tooth n mod z1 and wheel tooth n mod z2, so a
            pinion defect repeats every z1 cycles (one pinion revolution) and the whole pattern
            every lcm(z1, z2).

        Returns
        -------
        tau : ndarray
            Mesh periods from pair 0's entry into contact, ``cycles * points`` values in
            [0, cycles); in cycle n two pairs are in contact for n <= tau < n + eps - 1.
        k : ndarray
            Mesh stiffness, N/m, by the quadrature itself at each position (not the tabulated
            curve the integrator interpolates): ``k.mean()`` is the mean over those cycles and
            ``k.reshape(cycles, points).mean(axis=1)`` the mean of each.

        Examples
        --------
        >>> import gearcore
        >>> model = gearcore.PotentialEnergyStiffness(gearcore.GearPair())
        >>> tooth = model.tooth("pinion")
        >>> crack = gearcore.ToothCrack.of_thickness(0.3, "pinion", 3, tooth_geometry=tooth)
        >>> tau, k = model.cycle(200, [crack], cycles=22)
        >>> per_cycle = k.reshape(22, 200).mean(axis=1)
        >>> np.round(per_cycle[2:6] / per_cycle[0], 3)  # tooth 3's pair enters in cycle 3, leaves in 4
        array([1.   , 0.934, 0.911, 1.   ])
        """
        points = _validate.integer("points", points, 2)
        cycles = _validate.integer("cycles", cycles, 1)
        tau = np.linspace(0.0, 1.0, points, endpoint=False)
        eps = self.contact_ratio
        classes, keys = self._tooth_classes(tuple(defects))
        # Pair n, in contact during cycles n and n + 1: its tooth classes and severity factor.
        n = np.arange(-1, cycles)
        z1, z2 = self.pair.z1, self.pair.z2
        kinds = list(zip(np.asarray(classes["pinion"])[n % z1], np.asarray(classes["wheel"])[n % z2]))
        curves: dict[tuple[int, int], tuple[np.ndarray, np.ndarray]] = {}
        for kind in dict.fromkeys(kinds):
            (d_p, f_p), (d_w, f_w) = keys["pinion"][kind[0]], keys["wheel"][kind[1]]
            first = self.pair_curve(tau, d_p, d_w)
            second = self.pair_curve(np.minimum(tau + 1.0, eps), d_p, d_w)
            curves[kind] = (f_p * f_w * first, f_p * f_w * np.where(tau < eps - 1.0, second, 0.0))
        k = np.array([curves[kinds[i + 1]][0] + curves[kinds[i]][1] for i in range(cycles)])
        return (np.arange(cycles)[:, None] + tau).ravel(), k.ravel()

    def _cycle_of_mesh(self) -> np.ndarray:
        """The healthy mesh stiffness at 4000 positions over a cycle as the integrator follows
        it (the tabulated curve, interpolated), N/m."""
        return _healthy_cycle(self)

    @property
    def mean(self) -> float:
        """Mean healthy mesh stiffness over a cycle, N/m (of the tabulated mesh)."""
        return float(np.mean(self._cycle_of_mesh()))

    @property
    def k_max(self) -> float:
        """Largest healthy mesh stiffness (double contact), N/m (of the tabulated mesh)."""
        return float(np.max(self._cycle_of_mesh()))

    @property
    def k_min(self) -> float:
        """Smallest healthy mesh stiffness (single contact), N/m (of the tabulated mesh)."""
        return float(np.min(self._cycle_of_mesh()))

    def timeline(
        self,
        pair: GearPair,
        speed_rpm: float,
        defects: Iterable[object] = (),
        speed_profile: Optional[Mapping[str, Any]] = None,
    ) -> _gearcore.TabulatedMesh:
        """The stiffness over time for a pinion speed in rpm, with the defects applied: the
        geometric ones change their tooth's curve, the severity ones scale it. The mesh is kept
        for the next call with the same values (it keeps the stride tables its runs build, so a
        repeated simulation does not build them again). At a speed that varies,
        ``speed_profile`` holds the mesh's ``ramp`` or ``phase`` keyword
        (gearcore.dynamics.speed_profile); such a mesh is built each time (its runs build no
        stride tables)."""
        defects = tuple(defects)
        if speed_profile:
            return self._timeline(pair, speed_rpm, defects, speed_profile)
        try:
            hash((self, pair, defects))
        except TypeError:  # a defect that is not a frozen value: built each time
            return self._timeline(pair, speed_rpm, defects)
        return _kept_timeline(self, pair, float(speed_rpm), defects)

    def _tooth_classes(self, defects: tuple) -> tuple[dict[str, list[int]], dict[str, list[tuple[tuple, float]]]]:
        """Each tooth's class (teeth with equal defects share one) and each class's geometric
        defects and severity factor, per gear."""
        pair = self.pair
        per_tooth: dict[str, list[list[object]]] = {
            "pinion": [[] for _ in range(pair.z1)],
            "wheel": [[] for _ in range(pair.z2)],
        }
        factors = {"pinion": np.ones(pair.z1), "wheel": np.ones(pair.z2)}
        for d in defects:
            if isinstance(d, (LocalizedDefect, DistributedDefect)):
                factors[d.gear] = factors[d.gear] * d.factors(pair)
            elif isinstance(d, GEOMETRIC):
                z = pair.z1 if d.gear == "pinion" else pair.z2
                if d.tooth >= z:
                    raise ValueError(f"tooth: expected an index in [0, {z - 1}] for the {d.gear}, got {d.tooth}")
                per_tooth[d.gear][d.tooth].append(d)
            else:
                raise TypeError(
                    "defects: expected LocalizedDefect, DistributedDefect, ToothCrack, ToothSpall or "
                    f"MissingTooth items, got {type(d).__name__}"
                )
        classes: dict[str, list[int]] = {}
        keys: dict[str, list[tuple[tuple, float]]] = {}
        for gear in ("pinion", "wheel"):
            seen: dict[tuple, int] = {}
            classes[gear] = [
                seen.setdefault((tuple(map(repr, ds)), float(f)), len(seen))
                for ds, f in zip(per_tooth[gear], factors[gear])
            ]
            first = {c: i for i, c in reversed(list(enumerate(classes[gear])))}
            keys[gear] = [(tuple(per_tooth[gear][first[c]]), float(factors[gear][first[c]])) for c in range(len(seen))]
        return classes, keys

    def _timeline(
        self,
        pair: GearPair,
        speed_rpm: float,
        defects: Iterable[object],
        speed_profile: Optional[Mapping[str, Any]] = None,
    ) -> _gearcore.TabulatedMesh:
        if pair != self.pair:
            raise ValueError(
                "pair: expected the GearPair this PotentialEnergyStiffness was built for "
                "(pass the same pair to simulate)"
            )
        period = 1.0 / pair.mesh_frequency(speed_rpm)
        classes, keys = self._tooth_classes(tuple(defects))
        curves = np.array(
            [
                f_p * f_w * _kept_pair_curve(self, tuple(d_p), tuple(d_w))
                for d_p, f_p in keys["pinion"]
                for d_w, f_w in keys["wheel"]
            ]
        )
        return _gearcore.TabulatedMesh(
            self.contact_ratio,
            period,
            np.ascontiguousarray(curves),
            classes["pinion"],
            classes["wheel"],
            **(speed_profile or {}),
        )


def _bores(value: object) -> tuple[float, float]:
    """bore_diameter as (pinion, wheel) in m: one positive number for both, or two."""
    if isinstance(value, (tuple, list, np.ndarray)):
        if len(value) != 2:
            raise ValueError(f"bore_diameter: expected one value or two (pinion, wheel), got {len(value)}")
        return (
            _validate.positive("bore_diameter", value[0]),
            _validate.positive("bore_diameter", value[1]),
        )
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        bore = _validate.positive("bore_diameter", value)
        return bore, bore
    raise TypeError(f"bore_diameter: expected a number or a pair of numbers (m), got {type(value).__name__}")


@functools.lru_cache(maxsize=16)
def _kept_timeline(
    model: PotentialEnergyStiffness, pair: GearPair, speed_rpm: float, defects: tuple
) -> _gearcore.TabulatedMesh:
    return model._timeline(pair, speed_rpm, defects)


@functools.lru_cache(maxsize=64)
def _pair_curve(model: PotentialEnergyStiffness, pinion_defects: tuple, wheel_defects: tuple) -> np.ndarray:
    """The tabulated pair curve of a model and its two teeth's geometric defects, computed once
    (models and defects are frozen values) and kept read-only."""
    curve = model.pair_curve(None, pinion_defects, wheel_defects)
    curve.setflags(write=False)
    return curve


def _kept_pair_curve(model: PotentialEnergyStiffness, pinion_defects: tuple, wheel_defects: tuple) -> np.ndarray:
    try:
        hash((model, pinion_defects, wheel_defects))
    except TypeError:  # a defect of a user's own class that is not a frozen value
        return model.pair_curve(None, pinion_defects, wheel_defects)
    return _pair_curve(model, pinion_defects, wheel_defects)


@functools.lru_cache(maxsize=64)
def _healthy_cycle(model: PotentialEnergyStiffness) -> np.ndarray:
    mesh = _gearcore.TabulatedMesh(model.contact_ratio, 1.0, _pair_curve(model, (), ())[None, :], [0], [0])
    k = mesh.stiffness_at(np.linspace(0.0, 1.0, 4000, endpoint=False))
    k.setflags(write=False)
    return k
