//! What a [`Recorder`](super::Recorder) records and hands the figures beside the envelopes:
//! the series ([`Series`]), the joint limits it counts against, the tool's triads, the poses
//! at the rivals' maxima and the counts of ticks beyond a joint limit.

use nalgebra::{Rotation3, Vector3};

use crate::orientation::PerMethod;

/// The joint limits the figures draw, in the robot's units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimitsForPlot {
    /// `[lower, upper]` of each joint, rad.
    pub position_rad: [[f64; 2]; 6],
    /// Largest |q̇| of each joint, rad/s.
    pub velocity_rad_s: [f64; 6],
    /// Largest |q̈| of each joint, rad/s², when the robot has acceleration limits.
    pub acceleration_rad_s2: Option<[f64; 6]>,
}

/// One recorded quantity, a value per tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Series {
    /// Speed along the path v_k = s_k/T, mm/s.
    Speed,
    /// Its backward difference (v_k − v_{k−1})/T, mm/s² (0 at k = 0).
    PathAcceleration,
    /// Geodesic distance (eq. 15) of method `m` from the first method, rad.
    Distance(usize),
    /// Component `axis` (0 = x, 1 = y, 2 = z) of the paper's rate of eq. (28) of method `m`,
    /// rad/s.
    PaperRate(usize, usize),
    /// Component `axis` of the physical angular velocity of method `m`, rad/s.
    AngularVelocity(usize, usize),
    /// Component `axis` of the physical angular acceleration of method `m`, rad/s².
    AngularAcceleration(usize, usize),
    /// K̂_k · n of method `m`: the component of the equivalent axis (eq. 25) out of the plane
    /// of ω_0 and ω_N (dimensionless; 0 in the plane). Not recorded at the identity.
    OutOfPlane(usize),
    /// Joint angle q_j, rad (j = 0..6).
    Joint(usize),
    /// Joint speed q̇_j, rad/s.
    JointVelocity(usize),
    /// Joint acceleration q̈_j = (q̇_j,k − q̇_j,k−1)/T, rad/s² (0 at the first tick, the arm
    /// taken at rest before the plan as the follower does).
    JointAcceleration(usize),
}

/// The tool frame at one tick: where it is and how it is turned.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Triad {
    /// Tick index.
    pub k: u64,
    /// Tool point in the platform frame, mm.
    pub position_mm: Vector3<f64>,
    /// platform_from_tool rotation A_k of the first method.
    pub rotation: Rotation3<f64>,
}

/// Every method's pose at the running maximum of one rival's distance from the first method.
#[derive(Debug, Clone, PartialEq)]
pub struct PosesAtMax {
    /// The distance there, rad.
    pub distance_rad: f64,
    /// The tick (the first one, on ties, as
    /// [`analysis::Comparison`](crate::analysis::Comparison) has it).
    pub k: u64,
    /// The tool point, mm.
    pub position_mm: Vector3<f64>,
    /// A_k of each method there.
    pub rotations: PerMethod<Rotation3<f64>>,
}

/// How many ticks went beyond a joint limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct LimitCounts {
    /// Ticks with q_j outside its position limits, per joint.
    pub position: [u64; 6],
    /// Ticks with |q̇_j| above its speed limit, per joint.
    pub velocity: [u64; 6],
    /// Ticks with |q̈_j| above its acceleration limit, per joint (0 without such limits).
    pub acceleration: [u64; 6],
}
