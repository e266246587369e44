//! The planner core: a [`PlanConfig`] becomes a [`Plan`], a value that knows its profile, its
//! summary and the robot's verdict, and yields its ticks as an iterator ([`Plan::ticks`]).
//! Files are one consumer among others ([`Plan::write`]); nothing else here prints or touches
//! the file system.
//!
//! Files: `setup.rs` (config → section, poses, methods, robot), `ticks.rs` (the one
//! computation of the ticks), `slowdown.rs` (speed scaling, auto_slow), `verdict.rs` (the
//! robot's verdict, shared with scans), `write.rs` (the output files), `error.rs`.

mod error;
mod setup;
mod slowdown;
mod ticks;
mod verdict;
mod write;

use std::path::{Path, PathBuf};

pub use crate::robot::RobotReport;
pub use error::PlanError;
pub use setup::{curve_samples, round_off_warning, section_ends, PlanConfig, PlanSetup};
pub use slowdown::{find_speed_scale, scaled, AUTO_SLOW_ROUNDS};
pub use ticks::Ticks;
pub use verdict::{judge, limit_error, Judged, LimitError};
pub use write::{FileNames, WriteOptions};

use std::collections::BTreeMap;

use crate::analysis::{self, Comparison};
use crate::io::output::OutputDir;
use crate::io::summary::{PoseSummary, RequestedLimits, Summary, SCHEMA_VERSION};
use crate::plan::{Interpolator, Method, Methods};
use crate::profile::Profile;
use crate::so3;

/// A planned motion: the profile, the poses of every method, the robot's joints and the
/// summary, all checked. Its ticks are computed again each time they are iterated (constant
/// memory, the same values every time).
///
/// ```
/// use lieplan::{Plan, PlanConfig};
/// let text = r#"
/// [motion]
/// period_s = 0.001
/// max_velocity_mm_s = 100.0
/// max_acceleration_mm_s2 = 100.0
/// [path]
/// line = { from_mm = [0.0, 0.0, 0.0], to_mm = [50.0, 0.0, 0.0] }
/// [orientation]
/// method = "lie-algebra"
/// start = { euler_xyz_deg = [180.0, 0.0, 0.0] }
/// end = { euler_xyz_deg = [180.0, 20.0, 0.0] }
/// "#;
/// let plan = Plan::new(&PlanConfig::from_toml_str(text, ".")?)?;
/// let last = plan.ticks().last().unwrap();
/// assert_eq!(last.k, plan.summary().n);
/// assert_eq!(last.position_mm, [50.0, 0.0, 0.0]);
/// # Ok::<(), lieplan::PlanError>(())
/// ```
#[derive(Debug)]
pub struct Plan {
    setup: PlanSetup,
    /// Every method's interpolator, the plan's own first.
    interpolators: Vec<Interpolator>,
    profile: Profile,
    summary: Summary,
    source: PathBuf,
}

impl Plan {
    /// Plans `config`: reads and fits the points, checks every key, plans the profile, runs
    /// every tick of every method through the analysis and the robot (slowing the profile
    /// down first when `robot.auto_slow` asks for it) and builds the summary. Writes nothing.
    ///
    /// # Errors
    /// A refused input (naming the file and line or the config key), an unreachable tick, or
    /// a joint limit exceeded ([`LimitError`]).
    pub fn new(config: &PlanConfig) -> Result<Plan, PlanError> {
        Plan::from_setup(PlanSetup::new(config)?, config.source.clone())
    }

    /// [`Plan::new`] on a setup already prepared; `source` names it in the report's title.
    pub fn from_setup(setup: PlanSetup, source: PathBuf) -> Result<Plan, PlanError> {
        let methods: Vec<Method> = setup.methods.all().collect();
        let interpolators: Vec<Interpolator> = methods
            .iter()
            .map(|m| m.interpolator(&setup.start, &setup.end))
            .collect();
        let mut warnings = Vec::new();
        if let Some(w) = round_off_warning(&setup.section) {
            warnings.push(w);
        }
        let speed_scale = match &setup.robot {
            Some(_) if setup.auto_slow => {
                let s = find_speed_scale(&setup, &interpolators[0])?;
                if s < 1.0 {
                    warnings.push(format!(
                        "auto_slow: speed limit scaled by {s:.6} (acceleration by {:.6}) so that every joint stays within its limits",
                        s * s
                    ));
                }
                s
            }
            _ => 1.0,
        };
        let profile = Profile::new(setup.section.length_mm, &scaled(&setup.limits, speed_scale))?;
        let summary = analyse(&setup, &interpolators, profile, speed_scale, warnings)?;
        Ok(Plan {
            setup,
            interpolators,
            profile,
            summary,
            source,
        })
    }

    /// A stepper over this plan's profile for `interpolators` (the robot follows the first
    /// when `with_robot`).
    fn stepper<'p>(
        &'p self,
        interpolators: Vec<&'p Interpolator>,
        with_robot: bool,
    ) -> Result<ticks::Stepper<'p>, PlanError> {
        stepper(&self.setup, self.profile, interpolators, with_robot)
    }

    /// Ticks k = 0..=N: N + 1.
    pub fn len(&self) -> usize {
        usize::try_from(self.profile.n() + 1).unwrap_or(usize::MAX)
    }

    /// Never true: a plan has at least its two end ticks.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The typed summary; `summary.json` is its serialisation.
    pub fn summary(&self) -> &Summary {
        &self.summary
    }

    /// The profile actually planned (after auto_slow).
    pub fn profile(&self) -> &Profile {
        &self.profile
    }

    /// The plan's method and its rivals.
    pub fn methods(&self) -> &Methods {
        &self.setup.methods
    }

    /// What the config became: the section, poses, limits, robot and measured points.
    pub fn setup(&self) -> &PlanSetup {
        &self.setup
    }

    /// The ticks of the plan's own method, with the robot's joints when one is configured:
    /// exactly the values of `trajectory.csv` and `joints.csv`.
    pub fn ticks(&self) -> Ticks<'_> {
        match self.stepper(vec![&self.interpolators[0]], true) {
            Ok(stepper) => Ticks::new(stepper),
            Err(e) => Ticks::failed(e),
        }
    }

    /// The ticks of a rival method on the same profile and positions (no joints): exactly
    /// `trajectory-<method>.csv`. The plan's own method gives [`Plan::ticks`] without joints.
    ///
    /// # Errors
    /// [`PlanError::NotCompared`] for a method the plan does not plan.
    pub fn rival_ticks(&self, method: Method) -> Result<Ticks<'_>, PlanError> {
        let i = self
            .setup
            .methods
            .all()
            .position(|m| m == method)
            .ok_or(PlanError::NotCompared { method })?;
        Ok(Ticks::new(
            self.stepper(vec![&self.interpolators[i]], false)?,
        ))
    }

    /// Writes the plan's files into the folder `dir`, atomically: every file is written under
    /// a temporary name and the folder changes only when all of them are complete. Returns
    /// the paths written.
    ///
    /// # Errors
    /// The folder cannot be used or a file cannot be written (the folder is then left as it
    /// was), or the report cannot be drawn.
    pub fn write(
        &self,
        dir: impl AsRef<Path>,
        options: &WriteOptions,
    ) -> Result<Vec<PathBuf>, PlanError> {
        let mut out = OutputDir::new(dir.as_ref())?;
        self.write_into(&mut out, options)?;
        Ok(out.commit()?)
    }

    /// Writes the plan's files into `out` without committing it, for a caller that adds files
    /// of its own; returns their names relative to the folder.
    pub fn write_into(
        &self,
        out: &mut OutputDir,
        options: &WriteOptions,
    ) -> Result<Vec<String>, PlanError> {
        write::write_plan(self, out, options)
    }
}

/// A stepper over `profile` along the setup's section for `interpolators` (the robot follows
/// the first when `with_robot`).
fn stepper<'p>(
    setup: &'p PlanSetup,
    profile: Profile,
    interpolators: Vec<&'p Interpolator>,
    with_robot: bool,
) -> Result<ticks::Stepper<'p>, PlanError> {
    let robot = if with_robot {
        setup.robot.as_ref()
    } else {
        None
    };
    ticks::Stepper::new(
        &setup.section,
        profile,
        interpolators,
        &setup.start,
        &setup.end,
        robot,
    )
}

/// Every tick of every method through the analysis and the robot: the summary, or the
/// refusal of a joint limit.
fn analyse(
    setup: &PlanSetup,
    interpolators: &[Interpolator],
    profile: Profile,
    speed_scale: f64,
    mut warnings: Vec<String>,
) -> Result<Summary, PlanError> {
    let count = interpolators.len();
    let mut stepper = stepper(setup, profile, interpolators.iter().collect(), true)?;
    let mut comparisons = vec![Comparison::new(); count];
    let normal = analysis::plane_normal(&so3::log(&setup.start), &so3::log(&setup.end));
    let mut fk_coplanarity: Option<f64> = None;
    while let Some(step) = stepper.step() {
        let step = step?;
        let samples = stepper.samples();
        for i in 1..count {
            comparisons[i].push(step.k, &samples[0].rotation, &samples[i].rotation);
        }
        if let (Some(joints), Some(n), Some(robot)) = (step.joints, normal, &setup.robot) {
            // the paper's Fig. 16 experiment in simulation: the equivalent axes of the
            // poses recomputed by forward kinematics from the joints
            let (_, fk_rotation) = robot.forward_tool(&joints.q)?;
            let w = so3::log(&fk_rotation);
            let theta = w.norm();
            if theta > 0.0 {
                let r = (w.dot(&n) / theta).abs();
                fk_coplanarity = Some(fk_coplanarity.map_or(r, |m: f64| m.max(r)));
            }
        }
    }
    let (tracks, checks) = stepper.finish();
    let geodesic_distance_rad = so3::distance(&setup.start, &setup.end);
    let analysis: Vec<_> = tracks
        .iter()
        .map(|t| t.finish(geodesic_distance_rad))
        .collect();
    warnings.extend(analysis::warnings(&setup.start, &setup.end, &analysis));
    let robot = match (&setup.robot, &checks) {
        (Some(robot), Some(checks)) => {
            let judged = Judged::Plan {
                auto_slow: setup.auto_slow,
            };
            let mut report = judge(robot, checks, judged, &mut warnings)?;
            report.fk_coplanarity_residual = Some(fk_coplanarity);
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
        .all()
        .zip(&comparisons)
        .skip(1)
        .map(|(m, c)| (m.name().to_string(), *c))
        .collect();
    Ok(Summary {
        schema_version: SCHEMA_VERSION,
        n: profile.n(),
        n_accel: profile.n_accel,
        n_cruise: profile.n_cruise,
        period_s: profile.period_s,
        length_mm: profile.length_mm,
        duration_s: profile.duration_s(),
        velocity_mm_s: profile.velocity_mm_s,
        acceleration_mm_s2: profile.acceleration_mm_s2,
        requested: RequestedLimits {
            period_s: setup.limits.period_s,
            max_velocity_mm_s: setup.limits.max_velocity_mm_s,
            max_acceleration_mm_s2: setup.limits.max_acceleration_mm_s2,
            speed_scale,
        },
        method: methods.primary,
        methods_planned: methods.all().collect(),
        start: PoseSummary::of(&setup.start),
        end: PoseSummary::of(&setup.end),
        geodesic_distance_rad,
        coplanarity_residual: analysis[0].coplanarity_residual,
        rotation_travelled_rad,
        comparison,
        analysis,
        fit: setup.fit.clone(),
        robot,
        warnings,
    })
}
