//! The planner core: a [`PlanConfig`] becomes a [`Plan`], a value that knows its profile, its
//! summary and the robot's verdict, and yields its ticks as an iterator ([`Plan::ticks`]).
//! Files are one consumer among others: [`Plan::write`] lives in [`crate::write`], the layer
//! above the report, and nothing here prints or touches the file system.
//!
//! Files: `setup.rs` (config → section, poses, methods, robot), `ticks.rs` (the one
//! computation of the ticks), `slowdown.rs` (speed scaling, auto_slow), `verdict.rs` (the
//! robot's verdict, shared with scans), `summary.rs` (the summary measured from the ticks),
//! `error.rs`.

mod error;
mod setup;
mod slowdown;
mod summary;
mod ticks;
mod verdict;

use std::path::PathBuf;

pub use error::PlanError;
pub use setup::{curve_samples, round_off_warning, PlanConfig, PlanSetup};
pub use slowdown::{find_local_profile, find_speed_scale, local_warning, scaled};
pub(crate) use slowdown::{lower_for_violation, CAP_MARGIN};
pub use ticks::Ticks;
pub use verdict::{judge, Judged, LimitError};

use crate::io::config::SlowdownKind;
use crate::io::summary::Summary;
use crate::orientation::{Interpolator, Method, Methods, PerMethod};
use crate::profile::{Profile, ProfileError};

pub(crate) use summary::Measure;
pub(crate) use ticks::{tick_of, Stepper};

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
    pub(crate) core: Core,
    pub(crate) summary: Summary,
}

/// A plan before its pass over the ticks: the setup, the methods' interpolators, the profile
/// after auto_slow and the warnings known so far.
#[derive(Debug)]
pub(crate) struct Core {
    pub setup: PlanSetup,
    pub interpolators: PerMethod<Interpolator>,
    pub profile: Profile,
    pub speed_scale: f64,
    pub warnings: Vec<String>,
    pub source: PathBuf,
}

/// A refusal for too many ticks named by the keys that make it so ([`explain_length`]).
/// Every other error as it is.
fn too_many_ticks(e: PlanError, setup: &PlanSetup) -> PlanError {
    let PlanError::Profile(ProfileError::TooManyTicks { ticks, limit }) = e else {
        return e;
    };
    let head = format!(
        "the plan needs {} ticks, beyond the limit of {limit} ticks",
        crate::profile::tick_count(ticks)
    );
    let (keys, why) = explain_length(setup);
    PlanError::TooManyTicks {
        keys,
        message: format!("{head}: {why}"),
    }
}

/// The keys of a plan that auto_slow made too long for the tick limit or the tables' bytes
/// cap (`write/plan.rs`): the switch and the joint limits it slowed for.
pub(crate) const AUTO_SLOW_KEYS: &str =
    "robot.auto_slow, robot.max_joint_velocity_deg_s, robot.max_joint_acceleration_deg_s2";

/// Why a plan that auto_slow made too long is long.
pub(crate) const SLOWED: &str = "slowed so that every joint keeps its limits";

/// The keys that make a plan too long for the tick limit, and why: the motion limits when the
/// plan at full speed is already that long ([`explain_full_speed`]), else
/// [`AUTO_SLOW_KEYS`], which slowed it. Returns (keys, why).
fn explain_length(setup: &PlanSetup) -> (String, String) {
    let length = setup.section.length_mm;
    if Profile::new(length, &setup.limits).is_ok() {
        return (AUTO_SLOW_KEYS.to_string(), SLOWED.to_string());
    }
    explain_full_speed(setup)
}

/// [`crate::profile::explain_ticks`] of the plan at full speed, by the `motion.` keys (the
/// largest of its counts by the keys it comes from); also for a refusal of tables too large
/// (`write/plan.rs`). Returns (keys, why).
pub(crate) fn explain_full_speed(setup: &PlanSetup) -> (String, String) {
    crate::profile::explain_ticks(
        setup.section.length_mm,
        &setup.limits,
        &crate::profile::KeyNames {
            length: "the path",
            length_key: None,
            velocity: "motion.max_velocity_mm_s",
            acceleration: "motion.max_acceleration_mm_s2",
            jerk: "motion.max_jerk_mm_s3",
            period: "motion.period_s",
        },
    )
}

impl Core {
    /// The interpolators, auto_slow's speed scale and the profile of `setup`.
    pub(crate) fn new(setup: PlanSetup, source: PathBuf) -> Result<Core, PlanError> {
        Core::new_within(setup, source, u64::MAX)
    }

    /// [`Core::new`], auto_slow refused ([`PlanError::OverTickBudget`]) before it dry-runs a
    /// slowed profile of more than `max_ticks` ticks N (`u64::MAX`: no budget), so that a plan
    /// its caller could not hold is refused in the time of the full-speed pass, not of the
    /// slowed ones.
    pub(crate) fn new_within(
        setup: PlanSetup,
        source: PathBuf,
        max_ticks: u64,
    ) -> Result<Core, PlanError> {
        let interpolators = setup
            .methods
            .each(|m| m.interpolator(&setup.start, &setup.end));
        let mut warnings = Vec::new();
        if let Some(w) = round_off_warning(&setup.section) {
            warnings.push(w);
        }
        if let Some(f) = &setup.fit {
            let name = setup.points_source.as_deref().unwrap_or("the points");
            warnings.extend(f.quality.warnings(name));
        }
        let (profile, speed_scale) = match &setup.robot {
            Some(_) if setup.auto_slow && setup.slowdown == SlowdownKind::Local => {
                let (profile, s) = find_local_profile(&setup, &interpolators.primary, max_ticks)
                    .map_err(|e| too_many_ticks(e, &setup))?;
                if let Some(w) = local_warning(&profile, s) {
                    warnings.push(w);
                } else if s < 1.0 {
                    warnings.push(format!(
                        "auto_slow: speed limit scaled by {s:.6} (acceleration by {:.6}) so that every joint stays within its limits (shorter than the local slowdown here)",
                        s * s
                    ));
                }
                (profile, s)
            }
            Some(_) if setup.auto_slow => {
                let s = find_speed_scale(&setup, &interpolators.primary, max_ticks)
                    .map_err(|e| too_many_ticks(e, &setup))?;
                if s < 1.0 {
                    warnings.push(format!(
                        "auto_slow: speed limit scaled by {s:.6} (acceleration by {:.6}) so that every joint stays within its limits",
                        s * s
                    ));
                }
                let limits = scaled(&setup.limits, s);
                (
                    Profile::new(setup.section.length_mm, &limits)
                        .map_err(|e| too_many_ticks(e.into(), &setup))?,
                    s,
                )
            }
            _ => (
                Profile::new(setup.section.length_mm, &setup.limits)
                    .map_err(|e| too_many_ticks(e.into(), &setup))?,
                1.0,
            ),
        };
        Ok(Core {
            setup,
            interpolators,
            profile,
            speed_scale,
            warnings,
            source,
        })
    }

    /// A stepper over the profile for `lead` and `rivals` (the robot follows `lead` when
    /// `with_robot`).
    #[doc(hidden)]
    pub fn stepper<'p>(
        &'p self,
        lead: &'p Interpolator,
        rivals: Vec<&'p Interpolator>,
        with_robot: bool,
    ) -> Result<ticks::Stepper<'p>, PlanError> {
        let setup = &self.setup;
        let robot = if with_robot {
            setup.robot.as_ref()
        } else {
            None
        };
        ticks::Stepper::new(
            &setup.section,
            self.profile.clone(),
            PerMethod {
                primary: lead,
                rivals,
            },
            &setup.start,
            &setup.end,
            robot,
        )
    }

    /// A stepper over every method of the plan, the robot following the plan's own.
    #[doc(hidden)]
    pub fn every_method(&self) -> Result<ticks::Stepper<'_>, PlanError> {
        let i = &self.interpolators;
        self.stepper(&i.primary, i.rivals.iter().collect(), true)
    }

    /// Every tick of every method through the analysis and the robot, writing nothing: the
    /// summary, or the refusal of a joint limit.
    fn analyse(&self) -> Result<Summary, PlanError> {
        let mut stepper = self.every_method()?;
        let mut measure = Measure::new(self);
        while let Some(step) = stepper.step() {
            let step = step?;
            measure.push(self, &step, stepper.samples())?;
        }
        let (tracks, checks) = stepper.finish();
        measure.summarise(self, &tracks, checks.as_ref())
    }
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
    #[doc(hidden)]
    pub fn from_setup(setup: PlanSetup, source: PathBuf) -> Result<Plan, PlanError> {
        let core = Core::new(setup, source)?;
        let summary = core.analyse()?;
        Ok(Plan { core, summary })
    }

    /// Ticks k = 0..=N: N + 1.
    pub fn len(&self) -> usize {
        usize::try_from(self.core.profile.n() + 1).unwrap_or(usize::MAX)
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
        &self.core.profile
    }

    /// The plan's method and its rivals.
    pub fn methods(&self) -> &Methods {
        &self.core.setup.methods
    }

    /// What the config became: the section, poses, limits, robot and measured points.
    #[doc(hidden)]
    pub fn setup(&self) -> &PlanSetup {
        &self.core.setup
    }

    /// The ticks of the plan's own method, with the robot's joints when one is configured:
    /// exactly the values of `trajectory.csv` and `joints.csv`.
    pub fn ticks(&self) -> Ticks<'_> {
        match self
            .core
            .stepper(&self.core.interpolators.primary, Vec::new(), true)
        {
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
        let methods = &self.core.setup.methods;
        let interpolators = &self.core.interpolators;
        let interpolator = if method == methods.primary {
            &interpolators.primary
        } else {
            methods
                .rivals
                .iter()
                .position(|&m| m == method)
                .map(|i| &interpolators.rivals[i])
                .ok_or(PlanError::NotCompared { method })?
        };
        Ok(Ticks::new(self.core.stepper(
            interpolator,
            Vec::new(),
            false,
        )?))
    }
}
