//! The trapezoidal velocity profile of eqs. (16)-(17), quantised to the controller period T so
//! that the acceleration, cruise and deceleration phases last whole numbers of ticks
//! (section 3.2.1: "the acceleration a is adjusted so that the duration ... is an integral
//! multiple of the period T").
//!
//! Quantisation (all counts in ticks): N0 = ceil(v/(aT)), M = ceil(L/(vT)). If M ≥ N0 the cruise
//! lasts M − N0 ticks; otherwise the profile is a triangle with
//! N0 = M = max(ceil(sqrt(L/(aT²))), ceil(L/(vT))) and no cruise. The speed actually used is
//! v' = L/(M·T) ≤ v and the acceleration a' = v'/(N0·T) ≤ a; N = 2·N0 + cruise.
//!
//! With a jerk limit ([`Limits::max_jerk_mm_s3`]) the profile is the seven-phase s-curve of
//! `scurve.rs` instead, quantised the same way: every phase a whole number of ticks.

mod local;
mod local_motion;
mod local_scurve;
mod scurve;
mod speed_limit;

use thiserror::Error;

use crate::tol;

pub use local_motion::{covers_whole_line, LocalProfile, SlowStretch};
pub use scurve::SCurve;
pub use speed_limit::{Binding, CapBins, Cut, SpeedLimit, MAX_INTERVALS};

/// Why a profile cannot be planned.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ProfileError {
    /// A limit or the length is zero, negative, NaN or infinite.
    #[error("{name} must be a finite number > 0, got {}", number(*.value))]
    NotPositive {
        /// The quantity, as the message names it.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// The plan would exceed the tick limit.
    #[error("the plan needs {} ticks, beyond the limit of {limit} ticks", tick_count(*.ticks))]
    TooManyTicks {
        /// Ticks the plan would need.
        ticks: f64,
        /// The most ticks a plan may have.
        limit: u64,
    },
}

/// Which count makes a profile long ([`longest`]): the cruise, L/(vT) ticks (the length over
/// the speed limit), the ramps, v/(aT) (the speed over the acceleration limit), or the jerk
/// phases, a/(jT) (the acceleration over the jerk limit; s-curves only).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Longest {
    /// L/(vT): the length and the speed limit.
    Cruise,
    /// v/(aT), or √(L/(aT²)) for a triangle: the acceleration limit.
    Ramp,
    /// a/(jT): the jerk limit.
    Jerk,
}

/// The largest of a profile's counts under `limits` over `length_mm` (finite or not): what a
/// refusal for too many ticks names. Closed forms only, nothing planned.
pub fn longest(length_mm: f64, limits: &Limits) -> Longest {
    let t = limits.period_s;
    let (v, a) = (limits.max_velocity_mm_s, limits.max_acceleration_mm_s2);
    let cruise = length_mm / (v * t);
    let ramp = (v / (a * t)).min((length_mm / (a * t * t)).sqrt());
    let jerk = limits.max_jerk_mm_s3.map_or(0.0, |j| {
        (a / (j * t)).min((length_mm / (j * t * t * t)).cbrt())
    });
    // NaN compares false: a NaN count never wins
    if jerk > cruise && jerk > ramp {
        Longest::Jerk
    } else if ramp > cruise {
        Longest::Ramp
    } else {
        Longest::Cruise
    }
}

/// What a caller calls a profile's inputs in a message: the config keys of the limits and,
/// when the length is one, the key of the length ([`explain_ticks`]).
#[derive(Debug, Clone, Copy)]
pub struct KeyNames<'a> {
    /// The length, as the message says it ("the path", "the probe path").
    pub length: &'a str,
    /// The key that sets the length, when one does (`transitions.retract_mm`).
    pub length_key: Option<&'a str>,
    /// The key of the speed limit.
    pub velocity: &'a str,
    /// The key of the acceleration limit.
    pub acceleration: &'a str,
    /// The key of the jerk limit.
    pub jerk: &'a str,
    /// The key of the period.
    pub period: &'a str,
}

/// The keys that make a profile of `length_mm` under `limits` long, and why, for a refusal
/// of too many ticks: the largest of its counts ([`longest`]) by the keys it comes from, with
/// their values, and the period that counts it in ticks. Returns (keys, why).
pub fn explain_ticks(length_mm: f64, limits: &Limits, names: &KeyNames<'_>) -> (String, String) {
    let t = limits.period_s;
    let (v, a) = (limits.max_velocity_mm_s, limits.max_acceleration_mm_s2);
    let ticks = |s: f64| {
        format!(
            "{} ticks of {} = {} s",
            tick_count(s / t),
            names.period,
            number(t)
        )
    };
    match longest(length_mm, limits) {
        Longest::Cruise => {
            let s = length_mm / v;
            let keys = match names.length_key {
                Some(k) => format!("{k}, {}, {}", names.velocity, names.period),
                None => format!("{}, {}", names.velocity, names.period),
            };
            let why = format!(
                "{} of {} mm at {} = {} mm/s takes {}, {}",
                names.length,
                length(length_mm),
                names.velocity,
                number(v),
                seconds(s),
                ticks(s)
            );
            (keys, why)
        }
        Longest::Ramp => {
            let s = (v / a).min((length_mm / a).sqrt());
            let keys = format!("{}, {}", names.acceleration, names.period);
            let why = format!(
                "each ramp to speed at {} = {} mm/s^2 takes {}, {}",
                names.acceleration,
                number(a),
                seconds(s),
                ticks(s)
            );
            (keys, why)
        }
        Longest::Jerk => {
            let j = limits.max_jerk_mm_s3.unwrap_or(f64::NAN);
            // cube roots taken apart: L/j overflows for a jerk of 5e-324 mm/s³
            let s = (a / j).min(length_mm.cbrt() / j.cbrt());
            let keys = format!("{}, {}", names.jerk, names.period);
            let why = format!(
                "each rise of the acceleration at {} = {} mm/s^3 takes {}, {}",
                names.jerk,
                number(j),
                seconds(s),
                ticks(s)
            );
            (keys, why)
        }
    }
}

/// A value from a config as a person reads it in a message: as written for 0.001 to 10⁹
/// (`100`, `0.004`), in scientific notation outside (`1e-9`, `1e12`), where Rust's `{}` would
/// write every zero.
pub fn number(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-3..1e9).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// A value printed with `decimals` decimals, as `{:.4}` would (`0.4888`), unless that prints a
/// nonzero value as 0 (a limit of 5e-324 deg/s read "0.0000"): then as [`number`] writes it
/// (`5e-324`, `1e-5`), or to 4 significant digits where that is long (`1.235e-7`).
pub fn fixed(x: f64, decimals: usize) -> String {
    let s = format!("{x:.decimals$}");
    if x == 0.0 || !x.is_finite() || s.parse::<f64>().is_ok_and(|r| r != 0.0) {
        return s;
    }
    let short = number(x);
    if short.len() <= 8 {
        short
    } else {
        format!("{x:.3e}")
    }
}

/// A size in bytes as a person reads it: `18.6 GiB`, `12.4 MiB`, `3.5 KiB`, `512 bytes`
/// (a size of 12 MB written in GiB read "0.0 GiB").
pub fn size(bytes: f64) -> String {
    const KIB: f64 = 1024.0;
    if bytes >= KIB * KIB * KIB {
        format!("{:.1} GiB", bytes / (KIB * KIB * KIB))
    } else if bytes >= KIB * KIB {
        format!("{:.1} MiB", bytes / (KIB * KIB))
    } else if bytes >= KIB {
        format!("{:.1} KiB", bytes / KIB)
    } else {
        format!("{bytes:.0} bytes")
    }
}

/// A length, mm, as a person reads it: `103.629` below 10⁶, `5.477e11` above.
fn length(mm: f64) -> String {
    if mm.abs() < 1e6 {
        format!("{mm:.3}")
    } else {
        format!("{mm:.3e}")
    }
}

/// Seconds as a person reads them: `1.036e8 s` above 10⁶, `12.345 s` below; a time beyond
/// f64 (a length over a speed of 5e-324 mm/s) as "more than 1e308 s".
pub fn seconds(s: f64) -> String {
    if s.abs() < 1e6 {
        format!("{s:.3} s")
    } else if s == f64::INFINITY {
        "more than 1e308 s".to_string()
    } else if !s.is_finite() {
        format!("{s} s")
    } else {
        format!("{s:.3e} s")
    }
}

/// A tick count as a person reads it: whole below 10¹², in scientific notation above (a
/// count of 1e300 printed whole has 301 digits); a count beyond f64 (infinite) as "more
/// than 1e308".
pub fn tick_count(ticks: f64) -> String {
    if !ticks.is_finite() {
        "more than 1e308".to_string()
    } else if ticks < 1e12 {
        format!("{ticks:.0}")
    } else {
        format!("{ticks:.3e}")
    }
}

/// The limits a profile is planned under.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Controller period T, s.
    pub period_s: f64,
    /// Speed limit v along the path, mm/s.
    pub max_velocity_mm_s: f64,
    /// Acceleration limit a along the path, mm/s².
    pub max_acceleration_mm_s2: f64,
    /// Jerk limit j along the path, mm/s³: `Some` plans the s-curve (`[motion] profile =
    /// "s-curve"`), `None` the trapezoid.
    pub max_jerk_mm_s3: Option<f64>,
}

impl Limits {
    /// The trapezoid's limits: no jerk limit.
    pub fn trapezoid(period_s: f64, max_velocity_mm_s: f64, max_acceleration_mm_s2: f64) -> Limits {
        Limits {
            period_s,
            max_velocity_mm_s,
            max_acceleration_mm_s2,
            max_jerk_mm_s3: None,
        }
    }
}

/// The shape of a profile's acceleration phase (and, mirrored, of its deceleration), or the
/// local profile that slows only where a speed limit along the path asks.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// The trapezoid: constant acceleration a' for N0 ticks.
    Trapezoid,
    /// The s-curve: jerk j' for `n_jerk` ticks, constant acceleration a' for
    /// N0 − 2·`n_jerk` ticks, −j' for `n_jerk` ticks.
    SCurve(SCurve),
    /// The time-optimal profile under a speed limit along the path (`local.rs`): `n_accel` is
    /// then the ticks of its first acceleration from rest, `n_cruise` the rest less as many
    /// again, `velocity_mm_s` its highest speed and `acceleration_mm_s2` the acceleration
    /// limit × σ².
    Local(std::sync::Arc<LocalProfile>),
}

/// A quantised trapezoid (or triangle), or s-curve, or local profile over a path of length L.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// Path length L, mm.
    pub length_mm: f64,
    /// Period T, s.
    pub period_s: f64,
    /// Ticks of the acceleration phase, N0 (also of the deceleration phase).
    pub n_accel: u64,
    /// Ticks of the cruise, N1 − N0 (0 for a triangle).
    pub n_cruise: u64,
    /// Speed actually used v' = L/(M·T), mm/s; never above the limit.
    pub velocity_mm_s: f64,
    /// Acceleration actually used a' = v'/(N0·T), mm/s², never above the limit (the s-curve's
    /// peak acceleration, v'/((N0 − n_jerk)·T)).
    pub acceleration_mm_s2: f64,
    /// Trapezoid or s-curve.
    pub shape: Shape,
}

/// ceil(x) with a relative tolerance: values within [`tol::TICK_CEIL_REL`] above an integer
/// count as that integer (10049.0000000001 → 10049).
fn ceil_tol(x: f64) -> f64 {
    let r = x.round();
    if (x - r).abs() <= tol::TICK_CEIL_REL * r.abs().max(1.0) {
        r
    } else {
        x.ceil()
    }
}

fn positive(name: &'static str, value: f64) -> Result<f64, ProfileError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(ProfileError::NotPositive { name, value })
    }
}

impl Profile {
    /// Plans the quantised trapezoid for a path of `length_mm` under `limits`.
    ///
    /// Refuses L, v, a or T that is ≤ 0 or not finite, and plans of more than
    /// [`tol::MAX_TICKS`] ticks (checked before anything is allocated).
    ///
    /// ```
    /// use lieplan::profile::{Limits, Profile};
    /// let limits = Limits { period_s: 1e-3, max_velocity_mm_s: 100.0, max_acceleration_mm_s2: 100.0, max_jerk_mm_s3: None };
    /// let p = Profile::new(1004.9, &limits).unwrap();
    /// assert_eq!((p.n_accel, p.n_cruise, p.n()), (1000, 9049, 11049));
    /// ```
    pub fn new(length_mm: f64, limits: &Limits) -> Result<Profile, ProfileError> {
        let l = positive("path length (mm)", length_mm)?;
        let t = positive("period_s", limits.period_s)?;
        let v = positive("max_velocity_mm_s", limits.max_velocity_mm_s)?;
        let a = positive("max_acceleration_mm_s2", limits.max_acceleration_mm_s2)?;
        if let Some(j) = limits.max_jerk_mm_s3 {
            let j = positive("max_jerk_mm_s3", j)?;
            return scurve::plan(l, t, v, a, j);
        }
        let too_many = |ticks: f64| ProfileError::TooManyTicks {
            ticks,
            limit: tol::MAX_TICKS,
        };
        // Every phase count is at least one tick: a path shorter than v·T still takes a tick.
        let n0 = ceil_tol(v / (a * t)).max(1.0);
        let m = ceil_tol(l / (v * t)).max(1.0);
        // Check the counts while they are still floats: nothing is allocated or cast before.
        let (n0, m) = if m >= n0 {
            (n0, m)
        } else {
            let tri = ceil_tol((l / (a * t * t)).sqrt()).max(m);
            (tri, tri)
        };
        let n = n0 + m; // 2·N0 + (M − N0)
        if !n.is_finite() || n > tol::MAX_TICKS as f64 {
            return Err(too_many(n));
        }
        let velocity = l / (m * t);
        let acceleration = velocity / (n0 * t);
        Ok(Profile {
            length_mm: l,
            period_s: t,
            n_accel: n0 as u64,
            n_cruise: (m - n0) as u64,
            velocity_mm_s: velocity,
            acceleration_mm_s2: acceleration,
            shape: Shape::Trapezoid,
        })
    }

    /// N, the number of ticks: the plan has N + 1 points P_0 … P_N.
    pub fn n(&self) -> u64 {
        2 * self.n_accel + self.n_cruise
    }

    /// N1 = N0 + cruise ticks: the tick at which deceleration begins.
    pub fn n1(&self) -> u64 {
        self.n_accel + self.n_cruise
    }

    /// Duration N·T, s.
    pub fn duration_s(&self) -> f64 {
        self.n() as f64 * self.period_s
    }

    /// s_k, the arc length travelled during tick k (eq. 19 with the index ranges of ERRATA.md),
    /// mm, for k = 1..=N; 0 for k = 0 or k > N. (For the s-curve: S_k − S_{k−1}.)
    ///
    /// k ≤ N0: a'T²(2k − 1)/2; N0 < k ≤ N1: v'T; N1 < k ≤ N: a'T²(2(N + 1 − k) − 1)/2.
    /// Symmetric (eq. 20): s_k = s_{N+1−k}.
    #[inline]
    pub fn step_mm(&self, k: u64) -> f64 {
        let n = self.n();
        if k == 0 || k > n {
            return 0.0;
        }
        if let Shape::SCurve(_) | Shape::Local(_) = self.shape {
            return self.distance_mm(k) - self.distance_mm(k - 1);
        }
        let half_at2 = 0.5 * self.acceleration_mm_s2 * self.period_s * self.period_s;
        if k <= self.n_accel {
            half_at2 * (2 * k - 1) as f64
        } else if k <= self.n1() {
            self.velocity_mm_s * self.period_s
        } else {
            half_at2 * (2 * (n + 1 - k) - 1) as f64
        }
    }

    /// S_k = s_1 + … + s_k, the arc length travelled by the end of tick k, mm, in closed form
    /// (eq. 17 at t = kT). S_0 = 0 and S_N = L exactly.
    ///
    /// Summed in closed form rather than by accumulation so that 10⁷ ticks carry no drift.
    #[inline]
    pub fn distance_mm(&self, k: u64) -> f64 {
        let n = self.n();
        if k == 0 {
            return 0.0;
        }
        if k >= n {
            return self.length_mm;
        }
        match &self.shape {
            Shape::SCurve(c) => return c.distance_mm(self, k),
            Shape::Local(local) => return local.distance_mm(k, self.period_s),
            Shape::Trapezoid => {}
        }
        let half_at2 = 0.5 * self.acceleration_mm_s2 * self.period_s * self.period_s;
        let vt = self.velocity_mm_s * self.period_s;
        if k <= self.n_accel {
            half_at2 * (k * k) as f64
        } else if k <= self.n1() {
            // the acceleration phase covers v'T·N0/2
            vt * (0.5 * self.n_accel as f64 + (k - self.n_accel) as f64)
        } else {
            let r = n - k; // ticks left
            self.length_mm - half_at2 * (r * r) as f64
        }
    }

    /// l_k = S_k / L (eq. 21), with l_0 = 0 and l_N = 1 exactly.
    #[inline]
    pub fn fraction(&self, k: u64) -> f64 {
        if k >= self.n() {
            1.0
        } else {
            self.distance_mm(k) / self.length_mm
        }
    }

    /// The speed during tick k, s_k / T, mm/s (0 at k = 0).
    #[inline]
    pub fn speed_mm_s(&self, k: u64) -> f64 {
        self.step_mm(k) / self.period_s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_are_printed_in_the_unit_that_shows_them() {
        assert_eq!(size(12.4e6), "11.8 MiB");
        assert_eq!(size(20.0 * 1024.0 * 1024.0 * 1024.0), "20.0 GiB");
        assert_eq!(size(3584.0), "3.5 KiB");
        assert_eq!(size(512.0), "512 bytes");
    }

    #[test]
    fn fixed_never_prints_a_nonzero_value_as_zero() {
        assert_eq!(fixed(0.48876, 4), "0.4888");
        assert_eq!(fixed(0.0, 4), "0.0000");
        assert_eq!(fixed(5e-324, 4), "5e-324");
        assert_eq!(fixed(1e-5, 4), "1e-5");
        assert_eq!(fixed(-1e-5, 4), "-1e-5");
        assert_eq!(fixed(1.2345678e-7, 6), "1.235e-7");
        assert_eq!(fixed(0.00004, 4), "4e-5");
        assert_eq!(fixed(0.00006, 4), "0.0001");
    }

    #[test]
    fn ceil_tolerance_absorbs_round_off_only() {
        assert_eq!(ceil_tol(10049.0000000001), 10049.0);
        assert_eq!(ceil_tol(10048.999999999), 10049.0);
        assert_eq!(ceil_tol(10049.001), 10050.0);
        assert_eq!(ceil_tol(0.3), 1.0);
    }
}
