"""What a user would otherwise write: the Newmark loops of the benchmarks, in numba and in plain
Python/numpy, and scipy's solve_ivp restarted at every stiffness breakpoint.

The loops are the textbook displacement form (docs/theory.md section 4) with the effective stiffness
precomputed per stiffness level, as a careful numba user writes them; they evaluate k at each
step's end and so step over the jumps (first order in the step), while gearcore lands on them.
Every step's displacement, velocity and acceleration is kept, as gearcore keeps them.
"""

from __future__ import annotations

import math

import numpy as np

import gearcore

PAIR = gearcore.GearPair()
STIFFNESS = gearcore.RectangularStiffness()
M_E = PAIR.equivalent_mass
TORQUE = 20.0
F = TORQUE / PAIR.base_radius1
MU = 2 * 0.05 * math.sqrt(M_E / STIFFNESS.mean)  # proportional damping, zeta = 0.05
SPEED = 550.0
MESH_PERIOD = 1.0 / PAIR.mesh_frequency(SPEED)
GAMMA, BETA = 0.5, 0.25


def tooth_levels(defects=()):
    """Stiffness of the double- and single-contact part of each cycle of the pinion period."""
    pinion, _ = gearcore.model.defects.tooth_factors(PAIR, defects)
    double = STIFFNESS.k_max * 0.5 * (np.roll(pinion, 1) + pinion)
    single = STIFFNESS.k_min * pinion
    return double, single


def _newmark_sdof(double, single, double_fraction, mesh_period, m, mu, f, h, n, u0):
    a0 = 1.0 / (BETA * h * h)
    a1 = GAMMA / (BETA * h)
    a2 = 1.0 / (BETA * h)
    a3 = 1.0 / (2.0 * BETA) - 1.0
    a4 = GAMMA / BETA - 1.0
    a5 = h * (GAMMA / (2.0 * BETA) - 1.0)
    z = double.size
    inverse_period = 1.0 / mesh_period
    keff_double = double + a0 * m + a1 * mu * double
    keff_single = single + a0 * m + a1 * mu * single
    u = np.empty(n)
    v = np.empty(n)
    a = np.empty(n)
    u[0] = u0
    v[0] = 0.0
    a[0] = (f - double[0] * u0) / m
    for i in range(n - 1):
        x = (i + 1) * h * inverse_period
        cycle = int(x)
        tooth = cycle % z if z > 1 else 0
        if x - cycle < double_fraction:
            k = double[tooth]
            keff = keff_double[tooth]
        else:
            k = single[tooth]
            keff = keff_single[tooth]
        c = mu * k
        p = f + m * (a0 * u[i] + a2 * v[i] + a3 * a[i]) + c * (a1 * u[i] + a4 * v[i] + a5 * a[i])
        u[i + 1] = p / keff
        a[i + 1] = a0 * (u[i + 1] - u[i]) - a2 * v[i] - a3 * a[i]
        v[i + 1] = v[i] + h * ((1.0 - GAMMA) * a[i] + GAMMA * a[i + 1])
    return u, v, a


def _newmark_2dof(k_levels, double_fraction, mesh_period, j1, j2, r1, r2, mu, t1, t2, h, n, theta0):
    """Matrix Newmark written out for 2x2, the effective stiffness inverted once per level."""
    a0 = 1.0 / (BETA * h * h)
    a1 = GAMMA / (BETA * h)
    a2 = 1.0 / (BETA * h)
    a3 = 1.0 / (2.0 * BETA) - 1.0
    a4 = GAMMA / BETA - 1.0
    a5 = h * (GAMMA / (2.0 * BETA) - 1.0)
    inverse_period = 1.0 / mesh_period
    # Keff = (k + a1 c) d d^T + a0 M per level, and its inverse.
    inv = np.empty((2, 3))  # (i11, i12, i22) of the symmetric inverse
    for level in range(2):
        w = k_levels[level] * (1.0 + a1 * mu)
        k11, k12, k22 = w * r1 * r1 + a0 * j1, w * r1 * r2, w * r2 * r2 + a0 * j2
        det = k11 * k22 - k12 * k12
        inv[level, 0], inv[level, 1], inv[level, 2] = k22 / det, -k12 / det, k11 / det
    u = np.empty((n, 2))
    v = np.empty((n, 2))
    a = np.empty((n, 2))
    u[0, 0], u[0, 1] = theta0[0], theta0[1]
    v[0, 0] = v[0, 1] = 0.0
    q = r1 * theta0[0] + r2 * theta0[1]
    a[0, 0] = (t1 - k_levels[0] * q * r1) / j1
    a[0, 1] = (t2 - k_levels[0] * q * r2) / j2
    for i in range(n - 1):
        x = (i + 1) * h * inverse_period
        level = 0 if x - int(x) < double_fraction else 1
        k = k_levels[level]
        c = mu * k
        s1 = a1 * u[i, 0] + a4 * v[i, 0] + a5 * a[i, 0]
        s2 = a1 * u[i, 1] + a4 * v[i, 1] + a5 * a[i, 1]
        damping = c * (r1 * s1 + r2 * s2)
        p1 = t1 + j1 * (a0 * u[i, 0] + a2 * v[i, 0] + a3 * a[i, 0]) + damping * r1
        p2 = t2 + j2 * (a0 * u[i, 1] + a2 * v[i, 1] + a3 * a[i, 1]) + damping * r2
        u[i + 1, 0] = inv[level, 0] * p1 + inv[level, 1] * p2
        u[i + 1, 1] = inv[level, 1] * p1 + inv[level, 2] * p2
        for d in range(2):
            a[i + 1, d] = a0 * (u[i + 1, d] - u[i, d]) - a2 * v[i, d] - a3 * a[i, d]
            v[i + 1, d] = v[i, d] + h * ((1.0 - GAMMA) * a[i, d] + GAMMA * a[i + 1, d])
    return u, v, a


def _newmark_2dof_solve(k_levels, double_fraction, mesh_period, j1, j2, r1, r2, mu, t1, t2, h, n, theta0):
    """The plain numpy user: np.linalg.solve at every step."""
    a0, a1, a2 = 1.0 / (BETA * h * h), GAMMA / (BETA * h), 1.0 / (BETA * h)
    a3, a4, a5 = 1.0 / (2.0 * BETA) - 1.0, GAMMA / BETA - 1.0, h * (GAMMA / (2.0 * BETA) - 1.0)
    mass = np.diag([j1, j2])
    aa = np.outer([r1, r2], [r1, r2])
    load = np.array([t1, t2])
    u, v, a = np.empty((n, 2)), np.empty((n, 2)), np.empty((n, 2))
    u[0], v[0] = theta0, 0.0
    a[0] = np.linalg.solve(mass, load - k_levels[0] * aa @ theta0)
    for i in range(n - 1):
        x = (i + 1) * h / mesh_period
        k = k_levels[0] if x - int(x) < double_fraction else k_levels[1]
        c = mu * k
        p = load + mass @ (a0 * u[i] + a2 * v[i] + a3 * a[i]) + c * aa @ (a1 * u[i] + a4 * v[i] + a5 * a[i])
        u[i + 1] = np.linalg.solve(k * aa + a0 * mass + a1 * c * aa, p)
        a[i + 1] = a0 * (u[i + 1] - u[i]) - a2 * v[i] - a3 * a[i]
        v[i + 1] = v[i] + h * ((1.0 - GAMMA) * a[i] + GAMMA * a[i + 1])
    return u, v, a


try:
    import numba
except ImportError:  # the numba rows are left out where numba is not installed
    numba = None

newmark_sdof_python = _newmark_sdof
newmark_2dof_python = _newmark_2dof_solve
newmark_sdof_numba = numba.njit(cache=False)(_newmark_sdof) if numba else None
newmark_2dof_numba = numba.njit(cache=False)(_newmark_2dof) if numba else None


def sdof_args(n, fs, defects=()):
    double, single = tooth_levels(defects)
    return (double, single, STIFFNESS.contact_ratio - 1.0, MESH_PERIOD, M_E, MU, F, 1.0 / fs, n, F / double[0])


def gearcore_sdof_runner(n, fs, defects=(), threads=1, method="newmark", substeps=1, record_stiffness=False):
    """The gearcore call, its inputs (timeline, start state) built here, outside the timing,
    as the peers' arguments are: n samples at fs, each of `substeps` internal steps; u, v, a
    kept (and k, the fourth array that simulate's kernel writes, with `record_stiffness`)."""
    timeline = STIFFNESS.timeline(PAIR, SPEED, defects)
    u0 = F / timeline.stiffness_at(np.zeros(1))[0]
    force = np.array([F])

    def run():
        integrator = gearcore._gearcore.Integrator(
            timeline, M_E, 0.0, MU, fs, substeps, force=force, u=u0, threads=threads, method=method
        )
        u, v, a, k = integrator.advance(n, record_stiffness=record_stiffness)
        return (u, v, a, k) if record_stiffness else (u, v, a)

    return run


def torsional_args(n, fs):
    r1, r2 = PAIR.base_radius1, PAIR.base_radius2
    theta0 = F / STIFFNESS.k_max * M_E * np.array([r1 / PAIR.inertia1, r2 / PAIR.inertia2])
    levels = np.array([STIFFNESS.k_max, STIFFNESS.k_min])
    return (
        levels,
        STIFFNESS.contact_ratio - 1.0,
        MESH_PERIOD,
        PAIR.inertia1,
        PAIR.inertia2,
        r1,
        r2,
        MU,
        TORQUE,
        TORQUE * r2 / r1,
        1.0 / fs,
        n,
        theta0,
    )


def gearcore_torsional_runner(n, fs):
    """The gearcore call of the torsional model, its inputs built outside the timing."""
    args = torsional_args(n, fs)
    r1, r2, theta0 = args[5], args[6], args[-1]
    timeline = STIFFNESS.timeline(PAIR, SPEED)
    zeros = np.zeros((2, 2))
    mass, direction = np.diag([PAIR.inertia1, PAIR.inertia2]), np.array([r1, r2])
    load, start = np.array([[TORQUE, TORQUE * r2 / r1]]), theta0.tolist()

    def run():
        integrator = gearcore._gearcore.Integrator(
            timeline, mass, 0.0, MU, fs, 1, c=zeros, k=zeros, mesh_direction=direction, force=load[0], u=start
        )
        u, v, a, _ = integrator.advance(n, record_stiffness=False)
        return u, v, a

    return run


def solve_ivp_piecewise(method, rtol, duration, fs):
    """q at the samples from solve_ivp restarted at every breakpoint, with dense output."""
    from scipy.integrate import solve_ivp

    timeline = STIFFNESS.timeline(PAIR, SPEED)
    samples = np.arange(round(duration * fs)) / fs
    q = np.empty_like(samples)
    y = np.array([F / STIFFNESS.k_max, 0.0])
    j, t0 = 0, 0.0
    while t0 < samples[-1]:
        t1 = min(timeline.segment_start(j + 1), samples[-1])
        k = timeline.stiffness_at(np.array([t0]))[0]
        c = MU * k
        sol = solve_ivp(
            lambda t, s: [s[1], (F - c * s[1] - k * s[0]) / M_E],
            (t0, t1),
            y,
            method=method,
            rtol=rtol,
            atol=rtol * F / STIFFNESS.mean,
            dense_output=True,
        )
        inside = (samples >= t0) & (samples <= t1)
        q[inside] = sol.sol(samples[inside])[0]
        y = sol.y[:, -1]
        j, t0 = j + 1, t1
    return q
