"""simulate(method="exact") against scipy's solve_ivp restarted at every breakpoint, at tight
tolerance, and Newmark's convergence to it (issue 8)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import gearcore


def solve_ivp_reference(result: gearcore.SimulationResult, timeline) -> np.ndarray:
    """q at result.t by DOP853 at rtol 1e-13, one call per constant-stiffness segment."""
    pair, k_m = result.pair, result.stiffness_model.mean
    m = pair.equivalent_mass
    force = result.torque / pair.base_radius1
    if result.damping == "proportional":
        c_of = lambda k: 2 * result.damping_ratio * math.sqrt(m / k_m) * k  # noqa: E731
    else:
        c_of = lambda k: 2 * result.damping_ratio * math.sqrt(k_m * m)  # noqa: E731
    t_end = result.t[-1]
    y = np.array([force / timeline.stiffness_at(np.zeros(1))[0], 0.0])
    q = np.full(result.t.size, np.nan)
    j, t0 = 0, 0.0
    while t0 < t_end:
        t1 = min(timeline.segment_start(j + 1), t_end)
        if t1 > t0:
            k = float(timeline.stiffness_at(np.array([t0]))[0])
            c = c_of(k)
            sol = solve_ivp(lambda t, s: [s[1], (force - c * s[1] - k * s[0]) / m], (t0, t1), y,
                            method="DOP853", rtol=1e-13, atol=1e-13 * result.static_deflection, dense_output=True)
            inside = (result.t >= t0) & (result.t <= t1)
            q[inside] = sol.sol(result.t[inside])[0]
            y = sol.y[:, -1]
        j, t0 = j + 1, t1
    return q


@pytest.mark.parametrize("damping", ["proportional", "constant"])
@pytest.mark.parametrize("defects", [(), (gearcore.LocalizedDefect("pinion", 2, 0.3),),
                                     (gearcore.DistributedDefect("wheel", severity=0.1),)], ids=["healthy", "crack", "wear"])
def test_exact_method_matches_solve_ivp_to_1e_10_of_the_static_deflection(defects, damping):
    result = gearcore.simulate(defects=defects, damping=damping, method="exact", duration=0.03, discard=0.0)
    timeline = result.stiffness_model.timeline(result.pair, result.speed_rpm, defects)
    reference = solve_ivp_reference(result, timeline)
    error = np.abs(result.q - reference).max() / result.static_deflection
    assert error < 1e-10, f"{error:.2e}"


def test_exact_method_is_one_step_per_sample_by_default_and_newmark_converges_to_it():
    exact = gearcore.simulate(method="exact", duration=0.1)
    assert exact.substeps == 1
    errors = [np.abs(gearcore.simulate(duration=0.1, substeps=s).q - exact.q).max() / exact.static_deflection
              for s in (10, 20, 40)]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all((orders > 1.9) & (orders < 2.1)), errors


def test_exact_method_options_are_checked():
    with pytest.raises(ValueError, match="method"):
        gearcore.simulate(method="rk4", duration=0.01)
    with pytest.raises(ValueError, match="method"):
        gearcore.simulate(method="exact", model="torsional", duration=0.01)
    with pytest.raises(ValueError, match="method"):
        gearcore.simulate(method="exact", stiffness=gearcore.FourierStiffness(), duration=0.01)
