//! What `summary.json` says of the robot: the arm as used and its checks along the plan.

use std::collections::BTreeMap;

use serde::Serialize;

use super::{RobotChecks, RobotSummary};

/// `summary.json`'s `robot`: the robot as used and what it did along the plan.
///
/// It serialises as one flat object with sorted keys: the fields of [`RobotSummary`], of
/// [`RobotChecks`] and, for a plan, `fk_coplanarity_residual`.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotReport {
    /// Model, OPW parameters (mm, deg), frames and limits.
    pub robot: RobotSummary,
    /// The checks along every tick.
    pub checks: RobotChecks,
    /// A plan's max_k |K̂_k · n| of the poses recomputed by forward kinematics from the joints
    /// (the paper's Fig. 16 experiment, in simulation): `Some(None)` when ω_0 ∥ ω_N spans no
    /// plane; `None` for a scan, which has no such plane.
    pub fk_coplanarity_residual: Option<Option<f64>>,
}

impl Serialize for RobotReport {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::Error as _;
        let mut map: BTreeMap<String, serde_json::Value> = BTreeMap::new();
        for part in [
            serde_json::to_value(&self.robot),
            serde_json::to_value(&self.checks),
        ] {
            match part.map_err(S::Error::custom)? {
                serde_json::Value::Object(fields) => map.extend(fields),
                _ => return Err(S::Error::custom("robot summary is not an object")),
            }
        }
        if let Some(residual) = self.fk_coplanarity_residual {
            map.insert(
                "fk_coplanarity_residual".to_string(),
                serde_json::to_value(residual).map_err(S::Error::custom)?,
            );
        }
        map.serialize(serializer)
    }
}
