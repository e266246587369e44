#!/usr/bin/env python3
"""Ruckig's time-optimal rest-to-rest durations, the oracle of tests/scurve.rs.

Reads {"cases": [[L, v, a, j], ...]} (mm, mm/s, mm/s², mm/s³) on stdin and writes
{"durations": [s, ...]}: the duration of Ruckig's time-optimal jerk-limited motion from rest at
0 to rest at L under those limits (one degree of freedom, continuous time: Ruckig does not
quantise its phases to a period).
"""
import json
import sys

from ruckig import InputParameter, Result, Ruckig, Trajectory


def main():
    request = json.load(sys.stdin)
    out = []
    otg = Ruckig(1)
    for length, v, a, j in request["cases"]:
        inp = InputParameter(1)
        inp.current_position = [0.0]
        inp.target_position = [length]
        inp.max_velocity = [v]
        inp.max_acceleration = [a]
        inp.max_jerk = [j]
        traj = Trajectory(1)
        result = otg.calculate(inp, traj)
        if result not in (Result.Working, Result.Finished):
            raise SystemExit(f"ruckig refused {length, v, a, j}: {result}")
        out.append(traj.duration)
    json.dump({"durations": out}, sys.stdout)


if __name__ == "__main__":
    main()
