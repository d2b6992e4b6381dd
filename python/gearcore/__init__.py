"""gearcore: gear transmission dynamics and gear fault diagnosis, with a Rust core.

The paper's model (Fakhfakh, Chaari, Haddar 2005): a spur gear pair as a torsional system with
a time-varying mesh stiffness, tooth defects as changes of that stiffness, integrated by
implicit Newmark. Units are SI: s, m, kg, N, N m, rad; speeds in rpm.

>>> import gearcore
>>> result = gearcore.simulate(defects=[gearcore.LocalizedDefect("pinion", tooth=0, severity=0.3)])
"""

from ._gearcore import SolverError
from .defects import DistributedDefect, LocalizedDefect, tooth_factors
from .gear import GearPair
from .integration import newmark
from .simulation import SimulationResult, default_substeps, simulate
from .stiffness import FourierStiffness, RectangularStiffness, mesh_stiffness

__version__ = "0.1.0"

__all__ = [
    "DistributedDefect",
    "FourierStiffness",
    "GearPair",
    "LocalizedDefect",
    "RectangularStiffness",
    "SimulationResult",
    "SolverError",
    "default_substeps",
    "mesh_stiffness",
    "newmark",
    "simulate",
    "tooth_factors",
]
