"""Where a sweep keeps its results: a directory with a manifest and one file per case.

    out/manifest.json       format, gearcore version, sweep settings, and per case its id,
                            index, parameters (JSON), label and seed
    out/cases/<id>.npz      a finished case: indicators, optional time histories and spectrum,
                            its parameters, label, seed, version and compute time
    out/cases/<id>.error.json   a failed case: parameters, error and traceback

One sweep at a time per directory: a sweep removes the partial files that a killed one left.

A case's id is a hash of its parameters, so a resumed sweep finds its finished cases whatever
their order. Every file is written to a temporary name and renamed into place (atomic on
POSIX and Windows), so a crash never leaves a half-written case that looks finished: numpy's
``.npz`` is used, not one shared HDF5 file that a crash during a write could corrupt.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from collections.abc import Mapping
from typing import Any

import numpy as np

from .serialization import plain, to_json

FORMAT = "gearcore-sweep"
#: Name prefix of files being written; left behind only by a killed writer.
PARTIAL_PREFIX = ".partial-"


def case_id(parameters: Mapping[str, Any]) -> str:
    """16 hex digits of the SHA-256 of the case's canonical JSON."""
    return hashlib.sha256(to_json(dict(parameters)).encode()).hexdigest()[:16]


def _atomic_write(path: str, write: Any) -> None:
    directory = os.path.dirname(path)
    fd, tmp = tempfile.mkstemp(dir=directory, prefix=PARTIAL_PREFIX, suffix=".partial")
    try:
        with os.fdopen(fd, "wb") as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


class SweepStore:
    """The directory of a sweep (created if needed), used by one sweep at a time."""

    def __init__(self, out: str | os.PathLike[str]) -> None:
        self.root = os.fspath(out)
        self.cases_dir = os.path.join(self.root, "cases")
        os.makedirs(self.cases_dir, exist_ok=True)
        for directory in (self.root, self.cases_dir):  # the partial writes of a killed sweep
            for name in os.listdir(directory):
                if name.startswith(PARTIAL_PREFIX):
                    os.unlink(os.path.join(directory, name))

    def write_manifest(self, settings: Mapping[str, Any], cases: list[dict[str, Any]]) -> None:
        """Record the sweep; refuse a directory holding a sweep with other settings."""
        from .. import __version__

        path = os.path.join(self.root, "manifest.json")
        settings_json = plain(dict(settings))
        if os.path.exists(path):
            with open(path) as f:
                previous = json.load(f)
            if previous.get("format") != FORMAT:
                raise ValueError(f"out: {self.root!r} holds something other than a gearcore sweep")
            if previous.get("settings") != settings_json:
                raise ValueError(
                    f"out: {self.root!r} holds a sweep with other settings "
                    f"({previous.get('settings')}); use another directory"
                )
        manifest = {
            "format": FORMAT,
            "gearcore_version": __version__,
            "settings": settings_json,
            "cases": [
                {
                    "id": c["id"],
                    "index": c["index"],
                    "parameters": plain(c["parameters"]),
                    "label": c["label"],
                    "seed": c["seed"],
                }
                for c in cases
            ],
        }
        text = json.dumps(manifest, indent=1).encode()
        _atomic_write(path, lambda f: f.write(text))

    def _case_path(self, cid: str) -> str:
        return os.path.join(self.cases_dir, f"{cid}.npz")

    def finished(self, cid: str) -> bool:
        return os.path.exists(self._case_path(cid))

    def save(self, case: Mapping[str, Any], outcome: Mapping[str, Any]) -> None:
        """Write a finished case (and forget an earlier failure of it)."""
        from .. import __version__

        arrays: dict[str, Any] = {f"indicator/{k}": np.float64(v) for k, v in outcome["indicators"].items()}
        arrays.update({f"signal/{k}": v for k, v in outcome.get("signals", {}).items()})
        for k, v in (outcome.get("spectrum") or {}).items():
            arrays[f"spectrum/{k}"] = v
        arrays.update(
            parameters=np.array(to_json(case["parameters"])),
            label=np.array(case["label"]),
            seed=np.int64(case["seed"]),
            gearcore_version=np.array(__version__),
            seconds=np.float64(outcome["seconds"]),
        )
        _atomic_write(self._case_path(case["id"]), lambda f: np.savez(f, **arrays))
        error = os.path.join(self.cases_dir, f"{case['id']}.error.json")
        if os.path.exists(error):
            os.unlink(error)

    def save_failure(self, case: Mapping[str, Any], outcome: Mapping[str, Any]) -> None:
        text = json.dumps(
            {
                "id": case["id"],
                "parameters": plain(case["parameters"]),
                "label": case["label"],
                "error": outcome["error"],
                "traceback": outcome["traceback"],
            },
            indent=1,
        ).encode()
        _atomic_write(os.path.join(self.cases_dir, f"{case['id']}.error.json"), lambda f: f.write(text))

    def load(self, cid: str) -> dict[str, Any]:
        """A finished case's outcome, as the workers return it."""
        with np.load(self._case_path(cid)) as data:
            outcome: dict[str, Any] = {"indicators": {}, "signals": {}, "spectrum": {}}
            for key in data.files:
                group, _, name = key.partition("/")
                if name:
                    target = outcome[{"indicator": "indicators", "signal": "signals", "spectrum": "spectrum"}[group]]
                    target[name] = float(data[key]) if group == "indicator" else data[key]
            outcome["seconds"] = float(data["seconds"])
            if not outcome["spectrum"]:
                outcome["spectrum"] = None
        return outcome
