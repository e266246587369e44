#!/usr/bin/env python3
"""scipy on the same work as lieplan bench: 1e6 poses per method, to matrices, min of 5.

    python3 benches/scipy_compare.py
"""
import time, numpy as np
from scipy.spatial.transform import Rotation, Slerp
import scipy
n = 1_000_000
a0 = Rotation.from_rotvec([0.3553, 2.8753, 0.0439]); an = Rotation.from_rotvec([0.6408, 2.5877, 0.1587])
l = np.linspace(0, 1, n)
w0, wn = a0.as_rotvec(), an.as_rotvec()
def best(f, reps=5):
    t = []
    for _ in range(reps):
        t0 = time.perf_counter(); f(); t.append(time.perf_counter() - t0)
    return min(t) / n * 1e9
lie = best(lambda: Rotation.from_rotvec(w0 + l[:, None] * (wn - w0)).as_matrix())
sl = Slerp([0, 1], Rotation.concatenate([a0, an]))
geo = best(lambda: sl(l).as_matrix())
e0, en = a0.as_euler("XYZ"), an.as_euler("XYZ")
eul = best(lambda: Rotation.from_euler("XYZ", e0 + l[:, None] * (en - e0)).as_matrix())
print(f"scipy {scipy.__version__}: lie-algebra {lie:.0f} ns/pose, slerp {geo:.0f} ns/pose, euler XYZ {eul:.0f} ns/pose (to matrices, 1e6 poses, min of 5)")
