//! `lieplan.plan`, `lieplan.scan`, `lieplan.demo` and `lieplan.profile`: the library's
//! planners called on a config, their ticks as one array per CSV column (`columns.rs`).

use std::path::{Path, PathBuf};

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use lieplan::config::{Config, ConfigError};
use lieplan::profile::{Limits, Profile};
use lieplan::ScanConfig;
use lieplan::{testing::demo, Error, FileNames, Method, PlanConfig, WriteOptions};

use crate::columns::TickArrays;
use crate::{detached, Refusal};

/// How a config was given: what errors name as its file, and the folder its point files are
/// relative to.
enum Source {
    /// A file, named as the caller wrote its path (as `lieplan plan PATH` names it).
    File(PathBuf),
    /// TOML text, named `<toml text>` (or `<dict config>`) in `base_dir`.
    Text {
        text: String,
        name: &'static str,
        base_dir: PathBuf,
    },
}

impl Source {
    fn new(kind: &str, value: String, base_dir: Option<PathBuf>) -> Result<Source, Refusal> {
        let base_dir = base_dir.unwrap_or_else(|| PathBuf::from("."));
        match kind {
            "path" => Ok(Source::File(PathBuf::from(value))),
            "toml" => Ok(Source::Text {
                text: value,
                name: "<toml text>",
                base_dir,
            }),
            // a dict arrives as JSON (the Python side's json.dumps) and becomes TOML text, so
            // that it is checked exactly as its TOML file would be
            "json" => {
                let json: serde_json::Value = serde_json::from_str(&value)
                    .map_err(|e| format!("the config dict is not plain data: {e}"))?;
                let table = toml::Value::try_from(json)
                    .map_err(|e| format!("the config dict cannot be TOML: {e}"))?;
                let text = toml::to_string(&table)
                    .map_err(|e| format!("the config dict cannot be TOML: {e}"))?;
                Ok(Source::Text {
                    text,
                    name: "<dict config>",
                    base_dir,
                })
            }
            other => Err(format!("unknown config kind {other:?}")),
        }
    }

    /// What errors name as the config's file.
    fn file(&self) -> PathBuf {
        match self {
            Source::File(p) => p.clone(),
            Source::Text { name, base_dir, .. } => base_dir.join(name),
        }
    }

    fn text(&self) -> Result<String, ConfigError> {
        match self {
            Source::File(p) => std::fs::read_to_string(p).map_err(|source| ConfigError::Read {
                file: p.clone(),
                source,
            }),
            Source::Text { text, .. } => Ok(text.clone()),
        }
    }
}

/// The CLI's one line for `e` about the config `file` (and the output folder `out`).
fn blamed(e: impl Into<Error>, file: &Path, out: &Path) -> Refusal {
    e.into().blamed(file, out)
}

/// summary.json's text (compact), as `json` writes it.
fn summary_json(
    py: Python<'_>,
    json: impl FnOnce() -> serde_json::Result<String> + Send,
) -> PyResult<String> {
    detached(py, || json().map_err(|e| e.to_string()))
}

/// Runs `build` on the config given as `kind` ("path", "toml" or "json") and `value`, with
/// the GIL released; returns what it built and what errors name as the config's file. A
/// refusal is blamed on that file, as the CLI blames it.
fn configured<T: Send>(
    py: Python<'_>,
    (kind, value, base_dir): (&str, String, Option<PathBuf>),
    build: impl FnOnce(&Source, &Path) -> Result<T, Error> + Send,
) -> PyResult<(T, PathBuf)> {
    detached(py, || {
        let source = Source::new(kind, value, base_dir)?;
        let file = source.file();
        let built = build(&source, &file).map_err(|e| blamed(e, &file, Path::new(".")))?;
        Ok((built, file))
    })
}

/// A planned path (`lieplan.Plan` wraps it).
#[pyclass(frozen, module = "lieplan._native")]
struct NativePlan {
    plan: lieplan::Plan,
    /// What errors name as the config's file.
    file: PathBuf,
    /// The paper's demo: written as `lieplan demo` writes it.
    demo: bool,
}

#[pymethods]
impl NativePlan {
    /// summary.json's text (compact).
    fn summary_json(&self, py: Python<'_>) -> PyResult<String> {
        summary_json(py, || serde_json::to_string(self.plan.summary()))
    }

    /// The arrays of the plan's own method, with the joints when a robot follows it.
    fn ticks<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let with_joints = self.plan.setup().robot.is_some();
        detached(py, || {
            TickArrays::collect(self.plan.ticks(), self.plan.len(), with_joints)
        })?
        .into_dict(py)
    }

    /// The arrays of a method the plan compares (no joints).
    fn rival<'py>(&self, py: Python<'py>, method: &str) -> PyResult<Bound<'py, PyDict>> {
        detached(py, || {
            let method: Method = method
                .parse()
                .map_err(|e: lieplan::testing::orientation::UnknownMethod| e.to_string())?;
            let ticks = self
                .plan
                .rival_ticks(method)
                .map_err(|e| blamed(e, &self.file, Path::new(".")))?;
            TickArrays::collect(ticks, self.plan.len(), false)
        })?
        .into_dict(py)
    }

    /// The plan made ready to stream (`lieplan.Streamer`), without a folder.
    fn streamer(&self, py: Python<'_>) -> PyResult<crate::streaming::NativeStreamer> {
        crate::streaming::NativeStreamer::of(py, || lieplan::stream::Streamer::of_plan(&self.plan))
    }

    /// The compared methods, the plan's own first.
    fn methods(&self) -> Vec<&'static str> {
        self.plan.methods().all().map(|m| m.name()).collect()
    }

    /// Writes the CLI's files into `dir`; returns their paths.
    fn write(&self, py: Python<'_>, dir: PathBuf, report: bool) -> PyResult<Vec<PathBuf>> {
        detached(py, || {
            let options = if self.demo {
                WriteOptions {
                    report,
                    file_names: FileNames::EveryMethod,
                    title: Some("lieplan demo: the paper's Section 4".to_string()),
                    paper_table: Some(demo::paper_table(self.plan.summary())),
                    ..WriteOptions::default()
                }
            } else {
                WriteOptions {
                    report,
                    title: Some(format!("lieplan plan {}", self.file.display())),
                    ..WriteOptions::default()
                }
            };
            self.plan
                .write(&dir, &options)
                .map_err(|e| blamed(e, &self.file, &dir))
        })
    }
}

/// Plans the config given as `kind` ("path", "toml" or "json") and `value`.
#[pyfunction]
#[pyo3(signature = (kind, value, base_dir=None))]
fn plan(
    py: Python<'_>,
    kind: &str,
    value: String,
    base_dir: Option<PathBuf>,
) -> PyResult<NativePlan> {
    let (plan, file) = configured(py, (kind, value, base_dir), |source, file| {
        let config = match source {
            Source::File(p) => PlanConfig::read(p)?,
            Source::Text { text, base_dir, .. } => PlanConfig {
                config: Config::parse(text, file)?,
                source: file.to_path_buf(),
                base_dir: base_dir.clone(),
                points: None,
            },
        };
        Ok(lieplan::Plan::new(&config)?)
    })?;
    Ok(NativePlan {
        plan,
        file,
        demo: false,
    })
}

/// The paper's Section 4 (`lieplan demo`).
#[pyfunction(name = "demo")]
fn demo_plan(py: Python<'_>) -> PyResult<NativePlan> {
    detached(py, || {
        let file = PathBuf::from("<built-in demo>");
        let plan = lieplan::Plan::new(&demo::plan_config())
            .map_err(|e| blamed(e, &file, Path::new(".")))?;
        Ok(NativePlan {
            plan,
            file,
            demo: true,
        })
    })
}

/// A planned whole-blade scan (`lieplan.Scan` wraps it).
#[pyclass(frozen, module = "lieplan._native")]
struct NativeScan {
    scan: lieplan::Scan,
    file: PathBuf,
}

#[pymethods]
impl NativeScan {
    /// The scan made ready to stream (`lieplan.Streamer`), without a folder.
    fn streamer(&self, py: Python<'_>) -> PyResult<crate::streaming::NativeStreamer> {
        crate::streaming::NativeStreamer::of(py, || lieplan::stream::Streamer::of_scan(&self.scan))
    }

    fn summary_json(&self, py: Python<'_>) -> PyResult<String> {
        summary_json(py, || serde_json::to_string(self.scan.summary()))
    }

    /// The printed summary of `lieplan scan`.
    fn summary_text(&self) -> String {
        self.scan.summary().to_string()
    }

    /// The arrays; `phase` as codes into `phases()`.
    fn ticks<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let with_joints = self.scan.setup().robot.is_some();
        detached(py, || {
            TickArrays::collect(self.scan.ticks(), self.scan.len(), with_joints)
        })?
        .into_dict(py)
    }

    /// The names of the phase codes, in code order.
    #[staticmethod]
    fn phases() -> Vec<&'static str> {
        lieplan::Phase::ALL.iter().map(|p| p.name()).collect()
    }

    fn write(&self, py: Python<'_>, dir: PathBuf, report: bool) -> PyResult<Vec<PathBuf>> {
        detached(py, || {
            let options = WriteOptions {
                report,
                ..WriteOptions::default()
            };
            self.scan
                .write(&dir, &options)
                .map_err(|e| blamed(e, &self.file, &dir))
        })
    }
}

#[pyfunction]
#[pyo3(signature = (kind, value, base_dir=None))]
fn scan(
    py: Python<'_>,
    kind: &str,
    value: String,
    base_dir: Option<PathBuf>,
) -> PyResult<NativeScan> {
    let (scan, file) = configured(py, (kind, value, base_dir), |source, file| {
        let config = ScanConfig::parse(&source.text()?, file)?;
        Ok(lieplan::Scan::new(&config)?)
    })?;
    Ok(NativeScan { scan, file })
}

/// The quantised trapezoid or s-curve: (n, n_accel, n_cruise, t, s, v, l).
type ProfileArrays = (u64, u64, u64, Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>);

#[pyfunction]
#[pyo3(signature = (length_mm, max_velocity_mm_s, max_acceleration_mm_s2, period_s, max_jerk_mm_s3=None))]
#[allow(clippy::type_complexity)]
fn profile<'py>(
    py: Python<'py>,
    length_mm: f64,
    max_velocity_mm_s: f64,
    max_acceleration_mm_s2: f64,
    period_s: f64,
    max_jerk_mm_s3: Option<f64>,
) -> PyResult<(
    u64,
    u64,
    u64,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
)> {
    let (n, n_accel, n_cruise, t, s, v, l): ProfileArrays = detached(py, || {
        // a jerk limit plans the library's s-curve (src/profile/scurve.rs)
        let limits = Limits {
            period_s,
            max_velocity_mm_s,
            max_acceleration_mm_s2,
            max_jerk_mm_s3,
        };
        let p = Profile::new(length_mm, &limits).map_err(|e| Error::from(e).to_string())?;
        let ticks = 0..=p.n();
        Ok((
            p.n(),
            p.n_accel,
            p.n_cruise,
            ticks.clone().map(|k| k as f64 * p.period_s).collect(),
            ticks.clone().map(|k| p.distance_mm(k)).collect(),
            ticks.clone().map(|k| p.speed_mm_s(k)).collect(),
            ticks.map(|k| p.fraction(k)).collect(),
        ))
    })?;
    Ok((
        n,
        n_accel,
        n_cruise,
        PyArray1::from_vec(py, t),
        PyArray1::from_vec(py, s),
        PyArray1::from_vec(py, v),
        PyArray1::from_vec(py, l),
    ))
}

/// Panics inside the library, on purpose: the tests check that it becomes `lieplan.Error`.
#[pyfunction]
fn _panic_for_tests(py: Python<'_>) -> PyResult<()> {
    detached(py, || -> Result<(), Refusal> {
        panic!("a panic raised on purpose by the tests")
    })
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<NativePlan>()?;
    m.add_class::<NativeScan>()?;
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add_function(wrap_pyfunction!(scan, m)?)?;
    m.add_function(wrap_pyfunction!(demo_plan, m)?)?;
    m.add_function(wrap_pyfunction!(profile, m)?)?;
    m.add_function(wrap_pyfunction!(_panic_for_tests, m)?)?;
    Ok(())
}
