"""Cepstra, liftering and cepstral editing (docs/theory.md section 5, paper eq. 15).

Definitions (natural logarithm, inverse DFT normalised by 1/n as numpy's ``ifft``):

    power cepstrum     c = IDFT{ ln S },  S the two-sided periodogram of x (mean removed)
    real cepstrum      c = IDFT{ ln |DFT(x, n)| }                      (MATLAB ``rceps``)
    complex cepstrum   c = IDFT{ ln |X| + i (unwrapped phase - 2 pi nd k / n) }  (``cceps``)

Quefrency ``tau_j = j / fs`` is in seconds. A component that repeats every T seconds (a
shaft's rotation, the mesh period) gives peaks, "rahmonics", at T, 2T, 3T...

Choices that change the numbers, stated so that results can be compared:

* Floor: bins below ``floor`` times the largest are raised to it before the logarithm
  (S for the power cepstrum, default 1e-16; |X| for the others, default 1e-8; both 160 dB
  below the peak), so exact zeros give a finite cepstrum. Simulated gear signals reach
  10^-11.5 of their peak power and are not touched.
* Power cepstrum: once the mean is removed (any ``detrend``), the DC bin of S is rounding
  noise and takes the value of its neighbour S_1; left in, it would shift every coefficient
  by (ln S_0 - ln S_1) / n, an amount that differs between implementations. The window
  (none by default) changes every coefficient; the scaling and fs multiply S by a constant,
  which only moves c_0.
* Complex cepstrum: the delay ``nd`` is the winding number of the phase (MATLAB's ``nd`` for
  even n; for odd n MATLAB's rule is not an integer delay and its round trip is not exact).
  MATLAB's ``nd`` is the delay *added* to x: a pulse at sample d gives ``nd = -d``. A signal
  with a negative sum has phase pi at DC, which a real cepstrum cannot carry: its cepstrum is
  that of -x and :func:`inverse_complex_cepstrum` returns -x.
"""

from __future__ import annotations

import numbers
from collections.abc import Sequence
from typing import Any, Optional, Union

import numpy as np

from .. import _gearcore, _validate
from . import _signals
from ._signals import DetrendSpec, WindowSpec

#: Default floor of the power cepstrum, a fraction of the largest bin of S (160 dB).
POWER_FLOOR = 1e-16
#: Default floor of the real and complex cepstra, a fraction of the largest |X_k| (160 dB).
AMPLITUDE_FLOOR = 1e-8

Family = tuple[float, int, float]


def power_cepstrum(
    x: Any,
    fs: float = 1.0,
    window: WindowSpec = None,
    detrend: DetrendSpec = "constant",
    axis: int = -1,
    *,
    scaling: str = "density",
    floor: float = POWER_FLOOR,
    threads: Optional[int] = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Power cepstrum, the paper's definition: inverse DFT of the natural log of the power
    spectrum.

    Parameters
    ----------
    x : array_like
        Real signal(s), samples along ``axis``; at least 2 samples when a trend is removed.
    fs : float
        Sampling rate, Hz.
    window : str, (str, float), array_like or None
        As in :func:`power_spectrum`. Default None (the boxcar), as the paper's cepstra and as
        :func:`power_spectrum` (scipy.signal.periodogram's default): the cepstrum of the
        periodogram, whose window would change every coefficient.
    detrend : {"constant", "linear", False}
        Trend removed before the window. With a trend removed the DC bin takes its
        neighbour's value (module notes).
    axis : int
        Axis of the samples.
    scaling : {"density", "spectrum"}
        Normalisation of S; it only changes c[0], by the logarithm of the factor.
    floor : float
        Bins of S below ``floor * max(S)`` are raised to it; in (0, 1).
    threads : int, optional
        Threads for each signal: a signal of 2^17 samples or more whose length is divisible
        by 4 has its transforms split in two halves that run at once (at most 2 threads are
        used). The result is the same bit for bit. Default: 2 where the process may use two
        cores or more.

    Returns
    -------
    tau : ndarray
        Quefrencies ``j / fs``, s, one per sample.
    c : ndarray
        The cepstrum, shaped like ``x``. It is even, ``c[j] = c[n - j]``: the second half
        holds the negative quefrencies.

    Examples
    --------
    An echo of half the amplitude after 0.1 s: ln|1 + a e^(-i w T)|^2 has the coefficients
    a, -a^2/2, a^3/3... at T, 2T, 3T:

    >>> x = np.random.default_rng(0).normal(size=10_000)
    >>> tau, c = power_cepstrum(x + 0.5 * np.roll(x, 100), fs=1000.0)
    >>> float(tau[1 + np.argmax(c[1:5000])]), np.round(c[[100, 200]], 2).tolist()
    (0.1, [0.5, -0.12])
    """
    fs = _validate.positive("fs", fs)
    signals = _signals.signals("x", x, axis)
    _validate.choice("scaling", scaling, ("density", "spectrum"))
    trend = _signals.detrend(detrend)
    if trend != "none" and signals.n < 2:
        raise ValueError(f"x: expected at least 2 samples with detrend={detrend!r}, got {signals.n}")
    weights = _signals.window(window, signals.n)
    floor = _signals.floor(floor)
    threads = _validate.count_or_cores("threads", threads)
    values, tau = _gearcore.power_cepstrum(signals.data, fs, weights, trend, scaling, floor, threads)
    return tau, signals.restore(values)


def real_cepstrum(
    x: Any, fs: float = 1.0, n: Optional[int] = None, axis: int = -1, *, floor: float = AMPLITUDE_FLOOR
) -> tuple[np.ndarray, np.ndarray]:
    """Real cepstrum ``real(ifft(log(abs(fft(x, n)))))``, MATLAB's ``rceps``, and its quefrencies.

    Parameters
    ----------
    x : array_like
        Real signal(s), samples along ``axis``.
    fs : float
        Sampling rate, Hz (it only scales the quefrency axis).
    n : int, optional
        Transform length: zero-pads or truncates (default: the signal's length).
    axis : int
        Axis of the samples.
    floor : float
        Bins with ``|X| < floor * max|X|`` are raised to it before the logarithm.

    Returns
    -------
    quefrency : ndarray
        ``j / fs``, s, ``n`` of them.
    c : ndarray
        The cepstrum (dimensionless), ``n`` values along ``axis``.

    Examples
    --------
    An echo of 0.5 at lag 5: half of a, -a^2/2, ... at 5, 10, ..., mirrored at n - 5, ...

    >>> tau, c = real_cepstrum([1.0, 0.0, 0.0, 0.0, 0.0, 0.5], n=64)
    >>> np.round(c[[5, 10, 59]], 6).tolist(), float(tau[5])
    ([0.25, -0.0625, 0.25], 5.0)
    """
    fs = _validate.positive("fs", fs)
    signals = _signals.signals("x", x, axis)
    n = _signals.length("n", n, signals.n)
    c = _gearcore.real_cepstrum(signals.data, n, _signals.floor(floor))
    return np.arange(n) / fs, signals.restore(c)


def complex_cepstrum(
    x: Any, fs: float = 1.0, n: Optional[int] = None, axis: int = -1, *, floor: float = AMPLITUDE_FLOOR
) -> tuple[np.ndarray, np.ndarray, Union[int, np.ndarray]]:
    """Complex cepstrum, its quefrencies and the removed delay, MATLAB's ``[c, nd] = cceps(x, n)``.

    Parameters
    ----------
    x : array_like
        Real signal(s), samples along ``axis``.
    fs : float
        Sampling rate, Hz (it only scales the quefrency axis).
    n : int, optional
        Transform length: zero-pads or truncates (default: the signal's length).
    axis : int
        Axis of the samples.
    floor : float
        Bins with ``|X| < floor * max|X|`` are raised to it before the logarithm.

    Returns
    -------
    quefrency : ndarray
        ``j / fs``, s, ``n`` of them.
    c : ndarray
        The complex cepstrum (real-valued), ``n`` values along ``axis``.
    nd : int or ndarray of int
        The circular delay, in samples, added to ``x`` to remove its linear phase (one per
        signal for several signals). ``(c, nd)`` is what :func:`inverse_complex_cepstrum`
        takes back, so the axis comes first and the pair stays together.

    Notes
    -----
    A signal whose sum is negative gives the cepstrum of -x (module notes).

    Examples
    --------
    ``2 z^-2 (1 + 0.5 z^-1)``: a delay of 2 samples (removed as nd = -2), the gain ln 2 at
    c[0], then 0.5, -0.5^2/2, 0.5^3/3 (zero-padded to 64 points so that the phase is sampled
    finely enough to unwrap):

    >>> tau, c, nd = complex_cepstrum([0.0, 0.0, 2.0, 1.0], n=64)
    >>> nd, np.round(c[:4], 6).tolist()
    (-2, [0.693147, 0.5, -0.125, 0.041667])
    """
    fs = _validate.positive("fs", fs)
    signals = _signals.signals("x", x, axis)
    n = _signals.length("n", n, signals.n)
    c, nd = _gearcore.complex_cepstrum(signals.data, n, _signals.floor(floor))
    delays = nd.reshape(signals.lead)
    return np.arange(n) / fs, signals.restore(c), int(delays) if delays.ndim == 0 else delays


def inverse_complex_cepstrum(c: Any, nd: Any, axis: int = -1) -> np.ndarray:
    """The signal of a complex cepstrum, MATLAB's ``icceps(c, nd)``.

    Parameters
    ----------
    c : array_like
        Complex cepstrum (or cepstra), values along ``axis``.
    nd : int or array_like of int
        The delay(s) that :func:`complex_cepstrum` returned, one per cepstrum.
    axis : int
        Axis of the quefrencies.

    Returns
    -------
    ndarray
        The signal(s), shaped like ``c``.

    Examples
    --------
    >>> x = np.array([1.0, -0.4, 0.3, 0.2])
    >>> tau, c, nd = complex_cepstrum(x)
    >>> bool(np.allclose(inverse_complex_cepstrum(c, nd), x))
    True
    """
    signals = _signals.signals("c", c, axis)
    delays = np.asarray(nd)
    if delays.dtype == bool or not np.issubdtype(delays.dtype, np.integer):
        raise TypeError(f"nd: expected integer delays, got {delays.dtype}")
    if delays.shape != signals.lead:
        raise ValueError(f"nd: expected one delay per cepstrum, shape {signals.lead}, got {delays.shape}")
    flat = np.ascontiguousarray(delays.reshape(-1), dtype=np.int64)
    return signals.restore(_gearcore.inverse_complex_cepstrum(signals.data, flat))


def _families(remove: Sequence[Family]) -> list[Family]:
    families = []
    if isinstance(remove, tuple) and len(remove) == 3 and isinstance(remove[0], numbers.Real):
        remove = [remove]  # one family given without its list
    for item in remove:
        try:
            period, count, width = item
        except (TypeError, ValueError):
            raise TypeError(f"remove: expected (period, count, width) items, got {item!r}") from None
        families.append(
            (
                _validate.positive("period", period),
                _validate.integer("count", count, 1),
                _validate.non_negative("width", width),
            )
        )
    return families


def _keep_below(value: Optional[float]) -> Optional[float]:
    return None if value is None else _validate.non_negative("keep_below", value)


def lifter(
    tau: Any,
    c: Any,
    remove: Sequence[Family] = (),
    *,
    keep_below: Optional[float] = None,
    axis: int = -1,
) -> np.ndarray:
    """Cepstral editing: a copy of ``c`` with families of rahmonics removed.

    Parameters
    ----------
    tau : array_like
        Quefrencies of ``c``, s: ``j / fs``, as returned with the cepstrum.
    c : array_like
        A power or real cepstrum (full length: both halves are edited alike, which keeps the
        edited log spectrum real).
    remove : sequence of (period, count, width)
        Each family zeroes the coefficients within ``width / 2`` of ``k * period``,
        k = 1 .. count (s), and always the one nearest to each multiple. E.g. the wheel's
        family ``(1 / f2, 10, 2e-3)``.
    keep_below : float, optional
        Also zero every quefrency above this one, s (a short-pass lifter).
    axis : int
        Axis of the quefrencies.

    Returns
    -------
    ndarray
        The edited cepstrum. c[0], the mean log level, is never removed.

    Examples
    --------
    >>> tau = np.arange(8) / 4.0
    >>> lifter(tau, np.ones(8), [(0.5, 1, 0.0)]).tolist()
    [1.0, 1.0, 0.0, 1.0, 1.0, 1.0, 0.0, 1.0]
    """
    signals = _signals.signals("c", c, axis)
    dt = _step(tau, signals.n)
    values = _gearcore.lifter(signals.data, dt, _families(remove), _keep_below(keep_below))
    return signals.restore(values)


def _step(tau: Any, n: int) -> float:
    tau = _validate.float_array("tau", tau, 1)
    if tau.shape[0] != n:
        raise ValueError(f"tau: expected {n} quefrencies (one per coefficient), got {tau.shape[0]}")
    if n < 2 or tau[0] != 0.0:
        raise ValueError("tau: expected the quefrencies j / fs of a cepstrum (starting at 0, at least 2)")
    dt = float(tau[1])
    if dt <= 0.0 or not np.allclose(np.diff(tau), dt, rtol=1e-9, atol=0.0):
        raise ValueError("tau: expected evenly spaced increasing quefrencies j / fs")
    return dt


def cepstral_edit(
    x: Any,
    fs: float = 1.0,
    remove: Sequence[Family] = (),
    *,
    keep_below: Optional[float] = None,
    floor: float = AMPLITUDE_FLOOR,
    axis: int = -1,
) -> np.ndarray:
    """The time signal after editing its real cepstrum: remove families of rahmonics from the
    log amplitude spectrum, keep the phase, transform back.

    The route of the cepstral editing procedure used in condition monitoring: remove the
    wheel's family (1/f2 and its multiples) and what is left shows the pinion's alone.

    Parameters
    ----------
    x : array_like
        Real signal(s), samples along ``axis``.
    fs : float
        Sampling rate, Hz (periods and widths are in s).
    remove, keep_below :
        As in :func:`lifter`.
    floor : float
        Floor of |X| before the logarithm, as in :func:`real_cepstrum`; floored bins keep
        their own amplitude when nothing is edited there.
    axis : int
        Axis of the samples.

    Returns
    -------
    ndarray
        The edited signal(s), shaped like ``x``. With nothing removed, ``x`` to rounding.

    Examples
    --------
    An echo at 20 ms in a 1 kHz record removed by its rahmonics:

    >>> x = np.random.default_rng(1).normal(size=4000)
    >>> echoed = x + 0.5 * np.roll(x, 20)
    >>> edited = cepstral_edit(echoed, 1000.0, [(0.020, 50, 0.0)])
    >>> bool(abs(np.corrcoef(edited, x)[0, 1]) > abs(np.corrcoef(echoed, x)[0, 1]))
    True
    """
    fs = _validate.positive("fs", fs)
    signals = _signals.signals("x", x, axis)
    values = _gearcore.cepstral_edit(
        signals.data, 1.0 / fs, _families(remove), _keep_below(keep_below), _signals.floor(floor)
    )
    return signals.restore(values)
