//! One planning run, from a scan section, limits and end poses to the files in the output
//! folder: positions at the arc lengths of the quantised trapezoid (eqs. 19-21), the pose of
//! each method at every tick (Algorithm 1 and its rivals), the orientation analysis, and the
//! robot's joints when an arm is configured.
//!
//! The run streams: each tick is computed, analysed and written before the next, so memory does
//! not grow with the number of ticks.

use std::collections::BTreeMap;

use nalgebra::{Rotation3, Vector3};

use crate::analysis::{self, Comparison, Sample, Track};
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};

use crate::io::csv::{
    JointsRecord, Record, RowWriter, TrajectoryRecord, JOINTS_HEADER, TRAJECTORY_HEADER,
};
use crate::io::output::{OutputDir, OutputError, PendingFile};
use crate::io::summary::{FitSummary, PoseSummary, RequestedLimits, Summary};
use crate::path::Section;
use crate::plan::{Interpolator, Method};
use crate::profile::{Limits, Profile};
use crate::report::{self, JointLimitsForPlot, Recorder, ReportInput};
use crate::robot::{LimitKind, Robot, RobotChecks, Violation};
use crate::{so3, Error};

/// Why a plan that was computed cannot be used on the machine.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// A joint limit is exceeded and auto_slow is off (or slowing cannot help).
    #[error("joint {joint} exceeds its {kind} limit first at tick {tick} (t = {t_s:.3} s): {value:.4} {unit} against {limit:.4} {unit}, over by {excess:.4} {unit}; {advice}",
        joint = .violation.joint, kind = kind_name(.violation.kind), tick = .violation.tick, t_s = .violation.t_s,
        value = .violation.value, limit = .violation.limit, excess = .violation.excess, unit = .violation.unit)]
    JointLimit {
        violation: Violation,
        advice: String,
    },
    /// A writer thread stopped early (its own I/O error is reported instead).
    #[error("an output writer stopped before the plan was complete")]
    WriterStopped,
    /// auto_slow found no speed that keeps every limit.
    #[error("auto_slow found no speed within 32 rounds that keeps every joint limit (last scale {scale:.3e})")]
    AutoSlowFailed { scale: f64 },
}

fn kind_name(kind: LimitKind) -> &'static str {
    match kind {
        LimitKind::Position => "position",
        LimitKind::Velocity => "velocity",
        LimitKind::Acceleration => "acceleration",
    }
}

fn limit_error(violation: &Violation, speed_scale: f64, auto_slow: bool) -> PlanError {
    let advice = match violation.kind {
        LimitKind::Position => "slowing down cannot help: move the base or the path".to_string(),
        _ if auto_slow => "auto_slow could not remove it".to_string(),
        _ => format!(
            "scaling the speed by {speed_scale:.6} (acceleration by {:.6}) keeps every joint within its limits; set robot.auto_slow = true to replan so",
            speed_scale * speed_scale
        ),
    };
    PlanError::JointLimit {
        violation: *violation,
        advice,
    }
}

/// How the trajectory files are named.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Naming {
    /// `trajectory.csv` for the plan's method, `trajectory-<rival>.csv` for each rival
    /// (`lieplan plan`).
    Plan,
    /// `trajectory-<method>.csv` for every method (`lieplan demo`).
    EveryMethod,
}

impl Naming {
    fn file(self, method: Method, primary: bool) -> String {
        match (self, primary) {
            (Naming::Plan, true) => "trajectory.csv".to_string(),
            _ => format!("trajectory-{}.csv", method.name()),
        }
    }
}

/// Everything a run needs.
pub struct Request<'a> {
    /// The scanned section of the curve.
    pub section: &'a Section,
    /// The fit it came from, for the summary.
    pub fit: Option<FitSummary>,
    /// The limits asked for.
    pub limits: Limits,
    /// A_0 and A_N.
    pub start: Rotation3<f64>,
    pub end: Rotation3<f64>,
    /// The plan's method (whose poses the robot follows).
    pub method: Method,
    /// Rivals planned on the same ticks and compared with it.
    pub rivals: Vec<Method>,
    /// The arm, when configured.
    pub robot: Option<&'a Robot>,
    /// Replan slower when a joint limit would be exceeded.
    pub auto_slow: bool,
    /// Record every tick for the report (figures and `report.html`).
    pub report: bool,
    /// Format and write each output file on a thread of its own (true, the default: one plan
    /// uses every core, formatting being most of its time), or everything on the calling
    /// thread (false: for callers that plan several lines in parallel, one per core, where
    /// writer threads would only compete with the other lines).
    pub writer_threads: bool,
}

/// What a run produced.
pub struct Outcome {
    /// The summary written as `summary.json`.
    pub summary: Summary,
    /// The profile actually planned.
    pub profile: Profile,
    /// Every tick, binned for the report (when the request asked for it).
    pub recorder: Option<Recorder>,
    /// The files written, relative to the output folder.
    pub files: Vec<String>,
}

/// Rows per batch handed to a writer thread: large enough that the channel costs nothing
/// per row, small enough that the batches in flight stay around a megabyte.
const BATCH: usize = 1024;

/// One output file's side of the planning loop: rows are batched and either sent to the thread
/// that formats and writes that file, so float formatting (most of a plan's time) runs on
/// the other cores while the loop plans the next ticks, or formatted and written in place.
struct Lane<'f> {
    sink: Sink<'f>,
    batch: Vec<Record>,
}

enum Sink<'f> {
    /// To the file's writer thread ([`drain`]).
    Thread(SyncSender<Vec<Record>>),
    /// On the planning thread; the first write error is kept for [`Lane::finish`].
    Inline {
        file: &'f mut PendingFile,
        row: RowWriter,
        error: Option<OutputError>,
    },
}

impl Lane<'_> {
    /// Queues a row; false when the file cannot take more (the writer thread has stopped, its
    /// error comes from join; or an inline write failed, its error comes from `finish`).
    #[inline]
    fn push(&mut self, record: Record) -> bool {
        self.batch.push(record);
        if self.batch.len() == BATCH {
            return self.flush();
        }
        true
    }

    fn flush(&mut self) -> bool {
        match &mut self.sink {
            Sink::Thread(tx) => {
                let full = std::mem::replace(&mut self.batch, Vec::with_capacity(BATCH));
                tx.send(full).is_ok()
            }
            Sink::Inline { file, row, error } => {
                if error.is_some() {
                    return false;
                }
                row.clear();
                for r in &self.batch {
                    row.record(r);
                }
                self.batch.clear();
                match file.write_all(row.as_bytes()) {
                    Ok(()) => true,
                    Err(e) => {
                        *error = Some(e);
                        false
                    }
                }
            }
        }
    }

    /// Hands over the last rows; an inline lane's write error, if any.
    fn finish(mut self) -> Result<(), OutputError> {
        if !self.batch.is_empty() {
            self.flush();
        }
        match self.sink {
            Sink::Inline { error: Some(e), .. } => Err(e),
            _ => Ok(()),
        }
    }
}

/// The writer thread of one file: formats every batch into one buffer and writes it.
fn drain(rx: Receiver<Vec<Record>>, file: &mut PendingFile) -> Result<(), OutputError> {
    let mut row = RowWriter::new();
    for batch in rx {
        row.clear();
        for r in &batch {
            row.record(r);
        }
        file.write_all(row.as_bytes())?;
    }
    Ok(())
}

struct Lanes<'f> {
    trajectories: Vec<Lane<'f>>,
    joints: Option<Lane<'f>>,
}

impl<'f> Lanes<'f> {
    /// The first `trajectories` lanes are the trajectories', the next (if any) the joints'.
    fn new(mut lanes: impl Iterator<Item = Lane<'f>>, trajectories: usize) -> Self {
        Lanes {
            trajectories: lanes.by_ref().take(trajectories).collect(),
            joints: lanes.next(),
        }
    }
}

struct Pass {
    tracks: Vec<Track>,
    comparisons: Vec<Comparison>,
    robot: Option<RobotChecks>,
    /// max_k |K̂_k · n| of the poses recomputed by forward kinematics from the joints (the
    /// paper's Fig. 16 experiment, in simulation); `None` without a robot or a plane.
    fk_coplanarity: Option<f64>,
}

/// Streams every tick of one profile: positions, poses, analysis, and the rows when `writers`
/// is given. Without writers it is the dry run that auto_slow uses to check the robot.
fn pass(
    request: &Request<'_>,
    profile: &Profile,
    interpolators: &[Interpolator],
    mut lanes: Option<&mut Lanes>,
    mut recorder: Option<&mut Recorder>,
) -> Result<Pass, Error> {
    let period = profile.period_s;
    let mut tracks: Vec<Track> = interpolators
        .iter()
        .map(|i| Track::new(i.method(), period, &request.start, &request.end))
        .collect();
    let mut comparisons = vec![Comparison::new(); interpolators.len()];
    let mut follower = request.robot.map(|r| r.follower(period)).transpose()?;
    let mut cursor = request.section.cursor();
    let normal = analysis::plane_normal(&so3::log(&request.start), &so3::log(&request.end));
    let mut fk_coplanarity: Option<f64> = None;
    let mut samples: Vec<Sample> = Vec::with_capacity(interpolators.len());
    let mut distances = vec![0.0; interpolators.len()];
    for k in 0..=profile.n() {
        let t_s = k as f64 * period;
        let s_mm = profile.distance_mm(k);
        let placed = cursor.at(s_mm)?;
        let l = profile.fraction(k);
        let v_mm_s = profile.speed_mm_s(k);
        let mut primary = Rotation3::identity();
        samples.clear();
        for (i, interp) in interpolators.iter().enumerate() {
            let rotation = interp.pose(l);
            let sample = tracks[i].push(rotation);
            samples.push(sample);
            if i == 0 {
                primary = rotation;
            } else {
                distances[i] = comparisons[i].push(k, &primary, &rotation);
            }
            if let Some(lanes) = lanes.as_deref_mut() {
                let sent = lanes.trajectories[i].push(Record::Trajectory(TrajectoryRecord {
                    k,
                    t_s,
                    s_mm,
                    v_mm_s,
                    l,
                    position_mm: placed.position,
                    rotation,
                    rotation_vector: sample.rotation_vector,
                    angular_velocity: sample.angular_velocity,
                }));
                if !sent {
                    return Err(PlanError::WriterStopped.into());
                }
            }
        }
        let mut joint_sample = None;
        if let Some(f) = follower.as_mut() {
            let joints = f.step(k, t_s, &placed.position, &primary)?;
            joint_sample = Some(joints);
            if let (Some(n), Some(robot)) = (normal, request.robot) {
                let (_, fk_rotation) = robot.forward_tool(&joints.q)?;
                let w = so3::log(&fk_rotation);
                let theta = w.norm();
                if theta > 0.0 {
                    let r = (w.dot(&n) / theta).abs();
                    fk_coplanarity = Some(fk_coplanarity.map_or(r, |m: f64| m.max(r)));
                }
            }
            if let Some(lane) = lanes.as_deref_mut().and_then(|l| l.joints.as_mut()) {
                let record = Record::Joints(JointsRecord {
                    k,
                    t_s,
                    q: joints.q,
                    qd: joints.qd,
                    qdd: joints.qdd,
                });
                if !lane.push(record) {
                    return Err(PlanError::WriterStopped.into());
                }
            }
        }
        if let Some(r) = recorder.as_deref_mut() {
            r.push_tick(
                k,
                v_mm_s,
                &placed.position,
                &samples,
                &distances,
                joint_sample.as_ref().map(|j| (&j.q, &j.qd)),
            );
        }
    }
    Ok(Pass {
        tracks,
        comparisons,
        robot: follower.map(|f| f.finish()),
        fk_coplanarity,
    })
}

fn scaled(limits: &Limits, scale: f64) -> Limits {
    Limits {
        period_s: limits.period_s,
        max_velocity_mm_s: limits.max_velocity_mm_s * scale,
        max_acceleration_mm_s2: limits.max_acceleration_mm_s2 * scale * scale,
    }
}

/// The speed scale at which the robot keeps every joint limit, found by dry runs; `None` when
/// there is no robot or it is within limits at full speed. Each round scales by the factor the
/// robot reports (joint speed ∝ path speed, acceleration ∝ its square); quantisation of the
/// profile may leave a last violation of a fraction of a tick, which the next round removes.
fn find_speed_scale(request: &Request<'_>, interpolators: &[Interpolator]) -> Result<f64, Error> {
    let mut scale = 1.0;
    for _round in 0..32 {
        let profile = Profile::new(request.section.length_mm, &scaled(&request.limits, scale))?;
        let Some(checks) = pass(request, &profile, &interpolators[..1], None, None)?.robot else {
            return Ok(1.0); // no robot: nothing to slow for
        };
        match &checks.first_violation {
            None => return Ok(scale),
            Some(v) if v.kind == LimitKind::Position => {
                return Err(limit_error(v, checks.speed_scale, true).into())
            }
            Some(_) => {
                // a little below the reported factor, so that the rounding of the ticks cannot
                // leave the last violation in place forever
                scale *= (checks.speed_scale * (1.0 - 1e-6)).min(1.0 - 1e-6);
            }
        }
    }
    Err(PlanError::AutoSlowFailed { scale }.into())
}

/// Plans, analyses and writes one section into `out` (not committed: the caller commits when
/// everything else of the run has succeeded too).
pub fn run(request: &Request<'_>, out: &mut OutputDir, naming: Naming) -> Result<Outcome, Error> {
    let methods: Vec<Method> = std::iter::once(request.method)
        .chain(
            request
                .rivals
                .iter()
                .copied()
                .filter(|m| *m != request.method),
        )
        .collect();
    let interpolators: Vec<Interpolator> = methods
        .iter()
        .map(|m| m.interpolator(&request.start, &request.end))
        .collect();
    let mut warnings = Vec::new();
    if let Some(w) = round_off_warning(request.section) {
        warnings.push(w);
    }
    let speed_scale = match request.robot {
        Some(_) if request.auto_slow => {
            let s = find_speed_scale(request, &interpolators)?;
            if s < 1.0 {
                warnings.push(format!(
                    "auto_slow: speed limit scaled by {s:.6} (acceleration by {:.6}) so that every joint stays within its limits",
                    s * s
                ));
            }
            s
        }
        _ => 1.0,
    };
    let limits = scaled(&request.limits, speed_scale);
    let profile = Profile::new(request.section.length_mm, &limits)?;

    let mut files = Vec::with_capacity(methods.len() + 1);
    for (i, m) in methods.iter().enumerate() {
        let mut f = out.create(&naming.file(*m, i == 0))?;
        f.write_all(TRAJECTORY_HEADER.as_bytes())?;
        files.push(f);
    }
    if request.robot.is_some() {
        let mut f = out.create("joints.csv")?;
        f.write_all(JOINTS_HEADER.as_bytes())?;
        files.push(f);
    }
    let n_trajectories = methods.len();
    let mut recorder = request.report.then(|| {
        Recorder::new(
            profile.n(),
            profile.period_s,
            &methods,
            &request.start,
            &request.end,
            request.robot.map(|r| JointLimitsForPlot {
                position_rad: *r.joint_limits_rad(),
                velocity_rad_s: *r.max_joint_velocity_rad_s(),
            }),
        )
    });
    // the planning loop, writing into the lanes of either mode
    let mut plan_into = |lanes: &mut Lanes<'_>| {
        pass(
            request,
            &profile,
            &interpolators,
            Some(lanes),
            recorder.as_mut(),
        )
    };
    let result = if request.writer_threads {
        std::thread::scope(|scope| -> Result<Pass, Error> {
            let mut senders = Vec::with_capacity(files.len());
            let mut handles = Vec::with_capacity(files.len());
            for file in files.iter_mut() {
                let (tx, rx) = sync_channel::<Vec<Record>>(4);
                senders.push(tx);
                handles.push(scope.spawn(move || drain(rx, file)));
            }
            let mut lanes = Lanes::new(
                senders.into_iter().map(|tx| Lane {
                    sink: Sink::Thread(tx),
                    batch: Vec::with_capacity(BATCH),
                }),
                n_trajectories,
            );
            let planned = plan_into(&mut lanes);
            // close every lane (flushing its last batch), then collect the writers' results:
            // a writer's I/O error explains a planning loop stopped by WriterStopped
            for lane in lanes.trajectories.into_iter().chain(lanes.joints) {
                let _ = lane.finish();
            }
            let mut written: Result<(), Error> = Ok(());
            for h in handles {
                match h.join() {
                    Ok(Ok(())) => {}
                    Ok(Err(e)) => written = written.and(Err(e.into())),
                    Err(panic) => std::panic::resume_unwind(panic),
                }
            }
            written?;
            planned
        })?
    } else {
        let mut lanes = Lanes::new(
            files.iter_mut().map(|file| Lane {
                sink: Sink::Inline {
                    file,
                    row: RowWriter::new(),
                    error: None,
                },
                batch: Vec::with_capacity(BATCH),
            }),
            n_trajectories,
        );
        let planned = plan_into(&mut lanes);
        // as above: a write error explains a loop stopped by WriterStopped
        let mut written: Result<(), Error> = Ok(());
        for lane in lanes.trajectories.into_iter().chain(lanes.joints) {
            if let Err(e) = lane.finish() {
                written = written.and(Err(e.into()));
            }
        }
        written?;
        planned?
    };
    for f in files {
        out.close(f)?;
    }

    let geodesic_distance_rad = so3::distance(&request.start, &request.end);
    let analysis: Vec<_> = result
        .tracks
        .iter()
        .map(|t| t.finish(geodesic_distance_rad))
        .collect();
    warnings.extend(analysis::warnings(&request.start, &request.end, &analysis));
    let robot_json = match (request.robot, &result.robot) {
        (Some(robot), Some(checks)) => {
            if let Some(v) = &checks.first_violation {
                return Err(limit_error(v, checks.speed_scale, request.auto_slow).into());
            }
            if checks.singular_ticks > 0 {
                warnings.push(format!(
                    "{} ticks pass within {} deg of a wrist singularity (smallest |q5| {:.3} deg): J4 and J6 swing there",
                    checks.singular_ticks,
                    checks.singularity_threshold_deg,
                    checks.min_abs_q5_deg.unwrap_or(f64::NAN)
                ));
            }
            if checks.branch_changes > 0 {
                warnings.push(format!(
                    "the arm changes configuration {} times (first at tick {})",
                    checks.branch_changes,
                    checks.first_branch_change_tick.unwrap_or(0)
                ));
            }
            let mut json = robot.summary_json(checks);
            if let serde_json::Value::Object(map) = &mut json {
                map.insert(
                    "fk_coplanarity_residual".to_string(),
                    serde_json::json!(result.fk_coplanarity),
                );
            }
            Some(json)
        }
        _ => None,
    };
    let rotation_travelled_rad: BTreeMap<String, f64> = analysis
        .iter()
        .map(|a| (a.method.to_string(), a.rotation_travelled_rad))
        .collect();
    let comparison: BTreeMap<String, Comparison> = methods
        .iter()
        .zip(&result.comparisons)
        .skip(1)
        .map(|(m, c)| (m.name().to_string(), *c))
        .collect();
    let summary = Summary {
        n: profile.n(),
        n_accel: profile.n_accel,
        n_cruise: profile.n_cruise,
        period_s: profile.period_s,
        length_mm: profile.length_mm,
        duration_s: profile.duration_s(),
        velocity_mm_s: profile.velocity_mm_s,
        acceleration_mm_s2: profile.acceleration_mm_s2,
        requested: RequestedLimits {
            period_s: request.limits.period_s,
            max_velocity_mm_s: request.limits.max_velocity_mm_s,
            max_acceleration_mm_s2: request.limits.max_acceleration_mm_s2,
            speed_scale,
        },
        method: request.method.name().to_string(),
        methods_planned: methods.iter().map(|m| m.name().to_string()).collect(),
        start: PoseSummary::of(&request.start),
        end: PoseSummary::of(&request.end),
        geodesic_distance_rad,
        coplanarity_residual: analysis[0].coplanarity_residual,
        rotation_travelled_rad,
        comparison,
        analysis,
        fit: request.fit.clone(),
        robot: robot_json,
        warnings,
    };
    let json =
        serde_json::to_vec_pretty(&summary).map_err(|e| crate::io::output::OutputError::Io {
            path: out.dir().join("summary.json"),
            source: e.into(),
        })?;
    out.write("summary.json", &json)?;
    let mut files: Vec<String> = methods
        .iter()
        .enumerate()
        .map(|(i, m)| naming.file(*m, i == 0))
        .collect();
    if request.robot.is_some() {
        files.push("joints.csv".to_string());
    }
    files.push("summary.json".to_string());
    Ok(Outcome {
        summary,
        profile,
        recorder,
        files,
    })
}

/// X_0 and X_N of a section, mm.
pub fn section_ends(section: &Section) -> (Vector3<f64>, Vector3<f64>) {
    (
        section.curve.point(section.u_start),
        section.curve.point(section.u_end),
    )
}

/// A config turned into what a run needs: the points read and fitted, the poses checked, the
/// robot built. Paths in the config are relative to `base_dir` (the config file's folder).
pub struct Prepared {
    pub section: Section,
    pub fit: Option<FitSummary>,
    pub limits: Limits,
    pub start: Rotation3<f64>,
    pub end: Rotation3<f64>,
    pub method: Method,
    pub rivals: Vec<Method>,
    pub robot: Option<Robot>,
    pub auto_slow: bool,
    /// The measured points the curve was fitted to (empty for a line), for the report.
    pub points: Vec<Vector3<f64>>,
}

impl Prepared {
    /// Checks and prepares `config`. `points` replaces reading `path.points` (the demo's
    /// built-in laser points); `file` names the config in errors.
    pub fn new(
        config: &crate::io::config::Config,
        file: &std::path::Path,
        points: Option<Vec<Vector3<f64>>>,
    ) -> Result<Prepared, Error> {
        use crate::io::config::{AxisConfig, KeyErrors};
        use crate::path;
        let errors = KeyErrors { file };
        let limits = config.motion.limits(&errors)?;
        let start = config
            .orientation
            .start
            .rotation("orientation.start", &errors)?;
        let end = config
            .orientation
            .end
            .rotation("orientation.end", &errors)?;
        let (method, rivals) = config.orientation.methods(&errors)?;
        let pc = &config.path;
        let vec3 = |key: &str, v: &[f64; 3]| -> Result<Vector3<f64>, Error> {
            if v.iter().all(|x| x.is_finite()) {
                Ok(Vector3::from(*v))
            } else {
                Err(errors
                    .at(key, format!("values must be finite, got {v:?}"))
                    .into())
            }
        };
        let start_mm = pc
            .start_mm
            .as_ref()
            .map(|v| vec3("path.start_mm", v))
            .transpose()?;
        let end_mm = pc
            .end_mm
            .as_ref()
            .map(|v| vec3("path.end_mm", v))
            .transpose()?;
        let path_err =
            |key: &str, e: path::PathError| -> Error { errors.at(key, e.to_string()).into() };
        if let Some(degree) = pc.degree {
            if !(1..=5).contains(&degree) {
                return Err(errors
                    .at("path.degree", format!("must be 1 to 5, got {degree}"))
                    .into());
            }
        }
        let (curve, measured, first) = match (&pc.line, &pc.points, points) {
            (Some(_), Some(_), _) | (Some(_), None, Some(_)) => {
                return Err(errors
                    .at("path", "give either points or line, not both")
                    .into())
            }
            (Some(line), None, None) => {
                for key in ["fit", "degree", "axis"] {
                    let given = match key {
                        "fit" => pc.fit.is_some(),
                        "degree" => pc.degree.is_some(),
                        _ => pc.axis.is_some(),
                    };
                    if given {
                        return Err(errors
                            .at(
                                format!("path.{key}"),
                                "applies to point files, not to a line",
                            )
                            .into());
                    }
                }
                let from = vec3("path.line.from_mm", &line.from_mm)?;
                let to = vec3("path.line.to_mm", &line.to_mm)?;
                (
                    path::line(from, to).map_err(|e| path_err("path.line", e))?,
                    Vec::new(),
                    Some(from),
                )
            }
            (_, points_file, given) => {
                let pts = match (given, points_file) {
                    (Some(p), _) => p,
                    (None, Some(name)) => {
                        let base = file.parent().unwrap_or(std::path::Path::new("."));
                        let set = crate::io::points::read_points(&base.join(name))?;
                        // refuse too few distinct points here, where the file and its lines
                        // are known, rather than later in the fit
                        let (needed, what) = match pc.fit.as_deref() {
                            None | Some("polynomial") => {
                                let d = pc.degree.unwrap_or(2);
                                (d as usize + 1, format!("a degree-{d} polynomial"))
                            }
                            Some(other) => (2, format!("a {other}")),
                        };
                        set.require_distinct(needed, &what)?;
                        set.points
                    }
                    (None, None) => {
                        return Err(errors
                            .at(
                                "path",
                                "give points = \"file\" or line = { from_mm, to_mm }",
                            )
                            .into())
                    }
                };
                let fit = pc.fit.as_deref().unwrap_or("polynomial");
                let curve = match fit {
                    "polynomial" => {
                        let degree = pc.degree.unwrap_or(2);
                        let axis = match &pc.axis {
                            None => None,
                            Some(AxisConfig::Vector(v)) => Some(vec3("path.axis", v)?),
                            Some(AxisConfig::Name(n)) => Some(match n.as_str() {
                                "x" => Vector3::x(),
                                "y" => Vector3::y(),
                                "z" => Vector3::z(),
                                other => {
                                    return Err(errors
                                        .at("path.axis", format!("must be \"x\", \"y\", \"z\" or [x, y, z], got \"{other}\""))
                                        .into())
                                }
                            }),
                        };
                        path::fit_polynomial(&pts, degree, axis)
                    }
                    "spline" | "polyline" => {
                        for (key, given) in [("degree", pc.degree.is_some()), ("axis", pc.axis.is_some())] {
                            if given {
                                return Err(errors
                                    .at(format!("path.{key}"), format!("applies to fit = \"polynomial\" only, not \"{fit}\""))
                                    .into());
                            }
                        }
                        if fit == "spline" {
                            path::fit_spline(&pts)
                        } else {
                            path::polyline(&pts)
                        }
                    }
                    other => {
                        return Err(errors
                            .at("path.fit", format!("unknown fit \"{other}\" (known: polynomial, spline, polyline)"))
                            .into())
                    }
                }
                .map_err(|e| match &pc.points {
                    Some(name) if !name.is_empty() => path_err(&format!("path.points (\"{name}\")"), e),
                    _ => path_err("path.points", e),
                })?;
                let first = pts.first().copied();
                (curve, pts, first)
            }
        };
        let report = curve.fit_report();
        let (u0, u1) = curve.domain();
        let curve_length_mm = curve.arc_length(u0, u1).abs();
        let section =
            Section::new(curve, start_mm, end_mm, first).map_err(|e| path_err("path", e))?;
        let (x0, xn) = section_ends(&section);
        let fit = Some(FitSummary {
            kind: report.kind.to_string(),
            degree: report.degree,
            rms_mm: report.rms_mm,
            max_mm: report.max_mm,
            points: report.points,
            curve_length_mm,
            length_mm: section.length_mm,
            start_mm: [x0.x, x0.y, x0.z],
            end_mm: [xn.x, xn.y, xn.z],
        });
        let (robot, auto_slow) = match &config.robot {
            Some(rc) => {
                let robot =
                    Robot::from_config(rc).map_err(|e| errors.at("robot", e.to_string()))?;
                let auto_slow = robot.auto_slow();
                (Some(robot), auto_slow)
            }
            None => (None, false),
        };
        Ok(Prepared {
            section,
            fit,
            limits,
            start,
            end,
            method,
            rivals,
            robot,
            auto_slow,
            points: measured,
        })
    }

    /// The run request for this plan.
    pub fn request(&self) -> Request<'_> {
        Request {
            section: &self.section,
            fit: self.fit.clone(),
            limits: self.limits,
            start: self.start,
            end: self.end,
            method: self.method,
            rivals: self.rivals.clone(),
            robot: self.robot.as_ref(),
            auto_slow: self.auto_slow,
            report: true,
            writer_threads: true,
        }
    }
}

/// A warning when a polynomial fit's terms cancel so much that its arc length is known only
/// to more than [`crate::path::ARC_SLACK_MM`] (the placement's own accuracy): the fit then
/// swings far from its points between them, and a lower degree is almost always what was
/// meant (docs/hardening.md, finding 8).
pub fn round_off_warning(section: &Section) -> Option<String> {
    let crate::path::Curve::Polynomial(p) = &section.curve else {
        return None;
    };
    let e = p.arc_round_off_mm(section.u_start, section.u_end);
    (e > crate::path::ARC_SLACK_MM).then(|| {
        format!(
            "the degree-{} fit's terms cancel: its arc length is exact only to about {e:.1e} mm (not {:.0e} mm), and the curve may swing far from the points between them; a lower degree is likely meant",
            p.degree(),
            crate::path::ARC_SLACK_MM
        )
    })
}

/// Samples of the fitted curve over its whole domain, mm, for the report's path figure.
pub fn curve_samples(section: &Section, count: usize) -> Vec<Vector3<f64>> {
    let (u0, u1) = section.curve.domain();
    let count = count.max(2);
    (0..count)
        .map(|i| {
            section
                .curve
                .point(u0 + (u1 - u0) * i as f64 / (count - 1) as f64)
        })
        .collect()
}

/// Draws the report of an outcome into `out` (not committed) and returns the files written.
pub fn write_report(
    out: &mut OutputDir,
    prepared: &Prepared,
    outcome: &Outcome,
    paper_table: Option<&[crate::demo::PaperRow]>,
    title: &str,
) -> Result<Vec<String>, Error> {
    let Some(recorder) = outcome.recorder.as_ref() else {
        return Ok(Vec::new());
    };
    let input = ReportInput {
        summary: &outcome.summary,
        recorder,
        points: &prepared.points,
        curve_samples: curve_samples(&prepared.section, 2000),
        paper_table,
        files: outcome.files.clone(),
        title: title.to_string(),
    };
    Ok(report::write_report(out, &input)?)
}
