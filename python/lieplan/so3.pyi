# Type stub of lieplan.so3: float64 arrays; "..." is any leading shape.
import numpy as np
import numpy.typing as npt

_Array = npt.ArrayLike
_F64 = npt.NDArray[np.float64]

def exp(omega: _Array) -> _F64: ...  # (..., 3) -> (..., 3, 3)
def log(R: _Array) -> _F64: ...  # (..., 3, 3) -> (..., 3)
def distance(R1: _Array, R2: _Array) -> _F64: ...  # (..., 3, 3), (..., 3, 3) -> (...)
def from_euler_xyz(angles_rad: _Array) -> _F64: ...  # (..., 3) -> (..., 3, 3)
def to_euler_xyz(R: _Array) -> _F64: ...  # (..., 3, 3) -> (..., 3)
def interpolate(R0: _Array, RN: _Array, l: _Array, method: str = "lie-algebra") -> _F64: ...  # (3,3), (3,3), (n,) -> (n, 3, 3)
