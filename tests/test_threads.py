"""gearcore.simulate from several Python threads at once: the kernels run without the GIL
(bindings' `detached`), so calls overlap; each must give the numbers of the same call made
alone, bit for bit."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np

import gearcore

NAMES = ("t", "q", "velocity", "acceleration", "stiffness", "mesh_force")
TORSIONAL = NAMES + ("theta1", "theta2", "omega1", "omega2")

CRACK = [gearcore.LocalizedDefect("pinion", 3, 0.3)]
SPALL = [gearcore.DistributedDefect.half_sine("wheel", 10, 5, 0.2)]
CALLS = [
    dict(),
    dict(defects=CRACK),
    dict(defects=SPALL, speed_rpm=1500.0, damping="constant"),
    dict(model="torsional", defects=CRACK),
    dict(method="exact", defects=SPALL),
    dict(decimate=4, noise={"q": 1e-7}, seed=3),
    dict(torque=lambda t: 20.0 * (1.0 + 0.1 * np.sin(2 * np.pi * 27.5 * t)), duration=0.3),
    # The smooth kernel restarts each chunk from the acceleration of equilibrium, so its numbers
    # depend on the chunk boundaries to rounding; simulate times its chunks (ChunkSizer), so
    # here they are fixed, and simulate's own run is compared to rounding below.
    dict(stiffness=gearcore.FourierStiffness(), speed_rpm=800.0, substeps=20, duration=0.2, chunk_samples=700),
]


def run(options):
    options = dict(dict(duration=1.0), **options)
    if "chunk_samples" in options:
        chunks = list(gearcore.simulate_chunks(**options))
        return {name: np.concatenate([getattr(c, name) for c in chunks]) for name in NAMES}
    result = gearcore.simulate(**options)
    return {name: getattr(result, name) for name in (TORSIONAL if options.get("model") == "torsional" else NAMES)}


def assert_same(concurrent, alone):
    for name, values in alone.items():
        assert np.array_equal(concurrent[name], values), name


def test_concurrent_calls_with_different_arguments_give_the_numbers_of_calls_made_one_at_a_time():
    alone = [run(options) for options in CALLS]
    with ThreadPoolExecutor(max_workers=4) as pool:
        for _ in range(2):  # each call meets different neighbours the second time round
            concurrent = list(pool.map(run, CALLS + CALLS[::-1]))
            for got, expected in zip(concurrent, alone + alone[::-1]):
                assert_same(got, expected)


def test_concurrent_equal_calls_give_equal_numbers():
    for options in (CALLS[1], CALLS[3]):
        alone = run(options)
        with ThreadPoolExecutor(max_workers=4) as pool:
            for got in pool.map(run, [options] * 8):
                assert_same(got, alone)


def test_concurrent_smooth_stiffness_runs_agree_with_one_made_alone_to_rounding():
    options = dict(stiffness=gearcore.FourierStiffness(), speed_rpm=800.0, substeps=20, duration=0.2)
    alone = gearcore.simulate(**options)
    with ThreadPoolExecutor(max_workers=4) as pool:
        for got in pool.map(lambda _: gearcore.simulate(**options), range(6)):
            for name in ("q", "velocity", "acceleration"):
                reference = getattr(alone, name)
                assert np.abs(getattr(got, name) - reference).max() <= 1e-13 * np.abs(reference).max(), name


def test_long_runs_release_the_gil():
    import sys
    import threading

    from gearcore import _gearcore

    mesh = gearcore.RectangularStiffness().timeline(gearcore.GearPair(), 550.0)
    started, done = threading.Event(), threading.Event()

    def long_run():
        started.set()
        # 8e6 steps, one per sample: a decimated run composes its substeps and is over too soon.
        run = _gearcore.Integrator(mesh, 0.10745, 0.0, 4.6e-6, 4e6, 1, force=np.array([967.0]))
        run.advance(8_000_000, record=False)
        done.set()

    # The main thread can run during the call only if the kernel lets go of the GIL.
    interval = sys.getswitchinterval()
    sys.setswitchinterval(1.0)  # longer than the call: a held GIL is never handed over during it
    try:
        worker = threading.Thread(target=long_run)
        worker.start()
        started.wait()
        ticks = 0
        while not done.is_set():
            ticks += 1
        worker.join()
    finally:
        sys.setswitchinterval(interval)
    assert ticks > 1000
