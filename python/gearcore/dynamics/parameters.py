"""The parameters of a run as three frozen, validated values.

- :class:`Case`, the physical case: the gear pair, its mesh stiffness and defects, the speed,
  the load, the damping, and which dynamic model (the elastic mode or the two-DOF torsional
  model);
- :class:`Solver`, how it is integrated: Newmark or the exact step, the internal steps, the
  Newmark parameters, threads, and the initial state;
- :class:`Record`, what is kept of it: duration, sampling rate, discarded start-up, output
  decimation, measurement noise.

Each checks its own fields once, when it is made, and names the field at fault. What depends
on more than one of them (a method that a stiffness model does not support, a default number
of substeps) is checked or resolved when a run is built (:mod:`gearcore.dynamics.run`).
:func:`gearcore.simulate` takes the same names as flat keywords and builds these values.

Damping (the elastic mode's ratio zeta at the mean stiffness k_m, equivalent mass m_e):
``"proportional"``: c(t) = mu k(t), mu = 2 zeta sqrt(m_e / k_m);
``"constant"``: c = 2 zeta sqrt(k_m m_e).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, fields
from typing import Callable, Optional, Union

import numpy as np

from .. import _validate
from ..model import Defect, Stiffness
from ..model.defects import DistributedDefect, LocalizedDefect
from ..model.gear import GearPair
from ..model.gearbox import Gearbox
from ..model.potential_energy import PotentialEnergyStiffness
from ..model.stiffness import FourierStiffness, RectangularStiffness
from ..model.tooth_defects import GEOMETRIC
from .noise import check_noise, check_snr
from .speed_profile import SpeedRpm, check_speed, sample_speed, varies
from .transfer_path import TransferPath

#: A pinion torque: constant (N m) or a function of time (s, array) returning it.
Torque = Union[float, Callable[[np.ndarray], np.ndarray]]

MODELS = ("elastic", "torsional", "gearbox")
DAMPING_LAWS = ("proportional", "constant")
METHODS = ("newmark", "exact")
STARTS = ("static", "periodic")
#: Kernel samples per output sample of an anti-aliased record without decimation: its interval
#: means (gearcore.dynamics.interval_means) have their zeros at multiples of twice the output
#: rate, and the FIR's stop band begins at 1.2 times the output Nyquist frequency.
OVERSAMPLING = 2


def _backlash(value: object) -> float:
    """A backlash in m: a positive gap along the line of action, or inf."""
    expected = "a positive gap in m along the line of action, math.inf (no back contact) or None (linear contact)"
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"backlash: expected {expected}, got {type(value).__name__}")
    gap = float(value)
    if not gap > 0.0:
        raise ValueError(f"backlash: expected {expected}, got {gap}")
    return gap


@dataclass(frozen=True)
class Case:
    """A gear pair in steady running: what is simulated.

    Parameters
    ----------
    pair : GearPair
        Geometry and inertias (default: the paper's 22/44 teeth, module 2 mm).
    stiffness : RectangularStiffness, FourierStiffness or PotentialEnergyStiffness
        Mesh stiffness model (default: the paper's 6e7 / 3e7 N/m, eps = 1.66).
    defects : sequence of defects
        LocalizedDefect or DistributedDefect (severities; any stiffness model but
        FourierStiffness), and with PotentialEnergyStiffness also ToothCrack, ToothSpall and
        MissingTooth (sizes). Stored as a tuple.
    speed_rpm : float, (float, float) or callable
        Pinion speed N1, rpm: constant; a pair (rpm0, rpm1), linear in time over the record
        (from its first sample, after the discarded start-up, which runs at rpm0); or a function
        of the run's time t (s, array) returning rpm (> 0) at each t
        (:mod:`gearcore.dynamics.speed_profile`). The stiffness follows the pinion's angle.
        A speed that varies needs RectangularStiffness or PotentialEnergyStiffness.
    torque : float or callable
        Pinion torque T1, N m (> 0), or a function of time t (s, array) returning it; a
        function is sampled on the run's grid and taken as linear between samples.
    damping_ratio : float
        Damping ratio zeta of the elastic mode at the mean stiffness (>= 0).
    damping : {"proportional", "constant"}
        Mesh damping law (module docstring).
    model : {"elastic", "torsional", "gearbox"}
        The reduced one-DOF elastic mode (paper eq. 13) or the two-DOF torsional model (eq. 7),
        which give the same q to rounding, or the lateral-torsional gearbox ``gearbox``.
        FourierStiffness is elastic only.
    gearbox : Gearbox, optional
        Bearings, housing, motor and load of ``model="gearbox"`` (default: ``Gearbox()``);
        None for the other models. Its mesh damper is the one of the other models: the law
        ``damping`` with the pair's m_e.
    transfer_path : TransferPath, optional
        The structure from the mesh to a housing accelerometer as modes
        (:mod:`gearcore.dynamics.transfer_path`): the record then has ``housing_acceleration``,
        the dynamic mesh force through them. For the elastic and torsional models (the gearbox
        has its housing as degrees of freedom).
    backlash : float or None
        Teeth that part: the total backlash B along the line of action, m (> 0; ``math.inf``
        for contact loss without back contact). The mesh force is k q + c q' for q > 0, none
        for -B <= q <= 0, k (q + B) + c q' for q < -B (docs/theory.md, "Teeth that part").
        None (the default) is the paper's linear contact, in which the mesh may pull. So far
        on one thread with RectangularStiffness or PotentialEnergyStiffness, in the elastic
        and torsional models.

    Examples
    --------
    >>> case = Case(speed_rpm=800.0, defects=[LocalizedDefect("pinion", 0, 0.3)])
    >>> case.defects
    (LocalizedDefect(gear='pinion', tooth=0, severity=0.3),)
    >>> round(case.mesh_frequency, 3)
    293.333
    >>> Case(speed_rpm=(400, 800)).mesh_frequency  # a run-up: the highest, 22 * 800 / 60
    293.3333333333333
    >>> import math
    >>> Case(torque=2.0, backlash=math.inf).backlash  # the teeth may part, never on the back flanks
    inf
    """

    pair: GearPair = field(default_factory=GearPair)
    stiffness: Stiffness = field(default_factory=RectangularStiffness)
    defects: Sequence[Defect] = ()
    speed_rpm: SpeedRpm = 550.0
    torque: Torque = 20.0
    damping_ratio: float = 0.05
    damping: str = "proportional"
    model: str = "elastic"
    gearbox: Optional[Gearbox] = None
    transfer_path: Optional[TransferPath] = None
    backlash: Optional[float] = None

    def __post_init__(self) -> None:
        if not isinstance(self.pair, GearPair):
            raise TypeError(f"pair: expected a GearPair, got {type(self.pair).__name__}")
        if not isinstance(self.stiffness, (RectangularStiffness, FourierStiffness, PotentialEnergyStiffness)):
            raise TypeError(
                "stiffness: expected RectangularStiffness, FourierStiffness or PotentialEnergyStiffness, "
                f"got {type(self.stiffness).__name__}"
            )
        if isinstance(self.defects, (LocalizedDefect, DistributedDefect) + GEOMETRIC):
            raise TypeError(
                f"defects: expected a sequence of defects, got one {type(self.defects).__name__}; write defects=[...]"
            )
        defects = tuple(self.defects)
        smooth = isinstance(self.stiffness, PotentialEnergyStiffness)
        for d in defects:
            if isinstance(d, GEOMETRIC) and not smooth:
                raise TypeError(
                    f"defects: a {type(d).__name__} needs stiffness=PotentialEnergyStiffness(...); "
                    "with this stiffness use LocalizedDefect or DistributedDefect"
                )
            if not isinstance(d, (LocalizedDefect, DistributedDefect) + GEOMETRIC):
                raise TypeError(
                    "defects: expected LocalizedDefect, DistributedDefect, ToothCrack, ToothSpall or MissingTooth "
                    f"items, got {type(d).__name__}"
                )
        if defects and isinstance(self.stiffness, FourierStiffness):
            raise ValueError("defects: the Fourier series models a healthy mesh only; use RectangularStiffness")
        object.__setattr__(self, "defects", defects)
        object.__setattr__(self, "speed_rpm", check_speed(self.speed_rpm))
        if varies(self.speed_rpm) and isinstance(self.stiffness, FourierStiffness):
            raise ValueError(
                "speed_rpm: a speed that varies needs RectangularStiffness or PotentialEnergyStiffness "
                "(the Fourier series is a function of time at one speed)"
            )
        if not callable(self.torque):
            torque = _validate.real("torque", self.torque)
            if torque <= 0.0:
                raise ValueError(f"torque: expected a positive pinion torque (N m), got {torque}")
            object.__setattr__(self, "torque", torque)
        object.__setattr__(self, "damping_ratio", _validate.non_negative("damping_ratio", self.damping_ratio))
        _validate.choice("damping", self.damping, DAMPING_LAWS)
        _validate.choice("model", self.model, MODELS)
        if self.backlash is not None:
            object.__setattr__(self, "backlash", _backlash(self.backlash))
        if self.model != "elastic" and isinstance(self.stiffness, FourierStiffness):
            raise ValueError(
                f"stiffness: the {self.model} model needs RectangularStiffness or PotentialEnergyStiffness "
                "(FourierStiffness is elastic only)"
            )
        if self.gearbox is not None and not isinstance(self.gearbox, Gearbox):
            raise TypeError(f"gearbox: expected a gearcore.Gearbox or None, got {type(self.gearbox).__name__}")
        if self.model == "gearbox" and self.gearbox is None:
            object.__setattr__(self, "gearbox", Gearbox())
        if self.model != "gearbox" and self.gearbox is not None:
            raise ValueError(f"gearbox: given with model={self.model!r}; pass model='gearbox' to run it")
        if self.transfer_path is not None and not isinstance(self.transfer_path, TransferPath):
            raise TypeError(
                f"transfer_path: expected a gearcore.TransferPath or None, got {type(self.transfer_path).__name__}"
            )
        if self.transfer_path is not None and self.model == "gearbox":
            raise ValueError(
                "transfer_path: the gearbox model has its housing as degrees of freedom "
                "(its housing_acceleration); use transfer_path with model='elastic' or 'torsional'"
            )

    @property
    def mesh_frequency(self) -> float:
        """f_e = Z1 N1 / 60, Hz; for a ramp the higher of its two ends (what the sampling
        checks need); for a callable its value at t = 0 (a Case does not know the run's
        duration: the run checks its grid against the highest speed it samples).
        :func:`gearcore.speed_at` gives the speed at any times of a run."""
        speed = self.speed_rpm
        if callable(speed):
            return self.pair.mesh_frequency(float(sample_speed(speed, np.zeros(1))[0]))
        if isinstance(speed, tuple):
            return self.pair.mesh_frequency(max(speed))
        return self.pair.mesh_frequency(speed)

    @property
    def smooth(self) -> bool:
        """Whether the stiffness varies within each contact zone (PotentialEnergyStiffness)."""
        return isinstance(self.stiffness, PotentialEnergyStiffness)

    def damping_coefficients(self) -> tuple[float, float]:
        """(constant, proportional) parts of the mesh damping c(k) = constant + proportional k,
        in N s/m and s (module docstring)."""
        m_e, k_m = self.pair.equivalent_mass, self.stiffness.mean
        if self.damping == "proportional":
            return 0.0, 2.0 * self.damping_ratio * math.sqrt(m_e / k_m)
        return 2.0 * self.damping_ratio * math.sqrt(k_m * m_e), 0.0


@dataclass(frozen=True)
class Solver:
    """How a run is integrated.

    Parameters
    ----------
    method : {"newmark", "exact"}
        Newmark (the paper's integrator), or the exact solution over each step (the
        closed-form damped oscillator; the matrix exponential for the torsional model), which
        has no discretisation error for a constant load and so needs no substeps.
        RectangularStiffness only.
    substeps : int, optional
        Internal steps per sample of the grid ``fs``. Default (None): 1 for the exact method,
        else 1000 steps per period of the fastest local natural frequency (189 at 20 kHz for
        the paper's gears).
    gamma, beta : float
        Newmark parameters; the default (1/2, 1/4) is the average-acceleration rule.
    threads : int
        Threads for the record of the elastic model: more than one runs overlapped blocks in
        parallel, equal to the one-thread run to 1e-12 of the response (not bit for bit).
    start : {"static", "periodic"}
        The initial state: the static deflection at rest (followed by a start-up transient),
        or the periodic steady state found directly (no transient; elastic model and a
        constant torque).
    """

    method: str = "newmark"
    substeps: Optional[int] = None
    gamma: float = 0.5
    beta: float = 0.25
    threads: int = 1
    start: str = "static"

    def __post_init__(self) -> None:
        _validate.choice("method", self.method, METHODS)
        if self.substeps is not None:
            object.__setattr__(self, "substeps", _validate.integer("substeps", self.substeps, 1))
        gamma, beta = _validate.real("gamma", self.gamma), _validate.real("beta", self.beta)
        if not 0.5 <= gamma <= 1.0:
            raise ValueError(f"gamma: expected a value in [0.5, 1], got {gamma}")
        if not 0.0 < beta <= 0.5:
            raise ValueError(f"beta: expected a value in (0, 0.5], got {beta}")
        object.__setattr__(self, "gamma", gamma)
        object.__setattr__(self, "beta", beta)
        object.__setattr__(self, "threads", _validate.integer("threads", self.threads, 1))
        _validate.choice("start", self.start, STARTS)


@dataclass(frozen=True)
class Record:
    """What is kept of a run.

    Parameters
    ----------
    duration : float
        Length of the record, s.
    fs : float
        Sampling rate, Hz, of the record before ``decimate`` (the output rate is
        fs / decimate). With ``antialias`` and no decimation the kernel samples at
        :data:`OVERSAMPLING` fs and the filter brings it down to fs.
    discard : float, optional
        Start-up time simulated and dropped before the record, s. Default (None): 20 time
        constants of the slowest decay (31 ms for the paper's case), 0 without damping or
        from the periodic start.
    decimate : int
        Keep one sample of the grid in ``decimate`` (output rate fs / decimate).
    antialias : bool
        Low-pass filter before sampling at the output rate, as a data-acquisition card does (a
        centred Hamming FIR at the output Nyquist frequency, as scipy.signal.decimate(ftype="fir"),
        no delay): else the stiffness jumps put energy at every mesh harmonic, and those above
        the output Nyquist frequency fold down onto the band (the acceleration and the mesh
        force most: their spectra fall as 1/f only). False: the kernel's point samples.
    noise : mapping, optional
        Additive white Gaussian measurement noise: standard deviation per quantity in its unit,
        e.g. ``{"q": 1e-7, "acceleration": 5.0}``, added at the output rate.
    snr : mapping, optional
        Measurement noise set by a signal-to-noise ratio per quantity, dB, e.g.
        ``{"housing_acceleration": 10.0}``: the standard deviation is the quantity's RMS about
        its mean over the record's first turn of the wheel (the whole record if shorter),
        divided by 10^(snr / 20). The run resolves it into ``noise``: a result's
        ``record.noise`` holds the standard deviations used (and its ``snr`` is empty). Not for
        a quantity that ``noise`` names.
    seed : int, optional
        Seed of the noise; without one, a run draws fresh entropy and records it.
    """

    duration: float = 2.0
    fs: float = 20_000.0
    discard: Optional[float] = None
    decimate: int = 1
    antialias: bool = True
    noise: Optional[Mapping[str, float]] = None
    snr: Optional[Mapping[str, float]] = None
    seed: Optional[int] = None

    def __post_init__(self) -> None:
        duration = _validate.positive("duration", self.duration)
        fs = _validate.positive("fs", self.fs)
        if round(duration * fs) < 1:
            raise ValueError(
                f"duration: expected at least one sample (duration * fs >= 1), got {duration} s at {fs} Hz"
            )
        object.__setattr__(self, "duration", duration)
        object.__setattr__(self, "fs", fs)
        if self.discard is not None:
            object.__setattr__(self, "discard", _validate.non_negative("discard", self.discard))
        object.__setattr__(self, "decimate", _validate.integer("decimate", self.decimate, 1))
        if not isinstance(self.antialias, (bool, np.bool_)):
            raise TypeError(f"antialias: expected True or False, got {type(self.antialias).__name__}")
        object.__setattr__(self, "antialias", bool(self.antialias))
        object.__setattr__(self, "noise", check_noise(self.noise))
        object.__setattr__(self, "snr", check_snr(self.snr))
        both = sorted(set(self.noise or {}) & set(self.snr or {}))
        if both:
            raise ValueError(f"snr: {both[0]!r} has its noise given in noise too; give it in one of them")
        if self.seed is not None:
            object.__setattr__(self, "seed", _validate.integer("seed", self.seed, 0))

    @property
    def output_rate(self) -> float:
        """fs / decimate, Hz."""
        return self.fs / self.decimate

    @property
    def oversampling(self) -> int:
        """Kernel samples per sample of ``fs``: :data:`OVERSAMPLING` where the filter needs
        samples to filter (antialias without decimation), else 1."""
        return OVERSAMPLING if self.antialias and self.decimate == 1 else 1

    @property
    def grid_rate(self) -> float:
        """The rate at which the kernel samples the response, Hz: fs times the oversampling."""
        return self.fs * self.oversampling

    @property
    def grid_decimate(self) -> int:
        """Kernel samples per output sample."""
        return self.decimate * self.oversampling


def run_parameters(**keywords: object) -> tuple[Case, Solver, Record]:
    """The three values from :func:`gearcore.simulate`'s flat keywords: each keyword goes to
    the value that has a field of its name, the others keep their defaults.

    Examples
    --------
    >>> case, solver, record = run_parameters(speed_rpm=800.0, method="exact", fs=50_000.0)
    >>> case.speed_rpm, solver.method, record.fs
    (800.0, 'exact', 50000.0)
    """
    parts: tuple[dict, dict, dict] = ({}, {}, {})
    for name, value in keywords.items():
        for part, kind in zip(parts, (Case, Solver, Record)):
            if name in _FIELDS[kind]:
                part[name] = value
                break
        else:
            raise TypeError(f"{name}: not a parameter of a run; expected one of {', '.join(sum(_FIELDS.values(), ()))}")
    case, record = Case(**parts[0]), Record(**parts[2])
    from .sampling_check import warn_if_mesh_aliases  # it imports this module

    warn_if_mesh_aliases(case, record)
    return case, Solver(**parts[1]), record


_FIELDS: dict[type, tuple[str, ...]] = {kind: tuple(f.name for f in fields(kind)) for kind in (Case, Solver, Record)}
