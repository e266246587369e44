"""lieplan: pose planning for a six-axis arm carrying an ultrasonic probe.

numpy in, numpy out (float64), computed by the Rust library with the GIL released.

- ``lieplan.so3``: exp, log, distance, Euler angles, interpolation of rotation matrices.
- ``lieplan.profile(...)``: the quantised trapezoid (eqs. 16-21 of the paper).
- ``lieplan.plan(config)``, ``lieplan.scan(config)``, ``lieplan.demo()``: what the CLI's
  ``lieplan plan``, ``lieplan scan`` and ``lieplan demo`` compute, as arrays.
- ``lieplan.Streamer(dir)``: a planned folder streamed to a controller, as
  ``lieplan stream`` does (ABB EGM, or a dry run against lieplan's simulated controller).

Every refusal raises :class:`lieplan.Error` (a ``ValueError``) with the CLI's message.
Units: mm, s, rad, unless a name says ``_deg``.
"""

from __future__ import annotations

import json
import os
from typing import Any, Dict, List, Optional, Union

import numpy as np

from . import _native, so3
from ._native import Error

__all__ = [
    "Error",
    "Plan",
    "Profile",
    "Scan",
    "Streamer",
    "demo",
    "plan",
    "profile",
    "scan",
    "so3",
]

Config = Union["os.PathLike[str]", str, Dict[str, Any]]


def _source(config: Config, base_dir: Optional["os.PathLike[str] | str"]):
    """(kind, value, base_dir) for the native planners."""
    base = None if base_dir is None else os.fspath(base_dir)
    if isinstance(config, os.PathLike):
        if base_dir is not None:
            raise TypeError("base_dir= is for a str or dict config; a file's points are relative to it")
        return "path", os.fspath(config), None
    if isinstance(config, str):
        return "toml", config, base
    if isinstance(config, dict):
        try:
            text = json.dumps(config, allow_nan=False)
        except (TypeError, ValueError) as e:
            raise Error(f"the config dict is not plain TOML data: {e}") from None
        return "json", text, base
    raise TypeError(f"config must be an os.PathLike, a str of TOML text or a dict, not {type(config).__name__}")


class Profile:
    """The quantised trapezoid of a path: ``n`` ticks (the plan has n + 1 points k = 0..n),
    ``n_accel`` ticks accelerating (as many decelerating), ``n_cruise`` cruising, and the
    arrays ``t`` (s), ``s`` (mm), ``v`` (mm/s), ``l`` (S_k / L), each of shape (n + 1,)."""

    __slots__ = ("n", "n_accel", "n_cruise", "t", "s", "v", "l")

    def __init__(self, n, n_accel, n_cruise, t, s, v, l):
        self.n, self.n_accel, self.n_cruise = n, n_accel, n_cruise
        self.t, self.s, self.v, self.l = t, s, v, l

    def __repr__(self) -> str:
        return f"Profile(n={self.n}, n_accel={self.n_accel}, n_cruise={self.n_cruise})"


def profile(
    length_mm: float,
    max_velocity_mm_s: float,
    max_acceleration_mm_s2: float,
    period_s: float,
    max_jerk_mm_s3: Optional[float] = None,
) -> Profile:
    """The speed profile of a path of ``length_mm`` under the limits, quantised to
    ``period_s`` (the paper's eqs. 16-21, or the s-curve with a jerk).

    Returns a :class:`Profile`: ``n``, ``n_accel``, ``n_cruise`` and the arrays ``t``, ``s``,
    ``v``, ``l`` of shape (n + 1,), the columns of the same name in trajectory.csv.

    ``max_jerk_mm_s3`` (mm/s³) plans the jerk-limited s-curve instead (``[motion] profile =
    "s-curve"``: seven phases of whole ticks). Limits that are not finite and > 0 raise
    :class:`lieplan.Error`.
    """
    return Profile(
        *_native.profile(
            float(length_mm),
            float(max_velocity_mm_s),
            float(max_acceleration_mm_s2),
            float(period_s),
            None if max_jerk_mm_s3 is None else float(max_jerk_mm_s3),
        )
    )


class _Planned:
    """What :class:`Plan` and :class:`Scan` share: the native object, its summary and ticks
    (each read once, on first use) and its writer."""

    __slots__ = ("_native", "_summary", "_ticks")

    def __init__(self, native):
        self._native = native
        self._summary = None
        self._ticks = None

    @property
    def summary(self) -> Dict[str, Any]:
        if self._summary is None:
            self._summary = json.loads(self._native.summary_json())
        return self._summary

    @property
    def ticks(self) -> Dict[str, np.ndarray]:
        if self._ticks is None:
            self._ticks = self._arrays()
        return self._ticks

    def _arrays(self) -> Dict[str, np.ndarray]:
        return self._native.ticks()

    def _write(self, dir: "os.PathLike[str] | str", report: bool) -> List[str]:
        return [os.fspath(p) for p in self._native.write(os.fspath(dir), bool(report))]


class Plan(_Planned):
    """A planned path: what ``lieplan plan`` computes, nothing written.

    - ``summary``: a dict, equal to summary.json.
    - ``ticks``: a dict of arrays, one per column of trajectory.csv named as its header
      (``k`` int64, the rest float64, shape (n + 1,)), plus ``rotation`` (n + 1, 3, 3) and,
      with a robot, ``joints`` (n + 1, 6) and the columns of joints.csv (``q1``..``q6``,
      ``qd1``..``qd6``, ``qdd1``..``qdd6``).
    - ``methods``: the plan's method and its rivals, e.g. ``["lie-algebra", "geodesic"]``.
    - ``rival(method)``: the ticks of a compared method (trajectory-<method>.csv; no joints).
    - ``write(dir, report=True)``: the CLI's files into ``dir``, atomically.
    - ``streamer()``: the plan ready to stream (:class:`Streamer`).
    """

    __slots__ = ()

    def streamer(self) -> "Streamer":
        """The plan ready to stream (:class:`Streamer`) without writing its folder: the same
        setpoints and limits as ``Streamer(dir)`` of the folder it writes."""
        return Streamer._of(self._native.streamer())

    @property
    def methods(self) -> List[str]:
        return self._native.methods()

    def rival(self, method: str) -> Dict[str, np.ndarray]:
        """The ticks of ``method`` ("lie-algebra", "geodesic" or "euler-xyz"; one the plan
        compares) on the same profile and positions: trajectory-<method>.csv's columns and
        ``rotation``; no joints."""
        return self._native.rival(method)

    def write(self, dir: "os.PathLike[str] | str", report: bool = True) -> List[str]:
        """Writes trajectory.csv, the rivals' trajectories, joints.csv (with a robot),
        summary.json and, with ``report``, report.html and figures/ into ``dir``, as
        ``lieplan plan`` does (the demo: as ``lieplan demo`` does). Returns the paths."""
        return self._write(dir, report)

    def __repr__(self) -> str:
        s = self.summary
        return f"Plan(n={s['n']}, method={s['method']!r}, length_mm={s['length_mm']})"


class Scan(_Planned):
    """A planned whole-blade raster scan: what ``lieplan scan`` computes, nothing written.

    - ``summary``: a dict, equal to summary.json.
    - ``ticks``: a dict of arrays named as scan.csv's columns: ``k``, ``section`` (int64),
      ``phase`` (str: "scan", "retract", "transit", "approach"), the rest float64, shape (n,);
      plus ``rotation`` (n, 3, 3) and, with a robot, ``joints`` (n, 6) and ``q1``..``q6``.
    - ``write(dir, report=True)``: scan.csv, summary.json and the report into ``dir``.
    """

    __slots__ = ()

    def _arrays(self) -> Dict[str, np.ndarray]:
        ticks = self._native.ticks()
        ticks["phase"] = np.array(_native.NativeScan.phases())[ticks["phase"]]
        return ticks

    def write(self, dir: "os.PathLike[str] | str", report: bool = True) -> List[str]:
        """Writes the files of ``lieplan scan`` into ``dir``, atomically. Returns the paths."""
        return self._write(dir, report)

    def __str__(self) -> str:
        return self._native.summary_text()

    def streamer(self) -> "Streamer":
        """The scan ready to stream (:class:`Streamer`) without writing its folder."""
        return Streamer._of(self._native.streamer())


def plan(config: Config, base_dir: Optional["os.PathLike[str] | str"] = None) -> Plan:
    """Plans a path as ``lieplan plan CONFIG`` does, and returns a :class:`Plan`.

    ``config`` is a path (``os.PathLike``, e.g. ``pathlib.Path``) to a TOML file, a ``str`` of
    TOML text, or a dict of the same structure. Point files are relative to the file's folder
    or, for text and dicts, to ``base_dir`` (default: the current folder).

    The keys (README, "Config"; units in the names, angles in degrees where they say ``_deg``)::

        [motion]       period_s, max_velocity_mm_s, max_acceleration_mm_s2
        [path]         points = "file.csv" (x,y,z in mm; .xyz/.txt too), fit = "polynomial" |
                       "smoothing-spline" | "spline" | "polyline", degree, axis, noise_mm,
                       smoothing, outlier_threshold, max_rejected_fraction, closed, start_mm,
                       end_mm; or line = { from_mm = [x, y, z], to_mm = [x, y, z] }
        [orientation]  method = "lie-algebra" | "geodesic" | "euler-xyz",
                       compare = ["geodesic", "euler-xyz"],
                       start, end = { euler_xyz_deg = [a, b, c] } | { matrix = [[...], ...] }
                       | { quaternion_wxyz = [w, x, y, z] } | { rotation_vector = [x, y, z] }
        [robot]        (optional) model, opw or urdf = "robot.urdf" (relative to base_dir) with
                       urdf_joints, base, tool, initial_joints_deg, joint_limits_deg,
                       max_joint_velocity_deg_s, max_joint_acceleration_deg_s2, auto_slow,
                       singularity_threshold_deg

    As a dict: ``{"motion": {"period_s": 0.001, ...}, "path": {...}, "orientation": {...}}``.

    Raises :class:`lieplan.Error` with the CLI's one-line message (file and key named) when
    the config is refused or the plan is infeasible.
    """
    return Plan(_native.plan(*_source(config, base_dir)))


def scan(config: Config, base_dir: Optional["os.PathLike[str] | str"] = None) -> Scan:
    """Plans a whole-blade raster scan as ``lieplan scan CONFIG`` does, and returns a
    :class:`Scan`. ``config`` and ``base_dir`` as for :func:`plan`.

    The keys (docs/scan.md)::

        [motion]       period_s, max_velocity_mm_s, max_acceleration_mm_s2,
                       max_angular_velocity_deg_s, ...
        [sections]     points = "blade.csv" (x,y,z,section), fit, degree, ...
        [probe]        standoff_mm, outside = { direction = [x, y, z] } | ...
        [transitions], [track], [rotary], [robot]  (optional)

    Raises :class:`lieplan.Error` with the CLI's one-line message.
    """
    return Scan(_native.scan(*_source(config, base_dir)))


def demo() -> Plan:
    """The paper's Section 4 (``lieplan demo``) as a :class:`Plan`: A_0 of eq. 31, A_N of
    eq. 32 corrected, v = 100 mm/s, a = 100 mm/s², T = 1 ms, the built-in 1004.9 mm section,
    the three methods and the demo robot. Its ``ticks`` are trajectory-lie-algebra.csv's and
    joints.csv's; ``rival("geodesic")`` and ``rival("euler-xyz")`` the other two."""
    return Plan(_native.demo())


class Streamer:
    """A folder written by ``lieplan plan`` or ``lieplan scan`` (CSV tables), ready to stream
    to a controller through ABB's EGM (joint mode), as ``lieplan stream DIR --controller egm``
    does: refused (:class:`lieplan.Error`) when it is not one whole run, its verdict is FAIL,
    it has no joints, or its robot is another maker's preset. ``len(streamer)`` is its number
    of ticks, ``streamer.period_s`` its period (s)."""

    __slots__ = ("_native",)

    def __init__(self, dir: "os.PathLike[str] | str"):
        self._native = _native.NativeStreamer(os.fspath(dir))

    @classmethod
    def _of(cls, native) -> "Streamer":
        streamer = cls.__new__(cls)
        streamer._native = native
        return streamer

    def __len__(self) -> int:
        return len(self._native)

    @property
    def period_s(self) -> float:
        return self._native.period_s

    def stream(
        self,
        listen: str = "0.0.0.0:6510",
        dry_run: bool = False,
        record: Optional["os.PathLike[str] | str"] = None,
        record_format: str = "csv",
        start_tolerance_deg: float = 0.1,
        start_tolerance_mm: float = 0.1,
        max_latency_ms: Optional[float] = None,
        max_late: int = 0,
        max_deviation_deg: float = 2.0,
        max_deviation_mm: float = 5.0,
        timeout_ms: float = 100.0,
    ) -> Dict[str, Any]:
        """Streams the run (the GIL released; Ctrl-C asks for the stop ramp) with the CLI's
        options and guards (docs/stream.md), and returns its outcome: ``outcome`` ("done" or
        "stopped"), ``message`` (the CLI's line), ``answered``, ``max_latency_ms``; when done
        ``ticks``; when stopped ``reason`` ("late", "deviation", "interrupted" or "record": the record could not be written), ``tick``
        (the last commanded), ``rest`` (where the stop ramp rested, ticks) and ``settled``.
        A refusal (the period, the start), a silent controller or a socket's error raises
        :class:`lieplan.Error`. ``listen`` is ``HOST:PORT`` with a numeric host.
        ``record_format`` "parquet" writes the record whole at the end (``record`` +
        ``.partial.csv`` meanwhile)."""
        return self._native.stream(
            listen,
            bool(dry_run),
            None if record is None else os.fspath(record),
            str(record_format),
            float(start_tolerance_deg),
            float(start_tolerance_mm),
            None if max_latency_ms is None else float(max_latency_ms),
            int(max_late),
            float(max_deviation_deg),
            float(max_deviation_mm),
            float(timeout_ms),
        )

    def __repr__(self) -> str:
        return f"<lieplan.Streamer {len(self)} ticks at {self.period_s} s>"
