"""HDF5 output: the file holds the record, its units and parameters (and the seed of an unseeded noisy
run), and survives Ctrl-C.
"""

from __future__ import annotations

import json
import signal
import subprocess
import time

import numpy as np
import pytest

import gearcore
from tests._helpers import CRACK, QUANTITIES, TORSIONAL, _child


def test_hdf5_file_holds_the_record_units_and_parameters(tmp_path):
    h5py = pytest.importorskip("h5py")
    kwargs = dict(duration=0.1, defects=CRACK, model="torsional", decimate=2, noise={"q": 1e-7}, seed=4)
    stored = gearcore.simulate(**kwargs, out=tmp_path / "run.h5", spectrum=gearcore.Welch(nperseg=256))
    memory = gearcore.simulate(**kwargs, spectrum=gearcore.Welch(nperseg=256))
    with h5py.File(stored.path, "r") as f:
        assert f.attrs["complete"] and f.attrs["n_samples"] == memory.q.size == stored.n_samples
        assert f["q"].attrs["units"] == "m" and f["omega1"].attrs["units"] == "rad/s" and f["t"].attrs["units"] == "s"
        assert f["q"].maxshape == (None,) and f["q"].chunks is not None
        case, record = json.loads(f.attrs["case"]), json.loads(f.attrs["record"])
        assert case["defects"][0] == {"type": "LocalizedDefect", "gear": "pinion", "tooth": 3, "severity": 0.3}
        assert record["seed"] == 4 and json.loads(f.attrs["solver"])["substeps"] == memory.solver.substeps
        assert f.attrs["fs"] == 10_000.0 and f.attrs["gearcore_version"] == gearcore.__version__
    loaded = gearcore.read_run(stored.path)
    for name in TORSIONAL:
        assert np.array_equal(getattr(loaded, name), getattr(memory, name)), name
    assert (loaded.case, loaded.solver, loaded.record) == (memory.case, memory.solver, memory.record)
    assert loaded.case.defects == CRACK and loaded.record.seed == 4
    assert np.array_equal(loaded.spectrum.pxx, memory.spectrum.pxx)


# A process started in the background by a non-interactive shell inherits SIGINT ignored, and
# Python then installs no KeyboardInterrupt handler: the child restores it, as a terminal has it.
INTERRUPTED = """
    import signal, sys, time, gearcore
    signal.signal(signal.SIGINT, signal.default_int_handler)
    print("ready", flush=True)
    try:
        gearcore.simulate(duration=36000.0, out=sys.argv[1], progress=True)
    except KeyboardInterrupt:
        print("interrupted", time.monotonic(), flush=True)
"""


@pytest.mark.slow
def test_ctrl_c_stops_a_run_within_half_a_second_and_leaves_a_readable_file(tmp_path):
    h5py = pytest.importorskip("h5py")
    pytest.importorskip("tqdm")
    path = str(tmp_path / "long.h5")
    child = _child(INTERRUPTED, path)
    assert child.stdout.readline().strip() == "ready"
    time.sleep(1.0)  # some chunks into the run
    sent = time.monotonic()
    child.send_signal(signal.SIGINT)
    try:
        out, err = child.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        child.kill()  # not left running (and its pipes open) into the next tests
        out, err = child.communicate()
        pytest.fail(f"the run did not stop within 30 s of SIGINT; stdout {out!r}, stderr ends {err[-400:]!r}")
    words = out.split()
    assert words[:1] == ["interrupted"], err
    assert float(words[1]) - sent < 0.5
    assert "simulate" in err  # the tqdm bar
    with h5py.File(path, "r") as f:
        n = int(f.attrs["n_samples"])
        assert not f.attrs["complete"] and n > 0
        assert all(f[name].shape == (n,) for name in QUANTITIES)
        # The completed chunks are those of an uninterrupted run (compared chunk by chunk:
        # a second of this run is millions of samples).
        start = 0
        for chunk in gearcore.simulate_chunks(duration=n / 20_000.0, chunk_samples=1 << 18):
            stop = start + chunk.q.size
            assert np.array_equal(f["q"][start:stop], chunk.q) and np.array_equal(f["t"][start:stop], chunk.t)
            start = stop
        assert start == n
    assert gearcore.read_run(path).q.size == n


def test_an_unseeded_noisy_run_records_a_seed_that_a_file_can_hold(tmp_path):
    pytest.importorskip("h5py")
    stored = gearcore.simulate(duration=0.01, noise={"q": 1e-7}, out=tmp_path / "noisy.h5")
    loaded = gearcore.read_run(stored.path)
    assert 0 <= loaded.record.seed < 2**63
    assert np.array_equal(gearcore.simulate(duration=0.01, noise={"q": 1e-7}, seed=loaded.record.seed).q, loaded.q)
