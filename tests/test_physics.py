"""Physics verification of gearcore against independent references.

Every assertion compares with something the package does not compute: the numbers of
docs/theory.md, formulas written out here (the mesh stiffness rule of docs/theory.md section 2, the closed
form damped oscillator, its exact propagation across constant-stiffness segments), or
scipy.integrate.solve_ivp. The exceptions are the comparisons of runs of different resolution
(accuracy of the defaults) and of the two models of the same physics (torsional vs elastic).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from gearcore import (
    DistributedDefect,
    FourierStiffness,
    GearPair,
    LocalizedDefect,
    RectangularStiffness,
    mesh_stiffness,
    newmark,
    simulate,
)

# docs/theory.md section 1, written out independently of the package.
Z1, Z2 = 22, 44
MODULE = 2e-3
ALPHA = math.radians(20.0)
FACE = 0.02
RHO = 7800.0
N1 = 550.0
K_MAX, K_MIN, EPS = 6e7, 3e7, 1.66
T_E = 60.0 / (Z1 * N1)
R1, R2 = MODULE * Z1 / 2 * math.cos(ALPHA), MODULE * Z2 / 2 * math.cos(ALPHA)
J1 = RHO * math.pi * FACE * (MODULE * Z1 / 2) ** 4 / 2
J2 = RHO * math.pi * FACE * (MODULE * Z2 / 2) ** 4 / 2
M_E = J1 * J2 / (J1 * R2**2 + J2 * R1**2)
K_M = K_MAX * (EPS - 1) + K_MIN * (2 - EPS)
TORQUE = 20.0
F = TORQUE / R1
STATIC = F / K_M


# --------------------------------------------------------------------------------------------
# References


def free(x0, v0, w, zeta, t):
    """Free vibration of x'' + 2 zeta w x' + w^2 x = 0 (zeta < 1) after time t: (x, v)."""
    s = zeta * w
    wd = w * math.sqrt(1.0 - zeta * zeta)
    e = np.exp(-s * t)
    c, sn = np.cos(wd * t), np.sin(wd * t)
    return e * (x0 * c + (v0 + s * x0) / wd * sn), e * (v0 * c - (w * w * x0 + s * v0) / wd * sn)


def exact_constant(m, c, k, f, u0, v0, t):
    """Exact (u, v) of m u'' + c u' + k u = f (constants) after time t from (u0, v0)."""
    x, v = free(u0 - f / k, v0, math.sqrt(k / m), c / (2 * math.sqrt(k * m)), t)
    return x + f / k, v


def tooth_mult(pinion, wheel):
    """mult(n) = pinion[n mod Z1] * wheel[n mod Z2] (docs/theory.md section 2) as a function."""
    return lambda n: pinion[n % len(pinion)] * wheel[n % len(wheel)]


def segment_level(j, mult, k_max=K_MAX, k_min=K_MIN):
    """docs/theory.md section 2: segment 2n is cycle n's double contact, 2n + 1 its single contact."""
    n = j // 2
    if j % 2 == 0:
        return k_max * (mult(n - 1) + mult(n)) / 2  # n - 1 = -1 wraps to tooth Z - 1
    return k_min * mult(n)


def segment_start(j, t_e=None, eps=EPS):
    t_e = T_E if t_e is None else t_e
    n = j // 2
    return (n + (eps - 1) * (j % 2)) * t_e


def exact_piecewise(times, mult, c_const, c_prop, force, u0, v0, m=M_E, t_e=None):
    """Exact solution of m q'' + c(t) q' + k(t) q = F for the rectangular wave, at sorted
    sample times, by closed-form propagation across each constant segment."""
    q = np.empty_like(times)
    v = np.empty_like(times)
    j, u_j, v_j = 0, u0, v0
    while segment_start(j, t_e) <= times[-1]:
        t0, t1 = segment_start(j, t_e), segment_start(j + 1, t_e)
        k = segment_level(j, mult)
        c = c_const + c_prop * k
        lo, hi = np.searchsorted(times, [t0, t1], side="left")
        q[lo:hi], v[lo:hi] = exact_constant(m, c, k, force, u_j, v_j, times[lo:hi] - t0)
        u_j, v_j = exact_constant(m, c, k, force, u_j, v_j, t1 - t0)
        j += 1
    return q, v


def healthy(n):
    return 1.0


# --------------------------------------------------------------------------------------------
# docs/theory.md section 1


def test_paper_data_set_numbers():
    pair = GearPair()
    assert pair.base_radius1 == pytest.approx(20.673e-3, abs=1e-6)
    assert pair.base_radius2 == pytest.approx(41.346e-3, abs=1e-6)
    assert pair.inertia1 == pytest.approx(5.7403e-5, rel=1e-4)
    assert pair.inertia2 == pytest.approx(9.1845e-4, rel=1e-4)
    assert pair.equivalent_mass == pytest.approx(0.10745, abs=1e-5)
    assert pair.contact_ratio == pytest.approx(1.656, abs=5e-4)
    assert pair.mesh_frequency(N1) == pytest.approx(201.667, abs=1e-3)
    assert 1 / pair.mesh_frequency(N1) == pytest.approx(4.9587e-3, abs=1e-7)
    f1, f2 = pair.shaft_frequencies(N1)
    assert (f1, f2) == (pytest.approx(9.1667, abs=1e-4), pytest.approx(4.5833, abs=1e-4))
    assert pair.transmission_ratio == pytest.approx(0.5)
    k_m = RectangularStiffness().mean
    assert k_m == pytest.approx(4.98e7, rel=1e-12)
    f0 = math.sqrt(k_m / pair.equivalent_mass) / (2 * math.pi)
    assert f0 == pytest.approx(3426, abs=1)
    assert F == pytest.approx(967, abs=1)
    assert STATIC == pytest.approx(19.4e-6, abs=0.1e-6)


def test_paper_numbers_agree_with_the_formulas_written_out_here():
    pair = GearPair()
    assert pair.base_radius1 == pytest.approx(R1, rel=1e-14)
    assert pair.base_radius2 == pytest.approx(R2, rel=1e-14)
    assert pair.inertia1 == pytest.approx(J1, rel=1e-14)
    assert pair.inertia2 == pytest.approx(J2, rel=1e-14)
    assert pair.equivalent_mass == pytest.approx(M_E, rel=1e-14)
    # Standard full-depth teeth (addendum = module): length of action over the base pitch.
    ra1, ra2 = MODULE * Z1 / 2 + MODULE, MODULE * Z2 / 2 + MODULE
    a = MODULE * (Z1 + Z2) / 2
    length = math.sqrt(ra1**2 - R1**2) + math.sqrt(ra2**2 - R2**2) - a * math.sin(ALPHA)
    assert pair.contact_ratio == pytest.approx(length / (math.pi * MODULE * math.cos(ALPHA)), rel=1e-12)
    result = simulate(duration=1e-3, discard=0.0)
    assert result.static_deflection == pytest.approx(STATIC, rel=1e-12)
    assert result.mesh_frequency == pytest.approx(Z1 * N1 / 60, rel=1e-14)


def test_local_natural_frequencies_and_damping_ratios_of_model_section_4():
    # docs/theory.md section 4 quotes 3763 Hz at k_max and 2661 Hz at k_min; sqrt(k / m_e) / 2 pi
    # with m_e = 0.10745 kg gives 3760.9 and 2659.4 Hz (0.06 % lower, see the report).
    assert math.sqrt(K_MAX / M_E) / (2 * math.pi) == pytest.approx(3763, rel=1e-3)
    assert math.sqrt(K_MIN / M_E) / (2 * math.pi) == pytest.approx(2661, rel=1e-3)
    # Proportional damping with mu from k_m: effective ratios 0.039 at k_min, 0.055 at k_max.
    mu = 2 * 0.05 * math.sqrt(M_E / K_M)
    assert mu * K_MIN / (2 * math.sqrt(K_MIN * M_E)) == pytest.approx(0.039, abs=5e-4)
    assert mu * K_MAX / (2 * math.sqrt(K_MAX * M_E)) == pytest.approx(0.055, abs=5e-4)
    result = simulate(duration=0.01, damping_ratio=0.05)
    # Default discard: 20 time constants at the smallest stiffness (31 ms for the paper's case).
    assert result.record.discard == pytest.approx(20 / (mu * K_MIN / (2 * M_E)), abs=1 / result.fs)


# --------------------------------------------------------------------------------------------
# Mesh stiffness (docs/theory.md section 2)

FRACTIONS = np.array([0.01, 0.2, 0.5, 0.659, 0.661, 0.8, 0.99])


def probe_times(n_cycles, first_cycle=0):
    cycles = np.arange(first_cycle, first_cycle + n_cycles)
    times = ((cycles[:, None] + FRACTIONS[None, :]) * T_E).ravel()
    return times, np.repeat(cycles, FRACTIONS.size), np.tile(FRACTIONS, n_cycles)


def expected_levels(cycles, fractions, mult):
    return np.array([segment_level(2 * n + (f >= EPS - 1), mult) for n, f in zip(cycles, fractions)])


def test_healthy_wave_levels_and_mean():
    t, cycles, frac = probe_times(50)
    k = mesh_stiffness(t)
    np.testing.assert_array_equal(k, np.where(frac < EPS - 1, K_MAX, K_MIN))
    fine = (np.arange(200_000) + 0.5) * (10 * T_E / 200_000)
    assert mesh_stiffness(fine).mean() == pytest.approx(K_M, rel=1e-4)


def test_breakpoints_are_at_n_te_and_n_plus_eps_minus_one_te_half_open():
    defects = [LocalizedDefect("pinion", tooth=3, severity=0.3), LocalizedDefect("wheel", tooth=7, severity=0.2)]
    pinion = np.ones(Z1)
    pinion[3] = 0.7
    wheel = np.ones(Z2)
    wheel[7] = 0.8
    mult = tooth_mult(pinion, wheel)
    delta = 1e-7 * T_E
    for j in range(1, 2 * 2 * Z2 + 3):
        tb = segment_start(j)
        k = mesh_stiffness(np.array([tb - delta, tb, tb + delta]), defects=defects)
        assert k[0] == pytest.approx(segment_level(j - 1, mult), rel=1e-15), f"before breakpoint {j}"
        assert k[1] == pytest.approx(segment_level(j, mult), rel=1e-15), f"on breakpoint {j}"
        assert k[2] == pytest.approx(segment_level(j, mult), rel=1e-15), f"after breakpoint {j}"


def test_pinion_localized_defect_is_periodic_with_the_pinion_and_not_the_mesh():
    defect = LocalizedDefect("pinion", tooth=5, severity=0.3)
    t, cycles, frac = probe_times(3 * Z1)
    pinion = np.ones(Z1)
    pinion[5] = 0.7
    mult = tooth_mult(pinion, np.ones(Z2))
    k = mesh_stiffness(t, defects=[defect])
    np.testing.assert_allclose(k, expected_levels(cycles, frac, mult), rtol=1e-15)
    assert k.min() == pytest.approx(0.7 * K_MIN)  # single contact of the cracked tooth
    assert np.any(np.isclose(k, 0.85 * K_MAX))  # both its double contacts
    period = 60.0 / N1  # 1 / f1 = Z1 T_e
    assert period == pytest.approx(Z1 * T_E, rel=1e-15)
    np.testing.assert_array_equal(mesh_stiffness(t + period, defects=[defect]), k)
    assert not np.array_equal(mesh_stiffness(t + T_E, defects=[defect]), k)
    for shift in range(1, Z1):  # no shorter period
        assert not np.array_equal(mesh_stiffness(t + shift * T_E, defects=[defect]), k)


def test_wheel_localized_defect_is_periodic_with_the_wheel_and_not_the_pinion():
    defect = LocalizedDefect("wheel", tooth=30, severity=0.25)
    t, cycles, frac = probe_times(2 * Z2)
    wheel = np.ones(Z2)
    wheel[30] = 0.75
    k = mesh_stiffness(t, defects=[defect])
    np.testing.assert_allclose(k, expected_levels(cycles, frac, tooth_mult(np.ones(Z1), wheel)), rtol=1e-15)
    period = 60.0 / N1 * Z2 / Z1  # 1 / f2
    np.testing.assert_array_equal(mesh_stiffness(t + period, defects=[defect]), k)
    assert not np.array_equal(mesh_stiffness(t + 60.0 / N1, defects=[defect]), k)  # 1 / f1
    assert not np.array_equal(mesh_stiffness(t + T_E, defects=[defect]), k)


def test_cycle_zero_shares_its_double_contact_with_the_last_teeth():
    k = mesh_stiffness(np.array([0.1 * T_E]), defects=[LocalizedDefect("pinion", tooth=Z1 - 1, severity=0.4)])
    assert k[0] == pytest.approx(K_MAX * (0.6 + 1.0) / 2)
    k = mesh_stiffness(np.array([0.1 * T_E]), defects=[LocalizedDefect("wheel", tooth=Z2 - 1, severity=0.4)])
    assert k[0] == pytest.approx(K_MAX * (0.6 + 1.0) / 2)


def test_distributed_defect_on_all_teeth_is_periodic_with_the_mesh_and_lower_by_its_factor():
    defect = DistributedDefect("pinion", severity=0.1)
    t, cycles, frac = probe_times(2 * Z2)
    k = mesh_stiffness(t, defects=[defect])
    np.testing.assert_allclose(k, 0.9 * mesh_stiffness(t), rtol=1e-15)
    np.testing.assert_allclose(k, 0.9 * np.where(frac < EPS - 1, K_MAX, K_MIN), rtol=1e-15)
    np.testing.assert_array_equal(mesh_stiffness(t + T_E, defects=[defect]), k)
    wheel = mesh_stiffness(t, defects=[DistributedDefect("wheel", severity=0.1)])
    np.testing.assert_allclose(wheel, k, rtol=1e-15)


def test_distributed_half_sine_defect_and_combined_gears_follow_the_product_rule():
    spall = DistributedDefect.half_sine("pinion", first_tooth=8, count=5, peak=0.1)
    crack = LocalizedDefect("wheel", tooth=12, severity=0.3)
    pinion = np.ones(Z1)
    for i in range(5):
        pinion[8 + i] = 1 - 0.1 * math.sin(math.pi * (i + 1) / 6)
    wheel = np.ones(Z2)
    wheel[12] = 0.7
    t, cycles, frac = probe_times(2 * Z2)
    k = mesh_stiffness(t, defects=[spall, crack])
    np.testing.assert_allclose(k, expected_levels(cycles, frac, tooth_mult(pinion, wheel)), rtol=1e-14)
    # lcm(Z1, Z2) = Z2 cycles: periodic with 1 / f2.
    np.testing.assert_array_equal(mesh_stiffness(t + Z2 * T_E, defects=[spall, crack]), k)


def test_levels_stay_exact_ten_minutes_in():
    defect = LocalizedDefect("pinion", tooth=2, severity=0.3)
    first = int(600.0 / T_E)  # cycle ~ 121000
    t, cycles, frac = probe_times(Z1, first_cycle=first)
    pinion = np.ones(Z1)
    pinion[2] = 0.7
    k = mesh_stiffness(t, defects=[defect])
    np.testing.assert_allclose(k, expected_levels(cycles, frac, tooth_mult(pinion, np.ones(Z2))), rtol=1e-15)


def test_fourier_stiffness_is_paper_eq_4():
    harmonics = 15
    t = np.linspace(0, 3 * T_E, 301)
    dk = K_MAX - K_MIN
    i = np.arange(1, harmonics + 1)[:, None]
    phase = 2 * np.pi * i * t[None, :] / T_E
    angle = 2 * np.pi * i * (EPS - 1)
    terms = (np.sin(angle) * np.cos(phase) + (1 - np.cos(angle)) * np.sin(phase)) / i
    series = K_M + dk / np.pi * np.sum(terms, axis=0)
    np.testing.assert_allclose(mesh_stiffness(t, stiffness=FourierStiffness(harmonics=harmonics)), series, rtol=1e-12)


# --------------------------------------------------------------------------------------------
# Two models of the same physics


@pytest.mark.parametrize("damping", ["proportional", "constant"])
def test_torsional_and_elastic_models_agree_to_rounding(damping):
    kwargs = dict(duration=0.3, damping=damping, defects=[LocalizedDefect("pinion", tooth=4, severity=0.3)])
    elastic = simulate(model="elastic", **kwargs)
    torsional = simulate(model="torsional", **kwargs)
    np.testing.assert_array_equal(elastic.t, torsional.t)
    np.testing.assert_array_equal(elastic.stiffness, torsional.stiffness)
    w0 = 2 * math.pi * 3426.0
    np.testing.assert_allclose(torsional.q, elastic.q, rtol=0, atol=1e-11 * STATIC)
    np.testing.assert_allclose(torsional.velocity, elastic.velocity, rtol=0, atol=1e-11 * STATIC * w0)
    np.testing.assert_allclose(torsional.acceleration, elastic.acceleration, rtol=0, atol=1e-11 * STATIC * w0**2)
    np.testing.assert_allclose(R1 * torsional.theta1 + R2 * torsional.theta2, torsional.q, rtol=0, atol=1e-14 * STATIC)
    np.testing.assert_allclose(
        R1 * torsional.omega1 + R2 * torsional.omega2, torsional.velocity, rtol=0, atol=1e-14 * STATIC * w0
    )
    # The rigid-body mode (r1 theta1 = -r2 theta2, M-orthogonal coordinate J1 theta1 / r1 -
    # J2 theta2 / r2) is not forced: it moves only by rounding.
    rigid = J1 * torsional.theta1 / R1 - J2 * torsional.theta2 / R2
    assert np.max(np.abs(rigid)) < 1e-6 * np.max(np.abs(J1 * torsional.theta1 / R1))


@pytest.mark.parametrize("model", ["elastic", "torsional"])
def test_discarded_start_then_record_is_bit_identical_to_one_longer_run(model):
    # simulate runs the discarded start and the record as two kernel calls (state in, state
    # out); that must equal recording everything in one call.
    kwargs = dict(model=model, defects=[LocalizedDefect("pinion", tooth=2, severity=0.3)], substeps=20)
    split = simulate(discard=0.01, duration=0.03, **kwargs)
    whole = simulate(discard=0.0, duration=0.04, **kwargs)
    np.testing.assert_array_equal(split.t, whole.t[200:])
    np.testing.assert_array_equal(split.q, whole.q[200:])
    np.testing.assert_array_equal(split.velocity, whole.velocity[200:])
    np.testing.assert_array_equal(split.acceleration, whole.acceleration[200:])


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


@pytest.mark.slow
def test_simulate_with_constant_stiffness_matches_closed_form_and_solve_ivp():
    k = K_M
    stiffness = RectangularStiffness(k_max=k, k_min=k)
    omega = 2 * math.pi * 27.5  # the injection pump's f_i = 6 f2
    torque = lambda t: TORQUE * (1 + 0.2 * np.sin(omega * t))  # noqa: E731
    result = simulate(stiffness=stiffness, torque=torque, duration=0.05)
    np.testing.assert_array_equal(result.stiffness, k)
    c = 2 * 0.05 * math.sqrt(M_E / K_M) * k
    # Closed form for the exact sine load. simulate interpolates the samples linearly, which
    # lifts the chord by (omega / fs)^2 / 12 = 6e-6 of the harmonic part (0.2 F / k) on average:
    # 1.2e-6 of the static deflection, the tolerance here. solve_ivp below sees the same load.
    h = 1.0 / (k - M_E * omega**2 + 1j * c * omega)
    f0, f1 = F, 0.2 * F
    up = lambda s: f0 / k + f1 * np.imag(h * np.exp(1j * omega * s))  # noqa: E731
    vp = lambda s: f1 * np.imag(1j * omega * h * np.exp(1j * omega * s))  # noqa: E731
    u0 = F / k  # start from the static deflection at rest
    x, xv = free(u0 - up(0.0), 0.0 - vp(0.0), math.sqrt(k / M_E), c / (2 * math.sqrt(k * M_E)), result.t)
    np.testing.assert_allclose(result.q, up(result.t) + x, rtol=0, atol=2e-6 * STATIC)
    np.testing.assert_allclose(result.velocity, vp(result.t) + xv, rtol=0, atol=2e-6 * STATIC * omega)
    # solve_ivp with the load simulate actually applies: torque samples at fs, linear between.
    t_samples = np.arange(round((result.t[-1] + 2 / result.fs) * result.fs)) / result.fs
    f_samples = torque(t_samples) / R1
    sol = solve_ivp(
        lambda s, y: [y[1], (np.interp(s, t_samples, f_samples) - c * y[1] - k * y[0]) / M_E],
        (0, result.t[-1]),
        [u0, 0.0],
        t_eval=result.t,
        method="DOP853",
        rtol=1e-10,
        atol=1e-6 * STATIC * 1e-6,
    )
    np.testing.assert_allclose(result.q, sol.y[0], rtol=0, atol=1e-7 * STATIC)
    np.testing.assert_allclose(result.velocity, sol.y[1], rtol=0, atol=1e-7 * STATIC * 2 * math.pi * 3426)


@pytest.mark.slow
def test_simulate_with_constant_stiffness_and_fast_load_matches_solve_ivp():
    # A load at 1.5 kHz, between f_e harmonics and f0: the sampled (piecewise linear) load is
    # the reference's input, integrated adaptively to 1e-10.
    k = K_M
    omega = 2 * math.pi * 1500.0
    torque = lambda t: TORQUE * (1 + 0.3 * np.sin(omega * t))  # noqa: E731
    result = simulate(
        stiffness=RectangularStiffness(k_max=k, k_min=k),
        torque=torque,
        duration=0.02,
        damping="constant",
        discard=0.005,
    )
    c = 2 * 0.05 * math.sqrt(K_M * M_E)
    t_samples = np.arange(round((result.t[-1] + 2 / result.fs) * result.fs)) / result.fs
    f_samples = torque(t_samples) / R1
    sol = solve_ivp(
        lambda s, y: [y[1], (np.interp(s, t_samples, f_samples) - c * y[1] - k * y[0]) / M_E],
        (0, result.t[-1]),
        [F / k, 0.0],
        t_eval=result.t,
        method="DOP853",
        rtol=1e-10,
        atol=1e-14,
        max_step=1 / result.fs,
    )
    err = np.max(np.abs(result.q - sol.y[0])) / STATIC
    print(f"constant k, 1.5 kHz load: max |q - solve_ivp| = {err:.2e} of F/k_m")
    assert err < 1e-5


@pytest.mark.slow
@pytest.mark.parametrize("model", ["elastic", "torsional"])
def test_sampled_load_with_defect_matches_solve_ivp_segment_by_segment(model):
    # A load torque with a 1 kHz component on the cracked-tooth mesh: solve_ivp restarted at
    # every breakpoint (constant k inside each run), with the load simulate applies (samples at
    # fs, linear between).
    omega = 2 * math.pi * 1000.0
    torque = lambda t: TORQUE * (1 + 0.3 * np.sin(omega * t))  # noqa: E731
    result = simulate(
        torque=torque,
        duration=0.012,
        discard=0.004,
        model=model,
        defects=[LocalizedDefect("pinion", tooth=1, severity=0.3)],
    )
    pinion = np.ones(Z1)
    pinion[1] = 0.7
    mult = tooth_mult(pinion, np.ones(Z2))
    t_samples = np.arange(round((result.t[-1] + 2 / result.fs) * result.fs)) / result.fs
    f_samples = torque(t_samples) / R1
    mu = _mu()
    y = np.array([f_samples[0] / segment_level(0, mult), 0.0])
    q = np.empty_like(result.t)
    j = 0
    while segment_start(j) <= result.t[-1]:
        a, b, k = segment_start(j), segment_start(j + 1), segment_level(j, mult)
        sel = (result.t >= a) & (result.t < b)
        sol = solve_ivp(
            lambda s, y: [y[1], (np.interp(s, t_samples, f_samples) - mu * k * y[1] - k * y[0]) / M_E],
            (a, b),
            y,
            t_eval=np.concatenate([result.t[sel], [b]]),
            method="DOP853",
            rtol=1e-10,
            atol=1e-16,
            max_step=1 / result.fs,
        )
        q[sel] = sol.y[0][:-1]
        y = sol.y[:, -1]
        j += 1
    err = np.max(np.abs(result.q - q)) / STATIC
    print(f"sampled load, cracked tooth, {model}: max |q - solve_ivp| = {err:.2e} of F/k_m")
    assert err < 1e-4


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


def test_simulate_undamped_conserves_energy_within_each_constant_segment():
    result = simulate(damping_ratio=0.0, duration=0.1, defects=[LocalizedDefect("pinion", tooth=1, severity=0.3)])
    assert result.record.discard == 0.0
    t, q, v, k = result.t, result.q, result.velocity, result.stiffness
    energy = 0.5 * M_E * v**2 + 0.5 * k * q**2 - F * q
    x = t / T_E
    cycle = np.floor(x)
    frac = x - cycle
    segment = 2 * cycle.astype(int) + (frac >= EPS - 1)
    # Leave out samples within rounding of a breakpoint (their side is a convention).
    near = (np.minimum(frac, np.abs(frac - (EPS - 1))) * T_E < 1e-9) | ((1 - frac) * T_E < 1e-9)
    scale = 0.5 * F**2 / K_MIN
    spreads = []
    pinion = np.ones(Z1)
    pinion[1] = 0.7
    mult = tooth_mult(pinion, np.ones(Z2))
    for j in np.unique(segment[~near]):
        sel = (segment == j) & ~near
        np.testing.assert_array_equal(k[sel], segment_level(int(j), mult))
        spreads.append(np.ptp(energy[sel]))
    assert len(spreads) > 30
    assert max(spreads) < 1e-11 * scale, max(spreads) / scale
    # Energy does change at the jumps (so the check above is not vacuous).
    assert np.ptp(energy) > 1e-3 * scale


# --------------------------------------------------------------------------------------------
# Accuracy of the paper's case


def _mu():
    return 2 * 0.05 * math.sqrt(M_E / K_M)


def test_simulate_paper_case_matches_the_exact_piecewise_solution():
    defect = LocalizedDefect("pinion", tooth=0, severity=0.3)
    result = simulate(defects=[defect], duration=0.3)
    pinion = np.ones(Z1)
    pinion[0] = 0.7
    mult = tooth_mult(pinion, np.ones(Z2))
    u0 = F / segment_level(0, mult)  # u0 = F / k(0+)
    times = np.concatenate([[0.0], result.t])
    q, v = exact_piecewise(times, mult, 0.0, _mu(), F, u0, 0.0)
    err = np.max(np.abs(result.q - q[1:])) / STATIC
    print(f"defaults, localized pinion defect, 0.3 s: max |q - exact| = {err:.2e} of F/k_m")
    assert err < 1e-3
    np.testing.assert_allclose(result.velocity, v[1:], rtol=0, atol=1e-3 * STATIC * 2 * math.pi * 3426)
    assert q.min() / STATIC < 0.5 and q.max() / STATIC > 1.5  # a real dynamic response


def test_simulate_when_breakpoints_fall_on_samples_has_no_glitch():
    # f_e = 200 Hz at fs = 20 kHz: n T_e lands on every 100th sample and (n + 0.66) T_e on
    # sample 66 of each cycle, up to rounding (docs/theory.md section 4, the sub-ulp step hazard).
    speed = 200.0 * 60 / Z1
    t_e = 60.0 / (Z1 * speed)
    assert t_e * 20_000 == pytest.approx(100.0, rel=1e-15)
    result = simulate(speed_rpm=speed, duration=0.3)
    q, _ = exact_piecewise(np.concatenate([[0.0], result.t]), healthy, 0.0, _mu(), F, F / K_MAX, 0.0, t_e=t_e)
    q = q[1:]
    err = np.max(np.abs(result.q - q)) / STATIC
    print(f"breakpoints on samples: max |q - exact| = {err:.2e} of F/k_m")
    assert err < 1e-3
    # The sample on a breakpoint reports the level that starts there.
    expected = np.where(np.round(result.t / t_e * 100) % 100 < 66, K_MAX, K_MIN)
    np.testing.assert_array_equal(result.stiffness, expected)


@pytest.mark.slow
def test_simulate_fourier_stiffness_matches_solve_ivp():
    # The smooth series (eq. 4, 5 harmonics), proportional damping c = mu k(t).
    stiffness = FourierStiffness(harmonics=5)
    result = simulate(stiffness=stiffness, duration=0.02, discard=0.01)
    t_e = T_E
    i = np.arange(1, 6)
    a_i = (K_MAX - K_MIN) / (np.pi * i) * np.sin(2 * np.pi * i * (EPS - 1))
    b_i = (K_MAX - K_MIN) / (np.pi * i) * (1 - np.cos(2 * np.pi * i * (EPS - 1)))

    def k_of(s):
        phase = 2 * np.pi * i * s / t_e
        return K_M + float(np.sum(a_i * np.cos(phase) + b_i * np.sin(phase)))

    np.testing.assert_allclose(result.stiffness, [k_of(s) for s in result.t], rtol=1e-12)
    mu = _mu()
    sol = solve_ivp(
        lambda s, y: [y[1], (F - mu * k_of(s) * y[1] - k_of(s) * y[0]) / M_E],
        (0, result.t[-1]),
        [F / k_of(0.0), 0.0],
        t_eval=result.t,
        method="DOP853",
        rtol=1e-10,
        atol=1e-16,
    )
    err = np.max(np.abs(result.q - sol.y[0])) / STATIC
    print(f"Fourier stiffness: max |q - solve_ivp| = {err:.2e} of F/k_m")
    assert err < 1e-4


def test_simulate_defaults_accuracy_against_a_much_finer_run_and_the_exact_solution(record_property):
    result = simulate()  # the paper's case as a user runs it: 2 s at 20 kHz
    fine = simulate(substeps=16 * result.solver.substeps)
    np.testing.assert_array_equal(fine.t, result.t)
    err_fine = np.max(np.abs(result.q - fine.q)) / result.static_deflection
    times = np.concatenate([[0.0], result.t])
    q, _ = exact_piecewise(times, healthy, 0.0, _mu(), F, F / K_MAX, 0.0)
    err_exact = np.max(np.abs(result.q - q[1:])) / result.static_deflection
    err_fine_exact = np.max(np.abs(fine.q - q[1:])) / result.static_deflection
    span = (result.q.min() / STATIC, result.q.max() / STATIC)
    message = (
        f"simulate() defaults (substeps={result.solver.substeps}, "
        f"{result.solver.substeps * result.fs:.3g} Hz internal, "
        f"{result.solver.substeps * result.fs * T_E:.1f} steps per mesh period): "
        f"max |q - q_fine| / static = {err_fine:.3e} "
        f"(fine: substeps={fine.solver.substeps}); against the exact piecewise solution {err_exact:.3e} "
        f"(fine run: {err_fine_exact:.3e}); q / static spans {span[0]:.3f} .. {span[1]:.3f}"
    )
    print(message)
    record_property("default_accuracy", message)
    assert err_fine < 1e-3
    assert err_exact < 1e-3
    assert err_fine_exact < err_exact / 100  # the fine run is the better reference, by ~16^2
    # docs/theory.md section 4: q / static spans about -0.10 to 2.40 with proportional damping.
    assert span[0] == pytest.approx(-0.10, abs=0.03) and span[1] == pytest.approx(2.40, abs=0.03)
