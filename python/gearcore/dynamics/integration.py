"""Integration of users' own linear models, on the same Rust kernels as :func:`simulate`:
:func:`newmark` (implicit Newmark) and :func:`propagate` (the exact solution over each step)."""

from __future__ import annotations

from typing import Union

import numpy as np

from .. import _gearcore, _validate

ArrayLike = Union[float, np.ndarray]


def newmark(
    m: ArrayLike,
    c: ArrayLike,
    k: ArrayLike,
    f: np.ndarray,
    dt: float,
    u0: ArrayLike = 0.0,
    v0: ArrayLike = 0.0,
    gamma: float = 0.5,
    beta: float = 0.25,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Integrate ``m u'' + c u' + k u = f(t)`` by the implicit Newmark method.

    Parameters
    ----------
    m, c, k : float or (n, n) array
        Mass (kg), damping (N s/m) and stiffness (N/m): scalars for one degree of freedom
        (m > 0, c >= 0, k >= 0), or symmetric matrices with m positive definite.
    f : array, shape (n_steps + 1,) or (n_steps + 1, n)
        Load at every step, t = i dt, N.
    dt : float
        Step, s.
    u0, v0 : float or (n,) array
        Initial displacement (m) and velocity (m/s); the initial acceleration is the one of
        equilibrium, (f[0] - c v0 - k u0) / m.
    gamma, beta : float
        Newmark parameters, gamma in [1/2, 1], beta in (0, 1/2]; (1/2, 1/4) is the
        unconditionally stable average-acceleration rule, second order.

    Returns
    -------
    u, v, a : ndarray
        Displacement, velocity and acceleration at every step, shaped like ``f``.

    Examples
    --------
    >>> import numpy as np
    >>> u, v, a = newmark(1.0, 0.0, 4.0 * np.pi**2, np.zeros(1001), 1e-3, u0=1.0)
    >>> round(float(u[1000]), 4)  # one period of a 1 Hz oscillator
    1.0
    """
    return _integrate(m, c, k, f, dt, u0, v0, gamma, beta, "newmark")


def propagate(
    m: ArrayLike,
    c: ArrayLike,
    k: ArrayLike,
    f: np.ndarray,
    dt: float,
    u0: ArrayLike = 0.0,
    v0: ArrayLike = 0.0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Integrate ``m u'' + c u' + k u = f(t)`` exactly over each step, for a load linear in
    time between the samples of ``f``.

    The exact sibling of :func:`newmark`, with the same arguments and results: for one degree
    of freedom the closed-form damped oscillator (k > 0), for matrices the matrix exponential
    of the first-order system (scaling and squaring with the degree-13 Pade approximant,
    Higham 2005, as scipy.linalg.expm), computed once and reused for every step. There is no
    discretisation error for a constant load; a load that is not linear between samples is
    approximated to second order in the step.

    Examples
    --------
    >>> import numpy as np
    >>> u, v, a = propagate(1.0, 0.0, 4.0 * np.pi**2, np.zeros(11), 0.1, u0=1.0)
    >>> round(float(u[10]), 12)  # one period of a 1 Hz oscillator, in 10 steps
    1.0
    """
    return _integrate(m, c, k, f, dt, u0, v0, 0.5, 0.25, "exact")


def _integrate(
    m: ArrayLike,
    c: ArrayLike,
    k: ArrayLike,
    f: np.ndarray,
    dt: float,
    u0: ArrayLike,
    v0: ArrayLike,
    gamma: float,
    beta: float,
    method: str,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    dt = _validate.positive("dt", dt)
    scalar = np.ndim(m) == 0
    if scalar:
        mass = _validate.positive("m", m)
        damping = _validate.non_negative("c", c)
        stiffness = _validate.non_negative("k", k)
        if method == "exact" and stiffness == 0.0:
            raise ValueError("k: expected a value > 0 for propagate (the oscillator's closed form)")
        force = _validate.float_array("f", f, 1)
        n_steps = force.size - 1
        if n_steps < 1:
            raise ValueError("f: expected at least two samples (n_steps + 1 with n_steps >= 1)")
        _validate.memory(3 * force.size, "this integration")
        # One extra load sample lets the kernel take the step past the last one it records.
        force = np.append(force, force[-1])
        run = _gearcore.Integrator(
            stiffness,
            mass,
            damping,
            0.0,
            1.0 / dt,
            1,
            method=method,
            gamma=gamma,
            beta=beta,
            force_interval=dt,
            u=_validate.real("u0", u0),
            v=_validate.real("v0", v0),
        )
        u, v, a, _ = run.advance(force.size - 1, record_stiffness=False, force=force)
        return u, v, a
    matrices = [_validate.float_array(name, x, 2) for name, x in (("m", m), ("c", c), ("k", k))]
    n = matrices[0].shape[0]
    for name, x in zip("mck", matrices):
        if x.shape != (n, n):
            raise ValueError(f"{name}: expected a square ({n}, {n}) matrix like m, got shape {x.shape}")
    force = _validate.float_array("f", f, 2)
    if force.shape[1] != n or force.shape[0] < 2:
        raise ValueError(f"f: expected shape (n_steps + 1, {n}) with n_steps >= 1, got {force.shape}")
    _validate.memory(3 * force.size, "this integration")
    initial = []
    for name, value in (("u0", u0), ("v0", v0)):
        values = _validate.float_array(name, value, (0, 1))
        if np.ndim(value) == 0:  # a scalar for every DOF (float_array makes it shape (1,))
            values = np.broadcast_to(values, (n,))
        if values.shape != (n,):
            raise ValueError(f"{name}: expected {n} values, got shape {values.shape}")
        initial.append(values.tolist())
    force = np.concatenate([force, force[-1:]])
    m_matrix, c_matrix, k_matrix = matrices
    run = _gearcore.Integrator(
        0.0,
        m_matrix,
        0.0,
        0.0,
        1.0 / dt,
        1,
        c=c_matrix,
        k=k_matrix,
        method=method,
        gamma=gamma,
        beta=beta,
        force_interval=dt,
        u=initial[0],
        v=initial[1],
    )
    u, v, a, _ = run.advance(force.shape[0] - 1, record_stiffness=False, force=force)
    return u, v, a
