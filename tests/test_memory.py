"""Memory of long runs, measured in a fresh interpreter: a run holds little more than the arrays
it returns, and a decimated run never holds its internal steps."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

import gearcore
from tests._helpers import _child

# VmHWM, the peak resident memory of this process's own address space: ru_maxrss would start
# from the parent's, inherited across fork and exec, and hide the growth in a large pytest.
PROBE = """
import re, sys
import numpy as np
import gearcore
from gearcore import _gearcore
timeline = gearcore.RectangularStiffness().timeline(gearcore.GearPair(), 550.0)
force = np.array([967.0])
_gearcore.Integrator(timeline, 0.10745, 0.0, 4.6e-6, 1e3, 1, force=force).advance(10)  # warm up
def peak():
    with open("/proc/self/status") as status:
        return int(re.search(r"VmHWM:\\s+(\\d+) kB", status.read()).group(1)) * 1024
before = peak()
run = _gearcore.Integrator(timeline, 0.10745, 0.0, 4.6e-6, {fs}, {substeps}, force=force, u=967.0 / 6e7)
out = run.advance({n_out}, record_stiffness=False)
after = peak()
returned = sum(a.nbytes for a in out[:4])
print(after - before, returned)
"""


def peak_growth(fs: float, substeps: int, n_out: int) -> tuple[int, int]:
    code = PROBE.format(fs=fs, substeps=substeps, n_out=n_out)
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    grown, returned = map(int, run.stdout.split())
    return grown, returned


linux_only = pytest.mark.skipif(sys.platform != "linux", reason="reads /proc/self/status")


@pytest.mark.slow
@linux_only
def test_a_long_run_holds_at_most_1_2_times_the_arrays_it_returns():
    grown, returned = peak_growth(fs=2e6, substeps=1, n_out=10**7)  # u, v, a of 1e7 steps: 240 MB
    assert returned == 3 * 8 * 10**7
    assert grown >= 0.9 * returned, "the probe does not see the arrays it returns"
    assert grown <= 1.2 * returned, f"peak grew by {grown / 1e6:.0f} MB for {returned / 1e6:.0f} MB returned"


@pytest.mark.slow
@linux_only
def test_a_decimated_run_never_holds_its_internal_steps():
    grown, returned = peak_growth(fs=20_000.0, substeps=1000, n_out=10**5)  # 1e8 internal steps
    assert returned == 3 * 8 * 10**5
    assert grown < 20e6, f"peak grew by {grown / 1e6:.0f} MB"


KEPT_PROBE = """
import os
import numpy as np
import gearcore
def resident():
    with open("/proc/self/statm") as statm:
        return int(statm.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
f = np.ones(400_000)
gearcore.newmark(1.0, 0.1, 4.0, f[:10], 1e-3)  # warm up
before = resident()
held = [gearcore.newmark(1.0, 0.1, 4.0, f, 1e-3) for _ in range(16)]  # 48 arrays of 3.2 MB
during = resident()
del held
print(during - before, resident() - before)
"""


@pytest.mark.slow
@linux_only
def test_freed_outputs_keep_at_most_64_mib():
    """Large outputs are kept when freed, for the next ones (rust/src/bindings/output_memory.rs),
    up to 64 MiB in all: more is given back to the system."""
    run = subprocess.run([sys.executable, "-c", KEPT_PROBE], capture_output=True, text=True, check=True)
    during, after = map(int, run.stdout.split())
    assert during >= 48 * 3.2e6, "the probe does not see the arrays it holds"
    assert after <= (64 << 20) + (4 << 20), f"{after / 2**20:.0f} MiB still resident after the arrays were freed"


def test_two_threads_agree_with_one_to_1e_12_and_bad_thread_counts_are_named():
    one = gearcore.simulate(duration=0.5, substeps=50)
    two = gearcore.simulate(duration=0.5, substeps=50, threads=2)
    assert np.abs(two.q - one.q).max() <= 1e-12 * np.abs(one.q).max()
    with pytest.raises(ValueError, match="threads"):
        gearcore.simulate(duration=0.01, threads=0)
    with pytest.raises(ValueError, match="threads"):
        gearcore.simulate(duration=0.01, model="torsional", threads=2)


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
