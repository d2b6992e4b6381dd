"""The kernels' output arrays are not zeroed first (zeroing 24 MB of recycled memory took a
quarter of a 10^6-step run): numpy.empty, or for large outputs the memory of freed ones. The
kernels must write every sample. Freed arrays of NaN of the same sizes go first, so that their
memory is handed back uninitialised; any sample a kernel skipped would read NaN."""

from __future__ import annotations

import sys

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
        stiffness=gearcore.PotentialEnergyStiffness(gearcore.GearPair()), model="torsional"
    ),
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


# Outputs from 2 MiB up have memory of their own, kept when they are freed for the next outputs
# of their size (rust/src/bindings/output_memory.rs); on Linux only.
LARGE = 400_000  # samples: 3.2 MB per array
linux_only = pytest.mark.skipif(sys.platform != "linux", reason="output memory of its own on Linux only")


def large_outputs():
    """Each kind of large output a user gets from the extension's memory, as a list of arrays."""
    f = np.ones(LARGE)
    f2 = np.ones((LARGE, 2))
    m2, c2, k2 = np.diag([1.0, 2.0]), 0.01 * np.eye(2), np.array([[2.0, -1.0], [-1.0, 2.0]])
    x = np.random.default_rng(0).normal(size=LARGE)
    return {
        "newmark, one DOF": lambda: list(gearcore.newmark(1.0, 0.1, 4.0, f, 1e-3)),
        "propagate, one DOF": lambda: list(gearcore.propagate(1.0, 0.1, 4.0, f, 1e-3)),
        "newmark, two DOF": lambda: list(gearcore.newmark(m2, c2, k2, f2, 1e-3)),
        "power cepstrum": lambda: list(gearcore.power_cepstrum(x, fs=1000.0)),
        "simulate's record": lambda: record(gearcore.simulate(duration=LARGE / 20_000.0, discard=0.0)),
        "simulate's record, torsional": lambda: record(
            gearcore.simulate(duration=LARGE / 20_000.0, discard=0.0, model="torsional")
        ),
    }


def record(r) -> list:
    fields = ("t", "q", "velocity", "acceleration", "stiffness", "mesh_force", "theta1", "theta2", "omega1", "omega2")
    return [getattr(r, name) for name in fields if getattr(r, name) is not None]


@linux_only
@pytest.mark.parametrize("name", list(large_outputs()))
def test_every_sample_of_a_large_output_is_written_over_a_freed_ones_memory(name):
    run = large_outputs()[name]
    first = run()
    addresses = {a.ctypes.data for a in first}
    assert all(address % (2 << 20) == 0 for address in addresses), "not aligned for huge pages"
    for a in first:
        a.fill(np.nan)
    del a, first
    again = run()
    # The same memory is handed back (else this test would prove nothing), and all of it written.
    assert {a.ctypes.data for a in again} == addresses
    for a in again:
        assert np.isfinite(a).all(), f"{name}: unwritten samples"


@linux_only
def test_large_two_dimensional_outputs_are_in_c_order():
    """Rows of large outputs (memory of their own) against the same rows from numpy's memory."""
    m2, c2, k2 = np.diag([1.0, 2.0]), 0.01 * np.eye(2), np.array([[2.0, -1.0], [-1.0, 2.0]])
    f2 = np.column_stack([np.sin(np.arange(LARGE) * 1e-2), np.cos(np.arange(LARGE) * 3e-2)])
    short = gearcore.newmark(m2, c2, k2, f2[:1000], 1e-3)
    for large, small in zip(gearcore.newmark(m2, c2, k2, f2, 1e-3), short):
        assert large.ctypes.data % (2 << 20) == 0 and small.nbytes < (2 << 20)
        np.testing.assert_array_equal(large[:1000], small)
    x = np.random.default_rng(1).normal(size=(4, LARGE // 2))
    tau, c = gearcore.power_cepstrum(x, fs=1000.0)
    assert c.ctypes.data % (2 << 20) == 0
    for row in range(4):
        np.testing.assert_array_equal(c[row], gearcore.power_cepstrum(x[row], fs=1000.0)[1])


def test_the_integrators_out_arrays_are_written_returned_and_checked():
    """simulate's record is written through Integrator.advance's `out` (its chunk's rows)."""
    from gearcore import _gearcore

    timeline = gearcore.RectangularStiffness().timeline(gearcore.GearPair(), 550.0)

    def advance(**kw):
        run = _gearcore.Integrator(timeline, 0.10745, 0.0, 4.6e-6, 20_000.0, 5, force=np.array([967.0]), u=967.0 / 6e7)
        return run.advance(100, **kw), run.state

    fresh, fresh_end = advance()
    record = np.full((4, 300), np.nan)
    out = tuple(record[:, 100:200])
    given, given_end = advance(out=out)
    for written, array, expected in zip(given, out, fresh):
        assert written is array and np.array_equal(written, expected)
    assert given_end == fresh_end
    assert np.isnan(record[:, :100]).all() and np.isnan(record[:, 200:]).all()
    read_only = np.empty(100)
    read_only.flags.writeable = False
    unaligned = np.frombuffer(bytearray(801), np.float64, 100, offset=1)
    for bad in (np.empty(99), np.empty(200)[::2], read_only, unaligned, np.empty((100, 1))):
        with pytest.raises(ValueError, match=r"out: expected for u an aligned contiguous float64 .* shape \[100\]"):
            advance(out=(bad,) + out[1:])
    with pytest.raises(TypeError):
        advance(out=(np.empty(100, dtype=np.float32),) + out[1:])
    overlapping = np.empty(150)
    for twice in ((out[0], out[0]), (overlapping[:100], overlapping[50:])):
        with pytest.raises(ValueError, match="out: expected for v .* not passed twice"):
            advance(out=twice + out[2:])


def test_the_ndof_integrators_out_rows_are_written_and_its_state_continues_the_run():
    """N DOF: u, v, a as (n, dof) rows of the caller's arrays; the state after two calls is the
    one of one call, and so are the samples."""
    from gearcore import _gearcore

    pair = gearcore.GearPair()
    timeline = gearcore.RectangularStiffness().timeline(pair, 550.0)
    m, d = np.diag([pair.inertia1, pair.inertia2]), [pair.base_radius1, pair.base_radius2]

    def integrator():
        return _gearcore.Integrator(
            timeline, m, 0.0, 4.6e-6, 20_000.0, 5, mesh_direction=d, force=[20.0, 20.0 * d[1] / d[0]], u=[1e-4, 5e-5]
        )

    one = integrator()
    whole = one.advance(100)
    assert [x.shape for x in whole] == [(100, 2)] * 3 + [(100,)] and one.dof == 2
    two = integrator()
    out = tuple(np.full((100, 2), np.nan) for _ in range(3)) + (np.full(100, np.nan),)
    for rows in (slice(0, 40), slice(40, 100)):
        two.advance(rows.stop - rows.start, out=tuple(x[rows] for x in out))
    for written, expected in zip(out, whole):
        assert np.array_equal(written, expected)
    assert two.state == one.state and two.state[0] == 500
    with pytest.raises(ValueError, match=r"out: expected for u .* of shape \[100, 2\]"):
        integrator().advance(100, out=(np.empty(200),) + out[1:])
