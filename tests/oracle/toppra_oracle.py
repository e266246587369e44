#!/usr/bin/env python3
"""TOPP-RA's time-optimal duration along a joint path, the oracle of tests/slowdown.rs.

Reads on stdin {"s_mm": [...], "q_rad": [[q1..q6], ...], "max_joint_velocity_rad_s": [6],
"max_velocity_mm_s": v, "max_acceleration_mm_s2": a, "gridpoints": n} and writes
{"duration_s": t}: the duration of TOPP-RA's time-optimal motion from rest to rest along the
path q(s) (a cubic spline through the samples, s in mm) under |dq_j/dt| <= max_j, with the
path coordinate s carried as a seventh coordinate under |ds/dt| <= v and |d2s/dt2| <= a (the
speed and acceleration limits along the path that lieplan's profile keeps).
"""
import json
import sys

import numpy as np
import toppra as ta
import toppra.algorithm as algo
import toppra.constraint as constraint

ta.setup_logging("WARNING")


def main():
    request = json.load(sys.stdin)
    s = np.asarray(request["s_mm"], dtype=float)
    q = np.asarray(request["q_rad"], dtype=float)
    waypoints = np.column_stack([q, s])
    path = ta.SplineInterpolator(s, waypoints)
    qd = np.asarray(request["max_joint_velocity_rad_s"], dtype=float)
    v = float(request["max_velocity_mm_s"])
    a = float(request["max_acceleration_mm_s2"])
    vlim = np.column_stack([-np.append(qd, v), np.append(qd, v)])
    # the joints carry no acceleration limit: a bound far beyond any they reach
    big = 1e12
    alim = np.column_stack(
        [-np.append(np.full(len(qd), big), a), np.append(np.full(len(qd), big), a)]
    )
    constraints = [
        constraint.JointVelocityConstraint(vlim),
        constraint.JointAccelerationConstraint(alim),
    ]
    grid = np.linspace(s[0], s[-1], int(request["gridpoints"]))
    solver = algo.TOPPRA(constraints, path, gridpoints=grid, parametrizer="ParametrizeConstAccel")
    trajectory = solver.compute_trajectory(0.0, 0.0)
    if trajectory is None:
        raise SystemExit("TOPP-RA found no parametrisation")
    json.dump({"duration_s": float(trajectory.duration)}, sys.stdout)


if __name__ == "__main__":
    main()
