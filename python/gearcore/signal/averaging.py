"""Welch's averaged power spectrum, of a whole signal or accumulated while a run streams, and
its power cepstrum.

Conventions of ``scipy.signal.welch`` (the numbers compare with it to rounding): segments of
``nperseg`` samples every ``nperseg - noverlap``, each detrended, multiplied by a window w,
zero-padded to ``nfft`` and transformed; the one-sided estimate averages ``|X|^2`` over the
segments (mean, or median over its bias) and scales it by

- ``"density"``:  2 / (fs sum w^2)  (unit^2 / Hz),
- ``"spectrum"``: 2 / (sum w)^2      (unit^2),

without the factor 2 at 0 Hz and, for even nfft, at fs / 2. Samples after the last complete
segment are not used (as scipy). One Rust kernel (``rust/src/spectral/welch.rs``) computes
both :func:`welch` and :class:`WelchAccumulator`: it takes the samples as they come and adds
the segments in time order, so the result does not depend on how the signal was cut into
chunks, to the bit.

Power cepstrum (paper eq. 15, docs/theory.md section 5): C(tau) = IFFT{ ln S(f) } of the two-sided
power spectrum S (the one-sided estimate with its factor 2 undone), quefrency tau = j / fs in
seconds, natural log, numpy's IFFT normalisation (1/N). The DC bin, rounding noise once the
mean is removed, takes the value of its neighbour, and every bin is floored at
``floor * max(S)`` so that the log stays finite: the rules of :func:`power_cepstrum`. No extra
window is applied (the segments' window is already in S).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Optional

import numpy as np

from .. import _gearcore, _validate
from . import _signals
from ._signals import DetrendSpec, WindowSpec
from .cepstrum import POWER_FLOOR


def welch(
    x: Any,
    fs: float = 1.0,
    window: WindowSpec = "hann",
    nperseg: Optional[int] = None,
    noverlap: Optional[int] = None,
    nfft: Optional[int] = None,
    detrend: DetrendSpec = "constant",
    scaling: str = "density",
    axis: int = -1,
    average: str = "mean",
) -> tuple[np.ndarray, np.ndarray]:
    """Welch's power spectral density estimate, the same numbers as ``scipy.signal.welch``.

    Parameters
    ----------
    x : array_like
        Real signal(s), float64; any number of dimensions, samples along ``axis``.
    fs : float
        Sampling rate, Hz.
    window : str, (str, float) or array_like
        ``"hann"`` (default, scipy.signal.welch's: a segment's edges would otherwise leak a
        strong line over the whole band), ``"hamming"``, ``"blackman"``, ``"flattop"``,
        ``"boxcar"`` or None, ``("kaiser", beta)`` (periodic forms, as scipy's
        ``get_window``), or ``nperseg`` weights.
    nperseg : int, optional
        Samples per segment. Default: the length of an array ``window``, else 256, capped at
        the signal's length (a larger value given explicitly is capped too, with scipy's
        warning).
    noverlap : int, optional
        Samples shared by consecutive segments, < nperseg. Default ``nperseg // 2``.
    nfft : int, optional
        Transform length, >= nperseg (zero padding). Default ``nperseg``.
    detrend : {"constant", "linear", False}
        Removed from each segment before the window.
    scaling : {"density", "spectrum"}
        Power spectral density (units^2/Hz) or power spectrum (units^2).
    axis : int
        Axis of the samples.
    average : {"mean", "median"}
        How the segments' periodograms are combined; the median (divided by its bias for
        chi^2 bins, as scipy) resists transients such as impacts.

    Returns
    -------
    f : ndarray
        Frequencies ``k fs / nfft``, Hz, ``nfft // 2 + 1`` of them.
    Pxx : ndarray
        The estimate, the shape of ``x`` with ``axis`` of length ``nfft // 2 + 1``.

    Examples
    --------
    A sine of amplitude 2 reads 2^2 / 2 on its bin with the spectrum scaling:

    >>> fs = 1000.0
    >>> t = np.arange(10_000) / fs
    >>> f, P = welch(2.0 * np.sin(2 * np.pi * 125.0 * t), fs, nperseg=512, scaling="spectrum")
    >>> float(f[P.argmax()]), round(float(P.max()), 9)
    (125.0, 2.0)
    """
    fs = _validate.positive("fs", fs)
    signals = _signals.signals("x", x, axis)
    _validate.choice("scaling", scaling, ("density", "spectrum"))
    _validate.choice("average", average, ("mean", "median"))
    named = (
        window is None
        or isinstance(window, str)
        or (isinstance(window, tuple) and bool(window) and isinstance(window[0], str))
    )
    if named:
        if nperseg is None:
            nperseg = min(256, signals.n)
        else:
            nperseg = _validate.integer("nperseg", nperseg, 1)
            if nperseg > signals.n:
                _validate.warn(
                    f"nperseg = {nperseg} is greater than input length = {signals.n}, using nperseg = {signals.n}"
                )
                nperseg = signals.n
        weights = _signals.window(window, nperseg)
    else:
        weights = _validate.float_array("window", window, 1)
        if nperseg is None:
            nperseg = weights.shape[0]
        nperseg = _validate.integer("nperseg", nperseg, 1)
        if weights.shape[0] != nperseg:
            raise ValueError(f"window: expected nperseg = {nperseg} weights, got {weights.shape[0]}")
        if nperseg > signals.n:
            raise ValueError(f"window: expected at most the signal's {signals.n} weights, got {nperseg}")
    noverlap = nperseg // 2 if noverlap is None else _validate.integer("noverlap", noverlap, 0)
    if noverlap >= nperseg:
        raise ValueError(f"noverlap: expected a value < nperseg = {nperseg}, got {noverlap}")
    nfft = nperseg if nfft is None else _validate.integer("nfft", nfft, 1)
    if nfft < nperseg:
        raise ValueError(f"nfft: expected a transform length >= nperseg = {nperseg}, got {nfft}")
    values = _gearcore.welch(
        signals.data, fs, weights, nperseg, noverlap, nfft, _signals.detrend(detrend), scaling, average
    )
    return np.fft.rfftfreq(nfft, 1.0 / fs), signals.restore(values)


@dataclass(frozen=True)
class Welch:
    """What to accumulate: the Welch spectrum of one recorded quantity.

    Parameters
    ----------
    nperseg : int
        Samples per segment (>= 2); the frequency resolution is fs / nperseg.
    noverlap : int, optional
        Samples shared by consecutive segments, default nperseg // 2.
    window : str or (str, float)
        A window name or ``("kaiser", beta)``, as :func:`welch` takes them (not weights: the
        settings are stored with a run as JSON). Default "hann", as :func:`welch` and
        scipy.signal.welch.
    scaling : {"density", "spectrum"}
    signal : str
        The quantity analysed: "q" (default), "acceleration", "velocity", "mesh_force", ...
    floor : float
        Floor of the spectrum before its log, as a fraction of its maximum, in (0, 1); the
        default of :func:`gearcore.power_cepstrum`, 1e-16 (160 dB).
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
        if not (isinstance(self.window, str) or isinstance(self.window, tuple)):
            raise TypeError(f"window: expected a window name or ('kaiser', beta), got {type(self.window).__name__}")
        _signals.window(self.window, self.nperseg)  # the rules of welch(), in one place
        _validate.choice("scaling", self.scaling, ("density", "spectrum"))
        if not isinstance(self.signal, str):
            raise TypeError(f"signal: expected the name of a recorded quantity, got {type(self.signal).__name__}")
        _signals.floor(self.floor)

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


def cepstrum_of_spectrum(pxx: Any, fs: float, nfft: int, floor: float = POWER_FLOOR) -> tuple[np.ndarray, np.ndarray]:
    """Power cepstrum of a one-sided power spectrum of an ``nfft``-point transform:
    ``(quefrency in s, C)``.

    The rules of :func:`gearcore.power_cepstrum` (module docstring) applied to a spectrum
    averaged over segments, such as :func:`welch` returns; a spectrum of zeros gives zeros.

    Examples
    --------
    >>> fs, n = 1000.0, 256
    >>> t = np.arange(4096) / fs
    >>> f, P = welch(np.sin(2 * np.pi * 50 * t) + np.sin(2 * np.pi * 100 * t), fs, nperseg=n)
    >>> tau, c = cepstrum_of_spectrum(P, fs, n)
    >>> tau.size, bool(np.all(np.isfinite(c)))
    (256, True)
    """
    fs = _validate.positive("fs", fs)
    s = _validate.float_array("pxx", pxx, 1)
    nfft = _validate.integer("nfft", nfft, 2)
    if s.size != nfft // 2 + 1:
        raise ValueError(f"pxx: expected nfft // 2 + 1 = {nfft // 2 + 1} values, got {s.size}")
    cepstrum = _gearcore.power_cepstrum_of_spectrum(np.ascontiguousarray(s), nfft, _signals.floor(floor))
    return np.arange(nfft) / fs, cepstrum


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
        weights = _signals.window(settings.window, settings.nperseg)
        self._state = _gearcore.WelchState(
            self.fs, weights, settings.nperseg, settings.overlap, None, "constant", settings.scaling, "mean"
        )

    @property
    def segments(self) -> int:
        """Segments averaged so far."""
        return int(self._state.segments)

    def update(self, x: Any) -> None:
        """Add the next samples of the signal."""
        if np.size(x) == 0:
            return
        self._state.update(np.ascontiguousarray(_validate.float_array("x", x, 1)))

    def pxx(self) -> np.ndarray:
        """The one-sided estimate so far (zeros before the first complete segment)."""
        return self._state.estimate()

    def spectrum(self) -> tuple[np.ndarray, np.ndarray]:
        """(f in Hz, one-sided estimate), as scipy.signal.welch returns them."""
        return np.fft.rfftfreq(self.settings.nperseg, 1.0 / self.fs), self.pxx()

    def result(self) -> WelchSpectrum:
        """Spectrum and cepstrum so far."""
        if self.segments == 0:
            raise ValueError(f"nperseg: the signal is shorter than one segment ({self.settings.nperseg} samples)")
        f, pxx = self.spectrum()
        quefrency, cepstrum = cepstrum_of_spectrum(pxx, self.fs, self.settings.nperseg, self.settings.floor)
        return WelchSpectrum(
            f=f, pxx=pxx, quefrency=quefrency, cepstrum=cepstrum, segments=self.segments, settings=self.settings
        )
