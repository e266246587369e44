//! The local profile's motion: the continuous motion as pieces of constant jerk, the
//! stretches slowed below the full speed, and their quantisation to ticks ([`LocalProfile`],
//! `finish`). Both plans of the local profile build on it: the trapezoid's forward-backward
//! pass (`local.rs`, whose module doc tells the quantisation) and the s-curve's plateaus
//! (`local_scurve.rs`).

use std::sync::Arc;

use super::speed_limit::Binding;
use super::{Profile, ProfileError, Shape};
use crate::tol;

/// One piece of the continuous motion, starting at time `t0_s` from arc length `s0_mm` at speed
/// `v0_mm_s` and acceleration `a_mm_s2`, at constant jerk `jerk_mm_s3` (0 for the trapezoid's
/// pieces, whose acceleration is +a, 0 or −a), up to `s1_mm`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Piece {
    pub t0_s: f64,
    pub s0_mm: f64,
    pub s1_mm: f64,
    pub v0_mm_s: f64,
    pub a_mm_s2: f64,
    pub jerk_mm_s3: f64,
}

impl Piece {
    /// s at time `t_s` (clamped to the piece), mm.
    #[inline]
    fn distance_mm(&self, t_s: f64) -> f64 {
        let dt = (t_s - self.t0_s).max(0.0);
        let s = self.s0_mm
            + dt * (self.v0_mm_s + dt * (0.5 * self.a_mm_s2 + dt * self.jerk_mm_s3 / 6.0));
        s.clamp(self.s0_mm, self.s1_mm)
    }

    /// True for a cruise: no acceleration, no jerk.
    fn is_cruise(&self) -> bool {
        self.a_mm_s2 == 0.0 && self.jerk_mm_s3 == 0.0
    }
}

/// A stretch of the path where the planned speed is below the motion's own limit: from
/// `from_mm` to `to_mm`, its lowest speed, and the constraint that binds there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlowStretch {
    /// Start of the stretch, mm along the path.
    pub from_mm: f64,
    /// End of the stretch, mm along the path.
    pub to_mm: f64,
    /// The lowest cap on it, mm/s (the speed the motion keeps there, before the time scaling
    /// σ of the quantisation).
    pub speed_mm_s: f64,
    /// The constraint of that cap.
    pub binding: Binding,
}

/// True when a stretch [`from_mm`, `to_mm`] runs a whole path of `length_mm`, to within
/// round-off of the length (1e-9 of it, at least 1e-9 mm): a warning or a verdict then says
/// "the whole line" instead of the stretch's ends.
pub fn covers_whole_line(from_mm: f64, to_mm: f64, length_mm: f64) -> bool {
    let tol = 1e-9 * length_mm.max(1.0);
    from_mm <= tol && to_mm >= length_mm - tol
}

/// The time-optimal motion under a [`SpeedLimit`](super::SpeedLimit) and an acceleration
/// limit, quantised (see `local.rs`'s module doc). Built by [`Profile::local`]; a [`Profile`]
/// carries it in [`Shape::Local`].
#[derive(Debug, Clone, PartialEq)]
pub struct LocalProfile {
    pieces: Vec<Piece>,
    /// σ = t_c/(N·T): tick k samples the continuous motion at time σ·k·T.
    time_scale: f64,
    /// The continuous motion's duration t_c, s.
    continuous_s: f64,
    /// The stretches slowed below the motion's own speed limit, in path order.
    stretches: Vec<SlowStretch>,
    /// The motion's own speed limit v, mm/s (the caps never exceed it).
    full_speed_mm_s: f64,
}

impl LocalProfile {
    /// S(kT) of tick `k`, mm (0 at k = 0; the caller returns L for k ≥ N).
    #[inline]
    pub(crate) fn distance_mm(&self, k: u64, period_s: f64) -> f64 {
        let t = k as f64 * period_s * self.time_scale;
        let i = self
            .pieces
            .partition_point(|p| p.t0_s <= t)
            .saturating_sub(1);
        self.pieces[i].distance_mm(t)
    }

    /// σ = t_c/(N·T) ≤ 1, the factor by which the quantised motion is slower than the
    /// continuous one (its speeds ×σ, its acceleration ×σ²).
    pub fn time_scale(&self) -> f64 {
        self.time_scale
    }

    /// The continuous motion's duration t_c, s (the plan's N·T is at most one tick longer).
    pub fn continuous_duration_s(&self) -> f64 {
        self.continuous_s
    }

    /// The stretches slowed below the motion's own speed limit.
    pub fn stretches(&self) -> &[SlowStretch] {
        &self.stretches
    }

    /// The slowest of [`LocalProfile::stretches`] (its speed before the time scale σ), if any.
    pub fn slowest(&self) -> Option<&SlowStretch> {
        self.stretches
            .iter()
            .min_by(|a, b| a.speed_mm_s.total_cmp(&b.speed_mm_s))
    }

    /// The motion's own speed limit v, mm/s.
    pub fn full_speed_mm_s(&self) -> f64 {
        self.full_speed_mm_s
    }
}

/// The quantised profile of the continuous motion `pieces` (duration `continuous_s`): N ticks,
/// the time scale σ, the counts and speeds the summary reads.
#[allow(clippy::too_many_arguments)]
pub(super) fn finish(
    pieces: Vec<Piece>,
    continuous_s: f64,
    t: f64,
    l: f64,
    v: f64,
    a: f64,
    peak_mm_s: f64,
    stretches: Vec<SlowStretch>,
) -> Result<Profile, ProfileError> {
    {
        if pieces.is_empty() || !continuous_s.is_finite() {
            return Err(ProfileError::NotPositive {
                name: "duration of the profile (s)",
                value: continuous_s,
            });
        }
        // a plain ceiling (not ceil_tol's, which may round down by 1e-9): σ ≤ 1 exactly
        let n = (continuous_s / t).ceil().max(1.0);
        if !n.is_finite() || n > tol::MAX_TICKS as f64 {
            return Err(ProfileError::TooManyTicks {
                ticks: n,
                limit: tol::MAX_TICKS,
            });
        }
        let time_scale = continuous_s / (n * t);
        // the first acceleration from rest: its ticks stand for the trapezoid's N0
        let accel_end_t = pieces
            .iter()
            .position(|p| p.is_cruise() || p.a_mm_s2 < 0.0)
            .map_or(continuous_s, |i| pieces[i].t0_s);
        let n_accel = ((accel_end_t / (time_scale * t)).floor() as u64).min(n as u64 / 2);
        let n = n as u64;
        Ok(Profile {
            length_mm: l,
            period_s: t,
            n_accel,
            n_cruise: n - 2 * n_accel,
            velocity_mm_s: peak_mm_s * time_scale,
            acceleration_mm_s2: a * time_scale * time_scale,
            shape: Shape::Local(Arc::new(LocalProfile {
                pieces,
                time_scale,
                continuous_s,
                stretches,
                full_speed_mm_s: v,
            })),
        })
    }
}
