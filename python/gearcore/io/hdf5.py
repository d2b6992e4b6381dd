"""Runs streamed to an HDF5 file (h5py), readable while incomplete.

Layout of a file written by ``simulate(..., out="run.h5")``:

- one extendable, chunked 1-D float64 dataset per quantity: ``t`` (s), ``q`` (m),
  ``velocity``, ``acceleration``, ``stiffness``, ``mesh_force`` and, for the torsional model,
  ``theta1``, ``theta2``, ``omega1``, ``omega2``; each with a ``units`` attribute;
- root attributes: ``format`` ("gearcore-run"), ``gearcore_version``, ``parameters`` (JSON of
  the simulate arguments), ``fs`` (output rate, Hz), ``substeps``, ``decimate``,
  ``antialias``, ``discard`` (s), ``static_deflection`` (m), ``mesh_frequency`` (Hz),
  ``noise`` (JSON), ``seed``, ``n_samples`` (samples complete) and ``complete``;
- a group ``spectrum`` when one was accumulated: ``f`` (Hz), ``pxx``, ``quefrency`` (s),
  ``cepstrum``, with the Welch settings and segment count as attributes.

Each chunk is appended, then ``n_samples`` updated and the file flushed, with SIGINT held back
meanwhile; a Ctrl-C or an error leaves every dataset cut to ``n_samples`` and ``complete``
false, and :func:`read_run` reads what was completed.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from typing import Any, Optional, Union

import numpy as np

from .parameters import rebuild, to_json
from ..dynamics.run import UNITS
from .._progress import interrupt_deferred
from ..dynamics.result import SimulationResult
from ..signal.averaging import Welch, WelchAccumulator, WelchSpectrum

PathLike = Union[str, "os.PathLike[str]"]
#: Rows per HDF5 chunk: 256 kB per dataset, large enough for fast appends.
H5_CHUNK_ROWS = 1 << 15


def _h5py() -> Any:
    try:
        import h5py
    except ImportError:
        raise ImportError("out=... needs h5py: pip install h5py (or gearcore-dynamics[io])") from None
    return h5py


@dataclass(frozen=True)
class StoredRun:
    """What ``simulate(..., out=path)`` returns: where the record is and what it holds.

    Attributes
    ----------
    path : str
    n_samples : int
        Samples written.
    fs : float
        Output sampling rate, Hz.
    spectrum : WelchSpectrum or None
        The accumulated spectrum, when asked for (also in the file).
    """

    path: str
    n_samples: int
    fs: float
    spectrum: Optional[WelchSpectrum] = None

    def load(self) -> SimulationResult:
        """The record, read into memory (:func:`read_run`)."""
        return read_run(self.path)


def write_run(path: PathLike, stream: Any, accumulator: Optional[WelchAccumulator], parameters: dict,
              progress: bool) -> StoredRun:
    """Run ``stream`` (a :class:`gearcore.dynamics.streaming.Stream`) into an HDF5 file at ``path``."""
    h5py = _h5py()
    from .. import __version__

    path = os.fspath(path)
    run = stream.run
    names = ("t",) + stream.names
    with h5py.File(path, "w") as f:
        attrs = dict(format="gearcore-run", gearcore_version=__version__, parameters=to_json(parameters),
                     fs=stream.fs, substeps=run.substeps, decimate=stream.decimate, antialias=stream.antialias,
                     discard=run.n_discard / run.fs, static_deflection=run.static_deflection,
                     mesh_frequency=run.pair.mesh_frequency(run.speed_rpm), model=run.model,
                     noise=json.dumps(stream.noise), seed=-1 if stream.seed is None else stream.seed,
                     n_samples=0, complete=False)
        f.attrs.update(attrs)
        rows = max(1, min(H5_CHUNK_ROWS, stream.n_samples))
        for name in names:
            dataset = f.create_dataset(name, shape=(0,), maxshape=(None,), dtype="f8", chunks=(rows,))
            dataset.attrs["units"] = "s" if name == "t" else UNITS[name]
        f.flush()
        written = 0
        try:
            for chunk in stream.chunks(progress):
                m = chunk["t"].size
                with interrupt_deferred():
                    for name in names:
                        f[name].resize((written + m,))
                        f[name][written:] = chunk[name]
                    written += m
                    f.attrs["n_samples"] = written
                    if accumulator is not None:
                        accumulator.update(chunk[accumulator.settings.signal])
                    f.flush()
            f.attrs["complete"] = True
        finally:
            # A chunk cut short (an error inside the block) is dropped: the file holds the
            # completed chunks, and says so.
            for name in names:
                if f[name].shape[0] != written:
                    f[name].resize((written,))
            spectrum = None
            if accumulator is not None and accumulator.segments:
                spectrum = accumulator.result()
                _write_spectrum(f, spectrum)
    return StoredRun(path=path, n_samples=written, fs=stream.fs, spectrum=spectrum)


def _write_spectrum(f: Any, spectrum: WelchSpectrum) -> None:
    group = f.require_group("spectrum")
    for name in ("f", "pxx", "quefrency", "cepstrum"):
        if name in group:
            del group[name]
        group[name] = getattr(spectrum, name)
    group["f"].attrs["units"] = "Hz"
    group["quefrency"].attrs["units"] = "s"
    group.attrs["settings"] = to_json(spectrum.settings)
    group.attrs["segments"] = spectrum.segments


def read_run(path: PathLike) -> SimulationResult:
    """Read a run written by ``simulate(..., out=path)``, complete or interrupted.

    Parameters
    ----------
    path : str or PathLike

    Returns
    -------
    SimulationResult
        The completed samples; a callable torque reads back as its description (a dict).

    Examples
    --------
    >>> import tempfile, os, gearcore
    >>> path = os.path.join(tempfile.mkdtemp(), "run.h5")
    >>> stored = gearcore.simulate(duration=0.01, out=path)
    >>> bool(np.array_equal(read_run(path).q, gearcore.simulate(duration=0.01).q))
    True
    """
    h5py = _h5py()
    with h5py.File(os.fspath(path), "r") as f:
        if f.attrs.get("format") != "gearcore-run":
            raise ValueError(f"path: {os.fspath(path)!r} is not a gearcore run file")
        n = int(f.attrs["n_samples"])
        arrays = {name: f[name][:n] for name in ("t",) + tuple(UNITS) if name in f}
        p = rebuild(json.loads(f.attrs["parameters"]))
        spectrum = None
        if "spectrum" in f:
            g = f["spectrum"]
            settings = rebuild(json.loads(g.attrs["settings"]))
            assert isinstance(settings, Welch)
            spectrum = WelchSpectrum(f=g["f"][:], pxx=g["pxx"][:], quefrency=g["quefrency"][:],
                                     cepstrum=g["cepstrum"][:], segments=int(g.attrs["segments"]), settings=settings)
        seed = int(f.attrs["seed"])
        return SimulationResult(
            t=arrays["t"], q=arrays["q"], velocity=arrays["velocity"], acceleration=arrays["acceleration"],
            stiffness=arrays["stiffness"], mesh_force=arrays["mesh_force"], fs=float(f.attrs["fs"]),
            static_deflection=float(f.attrs["static_deflection"]), pair=p["pair"], stiffness_model=p["stiffness"],
            defects=tuple(p["defects"]), speed_rpm=p["speed_rpm"], torque=p["torque"],
            damping_ratio=p["damping_ratio"], damping=p["damping"], model=p["model"],
            substeps=int(f.attrs["substeps"]), discard=float(f.attrs["discard"]), decimate=int(f.attrs["decimate"]),
            antialias=bool(f.attrs["antialias"]), noise=json.loads(f.attrs["noise"]),
            seed=None if seed < 0 else seed, spectrum=spectrum,
            method=p.get("method", "newmark"), start=p.get("start", "static"),
            **{name: arrays.get(name) for name in ("theta1", "theta2", "omega1", "omega2")},
        )
