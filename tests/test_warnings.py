"""Every warning gearcore gives points at the user's line, not into the package, however deep
the check sits: the same crack check is reached through simulate, cycle and components."""

import warnings

import numpy as np
import pytest

import gearcore

MODEL = gearcore.PotentialEnergyStiffness()
#: A crack whose tip lies about a module inside the root circle, deeper than the crack model was
#: checked: it warns wherever the stiffness is computed.
DEEP = gearcore.ToothCrack.of_thickness(0.5, "pinion", 0, 30.0, tooth_geometry=MODEL.tooth("pinion"))

#: Warns for the pinion, then refuses the wheel's bore (far outside the fit).
REFUSED = "bore outside the fit"

TRIGGERS = {
    "deep crack, simulate": lambda: gearcore.simulate(stiffness=MODEL, defects=[DEEP], duration=0.01),
    "deep crack, cycle": lambda: MODEL.cycle(16, [DEEP]),
    "deep crack, components": lambda: MODEL.components("pinion", np.array([0.2]), [DEEP]),
    REFUSED: lambda: gearcore.PotentialEnergyStiffness(bore_diameter=0.005, fillet_foundation=True),
    "deprecated bore_ratio": lambda: gearcore.PotentialEnergyStiffness(bore_ratio=0.5),
    "ISO profile shift": lambda: gearcore.iso6336_stiffness(gearcore.GearPair(), x1=1.5, x2=1.0),
    "nperseg too long": lambda: gearcore.welch(np.ones(64), 1000.0, nperseg=128),
    "output rate aliases the mesh": lambda: gearcore.simulate(duration=0.05, fs=300.0),
}


@pytest.mark.parametrize("name", TRIGGERS)
def test_a_warning_names_the_callers_line(name):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        if name == REFUSED:
            with pytest.raises(ValueError, match="^bore_diameter"):
                TRIGGERS[name]()
        else:
            TRIGGERS[name]()
    assert caught, f"{name}: no warning"
    assert {w.filename for w in caught} == {__file__}, [(w.filename, w.lineno, str(w.message)[:60]) for w in caught]
