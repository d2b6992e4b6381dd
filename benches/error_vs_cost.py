"""Error against cost for the paper's case (0.1 s at 20 kHz): Newmark at several substeps, the
exact propagator, and solve_ivp at several tolerances, written to docs/error_vs_cost.png.

    python benches/error_vs_cost.py [output.png]

The error is max |q - q_ref| over the static deflection, q_ref from solve_ivp (DOP853,
rtol 1e-13) restarted at every breakpoint, so errors below about 1e-11 are the reference's;
the cost is the minimum wall time of three runs (one for solve_ivp).
"""

from __future__ import annotations

import os
import sys
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(__file__))
import peers  # noqa: E402

import gearcore  # noqa: E402

DURATION, FS = 0.1, 20_000.0


def best(run, repeats=3):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        q = run()
        times.append(time.perf_counter() - start)
    return min(times), q


def main(path: str) -> None:
    static = peers.F / peers.STIFFNESS.mean
    reference = peers.solve_ivp_piecewise("DOP853", 1e-13, DURATION, FS)
    error = lambda q: np.abs(q - reference).max() / static  # noqa: E731
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    newmark = [
        best(lambda s=s: gearcore.simulate(duration=DURATION, fs=FS, substeps=s, discard=0.0).q)
        for s in (1, 2, 4, 8, 16, 32, 64, 128, 256, 512, 1024)
    ]
    ax.loglog(
        [t for t, _ in newmark], [error(q) for _, q in newmark], "o-", label="gearcore Newmark (1..1024 substeps)"
    )
    t, q = best(lambda: gearcore.simulate(duration=DURATION, fs=FS, method="exact", discard=0.0).q)
    ax.loglog([t], [error(q)], "*", markersize=14, label="gearcore exact (1 step per sample)")
    for method in ("DOP853", "LSODA"):
        runs = [
            best(lambda r=r: peers.solve_ivp_piecewise(method, r, DURATION, FS), repeats=1)
            for r in (1e-4, 1e-6, 1e-8, 1e-10)
        ]
        ax.loglog(
            [t for t, _ in runs], [error(q) for _, q in runs], "s--", label=f"solve_ivp {method} (rtol 1e-4..1e-10)"
        )
    ax.set_xlabel("wall time for 0.1 s of response, s")
    ax.set_ylabel("max error / static deflection")
    ax.set_title("Paper's case at 20 kHz: accuracy against cost")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    print(f"wrote {path}")


if __name__ == "__main__":
    main(
        sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "docs", "error_vs_cost.png")
    )
