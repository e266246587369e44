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

use nalgebra::{Rotation3, Vector3};

use crate::analysis::{self, Sample};
use crate::plan::{Methods, PerMethod};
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

/// The recorded first, last, smallest and largest value of one series over one bin (shared
/// with the scan's recorder, `scan_recorder.rs`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Stat {
    first: f64,
    first_k: u64,
    last: f64,
    last_k: u64,
    min: f64,
    min_k: u64,
    max: f64,
    max_k: u64,
}

impl Stat {
    pub(crate) const EMPTY: Stat = Stat {
        first: f64::NAN,
        first_k: 0,
        last: f64::NAN,
        last_k: 0,
        min: f64::INFINITY,
        min_k: 0,
        max: f64::NEG_INFINITY,
        max_k: 0,
    };

    #[inline]
    pub(crate) fn push(&mut self, k: u64, v: f64) {
        if self.first.is_nan() {
            self.first = v;
            self.first_k = k;
        }
        self.last = v;
        self.last_k = k;
        if v < self.min {
            self.min = v;
            self.min_k = k;
        }
        if v > self.max {
            self.max = v;
            self.max_k = k;
        }
    }

    fn is_empty(&self) -> bool {
        self.first.is_nan()
    }
}

/// The envelope of one series from its bins in order: each non-empty bin's first, smallest,
/// largest and last value in tick order (a tick given once), the whole range, and the count of
/// values that were not drawn.
pub(crate) fn envelope_of<'a>(bins: impl Iterator<Item = &'a Stat>, non_finite: u64) -> Envelope {
    let mut points = Vec::new();
    let (mut min, mut max) = (f64::INFINITY, f64::NEG_INFINITY);
    for st in bins.filter(|st| !st.is_empty()) {
        min = min.min(st.min);
        max = max.max(st.max);
        let mut bin_points = [
            (st.first_k, st.first),
            (st.min_k, st.min),
            (st.max_k, st.max),
            (st.last_k, st.last),
        ];
        bin_points.sort_by_key(|p| p.0);
        let mut prev: Option<u64> = None;
        for p in bin_points {
            if prev != Some(p.0) {
                points.push(p);
                prev = Some(p.0);
            }
        }
    }
    Envelope {
        points,
        min,
        max,
        non_finite,
    }
}

/// A series as a figure draws it: the envelope points in tick order and the range.
#[derive(Debug, Clone, PartialEq)]
pub struct Envelope {
    /// (k, value) in increasing k: every tick when each bin holds one tick, otherwise the
    /// first, smallest, largest and last value of each bin (duplicates of one tick dropped).
    pub points: Vec<(u64, f64)>,
    /// Smallest finite value of the whole series (+∞ when empty).
    pub min: f64,
    /// Largest finite value (−∞ when empty).
    pub max: f64,
    /// How many values were NaN or infinite and are not drawn.
    pub non_finite: u64,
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
    /// The tick (the first one, on ties, as [`analysis::Comparison`] has it).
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

    #[inline]
    fn record(&mut self, base: usize, series: usize, k: u64, v: f64) {
        if v.is_finite() {
            self.stats[base + series].push(k, v);
        } else {
            self.non_finite[series] += 1;
        }
    }

    /// Records tick k (in order, k = 0 first): the speed `v_mm_s` (mm/s, s_k/T; the path
    /// acceleration is its backward difference, 0 at the first tick), the tool point (mm,
    /// platform frame), the [`Sample`] of each method of [`Recorder::new`], the geodesic
    /// distance (rad, eq. 15) of each rival from the primary (in [`Methods::rivals`] order),
    /// and the joints (q in rad, q̇ in rad/s) when a robot follows the plan. Time is
    /// k·T with the period given to [`Recorder::new`].
    ///
    /// Samples or distances beyond the methods are ignored; missing ones are not drawn.
    pub fn push_tick(
        &mut self,
        k: u64,
        v_mm_s: f64,
        position_mm: &Vector3<f64>,
        samples: &PerMethod<Sample>,
        rival_distances_rad: &[f64],
        joints: Option<(&[f64; 6], &[f64; 6])>,
    ) {
        let bin = self.bin(k);
        let base = bin * self.series_count;
        let methods = self.methods.len();

        let accel = match self.prev_speed {
            Some(prev) => (v_mm_s - prev) / self.period_s,
            None => 0.0,
        };
        self.prev_speed = Some(v_mm_s);
        if k < RAMP_TICKS {
            self.ramp_head.push((k, v_mm_s, accel));
        }
        if k.saturating_add(RAMP_TICKS) > self.n && self.ramp_tail.len() < RAMP_TICKS as usize {
            self.ramp_tail.push((k, v_mm_s, accel));
        }
        self.record(base, 0, k, v_mm_s);
        self.record(base, 1, k, accel);

        let first_in_bin = self.axis_ticks[bin].is_none();
        for (i, s) in samples.all().take(methods).enumerate() {
            let b = 2 + PER_METHOD * i;
            if i > 0 {
                let d = rival_distances_rad.get(i - 1).copied().unwrap_or(f64::NAN);
                self.record(base, b, k, d);
                let better = match &self.maxima[i] {
                    None => d.is_finite(),
                    Some(m) => d > m.distance_rad,
                };
                if better {
                    let at = |r: &mut Rotation3<f64>, s: &Sample| *r = s.rotation;
                    match &mut self.maxima[i] {
                        Some(entry) => {
                            entry.distance_rad = d;
                            entry.k = k;
                            entry.position_mm = *position_mm;
                            at(&mut entry.rotations.primary, &samples.primary);
                            let rivals = entry.rotations.rivals.iter_mut();
                            rivals.zip(&samples.rivals).for_each(|(r, s)| at(r, s));
                        }
                        None => {
                            self.maxima[i] = Some(PosesAtMax {
                                distance_rad: d,
                                k,
                                position_mm: *position_mm,
                                rotations: samples.map(|s| s.rotation),
                            })
                        }
                    }
                }
            }
            for a in 0..3 {
                self.record(base, b + 1 + a, k, s.paper_rate[a]);
                self.record(base, b + 4 + a, k, s.angular_velocity[a]);
                self.record(base, b + 7 + a, k, s.angular_acceleration[a]);
            }
            let theta = s.rotation_vector.norm();
            if let Some(n) = self.plane_normal {
                if theta > 0.0 {
                    self.record(base, b + 10, k, s.rotation_vector.dot(&n) / theta);
                }
            }
            if first_in_bin {
                self.axis_omegas[bin * methods + i] = s.rotation_vector;
            }
        }

        if let Some((q, qd)) = joints {
            self.has_joints = true;
            let jb = 2 + PER_METHOD * methods;
            for j in 0..6 {
                let qdd = if self.has_joints_before(k) {
                    (qd[j] - self.prev_qd[j]) / self.period_s
                } else {
                    0.0
                };
                self.prev_qd[j] = qd[j];
                self.record(base, jb + j, k, q[j]);
                self.record(base, jb + 6 + j, k, qd[j]);
                self.record(base, jb + 12 + j, k, qdd);
                if let Some(lim) = &self.joint_limits {
                    let [lo, hi] = lim.position_rad[j];
                    if q[j] < lo || q[j] > hi {
                        self.limit_counts.position[j] += 1;
                    }
                    if qd[j].abs() > lim.velocity_rad_s[j] {
                        self.limit_counts.velocity[j] += 1;
                    }
                    if matches!(lim.acceleration_rad_s2, Some(a) if qdd.abs() > a[j]) {
                        self.limit_counts.acceleration[j] += 1;
                    }
                }
            }
        }

        let triad = Triad {
            k,
            position_mm: *position_mm,
            rotation: samples.primary.rotation,
        };
        if first_in_bin {
            self.axis_ticks[bin] = Some(k);
            self.path[bin] = Some((k, *position_mm));
        }
        if k % self.triad_step == 0 {
            self.triads.push(triad);
        }
        match &mut self.last {
            Some((t, omegas)) => {
                *t = triad;
                omegas.clear();
                omegas.extend(samples.all().take(methods).map(|s| s.rotation_vector));
            }
            None => {
                self.last = Some((
                    triad,
                    samples
                        .all()
                        .take(methods)
                        .map(|s| s.rotation_vector)
                        .collect(),
                ))
            }
        }
        self.ticks += 1;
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

    /// Whether a tick before k carried joints (q̈ is then a difference, else 0).
    fn has_joints_before(&self, k: u64) -> bool {
        k > 0 && self.ticks > 0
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
    use crate::plan::Method;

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
