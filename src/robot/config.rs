//! The `[robot]` section of the config and its validation.
//!
//! Units in the config are those of the key names: mm, deg, deg/s, deg/s². Conversion to the
//! library's units (mm, rad) happens in [`RobotConfig::resolve`]; conversion to the metres of
//! rs-opw-kinematics happens only where it is called.

use nalgebra::{Matrix3, Translation3};
use serde::{Deserialize, Serialize};

use std::path::Path;

use super::presets::{self, DatasheetLimits};
use super::urdf::{UrdfArm, UrdfError, UrdfSummary};
use super::RobotError;
use crate::{so3, tol};
use rs_opw_kinematics::parameters::opw_kinematics::Parameters;

/// Default singularity threshold on |q5|, deg: J4/J6 rates grow like 1/sin(q5), and at 5° they
/// are already about 11× the tool's angular rate.
pub const DEFAULT_SINGULARITY_THRESHOLD_DEG: f64 = 5.0;

/// `[robot]`: the arm, where it stands, the tool it carries, and its limits.
///
/// ```toml
/// [robot]
/// model = "irb2400_10"
/// base = { position_mm = [0.0, -900.0, 0.0], euler_xyz_deg = [0.0, 0.0, 90.0] }
/// tool = { position_mm = [0.0, 0.0, 150.0], euler_xyz_deg = [0.0, 0.0, 0.0] }
/// initial_joints_deg = [0.0, 0.0, 0.0, 0.0, 30.0, 0.0]
/// ```
///
/// Exactly one of `model`, `opw` and `urdf` must be given. `joint_limits_deg` and
/// `max_joint_velocity_deg_s` may be omitted for the presets that carry datasheet values
/// (see [`presets::PRESETS`]) and for a URDF whose six joints have `<limit>`s; otherwise they
/// are required. Given, they replace the datasheet's or the URDF's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotConfig {
    /// A preset name (see [`presets::preset_names`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<String>,
    /// Custom OPW parameters, instead of `model`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub opw: Option<OpwConfig>,
    /// A URDF file (xacro-expanded), relative to the config file, instead of `model` / `opw`:
    /// the OPW model, offsets, signs, joint limits and speeds are taken from it
    /// ([`UrdfArm`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub urdf: Option<String>,
    /// The URDF names of joints 1-6. Omitted: the first six revolute joints of the chain
    /// from the URDF's root link. Only with `urdf`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub urdf_joints: Option<[String; 6]>,
    /// `platform_from_base`: the robot base frame in the platform (plan) frame. Omitted: identity.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base: Option<FrameConfig>,
    /// `flange_from_tool`: the tool point in the flange frame. Omitted: identity (the flange).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tool: Option<FrameConfig>,
    /// Joints the arm starts near, deg; the first tick takes the IK solution nearest to them.
    #[serde(deserialize_with = "crate::exact::array")]
    pub initial_joints_deg: [f64; 6],
    /// `[lower, upper]` per joint, deg; multi-turn ranges (e.g. ±400°) are enforced as given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[serde(deserialize_with = "crate::exact::option_matrix")]
    pub joint_limits_deg: Option<[[f64; 2]; 6]>,
    /// Maximum joint speed, deg/s, each > 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[serde(deserialize_with = "crate::exact::option_array")]
    pub max_joint_velocity_deg_s: Option<[f64; 6]>,
    /// Maximum joint acceleration, deg/s², each > 0; omitted: not checked.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[serde(deserialize_with = "crate::exact::option_array")]
    pub max_joint_acceleration_deg_s2: Option<[f64; 6]>,
    /// Replan slower when a joint speed or acceleration limit is exceeded (done by the plan code).
    #[serde(default)]
    pub auto_slow: bool,
    /// Ticks with wrist bend |q5| below this are reported as singular, deg, in (0, 90).
    /// Omitted: 5 deg.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub singularity_threshold_deg: Option<f64>,
}

/// OPW parameters (Brandstötter et al. 2014) in mm and deg, the key names of `robot.opw`.
/// Also the shape of `opw` in summary.json, where presets are reported in these units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OpwConfig {
    /// Shoulder offset along x, from J1 to J2, mm.
    pub a1_mm: f64,
    /// Elbow offset along x, from J3 to the forearm axis, mm (often negative).
    pub a2_mm: f64,
    /// Lateral offset along y, mm.
    pub b_mm: f64,
    /// Height of J2 above the base, mm.
    pub c1_mm: f64,
    /// Upper arm length, J2 to J3, mm (> 0).
    pub c2_mm: f64,
    /// Forearm length, J3 to the wrist centre, mm.
    pub c3_mm: f64,
    /// Wrist centre to flange, mm.
    pub c4_mm: f64,
    /// Joint zero offsets, deg, each within ±360°. Omitted: zeros.
    #[serde(default)]
    #[serde(deserialize_with = "crate::exact::array")]
    pub offsets_deg: [f64; 6],
    /// Joint directions, each 1 or −1. Omitted: all 1.
    #[serde(default = "default_signs")]
    #[serde(deserialize_with = "crate::exact::array")]
    pub sign_corrections: [i32; 6],
}

fn default_signs() -> [i32; 6] {
    [1; 6]
}

/// A rigid frame: `position_mm` and at most one orientation key (none: not rotated).
///
/// `euler_xyz_deg = [α, β, γ]` means R = Rx(α)·Ry(β)·Rz(γ) (the paper's eq. 18 convention);
/// `matrix` is row by row and is projected onto SO(3) (it must be within
/// [`tol::USER_MATRIX_ORTHOGONALITY`] of orthonormal, det > 0); `quaternion_wxyz` is normalised
/// (its norm must be within [`tol::USER_QUATERNION_NORM`] of 1): the same rules and tolerances
/// as the orientations of a plan, by the same parser ([`so3::try_from_matrix`],
/// [`so3::try_from_quaternion_wxyz`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrameConfig {
    /// Origin of the child frame in the parent frame, mm.
    #[serde(deserialize_with = "crate::exact::array")]
    pub position_mm: [f64; 3],
    /// X-Y-Z Euler angles, deg.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[serde(deserialize_with = "crate::exact::option_array")]
    pub euler_xyz_deg: Option<[f64; 3]>,
    /// Rotation matrix, row by row.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[serde(deserialize_with = "crate::exact::option_matrix")]
    pub matrix: Option<[[f64; 3]; 3]>,
    /// Unit quaternion (w, x, y, z).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[serde(deserialize_with = "crate::exact::option_array")]
    pub quaternion_wxyz: Option<[f64; 4]>,
}

impl FrameConfig {
    /// A frame from a position (mm) and X-Y-Z Euler angles (deg).
    pub fn from_euler_xyz_deg(position_mm: [f64; 3], euler_xyz_deg: [f64; 3]) -> Self {
        FrameConfig {
            position_mm,
            euler_xyz_deg: Some(euler_xyz_deg),
            matrix: None,
            quaternion_wxyz: None,
        }
    }
}

/// Where the joint limits in use came from.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum LimitsSource {
    Config,
    Datasheet(&'static str),
    /// The URDF file, as `robot.urdf` names it.
    Urdf(String),
}

/// The arm as its source (preset, `opw` or URDF) gives it.
struct ModelParts {
    model: String,
    parameters_m: Parameters,
    opw: OpwConfig,
    datasheet: Option<DatasheetLimits>,
    urdf: Option<(String, UrdfArm)>,
}

/// A validated config in library units (mm, rad).
#[derive(Debug, Clone)]
pub(crate) struct Resolved {
    pub model: String,
    pub parameters_m: Parameters,
    pub opw: OpwConfig,
    pub platform_from_base: nalgebra::IsometryMatrix3<f64>,
    pub flange_from_tool: nalgebra::IsometryMatrix3<f64>,
    /// The config's flange (a URDF's flange link) in the OPW model's flange frame, mm:
    /// identity for presets and `opw`.
    pub opw_flange_from_flange: nalgebra::IsometryMatrix3<f64>,
    /// The URDF the arm came from, for summary.json.
    pub urdf: Option<UrdfSummary>,
    pub initial_rad: [f64; 6],
    pub limits_rad: [[f64; 2]; 6],
    pub max_velocity_rad_s: [f64; 6],
    pub max_acceleration_rad_s2: Option<[f64; 6]>,
    /// The speed limits as given, deg/s, for messages: a subnormal limit (5e-324 deg/s) is 0
    /// in rad/s, and printed from that it read 0.
    pub max_velocity_deg_s: [f64; 6],
    /// The acceleration limits as given, deg/s², likewise.
    pub max_acceleration_deg_s2: Option<[f64; 6]>,
    pub singularity_threshold_rad: f64,
    pub limits_source: LimitsSource,
}

fn invalid(key: impl Into<String>, reason: impl Into<String>) -> RobotError {
    RobotError::InvalidKey {
        key: key.into(),
        reason: reason.into(),
    }
}

fn check_finite(key: &str, value: f64) -> Result<f64, RobotError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(invalid(
            key,
            format!("must be finite, got {}", crate::profile::number(value)),
        ))
    }
}

impl RobotConfig {
    /// Validates every key and converts to mm / rad; `robot.urdf` is read relative to
    /// `base_dir` (the config file's folder).
    pub(crate) fn resolve(&self, base_dir: &Path) -> Result<Resolved, RobotError> {
        let ModelParts {
            model,
            parameters_m,
            opw,
            datasheet,
            urdf,
        } = self.resolve_model(base_dir)?;
        // the URDF's limits and speeds, each only when the config does not give them
        let urdf_limits = match &urdf {
            Some((file, arm)) => {
                let err = |error| RobotError::Urdf {
                    file: file.clone(),
                    error,
                };
                let limits = match self.joint_limits_deg {
                    Some(_) => None,
                    None => Some(arm.joint_limits_deg().map_err(err)?),
                };
                let velocity = match self.max_joint_velocity_deg_s {
                    Some(_) => None,
                    None => Some(arm.max_joint_velocity_deg_s().map_err(err)?),
                };
                Some((file.clone(), limits, velocity))
            }
            None => None,
        };

        let platform_from_base = match &self.base {
            Some(f) => resolve_frame("robot.base", f)?,
            None => nalgebra::IsometryMatrix3::identity(),
        };
        let flange_from_tool = match &self.tool {
            Some(f) => resolve_frame("robot.tool", f)?,
            None => nalgebra::IsometryMatrix3::identity(),
        };

        let (limits_deg, limits_source) = match (&self.joint_limits_deg, datasheet, &urdf_limits) {
            (Some(l), _, _) => (*l, LimitsSource::Config),
            (None, _, Some((file, Some(l), _))) => (*l, LimitsSource::Urdf(file.clone())),
            (None, Some(d), _) => (d.joint_limits_deg, LimitsSource::Datasheet(d.source)),
            (None, None, _) => {
                return Err(RobotError::MissingKey {
                    key: "robot.joint_limits_deg",
                    model: model.clone(),
                    reason: missing_reason(),
                })
            }
        };
        let mut limits_rad = [[0.0; 2]; 6];
        for (j, [lo, hi]) in limits_deg.iter().copied().enumerate() {
            let key = format!("robot.joint_limits_deg[{j}]");
            check_finite(&key, lo)?;
            check_finite(&key, hi)?;
            if lo >= hi {
                return Err(invalid(
                    key,
                    format!(
                        "(joint {}) must have lower < upper, got [{lo}, {hi}]",
                        j + 1
                    ),
                ));
            }
            limits_rad[j] = [lo.to_radians(), hi.to_radians()];
        }

        let velocity_deg = match (&self.max_joint_velocity_deg_s, datasheet, &urdf_limits) {
            (Some(v), _, _) => *v,
            (None, _, Some((_, _, Some(v)))) => *v,
            (None, Some(d), _) => d.max_joint_velocity_deg_s,
            (None, None, _) => {
                return Err(RobotError::MissingKey {
                    key: "robot.max_joint_velocity_deg_s",
                    model: model.clone(),
                    reason: missing_reason(),
                })
            }
        };
        let max_velocity_deg_s = positive_array("robot.max_joint_velocity_deg_s", &velocity_deg)?;
        let max_velocity_rad_s = max_velocity_deg_s.map(f64::to_radians);
        let max_acceleration_deg_s2 = match &self.max_joint_acceleration_deg_s2 {
            Some(a) => Some(positive_array("robot.max_joint_acceleration_deg_s2", a)?),
            None => None,
        };
        let max_acceleration_rad_s2 = max_acceleration_deg_s2.map(|a| a.map(f64::to_radians));

        let mut initial_rad = [0.0; 6];
        for (j, q) in self.initial_joints_deg.iter().copied().enumerate() {
            let key = format!("robot.initial_joints_deg[{j}]");
            check_finite(&key, q)?;
            let [lo, hi] = limits_deg[j];
            if q < lo || q > hi {
                return Err(invalid(
                    key,
                    format!(
                        "(joint {}) = {} deg is outside the joint limits [{}, {}] deg",
                        j + 1,
                        crate::profile::number(q),
                        crate::profile::number(lo),
                        crate::profile::number(hi)
                    ),
                ));
            }
            initial_rad[j] = q.to_radians();
        }

        let threshold_deg = self
            .singularity_threshold_deg
            .unwrap_or(DEFAULT_SINGULARITY_THRESHOLD_DEG);
        check_finite("robot.singularity_threshold_deg", threshold_deg)?;
        if !(threshold_deg > 0.0 && threshold_deg < 90.0) {
            return Err(invalid(
                "robot.singularity_threshold_deg",
                format!(
                    "must be in (0, 90) deg, got {}",
                    crate::profile::number(threshold_deg)
                ),
            ));
        }

        let (opw_flange_from_flange, urdf) = match urdf {
            Some((file, arm)) => (
                arm.opw_flange_from_flange,
                Some(UrdfSummary {
                    file,
                    robot: arm.robot_name.clone(),
                    base_link: arm.chain.base_link.clone(),
                    flange_link: arm.chain.flange_link.clone(),
                    joints: std::array::from_fn(|i| arm.chain.joints[i].name.clone()),
                    fk_deviation_mm: arm.fk_deviation().0,
                }),
            ),
            None => (nalgebra::IsometryMatrix3::identity(), None),
        };
        Ok(Resolved {
            model,
            parameters_m,
            opw,
            platform_from_base,
            flange_from_tool,
            opw_flange_from_flange,
            urdf,
            initial_rad,
            limits_rad,
            max_velocity_rad_s,
            max_acceleration_rad_s2,
            max_velocity_deg_s,
            max_acceleration_deg_s2,
            singularity_threshold_rad: threshold_deg.to_radians(),
            limits_source,
        })
    }

    /// The model name, rs-opw parameters (m, rad), the same in config units, and datasheet
    /// limits if the preset has them, or the URDF arm.
    fn resolve_model(&self, base_dir: &Path) -> Result<ModelParts, RobotError> {
        let given = [
            self.model.is_some(),
            self.opw.is_some(),
            self.urdf.is_some(),
        ]
        .iter()
        .filter(|g| **g)
        .count();
        if given != 1 {
            return Err(RobotError::ModelSource {
                found: if given == 0 { "none" } else { "several" },
            });
        }
        if self.urdf_joints.is_some() && self.urdf.is_none() {
            return Err(invalid(
                "robot.urdf_joints",
                "names URDF joints, and is given without robot.urdf",
            ));
        }
        if let Some(name) = &self.model {
            let preset = presets::preset(name).ok_or_else(|| RobotError::UnknownModel {
                name: name.clone(),
                known: presets::preset_names().join(", "),
            })?;
            let p = (preset.parameters)();
            return Ok(ModelParts {
                model: name.clone(),
                parameters_m: p,
                opw: opw_of(&p),
                datasheet: preset.limits,
                urdf: None,
            });
        }
        if let Some(opw) = &self.opw {
            return Ok(ModelParts {
                model: "custom".to_string(),
                parameters_m: validate_opw(opw)?,
                opw: *opw,
                datasheet: None,
                urdf: None,
            });
        }
        let file = self.urdf.clone().unwrap_or_default();
        let path = base_dir.join(&file);
        let arm =
            UrdfArm::read(&path, self.urdf_joints.as_ref()).map_err(|error| RobotError::Urdf {
                file: path.display().to_string(),
                error,
            })?;
        // the derived model passes the same checks as a config's `opw`
        let opw = opw_of(&arm.parameters);
        let parameters_m = validate_opw(&opw).map_err(|e| RobotError::Urdf {
            file: path.display().to_string(),
            error: UrdfError::Chain {
                reason: format!("its OPW model is refused: {e}"),
            },
        })?;
        Ok(ModelParts {
            model: format!("urdf:{}", arm.robot_name),
            parameters_m,
            opw,
            datasheet: None,
            urdf: Some((path.display().to_string(), arm)),
        })
    }
}

/// rs-opw's parameters (m, rad) in the config's units (mm, deg).
fn opw_of(p: &Parameters) -> OpwConfig {
    OpwConfig {
        a1_mm: p.a1 * 1000.0,
        a2_mm: p.a2 * 1000.0,
        b_mm: p.b * 1000.0,
        c1_mm: p.c1 * 1000.0,
        c2_mm: p.c2 * 1000.0,
        c3_mm: p.c3 * 1000.0,
        c4_mm: p.c4 * 1000.0,
        offsets_deg: p.offsets.map(f64::to_degrees),
        sign_corrections: p.sign_corrections.map(i32::from),
    }
}

fn missing_reason() -> String {
    format!(
        "lieplan carries no datasheet values for it (it does for: {})",
        presets::presets_with_limits()
    )
}

fn positive_array(key: &str, values: &[f64; 6]) -> Result<[f64; 6], RobotError> {
    for (j, v) in values.iter().copied().enumerate() {
        let k = format!("{key}[{j}]");
        check_finite(&k, v)?;
        if v <= 0.0 {
            return Err(invalid(
                k,
                format!(
                    "(joint {}) must be > 0, got {}",
                    j + 1,
                    crate::profile::number(v)
                ),
            ));
        }
    }
    Ok(*values)
}

/// Checks custom OPW parameters and converts them to rs-opw's metres and radians.
fn validate_opw(opw: &OpwConfig) -> Result<Parameters, RobotError> {
    let lengths = [
        ("a1_mm", opw.a1_mm),
        ("a2_mm", opw.a2_mm),
        ("b_mm", opw.b_mm),
        ("c1_mm", opw.c1_mm),
        ("c2_mm", opw.c2_mm),
        ("c3_mm", opw.c3_mm),
        ("c4_mm", opw.c4_mm),
    ];
    for (name, v) in lengths {
        check_finite(&format!("robot.opw.{name}"), v)?;
    }
    if opw.c2_mm <= 0.0 {
        return Err(invalid(
            "robot.opw.c2_mm",
            format!(
                "(upper arm length) must be > 0, got {}",
                crate::profile::number(opw.c2_mm)
            ),
        ));
    }
    if opw.a2_mm.hypot(opw.c3_mm) <= 0.0 {
        return Err(invalid(
            "robot.opw.c3_mm",
            "and robot.opw.a2_mm are both 0: the forearm has no length",
        ));
    }
    for (j, o) in opw.offsets_deg.iter().copied().enumerate() {
        let key = format!("robot.opw.offsets_deg[{j}]");
        check_finite(&key, o)?;
        if o.abs() > 360.0 {
            return Err(invalid(
                key,
                format!(
                    "(joint {}) must be within ±360 deg, got {}",
                    j + 1,
                    crate::profile::number(o)
                ),
            ));
        }
    }
    let mut signs = [1i8; 6];
    for (j, s) in opw.sign_corrections.iter().copied().enumerate() {
        signs[j] = match s {
            1 => 1,
            -1 => -1,
            _ => {
                return Err(invalid(
                    format!("robot.opw.sign_corrections[{j}]"),
                    format!("(joint {}) must be 1 or -1, got {s}", j + 1),
                ))
            }
        };
    }
    Ok(Parameters {
        a1: opw.a1_mm / 1000.0,
        a2: opw.a2_mm / 1000.0,
        b: opw.b_mm / 1000.0,
        c1: opw.c1_mm / 1000.0,
        c2: opw.c2_mm / 1000.0,
        c3: opw.c3_mm / 1000.0,
        c4: opw.c4_mm / 1000.0,
        offsets: opw.offsets_deg.map(f64::to_radians),
        sign_corrections: signs,
        dof: 6,
    })
}

/// so3's refusal as the reason after a key that already names the matrix or quaternion.
fn reason(e: &so3::So3Error, what: &str) -> String {
    let text = e.to_string();
    text.strip_prefix(what).map(str::to_string).unwrap_or(text)
}

fn resolve_frame(key: &str, f: &FrameConfig) -> Result<nalgebra::IsometryMatrix3<f64>, RobotError> {
    for (i, v) in f.position_mm.iter().copied().enumerate() {
        check_finite(&format!("{key}.position_mm[{i}]"), v)?;
        if v.abs() > tol::MAX_ABS_COORDINATE_MM {
            return Err(invalid(
                format!("{key}.position_mm[{i}]"),
                format!("must be within ±1e9 mm, got {}", crate::profile::number(v)),
            ));
        }
    }
    let given = [
        f.euler_xyz_deg.is_some(),
        f.matrix.is_some(),
        f.quaternion_wxyz.is_some(),
    ]
    .iter()
    .filter(|g| **g)
    .count();
    if given > 1 {
        return Err(invalid(
            key,
            "needs at most one of euler_xyz_deg, matrix, quaternion_wxyz (got several)",
        ));
    }
    // one pose parser for every frame and orientation: so3's, with its tolerances
    // (tol::USER_MATRIX_ORTHOGONALITY, tol::USER_QUATERNION_NORM)
    let rotation = if let Some(e) = f.euler_xyz_deg {
        for (i, v) in e.iter().copied().enumerate() {
            check_finite(&format!("{key}.euler_xyz_deg[{i}]"), v)?;
        }
        so3::from_euler_xyz(e[0].to_radians(), e[1].to_radians(), e[2].to_radians())
    } else if let Some(rows) = f.matrix {
        let mkey = format!("{key}.matrix");
        let m = Matrix3::from_fn(|r, c| rows[r][c]);
        so3::try_from_matrix(&m, tol::USER_MATRIX_ORTHOGONALITY)
            .map_err(|e| invalid(mkey, reason(&e, "matrix ")))?
    } else if let Some(q) = f.quaternion_wxyz {
        so3::try_from_quaternion_wxyz(q)
            .map_err(|e| invalid(format!("{key}.quaternion_wxyz"), reason(&e, "quaternion ")))?
    } else {
        // a position alone: the frame is not rotated, as a frame left out is the identity
        nalgebra::Rotation3::identity()
    };
    Ok(nalgebra::IsometryMatrix3::from_parts(
        Translation3::new(f.position_mm[0], f.position_mm[1], f.position_mm[2]),
        rotation,
    ))
}
