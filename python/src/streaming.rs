//! `lieplan.Streamer`: a run's folder streamed to a controller (`lieplan stream`,
//! docs/stream.md), over EGM's UDP or to lieplan's simulated controller (the dry run). The
//! stream runs with the GIL released; SIGINT (Ctrl-C) during it asks for the stop ramp, as
//! the CLI's does, and Python's own handler still sees it after.

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use pyo3::prelude::*;
use pyo3::types::PyDict;

use lieplan::stream::guards::Bounds;
use lieplan::stream::record::{Record, RecordFormat};
use lieplan::stream::session::{Guards, Outcome};
use lieplan::stream::udp::UdpLink;
use lieplan::stream::Streamer;

use crate::detached;

/// A run ready to stream (`lieplan.Streamer` wraps it).
#[pyclass(frozen, module = "lieplan._native")]
pub(crate) struct NativeStreamer {
    streamer: Streamer,
    dir: PathBuf,
}

/// A bound or a time given from Python: finite and ≥ 0, or refused naming its argument.
fn non_negative(name: &str, v: f64) -> Result<f64, String> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(format!("{name} = {v} is not a finite number ≥ 0"))
    }
}

impl NativeStreamer {
    /// A streamer of a run in memory (`make`: `Streamer::of_plan` or `of_scan`), refused as a
    /// folder's would be; refusals name the run `<in memory>`.
    pub(crate) fn of(
        py: Python<'_>,
        make: impl FnOnce() -> Result<Streamer, lieplan::stream::StreamerError> + Send,
    ) -> PyResult<NativeStreamer> {
        detached(py, || {
            let streamer = make().map_err(|e| e.to_string())?;
            if let Some(model) = streamer.model() {
                lieplan::stream::egm::joint_convention(model)?;
            }
            Ok(NativeStreamer {
                streamer,
                dir: PathBuf::from("<in memory>"),
            })
        })
    }
}

#[pymethods]
impl NativeStreamer {
    /// Reads the run in `dir`: refused when it is not one whole run, its verdict is FAIL, it
    /// has no joints, or its robot is another maker's preset.
    #[new]
    fn new(py: Python<'_>, dir: PathBuf) -> PyResult<NativeStreamer> {
        detached(py, || {
            let streamer = Streamer::open(&dir).map_err(|e| e.to_string())?;
            if let Some(model) = streamer.model() {
                lieplan::stream::egm::joint_convention(model)
                    .map_err(|e| format!("{}: {e}", dir.join("summary.json").display()))?;
            }
            Ok(NativeStreamer { streamer, dir })
        })
    }

    /// The number of ticks.
    fn __len__(&self) -> usize {
        self.streamer.setpoints().ticks.len()
    }

    /// The run's period, s.
    #[getter]
    fn period_s(&self) -> f64 {
        self.streamer.setpoints().period_s
    }

    /// Streams the run; returns its outcome as a dict. Refusals, a silent controller and the
    /// socket's errors raise `lieplan.Error`.
    #[pyo3(signature = (listen="0.0.0.0:6510", dry_run=false, record=None, record_format="csv", start_tolerance_deg=0.1, start_tolerance_mm=0.1, max_latency_ms=None, max_late=0, max_deviation_deg=2.0, max_deviation_mm=5.0, timeout_ms=100.0))]
    #[allow(clippy::too_many_arguments)]
    fn stream<'py>(
        &self,
        py: Python<'py>,
        listen: &str,
        dry_run: bool,
        record: Option<PathBuf>,
        record_format: &str,
        start_tolerance_deg: f64,
        start_tolerance_mm: f64,
        max_latency_ms: Option<f64>,
        max_late: u32,
        max_deviation_deg: f64,
        max_deviation_mm: f64,
        timeout_ms: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let listen = listen.to_string();
        let format = match record_format {
            "csv" => RecordFormat::Csv,
            "parquet" => RecordFormat::Parquet,
            other => {
                return Err(crate::Error::new_err(format!(
                    "record_format = {other:?}: \"csv\" or \"parquet\""
                )))
            }
        };
        let (outcome, answered, max_latency) = detached(py, || {
            let guards = Guards {
                start_tolerance: Bounds {
                    deg: non_negative("start_tolerance_deg", start_tolerance_deg)?,
                    mm: non_negative("start_tolerance_mm", start_tolerance_mm)?,
                },
                timeout_ms: match non_negative("timeout_ms", timeout_ms)? {
                    0.0 => {
                        return Err(
                            "timeout_ms = 0: the controller needs time to answer".to_string()
                        )
                    }
                    t => t,
                },
                max_latency_ms: match max_latency_ms {
                    Some(v) => Some(non_negative("max_latency_ms", v)?),
                    None => dry_run.then_some(f64::INFINITY),
                },
                max_late,
                max_deviation: Bounds {
                    deg: non_negative("max_deviation_deg", max_deviation_deg)?,
                    mm: non_negative("max_deviation_mm", max_deviation_mm)?,
                },
            };
            let stop = Arc::new(AtomicBool::new(false));
            let id = signal_hook::flag::register(signal_hook::consts::SIGINT, Arc::clone(&stop))
                .map_err(|e| format!("cannot handle SIGINT: {e}"))?;
            let result = (|| {
                let mut writer = match &record {
                    Some(path) => Some({
                        self.streamer
                            .check_record(path)
                            .map_err(|e| format!("record: {e}"))?;
                        Record::create_as(path, format)
                            .map_err(|e| format!("record {}: {e}", path.display()))?
                    }),
                    None => None,
                };
                let streamed = if dry_run {
                    let mut link = self.streamer.simulated();
                    self.streamer
                        .stream(&mut link, guards, writer.as_mut(), &stop)
                } else {
                    let at: std::net::SocketAddr = listen
                        .parse()
                        .map_err(|e| format!("listen {listen:?}: {e}"))?;
                    let mut link =
                        UdpLink::bind(at).map_err(|e| format!("listen {listen}: {e}"))?;
                    self.streamer
                        .stream(&mut link, guards, writer.as_mut(), &stop)
                };
                if let (Some(r), Some(path)) = (writer, &record) {
                    r.finish()
                        .map_err(|e| format!("record {}: {e}", path.display()))?;
                }
                streamed.map_err(|e| format!("{}: {e}", self.dir.display()))
            })();
            signal_hook::low_level::unregister(id);
            let (outcome, tally) = result?;
            Ok((outcome, tally.answered, tally.max_latency_ms))
        })?;
        let d = PyDict::new(py);
        d.set_item("message", outcome.message())?;
        d.set_item("answered", answered)?;
        d.set_item("max_latency_ms", max_latency)?;
        match &outcome {
            Outcome::Done { ticks } => {
                d.set_item("outcome", "done")?;
                d.set_item("ticks", *ticks)?;
            }
            Outcome::Stopped {
                reason,
                tick,
                ramp,
                unsettled,
            } => {
                d.set_item("outcome", "stopped")?;
                d.set_item("reason", reason.kind())?;
                d.set_item("tick", *tick)?;
                d.set_item("rest", ramp.as_ref().zip(*tick).map(|(r, k)| r.rest(k)))?;
                d.set_item("settled", unsettled.is_none())?;
            }
        }
        Ok(d)
    }
}

/// Registers `NativeStreamer`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<NativeStreamer>()
}
