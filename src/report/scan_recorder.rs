//! [`ScanRecorder`]: what a scan's time plots (`scan_plots.rs`) need from its ticks, in
//! bounded memory, fed while `scan.csv` is written.
//!
//! The ticks k = 0..N−1 (N = the scan's tick count) are split into at most
//! [`DEFAULT_COLUMNS`](super::DEFAULT_COLUMNS) bins of consecutive ticks, and each bin keeps
//! the first, smallest, largest and last value of every series with their ticks, as the
//! plan's [`Recorder`](super::Recorder) does: every tick is drawn when there are fewer ticks
//! than bins, else each pixel column's full range, so a one-tick peak is never lost and the
//! largest value drawn is the largest of the scan. Memory: O(bins × 20 series), about 1.5 MB,
//! whatever N is (a whole blade may have 10⁶ ticks).
//!
//! The rates are the backward differences `scan/ticks.rs` checks against the limits, computed the
//! same way from the ticks' values: the probe speed |p_k − p_{k−1}|/T and the angular speed
//! θ(R_{k−1}, R_k)/T in the part frame; the same of the tool pose the robot is given (track
//! and rotary applied, `scan/axes.rs`) relative to the base; the joints' speeds
//! (q_k − q_{k−1})/T as the robot's follower has them. All are 0 at the first tick.
//!
//! The phases (`tick::Phase`) are kept as runs of consecutive ticks of one phase, exactly,
//! up to [`MAX_BANDS`] runs; beyond that (thousands of lines) each bin takes the phase of most
//! of its ticks, so the bands are at most one per bin and each edge within a bin of its tick.

use nalgebra::{Rotation3, Vector3};

use super::recorder::{envelope_of, Envelope, Stat};
use crate::scan::axes;
use crate::scan::ScanSetup;
use crate::so3;
use crate::tick::{Phase, ScanTick};

/// Most phase runs kept exactly (300 lines' four phases); beyond it the bands follow the
/// bins, so that a figure never draws more bands than pixel columns.
pub const MAX_BANDS: usize = super::DEFAULT_COLUMNS;

/// One recorded quantity of a scan, a value per tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScanSeries {
    /// Probe (tool point) speed relative to the part, mm/s.
    ProbeSpeed,
    /// Tool speed relative to the robot base (track and rotary included), mm/s.
    ToolSpeedBase,
    /// Tool angular speed relative to the part, deg/s.
    AngularPart,
    /// Tool angular speed relative to the robot base, deg/s.
    AngularBase,
    /// Track position, mm.
    Track,
    /// Track speed (signed), mm/s.
    TrackSpeed,
    /// Rotary angle, deg.
    Rotary,
    /// Rotary speed (signed), deg/s.
    RotarySpeed,
    /// Joint angle q_j, deg (j = 0..6).
    Joint(usize),
    /// Joint speed q̇_j (signed), deg/s.
    JointSpeed(usize),
}

const SERIES: usize = 8 + 12;

impl ScanSeries {
    fn index(self) -> Option<usize> {
        match self {
            ScanSeries::ProbeSpeed => Some(0),
            ScanSeries::ToolSpeedBase => Some(1),
            ScanSeries::AngularPart => Some(2),
            ScanSeries::AngularBase => Some(3),
            ScanSeries::Track => Some(4),
            ScanSeries::TrackSpeed => Some(5),
            ScanSeries::Rotary => Some(6),
            ScanSeries::RotarySpeed => Some(7),
            ScanSeries::Joint(j) if j < 6 => Some(8 + j),
            ScanSeries::JointSpeed(j) if j < 6 => Some(14 + j),
            _ => None,
        }
    }
}

/// A run of consecutive ticks of one phase, `first..=last`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PhaseRun {
    /// What the ticks do.
    pub phase: Phase,
    /// Its first tick.
    pub first: u64,
    /// Its last tick.
    pub last: u64,
}

/// The largest value of a quantity and its tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peak {
    /// The value (unit of its series).
    pub value: f64,
    /// The first tick where it occurs.
    pub k: u64,
}

impl Peak {
    fn take(peak: &mut Option<Peak>, k: u64, value: f64) {
        if value.is_finite() && peak.is_none_or(|p| value > p.value) {
            *peak = Some(Peak { value, k });
        }
    }
}

struct Previous {
    position: Vector3<f64>,
    rotation: Rotation3<f64>,
    base_position: Vector3<f64>,
    base_rotation: Rotation3<f64>,
    joints: Option<[f64; 6]>,
}

/// Streaming, bounded-memory record of a scan's ticks for its time plots; see the module docs.
pub struct ScanRecorder<'s> {
    setup: &'s ScanSetup,
    /// The scan's tick count N, for the bins.
    planned: u64,
    columns: usize,
    /// bins × series, bin-major.
    stats: Vec<Stat>,
    non_finite: [u64; SERIES],
    prev: Option<Previous>,
    runs: Vec<PhaseRun>,
    runs_overflowed: bool,
    max_runs: usize,
    /// Ticks of each phase in each bin.
    bin_phases: Vec<[u64; 4]>,
    /// The probe's largest speed on lines and between lines.
    probe_peaks: [Option<Peak>; 2],
    has_joints: bool,
    pushed: u64,
}

impl<'s> ScanRecorder<'s> {
    /// A recorder for the `ticks` ticks of a scan planned from `setup`, with
    /// [`DEFAULT_COLUMNS`](super::DEFAULT_COLUMNS) bins.
    pub fn new(setup: &'s ScanSetup, ticks: u64) -> Self {
        Self::with_columns(setup, ticks, super::DEFAULT_COLUMNS)
    }

    /// The same with `columns` bins (at least 1) and [`MAX_BANDS`] exact phase runs.
    pub fn with_columns(setup: &'s ScanSetup, ticks: u64, columns: usize) -> Self {
        Self::with_bounds(setup, ticks, columns, MAX_BANDS)
    }

    /// The same with `columns` bins and at most `max_runs` exact phase runs (for tests of the
    /// bin-majority bands).
    pub fn with_bounds(setup: &'s ScanSetup, ticks: u64, columns: usize, max_runs: usize) -> Self {
        let columns = (columns.max(1) as u64).min(ticks.max(1)) as usize;
        ScanRecorder {
            setup,
            planned: ticks,
            columns,
            stats: vec![Stat::EMPTY; columns * SERIES],
            non_finite: [0; SERIES],
            prev: None,
            runs: Vec::new(),
            runs_overflowed: false,
            max_runs,
            bin_phases: vec![[0; 4]; columns],
            probe_peaks: [None; 2],
            has_joints: false,
            pushed: 0,
        }
    }

    /// The bin of tick k: ⌊k·bins/N⌋, ticks beyond the last in the last bin.
    fn bin(&self, k: u64) -> usize {
        let n = u128::from(self.planned.max(1));
        let k = u128::from(k.min(self.planned.saturating_sub(1)));
        ((k * self.columns as u128) / n) as usize
    }

    /// The first tick of bin b: the smallest k with ⌊k·bins/N⌋ = b.
    fn bin_start(&self, b: usize) -> u64 {
        let n = u128::from(self.planned.max(1));
        (((b as u128) * n).div_ceil(self.columns as u128)) as u64
    }

    fn record(&mut self, base: usize, series: usize, k: u64, v: f64) {
        if v.is_finite() {
            self.stats[base + series].push(k, v);
        } else {
            self.non_finite[series] += 1;
        }
    }

    /// Records the next tick (in order, the first tick first).
    pub fn push(&mut self, tick: &ScanTick) {
        let setup = self.setup;
        let period = setup.limits.period_s;
        let k = tick.k;
        let bin = self.bin(k);
        let base = bin * SERIES;
        let p = &tick.position_mm;
        let position = Vector3::new(p[0], p[1], p[2]);
        let r = &tick.rotation;
        let rotation = Rotation3::from_matrix_unchecked(nalgebra::Matrix3::from_fn(|i, j| r[i][j]));
        let (base_position, base_rotation) = axes::robot_pose(
            setup.track.as_ref(),
            setup.rotary.as_ref(),
            tick.track_mm,
            tick.rotary_deg.to_radians(),
            &position,
            &rotation,
        );
        let (mut probe, mut tool_base, mut w_part, mut w_base) = (0.0, 0.0, 0.0, 0.0);
        let mut qd = [0.0; 6];
        if let Some(prev) = &self.prev {
            probe = (position - prev.position).norm() / period;
            tool_base = (base_position - prev.base_position).norm() / period;
            w_part = (so3::distance(&prev.rotation, &rotation) / period).to_degrees();
            w_base = (so3::distance(&prev.base_rotation, &base_rotation) / period).to_degrees();
            if let (Some(q0), Some(q1)) = (prev.joints, tick.joints_rad) {
                qd = std::array::from_fn(|j| ((q1[j] - q0[j]) / period).to_degrees());
            }
        }
        if self.prev.is_some() {
            let class = usize::from(tick.phase != Phase::Scan);
            Peak::take(&mut self.probe_peaks[class], k, probe);
        }
        for (i, v) in [
            probe,
            tool_base,
            w_part,
            w_base,
            tick.track_mm,
            tick.track_mm_s,
            tick.rotary_deg,
            tick.rotary_deg_s,
        ]
        .into_iter()
        .enumerate()
        {
            self.record(base, i, k, v);
        }
        if let Some(q) = tick.joints_rad {
            self.has_joints = true;
            for j in 0..6 {
                self.record(base, 8 + j, k, q[j].to_degrees());
                self.record(base, 14 + j, k, qd[j]);
            }
        }
        self.bin_phases[bin][tick.phase as usize] += 1;
        if !self.runs_overflowed {
            let full = self.runs.len() >= self.max_runs;
            match self.runs.last_mut() {
                Some(run) if run.phase == tick.phase => run.last = k,
                _ if full => {
                    self.runs_overflowed = true;
                    self.runs = Vec::new();
                }
                _ => self.runs.push(PhaseRun {
                    phase: tick.phase,
                    first: k,
                    last: k,
                }),
            }
        }
        self.prev = Some(Previous {
            position,
            rotation,
            base_position,
            base_rotation,
            joints: tick.joints_rad,
        });
        self.pushed += 1;
    }

    /// The scan it records.
    pub fn setup(&self) -> &ScanSetup {
        self.setup
    }

    /// Ticks pushed so far.
    pub fn ticks(&self) -> u64 {
        self.pushed
    }

    /// Number of bins: min(N, columns asked for).
    pub fn columns(&self) -> usize {
        self.columns
    }

    /// The controller period T, s.
    pub fn period_s(&self) -> f64 {
        self.setup.limits.period_s
    }

    /// Whether joints were pushed.
    pub fn has_joints(&self) -> bool {
        self.has_joints
    }

    /// The envelope of one series, ticks k with its values (see the module docs); `None` for
    /// a joint past 6.
    pub fn envelope(&self, series: ScanSeries) -> Option<Envelope> {
        let s = series.index()?;
        Some(envelope_of(
            (0..self.columns).map(|b| &self.stats[b * SERIES + s]),
            self.non_finite[s],
        ))
    }

    /// The probe's largest speed on scan ticks and on the other ticks (mm/s): the summary's
    /// `probe_speed_scan_mm_s` and `probe_speed_transitions_mm_s`.
    pub fn probe_peaks(&self) -> [Option<Peak>; 2] {
        self.probe_peaks
    }

    /// The phases as runs of consecutive ticks, in order, covering every tick pushed: exact
    /// up to [`MAX_BANDS`] runs (or the bound given), else one run per stretch of bins of one majority phase.
    pub fn phase_runs(&self) -> Vec<PhaseRun> {
        if !self.runs_overflowed {
            return self.runs.clone();
        }
        let mut out: Vec<PhaseRun> = Vec::new();
        for (b, counts) in self.bin_phases.iter().enumerate() {
            let Some(phase) = Phase::ALL
                .into_iter()
                .filter(|p| counts[*p as usize] > 0)
                .max_by_key(|p| counts[*p as usize])
            else {
                continue;
            };
            let first = self.bin_start(b);
            let last = self.bin_start(b + 1).saturating_sub(1).max(first);
            match out.last_mut() {
                Some(run) if run.phase == phase => run.last = last,
                _ => out.push(PhaseRun { phase, first, last }),
            }
        }
        out
    }
}
