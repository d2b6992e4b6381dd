"""Behaviour of the public API: what a user sees, defaults, shapes, and the doc examples."""

from __future__ import annotations

import math

import numpy as np
import pytest

import gearcore
from gearcore import cli


def test_gear_pair_inertias_can_be_overridden_and_change_the_equivalent_mass():
    pair = gearcore.GearPair(inertia1=1e-4, inertia2=2e-3)
    r1, r2 = pair.base_radius1, pair.base_radius2
    assert pair.inertia1 == 1e-4
    assert pair.equivalent_mass == pytest.approx(1.0 / (r1**2 / 1e-4 + r2**2 / 2e-3), rel=1e-14)


def test_gear_pair_is_frozen():
    with pytest.raises(AttributeError):
        gearcore.GearPair().z1 = 30  # type: ignore[misc]


def test_shaft_frequencies_follow_the_tooth_ratio():
    f1, f2 = gearcore.GearPair(z1=17, z2=51).shaft_frequencies(1200.0)
    assert f1 == 20.0 and f2 == pytest.approx(20.0 / 3.0)


def test_tooth_factors_multiply_where_defects_overlap():
    pair = gearcore.GearPair()
    pinion, wheel = gearcore.model.defects.tooth_factors(
        pair,
        [
            gearcore.LocalizedDefect("pinion", 2, 0.5),
            gearcore.DistributedDefect("pinion", severity=0.1),
            gearcore.DistributedDefect("wheel", severity=[0.2, 0.4], teeth=[0, 43]),
        ],
    )
    assert pinion[2] == pytest.approx(0.45) and pinion[0] == pytest.approx(0.9)
    assert wheel[0] == pytest.approx(0.8) and wheel[43] == pytest.approx(0.6) and wheel[1] == 1.0


def test_half_sine_profile_peaks_in_the_middle():
    d = gearcore.DistributedDefect.half_sine("pinion", first_tooth=10, count=5, peak=0.2)
    assert d.teeth == (10, 11, 12, 13, 14)
    assert d.severity == pytest.approx([0.1, 0.2 * math.sin(math.pi / 3), 0.2, 0.2 * math.sin(math.pi / 3), 0.1])


def test_simulate_result_shapes_times_and_parameters():
    r = gearcore.simulate(duration=0.05, fs=10_000.0)
    assert r.q.shape == r.t.shape == r.velocity.shape == r.acceleration.shape == r.stiffness.shape == (500,)
    assert np.allclose(np.diff(r.t), 1e-4)
    assert r.t[0] == pytest.approx(r.record.discard) and r.record.discard > 0.02
    assert set(np.unique(r.stiffness)) == {3e7, 6e7}
    assert r.theta1 is None and r.case.model == "elastic"
    assert r.static_deflection == pytest.approx(20.0 / gearcore.GearPair().base_radius1 / 4.98e7)
    mu = 2 * 0.05 * math.sqrt(r.case.pair.equivalent_mass / 4.98e7)
    expected_force = r.stiffness * r.q + mu * r.stiffness * r.velocity
    assert np.allclose(r.mesh_force, expected_force, rtol=1e-12)


def test_torsional_result_has_the_angles_and_their_rates():
    r = gearcore.simulate(duration=0.01, model="torsional", substeps=20)
    pair = r.case.pair
    assert r.theta1 is not None and r.theta2 is not None and r.omega1 is not None and r.omega2 is not None
    assert np.allclose(pair.base_radius1 * r.theta1 + pair.base_radius2 * r.theta2, r.q, rtol=0, atol=1e-18)
    assert np.allclose(pair.base_radius1 * r.omega1 + pair.base_radius2 * r.omega2, r.velocity, rtol=0, atol=1e-15)


def test_fluctuating_torque_puts_its_frequency_into_the_response():
    f_i = 27.5  # the injection pump of the paper's experiment, 6 f2
    steady = gearcore.simulate(duration=1.0, fs=5000.0, substeps=40)
    pumped = gearcore.simulate(
        duration=1.0, fs=5000.0, substeps=40, torque=lambda t: 20.0 * (1 + 0.2 * np.sin(2 * np.pi * f_i * t))
    )
    spectrum = lambda q: np.abs(np.fft.rfft(q - q.mean())) / q.size  # noqa: E731
    i = round(f_i * 1.0)  # 1 Hz resolution
    assert spectrum(pumped.q)[i] > 100 * spectrum(steady.q)[i]
    assert pumped.q.mean() == pytest.approx(steady.q.mean(), rel=1e-2)


def test_constant_damping_and_proportional_damping_differ_only_slightly_in_the_mean():
    a = gearcore.simulate(duration=0.05, damping="proportional")
    b = gearcore.simulate(duration=0.05, damping="constant")
    assert a.q.mean() == pytest.approx(b.q.mean(), rel=0.02)
    assert not np.allclose(a.q, b.q)


def test_fourier_stiffness_approaches_the_rectangular_response_with_more_harmonics():
    rect = gearcore.simulate(duration=0.05, substeps=50, discard=0.05)
    errors = []
    for n in (5, 50):
        smooth = gearcore.simulate(
            stiffness=gearcore.FourierStiffness(harmonics=n), duration=0.05, substeps=50, discard=0.05
        )
        errors.append(np.abs(smooth.q - rect.q).max() / rect.static_deflection)
    assert errors[1] < errors[0] / 3


def test_fourier_stiffness_mean_is_the_rectangular_mean():
    t = np.linspace(0, 60 / (22 * 550), 100_000, endpoint=False)
    k = gearcore.mesh_stiffness(t, stiffness=gearcore.FourierStiffness(harmonics=40))
    assert k.mean() == pytest.approx(gearcore.RectangularStiffness().mean, rel=1e-6)


def test_mesh_stiffness_keeps_the_shape_of_its_input():
    t = np.linspace(0.0, 0.01, 12).reshape(3, 4)
    assert gearcore.mesh_stiffness(t).shape == (3, 4)


def test_command_line_runs_the_paper_cases(capsys, tmp_path):
    assert cli.main(["paper", "--out", str(tmp_path), "--no-figures", "--duration", "1.0"]) == 0
    out = capsys.readouterr().out
    for case in ("healthy", "localised", "distributed defect (5 pinion teeth)", "all pinion teeth"):
        assert case in out
    assert "3426 Hz" in out and "201.667 Hz" in out


def test_command_line_reports_bad_arguments_in_one_line(capsys):
    assert cli.main(["paper", "--severity", "1.5"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "severity" in err[0]


def test_long_runs_release_the_gil():
    import sys
    import threading

    from gearcore import _gearcore

    mesh = gearcore.RectangularStiffness().timeline(gearcore.GearPair(), 550.0)
    started, done = threading.Event(), threading.Event()

    def long_run():
        started.set()
        # 8e6 steps, one per sample: a decimated run composes its substeps and is over too soon.
        run = _gearcore.Integrator(mesh, 0.10745, 0.0, 4.6e-6, 4e6, 1, force=np.array([967.0]))
        run.advance(8_000_000, record=False)
        done.set()

    # The main thread can run during the call only if the kernel lets go of the GIL.
    interval = sys.getswitchinterval()
    sys.setswitchinterval(1.0)  # longer than the call: a held GIL is never handed over during it
    try:
        worker = threading.Thread(target=long_run)
        worker.start()
        started.wait()
        ticks = 0
        while not done.is_set():
            ticks += 1
        worker.join()
    finally:
        sys.setswitchinterval(interval)
    assert ticks > 1000
