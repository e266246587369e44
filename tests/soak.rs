//! Seeded random soak tests in the ruckig style: thousands of random plans by default, millions
//! with `LIEPLAN_SOAK_CASES`, each checked against the planner's contract.
//!
//! ```sh
//! cargo test --release --test soak -- --nocapture                     # the default count
//! LIEPLAN_SOAK_CASES=1000000 LIEPLAN_SOAK_SEED=7 cargo test --release --test soak -- --nocapture
//! LIEPLAN_SOAK_SEED=7 LIEPLAN_SOAK_FIRST=4711 LIEPLAN_SOAK_CASES=1 cargo test --release --test soak -- --nocapture
//! ```
//!
//! Every case draws its own generator from (seed, case number), so one case replays alone with
//! `LIEPLAN_SOAK_FIRST`. A failing case prints its whole input (curve, limits, poses) so that it
//! can be pasted into `tests/regressions.rs`.
//!
//! What is drawn: lines, least-squares polynomials of degree 1 to 5 and cubic splines through
//! random smooth point sets (and a few polylines); T from 0.1 ms to 10 ms, v from 1 to
//! 2000 mm/s, a from 1 to 20000 mm/s², L from 0.01 mm to 5 m, each log-uniform; a share of
//! exact boundaries (L = v²/a, where the trapezoid becomes a triangle; M = N0; whole tick
//! counts); start and end rotations that are generic, within 1e-9 rad of 0 and of π (and
//! exactly 0 and π), Euler angles on both sides of ±π, near gimbal lock, and pairs within 1e-9
//! of each other or of π apart. A share of plans follows the demo robot on paths near the demo
//! scan, and a share goes end to end through `Plan`, whose CSV files are read back.
//!
//! Cost cap: a plan above `LIEPLAN_SOAK_MAX_TICKS` ticks (default 50 000; 5 000 for the cases
//! through `Plan` and with a robot) has its limits drawn again (up to 64 times, then the
//! whole case). Long plans are therefore rarer than the log-uniform draws alone would make them:
//! the 10⁷-tick plan is measured separately (docs/hardening.md).
//!
//! The contract, per plan (tolerances from the error order of what is checked):
//! - every pose of every method orthonormal with det 1 to 1e-12 (exp and Rodrigues are exact
//!   to ~1e-16; 1e-12 is the library's documented bound);
//! - A_0 and A_N reproduced by every method to 1e-12 (entrywise);
//! - Σ s_k = S_k at every tick and = L at the end, to 1e-12·L (the closed forms carry a few
//!   ulps, the compensated sum one);
//! - speed never above v·(1 + 1e-9), acceleration a' ≤ a·(1 + 1e-9) and every tick-to-tick speed
//!   change ≤ a·T·(1 + 1e-9) (the profile's ceilings absorb 1e-9 relative, `tol::TICK_CEIL_REL`);
//! - positions on the curve (|X_k − X(u_k)| ≤ 1e-9 mm) at arc length S_k from X_0 to 1e-9 mm
//!   (the cursor's documented bound), checked against an independent quadrature on sampled
//!   ticks, and moving monotonically along the scan;
//! - no NaN or infinity anywhere (positions, tangents, poses, rotation vectors, rates);
//! - the geodesic of eq. (14) and quaternion slerp agree to 1e-12 (skipped, not loosened, when
//!   the end poses are within 1e-9 rad of π apart, where the shorter arc is ambiguous);
//! - with a robot: FK of every joint solution reproduces its pose (1e-6 mm, 1e-9 rad, the
//!   follower's documented tolerances); no joint step beyond vmax·T unless a violation was
//!   reported, and a reported violation is real and the first one; an unreachable pose is a
//!   valid outcome only if its error names the tick.

use std::f64::consts::PI;
use std::fs;
use std::path::{Path, PathBuf};
use std::time::Instant;

use lieplan::profile::{Limits, Profile, ProfileError};
use lieplan::testing::analysis::Track;
use lieplan::testing::output::OutputDir;
use lieplan::testing::path::{self, Curve, PathError, Section};
use lieplan::testing::robot::{
    demo_robot_config, Robot, RobotError, FK_POSITION_TOLERANCE_MM, FK_ROTATION_TOLERANCE_RAD,
};
use lieplan::{so3, Methods, Plan, WriteError, WriteOptions};
use lieplan::{testing::orientation::slerp, Method};
use lieplan::{testing::planner::PlanSetup, LimitError, PlanError};
use nalgebra::{Rotation3, Vector3};

/// Pose checks (orthonormality, end poses, geodesic against slerp), entrywise.
const POSE_TOL: f64 = 1e-12;
/// Relative tolerance of the profile's limits (`tol::TICK_CEIL_REL`).
const CEIL_REL: f64 = lieplan::testing::tol::TICK_CEIL_REL;
/// Arc-length placement and distance from the curve, mm (the cursor's documented bound).
const PLACE_TOL_MM: f64 = 1e-9;
/// Σ s_k against S_k and L, relative to L.
const SUM_REL: f64 = 1e-12;
/// The shorter arc between two poses is ambiguous this close to π apart (rad).
const AMBIGUOUS_PI: f64 = 1e-9;

// ---------------------------------------------------------------------------------------------
// A small self-contained generator: splitmix64.

#[derive(Debug, Clone)]
struct Rng(u64);

impl Rng {
    fn new(seed: u64, case: u64) -> Rng {
        let mut r = Rng(seed ^ case.wrapping_mul(0xA076_1D64_78BD_642F));
        r.next_u64();
        r
    }
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
    fn log_range(&mut self, lo: f64, hi: f64) -> f64 {
        (lo.ln() + (hi.ln() - lo.ln()) * self.unit()).exp()
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next_u64() % n
    }
    fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
    fn sign(&mut self) -> f64 {
        if self.chance(0.5) {
            1.0
        } else {
            -1.0
        }
    }
    fn unit_vector(&mut self) -> Vector3<f64> {
        let z = self.range(-1.0, 1.0);
        let phi = self.range(0.0, 2.0 * PI);
        let r = (1.0 - z * z).max(0.0).sqrt();
        Vector3::new(r * phi.cos(), r * phi.sin(), z)
    }
    fn point(&mut self, half: f64) -> Vector3<f64> {
        Vector3::new(
            self.range(-half, half),
            self.range(-half, half),
            self.range(-half, half),
        )
    }
}

// ---------------------------------------------------------------------------------------------
// Cases.

/// The curve of a case, as given to the library.
#[derive(Debug, Clone)]
enum CurveSpec {
    Line {
        from: Vector3<f64>,
        to: Vector3<f64>,
    },
    Polynomial {
        points: Vec<Vector3<f64>>,
        degree: u32,
        axis: Option<Vector3<f64>>,
    },
    Spline {
        points: Vec<Vector3<f64>>,
    },
    Polyline {
        points: Vec<Vector3<f64>>,
    },
}

impl CurveSpec {
    fn build(&self) -> Result<Curve, PathError> {
        match self {
            CurveSpec::Line { from, to } => path::line(*from, *to),
            CurveSpec::Polynomial {
                points,
                degree,
                axis,
            } => path::fit_polynomial(points, *degree, *axis),
            CurveSpec::Spline { points } => path::fit_spline(points),
            CurveSpec::Polyline { points } => path::polyline(points),
        }
    }
    fn first_point(&self) -> Vector3<f64> {
        match self {
            CurveSpec::Line { from, .. } => *from,
            CurveSpec::Polynomial { points, .. }
            | CurveSpec::Spline { points }
            | CurveSpec::Polyline { points } => points[0],
        }
    }
    fn kind(&self) -> &'static str {
        match self {
            CurveSpec::Line { .. } => "line",
            CurveSpec::Polynomial { .. } => "polynomial",
            CurveSpec::Spline { .. } => "spline",
            CurveSpec::Polyline { .. } => "polyline",
        }
    }
}

/// One random plan: everything needed to replay it.
#[derive(Debug, Clone)]
struct Case {
    index: u64,
    curve: CurveSpec,
    limits: Limits,
    boundary: &'static str,
    start: Rotation3<f64>,
    end: Rotation3<f64>,
    poses: (&'static str, &'static str),
    method: Method,
    rivals: Vec<Method>,
    robot: bool,
    via_run: bool,
}

/// A rotation from one of the families that stress exp, log and the Euler angles.
fn rotation(rng: &mut Rng) -> (Rotation3<f64>, &'static str) {
    let k = rng.unit_vector();
    match rng.below(10) {
        0..=3 => (so3::exp(&(k * rng.range(0.0, PI))), "generic"),
        4 => {
            let t = if rng.chance(0.2) {
                0.0
            } else {
                rng.log_range(1e-18, 1e-9)
            };
            (so3::exp(&(k * t)), "within 1e-9 of 0")
        }
        5 => {
            let d = if rng.chance(0.2) {
                0.0
            } else {
                rng.log_range(1e-18, 1e-9)
            };
            (so3::exp(&(k * (PI - d))), "within 1e-9 of pi")
        }
        6 | 7 => {
            // Euler angles on either side of ±π: α and γ at ±(π − δ) or ±(π + δ)
            let near_pi = |rng: &mut Rng| {
                let d = if rng.chance(0.2) {
                    0.0
                } else {
                    rng.log_range(1e-15, 1e-3)
                };
                rng.sign() * (PI + rng.sign() * d)
            };
            let a = near_pi(rng);
            let g = if rng.chance(0.5) {
                near_pi(rng)
            } else {
                rng.range(-PI, PI)
            };
            let b = rng.range(-0.5 * PI, 0.5 * PI);
            (so3::from_euler_xyz(a, b, g), "euler near +-pi")
        }
        8 => {
            // near gimbal lock: β within 1e-9 of ±π/2
            let d = if rng.chance(0.2) {
                0.0
            } else {
                rng.log_range(1e-16, 1e-9)
            };
            let b = rng.sign() * (0.5 * PI - d);
            let (a, g) = (rng.range(-PI, PI), rng.range(-PI, PI));
            (so3::from_euler_xyz(a, b, g), "euler near gimbal lock")
        }
        _ => {
            let w = rng.unit_vector() * rng.range(0.0, 4.0 * PI);
            (so3::exp(&w), "rotation vector beyond pi")
        }
    }
}

/// Start and end poses, sometimes related: end within 1e-9 of start, or π apart.
fn pose_pair(rng: &mut Rng) -> (Rotation3<f64>, Rotation3<f64>, (&'static str, &'static str)) {
    let (a, fa) = rotation(rng);
    match rng.below(8) {
        0 => {
            let d = if rng.chance(0.2) {
                0.0
            } else {
                rng.log_range(1e-18, 1e-9)
            };
            (
                a,
                a * so3::exp(&(rng.unit_vector() * d)),
                (fa, "end within 1e-9 of start"),
            )
        }
        1 => {
            let d = if rng.chance(0.2) {
                0.0
            } else {
                rng.log_range(1e-15, 1e-6)
            };
            (
                a,
                a * so3::exp(&(rng.unit_vector() * (PI - d))),
                (fa, "end near pi from start"),
            )
        }
        _ => {
            let (b, fb) = rotation(rng);
            (a, b, (fa, fb))
        }
    }
}

/// Random smooth points on a graph over a random axis: (u, f(u), g(u)) with f, g of the degree,
/// scaled to about `length` mm and placed anywhere within a metre.
fn polynomial_points(rng: &mut Rng, degree: u32, length: f64) -> (Vec<Vector3<f64>>, Vector3<f64>) {
    let e1 = rng.unit_vector();
    let helper = if e1.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let e2 = e1.cross(&helper).normalize();
    let e3 = e1.cross(&e2);
    let cf: Vec<f64> = (0..=degree).map(|_| rng.range(-0.5, 0.5)).collect();
    let cg: Vec<f64> = (0..=degree).map(|_| rng.range(-0.5, 0.5)).collect();
    let n = degree as usize + 1 + rng.below(40) as usize;
    let mut us: Vec<f64> = (0..n)
        .map(|i| -0.5 + (i as f64 + rng.range(0.1, 0.9)) / n as f64)
        .collect();
    if rng.chance(0.5) {
        us.reverse(); // a file listed from the other end
    }
    let eval = |c: &[f64], u: f64| c.iter().rev().fold(0.0, |acc, cj| acc * u + cj);
    let unit: Vec<Vector3<f64>> = us
        .iter()
        .map(|&u| e1 * u + e2 * eval(&cf, u) + e3 * eval(&cg, u))
        .collect();
    let chord: f64 = unit.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
    let scale = length / chord.max(1e-12);
    let origin = rng.point(1000.0);
    (unit.iter().map(|p| origin + p * scale).collect(), e1)
}

/// Random smooth space curve sampled at 3 to 60 points, scaled to about `length` mm.
fn smooth_points(rng: &mut Rng, length: f64) -> Vec<Vector3<f64>> {
    let n = 3 + rng.below(58) as usize;
    let drift = rng.unit_vector();
    let waves: Vec<(Vector3<f64>, f64, f64)> = (1..=3)
        .map(|j| {
            (
                rng.unit_vector() * rng.range(0.0, 0.4 / j as f64),
                j as f64 * rng.range(0.5, 1.5),
                rng.range(0.0, 2.0 * PI),
            )
        })
        .collect();
    let unit: Vec<Vector3<f64>> = (0..n)
        .map(|i| {
            let t = (i as f64 + rng.range(0.2, 0.8)) / n as f64;
            waves.iter().fold(drift * t, |acc, (a, f, ph)| {
                acc + a * (PI * f * t + ph).sin()
            })
        })
        .collect();
    let chord: f64 = unit.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
    let scale = length / chord.max(1e-12);
    let origin = rng.point(1000.0);
    unit.iter().map(|p| origin + p * scale).collect()
}

/// A curve near the demo scan (z = κx², y = 0, |x| ≤ 484 mm), offset by up to 20 mm (or
/// 1.5 m, out of reach), with the demo's poses at the matching fractions, tilted by up to 0.05 rad.
fn robot_case(rng: &mut Rng) -> (CurveSpec, Rotation3<f64>, Rotation3<f64>) {
    let k = lieplan::testing::demo::KAPPA_PER_MM;
    let length = rng.log_range(0.01, 900.0);
    let x_a = rng.range(-484.0, 484.0 - length.min(960.0) * 0.95);
    let x_b = (x_a + length).min(484.0);
    // mostly within reach; one case in seven pushed up to 1.5 m away, often out of reach
    let offset = if rng.chance(1.0 / 7.0) { 1500.0 } else { 20.0 };
    let (dy, dz) = (rng.range(-offset, offset), rng.range(-offset, offset));
    let on = |x: f64| Vector3::new(x, dy, k * x * x + dz);
    let curve = match rng.below(3) {
        0 => CurveSpec::Line {
            from: on(x_a),
            to: on(x_b),
        },
        1 => {
            let n = 6 + rng.below(30) as usize;
            let points = (0..n)
                .map(|i| on(x_a + (x_b - x_a) * i as f64 / (n - 1) as f64))
                .collect();
            CurveSpec::Polynomial {
                points,
                degree: 2 + rng.below(4) as u32,
                axis: Some(Vector3::x()),
            }
        }
        _ => {
            let n = 3 + rng.below(30) as usize;
            let points = (0..n)
                .map(|i| on(x_a + (x_b - x_a) * i as f64 / (n - 1) as f64))
                .collect();
            CurveSpec::Spline { points }
        }
    };
    let a0 = Rotation3::from_matrix(&lieplan::testing::demo::matrix(&lieplan::testing::demo::A0));
    let an = Rotation3::from_matrix(&lieplan::testing::demo::matrix(&lieplan::testing::demo::AN));
    let demo = Method::LieAlgebra.interpolator(&a0, &an);
    let frac = |x: f64| ((x + 484.15) / 968.3).clamp(0.0, 1.0);
    let tilt = |rng: &mut Rng| so3::exp(&(rng.unit_vector() * rng.range(0.0, 0.05)));
    let start = demo.pose(frac(x_a)) * tilt(rng);
    let end = demo.pose(frac(x_b)) * tilt(rng);
    (curve, start, end)
}

fn random_limits(rng: &mut Rng) -> Limits {
    Limits {
        period_s: rng.log_range(1e-4, 1e-2),
        max_velocity_mm_s: rng.log_range(1.0, 2000.0),
        max_acceleration_mm_s2: rng.log_range(1.0, 20000.0),
        max_jerk_mm_s3: None,
    }
}

/// Moves the limits onto an exact boundary of the quantised trapezoid for a section of
/// `length` mm.
fn boundary(rng: &mut Rng, limits: &mut Limits, length: f64) -> &'static str {
    let t = limits.period_s;
    match rng.below(4) {
        0 => {
            // L = v²/a: the continuous trapezoid is exactly a triangle
            limits.max_acceleration_mm_s2 = limits.max_velocity_mm_s.powi(2) / length;
            "L = v^2/a"
        }
        1 => {
            // M = N0: the quantised profile is exactly a triangle with v' = v
            let n0 = 1.0 + rng.below(2000) as f64;
            limits.max_velocity_mm_s = length / (n0 * t);
            limits.max_acceleration_mm_s2 = limits.max_velocity_mm_s / (n0 * t);
            "M = N0"
        }
        2 => {
            // whole tick counts: v/(aT) and L/(vT) integers, M = N0 + a few
            let n0 = 1.0 + rng.below(1000) as f64;
            let m = n0 + rng.below(1000) as f64;
            limits.max_velocity_mm_s = length / (m * t);
            limits.max_acceleration_mm_s2 = limits.max_velocity_mm_s / (n0 * t);
            "whole tick counts"
        }
        _ => {
            // L a few ulps either side of v²/a
            let ulps = rng.below(9) as f64 - 4.0;
            let a = limits.max_velocity_mm_s.powi(2) / length;
            limits.max_acceleration_mm_s2 = a * (1.0 + ulps * f64::EPSILON);
            "L = v^2/a to a few ulps"
        }
    }
}

struct Env {
    seed: u64,
    first: u64,
    cases: u64,
    max_ticks: u64,
}

fn env_u64(name: &str, default: u64) -> u64 {
    match std::env::var(name) {
        Ok(v) => v
            .trim()
            .parse()
            .unwrap_or_else(|_| panic!("{name} must be an unsigned integer, got {v:?}")),
        Err(_) => default,
    }
}

fn env() -> Env {
    let default_cases = if cfg!(debug_assertions) { 200 } else { 3000 };
    Env {
        seed: env_u64("LIEPLAN_SOAK_SEED", 0x11E9_1A4E),
        first: env_u64("LIEPLAN_SOAK_FIRST", 0),
        cases: env_u64("LIEPLAN_SOAK_CASES", default_cases),
        max_ticks: env_u64("LIEPLAN_SOAK_MAX_TICKS", 50_000),
    }
}

/// Draws case `index`; `None` when its curve was refused (counted, not a failure: random point
/// sets may be ill-conditioned for a high degree, which the library refuses by name).
fn draw(seed: u64, index: u64, max_ticks: u64) -> (Case, Result<Section, PathError>, Profile) {
    let mut rng = Rng::new(seed, index);
    loop {
        let robot = rng.chance(0.12);
        let via_run = rng.chance(0.1);
        let cap = if robot || via_run {
            max_ticks.min(5_000)
        } else {
            max_ticks
        };
        let (curve, start, end, poses) = if robot {
            let (c, s, e) = robot_case(&mut rng);
            (c, s, e, ("demo pose tilted", "demo pose tilted"))
        } else {
            let length = rng.log_range(0.01, 5000.0);
            let curve = match rng.below(10) {
                0..=3 => {
                    let from = rng.point(1000.0);
                    CurveSpec::Line {
                        from,
                        to: from + rng.unit_vector() * length,
                    }
                }
                4..=6 => {
                    let degree = 1 + rng.below(5) as u32;
                    let (points, axis) = polynomial_points(&mut rng, degree, length);
                    CurveSpec::Polynomial {
                        points,
                        degree,
                        axis: rng.chance(0.7).then_some(axis),
                    }
                }
                7 | 8 => CurveSpec::Spline {
                    points: smooth_points(&mut rng, length),
                },
                _ => CurveSpec::Polyline {
                    points: smooth_points(&mut rng, length),
                },
            };
            let (s, e, p) = pose_pair(&mut rng);
            (curve, s, e, p)
        };
        let method = Method::ALL[rng.below(3) as usize];
        let rivals: Vec<Method> = Method::ALL
            .into_iter()
            .filter(|m| *m != method && rng.chance(0.5))
            .collect();
        let section = curve
            .build()
            .and_then(|c| Section::new(c, None, None, Some(curve.first_point())));
        let length = section.as_ref().map_or(1.0, |s| s.length_mm);
        let on_boundary = rng.chance(0.2);
        for _ in 0..64 {
            let mut limits = random_limits(&mut rng);
            let b = if on_boundary {
                boundary(&mut rng, &mut limits, length)
            } else {
                "none"
            };
            let profile = match Profile::new(length, &limits) {
                Ok(p) if p.n() <= cap => p,
                _ => continue,
            };
            let case = Case {
                index,
                curve,
                limits,
                boundary: b,
                start,
                end,
                poses,
                method,
                rivals,
                robot,
                via_run,
            };
            return (case, section, profile);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The contract.

/// The largest error seen of each check, normalised by its tolerance (≤ 1 passes).
#[derive(Debug, Default, Clone)]
struct Worst {
    orthonormality: f64,
    end_poses: f64,
    sum: f64,
    speed: f64,
    acceleration: f64,
    on_curve: f64,
    arc_placement: f64,
    slerp: f64,
    fk_position: f64,
    fk_rotation: f64,
}

impl Worst {
    fn merge(&mut self, o: &Worst) {
        let pairs = [
            (&mut self.orthonormality, o.orthonormality),
            (&mut self.end_poses, o.end_poses),
            (&mut self.sum, o.sum),
            (&mut self.speed, o.speed),
            (&mut self.acceleration, o.acceleration),
            (&mut self.on_curve, o.on_curve),
            (&mut self.arc_placement, o.arc_placement),
            (&mut self.slerp, o.slerp),
            (&mut self.fk_position, o.fk_position),
            (&mut self.fk_rotation, o.fk_rotation),
        ];
        for (a, b) in pairs {
            if b > *a || b.is_nan() {
                *a = b;
            }
        }
    }
}

#[derive(Debug, Default)]
struct Tally {
    plans: u64,
    ticks: u64,
    refused_curves: u64,
    unreachable: u64,
    joint_limit: u64,
    robot_ok: u64,
    via_run: u64,
    boundary: u64,
    slerp_skipped: u64,
}

/// Records a failed check; the first one of a case is enough.
struct Checker {
    failure: Option<String>,
    worst: Worst,
}

impl Checker {
    fn check(&mut self, ok: bool, what: impl FnOnce() -> String) {
        if !ok && self.failure.is_none() {
            self.failure = Some(what());
        }
    }
    /// `err / tol` into the worst-seen slot; fails when above 1 (or NaN).
    fn within(&mut self, slot: fn(&mut Worst) -> &mut f64, err: f64, tol: f64, what: &str, k: u64) {
        let r = err / tol;
        let w = slot(&mut self.worst);
        if r > *w || r.is_nan() {
            *w = r;
        }
        self.check(r <= 1.0, || {
            format!("tick {k}: {what}: {err:e} (tolerance {tol:e})")
        });
    }
}

fn finite3(v: &Vector3<f64>) -> bool {
    v.iter().all(|x| x.is_finite())
}

fn pose_err(a: &Rotation3<f64>, b: &Rotation3<f64>) -> f64 {
    (a.matrix() - b.matrix()).amax()
}

/// Plans the case by hand (profile, cursor, every method, analysis, robot) and checks it.
fn check_direct(
    case: &Case,
    section: &Section,
    profile: &Profile,
    robot: Option<&Robot>,
    c: &mut Checker,
    tally: &mut Tally,
) {
    let limits = &case.limits;
    let t = profile.period_s;
    let n = profile.n();
    let length = section.length_mm;
    c.check(profile.n_accel >= 1 && n >= 2, || {
        format!("profile counts {profile:?}")
    });
    c.within(
        |w| &mut w.speed,
        profile.velocity_mm_s / limits.max_velocity_mm_s - 1.0,
        CEIL_REL,
        "v' above v",
        0,
    );
    c.within(
        |w| &mut w.acceleration,
        profile.acceleration_mm_s2 / limits.max_acceleration_mm_s2 - 1.0,
        CEIL_REL,
        "a' above a",
        0,
    );

    let interps: Vec<_> = Method::ALL
        .iter()
        .map(|m| m.interpolator(&case.start, &case.end))
        .collect();
    let mut tracks: Vec<Track> = Method::ALL
        .iter()
        .map(|m| Track::new(*m, t, &case.start, &case.end))
        .collect();
    let primary = Method::ALL
        .iter()
        .position(|m| *m == case.method)
        .unwrap_or(0);
    let slerp_ok = PI - so3::distance(&case.start, &case.end) > AMBIGUOUS_PI;
    if !slerp_ok {
        tally.slerp_skipped += 1;
    }
    let (q0, q1) = (
        so3::to_quaternion(&case.start),
        so3::to_quaternion(&case.end),
    );
    let mut cursor = section.cursor();
    let dir = section.direction();
    let stride = (n / 32).max(1);

    let mut follower = robot.map(|r| r.follower(t).expect("a valid period"));
    let mut prev_q: Option<[f64; 6]> = None;
    let mut own_first_violation: Option<u64> = None;
    let mut over_step: Option<(u64, usize, f64)> = None;
    let mut unreachable_at = None;

    // Kahan sum of s_k
    let (mut sum, mut comp) = (0.0f64, 0.0f64);
    let (mut prev_s, mut prev_l, mut prev_v, mut prev_u) = (0.0, 0.0, 0.0, section.u_start);
    for k in 0..=n {
        let step = profile.step_mm(k);
        let y = step - comp;
        let s_sum = sum + y;
        comp = (s_sum - sum) - y;
        sum = s_sum;
        let s = profile.distance_mm(k);
        c.within(
            |w| &mut w.sum,
            (sum - s).abs(),
            SUM_REL * length,
            "sum of s_k against S_k",
            k,
        );
        c.check(s >= prev_s && s.is_finite(), || {
            format!("tick {k}: S_k = {s} after {prev_s}")
        });
        let v = profile.speed_mm_s(k);
        c.within(
            |w| &mut w.speed,
            v / limits.max_velocity_mm_s - 1.0,
            CEIL_REL,
            "speed above its limit",
            k,
        );
        let dv = (v - prev_v).abs() - 8.0 * f64::EPSILON * v.max(prev_v);
        c.within(
            |w| &mut w.acceleration,
            dv / (limits.max_acceleration_mm_s2 * t) - 1.0,
            CEIL_REL,
            "speed change above a*T",
            k,
        );
        let l = profile.fraction(k);
        c.check((0.0..=1.0).contains(&l) && l >= prev_l, || {
            format!("tick {k}: l = {l} after {prev_l}")
        });
        if k == 0 {
            c.check(s == 0.0 && l == 0.0 && v == 0.0, || {
                format!("tick 0: S = {s}, l = {l}, v = {v}")
            });
        }
        if k == n {
            c.check(s == length && l == 1.0, || {
                format!("tick N: S = {s} (L = {length}), l = {l}")
            });
            c.within(
                |w| &mut w.sum,
                (sum - length).abs(),
                SUM_REL * length,
                "sum of s_k against L",
                k,
            );
        }
        (prev_s, prev_l, prev_v) = (s, l, v);

        let placed = match cursor.at(s) {
            Ok(p) => p,
            Err(e) => {
                c.check(false, || {
                    format!("tick {k}: the cursor refused S_k = {s}: {e}")
                });
                return;
            }
        };
        c.check(
            finite3(&placed.position) && finite3(&placed.tangent) && placed.u.is_finite(),
            || format!("tick {k}: non-finite placement {placed:?}"),
        );
        let on = (placed.position - section.curve.point(placed.u)).norm();
        c.within(
            |w| &mut w.on_curve,
            on,
            PLACE_TOL_MM,
            "distance from X(u_k)",
            k,
        );
        c.check((placed.u - prev_u) * dir >= 0.0, || {
            format!("tick {k}: u went back from {prev_u} to {}", placed.u)
        });
        prev_u = placed.u;
        if k % stride == 0 || k == n {
            let arc = section.curve.arc_length(section.u_start, placed.u) * dir;
            c.within(
                |w| &mut w.arc_placement,
                (arc - s).abs(),
                PLACE_TOL_MM,
                "arc length from X_0 against S_k",
                k,
            );
        }
        if k == 0 {
            c.within(
                |w| &mut w.on_curve,
                (placed.position - section.start_point()).norm(),
                PLACE_TOL_MM,
                "X_0",
                k,
            );
        }
        if k == n {
            c.within(
                |w| &mut w.on_curve,
                (placed.position - section.end_point()).norm(),
                PLACE_TOL_MM,
                "X_N",
                k,
            );
        }

        let mut primary_pose = Rotation3::identity();
        for (i, interp) in interps.iter().enumerate() {
            let pose = interp.pose(l);
            let m = Method::ALL[i];
            c.within(
                |w| &mut w.orthonormality,
                so3::orthonormality_error(pose.matrix()),
                POSE_TOL,
                m.name(),
                k,
            );
            if k == 0 {
                c.within(
                    |w| &mut w.end_poses,
                    pose_err(&pose, &case.start),
                    POSE_TOL,
                    &format!("{m}: A_0"),
                    k,
                );
            }
            if k == n {
                c.within(
                    |w| &mut w.end_poses,
                    pose_err(&pose, &case.end),
                    POSE_TOL,
                    &format!("{m}: A_N"),
                    k,
                );
            }
            let sample = tracks[i].push(pose);
            c.check(
                finite3(&sample.rotation_vector)
                    && finite3(&sample.angular_velocity)
                    && finite3(&sample.angular_acceleration)
                    && finite3(&sample.paper_rate),
                || format!("tick {k}: {m}: non-finite analysis {sample:?}"),
            );
            if m == Method::Geodesic && slerp_ok {
                let q = slerp(&q0, &q1, l);
                c.within(
                    |w| &mut w.slerp,
                    pose_err(&pose, &so3::from_quaternion(&q)),
                    POSE_TOL,
                    "geodesic against slerp",
                    k,
                );
            }
            if i == primary {
                primary_pose = pose;
            }
        }

        if let (Some(f), Some(r)) = (follower.as_mut(), robot) {
            if unreachable_at.is_some() {
                continue;
            }
            match f.step(k, k as f64 * t, &placed.position, &primary_pose) {
                Ok(js) => {
                    let (p, rot) = r.forward_tool(&js.q).expect("FK of a solution");
                    c.within(
                        |w| &mut w.fk_position,
                        (p - placed.position).norm(),
                        FK_POSITION_TOLERANCE_MM,
                        "FK position",
                        k,
                    );
                    c.within(
                        |w| &mut w.fk_rotation,
                        so3::distance(&rot, &primary_pose),
                        FK_ROTATION_TOLERANCE_RAD,
                        "FK rotation",
                        k,
                    );
                    let limits = r.joint_limits_rad();
                    let vmax = r.max_joint_velocity_rad_s();
                    let mut violated =
                        js.q.iter()
                            .zip(limits)
                            .any(|(q, [lo, hi])| q < lo || q > hi);
                    if let Some(p) = prev_q {
                        for j in 0..6 {
                            // the follower's own test, |Δq/T|/vmax > 1, repeated exactly
                            if ((js.q[j] - p[j]) / t).abs() / vmax[j] > 1.0 {
                                violated = true;
                            }
                            // the contract: |Δq| ≤ vmax·T, to the rounding of those products
                            let dq = (js.q[j] - p[j]).abs();
                            if dq > vmax[j] * t * (1.0 + 4.0 * f64::EPSILON) {
                                over_step.get_or_insert((k, j + 1, dq));
                            }
                        }
                    }
                    if let Some(amax) = r.max_joint_acceleration_rad_s2() {
                        if js.qdd.iter().zip(amax).any(|(a, m)| a.abs() > *m) {
                            violated = true;
                        }
                    }
                    if violated {
                        own_first_violation.get_or_insert(k);
                    }
                    prev_q = Some(js.q);
                }
                Err(RobotError::Unreachable { tick, .. }) => {
                    c.check(tick == k, || {
                        format!("tick {k}: unreachable error names tick {tick}")
                    });
                    unreachable_at = Some(k);
                }
                Err(e) => c.check(false, || format!("tick {k}: follower error {e}")),
            }
        }
    }
    for (i, tr) in tracks.iter().enumerate() {
        let s = tr.finish(so3::distance(&case.start, &case.end));
        c.check(
            s.rotation_travelled_rad.is_finite()
                && s.max_angular_speed_rad_s.is_finite()
                && s.max_angular_acceleration_rad_s2.is_finite()
                && s.max_paper_rate_rad_s.is_finite(),
            || format!("{}: non-finite summary {s:?}", Method::ALL[i]),
        );
    }
    if let Some(f) = follower {
        let checks = f.finish();
        match unreachable_at {
            Some(k) => {
                tally.unreachable += 1;
                c.check(
                    !checks.reachable && checks.unreachable_tick == Some(k),
                    || format!("unreachable at {k} but checks say {checks:?}"),
                );
            }
            None => {
                tally.robot_ok += 1;
                c.check(checks.fk_within_tolerance, || {
                    format!("FK not within tolerance: {checks:?}")
                });
            }
        }
        let reported = checks.first_violation.map(|v| v.tick);
        c.check(reported.is_some() || over_step.is_none(), || {
            format!("joint step beyond vmax*T with no violation reported: (tick, joint, |dq|) = {over_step:?}")
        });
        c.check(reported == own_first_violation, || {
            format!("first violation reported at {reported:?}, found at {own_first_violation:?} (over-step {over_step:?}): {:?}", checks.first_violation)
        });
        if reported.is_some() {
            tally.joint_limit += 1;
        }
    }
}

fn scratch_dir(index: u64) -> PathBuf {
    let base = if Path::new("/dev/shm").is_dir() {
        PathBuf::from("/dev/shm")
    } else {
        std::env::temp_dir()
    };
    base.join(format!("lieplan-soak-{}-{index}", std::process::id()))
}

fn parse_csv(text: &str, header: &str) -> Vec<Vec<f64>> {
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some(header.trim_end()));
    lines
        .map(|l| {
            l.split(',')
                .map(|c| c.parse::<f64>().expect("a number"))
                .collect()
        })
        .collect()
}

/// Plans the case end to end through `Plan`, commits or drops the output, and checks the
/// files read back.
fn check_run(
    case: &Case,
    section: &Section,
    profile: &Profile,
    robot: Option<&Robot>,
    c: &mut Checker,
    tally: &mut Tally,
) {
    tally.via_run += 1;
    let dir = scratch_dir(case.index);
    let _ = fs::remove_dir_all(&dir);
    let setup = PlanSetup {
        section: section.clone(),
        fit: None,
        limits: case.limits,
        start: case.start,
        end: case.end,
        methods: Methods::new(case.method, case.rivals.iter().copied()),
        robot: robot.cloned(),
        auto_slow: false,
        slowdown: lieplan::config::SlowdownKind::Local,
        points: Vec::new(),
        points_source: None,
        resolved_config: None,
    };
    let options = WriteOptions {
        report: false,
        // half the cases write on writer threads, half inline (as parallel lines do)
        writer_threads: case.index % 2 == 0,
        ..WriteOptions::default()
    };
    let mut out = OutputDir::new(&dir).expect("a scratch folder");
    let planned = Plan::from_setup(setup, "soak".into())
        .map_err(WriteError::from)
        .and_then(|plan| plan.write_into(&mut out, &options).map(|_| plan));
    let plan = match planned {
        Ok(p) => p,
        Err(e) => {
            drop(out);
            c.check(!dir.exists(), || "a failed run left its folder".into());
            let text = e.to_string();
            match &e {
                WriteError::Plan(PlanError::Robot(RobotError::Unreachable { tick, .. })) => {
                    tally.unreachable += 1;
                    c.check(
                        *tick <= profile.n() && text.contains(&format!("tick {tick}")),
                        || format!("unreachable error: {text}"),
                    );
                }
                WriteError::Plan(PlanError::Limit(LimitError::JointLimit {
                    violation, ..
                })) => {
                    tally.joint_limit += 1;
                    c.check(
                        violation.tick <= profile.n()
                            && text.contains(&format!("tick {}", violation.tick)),
                        || format!("joint limit error: {text}"),
                    );
                }
                _ => c.check(false, || format!("Plan failed: {text}")),
            }
            return;
        }
    };
    c.check(plan.profile() == profile, || {
        format!("Plan planned {:?}, expected {profile:?}", plan.profile())
    });
    c.check(plan.summary().n == profile.n(), || "summary n".into());
    if robot.is_some() {
        tally.robot_ok += 1;
    }
    if case.index % 2 == 0 {
        // dropped uncommitted: nothing may be left
        drop(out);
        c.check(!dir.exists(), || {
            "an uncommitted run left its folder".into()
        });
        return;
    }
    let written = out.commit().expect("commit");
    let n = profile.n();
    let traj = parse_csv(
        &fs::read_to_string(dir.join("trajectory.csv")).expect("trajectory.csv"),
        lieplan::testing::csv::TRAJECTORY_HEADER,
    );
    c.check(traj.len() as u64 == n + 1, || {
        format!("trajectory.csv has {} rows for N = {n}", traj.len())
    });
    let stride = (n / 16).max(1);
    for (k, row) in traj.iter().enumerate() {
        let k = k as u64;
        c.check(row.len() == 27 && row.iter().all(|x| x.is_finite()), || {
            format!("row {k}: {row:?}")
        });
        if row.len() != 27 {
            return;
        }
        c.check(
            row[0] == k as f64
                && row[2] == profile.distance_mm(k)
                && row[3] == profile.speed_mm_s(k)
                && row[4] == profile.fraction(k),
            || format!("row {k}: k, s, v, l = {:?}", &row[..5]),
        );
        let r =
            Rotation3::from_matrix_unchecked(nalgebra::Matrix3::from_fn(|i, j| row[8 + 3 * i + j]));
        c.within(
            |w| &mut w.orthonormality,
            so3::orthonormality_error(r.matrix()),
            POSE_TOL,
            "CSV pose",
            k,
        );
        let q = nalgebra::UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(
            row[17], row[18], row[19], row[20],
        ));
        c.check(row[17] >= 0.0, || format!("row {k}: qw < 0"));
        c.within(
            |w| &mut w.orthonormality,
            pose_err(&so3::from_quaternion(&q), &r),
            POSE_TOL,
            "CSV quaternion against matrix",
            k,
        );
        let w = Vector3::new(row[21], row[22], row[23]);
        c.check(w.norm() <= PI * (1.0 + 1e-15), || {
            format!("row {k}: |log| > pi")
        });
        c.within(
            |x| &mut x.orthonormality,
            pose_err(&so3::exp(&w), &r),
            POSE_TOL,
            "CSV rotation vector against matrix",
            k,
        );
        if k == 0 {
            c.within(
                |x| &mut x.end_poses,
                pose_err(&r, &case.start),
                POSE_TOL,
                "CSV A_0",
                k,
            );
        }
        if k == n {
            c.within(
                |x| &mut x.end_poses,
                pose_err(&r, &case.end),
                POSE_TOL,
                "CSV A_N",
                k,
            );
        }
        if k % stride == 0 || k == n {
            let x = Vector3::new(row[5], row[6], row[7]);
            let u = section.curve.closest_parameter(&x);
            let d = (section.curve.point(u) - x).norm();
            c.within(
                |x| &mut x.on_curve,
                d,
                PLACE_TOL_MM,
                "CSV position off the curve",
                k,
            );
        }
    }
    for m in &case.rivals {
        let name = dir.join(format!("trajectory-{}.csv", m.name()));
        c.check(written.contains(&name), || {
            format!("{} not written", name.display())
        });
    }
    if let Some(r) = robot {
        let joints = parse_csv(
            &fs::read_to_string(dir.join("joints.csv")).expect("joints.csv"),
            lieplan::testing::csv::JOINTS_HEADER,
        );
        c.check(joints.len() as u64 == n + 1, || "joints.csv rows".into());
        let vmax = r.max_joint_velocity_rad_s();
        for (k, (j, t)) in joints.iter().zip(&traj).enumerate() {
            let q: [f64; 6] = std::array::from_fn(|i| j[2 + i]);
            let (p, rot) = r.forward_tool(&q).expect("FK");
            let x = Vector3::new(t[5], t[6], t[7]);
            let pose = Rotation3::from_matrix_unchecked(nalgebra::Matrix3::from_fn(|i, jj| {
                t[8 + 3 * i + jj]
            }));
            c.within(
                |w| &mut w.fk_position,
                (p - x).norm(),
                FK_POSITION_TOLERANCE_MM,
                "joints.csv FK position",
                k as u64,
            );
            c.within(
                |w| &mut w.fk_rotation,
                so3::distance(&rot, &pose),
                FK_ROTATION_TOLERANCE_RAD,
                "joints.csv FK rotation",
                k as u64,
            );
            if k > 0 {
                for i in 0..6 {
                    let dq = (j[2 + i] - joints[k - 1][2 + i]).abs();
                    c.check(dq <= vmax[i] * profile.period_s * (1.0 + 4.0 * f64::EPSILON), || format!("joints.csv tick {k}: joint {} steps {dq:e} rad, above vmax*T with no violation reported", i + 1));
                }
            }
        }
    }
    let _ = fs::remove_dir_all(&dir);
}

fn run_case(
    env: &Env,
    index: u64,
    robot: &Robot,
    tally: &mut Tally,
    worst: &mut Worst,
) -> Option<String> {
    let (case, section, profile) = draw(env.seed, index, env.max_ticks);
    let section = match section {
        Ok(s) => s,
        Err(e) => {
            tally.refused_curves += 1;
            // only the documented refusals of a random fit are acceptable
            return match e {
                PathError::IllConditioned { .. } | PathError::NotSpreadAlongAxis { .. } => None,
                e => Some(format!("curve refused: {e}\n{case:#?}")),
            };
        }
    };
    tally.plans += 1;
    tally.ticks += profile.n() + 1;
    if case.boundary != "none" {
        tally.boundary += 1;
    }
    let mut c = Checker {
        failure: None,
        worst: Worst::default(),
    };
    let robot = case.robot.then_some(robot);
    if case.via_run {
        check_run(&case, &section, &profile, robot, &mut c, tally);
    } else {
        check_direct(&case, &section, &profile, robot, &mut c, tally);
    }
    worst.merge(&c.worst);
    c.failure.map(|f| {
        format!(
            "seed {} case {index} ({} {}, boundary {}, poses {:?}, method {}, robot {}, via run {}): {f}\n{case:#?}\n{profile:?}\nLIEPLAN_SOAK_SEED={} LIEPLAN_SOAK_FIRST={index} LIEPLAN_SOAK_CASES=1 cargo test --release --test soak -- --nocapture",
            env.seed, case.curve.kind(), section.length_mm, case.boundary, case.poses, case.method, case.robot, case.via_run, env.seed
        )
    })
}

#[test]
fn random_plans_keep_the_contract() {
    let env = env();
    let robot = Robot::from_config(&demo_robot_config()).expect("the demo robot");
    println!(
        "soak: {} plans from case {}, seed {} (LIEPLAN_SOAK_SEED), max {} ticks",
        env.cases, env.first, env.seed, env.max_ticks
    );
    let started = Instant::now();
    let mut tally = Tally::default();
    let mut worst = Worst::default();
    let mut failures = Vec::new();
    let mut next_report = 1u64 << 14;
    for index in env.first..env.first + env.cases {
        if let Some(f) = run_case(&env, index, &robot, &mut tally, &mut worst) {
            eprintln!("FAILED {f}\n");
            failures.push(f);
        }
        let done = index - env.first + 1;
        if done == next_report {
            next_report *= 2;
            println!(
                "soak: {done} cases, {} failures, {:.1} s",
                failures.len(),
                started.elapsed().as_secs_f64()
            );
        }
    }
    println!(
        "soak: seed {}, {} cases in {:.1} s: {} plans ({} ticks), {} curves refused, {} on a boundary, {} through Plan, robot {} followed / {} unreachable / {} with a joint limit, slerp skipped {}; {} failures",
        env.seed,
        env.cases,
        started.elapsed().as_secs_f64(),
        tally.plans,
        tally.ticks,
        tally.refused_curves,
        tally.boundary,
        tally.via_run,
        tally.robot_ok,
        tally.unreachable,
        tally.joint_limit,
        tally.slerp_skipped,
        failures.len()
    );
    println!("soak: worst error / tolerance: {worst:?}");
    // the filters are bounded: a soak whose draws are mostly refused or skipped tests little,
    // so (on a run of at least 1000 cases, not a single replayed case) at least 90 % of the
    // cases must plan, at least 5 % go end to end through Plan and follow a robot, and slerp's
    // cross-check may be skipped on at most 20 % (measured on the default seed: 100 %,
    // 10.6 %, 11.3 % and 8.8 %)
    if env.cases >= 1000 {
        let share = |n: u64| n as f64 / env.cases as f64;
        assert!(
            share(tally.plans) >= 0.9,
            "only {} of {} cases planned",
            tally.plans,
            env.cases
        );
        assert!(
            share(tally.via_run) >= 0.05,
            "only {} through Plan",
            tally.via_run
        );
        assert!(
            share(tally.robot_ok) >= 0.05,
            "only {} followed by the robot",
            tally.robot_ok
        );
        assert!(
            share(tally.slerp_skipped) <= 0.2,
            "slerp skipped {}",
            tally.slerp_skipped
        );
    }
    assert!(
        failures.is_empty(),
        "{} of {} cases failed; the first:\n{}",
        failures.len(),
        env.cases,
        failures[0]
    );
}

#[test]
fn a_profile_beyond_the_tick_limit_is_refused_by_name() {
    // 10^9 ticks asked: refused before anything is allocated, naming the limit and the ask
    let limits = Limits {
        period_s: 1e-3,
        max_velocity_mm_s: 1.0,
        max_acceleration_mm_s2: 1.0,
        max_jerk_mm_s3: None,
    };
    match Profile::new(1e6, &limits) {
        Err(ProfileError::TooManyTicks { ticks, limit }) => {
            assert_eq!(limit, lieplan::testing::tol::MAX_TICKS);
            assert!(ticks > 1e9, "{ticks}");
            let text = ProfileError::TooManyTicks { ticks, limit }.to_string();
            assert!(text.contains("100000000"), "{text}");
        }
        other => panic!("expected TooManyTicks, got {other:?}"),
    }
}
