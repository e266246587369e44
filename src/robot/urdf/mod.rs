//! A robot from its URDF: joints 1-6 found in the file, the OPW model derived from the URDF's
//! own zero pose and joint axes, the joint limits and speeds read from `<limit>`.
//!
//! Files: `xml.rs` (reading the joints, refusing unexpanded xacro), `chain.rs` (finding the six
//! joints; the URDF's own forward kinematics), `opw.rs` (OPW parameters, offsets and sign
//! corrections, and the refusal of arms that are not OPW). Why lieplan reads the file itself
//! rather than through rs-opw-kinematics' `from_urdf`: docs/robot.md, "URDF".

mod chain;
mod opw;
mod xml;

use std::path::Path;

use nalgebra::IsometryMatrix3;
use rs_opw_kinematics::kinematics_impl::OPWKinematics;
use rs_opw_kinematics::parameters::opw_kinematics::Parameters;
use serde::Serialize;

use crate::profile::number;
use crate::quote::quoted;

pub use chain::ArmChain;
pub use opw::{AXIS_TOLERANCE, POSITION_TOLERANCE_MM};
pub use xml::{JointKind, JointLimit, UrdfJoint, UrdfRobot};

/// Largest distance between the URDF chain's flange and the derived OPW model's, over the
/// sample poses of [`UrdfArm::fk_deviation`], past which the model is refused, mm. The
/// tolerances of the OPW checks allow ~1e-5 rad over ~2 m: 0.02 mm.
pub const MAX_FK_DEVIATION_MM: f64 = 0.1;

/// What is wrong with a URDF file. Displayed after `robot.urdf = "<file>": `, one line.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum UrdfError {
    /// The file cannot be read.
    #[error("cannot be read: {reason}")]
    Read {
        /// The operating system's reason.
        reason: String,
    },
    /// Not well-formed XML.
    #[error("line {line}: not well-formed XML: {reason}")]
    Xml {
        /// 1-based line.
        line: u32,
        /// The parser's reason.
        reason: String,
    },
    /// xacro left in the file.
    #[error("line {line}: {what} is xacro, not URDF: expand it with xacro first (`xacro robot.urdf.xacro > robot.urdf`)")]
    Xacro {
        /// 1-based line.
        line: u32,
        /// The element or expression found.
        what: String,
    },
    /// An element lieplan needs is missing or malformed.
    #[error("line {line}: {reason}")]
    Invalid {
        /// 1-based line.
        line: u32,
        /// What is wrong.
        reason: String,
    },
    /// The six joints cannot be found.
    #[error("{reason}")]
    Chain {
        /// What is wrong.
        reason: String,
    },
    /// The arm is not OPW (ortho-parallel base, spherical wrist).
    #[error("joint \"{}\" (J{index}): {reason}; not an OPW arm (ortho-parallel base, spherical wrist), which is all lieplan models", quoted(.joint))]
    NotOpw {
        /// The URDF joint name.
        joint: String,
        /// 1-6.
        index: usize,
        /// The axis relation broken, with the angle or distance.
        reason: String,
    },
    /// A joint's `<limit>` that the plan would take (the config gives none) and cannot use:
    /// `lower` above `upper`, or a value whose degrees overflow.
    #[error("line {line}: joint \"{}\" (J{index}): {reason}", quoted(.joint))]
    BadLimit {
        /// 1-based line of the `<joint>` element.
        line: u32,
        /// The URDF joint name.
        joint: String,
        /// 1-6.
        index: usize,
        /// The attribute(s) as read, and why they cannot be used.
        reason: String,
    },
    /// A joint has no usable limit and the config gives none.
    #[error("joint \"{}\" (J{index}) {reason}", quoted(.joint))]
    MissingLimit {
        /// The URDF joint name.
        joint: String,
        /// 1-6.
        index: usize,
        /// Which limit, and the key that would supply it.
        reason: String,
    },
}

/// Where a URDF arm came from, for summary.json's `robot.urdf`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UrdfSummary {
    /// The file read.
    pub file: String,
    /// `<robot name>`.
    pub robot: String,
    /// The base frame: the parent link of joint 1.
    pub base_link: String,
    /// The flange frame (`robot.tool` is given in it): `tool0` if fixed to joint 6's link,
    /// else that link.
    pub flange_link: String,
    /// The URDF names of joints 1-6.
    pub joints: [String; 6],
    /// Largest flange distance between the URDF's own chain and the OPW model over the
    /// sample poses of [`UrdfArm::fk_deviation`], mm (position + 1000 mm × angle).
    pub fk_deviation_mm: f64,
}

/// A URDF arm: its chain, its OPW model, its limits.
#[derive(Debug, Clone)]
pub struct UrdfArm {
    /// `<robot name>`.
    pub robot_name: String,
    /// Joints 1-6 and the fixed transforms around them.
    pub chain: ArmChain,
    /// rs-opw's parameters (m, rad): lengths, offsets and sign corrections derived from the
    /// URDF's zero pose, so that OPW joints `q` are the URDF's joint values.
    pub parameters: Parameters,
    /// The URDF flange link's frame in the OPW flange frame, mm (identity for a REP 199
    /// `tool0` on the J6 axis).
    pub opw_flange_from_flange: IsometryMatrix3<f64>,
    /// `[lower, upper]` per joint from `<limit>`, rad; `None` for a continuous joint or a
    /// revolute one whose limit is missing or empty (lower ≥ upper).
    pub limits_rad: [Option<[f64; 2]>; 6],
    /// `<limit velocity>` per joint, rad/s; `None` where absent or not > 0.
    pub max_velocity_rad_s: [Option<f64>; 6],
}

impl UrdfArm {
    /// Reads `path` (see [`UrdfArm::parse`]).
    ///
    /// # Errors
    /// [`UrdfError::Read`], then those of [`UrdfArm::parse`].
    pub fn read(path: &Path, joint_names: Option<&[String; 6]>) -> Result<UrdfArm, UrdfError> {
        let text =
            crate::input::read_to_string(path, crate::input::InputKind::Urdf).map_err(|e| {
                UrdfError::Read {
                    reason: e.to_string(),
                }
            })?;
        UrdfArm::parse(&text, joint_names)
    }

    /// The arm of the URDF `text`: joints 1-6 called `joint_names`, or the chain's first six
    /// revolute joints; its OPW model; its limits.
    ///
    /// # Errors
    /// [`UrdfError::Xml`], [`UrdfError::Xacro`], [`UrdfError::Invalid`], [`UrdfError::Chain`],
    /// [`UrdfError::NotOpw`]; [`UrdfError::Chain`] also when the derived model departs from
    /// the URDF chain by more than [`MAX_FK_DEVIATION_MM`].
    pub fn parse(text: &str, joint_names: Option<&[String; 6]>) -> Result<UrdfArm, UrdfError> {
        let robot = xml::parse(text)?;
        let chain = ArmChain::select(&robot, joint_names)?;
        let derived = opw::derive(&chain)?;
        let limits_rad = std::array::from_fn(|i| {
            let j = &chain.joints[i];
            match (j.kind, j.limit) {
                (JointKind::Revolute, Some(l)) => {
                    let lo = l.lower_rad.unwrap_or(0.0);
                    let hi = l.upper_rad.unwrap_or(0.0);
                    (lo < hi).then_some([lo, hi])
                }
                _ => None,
            }
        });
        let max_velocity_rad_s = std::array::from_fn(|i| {
            chain.joints[i]
                .limit
                .and_then(|l| l.velocity_rad_s)
                .filter(|v| *v > 0.0)
        });
        let arm = UrdfArm {
            robot_name: robot.name,
            chain,
            parameters: derived.parameters,
            opw_flange_from_flange: derived.opw_flange_from_flange,
            limits_rad,
            max_velocity_rad_s,
        };
        let (dev_mm, q) = arm.fk_deviation();
        if dev_mm > MAX_FK_DEVIATION_MM {
            return Err(UrdfError::Chain {
                reason: format!(
                    "the OPW model derived from the chain departs from it by {dev_mm:.3} mm at joints {q:?} rad (more than {MAX_FK_DEVIATION_MM} mm)"
                ),
            });
        }
        Ok(arm)
    }

    /// `[lower, upper]` per joint, deg.
    ///
    /// # Errors
    /// [`UrdfError::BadLimit`] naming the first joint whose `lower` is above or equal to its
    /// `upper` or whose limits overflow in degrees, [`UrdfError::MissingLimit`] the first joint without
    /// position limits.
    pub fn joint_limits_deg(&self) -> Result<[[f64; 2]; 6], UrdfError> {
        let mut out = [[0.0; 2]; 6];
        for (i, l) in self.limits_rad.iter().enumerate() {
            let joint = &self.chain.joints[i];
            if let (
                JointKind::Revolute,
                Some(JointLimit {
                    lower_rad: Some(lo),
                    upper_rad: Some(hi),
                    ..
                }),
            ) = (joint.kind, joint.limit)
            {
                if lo > hi {
                    return Err(self.bad(
                        i,
                        format!(
                            "<limit lower=\"{}\" upper=\"{}\"> has lower above upper (rad): a revolute joint turns from lower up to upper; swap them, or give robot.joint_limits_deg",
                            number(lo),
                            number(hi)
                        ),
                    ));
                }
                if lo == hi {
                    return Err(self.bad(
                        i,
                        format!(
                            "<limit lower=\"{}\" upper=\"{}\"> has lower equal to upper (rad): a fixed joint range of zero width, in which the joint cannot turn; give it a range, or robot.joint_limits_deg",
                            number(lo),
                            number(hi)
                        ),
                    ));
                }
            }
            let [lo, hi] = l.ok_or_else(|| self.missing(i, "has no position limits in the URDF (continuous, or <limit lower upper> missing or empty): give robot.joint_limits_deg"))?;
            let deg = [lo.to_degrees(), hi.to_degrees()];
            if !deg.iter().all(|d| d.is_finite()) {
                return Err(self.bad(
                    i,
                    format!(
                        "<limit lower=\"{}\" upper=\"{}\"> (rad) overflows in degrees: give limits within ±1e306 rad, or robot.joint_limits_deg",
                        number(lo),
                        number(hi)
                    ),
                ));
            }
            out[i] = deg;
        }
        Ok(out)
    }

    /// Maximum joint speeds, deg/s.
    ///
    /// # Errors
    /// [`UrdfError::MissingLimit`] naming the first joint without `<limit velocity>` > 0,
    /// [`UrdfError::BadLimit`] the first whose speed overflows in degrees per second.
    pub fn max_joint_velocity_deg_s(&self) -> Result<[f64; 6], UrdfError> {
        let mut out = [0.0; 6];
        for (i, v) in self.max_velocity_rad_s.iter().enumerate() {
            let v = v.ok_or_else(|| {
                self.missing(
                    i,
                    "has no <limit velocity> > 0 in the URDF: give robot.max_joint_velocity_deg_s",
                )
            })?;
            out[i] = v.to_degrees();
            if !out[i].is_finite() {
                return Err(self.bad(
                    i,
                    format!(
                        "<limit velocity=\"{}\"> (rad/s) overflows in deg/s: give a speed within 1e306 rad/s, or robot.max_joint_velocity_deg_s",
                        number(v)
                    ),
                ));
            }
        }
        Ok(out)
    }

    fn bad(&self, i: usize, reason: String) -> UrdfError {
        let joint = &self.chain.joints[i];
        UrdfError::BadLimit {
            line: joint.line,
            joint: joint.name.clone(),
            index: i + 1,
            reason,
        }
    }

    fn missing(&self, i: usize, reason: &str) -> UrdfError {
        UrdfError::MissingLimit {
            joint: self.chain.joints[i].name.clone(),
            index: i + 1,
            reason: reason.to_string(),
        }
    }

    /// The URDF chain's own base_from_flange at joints `q` (rad), mm.
    pub fn forward_urdf(&self, q: &[f64; 6]) -> IsometryMatrix3<f64> {
        self.chain.forward(q)
    }

    /// The OPW model's base_from_flange (the URDF flange link) at joints `q` (rad), mm;
    /// `None` for non-finite joints.
    pub fn forward_opw(&self, q: &[f64; 6]) -> Option<IsometryMatrix3<f64>> {
        let opw = OPWKinematics::new(self.parameters);
        Some(opw::opw_forward(&opw, q)? * self.opw_flange_from_flange)
    }

    /// The largest flange distance (mm, position plus 1000 mm × rotation angle) between the
    /// URDF chain and the OPW model over 64 fixed joint sets, and the joints where it is
    /// largest (rad). Each joint is sampled over its limits clipped to ±2π (a revolute joint's
    /// pose repeats every turn, so wider limits add no pose), over its own limits where they lie
    /// wholly beyond ±2π, and over ±π where it has none; every sample is finite for any finite
    /// limits, up to ±f64::MAX.
    pub fn fk_deviation(&self) -> (f64, [f64; 6]) {
        let mut worst = (0.0, [0.0; 6]);
        // a Kronecker (golden-ratio) sequence: evenly spread, the same on every run
        let alphas = [
            0.618_034, 0.414_214, 0.732_051, 0.236_068, 0.645_751, 0.316_625,
        ];
        for k in 0..64 {
            let q: [f64; 6] = std::array::from_fn(|i| {
                let [lo, hi] = sample_window(
                    self.limits_rad[i].unwrap_or([-std::f64::consts::PI, std::f64::consts::PI]),
                );
                let f = ((k as f64 + 0.5) * alphas[i]).fract();
                // not lo + (hi − lo)·f: hi − lo overflows for limits beyond ±f64::MAX / 2
                lo * (1.0 - f) + hi * f
            });
            let Some(o) = self.forward_opw(&q) else {
                return (f64::INFINITY, q);
            };
            let u = self.forward_urdf(&q);
            let d = (o.translation.vector - u.translation.vector).norm()
                + 1000.0 * crate::so3::angle_between(&o.rotation, &u.rotation);
            if d.is_nan() || d > worst.0 {
                worst = (d, q);
            }
        }
        worst
    }
}

/// The range [`UrdfArm::fk_deviation`] samples a joint with limits `[lo, hi]` (rad) over:
/// `[max(lo, −2π), min(hi, 2π)]`, or `[lo, hi]` itself where that is empty (limits wholly
/// beyond one turn either side).
fn sample_window([lo, hi]: [f64; 2]) -> [f64; 2] {
    let turn = std::f64::consts::TAU;
    let clipped = [lo.max(-turn), hi.min(turn)];
    if clipped[0] <= clipped[1] {
        clipped
    } else {
        [lo, hi]
    }
}
