//! The stop ramp: how a stream stops without freezing the arm. From the last tick commanded,
//! the rest of the run's own ticks are re-timed to rest, so the arm leaves the path nowhere
//! and keeps every rate limit the run had: the path's speed, acceleration and (an s-curve's)
//! jerk, each joint's speed and (when configured) acceleration, the track's and the rotary's
//! speed and acceleration. Then the stream holds the pose where the ramp ends.
//!
//! The re-timing is a time scaling τ(t) of the run's tick index: τ̇ = σ(t) falls from 1 to 0
//! as σ(u) = 1 − (10u³ − 15u⁴ + 6u⁵), u = t/T (the quintic "smootherstep": σ̇ and σ̈ vanish at
//! both ends, so the scaling adds no step to any acceleration). The ramp travels T/2 of the
//! run's time. As σ ≤ 1 every speed is at most the run's own at the same place; the scaling
//! adds σ̇·v to the accelerations and σ̈·v + 3σσ̇·a to the jerks, which shrink as T grows.
//! Between ticks the axes are interpolated by Catmull-Rom (C¹, exact at the ticks).
//!
//! A candidate ramp is accepted only when its own ticks, differenced as lieplan checks a run's
//! ticks (backward differences at the period, the three ticks commanded before it included,
//! its rest held three more), keep every limit within the slack of
//! `RATE_SLACK_REL` (2·10⁻⁹, the run's own checks') and the round-off of differencing. The search:
//! T from the shortest the speeds allow (1.875·v/a and √(5.774·v/j), the quintic's peaks) up
//! by 25 % a step, twenty-four steps; first from the tick commanded, then after following
//! the run 1, 2, 4, … ticks more (a run decelerating at its limit leaves no room to
//! decelerate harder until it eases). When no candidate keeps the limits before the run's next
//! rest (a tick where every axis has stood still for two periods, or the run's last), the ramp
//! is the run itself to that rest: its own ticks, which its verdict passed.

use crate::scan::checks::RATE_SLACK_REL;

use super::setpoints::{Setpoint, Setpoints};

/// Rate limits of one axis, in its unit per s, s², s³; `None`: not limited.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Rates {
    /// Speed limit.
    pub velocity: Option<f64>,
    /// Acceleration limit.
    pub acceleration: Option<f64>,
    /// Jerk limit.
    pub jerk: Option<f64>,
}

/// The rate limits of a run, as its folder states them (`stream::limits`).
#[derive(Debug, Clone, PartialEq)]
pub struct RunLimits {
    /// J1..J6, deg/s and deg/s² (a URDF's or a preset's, `summary.json`).
    pub joints: [Rates; 6],
    /// The track, mm/s and mm/s² (a scan's `[track]`).
    pub track: Rates,
    /// The rotary, deg/s and deg/s² (a scan's `[rotary]`).
    pub rotary: Rates,
    /// The path on the lines (`[motion]`), mm/s, mm/s², mm/s³ (the jerk an s-curve's).
    pub path_line: Rates,
    /// The path elsewhere (a scan's `[transitions]`), mm/s, mm/s², mm/s³.
    pub path_other: Rates,
    /// Whether the run has a track (a scan's `[track]`): its `track_mm` is streamed.
    pub has_track: bool,
    /// Whether the run has a rotary (a scan's `[rotary]`): its `rotary_deg` is streamed.
    pub has_rotary: bool,
    /// The joints' position limits, deg (`summary.json`'s `robot.joint_limits_deg`).
    pub joint_limits_deg: [[f64; 2]; 6],
    /// The robot model (`robot.model`: a preset's name, `opw` or `urdf`); `None` without one.
    pub model: Option<String>,
}

impl RunLimits {
    /// No limit on anything, no external axis, no robot: what a reader fills in.
    pub fn unlimited() -> RunLimits {
        RunLimits {
            joints: [Rates::default(); 6],
            track: Rates::default(),
            rotary: Rates::default(),
            path_line: Rates::default(),
            path_other: Rates::default(),
            has_track: false,
            has_rotary: false,
            joint_limits_deg: [[f64::NEG_INFINITY, f64::INFINITY]; 6],
            model: None,
        }
    }
}

/// One axis the ramp moves and is held to.
#[derive(Debug, Clone)]
struct Axis {
    /// Its value at every tick.
    values: Vec<f64>,
    /// Its limits on the lines' ticks and elsewhere.
    line: Rates,
    other: Rates,
    /// Its largest magnitude over the run (the round-off of differencing scales with it).
    scale: f64,
}

/// How a stop ramp came to rest.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RampKind {
    /// The run stood still at the tick commanded: nothing to re-time.
    AtRest,
    /// The run followed `after_ticks` ticks more, then re-timed over `duration_s` s.
    Scaled {
        /// Ticks of the run streamed as planned before the scaling starts.
        after_ticks: usize,
        /// T, s.
        duration_s: f64,
    },
    /// No scaling kept the limits: the run's own ticks to its next rest, tick `rest`.
    RunToRest {
        /// The tick where the run stands still.
        rest: usize,
    },
}

/// A stop ramp: the run's time (a fractional tick index) to command at each cycle after the
/// last tick commanded; the last is held.
#[derive(Debug, Clone, PartialEq)]
pub struct StopRamp {
    /// τ of each cycle, ticks; non-decreasing. Empty for [`RampKind::AtRest`].
    pub times: Vec<f64>,
    /// How it was found.
    pub kind: RampKind,
}

impl StopRamp {
    /// Where the ramp rests, ticks.
    pub fn rest(&self, last: usize) -> f64 {
        self.times.last().copied().unwrap_or(last as f64)
    }
}

/// A run's axes, ready to be stopped anywhere: the six joints (deg), the track (mm) and the
/// rotary (deg) when there are, and the path (mm along it).
#[derive(Debug, Clone)]
pub struct Ramps {
    period_s: f64,
    joint_limits_deg: [[f64; 2]; 6],
    axes: Vec<Axis>,
    on_line: Vec<bool>,
    track: bool,
    rotary: bool,
}

/// The quintic's time integral: ∫₀ᵘ σ = u − 2.5u⁴ + 3u⁵ − u⁶ (½ at u = 1); past u = ½ as
/// ½ − w⁴(2.5 − 3w + w²), w = 1 − u (σ(u) is the smootherstep of w), exact to round-off where
/// σ vanishes.
fn travelled(u: f64) -> f64 {
    let u = u.clamp(0.0, 1.0);
    if u <= 0.5 {
        u - u.powi(4) * (2.5 - 3.0 * u + u * u)
    } else {
        let w = 1.0 - u;
        0.5 - w.powi(4) * (2.5 - 3.0 * w + w * w)
    }
}

/// The value at fractional tick `tau` of a table by Catmull-Rom: exactly `values[k]` at tick
/// k; the ends repeated beyond the table.
fn at(values: &[f64], tau: f64) -> f64 {
    let last = values.len() - 1;
    let tau = tau.clamp(0.0, last as f64);
    let i = tau.floor() as usize;
    let f = tau - i as f64;
    if f == 0.0 || i >= last {
        return values[i.min(last)];
    }
    let p0 = values[i.saturating_sub(1)];
    let p1 = values[i];
    let p2 = values[i + 1];
    let p3 = values[(i + 2).min(last)];
    p1 + 0.5
        * f
        * (p2 - p0 + f * (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3 + f * (3.0 * (p1 - p2) + p3 - p0)))
}

/// The longest search of [`Ramps::stop`]: T grows by this factor a step …
const GROWTH: f64 = 1.25;
/// … for this many steps (a factor of about 210).
const STEPS: usize = 24;

impl Ramps {
    /// The axes of `setpoints` with their `limits`.
    pub fn new(setpoints: &Setpoints, limits: &RunLimits) -> Ramps {
        let ticks = &setpoints.ticks;
        let axis = |values: Vec<f64>, line: Rates, other: Rates| {
            let scale = values.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            Axis {
                values,
                line,
                other,
                scale,
            }
        };
        let mut axes: Vec<Axis> = (0..6)
            .map(|j| {
                let values = ticks.iter().map(|s| s.joints_deg[j]).collect();
                axis(values, limits.joints[j], limits.joints[j])
            })
            .collect();
        let track = ticks.first().is_some_and(|s| s.track_mm.is_some());
        let rotary = ticks.first().is_some_and(|s| s.rotary_deg.is_some());
        if track {
            let values = ticks.iter().map(|s| s.track_mm.unwrap_or(0.0)).collect();
            axes.push(axis(values, limits.track, limits.track));
        }
        if rotary {
            let values = ticks.iter().map(|s| s.rotary_deg.unwrap_or(0.0)).collect();
            axes.push(axis(values, limits.rotary, limits.rotary));
        }
        axes.push(axis(
            setpoints.path_mm.clone(),
            limits.path_line,
            limits.path_other,
        ));
        Ramps {
            period_s: setpoints.period_s,
            joint_limits_deg: limits.joint_limits_deg,
            axes,
            on_line: setpoints.on_line.clone(),
            track,
            rotary,
        }
    }

    /// The joints' position limits, deg.
    pub fn joint_limits_deg(&self) -> &[[f64; 2]; 6] {
        &self.joint_limits_deg
    }

    /// The number of ticks.
    pub fn len(&self) -> usize {
        self.on_line.len()
    }

    /// Whether there are none (never, for a run read by [`Setpoints::of_folder`]).
    pub fn is_empty(&self) -> bool {
        self.on_line.is_empty()
    }

    /// The setpoint at the run's time `tau` (ticks, clamped to the run): tick k's exactly at
    /// τ = k, Catmull-Rom between.
    pub fn setpoint(&self, tau: f64) -> Setpoint {
        let mut joints_deg = [0.0; 6];
        for (j, q) in joints_deg.iter_mut().enumerate() {
            *q = at(&self.axes[j].values, tau);
        }
        let mut next = 6;
        let mut take = |present: bool| {
            present.then(|| {
                next += 1;
                at(&self.axes[next - 1].values, tau)
            })
        };
        let track_mm = take(self.track);
        let rotary_deg = take(self.rotary);
        Setpoint {
            joints_deg,
            track_mm,
            rotary_deg,
        }
    }

    /// The distance along the path at the run's time `tau` (ticks, clamped), mm: the path's
    /// table (`Setpoints::path_mm`) interpolated as [`Ramps::setpoint`] interpolates the axes.
    pub fn path_mm(&self, tau: f64) -> f64 {
        self.axes.last().map_or(0.0, |a| at(&a.values, tau))
    }

    /// The first tick after `last` where every axis has stood still for two periods, or the
    /// run's last tick.
    pub fn next_rest(&self, last: usize) -> usize {
        let end = self.len().saturating_sub(1);
        let still = |k: usize| {
            self.axes.iter().all(|a| {
                let v = &a.values;
                let tol = 1e-12 * (1.0 + a.scale);
                (v[k] - v[k - 1]).abs() <= tol && (v[k - 1] - v[k - 2]).abs() <= tol
            })
        };
        (last.max(2)..end)
            .find(|&k| k > last && still(k))
            .unwrap_or(end)
    }

    /// Whether the run stands still at tick `last` (its last two steps nil on every axis, or
    /// its last tick).
    fn still_at(&self, last: usize) -> bool {
        last + 1 >= self.len() || (last >= 2 && self.next_rest(last - 1) == last)
    }

    /// The stop ramp from tick `last`, the last tick commanded (clamped to the run).
    pub fn stop(&self, last: usize) -> StopRamp {
        let last = last.min(self.len().saturating_sub(1));
        if self.still_at(last) {
            return StopRamp {
                times: Vec::new(),
                kind: RampKind::AtRest,
            };
        }
        let rest = self.next_rest(last);
        let history = [last.saturating_sub(2), last.saturating_sub(1), last].map(|k| k as f64);
        let mut delay = 0;
        while last + delay < rest {
            if let Some(ramp) = self.scaled_from(last, delay, &history) {
                return ramp;
            }
            delay = if delay == 0 { 1 } else { delay * 2 };
        }
        StopRamp {
            times: (last + 1..=rest).map(|k| k as f64).collect(),
            kind: RampKind::RunToRest { rest },
        }
    }

    /// The first scaling from tick `last + delay` that keeps every limit, if any does before
    /// the run's end.
    fn scaled_from(&self, last: usize, delay: usize, history: &[f64; 3]) -> Option<StopRamp> {
        let dt = self.period_s;
        let start = last + delay;
        let end = (self.len() - 1) as f64;
        let mut shortest = 2.0 * dt;
        for a in &self.axes {
            let v = ((a.values[start] - a.values[start.saturating_sub(1)]) / dt).abs();
            let r = if self.on_line[start] { a.line } else { a.other };
            if let Some(acc) = r.acceleration {
                shortest = shortest.max(1.875 * v / acc);
            }
            if let Some(j) = r.jerk {
                shortest = shortest.max((5.774 * v / j).sqrt());
            }
        }
        let mut times = Vec::new();
        let mut duration_s = shortest;
        for _ in 0..STEPS {
            let cycles = (duration_s / dt).ceil();
            if !cycles.is_finite() || start as f64 + 0.5 * duration_s / dt > end || cycles > 1e7 {
                return None;
            }
            times.clear();
            times.extend((last + 1..=start).map(|k| k as f64));
            let span = duration_s / dt;
            // non-decreasing despite round-off where σ vanishes
            let mut reached = start as f64;
            times.extend((1..=cycles as usize).map(|n| {
                reached = reached.max(start as f64 + span * travelled(n as f64 * dt / duration_s));
                reached
            }));
            if self.keeps_limits(history, &times) {
                return Some(StopRamp {
                    times,
                    kind: RampKind::Scaled {
                        after_ticks: delay,
                        duration_s,
                    },
                });
            }
            duration_s *= GROWTH;
        }
        None
    }

    /// The limits of `axis` over the differences of the commanded `times`: the lines' or the
    /// transitions', or the larger of each where the times span both (a phase's first
    /// differences are of the phase before as much as of its own).
    fn rates_over(&self, axis: &Axis, times: &[f64]) -> Rates {
        let last = self.len() - 1;
        let (mut line, mut other) = (false, false);
        for &t in times {
            let k = (t.floor() as usize).min(last);
            if self.on_line[k] {
                line = true;
            } else {
                other = true;
            }
        }
        match (line, other) {
            (true, false) => axis.line,
            (false, true) => axis.other,
            _ => {
                let max = |a: Option<f64>, b: Option<f64>| match (a, b) {
                    (Some(a), Some(b)) => Some(a.max(b)),
                    _ => None,
                };
                Rates {
                    velocity: max(axis.line.velocity, axis.other.velocity),
                    acceleration: max(axis.line.acceleration, axis.other.acceleration),
                    jerk: max(axis.line.jerk, axis.other.jerk),
                }
            }
        }
    }

    /// Whether commanding the run at `times` after `history` (the run's times of the three
    /// cycles before), then holding the last, keeps every axis within its limits.
    fn keeps_limits(&self, history: &[f64; 3], times: &[f64]) -> bool {
        let dt = self.period_s;
        let rest = times.last().copied().unwrap_or(history[2]);
        let all: Vec<f64> = history
            .iter()
            .chain(times)
            .copied()
            .chain([rest; 3])
            .collect();
        let slack = 1.0 + RATE_SLACK_REL;
        for a in &self.axes {
            let v: Vec<f64> = all.iter().map(|&t| at(&a.values, t)).collect();
            let eps = f64::EPSILON * a.scale.max(1.0);
            for i in 3..v.len() {
                let r = self.rates_over(a, &all[i - 3..=i]);
                let d1 = (v[i] - v[i - 1]) / dt;
                let d2 = (v[i] - 2.0 * v[i - 1] + v[i - 2]) / (dt * dt);
                let d3 = (v[i] - 3.0 * v[i - 1] + 3.0 * v[i - 2] - v[i - 3]) / (dt * dt * dt);
                let over = |value: f64, limit: Option<f64>, round_off: f64| {
                    limit.is_some_and(|l| value.abs() > l * slack + round_off)
                };
                if over(d1, r.velocity, 4.0 * eps / dt)
                    || over(d2, r.acceleration, 8.0 * eps / (dt * dt))
                    || over(d3, r.jerk, 16.0 * eps / (dt * dt * dt))
                {
                    return false;
                }
            }
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn catmull_rom_is_exact_at_the_ticks_and_on_a_cubic() {
        let values: Vec<f64> = (0..10).map(|k| 0.5 * (k as f64).powi(2) - 3.0).collect();
        for k in 0..10 {
            assert_eq!(at(&values, k as f64), values[k]);
        }
        // Catmull-Rom reproduces a quadratic between interior knots exactly
        let tau: f64 = 4.3;
        assert!((at(&values, tau) - (0.5 * tau * tau - 3.0)).abs() < 1e-12);
        assert_eq!(at(&values, -2.0), values[0]);
        assert_eq!(at(&values, 99.0), values[9]);
    }

    #[test]
    fn the_quintic_travels_half_its_duration() {
        assert_eq!(travelled(0.0), 0.0);
        assert!((travelled(1.0) - 0.5).abs() < 1e-15);
        // its rate is σ: the numerical derivative at u = 0.5 is σ(0.5) = 0.5
        let h = 1e-6;
        let rate = (travelled(0.5 + h) - travelled(0.5 - h)) / (2.0 * h);
        assert!((rate - 0.5).abs() < 1e-9);
        // the two forms agree where they meet, and each is σ's integral: at u = 0.8,
        // σ = 1 − S(0.8) = S(0.2) = 0.05792
        assert!((travelled(0.5) - (0.5 - 0.0625 * (2.5 - 1.5 + 0.25))).abs() < 1e-15);
        let rate = (travelled(0.8 + h) - travelled(0.8 - h)) / (2.0 * h);
        assert!((rate - 0.05792).abs() < 1e-9);
    }
}
