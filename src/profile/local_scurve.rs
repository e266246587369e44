//! The local profile with a jerk limit: the speed limit along the path as plateaus and
//! jerk-limited transitions between them (`[motion] profile = "s-curve"` with
//! `slowdown = "local"`).
//!
//! **Plateaus.** Every run of intervals whose cap is below the full speed v becomes one plateau
//! at the run's lowest cap; the runs between them plateaus at v. This is conservative: a slow
//! stretch whose cap varies is crossed at its lowest.
//!
//! **Transitions.** A change of speed from u₀ to u₁ under the acceleration limit a and the jerk
//! limit j takes τ = Δ/a + a/j when Δ = |u₁ − u₀| ≥ a²/j (the acceleration ramps up, holds, ramps
//! down), else 2·√(Δ/j) (it only ramps), and covers D = (u₀ + u₁)/2 · τ (the speed is point
//! symmetric about the transition's middle). A transition runs inside the faster of its two
//! plateaus, next to their boundary, so the speed never exceeds a cap. A plateau too short for
//! the transitions it hosts (from rest at the start, to rest at the end, and to or from each
//! slower neighbour) is lowered, by bisection, to the highest speed at which they fit; that
//! can make a neighbour host a transition instead, so the pass repeats until nothing changes
//! (speeds only fall, so it ends).
//!
//! **Against the time optimum.** Unlike the trapezoid's pass this is not time-optimal: each
//! transition completes before the slower plateau begins and starts after it ends (an optimal
//! jerk-limited motion may overlap them), and a varying cap is crossed at its lowest. The
//! motion is the paper's s-curve when nothing is slowed.

use super::local_motion::{finish, Piece, SlowStretch};
use super::speed_limit::{Binding, SpeedLimit};
use super::{Profile, ProfileError};

/// Time and distance of a jerk-limited change of speed from `u0` to `u1`, s and mm.
fn transition(u0: f64, u1: f64, a: f64, j: f64) -> (f64, f64) {
    let d = (u1 - u0).abs();
    let tau = if d >= a * a / j {
        d / a + a / j
    } else {
        2.0 * (d / j).sqrt()
    };
    (tau, 0.5 * (u0 + u1) * tau)
}

/// One plateau: [from, to] at `speed`, its cap and the binding constraint of that cap.
#[derive(Debug, Clone, Copy)]
struct Plateau {
    from_mm: f64,
    to_mm: f64,
    speed_mm_s: f64,
    slow: bool,
    binding: Binding,
}

/// The plateaus of `limit` (caps already at most `v`).
fn plateaus(limit: &SpeedLimit, v: f64) -> Vec<Plateau> {
    let (nodes, caps, bindings) = (limit.nodes_mm(), limit.caps_mm_s(), limit.bindings());
    let mut out: Vec<Plateau> = Vec::new();
    for i in 0..caps.len() {
        let slow = caps[i] < v * (1.0 - 1e-9);
        let speed = if slow { caps[i] } else { v };
        match out.last_mut() {
            Some(p) if p.slow == slow => {
                p.to_mm = nodes[i + 1];
                if speed < p.speed_mm_s {
                    p.speed_mm_s = speed;
                    p.binding = bindings[i];
                }
            }
            _ => out.push(Plateau {
                from_mm: nodes[i],
                to_mm: nodes[i + 1],
                speed_mm_s: speed,
                slow,
                binding: if slow {
                    bindings[i]
                } else {
                    Binding::PathSpeed
                },
            }),
        }
    }
    out
}

/// The distance plateau `i` needs at speed `u` for the transitions it hosts.
fn hosted_mm(speeds: &[f64], i: usize, u: f64, a: f64, j: f64) -> f64 {
    let left = if i == 0 { 0.0 } else { speeds[i - 1] };
    let right = speeds.get(i + 1).copied().unwrap_or(0.0);
    let mut need = 0.0;
    if left < u {
        need += transition(left, u, a, j).1;
    }
    if right < u {
        need += transition(u, right, a, j).1;
    }
    need
}

/// Appends the pieces of a jerk-limited change of speed from `u0` to `u1` starting at `s0`,
/// time `t0`; returns the end time. The last piece ends at `s_end` exactly.
fn push_transition(
    pieces: &mut Vec<Piece>,
    t0: f64,
    s0: f64,
    s_end: f64,
    (u0, u1): (f64, f64),
    a: f64,
    j: f64,
) -> f64 {
    let d = (u1 - u0).abs();
    if d == 0.0 {
        return t0;
    }
    let sign = (u1 - u0).signum();
    let (t_ramp, t_hold, a_peak) = if d >= a * a / j {
        (a / j, d / a - a / j, a)
    } else {
        let tr = (d / j).sqrt();
        (tr, 0.0, j * tr)
    };
    let phases = [
        (t_ramp, 0.0, sign * j),
        (t_hold, sign * a_peak, 0.0),
        (t_ramp, sign * a_peak, -sign * j),
    ];
    let (mut t, mut s, mut v) = (t0, s0, u0);
    for (k, &(dt, acc, jerk)) in phases.iter().enumerate() {
        if dt <= 0.0 {
            continue;
        }
        let s1 = s + dt * (v + dt * (0.5 * acc + dt * jerk / 6.0));
        let end = if k == 2 { s_end } else { s1.min(s_end) };
        pieces.push(Piece {
            t0_s: t,
            s0_mm: s,
            s1_mm: end.max(s),
            v0_mm_s: v,
            a_mm_s2: acc,
            jerk_mm_s3: jerk,
        });
        v += dt * (acc + 0.5 * jerk * dt);
        s = end.max(s);
        t += dt;
    }
    t
}

/// The local profile under `limit` with acceleration limit `a` and jerk limit `j` (see the
/// module's doc); caps above `v` are lowered to it.
///
/// # Errors
/// As [`Profile::local`].
pub(super) fn plan(
    limit: &SpeedLimit,
    t: f64,
    v: f64,
    a: f64,
    j: f64,
) -> Result<Profile, ProfileError> {
    let l = limit.length_mm();
    let mut plateaus = plateaus(limit, v);
    let mut speeds: Vec<f64> = plateaus.iter().map(|p| p.speed_mm_s).collect();
    // lower every plateau too short for what it hosts, until nothing changes
    for _ in 0..(4 * speeds.len() + 16) {
        let mut changed = false;
        for i in 0..speeds.len() {
            let room = plateaus[i].to_mm - plateaus[i].from_mm;
            if hosted_mm(&speeds, i, speeds[i], a, j) <= room {
                continue;
            }
            let (mut lo, mut hi) = (0.0, speeds[i]);
            for _ in 0..100 {
                let mid = 0.5 * (lo + hi);
                if hosted_mm(&speeds, i, mid, a, j) <= room {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            if lo <= 0.0 {
                return Err(ProfileError::NotPositive {
                    name: "speed of a stretch of the path (mm/s)",
                    value: lo,
                });
            }
            speeds[i] = lo;
            changed = true;
        }
        if !changed {
            break;
        }
    }
    let mut pieces = Vec::new();
    let mut time = 0.0;
    let n = speeds.len();
    for i in 0..n {
        let (from, to, u) = (plateaus[i].from_mm, plateaus[i].to_mm, speeds[i]);
        let left = if i == 0 { 0.0 } else { speeds[i - 1] };
        let right = if i + 1 == n { 0.0 } else { speeds[i + 1] };
        let mut s = from;
        if left < u {
            let d = transition(left, u, a, j).1;
            time = push_transition(&mut pieces, time, s, (from + d).min(to), (left, u), a, j);
            s = (from + d).min(to);
        }
        let d_right = if right < u {
            transition(u, right, a, j).1
        } else {
            0.0
        };
        let cruise_end = (to - d_right).max(s);
        if cruise_end > s {
            pieces.push(Piece {
                t0_s: time,
                s0_mm: s,
                s1_mm: cruise_end,
                v0_mm_s: u,
                a_mm_s2: 0.0,
                jerk_mm_s3: 0.0,
            });
            time += (cruise_end - s) / u;
        }
        if right < u {
            time = push_transition(&mut pieces, time, cruise_end, to, (u, right), a, j);
        }
        plateaus[i].speed_mm_s = u;
    }
    let peak = speeds.iter().cloned().fold(0.0, f64::max);
    let stretches = plateaus
        .iter()
        .filter(|p| p.slow || p.speed_mm_s < v * (1.0 - 1e-9))
        .map(|p| SlowStretch {
            from_mm: p.from_mm,
            to_mm: p.to_mm,
            speed_mm_s: p.speed_mm_s,
            binding: p.binding,
        })
        .collect();
    finish(pieces, time, t, l, v, a, peak, stretches)
}
