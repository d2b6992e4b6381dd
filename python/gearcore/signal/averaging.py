"""Welch-averaged power spectrum accumulated while a run streams, and its power cepstrum.

Conventions of scipy.signal.averaging (so that results compare with it): segments of ``nperseg``
samples every ``nperseg - noverlap``, each with its mean removed (detrend="constant"),
multiplied by a periodic window w, transformed by a real FFT; the one-sided estimate
averages |X|^2 over the segments and scales it by

- ``"density"``:  2 / (fs sum w^2)  (unit^2 / Hz),
- ``"spectrum"``: 2 / (sum w)^2      (unit^2),

without the factor 2 at 0 Hz and, for even nperseg, at fs / 2. Samples after the last
complete segment are not used (as scipy). Segments are added one by one in time order, so the
result does not depend on how the signal was cut into chunks.

Power cepstrum (paper eq. 15, MODEL.md section 5): C(tau) = IFFT{ ln S(f) } of the two-sided
power spectrum S (the one-sided estimate with its factor 2 undone), quefrency tau = n / fs in
seconds, natural log, numpy's IFFT normalisation (1/N). The DC bin, rounding noise once the
mean is removed, takes the value of its neighbour, and every bin is floored at
``floor * max(S)`` so that the log stays finite. No extra window is applied (the segments'
window is already in S).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from .. import _validate
from .cepstrum import POWER_FLOOR

#: Windows available without scipy, periodic as scipy.signal.get_window gives them.
WINDOWS = ("hann", "hamming", "boxcar")


def periodic_window(name: str, n: int) -> np.ndarray:
    """A periodic (DFT-even) window of n samples: scipy.signal.get_window(name, n).

    Examples
    --------
    >>> np.round(periodic_window("hann", 4), 12).tolist()
    [0.0, 0.5, 1.0, 0.5]
    """
    _validate.choice("window", name, WINDOWS)
    n = _validate.integer("nperseg", n, 2)
    phase = 2.0 * np.pi * np.arange(n) / n
    if name == "hann":
        return 0.5 - 0.5 * np.cos(phase)
    if name == "hamming":
        return 0.54 - 0.46 * np.cos(phase)
    return np.ones(n)


@dataclass(frozen=True)
class Welch:
    """What to accumulate: the Welch spectrum of one recorded quantity.

    Parameters
    ----------
    nperseg : int
        Samples per segment (>= 2); the frequency resolution is fs / nperseg.
    noverlap : int, optional
        Samples shared by consecutive segments, default nperseg // 2.
    window : {"hann", "hamming", "boxcar"}
    scaling : {"density", "spectrum"}
    signal : str
        The quantity analysed: "q" (default), "acceleration", "velocity", "mesh_force", ...
    floor : float
        Floor of the spectrum before its log, as a fraction of its maximum (> 0); the default
        of :func:`gearcore.power_cepstrum`, 1e-16 (160 dB).
    """

    nperseg: int = 4096
    noverlap: Optional[int] = None
    window: str = "hann"
    scaling: str = "density"
    signal: str = "q"
    floor: float = POWER_FLOOR

    def __post_init__(self) -> None:
        _validate.integer("nperseg", self.nperseg, 2)
        if self.noverlap is not None:
            _validate.integer("noverlap", self.noverlap, 0)
            if self.noverlap >= self.nperseg:
                raise ValueError(f"noverlap: expected a value < nperseg = {self.nperseg}, got {self.noverlap}")
        _validate.choice("window", self.window, WINDOWS)
        _validate.choice("scaling", self.scaling, ("density", "spectrum"))
        if not isinstance(self.signal, str):
            raise TypeError(f"signal: expected the name of a recorded quantity, got {type(self.signal).__name__}")
        _validate.positive("floor", self.floor)

    @property
    def overlap(self) -> int:
        return self.nperseg // 2 if self.noverlap is None else self.noverlap


@dataclass(frozen=True)
class WelchSpectrum:
    """A Welch power spectrum and its power cepstrum.

    Attributes
    ----------
    f : ndarray
        Frequencies, Hz (nperseg // 2 + 1 of them).
    pxx : ndarray
        One-sided power spectral density (unit^2/Hz) or power spectrum (unit^2).
    quefrency : ndarray
        Quefrencies, s (nperseg of them).
    cepstrum : ndarray
        Power cepstrum, dimensionless (module docstring).
    segments : int
        Segments averaged.
    settings : Welch
    """

    f: np.ndarray
    pxx: np.ndarray
    quefrency: np.ndarray
    cepstrum: np.ndarray
    segments: int
    settings: Welch


def cepstrum_of_spectrum(pxx: np.ndarray, fs: float, nperseg: int, floor: float = POWER_FLOOR) -> tuple[np.ndarray, np.ndarray]:
    """Power cepstrum of a one-sided power spectrum: (quefrency in s, C).

    The conventions of :func:`gearcore.power_cepstrum` (which takes the signal and computes
    its periodogram in Rust), applied to a spectrum averaged elsewhere: the single place that
    computes it here, to move onto a Rust kernel taking a spectrum when there is one.

    Examples
    --------
    >>> fs, n = 1000.0, 256
    >>> t = np.arange(4096) / fs
    >>> acc = WelchAccumulator(fs, Welch(nperseg=n))
    >>> acc.update(np.sin(2 * np.pi * 50 * t) + np.sin(2 * np.pi * 100 * t))
    >>> tau, c = cepstrum_of_spectrum(acc.pxx(), fs, n)
    >>> tau.size, bool(np.all(np.isfinite(c)))
    (256, True)
    """
    s = _validate.float_array("pxx", pxx, 1).copy()
    nperseg = _validate.integer("nperseg", nperseg, 2)
    if s.size != nperseg // 2 + 1:
        raise ValueError(f"pxx: expected nperseg // 2 + 1 = {nperseg // 2 + 1} values, got {s.size}")
    last = s.size if nperseg % 2 else s.size - 1
    s[1:last] /= 2.0  # back to the two-sided spectrum
    s[0] = s[1]
    s = np.maximum(s, _validate.positive("floor", floor) * s.max()) if s.max() > 0 else np.ones_like(s)
    cepstrum = np.fft.irfft(np.log(s), n=nperseg)
    return np.arange(nperseg) / _validate.positive("fs", fs), cepstrum


class WelchAccumulator:
    """Welch spectrum of a signal fed in chunks of any length, in constant memory.

    Parameters
    ----------
    fs : float
        Sampling rate of the signal, Hz.
    settings : Welch

    Examples
    --------
    >>> fs = 1000.0
    >>> acc = WelchAccumulator(fs, Welch(nperseg=100))
    >>> x = np.sin(2 * np.pi * 100 * np.arange(2000) / fs)
    >>> for chunk in np.array_split(x, 7):
    ...     acc.update(chunk)
    >>> f, pxx = acc.spectrum()
    >>> float(f[np.argmax(pxx)]), acc.segments
    (100.0, 39)
    """

    def __init__(self, fs: float, settings: Welch = Welch()) -> None:
        self.fs = _validate.positive("fs", fs)
        if not isinstance(settings, Welch):
            raise TypeError(f"settings: expected a gearcore.Welch, got {type(settings).__name__}")
        self.settings = settings
        self.window = periodic_window(settings.window, settings.nperseg)
        self.step = settings.nperseg - settings.overlap
        self._sum = np.zeros(settings.nperseg // 2 + 1)
        self._pending = np.zeros(0)
        self.segments = 0

    def update(self, x: np.ndarray) -> None:
        """Add the next samples of the signal."""
        x = _validate.float_array("x", x, 1) if np.size(x) else np.zeros(0)
        data = np.concatenate([self._pending, x])
        n, start = self.settings.nperseg, 0
        while start + n <= data.size:
            segment = data[start:start + n]
            spectrum = np.fft.rfft((segment - segment.mean()) * self.window)
            self._sum += spectrum.real**2 + spectrum.imag**2
            self.segments += 1
            start += self.step
        self._pending = data[start:].copy()

    def pxx(self) -> np.ndarray:
        """The one-sided estimate so far (zeros before the first complete segment)."""
        w = self.window
        scale = 1.0 / (self.fs * np.sum(w**2)) if self.settings.scaling == "density" else 1.0 / np.sum(w) ** 2
        p = self._sum * scale / max(self.segments, 1)
        last = p.size if self.settings.nperseg % 2 else p.size - 1
        p[1:last] *= 2.0
        return p

    def spectrum(self) -> tuple[np.ndarray, np.ndarray]:
        """(f in Hz, one-sided estimate), as scipy.signal.averaging returns them."""
        return np.fft.rfftfreq(self.settings.nperseg, 1.0 / self.fs), self.pxx()

    def result(self) -> WelchSpectrum:
        """Spectrum and cepstrum so far."""
        if self.segments == 0:
            raise ValueError(f"nperseg: the signal is shorter than one segment ({self.settings.nperseg} samples)")
        f, pxx = self.spectrum()
        quefrency, cepstrum = cepstrum_of_spectrum(pxx, self.fs, self.settings.nperseg, self.settings.floor)
        return WelchSpectrum(f=f, pxx=pxx, quefrency=quefrency, cepstrum=cepstrum, segments=self.segments,
                             settings=self.settings)
