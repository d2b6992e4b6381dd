"""Power spectrum and zoom spectrum of sampled signals (MODEL.md section 5).

The power spectrum is the one-sided periodogram with ``scipy.signal.periodogram``'s
conventions, so that its numbers can be compared with scipy's. For a segment x_j (j < m) with
the trend removed and a window w_j applied,

    X_k = sum_j w_j x_j exp(-2 pi i j k / nfft),   f_k = k fs / nfft,   k = 0 .. nfft // 2
    S_k = g_k |X_k|^2 / (fs sum w^2)   ("density", units^2/Hz)
    S_k = g_k |X_k|^2 / (sum w)^2      ("spectrum", units^2: a sine of amplitude A reads A^2/2)

with g_k = 2 except at DC and, for even nfft, the Nyquist bin (g_k = 1).

The zoom spectrum is the DFT on a fine grid inside a band, by the chirp-z transform:
Z(f) = sum_j x_j exp(-2 pi i j f / fs), like ``scipy.signal.zoom_fft``.
"""

from __future__ import annotations

from typing import Any, Optional

import numpy as np

from .. import _gearcore, _validate
from . import _signals
from ._signals import DetrendSpec, WindowSpec


def power_spectrum(
    x: Any,
    fs: float = 1.0,
    window: WindowSpec = "hann",
    detrend: DetrendSpec = "constant",
    scaling: str = "density",
    nfft: Optional[int] = None,
    axis: int = -1,
) -> tuple[np.ndarray, np.ndarray]:
    """One-sided power spectrum, the same numbers as ``scipy.signal.periodogram``.

    Parameters
    ----------
    x : array_like
        Real signal(s), float64; any number of dimensions, samples along ``axis``.
    fs : float
        Sampling rate, Hz.
    window : str, (str, float) or array_like
        ``"hann"`` (default; note that scipy's periodogram defaults to the boxcar),
        ``"hamming"``, ``"blackman"``, ``"flattop"``, ``"boxcar"``, ``("kaiser", beta)``
        (periodic forms, as scipy's ``get_window``), None for the boxcar, or one weight per
        sample of the segment.
    detrend : {"constant", "linear", False}
        Remove the mean, the least-squares line, or nothing, before the window.
    scaling : {"density", "spectrum"}
        Power spectral density (units^2/Hz) or power spectrum (units^2).
    nfft : int, optional
        Transform length: longer than the signal zero-pads, shorter keeps its first ``nfft``
        samples (scipy's rule). Default: the signal's length.
    axis : int
        Axis of the samples.

    Returns
    -------
    f : ndarray
        Frequencies ``k fs / nfft``, Hz, ``nfft // 2 + 1`` of them.
    S : ndarray
        Power spectrum, the shape of ``x`` with ``axis`` of length ``nfft // 2 + 1``.

    Examples
    --------
    >>> fs = 1000.0
    >>> t = np.arange(1000) / fs
    >>> f, S = power_spectrum(2.0 * np.sin(2 * np.pi * 50.0 * t), fs, window="boxcar", scaling="spectrum")
    >>> float(f[S.argmax()]), round(float(S.max()), 12)
    (50.0, 2.0)
    """
    fs = _validate.positive("fs", fs)
    signals = _signals.signals("x", x, axis)
    _validate.choice("scaling", scaling, ("density", "spectrum"))
    nfft = _signals.length("nfft", nfft, signals.n)
    weights = _signals.window(window, min(signals.n, nfft))
    values = _gearcore.periodogram(signals.data, fs, weights, _signals.detrend(detrend), scaling, nfft)
    return np.fft.rfftfreq(nfft, 1.0 / fs), signals.restore(values)


def zoom_spectrum(
    x: Any,
    fs: float,
    f_lo: float,
    f_hi: float,
    n: Optional[int] = None,
    *,
    endpoint: bool = False,
    axis: int = -1,
) -> tuple[np.ndarray, np.ndarray]:
    """The DFT of ``x`` on ``n`` frequencies from ``f_lo`` to ``f_hi``, by the chirp-z transform.

    Equals ``scipy.signal.zoom_fft(x, [f_lo, f_hi], m=n, fs=fs, endpoint=endpoint, axis=axis)``:
    ``Z(f) = sum_j x_j exp(-2 pi i j f / fs)``, unnormalised and complex. The resolution is
    not limited by the record: the grid interpolates the record's spectrum, whose true
    resolution stays ``fs / len(x)``.

    Parameters
    ----------
    x : array_like
        Real signal(s), samples along ``axis``.
    fs : float
        Sampling rate, Hz.
    f_lo, f_hi : float
        The band, Hz, ``f_lo < f_hi`` (any real values; frequencies alias modulo fs).
    n : int, optional
        Number of frequencies (default: the signal's length).
    endpoint : bool
        Include ``f_hi`` as the last frequency (then ``n >= 2``).
    axis : int
        Axis of the samples.

    Returns
    -------
    f : ndarray
        The frequencies, Hz: ``np.linspace(f_lo, f_hi, n, endpoint=endpoint)``.
    Z : ndarray of complex
        The spectrum; for a power spectral density as ``power_spectrum``'s with the boxcar,
        use ``2 |Z|^2 / (fs len(x))``.

    Examples
    --------
    The paper's zoom on [176, 226] Hz around the mesh frequency (201.7 Hz):

    >>> fs = 20_000.0
    >>> t = np.arange(40_000) / fs
    >>> f, Z = zoom_spectrum(np.cos(2 * np.pi * 201.667 * t), fs, 176.0, 226.0, 501, endpoint=True)
    >>> round(float(f[np.abs(Z).argmax()]), 1)
    201.7
    """
    fs = _validate.positive("fs", fs)
    f_lo = _validate.real("f_lo", f_lo)
    f_hi = _validate.real("f_hi", f_hi)
    if f_lo >= f_hi:
        raise ValueError(f"f_lo: expected f_lo < f_hi, got [{f_lo}, {f_hi}]")
    if not isinstance(endpoint, (bool, np.bool_)):
        raise TypeError(f"endpoint: expected a bool, got {type(endpoint).__name__}")
    signals = _signals.signals("x", x, axis)
    n = _signals.length("n", n, signals.n)
    if endpoint and n < 2:
        raise ValueError(f"n: expected at least 2 frequencies with endpoint=True, got {n}")
    values = _gearcore.zoom_fft(signals.data, fs, f_lo, f_hi, n, bool(endpoint))
    return np.linspace(f_lo, f_hi, n, endpoint=bool(endpoint)), signals.restore(values)
