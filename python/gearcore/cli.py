"""The ``gearcore`` command (also ``python -m gearcore``).

With no arguments it simulates the paper's four cases (healthy, a localised defect on a pinion
tooth, a distributed defect on some pinion teeth, the same on all of them) and prints what it
did and what it found in the time domain.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from typing import Optional, Sequence

import numpy as np

from .defects import DistributedDefect, LocalizedDefect
from .gear import GearPair
from .simulation import simulate
from .stiffness import RectangularStiffness


def paper_cases(severity: float = 0.3, tooth: int = 0) -> dict[str, tuple]:
    """The defect sets of the paper's four simulated cases (MODEL.md section 6). The paper
    gives no distributed severities; a third of the localised one stands for small spalls."""
    return {
        "healthy": (),
        "localized (pinion tooth)": (LocalizedDefect("pinion", tooth=tooth, severity=severity),),
        "distributed (5 pinion teeth)": (DistributedDefect.half_sine("pinion", first_tooth=tooth, count=5, peak=severity / 3),),
        "distributed (all pinion teeth)": (DistributedDefect("pinion", severity=severity / 3),),
    }


def _kurtosis(x: np.ndarray) -> float:
    d = x - x.mean()
    return float(np.mean(d**4) / np.mean(d**2) ** 2)


def run_paper(args: argparse.Namespace) -> int:
    cases = paper_cases(args.severity, args.tooth)
    pair = GearPair()
    stiffness = RectangularStiffness()
    f0 = math.sqrt(stiffness.mean / pair.equivalent_mass) / (2 * math.pi)
    f1, f2 = pair.shaft_frequencies(args.speed)
    print("gearcore: the spur gear pair of Fakhfakh, Chaari & Haddar (2005)")
    print(f"  teeth {pair.z1}/{pair.z2}, module {pair.module * 1e3:g} mm, equivalent mass {pair.equivalent_mass:.5f} kg")
    print(f"  mesh stiffness {stiffness.k_min:.3g}/{stiffness.k_max:.3g} N/m, contact ratio {stiffness.contact_ratio}, "
          f"mean {stiffness.mean:.4g} N/m")
    print(f"  elastic mode {f0:.0f} Hz; at {args.speed:g} rpm: mesh {pair.mesh_frequency(args.speed):.3f} Hz, "
          f"pinion {f1:.4f} Hz, wheel {f2:.4f} Hz; torque {args.torque:g} N m")
    print()
    header = f"{'case':32s} {'steps':>10s} {'time':>8s} {'q mean':>8s} {'q min':>8s} {'q max':>8s} {'rms dyn':>8s} {'kurt':>6s}"
    print(header)
    print("-" * len(header))
    for name, defects in cases.items():
        start = time.perf_counter()
        result = simulate(pair, stiffness, defects, speed_rpm=args.speed, torque=args.torque,
                          duration=args.duration, fs=args.fs)
        elapsed = time.perf_counter() - start
        q = result.q / result.static_deflection
        steps = result.substeps * round((args.duration + result.discard) * args.fs)
        print(f"{name:32s} {steps:10d} {elapsed:7.3f}s {q.mean():8.4f} {q.min():8.4f} {q.max():8.4f} "
              f"{q.std():8.4f} {_kurtosis(q):6.3f}")
    print()
    print("q is the dynamic transmission error divided by the static deflection F / k_m "
          f"({simulate.__name__} with fs = {args.fs:g} Hz, {args.duration:g} s after the start-up transient).")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="gearcore", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command")
    paper = sub.add_parser("paper", help="simulate the paper's four cases (the default)")
    for p in (parser, paper):
        p.add_argument("--speed", type=float, default=550.0, help="pinion speed, rpm (default 550)")
        p.add_argument("--torque", type=float, default=20.0, help="pinion torque, N m (default 20)")
        p.add_argument("--severity", type=float, default=0.3, help="localised defect severity in [0, 1) (default 0.3)")
        p.add_argument("--tooth", type=int, default=0, help="defective pinion tooth (default 0)")
        p.add_argument("--duration", type=float, default=2.0, help="record length, s (default 2)")
        p.add_argument("--fs", type=float, default=20_000.0, help="output sampling rate, Hz (default 20000)")
    return parser


def main(argv: Optional[Sequence[str]] = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return run_paper(args)
    except (ValueError, TypeError, MemoryError) as exc:
        print(f"gearcore: error: {exc}", file=sys.stderr)
        return 2
