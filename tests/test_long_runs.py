"""Long runs: chunked runs equal one run bit for bit, decimation, the accumulated Welch
spectrum and cepstrum against scipy, measurement noise, HDF5 output that survives Ctrl-C, and
constant memory over 10^8 internal steps."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import gearcore
from gearcore import _validate

QUANTITIES = ("t", "q", "velocity", "acceleration", "stiffness", "mesh_force")
TORSIONAL = QUANTITIES + ("theta1", "theta2", "omega1", "omega2")
CRACK = (gearcore.LocalizedDefect("pinion", 3, 0.3),)


def pump(t):
    """The paper's injection-pump load: 20 N m with 10 % at 6 f2 = 27.5 Hz."""
    return 20.0 * (1.0 + 0.1 * np.sin(2 * np.pi * 27.5 * t))


def concatenated(chunks, names):
    chunks = list(chunks)
    return len(chunks), {name: np.concatenate([getattr(c, name) for c in chunks]) for name in names}


CASES = {
    "elastic": dict(defects=CRACK),
    "elastic, sampled torque": dict(defects=CRACK, torque=pump),
    "torsional": dict(defects=CRACK, model="torsional", duration=0.02),
    "torsional, sampled torque": dict(defects=CRACK, model="torsional", torque=pump, duration=0.02),
    "decimated": dict(defects=CRACK, decimate=7),
    "decimated, picked": dict(defects=CRACK, decimate=4, antialias=False),
    "noisy, no discard": dict(defects=CRACK, noise={"q": 1e-7, "acceleration": 3.0}, seed=5, decimate=3, discard=0.0),
    # Every sample kept: simulate writes its record in place, noise included.
    "noisy, every sample": dict(defects=CRACK, noise={"q": 1e-7, "mesh_force": 3.0}, seed=5),
}


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("chunk_samples", [1, 37])
def test_chunked_run_equals_one_run_bit_for_bit(case, chunk_samples):
    kwargs = {"duration": 0.05, **CASES[case]}
    names = TORSIONAL if kwargs.get("model") == "torsional" else QUANTITIES
    whole = gearcore.simulate(**kwargs)
    # One chunk of everything is one kernel call for the record: the one-shot reference.
    n_one, one = concatenated(gearcore.simulate_chunks(**kwargs, chunk_samples=10**9), names)
    n_many, many = concatenated(gearcore.simulate_chunks(**kwargs, chunk_samples=chunk_samples), names)
    assert n_one == 1 and n_many == -(-whole.q.size // chunk_samples)
    for name in names:
        assert np.array_equal(one[name], getattr(whole, name)), name
        assert np.array_equal(many[name], getattr(whole, name)), name


@pytest.mark.parametrize("stiffness", ["fourier", "potential energy"])
def test_smooth_stiffness_runs_chunked_equal_one_run_bit_for_bit(stiffness):
    # The one-DOF smooth steppers carry their acceleration; the run's integrator keeps it from
    # one call to the next (taken again from equilibrium, it would equal it to rounding only).
    if stiffness == "fourier":
        kwargs = dict(stiffness=gearcore.FourierStiffness(harmonics=5), fs=5000.0, duration=0.05)
    else:
        kwargs = dict(stiffness=gearcore.PotentialEnergyStiffness(gearcore.GearPair()), duration=0.02)
    whole = gearcore.simulate(**kwargs)
    _, many = concatenated(gearcore.simulate_chunks(**kwargs, chunk_samples=1), QUANTITIES)
    for name in QUANTITIES:
        assert np.array_equal(many[name], getattr(whole, name)), name


def test_chunks_carry_the_run_parameters_and_their_times():
    chunks = list(gearcore.simulate_chunks(duration=0.01, fs=10_000.0, chunk_samples=30, decimate=2))
    assert [c.q.size for c in chunks] == [30, 20]
    assert all(c.fs == 5000.0 and c.record.decimate == 2 and c.record.antialias for c in chunks)
    assert chunks[1].t[0] == pytest.approx(chunks[0].t[-1] + 2e-4, abs=1e-12)


def test_arguments_are_checked_when_simulate_chunks_is_called():
    with pytest.raises(ValueError, match="decimate"):
        gearcore.simulate_chunks(decimate=0)
    with pytest.raises(ValueError, match="chunk_samples"):
        gearcore.simulate_chunks(chunk_samples=0)
    with pytest.raises(TypeError, match="antialias"):
        gearcore.simulate(antialias="yes")
    with pytest.raises(ValueError, match="noise"):
        gearcore.simulate(noise={"theta1": 1.0})  # not recorded by the elastic model
    with pytest.raises(ValueError, match="noise"):
        gearcore.simulate(noise={"stiffness": 1.0})
    with pytest.raises(ValueError, match=r"noise\['q'\]"):
        gearcore.simulate(noise={"q": -1.0})


def test_antialias_taps_are_scipys_decimation_filter():
    signal_ = pytest.importorskip("scipy.signal")
    for d in (2, 5, 10):
        taps = gearcore.dynamics.decimation.antialias_taps(d)
        assert np.allclose(taps, signal_.firwin(20 * d + 1, 1.0 / d, window="hamming"), rtol=0, atol=1e-15)


def test_decimated_output_is_the_filtered_full_rate_record():
    d = 5
    full = gearcore.simulate(duration=0.05, defects=CRACK, discard=0.05)
    decimated = gearcore.simulate(duration=0.05, defects=CRACK, discard=0.05, decimate=d)
    picked = gearcore.simulate(duration=0.05, defects=CRACK, discard=0.05, decimate=d, antialias=False)
    assert decimated.fs == full.fs / d and np.array_equal(decimated.t, full.t[::d])
    assert np.array_equal(picked.q, full.q[::d]) and np.array_equal(decimated.stiffness, full.stiffness[::d])
    # An independent reference: the longer full-rate run convolved with the taps, centred.
    half = 10 * d
    longer = gearcore.simulate(duration=0.05 + 2 * half / full.fs, defects=CRACK, discard=0.05 - half / full.fs)
    assert longer.t[half] == pytest.approx(full.t[0], abs=1e-12)
    taps = gearcore.dynamics.decimation.antialias_taps(d)
    reference = np.convolve(longer.q, taps, mode="valid")[::d][: decimated.q.size]
    assert np.allclose(decimated.q, reference, rtol=0, atol=1e-12 * np.abs(full.q).max())
    # The filter removes the content above the new Nyquist frequency that picking aliases.
    assert not np.allclose(decimated.q, picked.q, rtol=0, atol=1e-3 * full.static_deflection)


def test_welch_spectrum_of_a_run_matches_scipy_and_its_cepstrum_the_definition():
    signal_ = pytest.importorskip("scipy.signal")
    settings = gearcore.Welch(nperseg=1024, noverlap=300, window="hann")
    result = gearcore.simulate(duration=0.5, defects=CRACK, spectrum=settings)
    f, pxx = signal_.welch(result.q, fs=result.fs, nperseg=1024, noverlap=300, window="hann")
    assert np.array_equal(result.spectrum.f, f)
    assert np.allclose(result.spectrum.pxx, pxx, rtol=1e-10, atol=0)
    assert result.spectrum.segments == (result.q.size - 1024) // (1024 - 300) + 1
    # Power cepstrum from scipy's two-sided spectrum, DC bin from its neighbour, floored.
    _, two_sided = signal_.welch(result.q, fs=result.fs, nperseg=1024, noverlap=300, return_onesided=False)
    two_sided[0] = two_sided[1]
    two_sided = np.maximum(two_sided, 1e-16 * two_sided.max())
    reference = np.fft.ifft(np.log(two_sided)).real
    assert np.allclose(result.spectrum.cepstrum, reference, rtol=0, atol=1e-10)
    assert np.array_equal(result.spectrum.quefrency, np.arange(1024) / result.fs)


def test_one_segment_cepstrum_is_that_of_gearcore_power_cepstrum():
    # One boxcar segment of the whole record: the Welch estimate is the periodogram.
    q = gearcore.simulate(duration=0.2, defects=CRACK).q
    acc = gearcore.signal.averaging.WelchAccumulator(20_000.0, gearcore.Welch(nperseg=q.size, window="boxcar"))
    acc.update(q)
    tau, c = gearcore.power_cepstrum(q, fs=20_000.0)
    assert np.array_equal(acc.result().quefrency, tau)
    assert np.allclose(acc.result().cepstrum, c, rtol=0, atol=1e-10)


def test_welch_accumulator_does_not_depend_on_the_chunking():
    x = np.random.default_rng(1).standard_normal(10_000)
    results = []
    for pieces in (1, 3, 997):
        settings = gearcore.Welch(nperseg=256, scaling="spectrum", window="hamming")
        acc = gearcore.signal.averaging.WelchAccumulator(1000.0, settings)
        for piece in np.array_split(x, pieces):
            acc.update(piece)
        results.append(acc.result())
    assert all(
        np.array_equal(r.pxx, results[0].pxx) and np.array_equal(r.cepstrum, results[0].cepstrum) for r in results
    )
    signal_ = pytest.importorskip("scipy.signal")
    _, pxx = signal_.welch(x, fs=1000.0, nperseg=256, window="hamming", scaling="spectrum")
    assert np.allclose(results[0].pxx, pxx, rtol=1e-10, atol=0)


def test_welch_settings_are_checked():
    with pytest.raises(ValueError, match="noverlap"):
        gearcore.Welch(nperseg=64, noverlap=64)
    with pytest.raises(ValueError, match="window"):
        gearcore.Welch(window="kaiser")
    with pytest.raises(ValueError, match="spectrum"):
        gearcore.simulate(duration=0.1, spectrum=gearcore.Welch(signal="theta1"))
    with pytest.raises(TypeError, match="spectrum"):
        gearcore.simulate(duration=0.1, spectrum=1024)
    with pytest.raises(ValueError, match="nperseg"):
        gearcore.simulate(duration=0.01, spectrum=gearcore.Welch(nperseg=4096))


def test_noise_is_reproducible_per_seed_and_has_the_requested_level():
    kwargs = dict(duration=0.2, defects=CRACK)
    clean = gearcore.simulate(**kwargs)
    a = gearcore.simulate(**kwargs, noise={"q": 2e-7}, seed=11)
    b = gearcore.simulate(**kwargs, noise={"q": 2e-7}, seed=11)
    c = gearcore.simulate(**kwargs, noise={"q": 2e-7}, seed=12)
    both = gearcore.simulate(**kwargs, noise={"q": 2e-7, "acceleration": 1.0}, seed=11)
    assert np.array_equal(a.q, b.q) and not np.array_equal(a.q, c.q)
    assert np.array_equal(both.q, a.q)  # one stream per quantity
    assert np.array_equal(a.acceleration, clean.acceleration)
    assert np.std(a.q - clean.q) == pytest.approx(2e-7, rel=0.05)
    unseeded = gearcore.simulate(**kwargs, noise={"q": 2e-7})
    assert unseeded.record.seed is not None
    assert np.array_equal(gearcore.simulate(**kwargs, noise={"q": 2e-7}, seed=unseeded.record.seed).q, unseeded.q)


def test_in_memory_result_larger_than_memory_is_refused_with_advice(monkeypatch, tmp_path):
    pytest.importorskip("h5py")
    monkeypatch.setattr(_validate, "_available_memory", lambda: 500_000)  # 0.5 MB: less than the 1.1 MB of the record
    with pytest.raises(MemoryError, match="out='run.h5'"):
        gearcore.simulate(duration=1.0)
    # The same run streamed to a file needs one chunk of memory, not the record.
    stored = gearcore.simulate(duration=1.0, out=tmp_path / "run.h5")
    assert stored.n_samples == 20_000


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


def _child(code: str, *args: str) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-c", textwrap.dedent(code), *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )


INTERRUPTED = """
    import sys, time, gearcore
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
    out, err = child.communicate(timeout=30)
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


LONG_RUN = """
    import re, sys, gearcore

    def peak_rss_kb():
        # VmHWM: the peak resident set of this process image (ru_maxrss would include the
        # parent's before exec).
        return int(re.search(r"VmHWM:\\s+(\\d+)", open("/proc/self/status").read()).group(1))

    before = peak_rss_kb()
    # 27 s at 20 kHz with 189 substeps: 1.02e8 internal steps; output decimated to 2 kHz.
    stored = gearcore.simulate(duration=27.0, decimate=10, out=sys.argv[1], spectrum=gearcore.Welch(nperseg=4096))
    after = peak_rss_kb()
    result = stored.load()
    steps = result.solver.substeps * round((27.0 + result.record.discard) * 20_000)
    print(steps, stored.n_samples, before, after)
"""


@pytest.mark.slow
def test_a_run_of_1e8_internal_steps_keeps_resident_memory_under_300_mb(tmp_path):
    pytest.importorskip("h5py")
    if not os.path.exists("/proc/self/status"):
        pytest.skip("reads the peak resident memory from /proc (Linux)")
    child = _child(LONG_RUN, str(tmp_path / "long.h5"))
    out, err = child.communicate(timeout=120)
    assert child.returncode == 0, err
    steps, samples, before_kb, after_kb = map(int, out.split())
    assert steps >= 10**8 and samples == 54_000
    assert after_kb * 1024 < 300e6, f"peak RSS {after_kb / 1024:.0f} MB (after imports {before_kb / 1024:.0f} MB)"
    os.unlink(tmp_path / "long.h5")


def test_an_unseeded_noisy_run_records_a_seed_that_a_file_can_hold(tmp_path):
    pytest.importorskip("h5py")
    stored = gearcore.simulate(duration=0.01, noise={"q": 1e-7}, out=tmp_path / "noisy.h5")
    loaded = gearcore.read_run(stored.path)
    assert 0 <= loaded.record.seed < 2**63
    assert np.array_equal(gearcore.simulate(duration=0.01, noise={"q": 1e-7}, seed=loaded.record.seed).q, loaded.q)
