//! Every numeric threshold of the library, each with the reason for its value.

/// Below this rotation angle (rad) exp and log use their Taylor series: the next neglected
/// term is of order θ⁴/120 ≈ 8e-19, far below one ulp of 1.
pub const SMALL_ANGLE_RAD: f64 = 1e-4;

/// Above this angle (cos θ below `-LOG_SYMMETRIC_COS`), log takes the rotation axis from the
/// symmetric part of R: the antisymmetric part is sin θ·K̂ and vanishes at π, so dividing by it
/// loses digits, while (R + Rᵀ)/2 − cos θ·I = (1 − cos θ)·K̂K̂ᵀ stays well conditioned.
pub const LOG_SYMMETRIC_COS: f64 = 0.5;

/// When sin θ (the projection of the antisymmetric part on the axis) is below this, log treats
/// the rotation as exactly π and picks the sign of ω deterministically (see [`crate::so3::log`]).
/// Four ulps of 1: below it the sign of sin θ is round-off.
pub const LOG_AT_PI_SIN: f64 = 4.0 * f64::EPSILON;

/// X-Y-Z Euler angles: when cos β is below this (zero or subnormal: the first row carries no
/// direction at all), the rotation is at gimbal lock and γ is set to 0. Any larger cos β still
/// defines a γ that, with α and β taken from R·Rz(γ)ᵀ, reproduces R to round-off (an earlier
/// threshold of 1e-12 let the round trip err by cos β·|γ|: found by the soak tests).
pub const EULER_GIMBAL_COS: f64 = f64::MIN_POSITIVE;

/// Default tolerance on |MᵀM − I| (Frobenius norm) for a rotation matrix given by a user:
/// matrices printed to 4 decimals, like the paper's eqs. (31)-(32), are off by about 1e-4.
pub const USER_MATRIX_ORTHOGONALITY: f64 = 1e-3;

/// A user quaternion is normalised if its norm is within this of 1, refused otherwise.
pub const USER_QUATERNION_NORM: f64 = 1e-6;

/// Relative tolerance of the ceilings of the quantised trapezoid: 10049.0000000001 is 10049
/// (eq. 19 counts ticks; a path length read from a file carries round-off).
pub const TICK_CEIL_REL: f64 = 1e-9;

/// The largest |coordinate| accepted from an input (point files, path ends, frames), mm:
/// 1000 km, far beyond any cell, and small enough that squares and sums of coordinates stay
/// exact to far below a micrometre of relative error (a spline through 1e300 mm overflows).
pub const MAX_ABS_COORDINATE_MM: f64 = 1e9;

/// The largest |angle| accepted in `euler_xyz_deg`, deg: 1e6 deg is 2,778 turns; beyond,
/// the angle's reduction modulo a turn loses the degree's digits (at 1e300 it has none).
pub const MAX_ABS_ANGLE_DEG: f64 = 1e6;

/// The largest |rotation vector| accepted, rad: as [`MAX_ABS_ANGLE_DEG`] (θ² overflows
/// above about 1.3e154 and every pose became NaN).
pub const MAX_ABS_ROTATION_VECTOR_RAD: f64 = 1e6 * std::f64::consts::PI / 180.0;

/// The longest controller period accepted, s: a minute. Far beyond any controller, and a plan
/// then still ends (`period_s = 1e308` gave an infinite duration and a report that never ended).
pub const MAX_PERIOD_S: f64 = 60.0;

/// The largest plan accepted, in ticks (about 28 h at 1 ms).
pub const MAX_TICKS: u64 = 100_000_000;

/// The orientation analysis warns when a method travels more than this multiple of the
/// geodesic distance between its end poses.
pub const TRAVEL_RATIO_WARN: f64 = 1.5;

/// The analysis warns when a start or end rotation is this close to π (rad): the principal log
/// may then jump between the two branches under a tiny change of the input.
pub const NEAR_PI_WARN_RAD: f64 = 1e-6;

/// Two rotation vectors whose cross product is below this (rad²) span no plane: the
/// coplanarity residual of section 3.3.1 is then undefined.
pub const PLANE_DEGENERATE: f64 = 1e-12;
