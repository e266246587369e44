//! A plan's config turned into what the planner needs: the points read and fitted, the poses
//! checked, the methods, the limits and the robot built. Paths in the config are relative to
//! the config's folder; every refusal names the file and line or the key at fault.

use std::path::{Path, PathBuf};

use nalgebra::{Rotation3, Vector3};

use crate::io::config::{Config, FitRules, KeyErrors, PathConfig, SlowdownKind};
use crate::io::summary::{FitSummary, OutlierLines};
use crate::orientation::Methods;
use crate::path::{self, Curve, FitKind, FitReport, FitSpec, PathError, Section};
use crate::profile::Limits;
use crate::robot::Robot;

use super::PlanError;

/// A plan's configuration: the checked TOML plus where it came from.
///
/// ```
/// use lieplan::PlanConfig;
/// let text = r#"
/// [motion]
/// period_s = 0.001
/// max_velocity_mm_s = 100.0
/// max_acceleration_mm_s2 = 100.0
/// [path]
/// line = { from_mm = [0.0, 0.0, 0.0], to_mm = [100.0, 0.0, 0.0] }
/// [orientation]
/// method = "lie-algebra"
/// start = { euler_xyz_deg = [180.0, 0.0, 0.0] }
/// end = { euler_xyz_deg = [180.0, 20.0, 0.0] }
/// "#;
/// let config = PlanConfig::from_toml_str(text, ".").unwrap();
/// assert!(PlanConfig::from_toml_str("[motion]\nperiod = 1", ".").is_err());
/// # let _ = config;
/// ```
#[derive(Debug, Clone)]
pub struct PlanConfig {
    /// The parsed config.
    pub config: Config,
    /// What errors name as the config's file.
    pub source: PathBuf,
    /// The folder `path.points` is relative to.
    pub base_dir: PathBuf,
    /// Points given in memory instead of `path.points` (the demo's built-in laser points).
    pub points: Option<Vec<Vector3<f64>>>,
}

impl PlanConfig {
    /// Reads a config file; its point file is relative to the file's folder.
    ///
    /// # Errors
    /// The file cannot be read, or is not valid TOML of the config's keys (file, line and
    /// column named).
    pub fn read(path: impl AsRef<Path>) -> Result<PlanConfig, PlanError> {
        let path = path.as_ref();
        Ok(PlanConfig {
            config: Config::read(path)?,
            source: path.to_path_buf(),
            base_dir: path.parent().unwrap_or(Path::new(".")).to_path_buf(),
            points: None,
        })
    }

    /// The same from text; point files are relative to `base_dir`, and errors name the text
    /// as `<toml text>` in that folder.
    pub fn from_toml_str(text: &str, base_dir: impl AsRef<Path>) -> Result<PlanConfig, PlanError> {
        let base_dir = base_dir.as_ref().to_path_buf();
        let source = base_dir.join("<toml text>");
        Ok(PlanConfig {
            config: Config::parse(text, &source)?,
            source,
            base_dir,
            points: None,
        })
    }

    /// A config built in memory, with its points given (`points` replaces `path.points`);
    /// `source` names it in errors.
    pub fn from_config(
        config: Config,
        source: impl Into<PathBuf>,
        points: Option<Vec<Vector3<f64>>>,
    ) -> PlanConfig {
        let source = source.into();
        PlanConfig {
            config,
            base_dir: source.parent().unwrap_or(Path::new(".")).to_path_buf(),
            source,
            points,
        }
    }
}

/// X_0 and X_N of a section, mm.
pub fn section_ends(section: &Section) -> (Vector3<f64>, Vector3<f64>) {
    (
        section.curve.point(section.u_start),
        section.curve.point(section.u_end),
    )
}

/// A config turned into what the planner needs: the points read and fitted, the poses checked,
/// the robot built.
#[derive(Debug, Clone)]
pub struct PlanSetup {
    /// The section of the curve planned, from its start to its end.
    pub section: Section,
    /// The fit of the points (`None` for a line).
    pub fit: Option<FitSummary>,
    /// Period and motion limits.
    pub limits: Limits,
    /// The start pose A_0.
    pub start: Rotation3<f64>,
    /// The end pose A_N.
    pub end: Rotation3<f64>,
    /// The method of the plan and its rivals.
    pub methods: Methods,
    /// The arm built from `[robot]`, if any.
    pub robot: Option<Robot>,
    /// `robot.auto_slow`: slow the plan down on a rate violation.
    pub auto_slow: bool,
    /// `motion.slowdown`.
    pub slowdown: SlowdownKind,
    /// The measured points the curve was fitted to (empty for a line), for the report.
    pub points: Vec<Vector3<f64>>,
    /// `path.points` as the config names it (`None` for a line or points given in memory).
    pub points_source: Option<String>,
    /// The config as planned, written as the folder's `config.toml` ([`Config::resolved`]:
    /// every default filled in, every input path as opened); `None` when the points were given
    /// in memory (the demo's), which no config file can name.
    pub resolved_config: Option<Config>,
}

impl PlanSetup {
    /// Checks and prepares `plan_config`: every key, the points read and fitted, the robot.
    /// The steps, in order: the limits, the end poses and the methods; the path (a line, or
    /// points read and fitted); the section between its ends; the robot.
    pub fn new(plan_config: &PlanConfig) -> Result<PlanSetup, PlanError> {
        let config = &plan_config.config;
        let errors = KeyErrors {
            file: plan_config.source.as_path(),
        };
        let limits = config.motion.limits(&errors)?;
        let orientation = &config.orientation;
        let start = orientation.start.rotation("orientation.start", &errors)?;
        let end = orientation.end.rotation("orientation.end", &errors)?;
        let methods = orientation.methods(&errors)?;
        let PathCurve {
            curve,
            report,
            points,
            first,
            outliers,
        } = path_curve(plan_config, &errors)?;
        let (section, fit) = section_of(curve, report, outliers, &config.path, first, &errors)?;
        let (robot, auto_slow) = match &config.robot {
            Some(rc) => {
                let robot = Robot::from_config_in(rc, &plan_config.base_dir)
                    .map_err(|e| errors.at("robot", e.to_string()))?;
                let auto_slow = robot.auto_slow();
                (Some(robot), auto_slow)
            }
            None => (None, false),
        };
        Ok(PlanSetup {
            section,
            fit,
            limits,
            start,
            end,
            methods,
            robot,
            auto_slow,
            slowdown: config.motion.slowdown.unwrap_or_default(),
            points,
            points_source: config.path.points.clone(),
            resolved_config: plan_config
                .points
                .is_none()
                .then(|| config.resolved(&plan_config.base_dir)),
        })
    }
}

/// `v` as a vector, refused unless every entry is finite and within
/// ±[`tol::MAX_ABS_COORDINATE_MM`] (naming `key`).
fn finite_vec3(errors: &KeyErrors<'_>, key: &str, v: &[f64; 3]) -> Result<Vector3<f64>, PlanError> {
    if !v.iter().all(|x| x.is_finite()) {
        return Err(errors
            .at(key, format!("values must be finite, got {v:?}"))
            .into());
    }
    if v.iter()
        .any(|x| x.abs() > crate::tol::MAX_ABS_COORDINATE_MM)
    {
        return Err(errors
            .at(key, format!("values must be within ±1e9, got {v:?}"))
            .into());
    }
    Ok(Vector3::from(*v))
}

/// A path error at `key`.
fn path_err(errors: &KeyErrors<'_>, key: &str, e: PathError) -> PlanError {
    errors.at(key, e.to_string()).into()
}

/// `path.fit` and its keys as a [`FitSpec`], checked before any file is read.
fn fit_spec(pc: &PathConfig, errors: &KeyErrors<'_>) -> Result<FitSpec, PlanError> {
    Ok(pc.fit_keys().spec(
        FitRules {
            kinds: &FitKind::OF_POINTS,
            why: "",
            default_degree: crate::io::config::fit::PLAN_DEFAULT_DEGREE,
        },
        errors,
    )?)
}

/// What the path section of a config gives: the curve, the measured points it was fitted to
/// (empty for a line), and the point whose nearer end of the curve is X_0 by default.
struct PathCurve {
    curve: Curve,
    /// How well it fits its points, with the rejection.
    report: FitReport,
    points: Vec<Vector3<f64>>,
    first: Option<Vector3<f64>>,
    /// The fit's outliers and suspects, by file line.
    outliers: OutlierLines,
}

/// The path's curve, the measured points it was fitted to (empty for a line) and the point
/// whose nearer end is X_0 by default: `path.line` (its `from_mm`), or the points (given in
/// memory, or read from `path.points`; the first of them) fitted as `path.fit` says.
fn path_curve(plan_config: &PlanConfig, errors: &KeyErrors<'_>) -> Result<PathCurve, PlanError> {
    let pc = &plan_config.config.path;
    match (&pc.line, &pc.points, &plan_config.points) {
        (Some(_), Some(_), _) | (Some(_), None, Some(_)) => Err(errors
            .at("path", "give either points or line, not both")
            .into()),
        (Some(line), None, None) => {
            for (key, given) in [
                ("fit", pc.fit.is_some()),
                ("degree", pc.degree.is_some()),
                ("axis", pc.axis.is_some()),
                ("noise_mm", pc.noise_mm.is_some()),
                ("smoothing", pc.smoothing.is_some()),
                ("outlier_threshold", pc.outlier_threshold.is_some()),
                ("max_rejected_fraction", pc.max_rejected_fraction.is_some()),
                ("closed", pc.closed.is_some()),
            ] {
                if given {
                    return Err(errors
                        .at(
                            format!("path.{key}"),
                            "applies to point files, not to a line",
                        )
                        .into());
                }
            }
            let from = finite_vec3(errors, "path.line.from_mm", &line.from_mm)?;
            let to = finite_vec3(errors, "path.line.to_mm", &line.to_mm)?;
            let curve = path::line(from, to).map_err(|e| path_err(errors, "path.line", e))?;
            // no measured points; `from` stands for the file's first point: X_0 by default
            Ok(PathCurve {
                report: curve.fit_report(),
                curve,
                points: Vec::new(),
                first: Some(from),
                outliers: OutlierLines::default(),
            })
        }
        (_, file, given) => {
            let spec = fit_spec(pc, errors)?;
            let (points, lines) = match (given, file) {
                (Some(p), _) => (p.clone(), (1..=p.len()).collect()),
                (None, Some(name)) => {
                    let set = crate::io::points::read_points(&plan_config.base_dir.join(name))
                        .map_err(|e| errors.points_file::<PlanError>("path.points", e))?;
                    // refuse too few distinct points here, where the file and its lines are
                    // known, rather than later in the fit
                    let what = match spec {
                        FitSpec::Polynomial { degree, .. } => {
                            format!("a degree-{degree} polynomial")
                        }
                        other => format!("a {}", other.kind()),
                    };
                    set.require_distinct(spec.min_points(), &what)?;
                    (set.points, set.lines)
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
            let fitted = path::fit_points(&points, &spec).map_err(|e| {
                if let Some(lambda) = path::too_smooth(&e, &spec) {
                    return errors
                        .at("path.smoothing", path::too_smooth_message(lambda, &e))
                        .into();
                }
                if path::threshold_at_fault(&e).is_some() {
                    return path_err(errors, "path.outlier_threshold", e);
                }
                if path::rejection_at_fault(&e) {
                    // the keys that let the points pass, and the file whose points they are
                    let file = match &pc.points {
                        Some(name) if !name.is_empty() => {
                            format!("\"{}\": ", crate::quote::quoted(name))
                        }
                        _ => String::new(),
                    };
                    return errors
                        .at(
                            "path.outlier_threshold, path.max_rejected_fraction",
                            format!("{file}{e}"),
                        )
                        .into();
                }
                match &pc.points {
                    Some(name) if !name.is_empty() => {
                        path_err(errors, &format!("path.points (\"{name}\")"), e)
                    }
                    _ => path_err(errors, "path.points", e),
                }
            })?;
            let outliers = OutlierLines::of(&fitted.rejection, &lines);
            let first = points.first().copied();
            Ok(PathCurve {
                report: fitted.report(),
                curve: fitted.curve,
                points,
                first,
                outliers,
            })
        }
    }
}

/// The scanned section of `curve` between `path.start_mm` and `path.end_mm` (default: from the
/// end nearer `first`, the first measured point), and the summary's `fit` entry.
fn section_of(
    curve: Curve,
    report: FitReport,
    outliers: OutlierLines,
    pc: &PathConfig,
    first: Option<Vector3<f64>>,
    errors: &KeyErrors<'_>,
) -> Result<(Section, Option<FitSummary>), PlanError> {
    let start_mm = pc
        .start_mm
        .as_ref()
        .map(|v| finite_vec3(errors, "path.start_mm", v))
        .transpose()?;
    let end_mm = pc
        .end_mm
        .as_ref()
        .map(|v| finite_vec3(errors, "path.end_mm", v))
        .transpose()?;
    let (u0, u1) = curve.domain();
    let curve_length_mm = curve.arc_length(u0, u1).abs();
    let section =
        Section::new(curve, start_mm, end_mm, first).map_err(|e| path_err(errors, "path", e))?;
    let (x0, xn) = section_ends(&section);
    let fit = Some(FitSummary::new(
        &report,
        outliers,
        curve_length_mm,
        section.length_mm,
        [x0.x, x0.y, x0.z],
        [xn.x, xn.y, xn.z],
    ));
    Ok((section, fit))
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
