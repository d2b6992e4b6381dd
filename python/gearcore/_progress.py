"""Progress bars (tqdm, optional) and a SIGINT held back while a file is being written.

A Ctrl-C arrives between kernel calls (they release the GIL but run on the calling thread, so
Python raises KeyboardInterrupt when the call returns). Inside :func:`interrupt_deferred`, it
is held until the block ends, so that an HDF5 file is never left between "rows written" and
"row count updated".
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator
from typing import Any


class _NoBar:
    def update(self, n: float = 1) -> None:
        pass

    def close(self) -> None:
        pass


def progress_bar(enabled: bool, total: float, desc: str, unit: str) -> Any:
    """A tqdm bar when ``enabled``, else an object with the same update/close that does nothing."""
    if not isinstance(enabled, bool):
        raise TypeError(f"progress: expected True or False, got {type(enabled).__name__}")
    if not enabled:
        return _NoBar()
    try:
        from tqdm.auto import tqdm
    except ImportError:
        raise ImportError("progress=True needs tqdm: pip install tqdm (or gearcore-dynamics[progress])") from None
    # Scaled units (k, M) for samples; whole numbers for cases.
    return tqdm(total=total, desc=desc, unit=unit, unit_scale=unit == "sample", leave=False)


@contextlib.contextmanager
def interrupt_deferred() -> Iterator[None]:
    """Hold a SIGINT that arrives inside the block; raise KeyboardInterrupt after it."""
    if threading.current_thread() is not threading.main_thread():
        yield  # only the main thread receives KeyboardInterrupt
        return
    received = []
    previous = signal.signal(signal.SIGINT, lambda signum, frame: received.append(signum))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
    if received:
        if callable(previous):
            previous(signal.SIGINT, None)  # the handler in force (default: raise KeyboardInterrupt)
        else:
            raise KeyboardInterrupt
