"""The periodic steady state of the elastic mode, found directly instead of by integrating
through the start-up transient (issue 8).

In steady running the response is periodic with the period P of the stiffness pattern: the
mesh period T_e for a healthy or uniformly worn pair, Z1 T_e (1/f1) with a pinion defect,
Z2 T_e with a wheel defect, the hunting-tooth period lcm(Z1, Z2) T_e with both. Over each
constant-stiffness segment the exact solution is an affine map of (q, q'); composed over P
they give x(P) = Phi x(0) + b, and the periodic response starts from the fixed point
x* = (I - Phi)^-1 b. The eigenvalues of Phi are the Floquet multipliers: a transient shrinks
by their largest modulus, the spectral radius, every period.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from .. import _gearcore, _validate
from .run import damping_coefficients
from ..model.defects import Defect
from ..model.gear import GearPair
from ..model.stiffness import RectangularStiffness


@dataclass(frozen=True)
class SteadyState:
    """The periodic response's state at t = 0.

    Attributes
    ----------
    q : float
        Transmission error, m.
    velocity : float
        Its rate, m/s.
    period : float
        Period P of the stiffness pattern, s.
    multipliers : ndarray of complex
        Floquet multipliers of one period.
    spectral_radius : float
        Their largest modulus: a transient is multiplied by at most this every period.
    """

    q: float
    velocity: float
    period: float
    multipliers: np.ndarray = field(repr=False)
    spectral_radius: float


def steady_state(
    pair: GearPair = GearPair(),
    stiffness: RectangularStiffness = RectangularStiffness(),
    defects: Sequence[Defect] = (),
    speed_rpm: float = 550.0,
    torque: float = 20.0,
    damping_ratio: float = 0.05,
    damping: str = "proportional",
) -> SteadyState:
    """The periodic steady state of the elastic mode under a constant pinion torque.

    Parameters are those of :func:`gearcore.simulate` (the torque in N m, constant).
    ``simulate(..., start="periodic")`` starts a run from it.

    Raises
    ------
    gearcore.SolverError
        Without damping, or where the system is parametrically unstable (a multiplier of
        modulus >= 1): there is then no attracting periodic state.

    Examples
    --------
    >>> from gearcore import LocalizedDefect
    >>> state = steady_state(defects=[LocalizedDefect("pinion", 0, 0.3)])
    >>> round(state.period * 550 / 60, 6)  # one pinion revolution
    1.0
    >>> state.spectral_radius < 1e-10
    True
    """
    if not isinstance(stiffness, RectangularStiffness):
        raise TypeError(f"stiffness: expected RectangularStiffness, got {type(stiffness).__name__}")
    if not isinstance(pair, GearPair):
        raise TypeError(f"pair: expected a GearPair, got {type(pair).__name__}")
    torque = _validate.positive("torque", torque)
    zeta = _validate.non_negative("damping_ratio", damping_ratio)
    _validate.choice("damping", damping, ("proportional", "constant"))
    timeline = stiffness.timeline(pair, _validate.positive("speed_rpm", speed_rpm), defects)
    c_constant, c_proportional = damping_coefficients(pair, stiffness, zeta, damping)
    q, v, multipliers, radius = _gearcore.periodic_state(
        timeline, pair.equivalent_mass, c_constant, c_proportional, torque / pair.base_radius1)
    period = timeline.segment_start(timeline.period_segments())
    return SteadyState(q=q, velocity=v, period=period, multipliers=multipliers, spectral_radius=radius)
