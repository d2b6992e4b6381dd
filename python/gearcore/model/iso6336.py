"""Tooth stiffness of a spur pair by ISO 6336-1 (method B): the single stiffness c' and the mesh
stiffness c_gamma_alpha.

The standard fits the theoretical single stiffness of a pair of solid steel spur gears with
the basic rack of ISO 53 by a polynomial in the tooth counts z_1, z_2 and the profile-shift
coefficients x_1, x_2 (for spur gears the virtual tooth counts are the tooth counts):

    q' = C1 + C2/z1 + C3/z2 + C4 x1 + C5 x1/z1 + C6 x2 + C7 x2/z2 + C8 x1^2 + C9 x2^2   mm um/N
    c'_th = 1 / q'                                                                     N/(mm um)

with C1..C9 = 0.04723, 0.15551, 0.25791, -0.00635, -0.11654, -0.00193, -0.24188, 0.00529,
0.00182. The single stiffness (one pair in contact, per unit face width, at the pitch point)
corrects it by factors:

    c' = c'_th C_M C_R C_B cos(beta) (E / E_st) [ (F_t K_A / b) / (100 N/mm) ]^(1/4 if below 1)

* C_M = 0.8, the ratio of measured to theoretical stiffness of solid gears;
* C_R, the gear blank: 1 for solid discs; for a rim of thickness s_R on a web of thickness b_s,
  C_R = 1 + ln(b_s / b) / (5 exp(s_R / (5 m))), with b_s / b held in [0.2, 1.2] and s_R / m
  at least 1 as the standard prescribes;
* C_B, the basic rack: [1 + 0.5 (1.2 - h_fP / m)] [1 - 0.02 (20 deg - alpha_P)], the mean of
  the two gears' when their racks differ (h_fP the rack's dedendum, alpha_P its pressure angle);
* E / E_st, a material other than steel: E_st = 206 GPa, E = 2 E1 E2 / (E1 + E2) for two
  materials;
* the load term: below a specific load F_t K_A / b of 100 N/mm the contact is not fully
  established and c' falls as the fourth root of the load.

The mesh stiffness, the mean over a mesh cycle of all the pairs in contact, is

    c_gamma_alpha = c' (0.75 eps_alpha + 0.25)

(eps_alpha the transverse contact ratio; the standard notes it about 10 % high for
eps_alpha < 1.2). Both are per unit face width in N/(mm um); times the face width b they are
stiffnesses in N/m (1 N/(mm um) = 1e9 N/m^2).
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from typing import Optional, Union

from .. import _validate
from .gear import GearPair

#: ISO 6336-1, the coefficients C1..C9 of the q' polynomial (mm um / N).
Q_COEFFICIENTS = (0.04723, 0.15551, 0.25791, -0.00635, -0.11654, -0.00193, -0.24188, 0.00529, 0.00182)

#: ISO 6336-1's theoretical correction factor C_M (measured over computed stiffness).
C_M = 0.8

#: The Young's modulus of steel the standard's stiffness refers to, Pa.
E_STEEL = 2.06e11

#: 1 N/(mm um) in N/m^2: the standard's unit of stiffness per face width.
N_PER_MM_UM = 1e9


@dataclass(frozen=True)
class ISO6336Stiffness:
    """The stiffnesses of ISO 6336-1 method B and the factors that make them (module notes).

    Attributes
    ----------
    c_prime : float
        Single stiffness c' times the face width, N/m: the stiffness of one pair in contact.
    c_gamma_alpha : float
        Mesh stiffness c_gamma_alpha times the face width, N/m: the mean over a mesh cycle.
    c_prime_per_width, c_gamma_alpha_per_width : float
        The same per unit face width in the standard's unit, N/(mm um).
    c_th : float
        Theoretical single stiffness c'_th = 1 / q', N/(mm um).
    q_prime : float
        Minimum flexibility of the pair q', mm um / N.
    c_m, c_r, c_b : float
        The factors C_M, C_R and C_B.
    material_factor : float
        E / E_st.
    load_factor : float
        ((F_t K_A / b) / 100 N/mm)^(1/4) below 100 N/mm, else 1.
    contact_ratio : float
        The transverse contact ratio eps_alpha used.
    face_width : float
        b, m.
    """

    c_prime: float
    c_gamma_alpha: float
    c_prime_per_width: float
    c_gamma_alpha_per_width: float
    c_th: float
    q_prime: float
    c_m: float
    c_r: float
    c_b: float
    material_factor: float
    load_factor: float
    contact_ratio: float
    face_width: float


def _pair_of(name: str, value: object, check=_validate.positive) -> tuple[float, float]:
    if isinstance(value, (tuple, list)):
        if len(value) != 2:
            raise ValueError(f"{name}: expected one value or two (pinion, wheel), got {len(value)}")
        return check(name, value[0]), check(name, value[1])
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        one = check(name, value)
        return one, one
    raise TypeError(f"{name}: expected a number or a pair of numbers, got {type(value).__name__}")


def rim_factor(web_ratio: Optional[float], rim_thickness: Optional[float], module: float) -> float:
    """C_R of ISO 6336-1: 1 for a solid disc (``web_ratio`` None), else
    1 + ln(b_s / b) / (5 exp(s_R / (5 m))), b_s / b held in [0.2, 1.2] and s_R / m >= 1."""
    if web_ratio is None:
        return 1.0
    ratio = min(max(web_ratio, 0.2), 1.2)
    rim = max(rim_thickness / module, 1.0) if rim_thickness is not None else 1.0
    return 1.0 + math.log(ratio) / (5.0 * math.exp(rim / 5.0))


def rack_factor(dedendum: float, pressure_angle: float) -> float:
    """C_B of ISO 6336-1 for one basic rack: dedendum h_fP / m, pressure angle in degrees."""
    return (1.0 + 0.5 * (1.2 - dedendum)) * (1.0 - 0.02 * (20.0 - pressure_angle))


def iso6336_stiffness(
    pair: GearPair,
    *,
    x1: float = 0.0,
    x2: float = 0.0,
    dedendum: Union[float, tuple[float, float]] = 1.25,
    web_ratio: Optional[float] = None,
    rim_thickness: Optional[float] = None,
    young_modulus: Union[float, tuple[float, float]] = E_STEEL,
    load_per_width: Optional[float] = None,
    contact_ratio: Optional[float] = None,
) -> ISO6336Stiffness:
    """Single and mesh stiffness of a spur pair by ISO 6336-1 method B (module notes).

    Parameters
    ----------
    pair : GearPair
        Tooth counts, module, pressure angle (that of the basic rack) and face width.
    x1, x2 : float
        Profile-shift coefficients of pinion and wheel. The standard's polynomial is meant for
        -0.5 <= x1 + x2 <= 2 (a UserWarning names ``x1`` outside). The contact ratio does not
        follow them: give ``contact_ratio`` for shifted gears.
    dedendum : float or (float, float)
        Dedendum of the basic rack h_fP / m, of both gears or of each (default 1.25, ISO 53).
    web_ratio : float, optional
        b_s / b, the web's thickness over the face width, for a rim on a web; None (default) is a
        solid disc (C_R = 1). Held in [0.2, 1.2] as the standard prescribes.
    rim_thickness : float, optional
        s_R, the rim's thickness under the root, m (with ``web_ratio``; at least one module is
        used, as the standard prescribes).
    young_modulus : float or (float, float)
        E of both gears or of each, Pa (default 206 GPa, the steel the standard refers to).
    load_per_width : float, optional
        F_t K_A / b, N/m; below 1e5 N/m (100 N/mm) the stiffness falls as its fourth root.
        Default: at least 100 N/mm.
    contact_ratio : float, optional
        eps_alpha; default :attr:`GearPair.contact_ratio` (standard full-depth teeth).

    Returns
    -------
    ISO6336Stiffness
        c' and c_gamma_alpha in N/m and per face width, and the factors.

    Examples
    --------
    >>> import gearcore
    >>> iso = gearcore.iso6336_stiffness(gearcore.GearPair())
    >>> round(iso.c_prime_per_width, 2), round(iso.c_b, 3), f"{iso.c_gamma_alpha:.3e}"
    (12.97, 0.975, '3.869e+08')
    """
    if not isinstance(pair, GearPair):
        raise TypeError(f"pair: expected a GearPair, got {type(pair).__name__}")
    x1 = _validate.real("x1", x1)
    x2 = _validate.real("x2", x2)
    if not -0.5 <= x1 + x2 <= 2.0:
        _validate.warn(f"x1: x1 + x2 = {x1 + x2:.3g} is outside [-0.5, 2], where ISO 6336-1's q' polynomial applies")
    rack = _pair_of("dedendum", dedendum)
    e1, e2 = _pair_of("young_modulus", young_modulus)
    if web_ratio is not None:
        web_ratio = _validate.positive("web_ratio", web_ratio)
    if rim_thickness is not None:
        rim_thickness = _validate.positive("rim_thickness", rim_thickness)
        if web_ratio is None:
            raise ValueError("rim_thickness: expected it with web_ratio (a rim on a web); a solid disc has neither")
    eps = pair.contact_ratio if contact_ratio is None else _validate.positive("contact_ratio", contact_ratio)
    if eps < 1.0:
        raise ValueError(f"contact_ratio: expected at least 1 (a continuous mesh), got {eps}")

    c = Q_COEFFICIENTS
    z1, z2 = pair.z1, pair.z2
    q = c[0] + c[1] / z1 + c[2] / z2 + c[3] * x1 + c[4] * x1 / z1 + c[5] * x2 + c[6] * x2 / z2 + c[7] * x1**2
    q += c[8] * x2**2
    c_th = 1.0 / q
    module = pair.module
    c_r = rim_factor(web_ratio, rim_thickness, module)
    c_b = 0.5 * (rack_factor(rack[0], pair.pressure_angle) + rack_factor(rack[1], pair.pressure_angle))
    material = 2.0 * e1 * e2 / (e1 + e2) / E_STEEL
    load = 1.0
    if load_per_width is not None:
        specific = _validate.positive("load_per_width", load_per_width) / 1e5
        load = specific**0.25 if specific < 1.0 else 1.0
    single = c_th * C_M * c_r * c_b * material * load
    mesh = single * (0.75 * eps + 0.25)
    width = pair.face_width * N_PER_MM_UM
    return ISO6336Stiffness(
        c_prime=single * width,
        c_gamma_alpha=mesh * width,
        c_prime_per_width=single,
        c_gamma_alpha_per_width=mesh,
        c_th=c_th,
        q_prime=q,
        c_m=C_M,
        c_r=c_r,
        c_b=c_b,
        material_factor=material,
        load_factor=load,
        contact_ratio=eps,
        face_width=pair.face_width,
    )
