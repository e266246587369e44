//! The ticks a plan or a scan yields: one value per controller tick carrying every column of
//! its CSV, so that a sink (a CSV file, a report, a binding) never recomputes what the planner
//! knows. This module only defines the data; [`crate::planner`] and [`crate::scan`] produce it,
//! [`crate::io::csv`] and the report consume it. [`columns`] describes every table's columns
//! (name, type, unit, meaning), which the row arrays here fill in order.
//!
//! Units: mm, s, rad; the scan's rotary columns in deg where the name says so.

use serde::Serialize;

pub mod columns;

use columns::{ColumnType, JOINTS, SCAN, TRAJECTORY, TRIGGERS};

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

/// The float columns of `trajectory.csv` ([`columns::TRAJECTORY`]'s [`ColumnType::F64`]
/// columns), in order: t, s, v, l, x, y, z, r11..r33, qw..qz, the rotation vector, the
/// angular velocity.
pub const TRAJECTORY_FLOATS: usize = TRAJECTORY.count(ColumnType::F64);

/// The float columns of `joints.csv` ([`columns::JOINTS`]), in order: t, q1..q6, qd1..qd6,
/// qdd1..qdd6.
pub const JOINT_FLOATS: usize = JOINTS.count(ColumnType::F64);

/// The float columns of `scan.csv` without the joints ([`columns::SCAN`]), in order: t, x, y,
/// z, r11..r33, qw..qz, track_mm, track_mm_s, rotary_deg, rotary_deg_s.
pub const SCAN_FLOATS: usize = SCAN.count(ColumnType::F64);

/// The float columns of `triggers.csv` ([`columns::TRIGGERS`]), in order: u_mm, v_mm, t, x, y,
/// z, nx, ny, nz, r11..r33, track_mm, rotary_deg.
pub const TRIGGER_FLOATS: usize = TRIGGERS.count(ColumnType::F64);

/// The pose columns a plan's and a scan's rows share, in order: x, y, z, r11..r33 (row by
/// row), qw, qx, qy, qz. Position in mm.
#[inline]
pub fn pose_floats(
    position_mm: &[f64; 3],
    rotation: &[[f64; 3]; 3],
    quaternion_wxyz: &[f64; 4],
) -> [f64; 16] {
    RowFill::new()
        .put(position_mm)
        .put(&rotation[0])
        .put(&rotation[1])
        .put(&rotation[2])
        .put(quaternion_wxyz)
        .done()
}

/// A row array filled from its parts, in order (inlined: the copies fold into stores).
struct RowFill<const N: usize> {
    row: [f64; N],
    at: usize,
}

impl<const N: usize> RowFill<N> {
    #[inline(always)]
    fn new() -> Self {
        RowFill {
            row: [0.0; N],
            at: 0,
        }
    }

    #[inline(always)]
    fn put(mut self, values: &[f64]) -> Self {
        self.row[self.at..self.at + values.len()].copy_from_slice(values);
        self.at += values.len();
        self
    }

    #[inline(always)]
    fn done(self) -> [f64; N] {
        debug_assert_eq!(self.at, N, "a row array filled short");
        self.row
    }
}

impl Tick {
    /// Its `trajectory.csv` columns after `k` (`TRAJECTORY_FLOATS` of them, in the order of
    /// [`columns::TRAJECTORY`]): the one definition the CSV and Parquet writers and the Python
    /// binding share.
    #[inline]
    pub fn trajectory_floats(&self) -> [f64; TRAJECTORY_FLOATS] {
        RowFill::new()
            .put(&[self.t_s, self.s_mm, self.v_mm_s, self.l])
            .put(&pose_floats(
                &self.position_mm,
                &self.rotation,
                &self.quaternion_wxyz,
            ))
            .put(&self.rotation_vector_rad)
            .put(&self.angular_velocity_rad_s)
            .done()
    }

    /// Its `joints.csv` columns after `k` (`JOINT_FLOATS` of them, in the order of
    /// [`columns::JOINTS`]; rad, rad/s, rad/s²), or `None` for a tick without joints.
    #[inline]
    pub fn joint_floats(&self) -> Option<[f64; JOINT_FLOATS]> {
        let (Some(q), Some(qd), Some(qdd)) = (
            &self.joints_rad,
            &self.joint_velocities_rad_s,
            &self.joint_accelerations_rad_s2,
        ) else {
            return None;
        };
        Some(
            RowFill::new()
                .put(&[self.t_s])
                .put(q)
                .put(qd)
                .put(qdd)
                .done(),
        )
    }
}

impl ScanTick {
    /// Its `scan.csv` float columns without the joints (`SCAN_FLOATS` of them, in the order
    /// of [`columns::SCAN`]: `t`, then the pose and the axes): the one definition the CSV and
    /// Parquet writers and the Python binding share. The joints follow as
    /// [`ScanTick::joints_rad`].
    #[inline]
    pub fn scan_floats(&self) -> [f64; SCAN_FLOATS] {
        RowFill::new()
            .put(&[self.t_s])
            .put(&pose_floats(
                &self.position_mm,
                &self.rotation,
                &self.quaternion_wxyz,
            ))
            .put(&[
                self.track_mm,
                self.track_mm_s,
                self.rotary_deg,
                self.rotary_deg_s,
            ])
            .done()
    }
}

/// One pulse of a C-scan: a row of `triggers.csv`. The pose and point are in the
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

impl Trigger {
    /// Its `triggers.csv` float columns (`TRIGGER_FLOATS` of them, in the order of
    /// [`columns::TRIGGERS`]): the one definition the CSV and Parquet writers share.
    #[inline]
    pub fn trigger_floats(&self) -> [f64; TRIGGER_FLOATS] {
        let r = &self.rotation;
        RowFill::new()
            .put(&[self.u_mm, self.v_mm, self.t_s])
            .put(&self.surface_mm)
            .put(&self.normal)
            .put(&r[0])
            .put(&r[1])
            .put(&r[2])
            .put(&[self.track_mm, self.rotary_deg])
            .done()
    }
}
