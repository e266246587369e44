//! The streaming recorder: what the figures need from a plan of any length, in bounded memory.
//!
//! The ticks k = 0..=N are split into at most [`DEFAULT_COLUMNS`] bins of consecutive ticks
//! (one bin per tick when N + 1 ≤ columns). Each bin keeps, for every series, the first, the
//! last, the smallest and the largest value with their ticks, so a figure draws the polyline
//! through these (at most four) points per bin in tick order. With one tick per bin that is
//! every tick; with more it is the min/max envelope of each pixel column, which keeps every
//! spike (a single tick's excursion is the bin's min or max) and draws the same pixels as the
//! full polyline would at that width. Nothing is subsampled.
//!
//! Beside the series it keeps a few poses: the tool's triad every N/[`TRIADS`] ticks, the
//! rotation vector of each method at each bin's first tick (for the equivalent axes), and, per
//! rival, the poses of every method at the running maximum of its distance from the first
//! method (the tick of largest difference is only known at the end, and a stream cannot go
//! back).

mod records;
mod stat;
mod tick;

use nalgebra::{Rotation3, Vector3};

pub use records::{JointLimitsForPlot, LimitCounts, PosesAtMax, Series, Triad};
pub use stat::Envelope;
pub(crate) use stat::{envelope_of, Stat};

use crate::analysis;
use crate::orientation::Methods;
use crate::so3;

/// Bins of a recorder unless [`Recorder::with_columns`] says otherwise: about one per pixel
/// column of a 1000-pixel-wide figure, with room to spare.
pub const DEFAULT_COLUMNS: usize = 1200;

/// About how many tool triads `path.svg` draws along the path (plus the last pose).
pub const TRIADS: u64 = 30;

/// Ticks kept whole at each end of the plan (speed and path acceleration), so that the
/// ramps of a long run can be drawn tick by tick though the envelope bins hold hundreds of
/// ticks each (10⁶ ticks in 1200 columns: a ramp of 1000 ticks is barely one bin).
pub const RAMP_TICKS: u64 = 4096;

/// (k, speed v_k in mm/s, path acceleration in mm/s²) of one tick of a ramp.
pub type RampTick = (u64, f64, f64);

/// Values recorded per method: distance, eq. (28) rate ×3, angular velocity ×3, angular
/// acceleration ×3, out-of-plane component of K̂.
const PER_METHOD: usize = 11;

/// Streaming, bounded-memory record of a plan for the report; see the module docs.
///
/// Memory is O(columns × series), independent of the number of ticks; a tick costs one
/// min/max update per series (about 45 with three methods and a robot).
#[derive(Debug, Clone)]
pub struct Recorder {
    n: u64,
    period_s: f64,
    methods: Methods,
    columns: usize,
    plane_normal: Option<Vector3<f64>>,
    omega_start: Vector3<f64>,
    omega_end: Vector3<f64>,
    joint_limits: Option<JointLimitsForPlot>,
    has_joints: bool,
    series_count: usize,
    /// bins × series, bin-major.
    stats: Vec<Stat>,
    /// Rotation vector of each method at each bin's first tick, bin-major; with its tick.
    axis_ticks: Vec<Option<u64>>,
    axis_omegas: Vec<Vector3<f64>>,
    /// Tool point at each bin's first tick.
    path: Vec<Option<(u64, Vector3<f64>)>>,
    triad_step: u64,
    triads: Vec<Triad>,
    last: Option<(Triad, Vec<Vector3<f64>>)>,
    maxima: Vec<Option<PosesAtMax>>,
    non_finite: Vec<u64>,
    limit_counts: LimitCounts,
    prev_speed: Option<f64>,
    /// (k, v, a) of the first and the last [`RAMP_TICKS`] ticks.
    ramp_head: Vec<RampTick>,
    ramp_tail: Vec<RampTick>,
    /// q̇ of the previous tick, rad/s (zero before the first: the arm at rest).
    prev_qd: [f64; 6],
    ticks: u64,
}

impl Recorder {
    /// A recorder for ticks k = 0..=n of period `period_s` (s), for `methods` (distances are
    /// measured from the primary; series are numbered in [`Methods::all`] order), planned from
    /// A_0 = `start` to A_N = `end` (whose logs span the plane of the equivalent axes), with
    /// the joint limits when a robot is configured. Uses [`DEFAULT_COLUMNS`] bins.
    pub fn new(
        n: u64,
        period_s: f64,
        methods: &Methods,
        start: &Rotation3<f64>,
        end: &Rotation3<f64>,
        joint_limits: Option<JointLimitsForPlot>,
    ) -> Recorder {
        let omega_start = so3::log(start);
        let omega_end = so3::log(end);
        let mut r = Recorder {
            n,
            period_s,
            methods: methods.clone(),
            columns: 0,
            plane_normal: analysis::plane_normal(&omega_start, &omega_end),
            omega_start,
            omega_end,
            joint_limits,
            has_joints: false,
            series_count: 2 + PER_METHOD * methods.len() + 18,
            stats: Vec::new(),
            axis_ticks: Vec::new(),
            axis_omegas: Vec::new(),
            path: Vec::new(),
            triad_step: n.div_ceil(TRIADS).max(1),
            triads: Vec::new(),
            last: None,
            maxima: vec![None; methods.len()],
            non_finite: Vec::new(),
            limit_counts: LimitCounts::default(),
            prev_speed: None,
            ramp_head: Vec::new(),
            ramp_tail: Vec::new(),
            prev_qd: [0.0; 6],
            ticks: 0,
        };
        r.allocate(DEFAULT_COLUMNS);
        r
    }

    /// The same recorder with `columns` bins (at least 1) instead of [`DEFAULT_COLUMNS`];
    /// call before the first tick (it clears what was recorded).
    pub fn with_columns(mut self, columns: usize) -> Recorder {
        self.allocate(columns);
        self
    }

    fn allocate(&mut self, columns: usize) {
        let ticks = self.n.saturating_add(1);
        let bins = (columns.max(1) as u64).min(ticks) as usize;
        self.columns = bins;
        self.stats = vec![Stat::EMPTY; bins * self.series_count];
        self.axis_ticks = vec![None; bins];
        self.axis_omegas = vec![Vector3::zeros(); bins * self.methods.len()];
        self.path = vec![None; bins];
        self.triads.clear();
        self.last = None;
        self.maxima = vec![None; self.methods.len()];
        self.non_finite = vec![0; self.series_count];
        self.limit_counts = LimitCounts::default();
        self.prev_speed = None;
        self.ramp_head.clear();
        self.ramp_tail.clear();
        self.prev_qd = [0.0; 6];
        self.ticks = 0;
        self.has_joints = false;
    }

    /// The bin of tick k: ⌊k·bins/(N + 1)⌋, ticks beyond N in the last bin.
    #[inline]
    fn bin(&self, k: u64) -> usize {
        let ticks = self.n as u128 + 1;
        let k = (k.min(self.n)) as u128;
        ((k * self.columns as u128) / ticks) as usize
    }

    fn index(&self, series: Series) -> Option<usize> {
        let m = self.methods.len();
        let method = |i: usize, offset: usize| (i < m).then_some(2 + PER_METHOD * i + offset);
        match series {
            Series::Speed => Some(0),
            Series::PathAcceleration => Some(1),
            Series::Distance(i) => method(i, 0),
            Series::PaperRate(i, a) if a < 3 => method(i, 1 + a),
            Series::AngularVelocity(i, a) if a < 3 => method(i, 4 + a),
            Series::AngularAcceleration(i, a) if a < 3 => method(i, 7 + a),
            Series::OutOfPlane(i) => method(i, 10),
            Series::Joint(j) if j < 6 => Some(2 + PER_METHOD * m + j),
            Series::JointVelocity(j) if j < 6 => Some(2 + PER_METHOD * m + 6 + j),
            Series::JointAcceleration(j) if j < 6 => Some(2 + PER_METHOD * m + 12 + j),
            _ => None,
        }
    }

    /// N: the plan has ticks 0..=N.
    pub fn n(&self) -> u64 {
        self.n
    }

    /// The controller period T, s.
    pub fn period_s(&self) -> f64 {
        self.period_s
    }

    /// The methods; series i is the i-th of [`Methods::all`] (the primary's is 0).
    pub fn methods(&self) -> &Methods {
        &self.methods
    }

    /// Number of bins: min(N + 1, columns asked for).
    pub fn columns(&self) -> usize {
        self.columns
    }

    /// (k, speed mm/s, path acceleration mm/s²) of every one of the first and of the last
    /// [`RAMP_TICKS`] ticks recorded, in tick order.
    pub fn ramps(&self) -> (&[RampTick], &[RampTick]) {
        (&self.ramp_head, &self.ramp_tail)
    }

    /// Ticks pushed so far.
    pub fn ticks(&self) -> u64 {
        self.ticks
    }

    /// Whether joints were pushed.
    pub fn has_joints(&self) -> bool {
        self.has_joints
    }

    /// The joint limits given to [`Recorder::new`].
    pub fn joint_limits(&self) -> Option<&JointLimitsForPlot> {
        self.joint_limits.as_ref()
    }

    /// Ticks beyond each joint limit (all zero without limits).
    pub fn limit_counts(&self) -> &LimitCounts {
        &self.limit_counts
    }

    /// ω_0 = log A_0 and ω_N = log A_N, rad.
    pub fn end_logs(&self) -> (Vector3<f64>, Vector3<f64>) {
        (self.omega_start, self.omega_end)
    }

    /// The unit normal n of the plane of ω_0 and ω_N; `None` when they are parallel.
    pub fn plane_normal(&self) -> Option<Vector3<f64>> {
        self.plane_normal
    }

    /// The envelope of one series; `None` for a series that does not exist here (a method
    /// index past the methods, an axis past z, a joint past 6).
    pub fn envelope(&self, series: Series) -> Option<Envelope> {
        let s = self.index(series)?;
        Some(envelope_of(
            (0..self.columns).map(|b| &self.stats[b * self.series_count + s]),
            self.non_finite[s],
        ))
    }

    /// The tool triads along the path: every ⌈N/[`TRIADS`]⌉ ticks, and the last tick pushed.
    pub fn triads(&self) -> Vec<Triad> {
        let mut out = self.triads.clone();
        if let Some((last, _)) = &self.last {
            if out.last().map(|t| t.k) != Some(last.k) {
                out.push(*last);
            }
        }
        out
    }

    /// The tool point at each bin's first tick and at the last tick, mm.
    pub fn tool_path(&self) -> Vec<(u64, Vector3<f64>)> {
        let mut out: Vec<_> = self.path.iter().flatten().copied().collect();
        if let Some((last, _)) = &self.last {
            if out.last().map(|p| p.0) != Some(last.k) {
                out.push((last.k, last.position_mm));
            }
        }
        out
    }

    /// The rotation vectors ω_k of method `m` at each bin's first tick and at the last tick,
    /// rad, with their ticks.
    pub fn rotation_vectors(&self, m: usize) -> Vec<(u64, Vector3<f64>)> {
        let methods = self.methods.len();
        if m >= methods {
            return Vec::new();
        }
        let mut out: Vec<_> = self
            .axis_ticks
            .iter()
            .enumerate()
            .filter_map(|(b, k)| k.map(|k| (k, self.axis_omegas[b * methods + m])))
            .collect();
        if let Some((last, omegas)) = &self.last {
            if out.last().map(|p| p.0) != Some(last.k) {
                if let Some(w) = omegas.get(m) {
                    out.push((last.k, *w));
                }
            }
        }
        out
    }

    /// Every method's poses at the running maximum of rival `m`'s distance (m ≥ 1); `None`
    /// for the first method or before any finite distance.
    pub fn poses_at_max(&self, m: usize) -> Option<&PosesAtMax> {
        self.maxima.get(m).and_then(Option::as_ref)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::Sample;
    use crate::orientation::Method;
    use crate::orientation::PerMethod;

    fn sample() -> PerMethod<Sample> {
        PerMethod {
            primary: Sample {
                rotation: Rotation3::identity(),
                rotation_vector: Vector3::zeros(),
                paper_rate: Vector3::zeros(),
                angular_velocity: Vector3::zeros(),
                angular_acceleration: Vector3::zeros(),
            },
            rivals: Vec::new(),
        }
    }

    #[test]
    fn bins_cover_every_tick_once() {
        let id = Rotation3::identity();
        for (n, cols) in [(0u64, 5usize), (4, 5), (5, 5), (11, 5), (99_999, 1200)] {
            let r = Recorder::new(
                n,
                1e-3,
                &Methods::new(Method::LieAlgebra, []),
                &id,
                &id,
                None,
            )
            .with_columns(cols);
            assert_eq!(r.columns(), cols.min(n as usize + 1));
            let mut prev = 0;
            for k in 0..=n {
                let b = r.bin(k);
                assert!(b == prev || b == prev + 1, "bins are consecutive");
                prev = b;
            }
            assert_eq!(prev, r.columns() - 1, "the last tick lands in the last bin");
        }
    }

    #[test]
    fn envelope_is_every_tick_when_few() {
        let id = Rotation3::identity();
        let mut r = Recorder::new(
            9,
            1e-3,
            &Methods::new(Method::LieAlgebra, []),
            &id,
            &id,
            None,
        );
        for k in 0..=9 {
            r.push_tick(k, k as f64, &Vector3::zeros(), &sample(), &[], None);
        }
        let e = r.envelope(Series::Speed).expect("speed");
        let want: Vec<(u64, f64)> = (0..=9).map(|k| (k, k as f64)).collect();
        assert_eq!(e.points, want);
        let a = r.envelope(Series::PathAcceleration).expect("acceleration");
        assert_eq!(a.points[0], (0, 0.0));
        assert!((a.points[1].1 - 1000.0).abs() < 1e-9);
    }

    #[test]
    fn envelope_keeps_a_spike_and_non_finite_values_are_counted() {
        let id = Rotation3::identity();
        let n = 100_000;
        let mut r = Recorder::new(
            n,
            1e-3,
            &Methods::new(Method::LieAlgebra, []),
            &id,
            &id,
            None,
        )
        .with_columns(100);
        for k in 0..=n {
            let v = match k {
                77_777 => 1e6,
                5 => f64::NAN,
                _ => (k % 7) as f64,
            };
            r.push_tick(k, v, &Vector3::zeros(), &sample(), &[], None);
        }
        let e = r.envelope(Series::Speed).expect("speed");
        assert_eq!(e.max, 1e6);
        assert!(e.points.contains(&(77_777, 1e6)));
        assert_eq!(e.non_finite, 1);
        assert!(e.points.len() <= 400 && e.points.len() >= 100);
        assert!(e.points.windows(2).all(|w| w[0].0 < w[1].0));
    }
}
