//! `lieplan.plan`, `lieplan.scan`, `lieplan.demo` and `lieplan.profile`: the library's
//! planners called on a config, their ticks as one float64 array per CSV column.

use std::path::{Path, PathBuf};

use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use lieplan::io::config::{Config, ConfigError};
use lieplan::profile::{Limits, Profile};
use lieplan::scan::ScanConfig;
use lieplan::{demo, Error, FileNames, Method, PlanConfig, ScanTick, Tick, WriteOptions};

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

/// One array per column, in the CSV's order.
#[derive(Default)]
struct Columns {
    names: Vec<&'static str>,
    floats: Vec<Vec<f64>>,
}

impl Columns {
    fn new(names: &[&'static str], n: usize) -> Columns {
        Columns {
            names: names.to_vec(),
            floats: names.iter().map(|_| Vec::with_capacity(n)).collect(),
        }
    }

    fn push(&mut self, row: impl IntoIterator<Item = f64>) {
        for (column, v) in self.floats.iter_mut().zip(row) {
            column.push(v);
        }
    }

    fn into_dict<'py>(self, py: Python<'py>, dict: &Bound<'py, PyDict>) -> PyResult<()> {
        for (name, values) in self.names.into_iter().zip(self.floats) {
            dict.set_item(name, PyArray1::from_vec(py, values))?;
        }
        Ok(())
    }
}

fn header(csv: &'static str) -> Vec<&'static str> {
    csv.trim_end().split(',').collect()
}

/// The arrays of a plan's ticks: `k` (int64) and the trajectory's float columns, `rotation`
/// (n,3,3), and with joints `joints` (n,6) and the joints.csv columns.
struct PlanArrays {
    k: Vec<i64>,
    trajectory: Columns,
    rotation: Vec<f64>,
    joints: Option<(Vec<f64>, Columns)>,
}

fn plan_arrays(ticks: impl Iterator<Item = Tick>, n: usize, with_joints: bool) -> PlanArrays {
    let names = header(lieplan::io::csv::TRAJECTORY_HEADER);
    let mut trajectory = Columns::new(&names[1..], n);
    let joint_names = header(lieplan::io::csv::JOINTS_HEADER);
    let mut joints = with_joints.then(|| {
        (
            Vec::with_capacity(6 * n),
            Columns::new(&joint_names[2..], n),
        )
    });
    let mut k = Vec::with_capacity(n);
    let mut rotation = Vec::with_capacity(9 * n);
    for t in ticks {
        k.push(t.k as i64);
        let r = t.rotation.iter().flatten().copied();
        rotation.extend(r.clone());
        trajectory.push(
            [t.t_s, t.s_mm, t.v_mm_s, t.l]
                .into_iter()
                .chain(t.position_mm)
                .chain(r)
                .chain(t.quaternion_wxyz)
                .chain(t.rotation_vector_rad)
                .chain(t.angular_velocity_rad_s),
        );
        if let (Some((q, columns)), Some(j)) = (joints.as_mut(), t.joints_rad) {
            q.extend(j);
            let zero = [0.0; 6];
            columns.push(
                j.into_iter()
                    .chain(t.joint_velocities_rad_s.unwrap_or(zero))
                    .chain(t.joint_accelerations_rad_s2.unwrap_or(zero)),
            );
        }
    }
    PlanArrays {
        k,
        trajectory,
        rotation,
        joints,
    }
}

fn plan_dict<'py>(py: Python<'py>, a: PlanArrays) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(py);
    let n = a.k.len();
    dict.set_item("k", PyArray1::from_vec(py, a.k))?;
    a.trajectory.into_dict(py, &dict)?;
    dict.set_item(
        "rotation",
        PyArray1::from_vec(py, a.rotation).reshape([n, 3, 3])?,
    )?;
    if let Some((q, columns)) = a.joints {
        dict.set_item("joints", PyArray1::from_vec(py, q).reshape([n, 6])?)?;
        columns.into_dict(py, &dict)?;
    }
    Ok(dict)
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
        detached(py, || {
            serde_json::to_string(self.plan.summary()).map_err(|e| e.to_string())
        })
    }

    /// The arrays of the plan's own method, with the joints when a robot follows it.
    fn ticks<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let with_joints = self.plan.setup().robot.is_some();
        let a = detached(py, || {
            let mut ticks = self.plan.ticks();
            let a = plan_arrays(ticks.by_ref(), self.plan.len(), with_joints);
            match ticks.error() {
                Some(e) => Err(format!("the ticks stopped: {e}")),
                None => Ok(a),
            }
        })?;
        plan_dict(py, a)
    }

    /// The arrays of a method the plan compares (no joints).
    fn rival<'py>(&self, py: Python<'py>, method: &str) -> PyResult<Bound<'py, PyDict>> {
        let a = detached(py, || {
            let method: Method = method
                .parse()
                .map_err(|e: lieplan::plan::UnknownMethod| e.to_string())?;
            let mut ticks = self
                .plan
                .rival_ticks(method)
                .map_err(|e| blamed(e, &self.file, Path::new(".")))?;
            let a = plan_arrays(ticks.by_ref(), self.plan.len(), false);
            match ticks.error() {
                Some(e) => Err(format!("the ticks stopped: {e}")),
                None => Ok(a),
            }
        })?;
        plan_dict(py, a)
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
    detached(py, || {
        let source = Source::new(kind, value, base_dir)?;
        let file = source.file();
        let no_out = Path::new(".");
        let config = match &source {
            Source::File(p) => PlanConfig::read(p),
            Source::Text { text, base_dir, .. } => Config::parse(text, &file)
                .map(|config| PlanConfig {
                    config,
                    source: file.clone(),
                    base_dir: base_dir.clone(),
                    points: None,
                })
                .map_err(Into::into),
        }
        .map_err(|e| blamed(e, &file, no_out))?;
        let plan = lieplan::Plan::new(&config).map_err(|e| blamed(e, &file, no_out))?;
        Ok(NativePlan {
            plan,
            file,
            demo: false,
        })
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

/// The arrays of a scan: `k`, `section` (int64), `phase` (codes into [`PHASES`]), the float
/// columns, `rotation` and with a robot `joints`.
struct ScanArrays {
    k: Vec<i64>,
    section: Vec<i64>,
    phase: Vec<u8>,
    floats: Columns,
    rotation: Vec<f64>,
    joints: Option<(Vec<f64>, Columns)>,
}

fn scan_arrays(ticks: impl Iterator<Item = ScanTick>, n: usize, with_joints: bool) -> ScanArrays {
    let names = header(lieplan::io::csv::SCAN_HEADER);
    let mut floats = Columns::new(&[&names[1..2], &names[4..]].concat(), n);
    let joint_names = header(lieplan::io::csv::SCAN_JOINT_COLUMNS.trim_start_matches(','));
    let mut joints =
        with_joints.then(|| (Vec::with_capacity(6 * n), Columns::new(&joint_names, n)));
    let mut a = ScanArrays {
        k: Vec::with_capacity(n),
        section: Vec::with_capacity(n),
        phase: Vec::with_capacity(n),
        floats: Columns::default(),
        rotation: Vec::with_capacity(9 * n),
        joints: None,
    };
    for t in ticks {
        a.k.push(t.k as i64);
        a.section.push(t.section);
        a.phase.push(
            lieplan::Phase::ALL
                .iter()
                .position(|p| *p == t.phase)
                .unwrap_or(0) as u8,
        );
        let r = t.rotation.iter().flatten().copied();
        a.rotation.extend(r.clone());
        floats.push(
            [t.t_s]
                .into_iter()
                .chain(t.position_mm)
                .chain(r)
                .chain(t.quaternion_wxyz)
                .chain([t.track_mm, t.track_mm_s, t.rotary_deg, t.rotary_deg_s]),
        );
        if let (Some((q, columns)), Some(j)) = (joints.as_mut(), t.joints_rad) {
            q.extend(j);
            columns.push(j);
        }
    }
    a.floats = floats;
    a.joints = joints;
    a
}

#[pymethods]
impl NativeScan {
    fn summary_json(&self, py: Python<'_>) -> PyResult<String> {
        detached(py, || {
            serde_json::to_string(self.scan.summary()).map_err(|e| e.to_string())
        })
    }

    /// The printed summary of `lieplan scan`.
    fn summary_text(&self) -> String {
        self.scan.summary().to_string()
    }

    /// The arrays; `phase` as codes into `phases()`.
    fn ticks<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let with_joints = self.scan.setup().robot.is_some();
        let a = detached(py, || {
            let mut ticks = self.scan.ticks();
            let a = scan_arrays(ticks.by_ref(), self.scan.len(), with_joints);
            match ticks.error() {
                Some(e) => Err(format!("the ticks stopped: {e}")),
                None => Ok(a),
            }
        })?;
        let dict = PyDict::new(py);
        let n = a.k.len();
        dict.set_item("k", PyArray1::from_vec(py, a.k))?;
        dict.set_item("section", PyArray1::from_vec(py, a.section))?;
        dict.set_item("phase", PyArray1::from_vec(py, a.phase))?;
        a.floats.into_dict(py, &dict)?;
        dict.set_item(
            "rotation",
            PyArray1::from_vec(py, a.rotation).reshape([n, 3, 3])?,
        )?;
        if let Some((q, columns)) = a.joints {
            dict.set_item("joints", PyArray1::from_vec(py, q).reshape([n, 6])?)?;
            columns.into_dict(py, &dict)?;
        }
        Ok(dict)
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
    detached(py, || {
        let source = Source::new(kind, value, base_dir)?;
        let file = source.file();
        let no_out = Path::new(".");
        let text = source.text().map_err(|e| blamed(e, &file, no_out))?;
        let config = ScanConfig::parse(&text, &file).map_err(|e| blamed(e, &file, no_out))?;
        let scan = lieplan::Scan::new(&config).map_err(|e| blamed(e, &file, no_out))?;
        Ok(NativeScan { scan, file })
    })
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
