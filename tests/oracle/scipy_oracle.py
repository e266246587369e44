#!/usr/bin/env python3
"""Independent oracle for tests/scipy_rotations.rs: scipy.spatial.transform on the same inputs.

Reads JSON from stdin: {"rotations": [[9 floats row-major], ...],
                        "demo": {"a0": [9], "an": [9], "l": [fractions]}}
Writes JSON to stdout: {"rotvec": [[3], ...], "demo": {"slerp_max": d, "slerp_at": k,
                        "euler_max": d, "euler_at": k}}
"""
import json
import sys

import numpy as np
from scipy.spatial.transform import Rotation, Slerp


def main():
    req = json.load(sys.stdin)
    mats = np.array(req["rotations"], dtype=float).reshape(-1, 3, 3)
    rotvec = Rotation.from_matrix(mats).as_rotvec().tolist()
    d = req["demo"]
    a0 = Rotation.from_matrix(np.array(d["a0"]).reshape(3, 3))
    an = Rotation.from_matrix(np.array(d["an"]).reshape(3, 3))
    l = np.array(d["l"])
    # Algorithm 1, by scipy's own exp (from_rotvec) of the interpolated principal logs
    w0, wn = a0.as_rotvec(), an.as_rotvec()
    lie = Rotation.from_rotvec(w0[None, :] + l[:, None] * (wn - w0)[None, :])
    slerp = Slerp([0.0, 1.0], Rotation.concatenate([a0, an]))(l)
    # intrinsic X-Y-Z (upper case) is R = Rx(a) Ry(b) Rz(c), the paper's eq. (18)
    e0, en = a0.as_euler("XYZ"), an.as_euler("XYZ")
    for i in (0, 2):  # unwrap alpha and gamma to within pi of the start
        en[i] = e0[i] + (en[i] - e0[i] + np.pi) % (2 * np.pi) - np.pi
    euler = Rotation.from_euler("XYZ", e0[None, :] + l[:, None] * (en - e0)[None, :])
    ds = (lie.inv() * slerp).magnitude()
    de = (lie.inv() * euler).magnitude()
    out = {
        "rotvec": rotvec,
        "demo": {
            "slerp_max": float(ds.max()),
            "slerp_at": int(ds.argmax()),
            "euler_max": float(de.max()),
            "euler_at": int(de.argmax()),
        },
    }
    json.dump(out, sys.stdout)


if __name__ == "__main__":
    main()
