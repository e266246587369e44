//! The seven-axis linkage (the paper's Section 1 and Fig. 1): the rotary turns the blade, and
//! the track carries the robot base, *during* a scan line (`rotary.mode = "linked"`,
//! `track.mode = "linked"`), so that the arm keeps the probe at normal incidence without its
//! wrist doing all the turning.
//!
//! On a line of probe-path length L, each linked axis is a C² function of the probe's arc
//! length s ([`AxisSpline`] through samples every `SAMPLE_MM`, `scan/line/link.rs`):
//!
//! - rotary θ(s), rad: the angle that turns the beam b(s) (tool z, part frame) about the axis
//!   a onto `rotary.beam_direction` g: θ = atan2(a·(b⊥ × g⊥), b⊥·g⊥) with ⊥ the components
//!   normal to a, unwrapped along the line and shifted by whole turns to fit the limits.
//!   Where the limits do not let it follow, the angle is smoothed into them (a C^∞ tanh
//!   saturation over a band of min(cone, range/4)) and the beam strays from g by at most
//!   `rotary.cone_deg`, else the line is refused naming the key.
//! - track d(s), mm: t̂·(cell_from_part(θ(s))·q(s) − r), q the tool point, r the track's
//!   reference: the tool point keeps its coordinate along the track relative to the base.
//!
//! Since θ̇ = θ′(s)·ṡ and θ̈ = θ″(s)·ṡ² + θ′(s)·s̈, an axis is at rest where the line is, its
//! acceleration jumps only where the profile's does, and its limits become a speed limit along
//! the path ([`LinkedAxes::constraints`], the shared v_max(s) mechanism of
//! `profile/speed_limit.rs`): v ≤ ω_max/|θ′|, v² ≤ β·α_max/|θ″| and, for the whole line,
//! s̈ ≤ (1 − β)·α_max/max|θ′| (β = 1/4), so that |θ̈| ≤ β·α_max + (1 − β)·α_max. The bounds
//! of |θ′| and |θ″| are exact on each spline segment, so the continuous motion keeps every
//! limit, and the ticks' backward differences (means of it) do too; the dry runs check them
//! tick by tick all the same (`scan/line/slowdown.rs`), and lower the caps where one is not.

use std::sync::Arc;

use nalgebra::{Rotation3, Unit, Vector3};

use crate::profile::{Binding, Cut, Limits};

use crate::io::config::{Rotary, Track};

use super::frames::AxesAt;
use super::spline::AxisSpline;

/// Margin below a limit that a cap aims at (the ticks' rounding keeps it).
const MARGIN: f64 = 1.0 - 1e-6;

/// The share of an axis's acceleration limit left to the path's curvature term θ″·ṡ² (on a
/// plateau the whole of it); the rest, 1 − β, bounds the path's own term θ′·s̈ through the
/// line's acceleration limit.
const CURVATURE_SHARE: f64 = 0.25;

/// Most speed-limit pieces a line's axes add (each the lowest cap of its run of segments):
/// bounds the local profile's stretches and the summary's list of them.
const MAX_PIECES: usize = 64;

/// The laws of a line's linked axes; an axis that is not linked holds `fixed`.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkedAxes {
    /// Probe-path length of the line, mm.
    pub length_mm: f64,
    /// θ(s), rad, when the rotary is linked.
    pub rotary: Option<AxisSpline>,
    /// d(s), mm, when the track is linked.
    pub track: Option<AxisSpline>,
    /// The values of the axes that are not linked.
    pub fixed: AxesAt,
    /// The linked rotary's speed (rad/s) and acceleration (rad/s²) limits, and the linked
    /// track's (mm/s, mm/s²), for the dry runs' tick checks.
    pub(crate) rotary_limits: Option<(f64, Option<f64>)>,
    pub(crate) track_limits: Option<(f64, Option<f64>)>,
    /// The rotary's unit axis (cell frame), when there is a rotary.
    pub(crate) axis: Option<Unit<Vector3<f64>>>,
    /// The beam direction's unit component normal to the axis (cell frame), when the rotary
    /// is linked.
    pub(crate) beam: Option<Vector3<f64>>,
    /// True when the rotary's target went beyond its limits and was smoothed into them.
    pub softened: bool,
    /// Largest |θ_target − θ| at the samples, rad (0 unless softened).
    pub max_stray_rad: f64,
}

impl LinkedAxes {
    /// The axes at probe arc length `s_mm` (clamped to [0, L]: at rest before and after).
    pub fn at(&self, s_mm: f64) -> AxesAt {
        AxesAt {
            track_mm: self
                .track
                .as_ref()
                .map_or(self.fixed.track_mm, |t| t.value(s_mm)),
            rotary_rad: self
                .rotary
                .as_ref()
                .map_or(self.fixed.rotary_rad, |r| r.value(s_mm)),
        }
    }

    /// A part-frame tool rotation as the robot base sees it at `s_mm`: R_a(θ(s))·R (the
    /// track only translates).
    pub fn base_rotation(&self, s_mm: f64, rotation: &Rotation3<f64>) -> Rotation3<f64> {
        match self.axis {
            Some(a) => Rotation3::from_axis_angle(&a, self.at(s_mm).rotary_rad) * rotation,
            None => *rotation,
        }
    }

    /// The angle about the rotary axis between the beam of the part-frame tool rotation
    /// `rotation` at `s_mm`, turned into the cell, and the beam direction, rad (`None` unless
    /// the rotary is linked).
    pub fn beam_stray_rad(&self, s_mm: f64, rotation: &Rotation3<f64>) -> Option<f64> {
        let (a, g) = (self.axis?, self.beam?);
        let a = a.into_inner();
        let b = self
            .base_rotation(s_mm, rotation)
            .matrix()
            .column(2)
            .into_owned();
        let b = b - a * a.dot(&b);
        Some(a.dot(&b.cross(&g)).atan2(b.dot(&g)).abs())
    }

    /// What keeps the linked axes within their speed and acceleration limits on a line
    /// planned under `limits` (see the module's doc): caps along the path (for
    /// `slowdown = "local"`), the line's acceleration limit, and the whole-line speed scale σ
    /// (for `slowdown = "whole-line"`: σ·v_max·max|θ′| ≤ ω_max and
    /// σ²(v_max²·max|θ″| + a_max·max|θ′|) ≤ α_max).
    pub fn constraints(
        &self,
        limits: &Limits,
        rotary: Option<&Rotary>,
        track: Option<&Track>,
    ) -> AxisConstraints {
        let v = limits.max_velocity_mm_s;
        let a = limits.max_acceleration_mm_s2;
        let mut out = AxisConstraints {
            cuts: Vec::new(),
            max_acceleration_mm_s2: a,
            scale: 1.0,
        };
        let laws = [
            (
                self.rotary.as_ref(),
                rotary.map(|r| (r.max_velocity_rad_s, r.max_acceleration_rad_s2)),
                Binding::Rotary,
            ),
            (
                self.track.as_ref(),
                track.map(|t| (t.max_velocity_mm_s, t.max_acceleration_mm_s2)),
                Binding::Track,
            ),
        ];
        let Some(segments) = laws
            .iter()
            .find_map(|(law, _, _)| law.map(AxisSpline::segments))
        else {
            return out;
        };
        let mut caps = vec![(f64::INFINITY, Binding::PathSpeed); segments];
        for (law, lim, binding) in laws {
            let (Some(law), Some((speed, accel))) = (law, lim) else {
                continue;
            };
            let (mut d1_max, mut d2_max) = (0.0f64, 0.0f64);
            for (j, cap) in caps.iter_mut().enumerate() {
                let (d1, d2) = law.segment_bounds(j);
                d1_max = d1_max.max(d1);
                d2_max = d2_max.max(d2);
                let mut c = if d1 > 0.0 {
                    speed * MARGIN / d1
                } else {
                    f64::INFINITY
                };
                if let (Some(al), true) = (accel, d2 > 0.0) {
                    c = c.min((al * CURVATURE_SHARE * MARGIN / d2).sqrt());
                }
                if c < cap.0 {
                    *cap = (c, binding);
                }
            }
            if d1_max > 0.0 {
                out.scale = out.scale.min(speed * MARGIN / (v * d1_max));
            }
            if let Some(al) = accel {
                if d1_max > 0.0 {
                    out.max_acceleration_mm_s2 = out
                        .max_acceleration_mm_s2
                        .min(al * (1.0 - CURVATURE_SHARE) * MARGIN / d1_max);
                }
                let need = v * v * d2_max + a * d1_max;
                if need > 0.0 {
                    out.scale = out.scale.min((al * MARGIN / need).sqrt());
                }
            }
        }
        // at most MAX_PIECES pieces, each its run's lowest cap
        let h = self.length_mm / segments as f64;
        let run = segments.div_ceil(MAX_PIECES);
        for (i, chunk) in caps.chunks(run).enumerate() {
            let (cap, binding) = lowest_cap(chunk);
            if cap < v {
                let from_mm = (i * run) as f64 * h;
                let to_mm = (((i + 1) * run).min(segments) as f64 * h).min(self.length_mm);
                out.cuts.push(Cut {
                    from_mm,
                    to_mm,
                    cap_mm_s: cap,
                    binding,
                });
            }
        }
        out
    }
}

/// The lowest cap of a run of segments, mm/s, and what binds it; of equal caps the first
/// (the cap is the same either way, the binding named is the earlier segment's). An empty
/// run or one without a finite cap gives (∞, [`Binding::PathSpeed`]).
fn lowest_cap(run: &[(f64, Binding)]) -> (f64, Binding) {
    run.iter()
        .copied()
        .fold((f64::INFINITY, Binding::PathSpeed), |lowest, c| {
            if c.0 < lowest.0 {
                c
            } else {
                lowest
            }
        })
}

#[cfg(test)]
impl LinkedAxes {
    /// A linked rotary alone, its law `rotary` about `axis` with the speed (rad/s) and
    /// acceleration (rad/s²) limits `limits`, the track fixed at 0: for the unit tests of the
    /// modules that use a line's axes (the fields it sets are private here).
    pub(crate) fn rotary_for_tests(
        rotary: AxisSpline,
        axis: Unit<Vector3<f64>>,
        limits: (f64, Option<f64>),
    ) -> LinkedAxes {
        LinkedAxes {
            length_mm: rotary.length(),
            rotary: Some(rotary),
            track: None,
            fixed: AxesAt {
                track_mm: 0.0,
                rotary_rad: 0.0,
            },
            rotary_limits: Some(limits),
            track_limits: None,
            axis: Some(axis),
            beam: None,
            softened: false,
            max_stray_rad: 0.0,
        }
    }

    /// A linked rotary about x turning the tool uniformly, θ(s) = `rate_rad_mm`·s over
    /// [0, `length_mm`] (400 segments, a line the spline holds to round-off), with the speed
    /// and acceleration limits `limits`: ω = rate·v on every tick of speed v.
    pub(crate) fn turning_for_tests(
        length_mm: f64,
        rate_rad_mm: f64,
        limits: (f64, Option<f64>),
    ) -> LinkedAxes {
        let n = 400;
        let law = AxisSpline::through(
            length_mm,
            (0..=n)
                .map(|j| rate_rad_mm * length_mm * f64::from(j) / f64::from(n))
                .collect(),
        )
        .expect("a finite line");
        LinkedAxes::rotary_for_tests(law, Vector3::x_axis(), limits)
    }
}

/// The linked axes followed tick by tick on a dry run: their backward differences, as the
/// stitch computes them (speed (x_k − x_{k−1})/T, acceleration (v_k − v_{k−1})/T), from rest
/// at the line's start.
pub(crate) struct AxesTicks<'a> {
    axes: &'a LinkedAxes,
    period_s: f64,
    /// Per axis (rotary, track): last value, last speed, the arc length two ticks back.
    last: [(f64, f64); 2],
    s_back: [f64; 2],
}

impl<'a> AxesTicks<'a> {
    pub(crate) fn new(axes: &'a LinkedAxes, period_s: f64) -> AxesTicks<'a> {
        let a = axes.at(0.0);
        AxesTicks {
            axes,
            period_s,
            last: [(a.rotary_rad, 0.0), (a.track_mm, 0.0)],
            s_back: [0.0, 0.0],
        }
    }

    /// The tick at arc length `s_mm`: `None` when every linked axis is within its limits,
    /// else where the ticks that broke it start (mm), by how much (the speed's ratio to its
    /// limit, or the square root of the acceleration's) and which axis.
    pub(crate) fn step(&mut self, s_mm: f64) -> Option<(f64, f64, Binding)> {
        let now = self.axes.at(s_mm);
        let t = self.period_s;
        let mut worst: Option<(f64, f64, Binding)> = None;
        let values = [now.rotary_rad, now.track_mm];
        let limits = [self.axes.rotary_limits, self.axes.track_limits];
        let bindings = [Binding::Rotary, Binding::Track];
        let s_prev = self.s_back[1];
        for i in 0..2 {
            let (x0, v0) = self.last[i];
            let v = (values[i] - x0) / t;
            let acc = (v - v0) / t;
            self.last[i] = (values[i], v);
            let Some((v_max, a_max)) = limits[i] else {
                continue;
            };
            let mut ratio = v.abs() / v_max;
            let mut from = s_prev;
            if let Some(a_max) = a_max {
                let r = (acc.abs() / a_max).sqrt();
                if r > ratio {
                    ratio = r;
                    from = self.s_back[0];
                }
            }
            if ratio > 1.0 && worst.is_none_or(|w| ratio > w.1) {
                worst = Some((from, ratio, bindings[i]));
            }
        }
        self.s_back = [self.s_back[1], s_mm];
        worst
    }
}

/// What [`LinkedAxes::constraints`] asks of a line's profile.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisConstraints {
    /// Caps on the probe speed along the path (local slowdown).
    pub cuts: Vec<Cut>,
    /// The line's acceleration limit, mm/s² (≤ the motion's).
    pub max_acceleration_mm_s2: f64,
    /// The whole-line speed scale, ≤ 1.
    pub scale: f64,
}

/// The axes of one line: fixed (per-line mode) or linked.
#[derive(Debug, Clone, PartialEq)]
pub enum LineAxes {
    /// One track position and rotary angle for the whole line.
    Fixed(AxesAt),
    /// Axes that move with the probe's arc length.
    Linked(Arc<LinkedAxes>),
}

impl Default for LineAxes {
    fn default() -> LineAxes {
        LineAxes::Fixed(AxesAt::default())
    }
}

impl LineAxes {
    /// The axes at probe arc length `s_mm` of the line.
    pub fn at(&self, s_mm: f64) -> AxesAt {
        match self {
            LineAxes::Fixed(a) => *a,
            LineAxes::Linked(l) => l.at(s_mm),
        }
    }

    /// The axes at the line's first tick.
    pub fn start(&self) -> AxesAt {
        self.at(0.0)
    }

    /// The axes at the line's last tick.
    pub fn end(&self) -> AxesAt {
        match self {
            LineAxes::Fixed(a) => *a,
            LineAxes::Linked(l) => l.at(l.length_mm),
        }
    }

    /// The laws, when linked.
    pub fn linked(&self) -> Option<&LinkedAxes> {
        match self {
            LineAxes::Fixed(_) => None,
            LineAxes::Linked(l) => Some(l),
        }
    }
}

#[cfg(test)]
mod tests;
