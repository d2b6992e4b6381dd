"""Peak resident memory of a run of 10^8 internal steps streamed to HDF5 with decimated
output and an accumulated Welch spectrum.

    python benches/long_run_memory.py [--duration 27] [--decimate 10]

27 s at fs = 20 kHz with the default 189 substeps is 1.02e8 internal steps; the output is
decimated to 2 kHz. Linux only (reads VmHWM, the peak resident set of this process, from
/proc/self/status).
"""

from __future__ import annotations

import argparse
import os
import re
import tempfile
import time

import gearcore


def peak_rss_mb() -> float:
    with open("/proc/self/status") as status:
        return int(re.search(r"VmHWM:\s+(\d+)", status.read()).group(1)) / 1024


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=27.0, help="record, s")
    parser.add_argument("--decimate", type=int, default=10)
    args = parser.parse_args()
    before = peak_rss_mb()
    with tempfile.TemporaryDirectory() as directory:
        path = os.path.join(directory, "run.h5")
        start = time.perf_counter()
        stored = gearcore.simulate(
            duration=args.duration, decimate=args.decimate, out=path, spectrum=gearcore.Welch(nperseg=4096)
        )
        elapsed = time.perf_counter() - start
        after = peak_rss_mb()
        result = stored.load()
    steps = result.solver.substeps * round((args.duration + result.record.discard) * result.fs * result.record.decimate)
    print(
        f"{steps:.3e} internal steps in {elapsed:.2f} s; {stored.n_samples} samples at {stored.fs:g} Hz; "
        f"peak RSS {before:.0f} MB after import, {after:.0f} MB after the run"
    )


if __name__ == "__main__":
    main()
