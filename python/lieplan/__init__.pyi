# Type stub of lieplan (the docstrings are in __init__.py; shapes: n = ticks).
import os
from typing import Any, Dict, List, Optional, Union

import numpy as np
import numpy.typing as npt

from . import so3 as so3

_Dir = Union["os.PathLike[str]", str]
Config = Union["os.PathLike[str]", str, Dict[str, Any]]

class Error(ValueError):
    """A refusal of lieplan, carrying the CLI's one-line message."""

class Profile:
    n: int
    n_accel: int
    n_cruise: int
    t: npt.NDArray[np.float64]  # (n + 1,) s
    s: npt.NDArray[np.float64]  # (n + 1,) mm
    v: npt.NDArray[np.float64]  # (n + 1,) mm/s
    l: npt.NDArray[np.float64]  # (n + 1,) S_k / L

def profile(
    length_mm: float,
    max_velocity_mm_s: float,
    max_acceleration_mm_s2: float,
    period_s: float,
    max_jerk_mm_s3: Optional[float] = None,
) -> Profile: ...

class Plan:
    @property
    def summary(self) -> Dict[str, Any]: ...
    @property
    def ticks(self) -> Dict[str, np.ndarray]:
        """k (n,) int64; t, s, v, l, x, y, z, r11..r33, qw, qx, qy, qz, rx, ry, rz, wx, wy, wz
        (n,) float64; rotation (n, 3, 3); with a robot joints (n, 6) and q1..q6, qd1..qd6,
        qdd1..qdd6 (n,)."""
    @property
    def methods(self) -> List[str]: ...
    def rival(self, method: str) -> Dict[str, np.ndarray]: ...
    def write(self, dir: _Dir, report: bool = True) -> List[str]: ...
    def streamer(self) -> Streamer: ...

class Scan:
    @property
    def summary(self) -> Dict[str, Any]: ...
    @property
    def ticks(self) -> Dict[str, np.ndarray]:
        """k, section (n,) int64; phase (n,) str; t, x, y, z, r11..r33, qw, qx, qy, qz,
        track_mm, track_mm_s, rotary_deg, rotary_deg_s (n,) float64; rotation (n, 3, 3);
        with a robot joints (n, 6) and q1..q6 (n,)."""
    def write(self, dir: _Dir, report: bool = True) -> List[str]: ...
    def streamer(self) -> Streamer: ...

def plan(config: Config, base_dir: Optional[_Dir] = None) -> Plan: ...
def scan(config: Config, base_dir: Optional[_Dir] = None) -> Scan: ...
def demo() -> Plan: ...

class Streamer:
    period_s: float
    def __init__(self, dir: _Dir) -> None: ...
    def __len__(self) -> int: ...
    def stream(
        self,
        listen: str = "0.0.0.0:6510",
        dry_run: bool = False,
        record: Optional[_Dir] = None,
        record_format: str = "csv",
        start_tolerance_deg: float = 0.1,
        start_tolerance_mm: float = 0.1,
        max_latency_ms: Optional[float] = None,
        max_late: int = 0,
        max_deviation_deg: float = 2.0,
        max_deviation_mm: float = 5.0,
        timeout_ms: float = 100.0,
    ) -> Dict[str, Any]: ...
