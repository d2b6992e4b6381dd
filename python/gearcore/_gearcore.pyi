"""Type stubs of the Rust extension; checked against the compiled module by mypy.stubtest."""

from typing import Optional, Union, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "FourierMesh",
    "RectangularMesh",
    "SolverError",
    "TabulatedMesh",
    "WelchState",
    "cepstral_edit",
    "complex_cepstrum",
    "empty",
    "integrate_ndof",
    "integrate_ndof_smooth",
    "integrate_sdof_smooth",
    "integrate_sdof",
    "inverse_complex_cepstrum",
    "lifter",
    "periodic_state",
    "periodogram",
    "populate",
    "power_cepstrum",
    "power_cepstrum_of_spectrum",
    "real_cepstrum",
    "welch",
    "window",
    "zoom_fft",
]

_F64 = npt.NDArray[np.float64]

class SolverError(ValueError): ...

@final
class RectangularMesh:
    def __new__(
        cls, k_max: float, k_min: float, contact_ratio: float, mesh_period: float, pinion: list[float], wheel: list[float]
    ) -> "RectangularMesh": ...
    def stiffness_at(self, t: _F64) -> _F64: ...
    def segment_start(self, j: int) -> float: ...
    def period_segments(self) -> int: ...

@final
class FourierMesh:
    def __new__(cls, k_max: float, k_min: float, contact_ratio: float, mesh_period: float, harmonics: int) -> "FourierMesh": ...
    def stiffness_at(self, t: _F64) -> _F64: ...

def integrate_sdof(
    stiffness: Union[RectangularMesh, FourierMesh, float],
    mass: float,
    damping_constant: float,
    damping_proportional: float,
    force: _F64,
    force_interval: Optional[float],
    fs: float,
    substeps: int,
    n_out: int,
    step: int = 0,
    u: float = 0.0,
    v: float = 0.0,
    record: bool = True,
    record_stiffness: bool = True,
    gamma: float = 0.5,
    beta: float = 0.25,
    threads: int = 1,
    force_first: int = 0,
    method: str = "newmark",
    out: Optional[tuple[_F64, _F64, _F64, _F64]] = None,
) -> tuple[_F64, _F64, _F64, _F64, tuple[int, float, float]]: ...
def integrate_ndof(
    stiffness: Union[RectangularMesh, float],
    m: _F64,
    c: _F64,
    k: _F64,
    mesh_direction: Optional[_F64],
    mesh_damping_constant: float,
    mesh_damping_proportional: float,
    force: _F64,
    force_interval: Optional[float],
    fs: float,
    substeps: int,
    n_out: int,
    step: int = 0,
    u: Optional[list[float]] = None,
    v: Optional[list[float]] = None,
    record: bool = True,
    record_stiffness: bool = True,
    gamma: float = 0.5,
    beta: float = 0.25,
    force_first: int = 0,
    method: str = "newmark",
) -> tuple[_F64, _F64, _F64, _F64, tuple[int, list[float], list[float], list[float]]]: ...

# Spectral kernels (rust/src/bindings/spectral.rs): signals are C-contiguous (rows, n) arrays.
_C128 = npt.NDArray[np.complex128]
_I64 = npt.NDArray[np.int64]

def empty(n: int) -> _F64: ...
def populate(arrays: list[_F64], threads: int) -> None: ...
def periodogram(
    x: _F64, fs: float, window: Optional[_F64], detrend: str, scaling: str, nfft: Optional[int]
) -> _F64: ...
def power_cepstrum(
    x: _F64,
    fs: float,
    window: Optional[_F64],
    detrend: str,
    scaling: str,
    floor: float,
    threads: int,
) -> tuple[_F64, _F64]: ...
def real_cepstrum(x: _F64, nfft: int, floor: float) -> _F64: ...
def complex_cepstrum(x: _F64, nfft: int, floor: float) -> tuple[_F64, _I64]: ...
def inverse_complex_cepstrum(c: _F64, nd: _I64) -> _F64: ...
def zoom_fft(x: _F64, fs: float, f_lo: float, f_hi: float, m: int, endpoint: bool) -> _C128: ...
def lifter(c: _F64, dt: float, bands: list[tuple[float, int, float]], keep_below: Optional[float]) -> _F64: ...
def cepstral_edit(
    x: _F64, dt: float, bands: list[tuple[float, int, float]], keep_below: Optional[float], floor: float
) -> _F64: ...
def welch(
    x: _F64,
    fs: float,
    window: Optional[_F64],
    nperseg: int,
    noverlap: int,
    nfft: Optional[int],
    detrend: str,
    scaling: str,
    average: str,
) -> _F64: ...
def power_cepstrum_of_spectrum(pxx: _F64, nfft: int, floor: float) -> _F64: ...
def window(name: str, n: int, beta: Optional[float]) -> Optional[_F64]: ...

@final
class WelchState:
    def __new__(
        cls,
        fs: float,
        window: Optional[_F64],
        nperseg: int,
        noverlap: int,
        nfft: Optional[int],
        detrend: str,
        scaling: str,
        average: str,
    ) -> "WelchState": ...
    def update(self, x: _F64) -> None: ...
    def estimate(self) -> _F64: ...
    def reset(self) -> None: ...
    @property
    def segments(self) -> int: ...

def periodic_state(
    stiffness: Union[RectangularMesh, float],
    mass: float,
    damping_constant: float,
    damping_proportional: float,
    force: float,
) -> tuple[float, float, npt.NDArray[np.complex128], float]: ...

# The tabulated potential-energy mesh and its integrator (rust/src/bindings/smooth.rs).
@final
class TabulatedMesh:
    def __new__(
        cls, contact_ratio: float, mesh_period: float, curves: _F64, pinion_class: list[int], wheel_class: list[int]
    ) -> "TabulatedMesh": ...
    def stiffness_at(self, t: _F64) -> _F64: ...
    def segment_start(self, j: int) -> float: ...
    def lowest_stiffness(self) -> float: ...
    def period_segments(self) -> int: ...

def integrate_sdof_smooth(
    mesh: TabulatedMesh,
    mass: float,
    damping_constant: float,
    damping_proportional: float,
    force: _F64,
    force_interval: Optional[float],
    fs: float,
    substeps: int,
    n_out: int,
    step: int = 0,
    u: float = 0.0,
    v: float = 0.0,
    record: bool = True,
    record_stiffness: bool = True,
    gamma: float = 0.5,
    beta: float = 0.25,
    force_first: int = 0,
) -> tuple[_F64, _F64, _F64, _F64, tuple[int, float, float]]: ...

def integrate_ndof_smooth(
    mesh: TabulatedMesh,
    m: _F64,
    c: _F64,
    k: _F64,
    mesh_direction: _F64,
    mesh_damping_constant: float,
    mesh_damping_proportional: float,
    force: _F64,
    force_interval: Optional[float],
    fs: float,
    substeps: int,
    n_out: int,
    step: int = 0,
    u: Optional[list[float]] = None,
    v: Optional[list[float]] = None,
    a: Optional[list[float]] = None,
    record: bool = True,
    record_stiffness: bool = True,
    gamma: float = 0.5,
    beta: float = 0.25,
    force_first: int = 0,
) -> tuple[_F64, _F64, _F64, _F64, tuple[int, list[float], list[float], list[float]]]: ...
