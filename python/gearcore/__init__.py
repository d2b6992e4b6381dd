"""gearcore: gear transmission dynamics and gear fault diagnosis, with a Rust core.

The paper's model (Fakhfakh, Chaari, Haddar 2005): a spur gear pair as a torsional system with
a time-varying mesh stiffness, tooth defects as changes of that stiffness, integrated by
implicit Newmark. Units are SI: s, m, kg, N, N m, rad; speeds in rpm.

>>> import gearcore
>>> result = gearcore.simulate(defects=[gearcore.LocalizedDefect("pinion", tooth=0, severity=0.3)])
"""

from ._gearcore import SolverError
from .cepstrum import cepstral_edit, complex_cepstrum, inverse_complex_cepstrum, lifter, power_cepstrum, real_cepstrum
from .diagnosis import Diagnosis, Indicators, diagnose, indicators
from .defects import DistributedDefect, LocalizedDefect, tooth_factors
from .gear import GearPair
from .integration import newmark
from .loads import PumpTorque
from .readings import (
    GearFrequencies,
    PeakReading,
    gear_frequencies,
    order_axis,
    rahmonic_amplitudes,
    sideband_amplitudes,
    strongest_period,
)
from .simulation import SimulationResult, default_substeps, simulate
from .spectrum import power_spectrum, zoom_spectrum
from .stiffness import FourierStiffness, RectangularStiffness, mesh_stiffness
from .synchronous import (
    ConditionMetrics,
    SynchronousAverage,
    condition_metrics,
    difference_signal,
    regular_signal,
    residual_signal,
    tsa,
)

__version__ = "0.1.0"



def __getattr__(name: str):
    # gearcore.plot imports matplotlib: load it on first use, so that `import gearcore` does not.
    if name == "plot":
        import importlib

        return importlib.import_module(".plot", __name__)
    raise AttributeError(f"module 'gearcore' has no attribute {name!r}")


__all__ = [
    "ConditionMetrics",
    "Diagnosis",
    "Indicators",
    "PumpTorque",
    "SynchronousAverage",
    "condition_metrics",
    "diagnose",
    "difference_signal",
    "indicators",
    "regular_signal",
    "residual_signal",
    "tsa",
    "DistributedDefect",
    "FourierStiffness",
    "GearFrequencies",
    "GearPair",
    "LocalizedDefect",
    "PeakReading",
    "RectangularStiffness",
    "SimulationResult",
    "SolverError",
    "cepstral_edit",
    "complex_cepstrum",
    "default_substeps",
    "gear_frequencies",
    "inverse_complex_cepstrum",
    "lifter",
    "mesh_stiffness",
    "newmark",
    "order_axis",
    "power_cepstrum",
    "power_spectrum",
    "rahmonic_amplitudes",
    "real_cepstrum",
    "sideband_amplitudes",
    "simulate",
    "strongest_period",
    "tooth_factors",
    "zoom_spectrum",
]
