"""The gear pair and its mesh: geometry, mesh stiffness models, tooth defects and loads.

Everything here is a frozen, validated value: a model is described once and simulated,
swept or stored as it is.
"""

from typing import Union

from .defects import DistributedDefect, LocalizedDefect
from .gear import GearPair
from .loads import PumpTorque
from .potential_energy import PotentialEnergyStiffness
from .stiffness import FourierStiffness, RectangularStiffness, mesh_stiffness
from .tooth_defects import MissingTooth, ToothCrack, ToothSpall

#: Any mesh stiffness model that :func:`gearcore.simulate` takes.
Stiffness = Union[RectangularStiffness, FourierStiffness, PotentialEnergyStiffness]
#: Any tooth defect: by severity (every stiffness model but FourierStiffness) or by size
#: (PotentialEnergyStiffness only).
Defect = Union[LocalizedDefect, DistributedDefect, ToothCrack, ToothSpall, MissingTooth]

__all__ = [
    "Defect",
    "DistributedDefect",
    "FourierStiffness",
    "GearPair",
    "LocalizedDefect",
    "MissingTooth",
    "PotentialEnergyStiffness",
    "PumpTorque",
    "RectangularStiffness",
    "Stiffness",
    "ToothCrack",
    "ToothSpall",
    "mesh_stiffness",
]
