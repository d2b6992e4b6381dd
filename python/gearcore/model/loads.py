"""Load torques for :func:`gearcore.simulate`: the fluctuating torque of a receiving machine.

The paper's test rig (section 5) drives a six-cylinder fuel-injection pump from the wheel
shaft. Each cylinder's stroke loads the shaft once per wheel turn, so the load fluctuates at

    f_i = cylinders * f2            (6 f2 = 27.5 Hz at 550 rpm for the 22/44 pair)

and the measured cepstrum is dominated by 1/f_i = 0.036 s. The pinion torque modelled here is

    T1(t) = T_mean * (1 + sum_h a_h sin(2 pi h f_i t)),   h = 1 .. len(amplitudes)

a mean torque with a few harmonics of the pump frequency; it is a callable of time, which is
the form ``simulate(torque=...)`` accepts.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import _validate
from .gear import GearPair


@dataclass(frozen=True)
class PumpTorque:
    """Pinion torque with a fluctuation at harmonics of the injection-pump frequency.

    Parameters
    ----------
    mean : float
        Mean pinion torque, N m (> 0).
    amplitudes : sequence of float
        Relative amplitudes a_h of the harmonics h = 1, 2, ... of f_i; their sum must stay
        below 1 so that the torque never reverses (the model has no contact loss).
    frequency : float
        The pump frequency f_i, Hz (see :meth:`for_pair`).

    Examples
    --------
    >>> load = PumpTorque.for_pair(GearPair(), 550.0, mean=20.0, amplitudes=(0.1,))
    >>> round(load.frequency, 3), float(load(np.array([0.0]))[0])
    (27.5, 20.0)
    """

    mean: float = 20.0
    amplitudes: Sequence[float] = (0.1,)
    frequency: float = 27.5

    def __post_init__(self) -> None:
        mean = _validate.positive("mean", self.mean)
        amplitudes = tuple(
            float(a) for a in np.atleast_1d(_validate.float_array("amplitudes", self.amplitudes, (0, 1)))
        )
        if any(a < 0.0 for a in amplitudes):
            raise ValueError(f"amplitudes: expected non-negative relative amplitudes, got {amplitudes}")
        if sum(amplitudes) >= 1.0:
            raise ValueError(
                f"amplitudes: expected a sum below 1 (the torque must stay positive), got {sum(amplitudes)}"
            )
        object.__setattr__(self, "mean", mean)
        object.__setattr__(self, "amplitudes", amplitudes)
        object.__setattr__(self, "frequency", _validate.positive("frequency", self.frequency))

    @classmethod
    def for_pair(
        cls,
        pair: GearPair,
        speed_rpm: float,
        mean: float = 20.0,
        amplitudes: Sequence[float] = (0.1,),
        cylinders: int = 6,
    ) -> PumpTorque:
        """The pump on the wheel shaft of ``pair``: f_i = ``cylinders`` * f2 at the pinion
        speed ``speed_rpm`` (rpm)."""
        if not isinstance(pair, GearPair):
            raise TypeError(f"pair: expected a GearPair, got {type(pair).__name__}")
        cylinders = _validate.integer("cylinders", cylinders, 1)
        _, f2 = pair.shaft_frequencies(speed_rpm)
        return cls(mean=mean, amplitudes=amplitudes, frequency=cylinders * f2)

    def __call__(self, t: Any) -> np.ndarray:
        """Torque at times ``t`` (s), N m."""
        t = np.asarray(t, dtype=np.float64)
        fluctuation = np.zeros_like(t)
        for h, a in enumerate(self.amplitudes, start=1):
            fluctuation += a * np.sin(2.0 * math.pi * h * self.frequency * t)
        return self.mean * (1.0 + fluctuation)
