"""The potential-energy stiffness figures draw what they say."""

import numpy as np
import pytest

import gearcore

pytest.importorskip("matplotlib")
import gearcore.plot  # noqa: E402

MODEL = gearcore.PotentialEnergyStiffness(gearcore.GearPair())


def test_mesh_cycle_draws_healthy_and_cracked_curves():
    ax = gearcore.plot.plot_mesh_cycle(MODEL, [gearcore.ToothCrack("pinion", 0, 2e-3)])
    healthy, cracked = ax.lines[1].get_ydata(), ax.lines[2].get_ydata()
    assert len(ax.lines) == 3 and np.all(cracked <= healthy + 1e-6) and np.any(cracked < 0.95 * healthy)


def test_crack_reduction_is_monotonic_on_the_figure():
    ax = gearcore.plot.plot_crack_reduction(MODEL, [0.1, 0.3, 0.5])
    peak, mean = ax.lines[0].get_ydata(), ax.lines[1].get_ydata()
    assert np.all(np.diff(peak) > 0) and np.all(peak > mean)


def test_wrong_model_is_named():
    with pytest.raises(TypeError, match="^model"):
        gearcore.plot.plot_crack_reduction(gearcore.RectangularStiffness())
