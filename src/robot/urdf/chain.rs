//! The arm's six joints in a URDF: found by name or by walking the kinematic chain, and the
//! product of the URDF's own joint transforms (forward kinematics independent of OPW).
//!
//! The base is the parent link of joint 1 (whatever holds it, a `world` link or a pedestal, is
//! for `robot.base` to place); the flange is the first link named `tool0` (or `<prefix>tool0`,
//! REP 199) fixed to joint 6's child link, else that child link itself. Between two of the
//! six joints only fixed joints may lie.

use std::collections::{HashMap, VecDeque};

use nalgebra::{IsometryMatrix3, Rotation3, Unit};

use super::xml::{JointKind, UrdfJoint, UrdfRobot};
use super::UrdfError;
use crate::quote::quoted;

/// Joints 1-6 of the arm and the fixed transforms around them, in mm.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmChain {
    /// The parent link of joint 1: the base frame.
    pub base_link: String,
    /// The link whose frame is the flange.
    pub flange_link: String,
    /// Joints 1-6.
    pub joints: [UrdfJoint; 6],
    /// For joint i: from the previous joint's child link (joint 1: the base link) to joint
    /// i's frame at zero (the fixed joints in between, then joint i's `<origin>`), mm.
    pub before: [IsometryMatrix3<f64>; 6],
    /// From joint 6's child link to the flange link, mm.
    pub flange: IsometryMatrix3<f64>,
}

/// The file's joints indexed by the link they lead to (each link has at most one parent).
struct Tree<'a> {
    by_child: HashMap<&'a str, &'a UrdfJoint>,
    by_parent: HashMap<&'a str, Vec<&'a UrdfJoint>>,
}

impl<'a> Tree<'a> {
    fn new(robot: &'a UrdfRobot) -> Result<Tree<'a>, UrdfError> {
        let mut by_child: HashMap<&str, &UrdfJoint> = HashMap::new();
        let mut by_parent: HashMap<&str, Vec<&UrdfJoint>> = HashMap::new();
        for j in &robot.joints {
            if let Some(other) = by_child.insert(j.child.as_str(), j) {
                return Err(UrdfError::Invalid {
                    line: j.line,
                    reason: format!(
                        "link \"{}\" is the child of two joints (\"{}\" and \"{}\"): a URDF is a tree",
                        quoted(&j.child),
                        quoted(&other.name),
                        quoted(&j.name)
                    ),
                });
            }
            by_parent.entry(j.parent.as_str()).or_default().push(j);
        }
        Ok(Tree {
            by_child,
            by_parent,
        })
    }

    /// to_link's frame in from_link's, through fixed joints only; `None` unless `from_link`
    /// is an ancestor of `to_link` by fixed joints.
    fn fixed_path(&self, from_link: &str, to_link: &str) -> Option<IsometryMatrix3<f64>> {
        let mut t = IsometryMatrix3::identity();
        let mut link = to_link;
        let mut steps = 0;
        while link != from_link {
            let j = self.by_child.get(link)?;
            if j.kind != JointKind::Fixed || steps > self.by_child.len() {
                return None;
            }
            t = j.origin * t;
            link = j.parent.as_str();
            steps += 1;
        }
        Some(t)
    }

    /// The first moving joints reached from `link` through fixed joints (breadth first).
    fn frontier(&self, link: &str) -> Vec<&'a UrdfJoint> {
        let mut out = Vec::new();
        let mut queue = VecDeque::from([link]);
        let mut seen = 0;
        while let Some(l) = queue.pop_front() {
            seen += 1;
            if seen > self.by_child.len() + 1 {
                break; // a cycle: refused elsewhere
            }
            for j in self.by_parent.get(l).into_iter().flatten() {
                if j.kind == JointKind::Fixed {
                    queue.push_back(j.child.as_str());
                } else {
                    out.push(*j);
                }
            }
        }
        out
    }

    /// The root link: a parent that is no joint's child.
    fn root(&self, robot: &UrdfRobot) -> Result<&'a str, UrdfError> {
        let mut roots: Vec<&str> = self
            .by_parent
            .keys()
            .copied()
            .filter(|l| !self.by_child.contains_key(l))
            .collect();
        roots.sort_unstable();
        match roots.as_slice() {
            [r] => Ok(r),
            [] => Err(UrdfError::Chain {
                reason: if robot.joints.is_empty() {
                    "the file has no <joint>".to_string()
                } else {
                    "every link is some joint's child: the joints form a loop".to_string()
                },
            }),
            _ => Err(UrdfError::Chain {
                reason: format!(
                    "the joints form {} trees (root links {}), a URDF is one",
                    roots.len(),
                    roots.join(", ")
                ),
            }),
        }
    }
}

fn is_turning(kind: JointKind) -> bool {
    matches!(kind, JointKind::Revolute | JointKind::Continuous)
}

impl ArmChain {
    /// Finds joints 1-6 of `robot`: the joints called `names` if given, else the first six
    /// moving joints of the chain from the root link, which must all be revolute (or
    /// continuous) and must not branch.
    ///
    /// # Errors
    /// [`UrdfError::Chain`] naming the joint or link at fault: a name not in the file, a
    /// joint that does not turn, joints that are not one after the other through fixed
    /// joints, a chain that branches or has fewer than six revolute joints.
    pub fn select(robot: &UrdfRobot, names: Option<&[String; 6]>) -> Result<ArmChain, UrdfError> {
        let tree = Tree::new(robot)?;
        let chosen: Vec<&UrdfJoint> = match names {
            Some(names) => {
                let mut chosen = Vec::with_capacity(6);
                for (i, n) in names.iter().enumerate() {
                    let j = robot.joints.iter().find(|j| &j.name == n).ok_or_else(|| {
                        UrdfError::Chain {
                            reason: format!(
                                "robot.urdf_joints[{i}] = \"{}\" is no joint of the file (its joints: {})",
                                quoted(n),
                                robot
                                    .joints
                                    .iter()
                                    .map(|j| j.name.as_str())
                                    .collect::<Vec<_>>()
                                    .join(", ")
                            ),
                        }
                    })?;
                    chosen.push(j);
                }
                chosen
            }
            None => {
                let mut link = tree.root(robot)?;
                let mut chosen: Vec<&UrdfJoint> = Vec::with_capacity(6);
                while chosen.len() < 6 {
                    let next = tree.frontier(link);
                    let j = match next.as_slice() {
                        [j] => *j,
                        [] => {
                            return Err(UrdfError::Chain {
                                reason: format!(
                                    "the chain from the root link has {} revolute joint{} ({}), an arm needs six",
                                    chosen.len(),
                                    if chosen.len() == 1 { "" } else { "s" },
                                    if chosen.is_empty() {
                                        "none".to_string()
                                    } else {
                                        chosen.iter().map(|j| j.name.as_str()).collect::<Vec<_>>().join(", ")
                                    }
                                ),
                            })
                        }
                        several => {
                            return Err(UrdfError::Chain {
                                reason: format!(
                                    "the chain branches at link \"{}\" into the moving joints {}: name the arm's six with robot.urdf_joints",
                                    quoted(link),
                                    several.iter().map(|j| format!("\"{}\"", quoted(&j.name))).collect::<Vec<_>>().join(", ")
                                ),
                            })
                        }
                    };
                    if !is_turning(j.kind) {
                        return Err(UrdfError::Chain {
                            reason: format!(
                                "joint \"{}\" (line {}), the chain's moving joint {}, is {}, not revolute: an arm's six joints turn (a track belongs in [track]; or name the six with robot.urdf_joints)",
                                quoted(&j.name),
                                j.line,
                                chosen.len() + 1,
                                j.kind
                            ),
                        });
                    }
                    chosen.push(j);
                    link = j.child.as_str();
                }
                chosen
            }
        };
        for (i, j) in chosen.iter().enumerate() {
            if !is_turning(j.kind) {
                return Err(UrdfError::Chain {
                    reason: format!(
                        "joint \"{}\" (J{}, line {}) is {}, not revolute",
                        quoted(&j.name),
                        i + 1,
                        j.line,
                        j.kind
                    ),
                });
            }
        }
        let base_link = chosen[0].parent.clone();
        let mut before = [IsometryMatrix3::identity(); 6];
        let mut prev_child = base_link.as_str();
        for (i, j) in chosen.iter().enumerate() {
            let fixed = tree
                .fixed_path(prev_child, &j.parent)
                .ok_or_else(|| UrdfError::Chain {
                    reason: format!(
                        "joint \"{}\" (J{}) does not follow {} through fixed joints only",
                        quoted(&j.name),
                        i + 1,
                        if i == 0 {
                            format!("the base link \"{}\"", quoted(&base_link))
                        } else {
                            format!("joint \"{}\" (J{i})", quoted(&chosen[i - 1].name))
                        }
                    ),
                })?;
            before[i] = fixed * j.origin;
            prev_child = j.child.as_str();
        }
        // the flange: the nearest `tool0` fixed to J6's child, else that child
        let j6_child = chosen[5].child.as_str();
        let mut flange_link = j6_child;
        let mut queue = VecDeque::from([j6_child]);
        'search: while let Some(l) = queue.pop_front() {
            for j in tree.by_parent.get(l).into_iter().flatten() {
                if j.kind == JointKind::Fixed {
                    if j.child.ends_with("tool0") {
                        flange_link = j.child.as_str();
                        break 'search;
                    }
                    queue.push_back(j.child.as_str());
                }
            }
        }
        let flange = tree
            .fixed_path(j6_child, flange_link)
            .unwrap_or_else(IsometryMatrix3::identity);
        let joints: [UrdfJoint; 6] = std::array::from_fn(|i| chosen[i].clone());
        Ok(ArmChain {
            base_link,
            flange_link: flange_link.to_string(),
            joints,
            before,
            flange,
        })
    }

    /// base_from_flange for URDF joint values `q` (rad), mm: the product of the URDF's own
    /// transforms, `Π before_i · Rot(axis_i, q_i)` then the flange's fixed transform.
    pub fn forward(&self, q: &[f64; 6]) -> IsometryMatrix3<f64> {
        let mut t = IsometryMatrix3::identity();
        for ((joint, before), qi) in self.joints.iter().zip(&self.before).zip(q) {
            let turn = Rotation3::from_axis_angle(&Unit::new_unchecked(joint.axis), *qi);
            t = t * before * turn;
        }
        t * self.flange
    }

    /// Each joint's frame in the base at the URDF's zero pose, mm.
    pub fn zero_frames(&self) -> [IsometryMatrix3<f64>; 6] {
        let mut t = IsometryMatrix3::identity();
        let mut out = [IsometryMatrix3::identity(); 6];
        for (o, before) in out.iter_mut().zip(&self.before) {
            t *= before;
            *o = t;
        }
        out
    }
}
