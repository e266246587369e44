//! The one computation of a plan's ticks: positions at the arc lengths of the quantised
//! trapezoid (eqs. 19-21), the pose of each method at l_k (Algorithm 1 and its rivals), its
//! analysis, and the robot's joints. [`Stepper`] advances every method of a plan together
//! (placing each tick once); [`Ticks`], the public iterator, is a stepper of one method. The
//! summary, the CSV files, the report and [`Ticks`] all come from it, so they agree value for
//! value.

use nalgebra::{Rotation3, Vector3};

use crate::analysis::{Sample, Track};
use crate::orientation::{Interpolator, PerMethod};
use crate::path::{ArcCursor, Section};
use crate::profile::Profile;
use crate::robot::{JointFollower, JointSample, Robot, RobotChecks};
use crate::so3;
use crate::tick::Tick;

use super::PlanError;

/// What every method shares at one tick.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Step {
    pub k: u64,
    pub t_s: f64,
    pub s_mm: f64,
    pub v_mm_s: f64,
    pub l: f64,
    pub position: Vector3<f64>,
    /// The joints that realise the first method's pose, with a robot.
    pub joints: Option<JointSample>,
}

/// Advances the methods of a plan tick by tick, k = 0..=N.
pub(crate) struct Stepper<'p> {
    profile: Profile,
    cursor: ArcCursor<'p>,
    interpolators: PerMethod<&'p Interpolator>,
    tracks: PerMethod<Track>,
    follower: Option<JointFollower<'p>>,
    /// The last tick's samples (before the first tick: A_0 of each method, at rest).
    samples: PerMethod<Sample>,
    k: u64,
    failed: bool,
}

impl<'p> Stepper<'p> {
    /// A stepper over `profile` along `section` for `interpolators` (the robot, when given,
    /// follows the primary), with the analysis planes of A_0 = `start`, A_N = `end`.
    pub fn new(
        section: &'p Section,
        profile: Profile,
        interpolators: PerMethod<&'p Interpolator>,
        start: &Rotation3<f64>,
        end: &Rotation3<f64>,
        robot: Option<&'p Robot>,
    ) -> Result<Stepper<'p>, PlanError> {
        let tracks = interpolators.map(|i| Track::new(i.method(), profile.period_s, start, end));
        Ok(Stepper {
            profile: profile.clone(),
            cursor: section.cursor(),
            samples: interpolators.map(|_| Sample::at_rest(start)),
            interpolators,
            tracks,
            follower: robot.map(|r| r.follower(profile.period_s)).transpose()?,
            k: 0,
            failed: false,
        })
    }

    /// The next tick, or `None` after tick N (or after an error).
    #[inline]
    pub fn step(&mut self) -> Option<Result<Step, PlanError>> {
        if self.failed || self.k > self.profile.n() {
            return None;
        }
        let result = self.compute();
        match result {
            Ok(_) => self.k += 1,
            Err(_) => self.failed = true,
        }
        Some(result)
    }

    #[inline]
    fn compute(&mut self) -> Result<Step, PlanError> {
        let k = self.k;
        let t_s = k as f64 * self.profile.period_s;
        let s_mm = self.profile.distance_mm(k);
        let placed = self.cursor.at(s_mm)?;
        let l = self.profile.fraction(k);
        let v_mm_s = self.profile.speed_mm_s(k);
        let (interpolators, tracks) = (&self.interpolators, &mut self.tracks);
        self.samples.primary = tracks.primary.push(interpolators.primary.pose(l));
        let rivals = interpolators.rivals.iter().zip(&mut tracks.rivals);
        for ((interp, track), sample) in rivals.zip(&mut self.samples.rivals) {
            *sample = track.push(interp.pose(l));
        }
        let primary = &self.samples.primary.rotation;
        let joints = match self.follower.as_mut() {
            Some(f) => Some(f.step(k, t_s, &placed.position, primary)?),
            None => None,
        };
        Ok(Step {
            k,
            t_s,
            s_mm,
            v_mm_s,
            l,
            position: placed.position,
            joints,
        })
    }

    /// The samples of the last tick, one per method.
    #[inline]
    pub fn samples(&self) -> &PerMethod<Sample> {
        &self.samples
    }

    /// Ticks still to come.
    pub fn remaining(&self) -> u64 {
        if self.failed {
            0
        } else {
            (self.profile.n() + 1).saturating_sub(self.k)
        }
    }

    /// The analysis of each method and the robot's checks, after the last tick.
    pub fn finish(self) -> (PerMethod<Track>, Option<RobotChecks>) {
        (self.tracks, self.follower.map(|f| f.finish()))
    }
}

/// The [`Tick`] of method `sample` at `step`; `joints` only for the method the robot follows.
#[inline]
pub(crate) fn tick_of(step: &Step, sample: &Sample, joints: Option<&JointSample>) -> Tick {
    let m = sample.rotation.matrix();
    let q = so3::to_quaternion(&sample.rotation);
    let q = q.as_ref();
    let v3 = |v: &Vector3<f64>| [v.x, v.y, v.z];
    Tick {
        k: step.k,
        t_s: step.t_s,
        s_mm: step.s_mm,
        v_mm_s: step.v_mm_s,
        l: step.l,
        position_mm: v3(&step.position),
        rotation: std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)])),
        angular_velocity_rad_s: v3(&sample.angular_velocity),
        quaternion_wxyz: [q.w, q.i, q.j, q.k],
        rotation_vector_rad: v3(&sample.rotation_vector),
        joints_rad: joints.map(|j| j.q),
        joint_velocities_rad_s: joints.map(|j| j.qd),
        joint_accelerations_rad_s2: joints.map(|j| j.qdd),
    }
}

/// The ticks of one method of a [`Plan`](super::Plan), k = 0..=N, computed as they are
/// consumed (constant memory). The plan's own method carries the joints when a robot is
/// configured.
///
/// [`Plan::new`](super::Plan::new) has already run every tick, so the iterator cannot fail:
/// should it ever stop early, [`Ticks::error`] says why (and [`Plan::write`](super::Plan::write)
/// refuses to write a short file).
pub struct Ticks<'p> {
    stepper: Option<Stepper<'p>>,
    error: Option<PlanError>,
}

impl<'p> Ticks<'p> {
    pub(crate) fn new(stepper: Stepper<'p>) -> Ticks<'p> {
        Ticks {
            stepper: Some(stepper),
            error: None,
        }
    }

    /// An iteration that yields nothing and reports `error`.
    pub(crate) fn failed(error: PlanError) -> Ticks<'p> {
        Ticks {
            stepper: None,
            error: Some(error),
        }
    }

    /// Why the iteration stopped before tick N, if it did.
    pub fn error(&self) -> Option<&PlanError> {
        self.error.as_ref()
    }
}

impl Iterator for Ticks<'_> {
    type Item = Tick;

    #[inline]
    fn next(&mut self) -> Option<Tick> {
        let stepper = self.stepper.as_mut()?;
        match stepper.step()? {
            Ok(step) => Some(tick_of(
                &step,
                &stepper.samples().primary,
                step.joints.as_ref(),
            )),
            Err(e) => {
                self.error = Some(e);
                None
            }
        }
    }

    /// At most the ticks left; fewer only if the iteration fails (see [`Ticks::error`]).
    fn size_hint(&self) -> (usize, Option<usize>) {
        let left = self.stepper.as_ref().map_or(0, Stepper::remaining);
        let n = usize::try_from(left).unwrap_or(usize::MAX);
        (0, Some(n))
    }
}
