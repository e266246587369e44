#!/usr/bin/env python3
"""scipy's make_smoothing_spline as the oracle of tests/smoothing.rs.

Reads one JSON request on stdin, {"cases": [...]}, and writes {"results": [...]}, one result
per case:
- {"kind": "fixed", "x": [...], "columns": [[...], ...], "lam": λ}: each column smoothed
  against x with scipy's λ (its functional: Σ (y_i − g(x_i))² + λ ∫ g''²), evaluated at x.
- {"kind": "auto", "x": [...], "y": [...]}: scipy's own GCV choice, evaluated at x.
- {"kind": "gcv", "x": [...], "columns": [[...], ...], "lam": λ}: the influence matrix's
  trace, computed from scipy fits of the n unit vectors (A is linear), and
  V(λ) = n·RSS / (n − tr A)² with RSS summed over the columns.
- {"kind": "chord", "points": [[x, y, z], ...], "lam": λ}: the chord-length parameter of
  the points computed here, and each coordinate smoothed against it with scipy.
"""
import json
import sys

import numpy as np
from scipy.interpolate import make_smoothing_spline


def fixed(x, columns, lam):
    return [make_smoothing_spline(x, np.asarray(c), lam=lam)(x).tolist() for c in columns]


def gcv(x, columns, lam):
    n = len(x)
    trace = 0.0
    for i in range(n):
        e = np.zeros(n)
        e[i] = 1.0
        trace += make_smoothing_spline(x, e, lam=lam)(x)[i]
    rss = 0.0
    for c in columns:
        c = np.asarray(c)
        rss += float(np.sum((c - make_smoothing_spline(x, c, lam=lam)(x)) ** 2))
    return {"trace": trace, "rss": rss, "gcv": n * rss / (n - trace) ** 2}


def main():
    request = json.load(sys.stdin)
    results = []
    for case in request["cases"]:
        kind = case["kind"]
        if kind == "fixed":
            results.append(fixed(np.asarray(case["x"]), case["columns"], case["lam"]))
        elif kind == "auto":
            x = np.asarray(case["x"])
            results.append(make_smoothing_spline(x, np.asarray(case["y"]))(x).tolist())
        elif kind == "gcv":
            results.append(gcv(np.asarray(case["x"]), case["columns"], case["lam"]))
        elif kind == "chord":
            p = np.asarray(case["points"])
            t = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
            results.append({"t": t.tolist(), "values": fixed(t, p.T.tolist(), case["lam"])})
        else:
            raise SystemExit(f"unknown case kind {kind!r}")
    json.dump({"results": results}, sys.stdout)


if __name__ == "__main__":
    main()
