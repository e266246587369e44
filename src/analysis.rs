//! What a planned orientation sequence does: equivalent axes and their coplanarity (section
//! 3.3.1), the paper's rate of eq. (28), the physical angular velocity and acceleration, the
//! rotation travelled, and the geodesic distance between methods (eq. 15).
//!
//! Everything here is streaming: a [`Track`] takes one pose per tick and keeps only the previous
//! one, so a plan of 10⁷ ticks is analysed in constant memory.

use nalgebra::{Rotation3, Vector3};
use serde::Serialize;

use crate::orientation::Method;
use crate::{so3, tol};

/// The unit normal of the plane spanned by ω_0 and ω_N (section 3.3.1), or `None` when the two
/// are parallel (or one is zero) and span no plane.
pub fn plane_normal(start_log: &Vector3<f64>, end_log: &Vector3<f64>) -> Option<Vector3<f64>> {
    let n = start_log.cross(end_log);
    (n.norm() > tol::PLANE_DEGENERATE).then(|| n.normalize())
}

/// Quantities of one pose of one method at tick k.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// A_k.
    pub rotation: Rotation3<f64>,
    /// ω_k = vee(log A_k), the principal rotation vector, rad.
    pub rotation_vector: Vector3<f64>,
    /// The paper's rate (ω_k − ω_{k−1})/T of eq. (28), rad/s (0 at k = 0), with ω on the
    /// branch continuous from tick to tick ([`unwrap_rotation_vector`]): where the principal
    /// vector jumps from +π to −π about one axis (the same rotation), the rate is the turn's,
    /// not a spike of 2π/T. It is the rate of the rotation vector, not the physical angular
    /// acceleration (ERRATA.md). Algorithm 1's vectors stay within |ω| ≤ π and are never
    /// unwrapped.
    pub paper_rate: Vector3<f64>,
    /// The physical angular velocity vee(log(A_k·A_{k−1}ᵀ))/T in the platform frame, rad/s
    /// (0 at k = 0).
    pub angular_velocity: Vector3<f64>,
    /// Its backward difference, rad/s² (0 at k = 0).
    pub angular_acceleration: Vector3<f64>,
}

impl Sample {
    /// The pose `rotation` at rest: its principal rotation vector and every rate zero.
    pub fn at_rest(rotation: &Rotation3<f64>) -> Sample {
        Sample {
            rotation: *rotation,
            rotation_vector: so3::log(rotation),
            paper_rate: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
            angular_acceleration: Vector3::zeros(),
        }
    }
}

/// The rotation vector of the same rotation as the principal `w` (|w| ≤ π) nearest `prev`:
/// u(θ + 2πn) for the integer n that minimises |u(θ + 2πn) − prev|, with u = w/|w| and
/// θ = |w| (every u(θ + 2πn) is a rotation by θ about u, n = −1 being the antipode
/// w − 2πu). At the identity (θ = 0) the axis is free: the multiple of 2π along `prev`'s axis
/// nearest it. Used to follow ω_k continuously through |ω| = π for eq. (28).
pub fn unwrap_rotation_vector(w: &Vector3<f64>, prev: &Vector3<f64>) -> Vector3<f64> {
    let tau = std::f64::consts::TAU;
    let theta = w.norm();
    if theta > 0.0 {
        let u = w / theta;
        let n = ((u.dot(prev) - theta) / tau).round();
        if n == 0.0 {
            *w // the principal branch, bit for bit
        } else {
            u * (theta + tau * n)
        }
    } else {
        let p = prev.norm();
        if p > 0.0 {
            prev * ((p / tau).round() * tau / p)
        } else {
            *w
        }
    }
}

/// The streaming analysis of one method's pose sequence.
#[derive(Debug, Clone)]
pub struct Track {
    method: Method,
    period_s: f64,
    normal: Option<Vector3<f64>>,
    prev: Option<Sample>,
    /// ω_{k−1} on the continuous branch (see [`Sample::paper_rate`]).
    prev_unwrapped: Vector3<f64>,
    ticks: u64,
    travelled_rad: f64,
    coplanarity: f64,
    max_angular_speed: f64,
    max_angular_acceleration: f64,
    max_paper_rate: f64,
}

/// The result of a [`Track`].
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct MethodSummary {
    /// The method's name.
    pub method: &'static str,
    /// Σ_k d(A_{k−1}, A_k), rad: how far the tool actually turns.
    pub rotation_travelled_rad: f64,
    /// rotation_travelled_rad / d(A_0, A_N): 1 for the geodesic; `None` if A_0 = A_N.
    pub travel_ratio: Option<f64>,
    /// max_k |K̂_k · n| over the ticks whose angle is not zero; `None` if ω_0 ∥ ω_N.
    pub coplanarity_residual: Option<f64>,
    /// Largest |physical angular velocity|, rad/s.
    pub max_angular_speed_rad_s: f64,
    /// Largest |physical angular acceleration|, rad/s².
    pub max_angular_acceleration_rad_s2: f64,
    /// Largest |paper's rate of eq. (28)|, rad/s.
    pub max_paper_rate_rad_s: f64,
}

impl Track {
    /// A track for `method`, with the plane of ω_0 = log A_0 and ω_N = log A_N.
    pub fn new(
        method: Method,
        period_s: f64,
        start: &Rotation3<f64>,
        end: &Rotation3<f64>,
    ) -> Self {
        Track {
            method,
            period_s,
            normal: plane_normal(&so3::log(start), &so3::log(end)),
            prev: None,
            prev_unwrapped: Vector3::zeros(),
            ticks: 0,
            travelled_rad: 0.0,
            coplanarity: 0.0,
            max_angular_speed: 0.0,
            max_angular_acceleration: 0.0,
            max_paper_rate: 0.0,
        }
    }

    /// Takes A_k (ticks in order, k = 0 first) and returns its quantities.
    #[inline]
    pub fn push(&mut self, rotation: Rotation3<f64>) -> Sample {
        let w = so3::log(&rotation);
        let theta = w.norm();
        if let Some(n) = self.normal {
            if theta > 0.0 {
                self.coplanarity = self.coplanarity.max((w.dot(&n) / theta).abs());
            }
        }
        let sample = match &self.prev {
            None => {
                self.prev_unwrapped = w;
                Sample {
                    rotation,
                    rotation_vector: w,
                    paper_rate: Vector3::zeros(),
                    angular_velocity: Vector3::zeros(),
                    angular_acceleration: Vector3::zeros(),
                }
            }
            Some(prev) => {
                let step = so3::log(&(rotation * prev.rotation.inverse()));
                self.travelled_rad += step.norm();
                let angular_velocity = step / self.period_s;
                let unwrapped = unwrap_rotation_vector(&w, &self.prev_unwrapped);
                let paper_rate = (unwrapped - self.prev_unwrapped) / self.period_s;
                self.prev_unwrapped = unwrapped;
                Sample {
                    rotation,
                    rotation_vector: w,
                    paper_rate,
                    angular_velocity,
                    angular_acceleration: (angular_velocity - prev.angular_velocity)
                        / self.period_s,
                }
            }
        };
        self.max_angular_speed = self.max_angular_speed.max(sample.angular_velocity.norm());
        self.max_angular_acceleration = self
            .max_angular_acceleration
            .max(sample.angular_acceleration.norm());
        self.max_paper_rate = self.max_paper_rate.max(sample.paper_rate.norm());
        self.ticks += 1;
        self.prev = Some(sample);
        sample
    }

    /// The summary, given the geodesic distance d(A_0, A_N) in rad.
    pub fn finish(&self, geodesic_distance_rad: f64) -> MethodSummary {
        MethodSummary {
            method: self.method.name(),
            rotation_travelled_rad: self.travelled_rad,
            travel_ratio: (geodesic_distance_rad > 0.0)
                .then(|| self.travelled_rad / geodesic_distance_rad),
            coplanarity_residual: self.normal.map(|_| self.coplanarity),
            max_angular_speed_rad_s: self.max_angular_speed,
            max_angular_acceleration_rad_s2: self.max_angular_acceleration,
            max_paper_rate_rad_s: self.max_paper_rate,
        }
    }
}

/// The largest geodesic distance (eq. 15) between a rival and the reference method, and where.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct Comparison {
    /// max_k d(A_k^reference, A_k^rival), rad.
    pub max_distance_rad: f64,
    /// The tick k of that maximum (the first, on ties).
    pub at: u64,
}

impl Comparison {
    /// No tick seen yet.
    pub fn new() -> Self {
        Comparison {
            max_distance_rad: 0.0,
            at: 0,
        }
    }

    /// Takes the distance at tick k and returns it.
    #[inline]
    pub fn push(&mut self, k: u64, reference: &Rotation3<f64>, rival: &Rotation3<f64>) -> f64 {
        let d = so3::distance(reference, rival);
        if d > self.max_distance_rad {
            self.max_distance_rad = d;
            self.at = k;
        }
        d
    }
}

impl Default for Comparison {
    fn default() -> Self {
        Comparison::new()
    }
}

/// The warnings of the orientation analysis: a method that travels more than
/// [`tol::TRAVEL_RATIO_WARN`] times the geodesic distance, end poses within
/// [`tol::NEAR_PI_WARN_RAD`] of a rotation by π (with Algorithm 1), and end poses within it of
/// a half turn apart (with the geodesic). The plan goes on; the user is told.
pub fn warnings(
    start: &Rotation3<f64>,
    end: &Rotation3<f64>,
    summaries: &[MethodSummary],
) -> Vec<String> {
    let mut out = Vec::new();
    // only Algorithm 1 interpolates the principal logs: warn when it was planned
    let lie_algebra = summaries
        .iter()
        .any(|s| s.method == Method::LieAlgebra.name());
    for (name, r) in [("start", start), ("end", end)] {
        let theta = so3::angle(r);
        if lie_algebra && std::f64::consts::PI - theta < tol::NEAR_PI_WARN_RAD {
            out.push(format!(
                "the {name} rotation is {:.3e} rad from a rotation by pi: its principal log may flip \
                 to the opposite branch under a tiny change, and lie-algebra interpolation with it",
                std::f64::consts::PI - theta
            ));
        }
    }
    // the geodesic between poses a half turn apart: two shortest rotations, opposite ways
    let geodesic = summaries
        .iter()
        .any(|s| s.method == Method::Geodesic.name());
    let apart = so3::distance(start, end);
    if geodesic && std::f64::consts::PI - apart < tol::NEAR_PI_WARN_RAD {
        out.push(format!(
            "the end poses are {:.3e} rad from a half turn apart: two rotations are then (nearly)              equally short, turning opposite ways, and the geodesic takes one (at exactly pi, the              one about the axis whose largest component is positive; docs/so3.md)",
            std::f64::consts::PI - apart
        ));
    }
    for s in summaries {
        if let Some(ratio) = s.travel_ratio {
            if ratio > tol::TRAVEL_RATIO_WARN {
                out.push(format!(
                    "{} turns the tool {:.4} rad, {:.2} times the geodesic distance between the end \
                     poses: consider the geodesic method",
                    s.method, s.rotation_travelled_rad, ratio
                ));
            }
        }
    }
    out
}
