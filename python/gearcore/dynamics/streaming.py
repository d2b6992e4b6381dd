"""Streamed runs: the response in chunks of bounded size, for any duration.

:func:`simulate_chunks` yields the record of :func:`gearcore.simulate` chunk by chunk; the
concatenated chunks are bit for bit the arrays of one ``simulate`` call with the same
arguments, whatever the chunk sizes. Per chunk: the kernels advance from their state
(:mod:`gearcore.dynamics.run`), the output is decimated (:mod:`gearcore.dynamics.decimation`), then the
measurement noise is added (:mod:`gearcore.dynamics.noise`). The memory used is that of one chunk.
"""

from __future__ import annotations

from typing import Iterator, Mapping, Optional, Sequence

import numpy as np

from .. import _gearcore, _validate
from .run import ChunkedRun, ChunkSizer, Torque
from .._progress import progress_bar
from .decimation import HALF_WIDTH_PERIODS, Decimator
from ..model.defects import Defect
from ..model.gear import GearPair
from .noise import MeasurementNoise, check_noise, resolve_seed
from .result import SimulationResult
from ..model.stiffness import RectangularStiffness, Stiffness
from ..signal.averaging import Welch, WelchAccumulator, WelchSpectrum


class Stream:
    """A checked run with its output pipeline; :meth:`chunks` runs it."""

    def __init__(self, run: ChunkedRun, decimate: int, antialias: bool, noise: Optional[Mapping[str, float]],
                 seed: Optional[int], chunk_samples: Optional[int]) -> None:
        self.run = run
        self.decimate = _validate.integer("decimate", decimate, 1)
        if not isinstance(antialias, bool):
            raise TypeError(f"antialias: expected True or False, got {type(antialias).__name__}")
        self.antialias = antialias and self.decimate > 1
        self.noise = check_noise(noise)
        for name in self.noise:
            if name not in run.names:
                raise ValueError(f"noise: {name!r} is not recorded by model={run.model!r}")
        self.seed = resolve_seed(seed) if self.noise else (None if seed is None else _validate.integer("seed", seed, 0))
        self.chunk_samples = None if chunk_samples is None else _validate.integer("chunk_samples", chunk_samples, 1)
        self.fs = run.fs / self.decimate
        #: Output samples: the full-rate record's samples at multiples of decimate.
        self.n_samples = -(-run.n_out // self.decimate)
        self.first = run.n_discard
        half = HALF_WIDTH_PERIODS * self.decimate if self.antialias else 0
        #: The first sample integrated with recording: H before the first output, if the run is that long.
        self.record_start = max(0, self.first - half)
        self.record_end = self._decimator().input_end(self.n_samples)

    def _decimator(self) -> Decimator:
        # The stiffness is piecewise constant: picked at the output times, not filtered.
        return Decimator(self.decimate, self.antialias, self.first, self.record_start, ("stiffness",))

    @property
    def names(self) -> tuple[str, ...]:
        return self.run.names

    def chunks(self, progress: bool = False,
               record: Optional[Mapping[str, np.ndarray]] = None) -> Iterator[dict[str, np.ndarray]]:
        """Run, yielding the output quantities (and "t", s) chunk by chunk. Given ``record``
        (an array of :attr:`n_samples` for each quantity and "t") and no decimation, each chunk
        is written into its rows of it, and the chunks yielded are those rows."""
        rows_of = record if self.decimate == 1 else None  # the record written in place, if any
        run = self.run
        if run.sample != 0:
            raise RuntimeError("a Stream runs once")
        sizer = ChunkSizer(run.substeps)
        bar = progress_bar(progress, self.record_end, "simulate", "sample")
        try:
            while run.sample < self.record_start:  # the start-up transient, not recorded
                n = min(sizer.start(), self.record_start - run.sample)
                run.advance(n, record=False)
                sizer.done(n)
                bar.update(n)
            decimator = self._decimator()
            noise = MeasurementNoise(self.noise, self.seed) if self.noise and self.seed is not None else None
            while decimator.kept < self.n_samples:
                if self.chunk_samples is not None:
                    wanted = self.chunk_samples
                else:
                    wanted = max(1, sizer.start() // self.decimate)
                target = min(decimator.kept + wanted, self.n_samples)
                n = decimator.input_end(target) - run.sample
                before = decimator.kept
                rows = None if rows_of is None else {name: rows_of[name][before:target] for name in run.names}
                raw = run.advance(n, into=rows)
                assert raw is not None
                sizer.done(n)
                out = decimator.push(raw)
                # Whole sample indices, exact as integers, divided once: the same bits in any chunk.
                step = self.decimate
                t = np.empty(target - before) if rows_of is None else rows_of["t"][before:target]
                np.divide(np.arange(self.first + before * step, self.first + target * step, step), run.fs, out=t)
                out["t"] = t
                if noise is not None:
                    out = noise.apply(out)
                bar.update(n)
                yield out
        finally:
            bar.close()

    def result(self, arrays: Mapping[str, np.ndarray], spectrum: Optional[WelchSpectrum] = None) -> SimulationResult:
        """The arrays of a chunk or a record with the run's parameters."""
        run = self.run
        angles = {name: arrays.get(name) for name in ("theta1", "theta2", "omega1", "omega2")}
        return SimulationResult(
            t=arrays["t"], q=arrays["q"], velocity=arrays["velocity"], acceleration=arrays["acceleration"],
            stiffness=arrays["stiffness"], mesh_force=arrays["mesh_force"], fs=self.fs,
            static_deflection=run.static_deflection, pair=run.pair, stiffness_model=run.stiffness_model,
            defects=run.defects, speed_rpm=run.speed_rpm, torque=run.torque, damping_ratio=run.damping_ratio,
            damping=run.damping, model=run.model, substeps=run.substeps, discard=run.n_discard / run.fs,
            decimate=self.decimate, antialias=self.antialias, noise=dict(self.noise), seed=self.seed,
            spectrum=spectrum, method=run.method, start=run.start, **angles,
        )


def simulate_chunks(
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
    chunk_samples: Optional[int] = None,
    progress: bool = False,
) -> Iterator[SimulationResult]:
    """Simulate like :func:`gearcore.simulate`, yielding the record in chunks.

    Memory stays that of one chunk whatever the duration. The chunks, concatenated, are bit
    for bit the arrays that ``simulate`` returns for the same arguments (equal to rounding,
    1e-13, with FourierStiffness, and with PotentialEnergyStiffness in the elastic model:
    their kernels restart each call from the acceleration of equilibrium instead of carrying
    it).

    Parameters
    ----------
    pair, stiffness, defects, speed_rpm, torque, damping_ratio, damping, duration, fs, \
substeps, model, discard, gamma, beta, threads, method, start, decimate, antialias, noise, seed, progress
        As for :func:`gearcore.simulate`.
    chunk_samples : int, optional
        Output samples per chunk (the last may be shorter). Default: sized so that each
        kernel call takes about 0.1 s, so that Ctrl-C (KeyboardInterrupt) stops the run
        within that time; the boundaries then depend on the machine's speed, the numbers not.
        A chunk costs some 25 us (elastic mode) to 40 us (torsional model) more than its
        samples: 2 s of the paper's case at 20 kHz in chunks of 64 samples take 18 and 30 ms,
        against 3.4 and 4.4 ms in one call.

    Yields
    ------
    SimulationResult
        One chunk: ``t`` gives its sample times, s.

    Examples
    --------
    >>> chunks = list(simulate_chunks(duration=0.01, fs=10_000.0, chunk_samples=40))
    >>> [c.q.size for c in chunks]
    [40, 40, 20]
    >>> whole = np.concatenate([c.q for c in chunks])
    >>> from gearcore import simulate
    >>> bool(np.array_equal(whole, simulate(duration=0.01, fs=10_000.0).q))
    True
    """
    run = ChunkedRun(pair, stiffness, defects, speed_rpm, torque, damping_ratio, damping, duration, fs, substeps,
                     model, discard, gamma, beta, threads, method, start)
    stream = Stream(run, decimate, antialias, noise, seed, chunk_samples)
    return _results(stream, progress)


def _results(stream: Stream, progress: bool) -> Iterator[SimulationResult]:
    # A generator of its own, so that simulate_chunks checks its arguments when called.
    for arrays in stream.chunks(progress):
        yield stream.result(arrays)


def run_in_memory(stream: Stream, spectrum: Optional[Welch], progress: bool) -> SimulationResult:
    """The whole record as one result, refusing one that does not fit in memory."""
    n = stream.n_samples
    names = stream.names + ("t",)
    _validate.memory(len(names) * n, "this simulation",
                     "pass out='run.h5' to stream it to a file (or use simulate_chunks), raise decimate, "
                     "or shorten duration")
    # Memory of the extension's own for large records: kept when a record is freed, so that the
    # next run of the size writes memory already faulted in.
    arrays = {name: _gearcore.empty(n) for name in names}
    accumulator = accumulator_for(stream, spectrum)
    filled = 0
    for chunk in stream.chunks(progress, record=arrays):
        m = chunk["t"].size
        for name in names:
            rows = arrays[name][filled:filled + m]
            if not np.may_share_memory(chunk[name], rows):  # else written in place (no decimation)
                rows[...] = chunk[name]
        if accumulator is not None:
            accumulator.update(chunk[accumulator.settings.signal])
        filled += m
    return stream.result(arrays, None if accumulator is None else accumulator.result())


def accumulator_for(stream: Stream, spectrum: Optional[Welch]) -> Optional[WelchAccumulator]:
    """The Welch accumulator that ``spectrum`` asks for on this stream's output, or None."""
    if spectrum is None:
        return None
    if not isinstance(spectrum, Welch):
        raise TypeError(f"spectrum: expected a gearcore.Welch, got {type(spectrum).__name__}")
    if spectrum.signal not in stream.names:
        raise ValueError(f"spectrum: signal {spectrum.signal!r} is not recorded; expected one of {', '.join(stream.names)}")
    return WelchAccumulator(stream.fs, spectrum)
