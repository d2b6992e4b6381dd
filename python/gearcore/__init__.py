"""gearcore: gear transmission dynamics and gear fault diagnosis, with a Rust core.

The paper's model (Fakhfakh, Chaari, Haddar 2005): a spur gear pair as a torsional system with
a time-varying mesh stiffness, tooth defects as changes of that stiffness, integrated by
implicit Newmark. Units are SI: s, m, kg, N, N m, rad; speeds in rpm.

>>> import gearcore
>>> result = gearcore.simulate(defects=[gearcore.LocalizedDefect("pinion", tooth=0, severity=0.3)])
"""

from ._gearcore import SolverError
from .cepstrum import cepstral_edit, complex_cepstrum, inverse_complex_cepstrum, lifter, power_cepstrum, real_cepstrum
from .decimation import antialias_taps
from .diagnosis import Diagnosis, Indicators, diagnose, indicators
from .defects import DistributedDefect, LocalizedDefect, tooth_factors
from .gear import GearPair
from .hdf5 import StoredRun, read_run
from .integration import newmark, propagate
from .loads import PumpTorque
from .periodic import SteadyState, steady_state
from .potential_energy import PotentialEnergyStiffness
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
from .streaming import simulate_chunks
from .tooth_defects import MissingTooth, ToothCrack, ToothSpall
from .sweeps import SweepResult, grid, sweep
from .welch import Welch, WelchAccumulator, WelchSpectrum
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
    "DistributedDefect",
    "FourierStiffness",
    "GearFrequencies",
    "GearPair",
    "Indicators",
    "LocalizedDefect",
    "MissingTooth",
    "PotentialEnergyStiffness",
    "PeakReading",
    "PumpTorque",
    "RectangularStiffness",
    "SimulationResult",
    "SolverError",
    "SteadyState",
    "StoredRun",
    "SweepResult",
    "SynchronousAverage",
    "ToothCrack",
    "ToothSpall",
    "Welch",
    "WelchAccumulator",
    "WelchSpectrum",
    "antialias_taps",
    "cepstral_edit",
    "complex_cepstrum",
    "condition_metrics",
    "default_substeps",
    "diagnose",
    "difference_signal",
    "gear_frequencies",
    "grid",
    "indicators",
    "inverse_complex_cepstrum",
    "lifter",
    "mesh_stiffness",
    "newmark",
    "order_axis",
    "power_cepstrum",
    "propagate",
    "power_spectrum",
    "rahmonic_amplitudes",
    "read_run",
    "real_cepstrum",
    "regular_signal",
    "residual_signal",
    "sideband_amplitudes",
    "simulate",
    "simulate_chunks",
    "steady_state",
    "strongest_period",
    "sweep",
    "tooth_factors",
    "tsa",
    "zoom_spectrum",
]
