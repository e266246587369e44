//! The legs of a raster: scan lines and, between them, retract, transit and approach, each on
//! its own quantised trapezoid, stitched into one tick sequence.
//!
//! - retract: from the line's last tool point along the outward normal by `retract_mm`; the
//!   pose and both axes stay; a trapezoid over `retract_mm` under the transition limits.
//! - transit: a straight line (part frame) from the retracted point to the point `retract_mm`
//!   above the next line's first surface point; the pose by the geodesic (eq. 14) from the
//!   line's last pose to the next line's first; the track and the rotary move linearly from
//!   one line's positions to the next. All of them follow one fraction l ∈ [0, 1] planned as
//!   a trapezoid over the unit length, with the speed limit min over the moving axes of
//!   limit/distance and the acceleration limit likewise (ruckig's "synchronise" step): each
//!   axis reaches its speed or acceleration limit only if it is the slowest, and none exceeds
//!   its own. The tool's rotation counts as the part-frame angle plus the rotary's (a bound on
//!   the rotation relative to the robot base, by the triangle inequality), under
//!   `max_angular_velocity_deg_s`, with the transitions' ramp time v/a.
//! - approach: the retract of the next line run backwards.
//!
//! Each leg starts and ends at rest; its tick 0 is the previous leg's last tick and is not
//! repeated, so the global tick counter runs 0, 1, 2, … and t = kT throughout.

use nalgebra::{Rotation3, Vector3};

use crate::profile::{number, Limits, Profile, ProfileError};
use crate::so3;

use super::axes::AxesAt;
use super::error::ScanError;
use crate::io::config::{Rotary, Track, XAxis};

use crate::tick::Phase;

/// What a leg moves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Motion {
    /// Scan line `line` (index in scan order): poses from the line's cursor.
    Scan { line: usize },
    /// A straight move at a fixed pose, from → to.
    Straight {
        from: Vector3<f64>,
        to: Vector3<f64>,
        rotation: Rotation3<f64>,
    },
    /// A straight move with the pose on a geodesic: R(l) = start·exp(l·log).
    Transit {
        from: Vector3<f64>,
        to: Vector3<f64>,
        start: Rotation3<f64>,
        log: Vector3<f64>,
    },
}

/// One leg: a phase, the line it belongs to, its profile and motion, the axes at its ends.
#[derive(Debug, Clone, PartialEq)]
pub struct Leg {
    /// The phase of its ticks.
    pub phase: Phase,
    /// Line index (scan order): the line just scanned for a retract, the next line for a
    /// transit and an approach.
    pub line: usize,
    /// Its trapezoid (over its length in mm, or over the unit fraction for a transit).
    pub profile: Profile,
    /// What moves.
    pub motion: Motion,
    /// Axes at l = 0 and l = 1.
    pub axes: [AxesAt; 2],
}

impl Leg {
    /// Position and pose (part frame) and the axes at tick `j` of a non-scan leg.
    pub fn pose(&self, j: u64) -> (Vector3<f64>, Rotation3<f64>, AxesAt) {
        let l = self.profile.fraction(j);
        let axes = self.axes[0].lerp(&self.axes[1], l);
        match &self.motion {
            Motion::Straight { from, to, rotation } => (from + (to - from) * l, *rotation, axes),
            Motion::Transit {
                from,
                to,
                start,
                log,
            } => (from + (to - from) * l, start * so3::exp(&(log * l)), axes),
            Motion::Scan { .. } => (Vector3::zeros(), Rotation3::identity(), axes),
        }
    }
}

/// Distances below these are no motion: the leg is skipped rather than planned with an
/// unbounded speed (mm, rad).
const STILL_MM: f64 = 1e-9;
const STILL_RAD: f64 = 1e-12;

/// The rotation log of a transit from `from` to `to` (tool frame): the principal log, except
/// in [`XAxis::Travel`] mode when the turn exceeds 135° (the tool turns about 180° about its
/// beam between lines): then the branch whose component along the beam is positive after
/// even lines and negative after odd ones, so that the wrist turns back and forth instead of
/// winding up (the short way is ill-defined near 180°).
pub fn transit_log(
    from: &Rotation3<f64>,
    to: &Rotation3<f64>,
    x_axis: XAxis,
    line: usize,
) -> Vector3<f64> {
    let w = so3::log(&(from.inverse() * to));
    let theta = w.norm();
    if x_axis == XAxis::Travel && theta > 135f64.to_radians() {
        let want = if line % 2 == 0 { 1.0 } else { -1.0 };
        if w.z * want < 0.0 {
            return -w / theta * (std::f64::consts::TAU - theta);
        }
    }
    w
}

/// The synchronised trapezoid (or s-curve, with a jerk limit) of a transit over the unit
/// fraction, or `None` when nothing moves. Distances: tool path `path_mm` (part frame), tool rotation `angle_rad` (part frame),
/// track `track_mm`, rotary `rotary_rad` (absolute values).
///
/// # Errors
/// [`ScanError::Budget`] naming the key of the axis that paces the transit (its speed or
/// acceleration limit, with the distance it moves) and the period when the transit needs more
/// ticks than a leg may have; [`ScanError::Profile`] for the rest.
#[allow(clippy::too_many_arguments)]
pub fn transit_profile(
    limits: &Limits,
    max_angular_rad_s: f64,
    track: Option<&Track>,
    rotary: Option<&Rotary>,
    path_mm: f64,
    angle_rad: f64,
    track_mm: f64,
    rotary_rad: f64,
) -> Result<Option<Profile>, ScanError> {
    // each candidate: its cap on the fraction's speed (or acceleration), and what it is
    let mut v = (f64::INFINITY, String::new());
    let mut a = (f64::INFINITY, String::new());
    let lower = |best: &mut (f64, String), cap: f64, why: &dyn Fn() -> String| {
        if cap < best.0 {
            *best = (cap, why());
        }
    };
    let ramp_s = limits.max_velocity_mm_s / limits.max_acceleration_mm_s2;
    if path_mm > STILL_MM {
        lower(&mut v, limits.max_velocity_mm_s / path_mm, &|| {
            format!(
                "transitions.max_velocity_mm_s = {} mm/s over {path_mm:.3} mm",
                number(limits.max_velocity_mm_s)
            )
        });
        lower(&mut a, limits.max_acceleration_mm_s2 / path_mm, &|| {
            format!(
                "transitions.max_acceleration_mm_s2 = {} mm/s^2 over {path_mm:.3} mm",
                number(limits.max_acceleration_mm_s2)
            )
        });
    }
    let turn = angle_rad + rotary_rad;
    if turn > STILL_RAD {
        let why = || {
            format!(
                "motion.max_angular_velocity_deg_s = {} deg/s over {:.3} deg",
                number(max_angular_rad_s.to_degrees()),
                turn.to_degrees()
            )
        };
        lower(&mut v, max_angular_rad_s / turn, &why);
        lower(&mut a, max_angular_rad_s / ramp_s / turn, &why);
    }
    if let Some(t) = track.filter(|_| track_mm > STILL_MM) {
        lower(&mut v, t.max_velocity_mm_s / track_mm, &|| {
            format!(
                "track.max_velocity_mm_s = {} mm/s over {track_mm:.3} mm",
                number(t.max_velocity_mm_s)
            )
        });
        if let Some(ta) = t.max_acceleration_mm_s2 {
            lower(&mut a, ta / track_mm, &|| {
                format!(
                    "track.max_acceleration_mm_s2 = {} mm/s^2 over {track_mm:.3} mm",
                    number(ta)
                )
            });
        }
    }
    if let Some(r) = rotary.filter(|_| rotary_rad > STILL_RAD) {
        lower(&mut v, r.max_velocity_rad_s / rotary_rad, &|| {
            format!(
                "rotary.max_velocity_deg_s = {} deg/s over {:.3} deg",
                number(r.max_velocity_deg_s),
                rotary_rad.to_degrees()
            )
        });
        if let Some(ra) = r.max_acceleration_rad_s2 {
            lower(&mut a, ra / rotary_rad, &|| {
                format!(
                    "rotary.max_acceleration_deg_s2 = {} deg/s^2 over {:.3} deg",
                    number(r.max_acceleration_deg_s2.unwrap_or(ra.to_degrees())),
                    rotary_rad.to_degrees()
                )
            });
        }
    }
    let (v, v_why) = v;
    let (mut a, a_why) = a;
    if !v.is_finite() {
        return Ok(None);
    }
    if !a.is_finite() {
        a = v / ramp_s;
    }
    // an s-curve's jerk per unit fraction: the binding acceleration times the linear limits'
    // j/a (exactly j/path_mm when the path binds; the same rise time for every other axis).
    // A jerk so large that this overflows (motion.max_jerk_mm_s3 = 1e308) binds nowhere: a
    // quantised trapezoid's jerk is at most 2a/T, finite, so the trapezoid keeps it.
    let jerk = limits
        .max_jerk_mm_s3
        .map(|j| a * (j / limits.max_acceleration_mm_s2))
        .filter(|j| j.is_finite());
    let fraction = Limits {
        period_s: limits.period_s,
        max_velocity_mm_s: v,
        max_acceleration_mm_s2: a,
        max_jerk_mm_s3: jerk,
    };
    match Profile::new(1.0, &fraction) {
        Ok(p) => Ok(Some(p)),
        Err(ProfileError::TooManyTicks { ticks, limit }) => {
            let (binding, s) = match crate::profile::longest(1.0, &fraction) {
                crate::profile::Longest::Cruise => (v_why, 1.0 / v),
                crate::profile::Longest::Ramp => (a_why, (v / a).min(1.0 / a.sqrt())),
                crate::profile::Longest::Jerk => (
                    format!(
                        "transitions.max_jerk_mm_s3 = {} mm/s^3",
                        number(limits.max_jerk_mm_s3.unwrap_or(f64::NAN))
                    ),
                    jerk.map_or(f64::NAN, |j| (a / j).min(j.recip().cbrt())),
                ),
            };
            let key = binding.split(' ').next().unwrap_or_default().to_string();
            Err(ScanError::Budget {
                keys: format!("{key}, motion.period_s"),
                message: format!(
                    "needs {} ticks, beyond the limit of {limit} ticks of a leg: {binding} takes {}, {} ticks of motion.period_s = {} s",
                    crate::profile::tick_count(ticks),
                    crate::profile::seconds(s),
                    crate::profile::tick_count(s / limits.period_s),
                    number(limits.period_s)
                ),
            })
        }
        Err(e) => Err(e.into()),
    }
}

/// The transitions' speed, acceleration and jerk keys, each with the motion key it defaults
/// to when the two values are equal (the setup keeps the values, not whether the
/// transition's own was given): "transitions.max_velocity_mm_s (default
/// motion.max_velocity_mm_s)".
pub(crate) fn transition_keys(transit: &Limits, motion: &Limits) -> [String; 3] {
    let key = |name: &str, t: f64, m: f64| {
        if t == m {
            format!("transitions.{name} (default motion.{name})")
        } else {
            format!("transitions.{name}")
        }
    };
    [
        key(
            "max_velocity_mm_s",
            transit.max_velocity_mm_s,
            motion.max_velocity_mm_s,
        ),
        key(
            "max_acceleration_mm_s2",
            transit.max_acceleration_mm_s2,
            motion.max_acceleration_mm_s2,
        ),
        key(
            "max_jerk_mm_s3",
            transit.max_jerk_mm_s3.unwrap_or(f64::NAN),
            motion.max_jerk_mm_s3.unwrap_or(f64::NAN),
        ),
    ]
}

/// A straight leg of `length` mm at a fixed pose under `limits` (the retract and the
/// approach, under the transitions' limits), or `None` for no length. `motion` are the lines'
/// limits, which the transitions' default to (for the message).
///
/// # Errors
/// [`ScanError::Budget`] naming `transitions.retract_mm` or the transition limit that makes
/// the leg longer than a leg may have, with the period; [`ScanError::Profile`] for the rest.
pub fn straight_profile(
    limits: &Limits,
    motion: &Limits,
    length_mm: f64,
) -> Result<Option<Profile>, ScanError> {
    if length_mm <= STILL_MM {
        return Ok(None);
    }
    match Profile::new(length_mm, limits) {
        Ok(p) => Ok(Some(p)),
        Err(ProfileError::TooManyTicks { ticks, limit }) => {
            let [velocity, acceleration, jerk] = transition_keys(limits, motion);
            let (keys, why) = crate::profile::explain_ticks(
                length_mm,
                limits,
                &crate::profile::KeyNames {
                    length: "the retract",
                    length_key: Some("transitions.retract_mm"),
                    velocity: &velocity,
                    acceleration: &acceleration,
                    jerk: &jerk,
                    period: "motion.period_s",
                },
            );
            Err(ScanError::Budget {
                keys,
                message: format!(
                    "a retract (and an approach) needs {} ticks, beyond the limit of {limit} ticks of a leg: {why}",
                    crate::profile::tick_count(ticks)
                ),
            })
        }
        Err(e) => Err(e.into()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn travel_mode_alternates_the_half_turn() {
        let a = Rotation3::identity();
        // a half turn about the beam, a hair off so the principal log is well defined
        let b = Rotation3::from_axis_angle(&Vector3::z_axis(), 179.0f64.to_radians());
        let even = transit_log(&a, &b, XAxis::Travel, 0);
        let odd = transit_log(&a, &b, XAxis::Travel, 1);
        assert!(even.z > 0.0 && odd.z < 0.0);
        for w in [even, odd] {
            let r = a * so3::exp(&w);
            assert!(so3::distance(&r, &b) < 1e-12);
        }
        assert!((odd.norm() - 181.0f64.to_radians()).abs() < 1e-12);
        // line mode keeps the principal log
        assert_eq!(transit_log(&a, &b, XAxis::Line, 1), even);
    }

    #[test]
    fn transit_is_paced_by_its_slowest_axis() {
        let limits = Limits {
            period_s: 1e-3,
            max_velocity_mm_s: 100.0,
            max_acceleration_mm_s2: 1000.0,
            max_jerk_mm_s3: None,
        };
        // 10 mm at 100 mm/s: 0.1 s; 1 rad at 2 rad/s: 0.5 s → the rotation paces it
        let p = transit_profile(&limits, 2.0, None, None, 10.0, 1.0, 0.0, 0.0)
            .unwrap()
            .unwrap();
        assert!((p.velocity_mm_s - 2.0).abs() < 1e-12);
        assert!(
            transit_profile(&limits, 2.0, None, None, 0.0, 0.0, 0.0, 0.0)
                .unwrap()
                .is_none()
        );
    }

    #[test]
    fn an_s_curve_transit_keeps_the_jerk_of_its_binding_axis() {
        let limits = Limits {
            period_s: 1e-3,
            max_velocity_mm_s: 100.0,
            max_acceleration_mm_s2: 1000.0,
            max_jerk_mm_s3: Some(5000.0),
        };
        // 300 mm of path binds: the fraction's jerk times the path is the jerk limit
        let p = transit_profile(&limits, 20.0, None, None, 300.0, 0.1, 0.0, 0.0)
            .unwrap()
            .unwrap();
        let crate::profile::Shape::SCurve(c) = p.shape else {
            panic!("a trapezoid: {p:?}")
        };
        assert!(c.jerk_mm_s3 * 300.0 <= 5000.0 * (1.0 + 1e-12));
        assert!(p.acceleration_mm_s2 * 300.0 <= 1000.0 * (1.0 + 1e-12));
    }
}
