"""Shared plumbing of the analysis functions: arrays of signals along an axis, windows, options.

The Rust kernels take C-contiguous ``(rows, n)`` float64 arrays; :func:`signals` moves the
analysis axis last and flattens the others, :meth:`Signals.restore` puts a result back in the
caller's layout (a view, no copy).
"""

from __future__ import annotations

import numbers
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Optional, Union

import numpy as np

from .. import _gearcore, _validate

WindowSpec = Union[None, str, tuple[str, float], Sequence[float], np.ndarray]
DetrendSpec = Union[str, bool, None]


@dataclass(frozen=True)
class Signals:
    """Signals laid out for a kernel: ``data`` is (rows, n); ``lead`` the other axes' shape."""

    data: np.ndarray
    lead: tuple[int, ...]
    axis: int

    @property
    def n(self) -> int:
        return int(self.data.shape[1])

    def restore(self, values: np.ndarray) -> np.ndarray:
        """A (rows, m) result in the caller's layout, the analysis axis where it was."""
        return np.moveaxis(values.reshape(self.lead + (values.shape[-1],)), -1, self.axis)


def signals(name: str, x: Any, axis: Any) -> Signals:
    """Check an array of real signals (any dimension >= 1) and the axis along which they run.

    NaN and infinity are left to the kernels, which report them naming ``x`` without the
    extra pass and temporary array that a check here would cost.
    """
    array = _validate.real_array(name, x)
    if array.ndim == 0:
        raise ValueError(f"{name}: expected an array of samples, got a scalar")
    if isinstance(axis, bool) or not isinstance(axis, numbers.Integral):
        raise TypeError(f"axis: expected an integer, got {type(axis).__name__}")
    axis = int(axis)
    if not -array.ndim <= axis < array.ndim:
        raise ValueError(f"axis: expected an axis of an array of {array.ndim} dimension(s), got {axis}")
    axis %= array.ndim
    if array.shape[axis] == 0:
        raise ValueError(f"{name}: expected at least one sample along axis {axis}, got shape {array.shape}")
    if array.size == 0:
        raise ValueError(f"{name}: expected a non-empty array, got shape {array.shape}")
    moved = np.moveaxis(array, axis, -1)
    data = np.ascontiguousarray(moved.reshape(-1, moved.shape[-1]), dtype=np.float64)
    return Signals(data=data, lead=moved.shape[:-1], axis=axis)


def window(value: WindowSpec, n: int) -> Optional[np.ndarray]:
    """The periodic window of ``n`` samples that ``value`` names (None for the boxcar).

    ``value`` is a name (``"hann"``, ``"hamming"``, ``"blackman"``, ``"flattop"``,
    ``"boxcar"``), ``("kaiser", beta)``, or the weights themselves. The named windows are
    computed in Rust (``rust/src/spectral/windows.rs``), their one definition.
    """
    if value is None:
        return None
    if isinstance(value, str) or (isinstance(value, tuple) and value and isinstance(value[0], str)):
        name, *params = (value,) if isinstance(value, str) else value
        if len(params) > 1:
            raise ValueError(f"window: expected a name or ('kaiser', beta), got {value!r}")
        beta = _validate.real("window", params[0]) if params else None
        return _gearcore.window(name, n, beta)
    weights = _validate.float_array("window", value, 1)
    if weights.shape[0] != n:
        raise ValueError(f"window: expected {n} weights (one per sample of the segment), got {weights.shape[0]}")
    return weights


def detrend(value: DetrendSpec) -> str:
    """The kernels' name for scipy's ``detrend`` argument."""
    if value is False or value is None:
        return "none"
    if isinstance(value, str) and value in ("constant", "linear"):
        return value
    raise ValueError(f"detrend: expected 'constant', 'linear' or False, got {value!r}")


def floor(value: Any) -> float:
    value = _validate.real("floor", value)
    if not 0.0 < value < 1.0:
        raise ValueError(f"floor: expected a fraction of the peak in (0, 1), got {value}")
    return float(value)


def length(name: str, value: Any, default: int) -> int:
    """A transform length: ``None`` for the default, else an integer >= 1."""
    return default if value is None else _validate.integer(name, value, 1)
