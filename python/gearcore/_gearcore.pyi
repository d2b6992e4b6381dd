"""Type stubs of the Rust extension; checked against the compiled module by mypy.stubtest."""

from typing import Optional, Union, final

import numpy as np
import numpy.typing as npt

__all__ = ["FourierMesh", "RectangularMesh", "SolverError", "integrate_ndof", "integrate_sdof"]

_F64 = npt.NDArray[np.float64]

class SolverError(ValueError): ...

@final
class RectangularMesh:
    def __new__(
        cls, k_max: float, k_min: float, contact_ratio: float, mesh_period: float, pinion: list[float], wheel: list[float]
    ) -> "RectangularMesh": ...
    def stiffness_at(self, t: _F64) -> _F64: ...
    def segment_start(self, j: int) -> float: ...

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
) -> tuple[_F64, _F64, _F64, _F64, tuple[int, list[float], list[float], list[float]]]: ...
