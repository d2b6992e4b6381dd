"""Argument checks shared by the public functions: each error names the parameter and what it
accepts, so a user sees which argument to fix."""

from __future__ import annotations

import math
import numbers
import os
import sys
import warnings
from collections.abc import Iterable
from types import FrameType
from typing import Any, Optional

import numpy as np


def warn(message: str, category: type[Warning] = UserWarning) -> None:
    """Warn at the user's line: the caller of the outermost gearcore frame, however deep inside
    the package the check sits and whatever it passes through (a fixed stacklevel points into
    the package when the same check is reached through simulate, cycle or components). A user's
    callback that gearcore calls is not that caller: its warnings name the line that called
    gearcore; in a doctest of the package, the doctest machinery."""
    frame: Optional[FrameType] = sys._getframe(1)
    depth, caller = 1, 1
    while frame is not None:
        if frame.f_globals.get("__name__", "").partition(".")[0] == "gearcore":
            caller = depth + 1
        frame, depth = frame.f_back, depth + 1
    # Frame sys._getframe(k) is stacklevel k + 1 (stacklevel 1 is this function).
    warnings.warn(message, category, stacklevel=caller + 1)


def real(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name}: expected a real number, got {type(value).__name__}")
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{name}: expected a finite number, got {value}")
    return value


def positive(name: str, value: Any) -> float:
    value = real(name, value)
    if value <= 0.0:
        raise ValueError(f"{name}: expected a value > 0, got {value}")
    return value


def non_negative(name: str, value: Any) -> float:
    value = real(name, value)
    if value < 0.0:
        raise ValueError(f"{name}: expected a value >= 0, got {value}")
    return value


def integer(name: str, value: Any, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name}: expected an integer, got {type(value).__name__}")
    if value < minimum:
        raise ValueError(f"{name}: expected an integer >= {minimum}, got {value}")
    return int(value)


def count_or_cores(name: str, value: Any) -> int:
    """An integer >= 1, or None for the number of cores this process may run on."""
    if value is not None:
        return integer(name, value, 1)
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def choice(name: str, value: Any, options: Iterable[str]) -> str:
    options = tuple(options)
    if value not in options:
        raise ValueError(f"{name}: expected one of {', '.join(map(repr, options))}, got {value!r}")
    return str(value)


def real_array(name: str, value: Any) -> np.ndarray:
    """``value`` as a numpy array of real numbers (any shape), or a TypeError naming it."""
    try:
        array = np.asarray(value)
    except Exception as exc:  # numpy raises several types for ragged or odd input
        raise TypeError(f"{name}: expected an array of numbers ({exc})") from None
    if array.dtype == object or not (np.issubdtype(array.dtype, np.number) or array.dtype == bool):
        raise TypeError(f"{name}: expected an array of real numbers, got dtype {array.dtype}")
    if np.iscomplexobj(array):
        raise TypeError(f"{name}: expected real numbers, got complex values")
    return array


def float_array(name: str, value: Any, ndim: int | tuple[int, ...]) -> np.ndarray:
    """A C-contiguous float64 array of the given dimension(s), finite and non-empty."""
    array = real_array(name, value)
    ndims = (ndim,) if isinstance(ndim, int) else ndim
    if array.ndim not in ndims:
        raise ValueError(
            f"{name}: expected an array with {' or '.join(map(str, ndims))} dimension(s), got shape {array.shape}"
        )
    if array.size == 0:
        raise ValueError(f"{name}: expected a non-empty array")
    array = np.ascontiguousarray(array, dtype=np.float64)
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name}: expected finite values, got NaN or infinity")
    return array


def _available_memory() -> Optional[int]:
    try:
        with open("/proc/meminfo") as meminfo:
            for line in meminfo:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def memory(n_values: int, what: str, hint: str = "shorten duration or lower fs") -> None:
    """Raise MemoryError before allocating ``n_values`` float64 values that do not fit."""
    needed = 8 * n_values
    available = _available_memory()
    if available is not None and needed > 0.8 * available:
        raise MemoryError(
            f"{what} needs {needed / 1e9:.2f} GB of output but {available / 1e9:.2f} GB are available: {hint}"
        )
