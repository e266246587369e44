//! The TOML config of `lieplan plan` (README, "Config"): unknown keys are refused, and every
//! error names the file and line, or the key and the value at fault.

use std::path::{Path, PathBuf};

use nalgebra::{Matrix3, Rotation3, Vector3};
use serde::{Deserialize, Serialize};

use crate::plan::{Method, Methods};
use crate::profile::Limits;
use crate::robot::RobotConfig;
use crate::{so3, tol};

/// A config that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file cannot be read.
    #[error("{file}: cannot read: {source}")]
    Read {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// TOML syntax, a missing or unknown key, or a value of the wrong type.
    #[error("{file}:{line}:{column}: {message}")]
    Syntax {
        file: PathBuf,
        line: usize,
        column: usize,
        message: String,
    },
    /// A key whose value is not acceptable.
    #[error("{file}: {key}: {message}")]
    Value {
        file: PathBuf,
        key: String,
        message: String,
    },
}

/// `[motion]`: the limits of the quantised trapezoid or s-curve.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MotionConfig {
    /// Controller period T, s.
    pub period_s: f64,
    /// Speed limit along the path, mm/s.
    pub max_velocity_mm_s: f64,
    /// Acceleration limit along the path, mm/s².
    pub max_acceleration_mm_s2: f64,
    /// "trapezoid" (default) or "s-curve".
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub profile: Option<ProfileKind>,
    /// Jerk limit along the path, mm/s³: required by (and only for) the s-curve.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_jerk_mm_s3: Option<f64>,
    /// How auto_slow slows the motion: "local" (default) or "whole-line".
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slowdown: Option<SlowdownKind>,
}

/// `motion.slowdown`: how a motion that breaks a limit is slowed.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum SlowdownKind {
    /// Only where the path needs it: a speed limit along the path from every constraint and
    /// the time-optimal profile under it (`profile/local.rs`).
    #[default]
    Local,
    /// The whole motion (a plan, or a scan line) uniformly slower: the speed limit scaled by
    /// one factor, the acceleration by its square (the rule before `local`, kept for
    /// comparison).
    WholeLine,
}

impl SlowdownKind {
    /// The name as the config writes it.
    pub fn name(&self) -> &'static str {
        match self {
            SlowdownKind::Local => "local",
            SlowdownKind::WholeLine => "whole-line",
        }
    }
}

/// `motion.profile`.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum ProfileKind {
    /// The paper's quantised trapezoid (eqs. 16-21).
    Trapezoid,
    /// The seven-phase jerk-limited profile, quantised the same way (`profile/scurve.rs`).
    SCurve,
}

/// The fit axis of a polynomial: a vector, or "x", "y", "z".
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(untagged)]
pub enum AxisConfig {
    /// A direction (need not be unit).
    Vector(#[serde(deserialize_with = "crate::exact::array")] [f64; 3]),
    /// A coordinate axis by name.
    Name(String),
}

impl AxisConfig {
    /// The fit axis as a vector: a given one (refused unless finite) or the named coordinate
    /// axis; `key` (`path.axis`, `sections.axis`) names it in errors. One parser for plan and
    /// scan configs.
    pub fn direction(
        &self,
        key: &str,
        errors: &KeyErrors<'_>,
    ) -> Result<Vector3<f64>, ConfigError> {
        match self {
            AxisConfig::Vector(v) if v.iter().all(|x| x.is_finite()) => Ok(Vector3::from(*v)),
            AxisConfig::Vector(v) => {
                Err(errors.at(key, format!("values must be finite, got {v:?}")))
            }
            AxisConfig::Name(n) => match n.as_str() {
                "x" => Ok(Vector3::x()),
                "y" => Ok(Vector3::y()),
                "z" => Ok(Vector3::z()),
                other => Err(errors.at(
                    key,
                    format!("must be \"x\", \"y\", \"z\" or [x, y, z], got \"{other}\""),
                )),
            },
        }
    }
}

/// A straight path given by its ends.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LineConfig {
    /// X_0, mm.
    #[serde(deserialize_with = "crate::exact::array")]
    pub from_mm: [f64; 3],
    /// X_N, mm.
    #[serde(deserialize_with = "crate::exact::array")]
    pub to_mm: [f64; 3],
}

/// `[path]`: the scan curve, from a point file or a line.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct PathConfig {
    /// The point file, relative to the config file.
    pub points: Option<String>,
    /// "polynomial" | "smoothing-spline" | "spline" | "polyline".
    pub fit: Option<String>,
    /// Polynomial degree, 1 to 5.
    pub degree: Option<u32>,
    /// Polynomial fit axis; default the points' principal direction.
    pub axis: Option<AxisConfig>,
    /// "smoothing-spline" only: the laser's noise, mm; λ is chosen so that the residual rms
    /// equals it (`path::Smoothing::Noise`).
    pub noise_mm: Option<f64>,
    /// "smoothing-spline" only: "auto" (generalised cross-validation, the default) or λ, mm³.
    pub smoothing: Option<crate::io::fit_config::SmoothingConfig>,
    /// Robust standard deviations beyond which a point is rejected (default 6), or "off".
    pub outlier_threshold: Option<crate::io::fit_config::ThresholdConfig>,
    /// Refuse the fit if more than this fraction of the points are rejected (default 0.05).
    pub max_rejected_fraction: Option<f64>,
    /// The profile goes all round (default false): the closing chord joins the last point to
    /// the first and the fit is periodic, C² across that seam ("smoothing-spline", "spline", "polyline";
    /// a polynomial is refused). A last point repeating the first is dropped.
    pub closed: Option<bool>,
    /// The curve point nearest this becomes X_0, mm.
    #[serde(default, deserialize_with = "crate::exact::option_array")]
    pub start_mm: Option<[f64; 3]>,
    /// The curve point nearest this becomes X_N, mm.
    #[serde(default, deserialize_with = "crate::exact::option_array")]
    pub end_mm: Option<[f64; 3]>,
    /// Instead of points: a straight line.
    pub line: Option<LineConfig>,
}

/// A pose given in one of four ways.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct PoseConfig {
    /// Rotation matrix, row by row; checked and projected onto SO(3).
    #[serde(default, deserialize_with = "crate::exact::option_matrix")]
    pub matrix: Option<[[f64; 3]; 3]>,
    /// X-Y-Z Euler angles (eq. 18), degrees.
    #[serde(default, deserialize_with = "crate::exact::option_array")]
    pub euler_xyz_deg: Option<[f64; 3]>,
    /// Unit quaternion (w, x, y, z).
    #[serde(default, deserialize_with = "crate::exact::option_array")]
    pub quaternion_wxyz: Option<[f64; 4]>,
    /// Rotation vector, rad.
    #[serde(default, deserialize_with = "crate::exact::option_array")]
    pub rotation_vector: Option<[f64; 3]>,
}

/// `[orientation]`.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OrientationConfig {
    /// lie-algebra | geodesic | euler-xyz.
    pub method: String,
    /// A_0.
    pub start: PoseConfig,
    /// A_N.
    pub end: PoseConfig,
    /// Rivals planned on the same ticks and compared.
    #[serde(default)]
    pub compare: Vec<String>,
}

/// The whole config file.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Config {
    pub motion: MotionConfig,
    pub path: PathConfig,
    pub orientation: OrientationConfig,
    pub robot: Option<RobotConfig>,
}

/// 1-based line and column of a byte offset.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text.as_bytes()[..offset];
    let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
    let column = offset
        - before
            .iter()
            .rposition(|&b| b == b'\n')
            .map_or(0, |p| p + 1)
        + 1;
    (line, column)
}

/// Parses TOML text into `T`; syntax errors, unknown or missing keys and wrong types name
/// `file`, the line and the column.
pub fn parse_toml<T: serde::de::DeserializeOwned>(
    text: &str,
    file: &Path,
) -> Result<T, ConfigError> {
    toml::from_str(text).map_err(|e| {
        let (line, column) = e.span().map_or((1, 1), |s| line_column(text, s.start));
        ConfigError::Syntax {
            file: file.to_path_buf(),
            line,
            column,
            message: e.message().trim().to_string(),
        }
    })
}

/// Reads a TOML file and parses it into `T` (see [`parse_toml`]).
pub fn read_toml<T: serde::de::DeserializeOwned>(file: &Path) -> Result<T, ConfigError> {
    let text = std::fs::read_to_string(file).map_err(|source| ConfigError::Read {
        file: file.to_path_buf(),
        source,
    })?;
    parse_toml(&text, file)
}

/// Which of lieplan's two configs some TOML text looks like, by its top-level tables.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConfigKind {
    /// `lieplan plan`: `[path]`, `[orientation]`.
    Plan,
    /// `lieplan scan`: `[sections]`, `[probe]`.
    Scan,
}

impl ConfigKind {
    /// The kind `text` looks like, when its top-level tables say so unambiguously.
    pub fn of(text: &str) -> Option<ConfigKind> {
        let table: toml::Table = toml::from_str(text).ok()?;
        let has = |k: &str| table.contains_key(k);
        let plan = has("path") || has("orientation");
        let scan = has("sections") || has("probe");
        match (plan, scan) {
            (true, false) => Some(ConfigKind::Plan),
            (false, true) => Some(ConfigKind::Scan),
            _ => None,
        }
    }
}

/// A parse error of `text` as a config of kind `wanted`, with a hint when the text is the
/// other kind of config (a scan config given to `lieplan plan`, or the reverse).
pub fn with_kind_hint(error: ConfigError, text: &str, wanted: ConfigKind) -> ConfigError {
    let hint = match (wanted, ConfigKind::of(text)) {
        (ConfigKind::Plan, Some(ConfigKind::Scan)) => {
            "this looks like a scan config: use `lieplan scan`"
        }
        (ConfigKind::Scan, Some(ConfigKind::Plan)) => {
            "this looks like a plan config: use `lieplan plan`"
        }
        _ => return error,
    };
    match error {
        ConfigError::Syntax {
            file,
            line,
            column,
            message,
        } => ConfigError::Syntax {
            file,
            line,
            column,
            message: format!("{message} ({hint})"),
        },
        other => other,
    }
}

impl Config {
    /// Parses config text; `file` names it in errors.
    pub fn parse(text: &str, file: &Path) -> Result<Config, ConfigError> {
        parse_toml(text, file).map_err(|e| with_kind_hint(e, text, ConfigKind::Plan))
    }

    /// Reads and parses a config file.
    pub fn read(file: &Path) -> Result<Config, ConfigError> {
        let text = std::fs::read_to_string(file).map_err(|source| ConfigError::Read {
            file: file.to_path_buf(),
            source,
        })?;
        Config::parse(&text, file)
    }
}

/// Builds key errors for one config file.
pub struct KeyErrors<'a> {
    /// The config file.
    pub file: &'a Path,
}

impl KeyErrors<'_> {
    /// An error at `key`.
    pub fn at(&self, key: impl Into<String>, message: impl Into<String>) -> ConfigError {
        ConfigError::Value {
            file: self.file.to_path_buf(),
            key: key.into(),
            message: message.into(),
        }
    }
}

impl PathConfig {
    /// The fit keys, for [`crate::io::fit_config::FitKeys::spec`].
    pub fn fit_keys(&self) -> crate::io::fit_config::FitKeys<'_> {
        crate::io::fit_config::FitKeys {
            table: "path",
            fit: self.fit.as_deref(),
            degree: self.degree,
            axis: self.axis.as_ref(),
            noise_mm: self.noise_mm,
            smoothing: self.smoothing.as_ref(),
            outlier_threshold: self.outlier_threshold.as_ref(),
            max_rejected_fraction: self.max_rejected_fraction,
            closed: self.closed,
        }
    }
}

impl MotionConfig {
    /// The profile limits, each checked finite and > 0 (the error names the key).
    pub fn limits(&self, errors: &KeyErrors<'_>) -> Result<Limits, ConfigError> {
        for (key, value) in [
            ("motion.period_s", self.period_s),
            ("motion.max_velocity_mm_s", self.max_velocity_mm_s),
            ("motion.max_acceleration_mm_s2", self.max_acceleration_mm_s2),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(errors.at(key, format!("must be a finite number > 0, got {value}")));
            }
        }
        if self.period_s > tol::MAX_PERIOD_S {
            return Err(errors.at(
                "motion.period_s",
                format!(
                    "must be at most {} s, got {}",
                    tol::MAX_PERIOD_S,
                    self.period_s
                ),
            ));
        }
        let max_jerk_mm_s3 = match (self.profile, self.max_jerk_mm_s3) {
            (None | Some(ProfileKind::Trapezoid), None) => None,
            (None | Some(ProfileKind::Trapezoid), Some(_)) => {
                return Err(errors.at(
                    "motion.max_jerk_mm_s3",
                    "applies to profile = \"s-curve\" only (the trapezoid's jerk is unbounded at its corners)",
                ))
            }
            (Some(ProfileKind::SCurve), None) => {
                return Err(errors.at(
                    "motion.max_jerk_mm_s3",
                    "is required with profile = \"s-curve\"",
                ))
            }
            (Some(ProfileKind::SCurve), Some(j)) if j.is_finite() && j > 0.0 => Some(j),
            (Some(ProfileKind::SCurve), Some(j)) => {
                return Err(errors.at(
                    "motion.max_jerk_mm_s3",
                    format!("must be a finite number > 0, got {j}"),
                ))
            }
        };
        Ok(Limits {
            period_s: self.period_s,
            max_velocity_mm_s: self.max_velocity_mm_s,
            max_acceleration_mm_s2: self.max_acceleration_mm_s2,
            max_jerk_mm_s3,
        })
    }
}

impl PoseConfig {
    /// The rotation, from exactly one of the four forms; `key` names it in errors.
    pub fn rotation(
        &self,
        key: &str,
        errors: &KeyErrors<'_>,
    ) -> Result<Rotation3<f64>, ConfigError> {
        let given = [
            self.matrix.is_some(),
            self.euler_xyz_deg.is_some(),
            self.quaternion_wxyz.is_some(),
            self.rotation_vector.is_some(),
        ]
        .iter()
        .filter(|&&g| g)
        .count();
        if given != 1 {
            return Err(errors.at(
                key,
                format!(
                    "give exactly one of matrix, euler_xyz_deg, quaternion_wxyz, rotation_vector ({given} given)"
                ),
            ));
        }
        let finite = |name: &str, xs: &[f64]| {
            if xs.iter().all(|x| x.is_finite()) {
                Ok(())
            } else {
                Err(errors.at(
                    format!("{key}.{name}"),
                    format!("values must be finite, got {xs:?}"),
                ))
            }
        };
        if let Some(m) = &self.matrix {
            let mat = Matrix3::from_fn(|r, c| m[r][c]);
            return so3::try_from_matrix(&mat, tol::USER_MATRIX_ORTHOGONALITY)
                .map_err(|e| errors.at(format!("{key}.matrix"), format!("{e}: {m:?}")));
        }
        if let Some(e) = &self.euler_xyz_deg {
            finite("euler_xyz_deg", e)?;
            if e.iter().any(|a| a.abs() > tol::MAX_ABS_ANGLE_DEG) {
                return Err(errors.at(
                    format!("{key}.euler_xyz_deg"),
                    format!("angles must be within ±1e6 deg, got {e:?}"),
                ));
            }
            return Ok(so3::from_euler_xyz(
                e[0].to_radians(),
                e[1].to_radians(),
                e[2].to_radians(),
            ));
        }
        if let Some(q) = &self.quaternion_wxyz {
            return so3::try_from_quaternion_wxyz(*q)
                .map_err(|e| errors.at(format!("{key}.quaternion_wxyz"), format!("{e}: {q:?}")));
        }
        let w = self.rotation_vector.unwrap_or_default();
        finite("rotation_vector", &w)?;
        let norm = Vector3::from(w).norm();
        if norm > tol::MAX_ABS_ROTATION_VECTOR_RAD {
            return Err(errors.at(
                format!("{key}.rotation_vector"),
                format!(
                    "its angle must be at most {:.6e} rad (1e6 deg), got {norm:e}",
                    tol::MAX_ABS_ROTATION_VECTOR_RAD
                ),
            ));
        }
        Ok(so3::exp(&Vector3::from(w)))
    }

    /// A pose given as a matrix, for configs that lieplan writes.
    pub fn from_rotation(r: &Rotation3<f64>) -> PoseConfig {
        let m = r.matrix();
        PoseConfig {
            matrix: Some([
                [m[(0, 0)], m[(0, 1)], m[(0, 2)]],
                [m[(1, 0)], m[(1, 1)], m[(1, 2)]],
                [m[(2, 0)], m[(2, 1)], m[(2, 2)]],
            ]),
            ..PoseConfig::default()
        }
    }
}

impl OrientationConfig {
    /// The primary method and the rivals, rivals deduplicated and without the primary.
    pub fn methods(&self, errors: &KeyErrors<'_>) -> Result<Methods, ConfigError> {
        let primary: Method = self
            .method
            .parse()
            .map_err(|e| errors.at("orientation.method", format!("{e}")))?;
        let mut rivals = Vec::new();
        for (i, name) in self.compare.iter().enumerate() {
            let m: Method = name
                .parse()
                .map_err(|e| errors.at(format!("orientation.compare[{i}]"), format!("{e}")))?;
            rivals.push(m);
        }
        Ok(Methods::new(primary, rivals))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_and_column_are_one_based() {
        assert_eq!(line_column("ab\ncd", 0), (1, 1));
        assert_eq!(line_column("ab\ncd", 4), (2, 2));
    }
}
