"""Simulation of the gear pair under load: the paper's elastic mode (eq. 13) or its two-DOF
torsional model (eq. 7), integrated by Newmark in the Rust core.

Elastic mode, for the transmission error q = r1 theta1 + r2 theta2 (m):

    m_e q'' + c(t) q' + k(t) q = F,    F = T1 / r1,

with T1 the pinion torque and the wheel's load torque balancing it (T2 = T1 r2 / r1), so that
the rigid-body mode is not forced. Torsional model: M theta'' + c(t) d d^T theta' +
k(t) d d^T theta = (T1, T2) with M = diag(J1, J2) and d = (r1, r2).

Damping (MODEL.md section 3), with ratio zeta and the mean stiffness k_m:
``"proportional"``: c(t) = mu k(t), mu = 2 zeta sqrt(m_e / k_m);
``"constant"``: c = 2 zeta sqrt(k_m m_e).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Optional, Sequence, Union

import numpy as np

from . import _gearcore, _validate
from .defects import Defect, DistributedDefect, LocalizedDefect, tooth_factors
from .gear import GearPair
from .stiffness import FourierStiffness, RectangularStiffness, Stiffness

Torque = Union[float, Callable[[np.ndarray], np.ndarray]]

#: Internal steps per period of the fastest local natural frequency, the default accuracy.
STEPS_PER_NATURAL_PERIOD = 1000
#: Time constants of the slowest decay dropped from the start by default.
DISCARDED_TIME_CONSTANTS = 20.0


@dataclass(frozen=True)
class SimulationResult:
    """Response of the gear pair at the output samples.

    Attributes
    ----------
    t : ndarray
        Sample times, s (the first is the discarded start-up time).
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
        Output sampling rate, Hz.
    static_deflection : float
        F / k_m, m: the scale of q.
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
    torque: Torque
    damping_ratio: float
    damping: str
    model: str
    substeps: int
    discard: float
    theta1: Optional[np.ndarray] = field(default=None, repr=False)
    theta2: Optional[np.ndarray] = field(default=None, repr=False)
    omega1: Optional[np.ndarray] = field(default=None, repr=False)
    omega2: Optional[np.ndarray] = field(default=None, repr=False)

    @property
    def mesh_frequency(self) -> float:
        """f_e, Hz."""
        return self.pair.mesh_frequency(self.speed_rpm)


def default_substeps(pair: GearPair, stiffness: Stiffness, fs: float) -> int:
    """Internal steps per output sample so that the fastest local natural frequency,
    sqrt(k_max / m_e) / 2 pi, gets :data:`STEPS_PER_NATURAL_PERIOD` steps per period."""
    f_max = math.sqrt(stiffness.k_max / pair.equivalent_mass) / (2.0 * math.pi)
    return max(1, math.ceil(STEPS_PER_NATURAL_PERIOD * f_max / fs))


def simulate(
    pair: GearPair = GearPair(),
    stiffness: Stiffness = RectangularStiffness(),
    defects: Sequence[Defect] = (),
    speed_rpm: float = 550.0,
    torque: Torque = 20.0,
    damping_ratio: float = 0.05,
    damping: str = "proportional",
    duration: float = 2.0,
    fs: float = 20_000.0,
    substeps: Optional[int] = None,
    model: str = "elastic",
    discard: Optional[float] = None,
    gamma: float = 0.5,
    beta: float = 0.25,
    threads: int = 1,
) -> SimulationResult:
    """Simulate the gear pair in steady running and return its response.

    Parameters
    ----------
    pair : GearPair
        Geometry and inertias (default: the paper's 22/44 teeth, module 2 mm).
    stiffness : RectangularStiffness or FourierStiffness
        Mesh stiffness model (default: the paper's 6e7 / 3e7 N/m, eps = 1.66).
    defects : sequence of LocalizedDefect or DistributedDefect
        Tooth defects (rectangular stiffness only).
    speed_rpm : float
        Pinion speed N1, rpm.
    torque : float or callable
        Pinion torque T1, N m, or a function of time t (s, array) returning it; a function is
        sampled at ``fs`` and interpolated linearly between samples.
    damping_ratio : float
        Damping ratio zeta of the elastic mode at the mean stiffness (>= 0).
    damping : {"proportional", "constant"}
        Mesh damping law (module docstring).
    duration : float
        Length of the returned record, s.
    fs : float
        Output sampling rate, Hz.
    substeps : int, optional
        Internal Newmark steps per output sample. Default: :func:`default_substeps`, 1000
        steps per period of the fastest local natural frequency (189 at fs = 20 kHz for the
        paper's gears: 3.78 MHz internally, about 19000 steps per mesh period).
    model : {"elastic", "torsional"}
        The reduced one-DOF elastic mode (eq. 13) or the two-DOF torsional model (eq. 7).
    discard : float, optional
        Start-up time simulated and dropped before the record, s. Default: 20 time constants
        of the slowest decay, 20 * 2 m_e / c at the smallest stiffness (31 ms for the paper's
        case); 0 without damping.
    gamma, beta : float
        Newmark parameters; the default (1/2, 1/4) is the average-acceleration rule.
    threads : int
        Threads for the record of the elastic model: more than one runs overlapped blocks in
        parallel, which agree with the one-thread run to 1e-12 of the response (not bit for
        bit). Runs without damping stay on one thread.

    Returns
    -------
    SimulationResult

    Notes
    -----
    The run starts from the static deflection q = F / k(0+) at rest. Steps land on every
    stiffness breakpoint and every output sample (MODEL.md section 4), so the error is of
    second order in the step: with the defaults it is 3e-5 of the static deflection on the
    paper's case (against a run 16 times finer).

    Examples
    --------
    >>> result = simulate(duration=0.1)
    >>> # q follows F / k(t), whose mean exceeds F / k_m: (0.66 / 6e7 + 0.34 / 3e7) * 4.98e7
    >>> round(float(result.q.mean() / result.static_deflection), 2)
    1.11
    """
    if not isinstance(pair, GearPair):
        raise TypeError(f"pair: expected a GearPair, got {type(pair).__name__}")
    if not isinstance(stiffness, (RectangularStiffness, FourierStiffness)):
        raise TypeError(f"stiffness: expected RectangularStiffness or FourierStiffness, got {type(stiffness).__name__}")
    defects = tuple(defects)
    for d in defects:
        if not isinstance(d, (LocalizedDefect, DistributedDefect)):
            raise TypeError(f"defects: expected LocalizedDefect or DistributedDefect items, got {type(d).__name__}")
    speed_rpm = _validate.positive("speed_rpm", speed_rpm)
    zeta = _validate.non_negative("damping_ratio", damping_ratio)
    _validate.choice("damping", damping, ("proportional", "constant"))
    _validate.choice("model", model, ("elastic", "torsional"))
    duration = _validate.positive("duration", duration)
    fs = _validate.positive("fs", fs)
    if model == "torsional" and isinstance(stiffness, FourierStiffness):
        raise ValueError("stiffness: the torsional model needs RectangularStiffness (FourierStiffness is elastic only)")
    substeps = default_substeps(pair, stiffness, fs) if substeps is None else _validate.integer("substeps", substeps, 1)
    threads = _validate.integer("threads", threads, 1)
    if threads > 1 and model != "elastic":
        raise ValueError("threads: more than one thread is available for the elastic model only")

    timeline = stiffness.timeline(pair, speed_rpm, defects)
    m_e = pair.equivalent_mass
    k_m = stiffness.mean
    if damping == "proportional":
        c_constant, c_proportional = 0.0, 2.0 * zeta * math.sqrt(m_e / k_m)
    else:
        c_constant, c_proportional = 2.0 * zeta * math.sqrt(k_m * m_e), 0.0

    if discard is None:
        k_low = stiffness.k_min * min(np.min(f) for f in tooth_factors(pair, defects))
        decay = (c_constant + c_proportional * k_low) / (2.0 * m_e)
        discard = DISCARDED_TIME_CONSTANTS / decay if decay > 0 else 0.0
    discard = _validate.non_negative("discard", discard)
    n_discard = math.ceil(discard * fs - 1e-9)
    n_out = round(duration * fs)
    if n_out < 1:
        raise ValueError(f"duration: expected at least one sample (duration * fs >= 1), got {duration} s at {fs} Hz")
    n_arrays = 6 if model == "elastic" else 10
    _validate.memory(n_arrays * n_out, "this simulation")

    r1, r2 = pair.base_radius1, pair.base_radius2
    torques, interval, mean_torque = _load(torque, fs, n_discard + n_out)
    static = mean_torque / r1 / k_m
    q0 = torques[0] / r1 / timeline.stiffness_at(np.zeros(1))[0]
    integrate = dict(fs=fs, substeps=substeps, gamma=gamma, beta=beta)
    theta: dict[str, Optional[np.ndarray]] = dict(theta1=None, theta2=None, omega1=None, omega2=None)
    if model == "elastic":
        args = (timeline, m_e, c_constant, c_proportional, torques / r1, interval)
        *_, (step, u, v) = _gearcore.integrate_sdof(*args, n_out=n_discard, u=q0, record=False, **integrate)
        q, velocity, acceleration, k, _ = _gearcore.integrate_sdof(
            *args, n_out=n_out, step=step, u=u, v=v, threads=threads, **integrate)
    else:
        j1, j2 = pair.inertia1, pair.inertia2
        assert j1 is not None and j2 is not None
        direction = np.array([r1, r2])
        zeros = np.zeros((2, 2))
        args = (timeline, np.diag([j1, j2]), zeros, zeros, direction, c_constant, c_proportional,
                np.outer(torques, [1.0, r2 / r1]), interval)  # (T1, T2 = T1 r2 / r1)
        # Start on the elastic mode shape M^-1 d, so that the rigid-body mode is at rest.
        theta0 = q0 * m_e * np.array([r1 / j1, r2 / j2])
        *_, (step, u, v, _) = _gearcore.integrate_ndof(*args, n_out=n_discard, u=theta0.tolist(), record=False, **integrate)
        angles, rates, accels, k, _ = _gearcore.integrate_ndof(*args, n_out=n_out, step=step, u=u, v=v, **integrate)
        q, velocity, acceleration = angles @ direction, rates @ direction, accels @ direction
        theta = dict(theta1=angles[:, 0], theta2=angles[:, 1], omega1=rates[:, 0], omega2=rates[:, 1])

    t = (n_discard + np.arange(n_out)) / fs
    mesh_force = k * q + (c_constant + c_proportional * k) * velocity
    return SimulationResult(
        t=t, q=q, velocity=velocity, acceleration=acceleration, stiffness=k, mesh_force=mesh_force,
        fs=fs, static_deflection=static, pair=pair, stiffness_model=stiffness, defects=defects,
        speed_rpm=speed_rpm, torque=torque, damping_ratio=zeta, damping=damping, model=model,
        substeps=substeps, discard=n_discard / fs, **theta,
    )


def _load(torque: Torque, fs: float, n_samples: int) -> tuple[np.ndarray, Optional[float], float]:
    """The pinion torque as the kernels take it: one value, or samples every 1/fs (one extra
    at the end so that the last step has its end load); the interval (None if constant); the
    mean torque."""
    if callable(torque):
        t = np.arange(n_samples + 1) / fs
        values = _validate.float_array("torque", np.broadcast_to(torque(t), t.shape), 1)
        return values, 1.0 / fs, float(values.mean())
    value = _validate.real("torque", torque)
    if value <= 0.0:
        raise ValueError(f"torque: expected a positive pinion torque (N m), got {value}")
    return np.array([value]), None, value
