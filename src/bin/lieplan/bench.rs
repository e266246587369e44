//! `lieplan bench`: each stage of a plan timed in-process, in nanoseconds per tick.
//!
//! The workload is the demo's section (a 1004.9 mm quadratic, the paper's poses) with the speed
//! chosen so that the plan has the asked number of ticks. Every stage keeps its results
//! (`std::hint::black_box`), runs several times, and reports the minimum, the least disturbed
//! by the other work of the machine. Criterion benches in `benches/` time the same stages with
//! statistics; this command is for a quick look on any machine.

use std::hint::black_box;
use std::time::Instant;

use nalgebra::{Rotation3, Vector3};
use serde::Serialize;

use lieplan::profile::{Limits, Profile};
use lieplan::testing::csv::Record;
use lieplan::testing::csv::{RowWriter, TrajectoryRow};
use lieplan::testing::output::OutputDir;
use lieplan::testing::parquet::TableKind;
use lieplan::testing::path::{self, Section};
use lieplan::testing::planner::PlanSetup;
use lieplan::testing::robot::Robot;
use lieplan::testing::sink::Table;
use lieplan::Method;
use lieplan::{
    so3, testing::demo, Error, FileNames, OutputFormat, Plan, Scan, ScanConfig, Tick, WriteOptions,
};
use std::path::Path;

/// Nanoseconds per tick of each stage (the keys of `lieplan bench --json`).
#[derive(Debug, Clone, Serialize)]
pub struct BenchResult {
    /// The CPU, from /proc/cpuinfo.
    pub cpu: String,
    /// Ticks per stage.
    pub ticks: u64,
    /// Repetitions; the minimum is reported.
    pub repetitions: u32,
    pub profile_ns: f64,
    pub lie_algebra_ns: f64,
    pub geodesic_ns: f64,
    pub euler_xyz_ns: f64,
    pub polynomial_ns: f64,
    pub spline_ns: f64,
    pub ik_ns: f64,
    pub csv_ns: f64,
    pub plan_ns: f64,
    /// The sink alone: a tick's trajectory and joints rows (47 columns) encoded and written
    /// as CSV, ns per tick (the ticks computed beforehand).
    pub csv_sink_ns: f64,
    /// The same rows as Parquet, ns per tick.
    pub parquet_sink_ns: f64,
    /// One line of `ticks` ticks planned and written on one thread, s.
    pub one_line_one_thread_s: f64,
    /// The same line writing Parquet, s.
    pub one_line_parquet_s: f64,
    /// Two such lines on two threads, s: no longer than one on one when lines scale.
    pub two_lines_two_threads_s: f64,
    /// The scan stage, when its config exists.
    pub scan: Option<ScanStage>,
    /// Peak resident memory of the whole bench, MiB (Linux's VmHWM), when the platform says.
    pub peak_rss_mib: Option<f64>,
}

/// A whole-blade scan timed: planning (every line, the axes, the legs, the robot and every
/// check: `Scan::new`) and writing its files into a scratch folder, minimum of the runs.
#[derive(Debug, Clone, Serialize)]
pub struct ScanStage {
    /// The config timed.
    pub config: String,
    /// Ticks of the scan.
    pub ticks: u64,
    /// `Scan::new`, s.
    pub plan_s: f64,
    /// `Scan::write_into` (scan.csv, summary.json, figure, page), s.
    pub write_s: f64,
}

/// Peak resident set size of this process, MiB, from /proc/self/status (Linux).
pub fn peak_rss_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}

/// Times the scan of `config`; `None` when nothing exists at that path (a path that is not a
/// regular file, such as `/dev/zero` or a directory, is refused by `ScanConfig::read`).
fn scan_stage(config: &Path, reps: u32) -> Result<Option<ScanStage>, Error> {
    if matches!(std::fs::metadata(config), Err(e) if e.kind() == std::io::ErrorKind::NotFound) {
        return Ok(None);
    }
    let parsed = ScanConfig::read(config)?;
    let scratch = std::env::temp_dir().join(format!("lieplan-bench-scan-{}", std::process::id()));
    let (mut plan_s, mut write_s, mut ticks) = (f64::INFINITY, f64::INFINITY, 0);
    for _ in 0..reps.clamp(1, 3) {
        let t0 = Instant::now();
        let scan = Scan::new(&parsed)?;
        plan_s = plan_s.min(t0.elapsed().as_secs_f64());
        let mut out = OutputDir::new(&scratch)?;
        let t1 = Instant::now();
        scan.write_into(&mut out, &WriteOptions::default())?;
        write_s = write_s.min(t1.elapsed().as_secs_f64());
        ticks = scan.summary().ticks;
        drop(out); // uncommitted: its temporary files are removed
    }
    let _ = std::fs::remove_dir(&scratch);
    Ok(Some(ScanStage {
        config: config.display().to_string(),
        ticks,
        plan_s,
        write_s,
    }))
}

/// The CPU's model name, or "unknown".
pub fn cpu_name() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|s| s.trim().to_string())
        })
        .unwrap_or_else(|| "unknown".to_string())
}

fn min_ns_per_tick(reps: u32, ticks: u64, mut f: impl FnMut()) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..reps {
        let t0 = Instant::now();
        f();
        best = best.min(t0.elapsed().as_secs_f64());
    }
    best * 1e9 / ticks as f64
}

/// The demo plan with its speed scaled so that it has about `ticks` ticks.
fn limits_for(ticks: u64, length_mm: f64) -> Limits {
    let period_s = 1e-3;
    // cruise-dominated: v = L / (N·T), a large enough that the ramps are short
    let v = length_mm / (ticks.max(2) as f64 * period_s);
    Limits {
        period_s,
        max_velocity_mm_s: v,
        max_acceleration_mm_s2: v / (0.01 * ticks.max(2) as f64 * period_s),
        max_jerk_mm_s3: None,
    }
}

/// Runs every stage on `ticks` ticks (at least 1000) and returns ns per tick.
pub fn run_bench(ticks: u64, reps: u32, scan: &Path) -> Result<BenchResult, Error> {
    let ticks = ticks.max(1000);
    let prepared = PlanSetup::new(&demo::plan_config())?;
    let limits = limits_for(ticks, prepared.section.length_mm);
    let profile = Profile::new(prepared.section.length_mm, &limits)?;
    let n = profile.n();
    let count = n + 1;

    let profile_ns = min_ns_per_tick(reps, count, || {
        let mut acc = 0.0;
        for k in 0..=n {
            acc += profile.distance_mm(k) + profile.fraction(k) + profile.speed_mm_s(k);
        }
        black_box(acc);
    });

    let method_ns = |m: Method| {
        let interp = m.interpolator(&prepared.start, &prepared.end);
        let step = 1.0 / n as f64;
        min_ns_per_tick(reps, count, || {
            let mut acc = 0.0;
            for k in 0..=n {
                let r: Rotation3<f64> = interp.pose(black_box(k as f64 * step));
                acc += r.matrix()[(0, 1)];
            }
            black_box(acc);
        })
    };
    let lie_algebra_ns = method_ns(Method::LieAlgebra);
    let geodesic_ns = method_ns(Method::Geodesic);
    let euler_xyz_ns = method_ns(Method::EulerXyz);

    let placement_ns = |section: &Section| -> Result<f64, Error> {
        let p = Profile::new(section.length_mm, &limits_for(ticks, section.length_mm))?;
        let pn = p.n();
        let mut err = None;
        let ns = min_ns_per_tick(reps, pn + 1, || {
            let mut cursor = section.cursor();
            let mut acc = 0.0;
            for k in 0..=pn {
                match cursor.at(p.distance_mm(k)) {
                    Ok(placed) => acc += placed.position.x,
                    Err(e) => {
                        err = Some(e);
                        break;
                    }
                }
            }
            black_box(acc);
        });
        match err {
            Some(e) => Err(e.into()),
            None => Ok(ns),
        }
    };
    let polynomial_ns = placement_ns(&prepared.section)?;
    let points = demo::laser_points();
    let spline = Section::new(
        path::fit_spline(&points)?,
        None,
        None,
        points.first().copied(),
    )?;
    let spline_ns = placement_ns(&spline)?;

    let Some(robot) = prepared.robot.as_ref() else {
        unreachable!("demo::config() always configures the demo robot")
    };
    let robot: &Robot = robot;
    let interp = Method::LieAlgebra.interpolator(&prepared.start, &prepared.end);
    let mut cursor = prepared.section.cursor();
    let mut poses: Vec<(Vector3<f64>, Rotation3<f64>)> = Vec::with_capacity(count as usize);
    for k in 0..=n {
        poses.push((
            cursor.at(profile.distance_mm(k))?.position,
            interp.pose(profile.fraction(k)),
        ));
    }
    let mut ik_err = None;
    let ik_ns = min_ns_per_tick(reps, count, || {
        let mut follower = match robot.follower(profile.period_s) {
            Ok(f) => f,
            Err(e) => {
                ik_err = Some(e);
                return;
            }
        };
        let mut acc = 0.0;
        for (k, (p, r)) in poses.iter().enumerate() {
            match follower.step(k as u64, k as f64 * profile.period_s, p, r) {
                Ok(j) => acc += j.q[0],
                Err(e) => {
                    ik_err = Some(e);
                    break;
                }
            }
        }
        black_box(acc);
    });
    if let Some(e) = ik_err {
        return Err(e.into());
    }

    let mut row = RowWriter::new();
    let csv_ns = min_ns_per_tick(reps, count, || {
        let mut bytes = 0usize;
        for (k, (p, r)) in poses.iter().enumerate() {
            let q = so3::to_quaternion(r);
            let w = so3::log(r);
            row.clear();
            row.trajectory(&TrajectoryRow {
                k: k as u64,
                t_s: k as f64 * 1e-3,
                s_mm: 1.0,
                v_mm_s: 100.0,
                l: 0.5,
                position_mm: p,
                rotation: r,
                quaternion: &q,
                rotation_vector: &w,
                angular_velocity: &w,
            });
            bytes += row.as_bytes().len();
        }
        black_box(bytes);
    });
    drop(poses);

    // The whole plan: three methods, analysis, IK and every CSV in one pass
    // (Plan::from_setup_into, as `lieplan plan` does), written to a scratch folder and
    // discarded (never committed).
    let scratch = std::env::temp_dir().join(format!("lieplan-bench-{}", std::process::id()));
    let mut setup = prepared.clone();
    setup.limits = limits;
    let options = WriteOptions {
        report: false, // as `lieplan demo --no-report`
        file_names: FileNames::EveryMethod,
        ..WriteOptions::default()
    };
    let mut plan_err: Option<Error> = None;
    let plan_ns = min_ns_per_tick(reps.min(3), count, || {
        let written = OutputDir::new(&scratch)
            .map_err(Error::from)
            .and_then(|mut out| {
                Plan::from_setup_into(setup.clone(), "<bench>".into(), &mut out, &options)?;
                Ok(()) // `out` uncommitted: its temporary files are removed
            });
        if let Err(e) = written {
            plan_err = Some(e);
        }
    });
    let _ = std::fs::remove_dir(&scratch);
    if let Some(e) = plan_err {
        return Err(e);
    }

    let (csv_sink_ns, parquet_sink_ns) = sink_stage(count, reps)?;

    let line_ticks = ticks.min(100_000);
    let mut one = f64::INFINITY;
    let mut two = f64::INFINITY;
    let mut one_parquet = f64::INFINITY;
    for _ in 0..reps.min(3) {
        one = one.min(parallel_lines(1, line_ticks, 1, OutputFormat::Csv)?.wall_s);
        one_parquet =
            one_parquet.min(parallel_lines(1, line_ticks, 1, OutputFormat::Parquet)?.wall_s);
        two = two.min(parallel_lines(2, line_ticks, 2, OutputFormat::Csv)?.wall_s);
    }

    Ok(BenchResult {
        cpu: cpu_name(),
        ticks: count,
        repetitions: reps,
        profile_ns,
        lie_algebra_ns,
        geodesic_ns,
        euler_xyz_ns,
        polynomial_ns,
        spline_ns,
        ik_ns,
        csv_ns,
        plan_ns,
        csv_sink_ns,
        parquet_sink_ns,
        one_line_one_thread_s: one,
        one_line_parquet_s: one_parquet,
        two_lines_two_threads_s: two,
        scan: scan_stage(scan, reps)?,
        peak_rss_mib: peak_rss_mib(),
    })
}

/// The ticks of the sink stage: about 20,000 (the demo's section, Algorithm 1, the demo robot),
/// replayed until the stage has written its ticks (memory stays small).
const SINK_TICKS: u64 = 20_000;

/// The sink alone, CSV then Parquet: `total` ticks' trajectory and joints rows (computed
/// beforehand) written through [`Table`] in batches of 1024, as a plan's lanes do, into a
/// scratch folder that is never committed; ns per tick, minimum of the runs.
fn sink_stage(total: u64, reps: u32) -> Result<(f64, f64), Error> {
    let mut setup = PlanSetup::new(&demo::plan_config())?;
    setup.limits = limits_for(SINK_TICKS, setup.section.length_mm);
    setup.methods.rivals.clear();
    let plan = Plan::from_setup(setup, "<bench>".into())?;
    let ticks: Vec<Tick> = plan.ticks().collect();
    let scratch = std::env::temp_dir().join(format!("lieplan-bench-sink-{}", std::process::id()));
    let time = |format: OutputFormat| -> Result<f64, Error> {
        let mut best = f64::INFINITY;
        for _ in 0..reps.min(3) {
            let mut out = OutputDir::new(&scratch)?;
            let t0 = Instant::now();
            let mut trajectory =
                Table::create(&mut out, "trajectory", TableKind::Trajectory, format, total)?;
            let mut joints = Table::create(&mut out, "joints", TableKind::Joints, format, total)?;
            let (mut bt, mut bj) = (Vec::with_capacity(1024), Vec::with_capacity(1024));
            for i in 0..total {
                let tick = ticks[(i % ticks.len() as u64) as usize];
                bt.push(Record::Trajectory(tick));
                bj.push(Record::Joints(tick));
                if bt.len() == 1024 {
                    trajectory.records(&bt)?;
                    joints.records(&bj)?;
                    bt.clear();
                    bj.clear();
                }
            }
            trajectory.records(&bt)?;
            joints.records(&bj)?;
            trajectory.finish(&mut out, Some("{}"))?;
            joints.finish(&mut out, Some("{}"))?;
            best = best.min(t0.elapsed().as_secs_f64());
            drop(out); // uncommitted: its temporary files are removed
        }
        Ok(best * 1e9 / total as f64)
    };
    let csv = time(OutputFormat::Csv)?;
    let parquet = time(OutputFormat::Parquet)?;
    let _ = std::fs::remove_dir(&scratch);
    Ok((csv, parquet))
}

/// What [`parallel_lines`] measured.
#[derive(Debug, Clone, Copy)]
pub struct LinesRun {
    /// Wall time, s.
    pub wall_s: f64,
    /// Bytes of every file the lines wrote (each line's tables and summary.json).
    pub bytes: u64,
}

/// Bytes of the files directly in `dir` (a line's temporary files before they are dropped).
fn dir_bytes(dir: &Path) -> u64 {
    std::fs::read_dir(dir)
        .map(|entries| {
            entries
                .flatten()
                .filter_map(|e| e.metadata().ok())
                .filter(|m| m.is_file())
                .map(|m| m.len())
                .sum()
        })
        .unwrap_or(0)
}

/// Wall time of planning and writing `lines` independent scan lines of about `ticks` ticks
/// each (the demo's section and poses, Algorithm 1 only, the demo robot, `joints.csv`, no
/// report) on a pool of `threads` threads (rayon), in seconds, each line wholly on the thread
/// that plans it (no writer threads), its tables in `format`. Each line writes into its own
/// scratch folder, which is then discarded (never committed: no file is synced to disk).
pub fn parallel_lines(
    lines: usize,
    ticks: u64,
    threads: usize,
    format: OutputFormat,
) -> Result<LinesRun, Error> {
    use rayon::prelude::*;
    use std::sync::atomic::{AtomicU64, Ordering};
    let mut setup = PlanSetup::new(&demo::plan_config())?;
    setup.limits = limits_for(ticks, setup.section.length_mm);
    setup.methods.rivals.clear();
    let options = WriteOptions {
        report: false,
        // one line per thread of the pool: its rows are formatted on that thread
        writer_threads: false,
        format,
        ..WriteOptions::default()
    };
    let bytes = AtomicU64::new(0);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .map_err(|e| lieplan::testing::output::OutputError::Io {
            path: std::env::temp_dir(),
            source: std::io::Error::other(e),
        })?;
    let base = std::env::temp_dir().join(format!("lieplan-bench-lines-{}", std::process::id()));
    let t0 = Instant::now();
    let result: Result<(), Error> = pool.install(|| {
        (0..lines).into_par_iter().try_for_each(|i| {
            let dir = base.join(i.to_string());
            let mut out = OutputDir::new(&dir)?;
            Plan::from_setup_into(setup.clone(), "<bench>".into(), &mut out, &options)?;
            bytes.fetch_add(dir_bytes(&dir), Ordering::Relaxed);
            Ok(())
        })
    });
    let elapsed = t0.elapsed().as_secs_f64();
    let _ = std::fs::remove_dir_all(&base);
    result.map(|()| LinesRun {
        wall_s: elapsed,
        bytes: bytes.into_inner(),
    })
}
