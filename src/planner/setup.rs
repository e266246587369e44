//! A plan's config turned into what the planner needs: the points read and fitted, the poses
//! checked, the methods, the limits and the robot built. Paths in the config are relative to
//! the config's folder; every refusal names the file and line or the key at fault.

use std::path::{Path, PathBuf};

use nalgebra::{Rotation3, Vector3};

use crate::io::config::Config;
use crate::io::summary::FitSummary;
use crate::path::Section;
use crate::plan::Methods;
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
    pub section: Section,
    pub fit: Option<FitSummary>,
    pub limits: Limits,
    pub start: Rotation3<f64>,
    pub end: Rotation3<f64>,
    pub methods: Methods,
    pub robot: Option<Robot>,
    pub auto_slow: bool,
    /// The measured points the curve was fitted to (empty for a line), for the report.
    pub points: Vec<Vector3<f64>>,
}

impl PlanSetup {
    /// Checks and prepares `plan_config`: every key, the points read and fitted, the robot.
    pub fn new(plan_config: &PlanConfig) -> Result<PlanSetup, PlanError> {
        let config = &plan_config.config;
        let file = plan_config.source.as_path();
        let points = plan_config.points.clone();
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
        let methods = config.orientation.methods(&errors)?;
        let pc = &config.path;
        let vec3 = |key: &str, v: &[f64; 3]| -> Result<Vector3<f64>, PlanError> {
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
            |key: &str, e: path::PathError| -> PlanError { errors.at(key, e.to_string()).into() };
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
                        let set = crate::io::points::read_points(&plan_config.base_dir.join(name))?;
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
        Ok(PlanSetup {
            section,
            fit,
            limits,
            start,
            end,
            methods,
            robot,
            auto_slow,
            points: measured,
        })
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
