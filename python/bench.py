"""lieplan against scipy, per pose, in one run on one machine: exp (scipy:
Rotation.from_rotvec(...).as_matrix()), slerp (scipy: Slerp(...)(l).as_matrix(), lieplan:
so3.interpolate(..., method="geodesic")) and Euler angles (scipy:
Rotation.from_euler("XYZ", ...).as_matrix()) on 10^6 poses, and lieplan.demo() with its
arrays. Each figure is the minimum of --repetitions runs.

    python python/bench.py [--poses 1000000] [--repetitions 5] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time

# `python python/bench.py` puts python/ first on the path, where lieplan/ is the source
# without its compiled _native: import the installed package instead
_here = os.path.dirname(os.path.abspath(__file__))
sys.path[:] = [p for p in sys.path if os.path.abspath(p or ".") != _here]

import numpy as np
import scipy  # noqa: E402
from scipy.spatial.transform import Rotation, Slerp

import lieplan
from lieplan import so3


def best(f, repetitions):
    times = []
    for _ in range(repetitions):
        start = time.perf_counter()
        f()
        times.append(time.perf_counter() - start)
    return min(times)


def cpu() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--poses", type=int, default=1_000_000)
    ap.add_argument("--repetitions", type=int, default=5)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    n, r = args.poses, args.repetitions
    rng = np.random.default_rng(1)
    omega = rng.normal(size=(n, 3))
    angles = rng.uniform(-np.pi, np.pi, size=(n, 3))
    l = np.linspace(0.0, 1.0, n)
    R0, RN = Rotation.random(2, random_state=2)
    ends = Rotation.concatenate([R0, RN])
    slerp = Slerp([0.0, 1.0], ends)
    m0, mN = R0.as_matrix(), RN.as_matrix()

    rows = []
    for name, ours, theirs in [
        ("exp", lambda: so3.exp(omega), lambda: Rotation.from_rotvec(omega).as_matrix()),
        ("slerp", lambda: so3.interpolate(m0, mN, l, method="geodesic"), lambda: slerp(l).as_matrix()),
        ("euler-xyz", lambda: so3.from_euler_xyz(angles), lambda: Rotation.from_euler("XYZ", angles).as_matrix()),
    ]:
        t_ours, t_theirs = best(ours, r), best(theirs, r)
        rows.append({"op": name, "lieplan_ns": t_ours / n * 1e9, "scipy_ns": t_theirs / n * 1e9,
                     "speedup": t_theirs / t_ours})

    def demo():
        p = lieplan.demo()
        p.ticks  # the arrays, built once
        return p

    demo_s = best(demo, r)
    result = {
        "poses": n,
        "repetitions": r,
        "cpu": cpu(),
        "cores": os.cpu_count(),
        "load_average": os.getloadavg(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "ops": rows,
        "demo_ms": demo_s * 1e3,
    }
    if args.json:
        print(json.dumps(result))
        return
    print(f"{n} poses, minimum of {r} runs, {result['cpu']}, {result['cores']} cores, "
          f"load average {result['load_average'][0]:.2f}; Python {result['python']}, "
          f"numpy {result['numpy']}, scipy {result['scipy']}")
    print(f"{'':<10} {'lieplan ns/pose':>16} {'scipy ns/pose':>14} {'speedup':>8}")
    for row in rows:
        print(f"{row['op']:<10} {row['lieplan_ns']:>16.1f} {row['scipy_ns']:>14.1f} {row['speedup']:>7.1f}x")
    print(f"lieplan.demo() with its arrays: {result['demo_ms']:.1f} ms")


if __name__ == "__main__":
    main()
