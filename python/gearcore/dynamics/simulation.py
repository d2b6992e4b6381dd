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

The run advances in chunks of about 0.1 s of computing (:mod:`gearcore.dynamics.streaming`), so that a
Ctrl-C stops it and a progress bar moves; the chunking does not change a bit of the result.
"""

from __future__ import annotations

import os
from typing import Mapping, Optional, Sequence, Union, overload

from .run import DISCARDED_TIME_CONSTANTS, STEPS_PER_NATURAL_PERIOD, ChunkedRun, Torque, default_substeps
from ..model.defects import Defect
from ..model.gear import GearPair
from ..io.hdf5 import StoredRun, write_run
from .result import SimulationResult
from ..model.stiffness import RectangularStiffness, Stiffness
from .streaming import Stream, accumulator_for, run_in_memory
from ..signal.averaging import Welch

__all__ = ["DISCARDED_TIME_CONSTANTS", "STEPS_PER_NATURAL_PERIOD", "SimulationResult", "default_substeps", "simulate"]

PathLike = Union[str, "os.PathLike[str]"]


@overload
def simulate(pair: GearPair = ..., stiffness: Stiffness = ..., defects: Sequence[Defect] = ..., speed_rpm: float = ...,
             torque: Torque = ..., damping_ratio: float = ..., damping: str = ..., duration: float = ...,
             fs: float = ..., substeps: Optional[int] = ..., model: str = ..., discard: Optional[float] = ...,
             gamma: float = ..., beta: float = ..., threads: int = ..., *, method: str = ..., start: str = ..., decimate: int = ..., antialias: bool = ...,
             noise: Optional[Mapping[str, float]] = ..., seed: Optional[int] = ..., spectrum: Optional[Welch] = ...,
             out: None = ..., progress: bool = ...) -> SimulationResult: ...
@overload
def simulate(pair: GearPair = ..., stiffness: Stiffness = ..., defects: Sequence[Defect] = ..., speed_rpm: float = ...,
             torque: Torque = ..., damping_ratio: float = ..., damping: str = ..., duration: float = ...,
             fs: float = ..., substeps: Optional[int] = ..., model: str = ..., discard: Optional[float] = ...,
             gamma: float = ..., beta: float = ..., threads: int = ..., *, method: str = ..., start: str = ..., decimate: int = ..., antialias: bool = ...,
             noise: Optional[Mapping[str, float]] = ..., seed: Optional[int] = ..., spectrum: Optional[Welch] = ...,
             out: PathLike, progress: bool = ...) -> StoredRun: ...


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
    *,
    method: str = "newmark",
    start: str = "static",
    decimate: int = 1,
    antialias: bool = True,
    noise: Optional[Mapping[str, float]] = None,
    seed: Optional[int] = None,
    spectrum: Optional[Welch] = None,
    out: Optional[PathLike] = None,
    progress: bool = False,
) -> Union[SimulationResult, StoredRun]:
    """Simulate the gear pair in steady running and return its response.

    Parameters
    ----------
    pair : GearPair
        Geometry and inertias (default: the paper's 22/44 teeth, module 2 mm).
    stiffness : RectangularStiffness, FourierStiffness or PotentialEnergyStiffness
        Mesh stiffness model (default: the paper's 6e7 / 3e7 N/m, eps = 1.66).
    defects : sequence of defects
        Tooth defects: LocalizedDefect or DistributedDefect (severities, any stiffness model
        but FourierStiffness), and with PotentialEnergyStiffness also ToothCrack, ToothSpall
        and MissingTooth (sizes).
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
        Sampling rate of the integration grid, Hz: the response is computed at these samples
        (and the output has this rate unless ``decimate`` > 1).
    substeps : int, optional
        Internal Newmark steps per sample of the grid ``fs``: the accuracy (internal step
        1 / (fs substeps)). Default: :func:`default_substeps`, 1000 steps per period of the
        fastest local natural frequency (189 at fs = 20 kHz for the paper's gears: 3.78 MHz
        internally, about 19000 steps per mesh period). Under a constant torque with
        RectangularStiffness the steps from one sample to the next are one map, composed once
        per stiffness level, so substeps cost little time (2 s at the defaults: about 4 ms).
    model : {"elastic", "torsional"}
        The reduced one-DOF elastic mode (eq. 13) or the two-DOF torsional model (eq. 7),
        with any of the stiffness models but FourierStiffness (elastic only). They give the
        same q to rounding.
    discard : float, optional
        Start-up time simulated and dropped before the record, s. Default: 20 time constants
        of the slowest decay, 20 * 2 m_e / c at the smallest stiffness (31 ms for the paper's
        case); 0 without damping.
    gamma, beta : float
        Newmark parameters; the default (1/2, 1/4) is the average-acceleration rule.
    threads : int
        Threads for the record of the elastic model: more than one runs overlapped blocks in
        parallel, which agree with the one-thread run to 1e-12 of the response (not bit for
        bit, so neither is the chunking then). Runs without damping stay on one thread. With
        two threads and a large fresh output, one of them first faults in the output's pages
        (which costs about as much as the arithmetic) and then takes the tail of the run.
    method : {"newmark", "exact"}
        How each internal step is taken: Newmark (the paper's integrator, the default), or
        the exact solution over the step (the closed-form damped oscillator), which has no
        discretisation error for a constant load (a sampled torque is taken as linear between
        samples) and so needs no substeps (default 1). Exact is the better choice whenever a
        reference or the highest accuracy per cost is wanted; Newmark reproduces the paper and
        the codes that use it. For the torsional model the exact step is the matrix
        exponential of the first-order system. RectangularStiffness only.
    start : {"static", "periodic"}
        The initial state: the static deflection at rest (the paper's, followed by a start-up
        transient that ``discard`` drops), or the periodic steady state found directly from the
        exact one-period map (:func:`gearcore.steady_state`), which has no transient, so
        ``discard`` defaults to 0 (with Newmark steps, what remains is of the size of
        Newmark's error). With PotentialEnergyStiffness, the fixed point of the Newmark
        scheme's own one-period map (three runs over the period, so no transient at all when
        the period is a whole number of internal steps). Elastic model and a constant torque.
    decimate : int
        Output decimation: keep one sample of the grid ``fs`` in ``decimate``, so the output
        rate is fs / decimate (default 1: every sample). Unlike a lower ``fs`` with more
        ``substeps`` (the same internal steps, point samples that alias everything above the
        new Nyquist frequency), decimation low-pass filters the response first when
        ``antialias`` is true.
    antialias : bool
        Filter before decimating (default): a centred 20 decimate + 1 tap Hamming FIR with
        cut-off at the output Nyquist frequency, as scipy.signal.decimate(ftype="fir"), with
        no delay (:mod:`gearcore.dynamics.decimation`). The stiffness is picked, not filtered.
    noise : mapping, optional
        Additive white Gaussian measurement noise: standard deviation per quantity in its unit,
        e.g. ``{"q": 1e-7, "acceleration": 5.0}``, added at the output rate.
    seed : int, optional
        Seed of the noise; without one, fresh entropy is drawn and recorded in the result.
    spectrum : Welch, optional
        Accumulate a Welch power spectrum and its power cepstrum of ``spectrum.signal`` during
        the run (:mod:`gearcore.signal.averaging`), in ``result.spectrum``.
    out : str or PathLike, optional
        Stream the record to this HDF5 file (h5py; an existing file is replaced) instead of memory, in constant memory
        whatever the duration (:mod:`gearcore.io.hdf5`); then return a :class:`StoredRun`.
    progress : bool
        Show a tqdm progress bar, updated once per chunk (about 0.1 s).

    Returns
    -------
    SimulationResult, or StoredRun with ``out``

    Raises
    ------
    MemoryError
        Before the run, when the record does not fit in the available memory (use ``out=``).
    KeyboardInterrupt
        On Ctrl-C, within about 0.1 s; a file being written keeps the completed chunks.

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
    >>> slow = simulate(duration=0.1, decimate=10)  # 2 kHz output, anti-aliased
    >>> slow.fs, slow.q.size
    (2000.0, 200)
    """
    run = ChunkedRun(pair, stiffness, defects, speed_rpm, torque, damping_ratio, damping, duration, fs, substeps,
                     model, discard, gamma, beta, threads, method, start)
    stream = Stream(run, decimate, antialias, noise, seed, None)
    if out is None:
        return run_in_memory(stream, spectrum, progress)
    parameters = dict(pair=run.pair, stiffness=run.stiffness_model, defects=run.defects, speed_rpm=run.speed_rpm,
                      torque=torque, damping_ratio=run.damping_ratio, damping=run.damping, duration=duration,
                      fs=run.fs, substeps=run.substeps, model=run.model, discard=run.n_discard / run.fs,
                      gamma=run.gamma, beta=run.beta, threads=run.threads, method=run.method, start=run.start, decimate=stream.decimate, antialias=stream.antialias,
                      noise=stream.noise, seed=stream.seed)
    return write_run(out, stream, accumulator_for(stream, spectrum), parameters, progress)
