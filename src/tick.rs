//! The ticks a plan or a scan yields: one value per controller tick carrying every column of
//! its CSV, so that a sink (a CSV file, a report, a binding) never recomputes what the planner
//! knows. This module only defines the data; [`crate::planner`] and [`crate::scan`] produce it,
//! [`crate::io::csv`] and the report consume it.
//!
//! Units: mm, s, rad; the scan's rotary columns in deg where the name says so.

use serde::Serialize;

/// One tick of a plan: a row of `trajectory.csv` and, with a robot, of `joints.csv`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Tick {
    /// Tick index k, 0..=N.
    pub k: u64,
    /// Time kT, s.
    pub t_s: f64,
    /// Arc length travelled so far S_k, mm (eq. 19 summed).
    pub s_mm: f64,
    /// Speed during tick k, s_k/T, mm/s (0 at k = 0).
    pub v_mm_s: f64,
    /// l_k = S_k/L (eq. 21): exactly 0 and 1 at the ends.
    pub l: f64,
    /// The tool point X_k in the platform frame, mm.
    pub position_mm: [f64; 3],
    /// The pose A_k, row by row (r11..r33).
    pub rotation: [[f64; 3]; 3],
    /// Physical angular velocity vee(log(A_k A_{k−1}ᵀ))/T in the platform frame, rad/s (0 at
    /// k = 0).
    pub angular_velocity_rad_s: [f64; 3],
    /// A_k as a unit quaternion (w, x, y, z) with w ≥ 0.
    pub quaternion_wxyz: [f64; 4],
    /// The principal rotation vector log(A_k), rad, |r| ≤ π (eq. 12).
    pub rotation_vector_rad: [f64; 3],
    /// The robot's joints at this tick, rad (multi-turn), when a robot follows the plan; only
    /// the plan's own method has them (a rival's ticks carry `None`).
    pub joints_rad: Option<[f64; 6]>,
    /// Joint speeds, backward differences (q_k − q_{k−1})/T, rad/s (0 at k = 0).
    pub joint_velocities_rad_s: Option<[f64; 6]>,
    /// Joint accelerations, backward differences of the speeds, rad/s² (0 at k = 0).
    pub joint_accelerations_rad_s2: Option<[f64; 6]>,
}

/// Motion of a scan tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// On a line, normal to the surface.
    Scan,
    /// Backing off along the normal after a line.
    Retract,
    /// Between lines.
    Transit,
    /// Coming down along the normal before a line.
    Approach,
}

impl Phase {
    /// Every phase, in the order of the summary's counts.
    pub const ALL: [Phase; 4] = [Phase::Scan, Phase::Retract, Phase::Transit, Phase::Approach];

    /// The name in `scan.csv`.
    pub fn name(self) -> &'static str {
        match self {
            Phase::Scan => "scan",
            Phase::Retract => "retract",
            Phase::Transit => "transit",
            Phase::Approach => "approach",
        }
    }
}

/// One tick of a whole-blade scan: a row of `scan.csv`. The pose is the tool's in the part
/// frame (the blade's, turning with the rotary).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ScanTick {
    /// Tick index k over the whole scan.
    pub k: u64,
    /// Time kT, s.
    pub t_s: f64,
    /// The measured section of the line this tick belongs to (a leg between lines carries the
    /// section of the line it leaves or, before the first line, reaches).
    pub section: i64,
    /// What the tick does.
    pub phase: Phase,
    /// The tool point in the part frame, mm.
    pub position_mm: [f64; 3],
    /// The tool pose in the part frame, row by row.
    pub rotation: [[f64; 3]; 3],
    /// The same as a unit quaternion (w, x, y, z) with w ≥ 0.
    pub quaternion_wxyz: [f64; 4],
    /// Track position, mm (0 without a track).
    pub track_mm: f64,
    /// Track speed, backward difference, mm/s (0 at k = 0).
    pub track_mm_s: f64,
    /// Rotary angle, deg (0 without a rotary).
    pub rotary_deg: f64,
    /// Rotary speed, backward difference, deg/s (0 at k = 0).
    pub rotary_deg_s: f64,
    /// The robot's joints, rad, when a robot follows the scan.
    pub joints_rad: Option<[f64; 6]>,
}

/// The float columns of `trajectory.csv` after `k`, in order: t, s, v, l, x, y, z, r11..r33,
/// qw..qz, the rotation vector, the angular velocity.
pub const TRAJECTORY_FLOATS: usize = 26;

/// The float columns of `scan.csv` after `k, t, section, phase` and before the joints, in
/// order: x, y, z, r11..r33, qw..qz, track_mm, track_mm_s, rotary_deg, rotary_deg_s.
pub const SCAN_FLOATS: usize = 20;

impl Tick {
    /// Its `trajectory.csv` columns after `k` ([`TRAJECTORY_FLOATS`] of them, in order): the one
    /// definition the CSV and Parquet writers share.
    pub fn trajectory_floats(&self) -> [f64; TRAJECTORY_FLOATS] {
        let (p, r, q) = (&self.position_mm, &self.rotation, &self.quaternion_wxyz);
        let (w, o) = (&self.rotation_vector_rad, &self.angular_velocity_rad_s);
        [
            self.t_s,
            self.s_mm,
            self.v_mm_s,
            self.l,
            p[0],
            p[1],
            p[2],
            r[0][0],
            r[0][1],
            r[0][2],
            r[1][0],
            r[1][1],
            r[1][2],
            r[2][0],
            r[2][1],
            r[2][2],
            q[0],
            q[1],
            q[2],
            q[3],
            w[0],
            w[1],
            w[2],
            o[0],
            o[1],
            o[2],
        ]
    }
}

impl ScanTick {
    /// Its `scan.csv` float columns between `phase` and the joints ([`SCAN_FLOATS`] of them, in
    /// order): the one definition the CSV and Parquet writers share.
    pub fn pose_and_axes(&self) -> [f64; SCAN_FLOATS] {
        let (p, r, q) = (&self.position_mm, &self.rotation, &self.quaternion_wxyz);
        [
            p[0],
            p[1],
            p[2],
            r[0][0],
            r[0][1],
            r[0][2],
            r[1][0],
            r[1][1],
            r[1][2],
            r[2][0],
            r[2][1],
            r[2][2],
            q[0],
            q[1],
            q[2],
            q[3],
            self.track_mm,
            self.track_mm_s,
            self.rotary_deg,
            self.rotary_deg_s,
        ]
    }
}

/// One pulse of a C-scan (issue 19): a row of `triggers.csv`. The pose and point are in the
/// part frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Trigger {
    /// Scan line, 0-based in scan order.
    pub line: usize,
    /// Pulse index on the line, 0-based.
    pub i: u64,
    /// i·pitch: the surface arc length of the beam's path from the line's start, mm.
    pub u_mm: f64,
    /// The line's place across the part, mm (docs/cscan.md).
    pub v_mm: f64,
    /// The time the beam's surface point reaches `u_mm`, s (between ticks).
    pub t_s: f64,
    /// The tick at or before `t_s` (a row of `scan.csv`).
    pub k: u64,
    /// Where the beam meets the part, mm.
    pub surface_mm: [f64; 3],
    /// The outward unit normal there.
    pub normal: [f64; 3],
    /// The tool orientation at `t_s`, row by row (the geodesic between ticks k and k + 1).
    pub rotation: [[f64; 3]; 3],
    /// Track position at `t_s`, mm (0 without a track).
    pub track_mm: f64,
    /// Rotary angle at `t_s`, deg (0 without a rotary).
    pub rotary_deg: f64,
}

/// The float columns of `triggers.csv` after `k`: x, y, z, nx, ny, nz, r11..r33, track_mm,
/// rotary_deg.
pub const TRIGGER_FLOATS: usize = 17;

impl Trigger {
    /// Its `triggers.csv` columns after `k` ([`TRIGGER_FLOATS`] of them, in order): the one
    /// definition the CSV and Parquet writers share.
    pub fn point_pose_and_axes(&self) -> [f64; TRIGGER_FLOATS] {
        let (p, n, r) = (&self.surface_mm, &self.normal, &self.rotation);
        [
            p[0],
            p[1],
            p[2],
            n[0],
            n[1],
            n[2],
            r[0][0],
            r[0][1],
            r[0][2],
            r[1][0],
            r[1][1],
            r[1][2],
            r[2][0],
            r[2][1],
            r[2][2],
            self.track_mm,
            self.rotary_deg,
        ]
    }
}
