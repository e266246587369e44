//! The plan's summary: what a pass over every tick of every method measures beyond the
//! tracks (the method-to-method distances of eq. 15 and the coplanarity of the poses
//! recomputed by forward kinematics), and the typed [`Summary`] built from it, the robot's
//! verdict included. The same [`Measure`] serves the dry pass of `Plan::new` and the writing
//! pass of `Plan::new_and_write`, so both give the same summary.

use std::collections::BTreeMap;

use nalgebra::Vector3;

use crate::analysis::{self, Comparison, Sample, Track};
use crate::io::summary::{PoseSummary, RequestedLimits, Summary, SCHEMA_VERSION};
use crate::io::verdict::{PlanFacts, Verdict};
use crate::robot::RobotChecks;
use crate::so3;

use super::ticks::Step;
use super::verdict::{judge, Judged};
use super::{Core, PlanError};
use crate::orientation::PerMethod;

/// The per-tick measurements of the summary that the tracks do not make.
pub(crate) struct Measure {
    /// Each rival against the plan's method.
    comparisons: Vec<Comparison>,
    /// The normal of the plane of ω_0 and ω_N, when they span one.
    normal: Option<Vector3<f64>>,
    fk_coplanarity: Option<f64>,
}

impl Measure {
    /// Nothing measured yet, for `count` methods.
    pub fn new(core: &Core) -> Measure {
        let setup = &core.setup;
        Measure {
            comparisons: vec![Comparison::new(); core.interpolators.rivals.len()],
            normal: analysis::plane_normal(&so3::log(&setup.start), &so3::log(&setup.end)),
            fk_coplanarity: None,
        }
    }

    /// Takes one tick: each rival's distance from the plan's method and, with a robot, the
    /// equivalent axis of the pose recomputed by FK from the joints (the paper's Fig. 16
    /// experiment, in simulation).
    #[inline]
    pub fn push(
        &mut self,
        core: &Core,
        step: &Step,
        samples: &PerMethod<Sample>,
    ) -> Result<(), PlanError> {
        for (c, sample) in self.comparisons.iter_mut().zip(&samples.rivals) {
            c.push(step.k, &samples.primary.rotation, &sample.rotation);
        }
        if let (Some(joints), Some(n), Some(robot)) = (step.joints, self.normal, &core.setup.robot)
        {
            let (_, fk_rotation) = robot.forward_tool(&joints.q)?;
            let w = so3::log(&fk_rotation);
            let theta = w.norm();
            if theta > 0.0 {
                let r = (w.dot(&n) / theta).abs();
                self.fk_coplanarity = Some(self.fk_coplanarity.map_or(r, |m: f64| m.max(r)));
            }
        }
        Ok(())
    }

    /// The summary after the last tick, from the tracks and the robot's checks; a joint limit
    /// exceeded refuses the plan.
    pub fn summarise(
        self,
        core: &Core,
        tracks: &PerMethod<Track>,
        checks: Option<&RobotChecks>,
    ) -> Result<Summary, PlanError> {
        let setup = &core.setup;
        let profile = &core.profile;
        let mut warnings = core.warnings.clone();
        let geodesic_distance_rad = so3::distance(&setup.start, &setup.end);
        let analysis = tracks.map(|t| t.finish(geodesic_distance_rad));
        let coplanarity_residual = analysis.primary.coplanarity_residual;
        let analysis = analysis.into_vec();
        warnings.extend(analysis::warnings(&setup.start, &setup.end, &analysis));
        let robot = match (&setup.robot, checks) {
            (Some(robot), Some(checks)) => {
                // with auto_slow, `checks` are those of the very profile the search dry-ran
                // within every limit (Core::new): no violation reaches the verdict then
                let mut report = judge(robot, checks, Judged::Plan, &mut warnings)?;
                report.fk_coplanarity_residual = Some(self.fk_coplanarity);
                Some(report)
            }
            _ => None,
        };
        let methods = &setup.methods;
        let rotation_travelled_rad: BTreeMap<String, f64> = analysis
            .iter()
            .map(|a| (a.method.to_string(), a.rotation_travelled_rad))
            .collect();
        let comparison: BTreeMap<String, Comparison> = methods
            .rivals
            .iter()
            .zip(&self.comparisons)
            .map(|(m, c)| (m.name().to_string(), *c))
            .collect();
        let requested = RequestedLimits {
            period_s: setup.limits.period_s,
            max_velocity_mm_s: setup.limits.max_velocity_mm_s,
            max_acceleration_mm_s2: setup.limits.max_acceleration_mm_s2,
            max_jerk_mm_s3: setup.limits.max_jerk_mm_s3,
            speed_scale: core.speed_scale,
        };
        let verdict = Verdict::of_plan(&PlanFacts {
            robot: robot.as_ref(),
            period_s: profile.period_s,
            velocity_mm_s: profile.velocity_mm_s,
            acceleration_mm_s2: profile.acceleration_mm_s2,
            max_velocity_mm_s: requested.max_velocity_mm_s,
            max_acceleration_mm_s2: requested.max_acceleration_mm_s2,
            speed_scale: requested.speed_scale,
        });
        Ok(Summary {
            schema_version: SCHEMA_VERSION,
            verdict,
            n: profile.n(),
            n_accel: profile.n_accel,
            n_cruise: profile.n_cruise,
            period_s: profile.period_s,
            length_mm: profile.length_mm,
            duration_s: profile.duration_s(),
            velocity_mm_s: profile.velocity_mm_s,
            acceleration_mm_s2: profile.acceleration_mm_s2,
            s_curve: crate::io::summary::SCurveSummary::of(profile),
            slowdown: crate::io::summary::SlowdownSummary::of(profile),
            requested,
            method: methods.primary,
            methods_planned: methods.all().collect(),
            start: PoseSummary::of(&setup.start),
            end: PoseSummary::of(&setup.end),
            geodesic_distance_rad,
            coplanarity_residual,
            rotation_travelled_rad,
            comparison,
            analysis,
            fit: setup.fit.clone(),
            robot,
            warnings,
        })
    }
}
