"""gearcore.plot draws what the paper's figures show: checked on the artists, Agg backend."""

import subprocess
import sys

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest
from matplotlib.figure import Figure

import gearcore
import gearcore.plot as gp


@pytest.fixture(scope="module")
def runs():
    healthy = gearcore.simulate(duration=1.0)
    crack = gearcore.simulate(duration=1.0, defects=[gearcore.LocalizedDefect("pinion", 0, 0.3)])
    return healthy, crack, gearcore.gear_frequencies(healthy.case.pair, healthy.case.speed_rpm)


def marks(ax, family):
    return sorted(float(np.asarray(line.get_xdata())[0]) for line in ax.lines if line.get_gid() == family)


@pytest.mark.slow
def test_import_gearcore_does_not_import_matplotlib():
    code = (
        "import sys, gearcore; assert 'matplotlib' not in sys.modules; gearcore.plot; "
        "assert 'matplotlib' in sys.modules"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_time_plots_show_the_two_stiffness_levels_and_the_static_deflection(runs):
    healthy, _, _ = runs
    ax = gp.plot_stiffness(healthy, periods=3)
    y = ax.lines[0].get_ydata()
    assert set(np.unique(y)) == {3e7, 6e7}
    assert ax.get_xlabel() == "time t, ms" and "N/m" in ax.get_ylabel()
    ax = gp.plot_transmission_error(healthy, periods=3, ax=Figure().add_subplot())
    assert ax.lines[1].get_ydata()[0] == pytest.approx(1e6 * healthy.static_deflection)
    assert "µm" in ax.get_ylabel()


def test_spectrum_marks_the_mesh_harmonics_up_to_2000_hz(runs):
    healthy, _, g = runs
    ax = gp.plot_spectrum(healthy.q, healthy.fs, g)
    np.testing.assert_allclose(marks(ax, "mesh"), g.fe * np.arange(1, 10))  # 9 fe = 1815 Hz
    data = [line for line in ax.lines if line.get_gid() == "data"][0]
    assert data.get_xdata().max() <= 2000.0 and ax.get_yscale() == "log"
    assert ax.get_xlabel() == "frequency f, Hz" and ax.get_ylabel() == "amplitude, m"
    # the curve's largest value is at the mesh frequency, as in the paper's Fig. 4a
    assert data.get_xdata()[np.argmax(data.get_ydata())] == pytest.approx(g.fe, abs=1.0)


def test_cepstrum_marks_mesh_and_shaft_rahmonics(runs):
    _, crack, g = runs
    ax = gp.plot_cepstrum(crack.q, crack.fs, g, tau_max=0.25)
    np.testing.assert_allclose(marks(ax, "mesh"), [1 / g.fe, 2 / g.fe, 3 / g.fe])
    np.testing.assert_allclose(marks(ax, "pinion"), [1 / g.f1, 2 / g.f1])
    np.testing.assert_allclose(marks(ax, "wheel"), [1 / g.f2])
    data = [line for line in ax.lines if line.get_gid() == "data"][0]
    tau, c = data.get_xdata(), data.get_ydata()
    near = np.abs(tau - 1 / g.f1) < 1e-3
    assert c[near].max() > 0.3  # the crack's rahmonic, drawn
    assert "quefrency" in ax.get_xlabel()


def test_zoom_marks_carrier_and_sidebands(runs):
    _, crack, g = runs
    ax = gp.plot_zoom(crack.q, crack.fs, g, orders=2)
    assert ax.get_xlim() == pytest.approx((g.fe - 25, g.fe + 25))
    np.testing.assert_allclose(marks(ax, "mesh"), [g.fe])
    np.testing.assert_allclose(marks(ax, "sideband"), sorted(g.fe + n * g.f1 for n in (-2, -1, 1, 2)))
    np.testing.assert_allclose(marks(ax, "wheel"), sorted(g.fe + n * g.f2 for n in (-3, -1, 1, 3)))


def test_overlay_draws_both_records_with_one_set_of_marks(runs):
    healthy, crack, g = runs
    for kind in ("spectrum", "cepstrum", "zoom"):
        ax = gp.plot_overlay(healthy.q, crack.q, healthy.fs, g, kind=kind)
        assert [t.get_text() for t in ax.get_legend().get_texts()][-1] == "defect"
        assert sum(line.get_gid() == "data" for line in ax.lines) == 2
        assert len(marks(ax, "mesh")) == len(set(marks(ax, "mesh")))


def test_bad_arguments():
    with pytest.raises(TypeError, match="ax"):
        gp.plot_spectrum(np.ones(100), 1000.0, ax="axes")
    with pytest.raises(TypeError, match="gear"):
        gp.plot_spectrum(np.ones(100), 1000.0, gear=(1, 2))
    with pytest.raises(TypeError, match="result"):
        gp.plot_stiffness(np.ones(10))
    with pytest.raises(ValueError, match="kind"):
        gp.plot_overlay(np.ones(100), np.ones(100), 1000.0, kind="bode")
