"""The potential-energy stiffness against the rectangular wave, side by side in one process
(issue 16's targets): simulate at its defaults (2 s at 20 kHz), the set-up included, and the
integrator step at every-step output (fs = 2 MHz, substeps = 1, the kernels called directly).

Each row is the best of N interleaved runs, wall time and this thread's CPU time (the machine
is shared: CPU time is what the other processes cannot inflate). "cold" clears the kept pair
curves first, so the run computes them; "warm" finds them (a model is a frozen value, and
equal models share their curves). `python benches/potential_energy_speed.py [N]`.
"""

from __future__ import annotations

import platform
import sys
import time

import numpy as np

import gearcore
from gearcore import _gearcore
from gearcore.model import potential_energy


def _timed(f):
    wall, cpu = time.perf_counter(), time.thread_time()
    f()
    return time.perf_counter() - wall, time.thread_time() - cpu


def _best(rows):
    return min(r[0] for r in rows), min(r[1] for r in rows)


def main(repeats: int = 7) -> None:
    pair = gearcore.GearPair()

    def cold():
        potential_energy._pair_curve.cache_clear()
        potential_energy._healthy_cycle.cache_clear()
        gearcore.simulate(stiffness=gearcore.PotentialEnergyStiffness(gearcore.GearPair()))

    def warm():
        gearcore.simulate(stiffness=gearcore.PotentialEnergyStiffness(gearcore.GearPair()))

    def rect():
        gearcore.simulate()

    model = gearcore.PotentialEnergyStiffness(pair)
    smooth, wave = model.timeline(pair, 550.0), gearcore.RectangularStiffness().timeline(pair, 550.0)
    m, force, n = pair.equivalent_mass, np.array([20.0 / pair.base_radius1]), 1_000_000

    def step_smooth():
        _gearcore.integrate_sdof_smooth(smooth, m, 0.0, 1e-6, force, None, 2e6, 1, n, u=1e-6)

    def step_rect():
        _gearcore.integrate_sdof(wave, m, 0.0, 1e-6, force, None, 2e6, 1, n, u=1e-6)

    rows: dict[str, list] = {name: [] for name in ("rect", "cold", "warm", "step_rect", "step_smooth")}
    cases = dict(rect=rect, cold=cold, warm=warm, step_rect=step_rect, step_smooth=step_smooth)
    for _ in range(repeats):
        for name, f in cases.items():
            rows[name].append(_timed(f))
    best = {name: _best(r) for name, r in rows.items()}
    print(f"{platform.processor() or platform.machine()}, best of {repeats}, wall / thread CPU")
    for name, ref in (("cold", "rect"), ("warm", "rect"), ("step_smooth", "step_rect")):
        (w, c), (rw, rc) = best[name], best[ref]
        unit, scale = ("ns/step", 1e9 / n) if name.startswith("step") else ("ms", 1e3)
        print(
            f"{name:12s} {w * scale:8.2f} / {c * scale:8.2f} {unit}   {ref:9s} {rw * scale:8.2f} / {rc * scale:8.2f}"
            f"   ratio {w / rw:5.2f} / {c / rc:5.2f}"
        )


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 7)
