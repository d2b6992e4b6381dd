"""Parameters of a run as plain JSON (HDF5 attributes, sweep manifests) and back.

Gear pairs, stiffness models and defects are frozen dataclasses: they become
``{"type": class name, **fields}``. A callable torque cannot be stored; it becomes
``{"type": "callable", "repr": ...}`` and reads back as that description.
"""

from __future__ import annotations

import dataclasses
import json
import math
import numbers
from typing import Any

import numpy as np

from ..model.defects import DistributedDefect, LocalizedDefect
from ..model.gear import GearPair
from ..model.stiffness import FourierStiffness, RectangularStiffness
from ..signal.averaging import Welch

_TYPES = {cls.__name__: cls for cls in (GearPair, RectangularStiffness, FourierStiffness, LocalizedDefect,
                                        DistributedDefect, Welch)}


def plain(value: Any) -> Any:
    """``value`` as JSON-compatible Python (dataclasses by type name and fields)."""
    if dataclasses.is_dataclass(value) and type(value).__name__ in _TYPES:
        fields = {f.name: plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
        return {"type": type(value).__name__, **fields}
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, numbers.Integral):
        return int(value)
    if isinstance(value, numbers.Real):
        value = float(value)
        return value if math.isfinite(value) else repr(value)
    if value is None or isinstance(value, str):
        return value
    if isinstance(value, (list, tuple, np.ndarray)):
        return [plain(v) for v in value]
    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items()}
    if callable(value):
        return {"type": "callable", "repr": repr(value)}
    raise TypeError(f"cannot describe a {type(value).__name__} as a parameter")


def rebuild(value: Any) -> Any:
    """The inverse of :func:`plain` (a callable stays its description)."""
    if isinstance(value, dict):
        kind = value.get("type")
        if kind in _TYPES:
            fields = {k: rebuild(v) for k, v in value.items() if k != "type"}
            return _TYPES[kind](**fields)
        return {k: rebuild(v) for k, v in value.items()}
    if isinstance(value, list):
        return tuple(rebuild(v) for v in value)
    return value


def to_json(value: Any) -> str:
    """Canonical JSON (sorted keys): equal parameters give equal text."""
    return json.dumps(plain(value), sort_keys=True, separators=(",", ":"))
