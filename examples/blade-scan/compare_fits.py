#!/usr/bin/env python3
"""Scans the example blade's noisy sections with three fits and measures each against the true
blade that generate.py knows: the quintic of blade-scan.toml, the interpolating spline, and
the smoothing spline of blade-scan-smoothing.toml (λ from the noise), and the same with
smoothing = "auto" (λ by generalised cross-validation). docs/fitting.md quotes the result.

    python3 examples/blade-scan/compare_fits.py [path/to/lieplan]   # needs numpy and scipy

For every scan tick of each scan: the surface point under the probe (the tool point plus the
20 mm standoff along the beam, part frame), its distance to the true surface in its section's
plane, and the angle between the probe's beam and the true surface normal there. Printed with
the scan's largest angular speed, its slowdowns and its duration, or the refusal.
"""
import csv
import json
import math
import os
import subprocess
import sys
import tempfile

import numpy as np
from scipy.optimize import minimize_scalar

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import generate  # noqa: E402  (the blade's true surface)

STANDOFF_MM = 20.0


def true_surface(x, y, z):
    """Distance (mm) from (x, y, z) to the true section at span x, and the true unit normal
    there (facing +z, the suction side)."""
    def dist2(xc):
        _, py, pz = generate.surface_point(x, xc)
        return (py - y) ** 2 + (pz - z) ** 2

    grid = np.linspace(0.05, 1.0, 96)
    start = grid[int(np.argmin([dist2(g) for g in grid]))]
    r = minimize_scalar(dist2, bounds=(max(0.0, start - 0.02), min(1.0, start + 0.02)),
                        method="bounded", options={"xatol": 1e-12})
    xc = r.x
    h = 1e-6
    p = np.array(generate.surface_point(x, xc))
    du = (np.array(generate.surface_point(x + h, xc)) - np.array(generate.surface_point(x - h, xc))) / (2 * h)
    dv = (np.array(generate.surface_point(x, xc + h)) - np.array(generate.surface_point(x, xc - h))) / (2 * h)
    n = np.cross(du, dv)
    n /= np.linalg.norm(n)
    if n[2] < 0:
        n = -n
    return math.sqrt(r.fun), n, p


def measure(out):
    with open(os.path.join(out, "summary.json")) as f:
        s = json.load(f)
    errors, offsets = [], []
    with open(os.path.join(out, "scan.csv")) as f:
        for row in csv.DictReader(f):
            if row["phase"] != "scan":
                continue
            tool = np.array([float(row[c]) for c in ("x", "y", "z")])
            beam = np.array([float(row[c]) for c in ("r13", "r23", "r33")])
            surface = tool + STANDOFF_MM * beam
            d, n, _ = true_surface(*surface)
            errors.append(math.degrees(math.acos(min(1.0, float(np.dot(-beam, n))))))
            offsets.append(d)
    e, o = np.array(errors), np.array(offsets)
    slowdowns = s["slowdowns"]
    return {
        "ticks": len(e),
        "normal_error_deg": {"rms": float(np.sqrt((e**2).mean())), "p99": float(np.percentile(e, 99)), "max": float(e.max())},
        "surface_error_mm": {"rms": float(np.sqrt((o**2).mean())), "max": float(o.max())},
        "max_angular_velocity_part_deg_s": s["checks"]["angular_velocity_part_deg_s"]["max"],
        "slowed_lines": len(slowdowns),
        "smallest_speed_scale": min((d["speed_scale"] for d in slowdowns), default=1.0),
        "duration_s": s["duration_s"],
    }


def main():
    lieplan = sys.argv[1] if len(sys.argv) > 1 else os.path.join(HERE, "../../target/release/lieplan")
    with open(os.path.join(HERE, "blade-scan.toml")) as f:
        quintic = f.read()
    spline = quintic.replace('fit = "polynomial"', 'fit = "spline"').replace(
        'degree = 5                          # the suction side from 12 % chord is a graph over y\n', "").replace(
        'axis = "y"\n', "")
    with open(os.path.join(HERE, "blade-scan-smoothing.toml")) as f:
        gcv = f.read().replace("noise_mm = 0.005 ", 'smoothing = "auto"')
    with tempfile.TemporaryDirectory() as tmp:
        # beside blade.csv, which the configs name relative to themselves
        spline_config = os.path.join(HERE, ".compare-spline.toml")
        gcv_config = os.path.join(HERE, ".compare-gcv.toml")
        for path, text in [(spline_config, spline), (gcv_config, gcv)]:
            with open(path, "w") as f:
                f.write(text)
        try:
            for name, config in [("quintic", os.path.join(HERE, "blade-scan.toml")),
                                 ("spline", spline_config),
                                 ("smoothing-spline, noise_mm", os.path.join(HERE, "blade-scan-smoothing.toml")),
                                 ("smoothing-spline, auto", gcv_config)]:
                out = os.path.join(tmp, name)
                r = subprocess.run([lieplan, "scan", config, "--out", out], capture_output=True, text=True)
                if r.returncode != 0:
                    print(json.dumps({"fit": name, "refused": r.stderr.strip()}))
                    continue
                print(json.dumps({"fit": name, **measure(out)}))
        finally:
            os.remove(spline_config)
            os.remove(gcv_config)


if __name__ == "__main__":
    main()
