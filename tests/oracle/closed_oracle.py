#!/usr/bin/env python3
"""The oracle of tests/closed.rs: closed (periodic) profiles.

Reads one JSON request on stdin, {"cases": [...]}, and writes {"results": [...]}, one result
per case:
- {"kind": "interpolate", "points": [[x, y, z], ...], "at": [...]}: the chord-length
  parameter of the closed profile computed here (the closing chord included), then scipy's
  CubicSpline(bc_type="periodic") through the points and back to the first, per coordinate;
  its values and second derivatives at `at`, and the knots.
- {"kind": "dense", "t": [...], "period": P, "columns": [[...], ...], "lam": λ}: the periodic
  penalised least-squares problem solved densely in numpy: Q (n × n, cyclic) and R (cyclic
  tridiagonal) from Reinsch's formulation, K = Q R⁻¹ Qᵀ, g = (I + λK)⁻¹ y per column (the
  minimiser of Σ (y − g)² + λ gᵀKg = Σ (y − g)² + λ ∮ g''²), A = (I + λK)⁻¹, tr A, RSS and
  V(λ) = n·RSS / (n − tr A)².
- {"kind": "chord", "points": [[x, y, z], ...], "lam": λ}: the chord-length knots of the closed
  profile computed here, then "dense" on each coordinate.
"""
import json
import sys

import numpy as np
from scipy.interpolate import CubicSpline


def closed_knots(points):
    p = np.asarray(points, dtype=float)
    steps = np.linalg.norm(np.diff(np.vstack([p, p[:1]]), axis=0), axis=1)
    t = np.concatenate([[0.0], np.cumsum(steps)])
    return p, t[:-1], t[-1]


def interpolate(points, at):
    p, t, period = closed_knots(points)
    knots = np.concatenate([t, [period]])
    values = np.vstack([p, p[:1]])
    s = CubicSpline(knots, values, bc_type="periodic")
    at = np.asarray(at)
    return {
        "knots": knots.tolist(),
        "values": s(at).tolist(),
        "second": s(at, 2).tolist(),
    }


def dense(t, period, columns, lam):
    t = np.asarray(t, dtype=float)
    n = len(t)
    h = np.diff(np.concatenate([t, [t[0] + period]]))
    q = np.zeros((n, n))
    r = np.zeros((n, n))
    for j in range(n):
        pj, nj = (j - 1) % n, (j + 1) % n
        q[pj, j] += 1.0 / h[pj]
        q[j, j] += -1.0 / h[pj] - 1.0 / h[j]
        q[nj, j] += 1.0 / h[j]
        r[j, j] += (h[pj] + h[j]) / 3.0
        r[j, nj] += h[j] / 6.0
        r[nj, j] += h[j] / 6.0
    k = q @ np.linalg.solve(r, q.T)
    a = np.linalg.inv(np.eye(n) + lam * k)
    values = []
    rss = 0.0
    for c in columns:
        y = np.asarray(c, dtype=float)
        g = a @ y
        values.append(g.tolist())
        rss += float(np.sum((y - g) ** 2))
    trace = float(np.trace(a))
    return {
        "values": values,
        "trace": trace,
        "rss": rss,
        "gcv": n * rss / (n - trace) ** 2,
        "leverage": np.diag(a).tolist(),
    }


def main():
    request = json.load(sys.stdin)
    results = []
    for case in request["cases"]:
        kind = case["kind"]
        if kind == "interpolate":
            results.append(interpolate(case["points"], case["at"]))
        elif kind == "dense":
            results.append(dense(case["t"], case["period"], case["columns"], case["lam"]))
        elif kind == "chord":
            p, t, period = closed_knots(case["points"])
            out = dense(t, period, [p[:, c] for c in range(3)], case["lam"])
            out["knots"] = t.tolist()
            out["period"] = period
            results.append(out)
        else:
            raise SystemExit(f"unknown case kind {kind!r}")
    json.dump({"results": results}, sys.stdout)


if __name__ == "__main__":
    main()
