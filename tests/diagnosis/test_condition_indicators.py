"""The condition indicators of a sweep's case (gearcore.diagnosis.condition_indicators) on a record in
closed form.
"""

from __future__ import annotations

import numpy as np
import pytest

import gearcore
from gearcore.diagnosis.condition_indicators import record_indicators as condition_indicators


def test_indicators_measure_the_mesh_line_power():
    pair = gearcore.GearPair()
    fe = pair.mesh_frequency(550.0)

    class Fake:  # a pure line of amplitude 2 at f_e over whole mesh periods: power 2
        t = np.arange(2000) / (40 * fe)
        q = 1.0 + 2.0 * np.cos(2 * np.pi * fe * t)  # sampled at its peak: crest sqrt(2)
        mesh_frequency = fe

    values = condition_indicators(Fake())
    assert values["mesh_power_1"] == pytest.approx(2.0, rel=1e-12)
    assert values["mesh_power_2"] == pytest.approx(0.0, abs=1e-20)
    assert values["q_mean"] == pytest.approx(1.0) and values["q_crest"] == pytest.approx(np.sqrt(2), rel=1e-9)
