"""The Newmark integrator called directly: one and several degrees of freedom against the closed-form
damped oscillator and scipy's solve_ivp, and energy conservation without damping.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp

from gearcore import (
    newmark,
)
from tests._helpers import free

# --------------------------------------------------------------------------------------------
# Constant stiffness: closed form and solve_ivp


def test_newmark_sdof_free_and_forced_match_closed_form_and_solve_ivp():
    m, k = 0.5, 2.0e5  # w = 632 rad/s
    c = 2 * 0.03 * math.sqrt(k * m)
    dt = 2e-6
    n = 25_000  # 50 ms, 5 periods
    t = np.arange(n + 1) * dt
    omega = 2 * math.pi * 70.0
    f = 40.0 + 15.0 * np.sin(omega * t)
    u0, v0 = 1e-4, -0.05
    u, v, a = newmark(m, c, k, f, dt, u0=u0, v0=v0)
    # Closed form: particular harmonic + static, plus the free response fixing the start.
    h = 1.0 / (k - m * omega**2 + 1j * c * omega)
    up = 40.0 / k + 15.0 * np.imag(h * np.exp(1j * omega * t))
    vp = 15.0 * np.imag(1j * omega * h * np.exp(1j * omega * t))
    x, xv = free(u0 - up[0], v0 - vp[0], math.sqrt(k / m), c / (2 * math.sqrt(k * m)), t)
    scale = np.max(np.abs(up + x))
    np.testing.assert_allclose(u, up + x, rtol=0, atol=1e-5 * scale)
    np.testing.assert_allclose(v, vp + xv, rtol=0, atol=1e-5 * scale * math.sqrt(k / m))
    exact_a = (f - c * (vp + xv) - k * (up + x)) / m
    np.testing.assert_allclose(a, exact_a, rtol=0, atol=1e-5 * scale * k / m)

    sol = solve_ivp(
        lambda s, y: [y[1], (40.0 + 15.0 * math.sin(omega * s) - c * y[1] - k * y[0]) / m],
        (0, t[-1]),
        [u0, v0],
        t_eval=t[::100],
        method="DOP853",
        rtol=1e-11,
        atol=1e-14,
    )
    np.testing.assert_allclose(sol.y[0], (up + x)[::100], rtol=0, atol=1e-9 * scale)  # the references agree
    np.testing.assert_allclose(u[::100], sol.y[0], rtol=0, atol=1e-5 * scale)


def test_newmark_matrices_match_solve_ivp_on_a_damped_three_dof_system():
    m = np.diag([1.0, 2.0, 0.5])
    k = np.array([[3e4, -1e4, 0.0], [-1e4, 2.5e4, -1.5e4], [0.0, -1.5e4, 1.5e4]])
    c = np.array([[6.0, -1.0, 0.0], [-1.0, 3.0, -0.5], [0.0, -0.5, 2.0]])  # not proportional
    dt = 1e-5
    n = 20_000  # 0.2 s
    t = np.arange(n + 1) * dt
    w = 2 * math.pi * 25.0
    load = np.outer(np.sin(w * t), [10.0, 0.0, -4.0]) + np.array([0.0, 5.0, 0.0])
    u0, v0 = np.array([1e-3, 0.0, -2e-3]), np.array([0.0, 0.05, 0.0])
    u, v, a = newmark(m, c, k, load, dt, u0=u0, v0=v0)
    assert u.shape == v.shape == a.shape == (n + 1, 3)
    minv = np.linalg.inv(m)

    def rhs(s, y):
        f = np.sin(w * s) * np.array([10.0, 0.0, -4.0]) + np.array([0.0, 5.0, 0.0])
        return np.concatenate([y[3:], minv @ (f - c @ y[3:] - k @ y[:3])])

    every = 50
    sol = solve_ivp(
        rhs, (0, t[-1]), np.concatenate([u0, v0]), t_eval=t[::every], method="DOP853", rtol=1e-11, atol=1e-14
    )
    scale = np.max(np.abs(sol.y[:3]))
    np.testing.assert_allclose(u[::every], sol.y[:3].T, rtol=0, atol=2e-5 * scale)
    np.testing.assert_allclose(v[::every], sol.y[3:].T, rtol=0, atol=2e-5 * scale * 250)
    accel = np.array([rhs(s, y)[3:] for s, y in zip(sol.t, sol.y.T)])
    np.testing.assert_allclose(a[::every], accel, rtol=0, atol=2e-5 * scale * 250**2)


# --------------------------------------------------------------------------------------------
# Energy without damping


def test_newmark_undamped_free_vibration_conserves_energy():
    m, k = 0.10745, 6e7
    u, v, _ = newmark(m, 0.0, k, np.zeros(100_001), 1e-6, u0=2e-5, v0=0.3)
    energy = 0.5 * m * v**2 + 0.5 * k * u**2
    assert np.max(np.abs(energy / energy[0] - 1)) < 1e-11
