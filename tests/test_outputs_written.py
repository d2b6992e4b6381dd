"""The integrators' output arrays are numpy.empty, not zeros (zeroing 24 MB of recycled memory
took a quarter of a 10^6-step run): the kernels must write every sample. Freed arrays of NaN
of the same sizes go first, so that the allocator hands their memory back uninitialised;
any sample a kernel skipped would read NaN."""

from __future__ import annotations

import numpy as np
import pytest

import gearcore

RUNS = {
    "elastic": dict(),
    "elastic, substeps": dict(substeps=7),
    "elastic, exact": dict(method="exact"),
    "elastic, two threads": dict(threads=2),
    "elastic, periodic start": dict(start="periodic"),
    "elastic, crack": dict(defects=[gearcore.LocalizedDefect("pinion", 3, 0.3)]),
    "torsional": dict(model="torsional"),
    "torsional, exact": dict(model="torsional", method="exact"),
    "potential energy": dict(stiffness=gearcore.PotentialEnergyStiffness(gearcore.GearPair())),
    "potential energy, torsional": dict(
        stiffness=gearcore.PotentialEnergyStiffness(gearcore.GearPair()), model="torsional"),
}


def poison(n: int, count: int = 64) -> None:
    garbage = [np.full(n, np.nan) for _ in range(count)]
    del garbage


@pytest.mark.parametrize("name", RUNS)
def test_every_output_sample_is_written(name):
    n = 1000
    for _ in range(3):
        poison(n)
        r = gearcore.simulate(duration=n / 20_000.0, fs=20_000.0, discard=0.0, **RUNS[name])
        for field in ("q", "velocity", "acceleration", "stiffness", "theta1", "omega1"):
            values = getattr(r, field)
            if values is not None:
                assert np.isfinite(values).all(), f"{name}: {field} has unwritten samples"


def test_every_sample_of_a_users_model_is_written():
    m, c, k = np.diag([1.0, 2.0]), np.zeros((2, 2)), np.array([[2.0, -1.0], [-1.0, 2.0]])
    f = np.zeros((1001, 2))
    for _ in range(3):
        poison(2 * 1001)
        for integrate in (gearcore.newmark, gearcore.propagate):
            u, v, a = integrate(m, c, k, f, 1e-3, u0=[1.0, 0.0])
            assert np.isfinite(u).all() and np.isfinite(v).all() and np.isfinite(a).all()
