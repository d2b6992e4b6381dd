"""The response of a simulated gear pair: :class:`SimulationResult`, for a whole record or for
one chunk of a streamed run (:func:`gearcore.simulate_chunks`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Optional

import numpy as np

from ..model.gear import GearPair
from ..model.stiffness import Stiffness
from ..signal.averaging import WelchSpectrum


@dataclass(frozen=True)
class SimulationResult:
    """Response of the gear pair at the output samples.

    Attributes
    ----------
    t : ndarray
        Sample times, s (the first is the discarded start-up time, or the chunk's start).
    q : ndarray
        Dynamic transmission error (mesh deflection) q = r1 theta1 + r2 theta2, m.
    velocity, acceleration : ndarray
        dq/dt in m/s and d2q/dt2 in m/s^2.
    stiffness : ndarray
        Mesh stiffness k at the sample times, N/m (at a breakpoint: the level that starts there).
    mesh_force : ndarray
        Dynamic mesh force k q + c q', N.
    theta1, theta2, omega1, omega2 : ndarray or None
        Angles (rad) and angular rates (rad/s) of pinion and wheel, for ``model="torsional"``.
    fs : float
        Output sampling rate, Hz (the integration grid's rate divided by ``decimate``).
    static_deflection : float
        F / k_m, m: the scale of q.
    substeps : int
        Internal steps per sample of the integration grid (fs * decimate).
    method, start : str
        How the steps were taken ("newmark" or "exact") and where the run started ("static"
        or "periodic").
    decimate, antialias : int, bool
        Output decimation and whether the anti-aliasing filter was applied.
    noise : dict
        Standard deviation of the added measurement noise per quantity (its unit).
    seed : int or None
        Seed of the noise (None without noise).
    spectrum : WelchSpectrum or None
        Welch spectrum and cepstrum accumulated during the run, when asked for.
    """

    t: np.ndarray
    q: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    stiffness: np.ndarray
    mesh_force: np.ndarray
    fs: float
    static_deflection: float
    pair: GearPair
    stiffness_model: Stiffness
    defects: tuple
    speed_rpm: float
    torque: Any
    damping_ratio: float
    damping: str
    model: str
    substeps: int
    discard: float
    theta1: Optional[np.ndarray] = field(default=None, repr=False)
    theta2: Optional[np.ndarray] = field(default=None, repr=False)
    omega1: Optional[np.ndarray] = field(default=None, repr=False)
    omega2: Optional[np.ndarray] = field(default=None, repr=False)
    decimate: int = 1
    antialias: bool = False
    noise: dict = field(default_factory=dict)
    seed: Optional[int] = None
    spectrum: Optional[WelchSpectrum] = field(default=None, repr=False)
    method: str = "newmark"
    start: str = "static"

    @property
    def mesh_frequency(self) -> float:
        """f_e, Hz."""
        return self.pair.mesh_frequency(self.speed_rpm)
