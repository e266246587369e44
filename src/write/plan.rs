//! Writing a plan: its tables (CSV or Parquet, [`OutputFormat`](crate::OutputFormat)) filled
//! from the ticks, each on a thread of its own or on the calling thread, `summary.json`, and
//! the report drawn from the same ticks. [`Plan::write`] writes a plan already made;
//! [`Plan::new_and_write`] plans and writes in one pass.

use std::path::{Path, PathBuf};
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};

use crate::analysis::Track;
use crate::io::csv::Record;
use crate::io::output::{OutputDir, OutputError};
use crate::io::parquet::TableKind;
use crate::io::sink::Table;
use crate::io::summary::Summary;
use crate::orientation::{Method, PerMethod};
use crate::planner::{
    curve_samples, Core, Measure, Plan, PlanConfig, PlanError, PlanSetup, Stepper,
};
use crate::report::view3d::PlanView;
use crate::report::{self, JointLimitsForPlot, Recorder, ReportInput};
use crate::robot::RobotChecks;
use crate::scan::caps;
use crate::so3;
use crate::tick::columns;

use super::{WriteError, WriteOptions};

impl Plan {
    /// [`Plan::new`] and [`Plan::write`] in one pass over the ticks (what `lieplan plan`
    /// does): the summary is measured while the files are written, so the plan costs the time
    /// of one pass, not two. The folder is committed only when every check has passed and
    /// every file is complete.
    ///
    /// # Errors
    /// As [`Plan::new`] ([`WriteError::Plan`]) and [`Plan::write`]; the folder is then left as
    /// it was.
    pub fn new_and_write(
        config: &PlanConfig,
        dir: impl AsRef<Path>,
        options: &WriteOptions,
    ) -> Result<Plan, WriteError> {
        let mut out = OutputDir::new(dir.as_ref())?;
        let (plan, _) = Plan::from_setup_into(
            PlanSetup::new(config)?,
            config.source.clone(),
            &mut out,
            options,
        )?;
        out.commit()?;
        Ok(plan)
    }

    /// [`Plan::new_and_write`] on a setup already prepared, into `out` without committing it;
    /// also returns the names of the files written.
    #[doc(hidden)]
    pub fn from_setup_into(
        setup: PlanSetup,
        source: PathBuf,
        out: &mut OutputDir,
        options: &WriteOptions,
    ) -> Result<(Plan, Vec<String>), WriteError> {
        // at full speed first, before robot.auto_slow's passes over the ticks (slowing only
        // adds ticks); then each slowed profile before its dry run (Core::new_within); then
        // again with the plan's own count, in write_plan
        if let Ok(full) = crate::profile::Profile::new(setup.section.length_mm, &setup.limits) {
            check_size(&setup, full.n(), options)?;
        }
        let budget = SizeBudget::of(&setup, options)?;
        let core = Core::new_within(setup, source, budget.max_ticks()).map_err(|e| match e {
            PlanError::OverTickBudget { ticks, .. } => budget.refuse(
                ticks,
                crate::planner::AUTO_SLOW_KEYS.to_string(),
                &format!(
                    "{}, at least that much (refused before the slowed passes over its ticks)",
                    crate::planner::SLOWED
                ),
            ),
            e => e.into(),
        })?;
        let (names, summary) = write_plan(&core, None, out, options)?;
        Ok((Plan { core, summary }, names))
    }

    /// Writes the plan's files into the folder `dir`, atomically: every file is written under
    /// a temporary name and the folder changes only when all of them are complete. Returns
    /// the paths written.
    ///
    /// # Errors
    /// The folder cannot be used or a file cannot be written ([`WriteError::Output`]; the
    /// folder is then left as it was), or the report cannot be drawn ([`WriteError::Report`]).
    pub fn write(
        &self,
        dir: impl AsRef<Path>,
        options: &WriteOptions,
    ) -> Result<Vec<PathBuf>, WriteError> {
        super::committed(dir.as_ref(), |out| self.write_into(out, options))
    }

    /// Writes the plan's files into `out` without committing it, for a caller that adds files
    /// of its own; returns their names relative to the folder.
    #[doc(hidden)]
    pub fn write_into(
        &self,
        out: &mut OutputDir,
        options: &WriteOptions,
    ) -> Result<Vec<String>, WriteError> {
        Ok(write_plan(&self.core, Some(&self.summary), out, options)?.0)
    }
}

/// Rows per batch handed to a writer thread: large enough that the channel costs nothing
/// per row, small enough that the batches in flight stay around a megabyte.
const BATCH: usize = 1024;

/// One output file's side of the planning loop: rows are batched and either sent to the thread
/// that formats and writes that file, so float formatting (most of a plan's time) runs on
/// the other cores while the loop plans the next ticks, or formatted and written in place.
/// The file is a [`Table`]: the same batches feed a CSV or a Parquet file.
struct Lane<'f> {
    sink: Sink<'f>,
    batch: Vec<Record>,
}

enum Sink<'f> {
    /// To the file's writer thread ([`drain`]).
    Thread(SyncSender<Vec<Record>>),
    /// On the planning thread; the first write error is kept for [`Lane::finish`].
    Inline {
        table: &'f mut Table,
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
            Sink::Inline { table, error } => {
                if error.is_some() {
                    return false;
                }
                let written = table.records(&self.batch);
                self.batch.clear();
                match written {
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

/// The writer thread of one file: writes every batch into its table.
fn drain(rx: Receiver<Vec<Record>>, table: &mut Table) -> Result<(), OutputError> {
    for batch in rx {
        table.records(&batch)?;
    }
    Ok(())
}

struct Lanes<'f> {
    trajectories: PerMethod<Lane<'f>>,
    joints: Option<Lane<'f>>,
}

impl<'f> Lanes<'f> {
    /// The lanes in the order of the files: the primary's trajectory, the `rivals`'
    /// trajectories, then (if any) the joints'.
    fn new(mut lanes: impl Iterator<Item = Lane<'f>>, rivals: usize) -> Self {
        let primary = lanes.next().expect("a plan writes its method's trajectory");
        Lanes {
            trajectories: PerMethod {
                primary,
                rivals: lanes.by_ref().take(rivals).collect(),
            },
            joints: lanes.next(),
        }
    }
}

/// Writes every file of a plan into `out` (not committed) and returns their names relative to
/// the folder (the trajectories, `joints.csv` or `.parquet`, `summary.json`, then the report's
/// files) and the summary: `known`, or measured in the same pass when `None` (and then a joint
/// limit refuses the plan after the pass, before `summary.json` is written). A Parquet table
/// is finished (its footer, with the summary's text, written) only once the summary is known.
pub(crate) fn write_plan(
    plan: &Core,
    known: Option<&Summary>,
    out: &mut OutputDir,
    options: &WriteOptions,
) -> Result<(Vec<String>, Summary), WriteError> {
    let setup = &plan.setup;
    check_size(setup, plan.profile.n(), options)?;
    let (mut names, mut files) = create_tables(plan, out, options)?;
    let mut recorder = options.report.then(|| recorder_for(plan));
    // the 3D view's frames, sampled in the same pass (drawn with the `report` feature)
    let mut view = (options.report && cfg!(feature = "report")).then(|| {
        PlanView::new(
            plan.profile.n(),
            plan.profile.period_s,
            &setup.methods,
            setup.robot.as_ref(),
        )
    });
    let n_rivals = setup.methods.rivals.len();
    let mut measure = match known {
        Some(s) => Summarised::Known(s),
        None => Summarised::Measuring(Measure::new(plan)),
    };
    let plan_into = |lanes: &mut Lanes<'_>| {
        let m = match &mut measure {
            Summarised::Measuring(m) => Some(m),
            Summarised::Known(_) => None,
        };
        stream(plan, lanes, recorder.as_mut(), view.as_mut(), m)
    };
    let streamed = if options.writer_threads {
        stream_on_threads(&mut files, n_rivals, plan_into)?
    } else {
        stream_inline(&mut files, n_rivals, plan_into)?
    };
    let measured;
    let summary = match measure {
        Summarised::Known(s) => s,
        Summarised::Measuring(m) => {
            measured = m.summarise(plan, &streamed.tracks, streamed.checks.as_ref())?;
            &measured
        }
    };
    let json = serde_json::to_vec_pretty(summary).map_err(|e| OutputError::Io {
        path: out.dir().join("summary.json"),
        source: e.into(),
    })?;
    // the tables' footers (a Parquet file's with the summary's text), then summary.json
    let text = String::from_utf8_lossy(&json);
    for table in files {
        table.finish(out, Some(&text))?;
    }
    out.write("summary.json", &json)?;
    names.push("summary.json".to_string());
    if let Some(config) = &setup.resolved_config {
        names.push(super::write_config(out, config)?);
    }
    if let Some(recorder) = recorder.as_ref() {
        let curve = curve_samples(&setup.section, 2000);
        let view = view.map(|v| v.finish(&curve, &setup.points));
        let input = ReportInput {
            summary,
            recorder,
            points: &setup.points,
            curve_samples: curve,
            paper_table: options.paper_table.as_deref(),
            files: names.clone(),
            title: options
                .title
                .clone()
                .unwrap_or_else(|| format!("lieplan plan {}", plan.source.display())),
            view,
        };
        names.extend(report::write_report(out, &input)?);
    }
    Ok((names, summary.clone()))
}

/// What the plan's tables may take, `LIEPLAN_MAX_PLAN_OUTPUT_MIB` ([`caps::plan_output_bytes`]),
/// and what a row of them takes, estimated as CSV (rows ×
/// [`Table::csv_row_bytes`](crate::tick::columns::Table::csv_row_bytes) of every table: the
/// method's trajectory, each rival's, the joints' with a robot).
struct SizeBudget {
    /// The cap, bytes.
    cap: u64,
    /// Bytes of one tick's rows in every table.
    row: f64,
    /// The tables, as the refusal lists them.
    tables: Vec<String>,
}

impl SizeBudget {
    /// The cap and row of `setup`'s tables.
    ///
    /// # Errors
    /// [`WriteError::TooLarge`] naming the variable when it is no whole number > 0.
    fn of(setup: &PlanSetup, options: &WriteOptions) -> Result<SizeBudget, WriteError> {
        let cap = caps::plan_output_bytes()
            .map_err(|(keys, message)| WriteError::TooLarge { keys, message })?;
        let trajectory = columns::TRAJECTORY.csv_row_bytes();
        let joints = columns::JOINTS.csv_row_bytes();
        let methods = &setup.methods;
        let row = trajectory * (1 + methods.rivals.len()) as f64
            + if setup.robot.is_some() { joints } else { 0.0 };
        let file = |m: Method, primary: bool| {
            options
                .file_names
                .trajectory_in(m, primary, crate::io::sink::OutputFormat::Csv)
        };
        let mut tables = vec![format!(
            "{} (about {trajectory} bytes a row)",
            file(methods.primary, true)
        )];
        tables.extend(methods.rivals.iter().map(|&m| file(m, false)));
        if setup.robot.is_some() {
            tables.push(format!("joints.csv (about {joints})"));
        }
        Ok(SizeBudget { cap, row, tables })
    }

    /// Bytes of a plan of `ticks` ticks N (N + 1 rows a table).
    fn bytes(&self, ticks: u64) -> f64 {
        (ticks as f64 + 1.0) * self.row
    }

    /// The most ticks N within the cap (0 when not even one row fits).
    fn max_ticks(&self) -> u64 {
        // a float estimate, as `bytes`: N + 1 ≤ cap / row; saturating for a huge cap
        let rows = (self.cap as f64 / self.row).floor();
        if rows >= u64::MAX as f64 {
            u64::MAX
        } else {
            (rows as u64).saturating_sub(1)
        }
    }

    /// The refusal of `ticks` ticks N by `keys`, because `why`.
    fn refuse(&self, ticks: u64, keys: String, why: &str) -> WriteError {
        let size = crate::profile::size(self.bytes(ticks));
        WriteError::TooLarge {
            keys,
            message: format!(
                "the plan's tables would take about {size} as CSV ({} rows in each of {}), more than the {} MiB allowed ({}): {why}",
                ticks.saturating_add(1),
                self.tables.join(", "),
                self.cap >> 20,
                caps::raise_with(caps::PLAN_OUTPUT_ENV, "MiB"),
            ),
        }
    }
}

/// Refuses a plan of `n` ticks N whose tables would take more bytes than
/// `LIEPLAN_MAX_PLAN_OUTPUT_MIB` allows ([`SizeBudget`]), before any file is created, by the
/// keys that make it so: the motion limits when the plan at full speed is already that large,
/// else `robot.auto_slow` and the joint limits it slowed for.
///
/// # Errors
/// [`WriteError::TooLarge`] naming the keys, or the variable when it is no whole number > 0.
fn check_size(setup: &PlanSetup, n: u64, options: &WriteOptions) -> Result<(), WriteError> {
    let budget = SizeBudget::of(setup, options)?;
    if budget.bytes(n) <= budget.cap as f64 {
        return Ok(());
    }
    let full = crate::profile::Profile::new(setup.section.length_mm, &setup.limits)
        .map_or(f64::INFINITY, |p| budget.bytes(p.n()));
    let (keys, why) = if full > budget.cap as f64 {
        crate::planner::explain_full_speed(setup)
    } else {
        (
            crate::planner::AUTO_SLOW_KEYS.to_string(),
            crate::planner::SLOWED.to_string(),
        )
    };
    Err(budget.refuse(n, keys, &why))
}

/// The plan's tables, created in `out`: the primary's trajectory, the rivals', then the joints'
/// when a robot follows the plan; with their file names.
fn create_tables(
    plan: &Core,
    out: &mut OutputDir,
    options: &WriteOptions,
) -> Result<(Vec<String>, Vec<Table>), WriteError> {
    let setup = &plan.setup;
    let methods = &setup.methods;
    let format = options.format;
    let stem = |m: Method, primary: bool| {
        let stem = options.file_names.trajectory_stem(m, primary);
        (stem, TableKind::Trajectory)
    };
    let mut stems: Vec<(String, TableKind)> = std::iter::once(stem(methods.primary, true))
        .chain(methods.rivals.iter().map(|&m| stem(m, false)))
        .collect();
    if setup.robot.is_some() {
        stems.push(("joints".to_string(), TableKind::Joints));
    }
    let names: Vec<String> = stems.iter().map(|(s, _)| format.file_name(s)).collect();
    let mut files = Vec::with_capacity(stems.len());
    for (stem, kind) in &stems {
        let rows = plan.profile.n() + 1;
        files.push(Table::create(out, stem, *kind, format, rows)?);
    }
    Ok((names, files))
}

/// The report's recorder of the plan's ticks, with the robot's joint limits if any.
fn recorder_for(plan: &Core) -> Recorder {
    let setup = &plan.setup;
    Recorder::new(
        plan.profile.n(),
        plan.profile.period_s,
        &setup.methods,
        &setup.start,
        &setup.end,
        setup.robot.as_ref().map(|r| JointLimitsForPlot {
            position_rad: *r.joint_limits_rad(),
            velocity_rad_s: *r.max_joint_velocity_rad_s(),
            acceleration_rad_s2: r.max_joint_acceleration_rad_s2().copied(),
        }),
    )
}

/// Runs `plan_into` with a writer thread per table, then closes every lane and collects the
/// writers' results.
fn stream_on_threads(
    files: &mut [Table],
    n_rivals: usize,
    plan_into: impl FnOnce(&mut Lanes<'_>) -> Result<Streamed, WriteError>,
) -> Result<Streamed, WriteError> {
    std::thread::scope(|scope| -> Result<Streamed, WriteError> {
        let mut senders = Vec::with_capacity(files.len());
        let mut handles = Vec::with_capacity(files.len());
        for table in files.iter_mut() {
            let (tx, rx) = sync_channel::<Vec<Record>>(4);
            senders.push(tx);
            handles.push(scope.spawn(move || drain(rx, table)));
        }
        let mut lanes = Lanes::new(
            senders.into_iter().map(|tx| Lane {
                sink: Sink::Thread(tx),
                batch: Vec::with_capacity(BATCH),
            }),
            n_rivals,
        );
        let planned = plan_into(&mut lanes);
        // close every lane (flushing its last batch), then collect the writers' results:
        // a writer's I/O error explains a planning loop stopped by WriterStopped
        for lane in lanes
            .trajectories
            .into_vec()
            .into_iter()
            .chain(lanes.joints)
        {
            let _ = lane.finish();
        }
        let mut written: Result<(), WriteError> = Ok(());
        for h in handles {
            match h.join() {
                Ok(Ok(())) => {}
                Ok(Err(e)) => written = written.and(Err(e.into())),
                Err(panic) => std::panic::resume_unwind(panic),
            }
        }
        written?;
        planned
    })
}

/// Runs `plan_into` writing every table on this thread, then closes every lane.
fn stream_inline(
    files: &mut [Table],
    n_rivals: usize,
    plan_into: impl FnOnce(&mut Lanes<'_>) -> Result<Streamed, WriteError>,
) -> Result<Streamed, WriteError> {
    let mut lanes = Lanes::new(
        files.iter_mut().map(|table| Lane {
            sink: Sink::Inline { table, error: None },
            batch: Vec::with_capacity(BATCH),
        }),
        n_rivals,
    );
    let planned = plan_into(&mut lanes);
    // as above: a write error explains a loop stopped by WriterStopped
    let mut written: Result<(), WriteError> = Ok(());
    for lane in lanes
        .trajectories
        .into_vec()
        .into_iter()
        .chain(lanes.joints)
    {
        if let Err(e) = lane.finish() {
            written = written.and(Err(e.into()));
        }
    }
    written?;
    planned
}

/// The summary of a write: known already (`Plan::write`), or measured by its pass
/// (`Plan::new_and_write`).
enum Summarised<'a> {
    Known(&'a Summary),
    Measuring(Measure),
}

/// What the stream leaves for the summary: the tracks and the robot's checks.
struct Streamed {
    tracks: PerMethod<Track>,
    checks: Option<RobotChecks>,
}

/// Streams every tick of every method into the lanes (and the recorder, the 3D view, and the
/// measure).
fn stream(
    plan: &Core,
    lanes: &mut Lanes<'_>,
    mut recorder: Option<&mut Recorder>,
    mut view: Option<&mut PlanView<'_>>,
    mut measure: Option<&mut Measure>,
) -> Result<Streamed, WriteError> {
    let mut stepper: Stepper<'_> = plan.every_method()?;
    // each rival's distance from the plan's method at this tick, rad (eq. 15)
    let mut distances = vec![0.0; plan.interpolators.rivals.len()];
    while let Some(step) = stepper.step() {
        let step = step?;
        let samples = stepper.samples();
        if let Some(m) = measure.as_deref_mut() {
            m.push(plan, &step, samples)?;
        }
        let tick = crate::planner::tick_of(&step, &samples.primary, step.joints.as_ref());
        if !lanes.trajectories.primary.push(Record::Trajectory(tick)) {
            return Err(WriteError::WriterStopped);
        }
        if let Some(lane) = lanes.joints.as_mut() {
            if !lane.push(Record::Joints(tick)) {
                return Err(WriteError::WriterStopped);
            }
        }
        let rivals = samples.rivals.iter().zip(&mut lanes.trajectories.rivals);
        for ((sample, lane), d) in rivals.zip(&mut distances) {
            *d = so3::distance(&samples.primary.rotation, &sample.rotation);
            if !lane.push(Record::Trajectory(crate::planner::tick_of(
                &step, sample, None,
            ))) {
                return Err(WriteError::WriterStopped);
            }
        }
        if let Some(r) = recorder.as_deref_mut() {
            r.push_tick(
                step.k,
                step.v_mm_s,
                &step.position,
                samples,
                &distances,
                step.joints.as_ref().map(|j| (&j.q, &j.qd)),
            );
        }
        if let Some(v) = view.as_deref_mut() {
            v.push(
                step.k,
                step.v_mm_s,
                &step.position,
                samples,
                step.joints.as_ref().map(|j| &j.q),
            );
        }
    }
    let (tracks, checks) = stepper.finish();
    Ok(Streamed { tracks, checks })
}
