//! `lieplan stream`: a run's folder streamed to a controller (docs/stream.md).

use std::net::{SocketAddr, ToSocketAddrs};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use clap::{Args, ValueEnum};

use lieplan::stream::guards::Bounds;
use lieplan::stream::record::{Record, RecordFormat};
use lieplan::stream::session::{Guards, Outcome, StopReason};
use lieplan::stream::udp::UdpLink;
use lieplan::stream::Streamer;

/// The protocols `--controller` takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Controller {
    /// ABB Externally Guided Motion, joint mode (UDP, Google protocol buffers).
    Egm,
}

/// `--format`: the record's format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ValueEnum)]
pub enum Format {
    /// CSV, written and flushed as the stream goes (the default).
    #[default]
    Csv,
    /// Parquet, written whole at the end.
    Parquet,
}

/// A bound or a time: a finite number ≥ 0.
fn non_negative(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        _ => Err(format!("{text:?} is not a finite number ≥ 0")),
    }
}

/// A time that must pass: a finite number > 0.
fn positive(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("{text:?} is not a finite number > 0")),
    }
}

/// `lieplan stream`'s options.
#[derive(Debug, Args)]
pub struct StreamArgs {
    /// A folder written by `lieplan plan` or `lieplan scan` (CSV tables).
    pub dir: PathBuf,
    /// The controller's protocol.
    #[arg(long, value_enum)]
    pub controller: Controller,
    /// Where to listen for the controller, HOST:PORT (EGM's default port is 6510).
    #[arg(long, default_value = "0.0.0.0:6510")]
    pub listen: String,
    /// Write one row per answer to FILE (CSV flushed as the stream goes; see --format).
    #[arg(long, value_name = "FILE")]
    pub record: Option<PathBuf>,
    /// The record's format: csv, or parquet (written whole at the end; FILE.partial.csv
    /// meanwhile, removed then).
    #[arg(long, value_enum, default_value_t = Format::Csv, requires = "record")]
    pub format: Format,
    /// Rehearse against lieplan's own simulated controller (no socket).
    #[arg(long)]
    pub dry_run: bool,
    /// How close the reported joints and rotary must be to tick 0 to start, deg.
    #[arg(long, default_value_t = 0.1, value_parser = non_negative)]
    pub start_tolerance_deg: f64,
    /// How close the reported track must be to tick 0 to start, mm.
    #[arg(long, default_value_t = 0.1, value_parser = non_negative)]
    pub start_tolerance_mm: f64,
    /// An answer later than this is late, ms (default: half the controller's cycle; with
    /// --dry-run, no bound).
    #[arg(long, value_parser = non_negative)]
    pub max_latency_ms: Option<f64>,
    /// Late answers and missed cycles allowed before the stream stops.
    #[arg(long, default_value_t = 0)]
    pub max_late: u32,
    /// The farthest the reported joints and rotary may be from the commands, deg.
    #[arg(long, default_value_t = 2.0, value_parser = non_negative)]
    pub max_deviation_deg: f64,
    /// The farthest the reported track may be from the commands, mm.
    #[arg(long, default_value_t = 5.0, value_parser = non_negative)]
    pub max_deviation_mm: f64,
    /// The time to reach tick 0, and the longest silence of the controller, ms (> 0).
    #[arg(long, default_value_t = 100.0, value_parser = positive)]
    pub timeout_ms: f64,
}

fn address(text: &str) -> Result<SocketAddr, String> {
    text.to_socket_addrs()
        .map_err(|e| format!("--listen {text:?}: {e}"))?
        .next()
        .ok_or_else(|| format!("--listen {text:?}: no address"))
}

/// Runs `lieplan stream`; the exit status.
pub fn run(args: &StreamArgs) -> Result<i32, String> {
    let Controller::Egm = args.controller;
    let streamer = Streamer::open(&args.dir).map_err(|e| e.to_string())?;
    if let Some(model) = streamer.model() {
        lieplan::stream::egm::joint_convention(model)
            .map_err(|e| format!("{}: {e}", args.dir.join("summary.json").display()))?;
    }
    let guards = Guards {
        start_tolerance: Bounds {
            deg: args.start_tolerance_deg,
            mm: args.start_tolerance_mm,
        },
        timeout_ms: args.timeout_ms,
        // a dry run is in compressed time, its controller in this process: its answers'
        // latency is the machine's load, not a cell's; bounded only when asked
        max_latency_ms: args
            .max_latency_ms
            .or(args.dry_run.then_some(f64::INFINITY)),
        max_late: args.max_late,
        max_deviation: Bounds {
            deg: args.max_deviation_deg,
            mm: args.max_deviation_mm,
        },
    };
    let stop = Arc::new(AtomicBool::new(false));
    for signal in [
        signal_hook::consts::SIGINT,
        signal_hook::consts::SIGTERM,
        signal_hook::consts::SIGHUP,
    ] {
        signal_hook::flag::register(signal, Arc::clone(&stop))
            .map_err(|e| format!("cannot handle signal {signal}: {e}"))?;
    }
    let mut record = match &args.record {
        Some(path) => {
            streamer
                .check_record(path)
                .map_err(|e| format!("--record: {e}"))?;
            let format = match args.format {
                Format::Csv => RecordFormat::Csv,
                Format::Parquet => RecordFormat::Parquet,
            };
            Some(
                Record::create_as(path, format)
                    .map_err(|e| format!("--record {}: {e}", path.display()))?,
            )
        }
        None => None,
    };
    let result = if args.dry_run {
        let mut link = streamer.simulated();
        streamer.stream(&mut link, guards, record.as_mut(), &stop)
    } else {
        let at = address(&args.listen)?;
        let mut link = UdpLink::bind(at).map_err(|e| format!("--listen {}: {e}", args.listen))?;
        let bound = link
            .local_addr()
            .map_err(|e| format!("--listen {}: {e}", args.listen))?;
        eprintln!("lieplan: listening on {bound} (EGM)");
        streamer.stream(&mut link, guards, record.as_mut(), &stop)
    };
    if let (Some(record), Some(path)) = (record, &args.record) {
        record
            .finish()
            .map_err(|e| format!("--record {}: {e}", path.display()))?;
    }
    let record_note = |p: &Option<PathBuf>| {
        p.as_deref()
            .map(|p: &Path| format!("; record {}", p.display()))
            .unwrap_or_default()
    };
    match result {
        Ok((Outcome::Done { ticks }, tally)) => {
            println!(
                "{} in {} answers (largest latency {:.3} ms){}",
                Outcome::Done { ticks }.message(),
                tally.answered,
                tally.max_latency_ms,
                record_note(&args.record)
            );
            Ok(0)
        }
        Ok((outcome @ Outcome::Stopped { .. }, _)) => {
            let code = match &outcome {
                Outcome::Stopped {
                    reason: StopReason::Interrupted,
                    ..
                } => 130,
                _ => 1,
            };
            eprintln!("error: {}{}", outcome.message(), record_note(&args.record));
            Ok(code)
        }
        Err(e) => Err(format!("{}: {e}", args.dir.display())),
    }
}
