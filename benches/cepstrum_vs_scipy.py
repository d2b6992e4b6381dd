"""Time gearcore.power_cepstrum against the scipy.fft composition of the same cepstrum,
side by side in one process (PERFORMANCE.md, "The power cepstrum").

    python benches/cepstrum_vs_scipy.py [log2 sizes...]     (default: 20 24)

scipy runs on one thread (workers=2 changes nothing for one transform), gearcore on one and
on two (its default where there are two cores); each row is the minimum of several
interleaved repeats, after a warm-up call that builds the plans. The composition keeps the rounding-noise DC bin and has
no floor, so the two results differ by a constant in every coefficient (printed).
"""

import sys
import time

import numpy as np
import scipy.fft as sfft

import gearcore


def composition(x):
    return sfft.irfft(np.log(np.abs(sfft.rfft(x - x.mean())) ** 2), len(x))


def best(fn, x, repeats):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn(x)
        times.append(time.perf_counter() - start)
    return min(times)


def main(powers):
    rng = np.random.default_rng(0)
    print(
        f"{'n':>10} {'gearcore ms':>12} {'1 thread ms':>12} {'scipy.fft ms':>13} {'ratio':>7} {'1 thread':>9}"
        "   max |c - c_scipy| over j >= 1 minus its mean"
    )
    for p in powers:
        x = rng.normal(size=2**p)
        ours = lambda v: gearcore.power_cepstrum(v, scaling="spectrum")[1]  # noqa: E731
        ours_1 = lambda v: gearcore.power_cepstrum(v, scaling="spectrum", threads=1)[1]  # noqa: E731
        c, c_ref = ours(x), composition(x)  # warm-up: plans, page faults of first use
        ours_1(x)
        shift = (c - c_ref)[1:]
        repeats = 9 if p <= 20 else 5
        t_ours, t_ours_1, t_ref = [], [], []
        for _ in range(repeats):  # interleaved, so that a busy neighbour slows all alike
            t_ours.append(best(ours, x, 1))
            t_ours_1.append(best(ours_1, x, 1))
            t_ref.append(best(composition, x, 1))
        a, a1, b = min(t_ours), min(t_ours_1), min(t_ref)
        print(
            f"{2**p:>10} {a * 1e3:>12.2f} {a1 * 1e3:>12.2f} {b * 1e3:>13.2f} {a / b:>7.2f} {a1 / b:>9.2f}"
            f"   {np.max(np.abs(shift - shift.mean())):.1e}"
        )


if __name__ == "__main__":
    main([int(a) for a in sys.argv[1:]] or [20, 24])
