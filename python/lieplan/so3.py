"""Rotations as 3x3 numpy matrices (float64), batched over any leading shape ``...``.

Each pose is computed by lieplan's Rust library (the same functions the planner uses), with the
GIL released; batches of 4096 poses or more are spread over the cores. Conventions match
scipy's ``Rotation``: ``exp(omega)`` is ``Rotation.from_rotvec(omega).as_matrix()``,
``from_euler_xyz(a)`` is ``Rotation.from_euler("XYZ", a).as_matrix()`` (intrinsic, R = Rx·Ry·Rz,
radians). A matrix that is not a rotation (not finite, det <= 0, or |MᵀM - I| > 1e-3) raises
:class:`lieplan.Error`; one within the tolerance is projected onto the nearest rotation.
"""

from __future__ import annotations

import numpy as np

from . import _native

__all__ = ["exp", "log", "distance", "from_euler_xyz", "to_euler_xyz", "interpolate"]


def _f64(x) -> np.ndarray:
    return np.ascontiguousarray(x, dtype=np.float64)


def exp(omega) -> np.ndarray:
    """The rotation of each rotation vector: (..., 3) rad -> (..., 3, 3)."""
    return _native.exp(_f64(omega))


def log(R) -> np.ndarray:
    """The principal log of each rotation, as a rotation vector: (..., 3, 3) -> (..., 3), rad,
    |omega| <= pi; robust at angles near 0 and near pi (at pi exactly, the axis's largest
    component is positive)."""
    return _native.log(_f64(R))


def distance(R1, R2) -> np.ndarray:
    """The geodesic distance |log(R1ᵀ R2)|, rad, in [0, pi]: (..., 3, 3) and (..., 3, 3),
    broadcast against each other -> (...)."""
    R1, R2 = np.broadcast_arrays(_f64(R1), _f64(R2))
    return _native.distance(_f64(np.stack([R1, R2], axis=-3)))


def from_euler_xyz(angles_rad) -> np.ndarray:
    """R = Rx(a)·Ry(b)·Rz(c) of intrinsic X-Y-Z angles (scipy's ``from_euler("XYZ", ...)``):
    (..., 3) rad -> (..., 3, 3). (The config's ``euler_xyz_deg`` keys are in degrees.)"""
    return _native.from_euler_xyz(_f64(angles_rad))


def to_euler_xyz(R) -> np.ndarray:
    """The intrinsic X-Y-Z angles (a, b, c) of each rotation, R = Rx(a)·Ry(b)·Rz(c):
    (..., 3, 3) -> (..., 3) rad, a and c in (-pi, pi], b in [-pi/2, pi/2]; at gimbal lock
    c = 0."""
    return _native.to_euler_xyz(_f64(R))


def interpolate(R0, RN, l, method: str = "lie-algebra") -> np.ndarray:
    """The poses from R0 (3, 3) to RN (3, 3) at the fractions ``l`` (n,), by ``method``:

    - "lie-algebra": exp((1 - l)·log R0 + l·log RN), Algorithm 1 of the paper;
    - "geodesic": R0·exp(l·log(R0ᵀ RN)), the shorter great arc (quaternion slerp);
    - "euler-xyz": linear in X-Y-Z Euler angles, the end's unwrapped to within pi of the start's.

    Returns (n, 3, 3)."""
    return _native.interpolate(_f64(R0), _f64(RN), _f64(np.asarray(l, dtype=np.float64).reshape(-1)), str(method))
