//! A run ready to stream: its folder read back whole ([`RunFolder`]) or a plan or a scan in
//! memory ([`Streamer::of_plan`], [`Streamer::of_scan`]), its setpoints, its
//! limits and its stop ramps; [`Streamer::stream`] runs it over a [`Link`] (EGM's UDP, or the
//! dry run's simulated controller).

use std::path::Path;
use std::sync::atomic::AtomicBool;

use crate::io::output::run::{RunFolder, RunFolderError};

use super::guards::Axes;
use super::limits::LimitsError;
use super::ramp::{Ramps, RunLimits};
use super::record::Record;
use super::session::{Guards, Outcome, Session};
use super::setpoints::{Setpoints, SetpointsError};
use super::sim::SimController;
use super::udp::{run, Link, SimLink, StreamError, Tally};

/// Why a folder cannot be streamed.
#[derive(Debug, thiserror::Error)]
pub enum StreamerError {
    /// Not one whole run.
    #[error(transparent)]
    Folder(#[from] RunFolderError),
    /// Its setpoints cannot be streamed (a FAIL verdict, no joints, a bad row).
    #[error(transparent)]
    Setpoints(#[from] SetpointsError),
    /// Its limits cannot be read.
    #[error(transparent)]
    Limits(#[from] LimitsError),
}

/// A run ready to stream.
#[derive(Debug, Clone)]
pub struct Streamer {
    model: Option<String>,
    setpoints: Setpoints,
    ramps: Ramps,
}

/// The dry run's controller: a first-order lag of this time constant, s …
pub const SIM_TAU_S: f64 = 0.01;
/// … after this many cycles of dead time (EGM lags 10-20 ms).
pub const SIM_DELAY_CYCLES: usize = 2;

impl Streamer {
    /// The run in `dir`, refused before anything is sent when it is not one whole run, its
    /// verdict is FAIL, it has no joints, or its tables or limits cannot be read.
    ///
    /// # Errors
    /// [`StreamerError`], naming the folder and the file at fault.
    pub fn open(dir: &Path) -> Result<Streamer, StreamerError> {
        let folder = RunFolder::open(dir)?;
        let setpoints = Setpoints::of_folder(&folder)?;
        let limits = RunLimits::of_folder(&folder)?;
        let mut streamer = Streamer::new(setpoints, &limits);
        streamer.model = super::limits::robot_model(&folder)?;
        Ok(streamer)
    }

    /// A plan in memory, as the folder it writes would stream.
    ///
    /// # Errors
    /// [`StreamerError::Setpoints`]: its verdict is FAIL, or it has no robot.
    pub fn of_plan(plan: &crate::Plan) -> Result<Streamer, StreamerError> {
        let (setpoints, limits) = super::in_memory::of_plan(plan)?;
        let mut streamer = Streamer::new(setpoints, &limits);
        streamer.model = plan.setup().robot.as_ref().map(|r| r.model().to_string());
        Ok(streamer)
    }

    /// A scan in memory, as the folder it writes would stream.
    ///
    /// # Errors
    /// [`StreamerError::Setpoints`]: its verdict is FAIL, or it has no robot.
    pub fn of_scan(scan: &crate::Scan) -> Result<Streamer, StreamerError> {
        let (setpoints, limits) = super::in_memory::of_scan(scan)?;
        let mut streamer = Streamer::new(setpoints, &limits);
        streamer.model = scan.setup().robot.as_ref().map(|r| r.model().to_string());
        Ok(streamer)
    }

    /// The run's robot model (`robot.model`), when read from a folder.
    pub fn model(&self) -> Option<&str> {
        self.model.as_deref()
    }

    /// `setpoints` under `limits` (a run in memory). The external axes streamed are the
    /// run's own: a scan without `[track]` (or `[rotary]`) streams no track (rotary), whatever
    /// its table's column holds; the rest keep their order (track, then rotary).
    pub fn new(mut setpoints: Setpoints, limits: &RunLimits) -> Streamer {
        for s in &mut setpoints.ticks {
            if !limits.has_track {
                s.track_mm = None;
            }
            if !limits.has_rotary {
                s.rotary_deg = None;
            }
        }
        let ramps = Ramps::new(&setpoints, limits);
        Streamer {
            model: None,
            setpoints,
            ramps,
        }
    }

    /// The setpoints.
    pub fn setpoints(&self) -> &Setpoints {
        &self.setpoints
    }

    /// The stop ramps.
    pub fn ramps(&self) -> &Ramps {
        &self.ramps
    }

    /// A fresh session under `guards`.
    pub fn session(&self, guards: Guards) -> Session {
        Session::new(self.ramps.clone(), self.setpoints.period_s, guards)
    }

    /// The dry run's controller: at tick 0, reporting every period (rounded to whole ms,
    /// EGM's `tm` unit; at least 1), following by [`SIM_TAU_S`] after [`SIM_DELAY_CYCLES`].
    pub fn simulated(&self) -> SimLink {
        let cycle_ms = (self.setpoints.period_s * 1000.0).round().max(1.0) as u32;
        let start = Axes::from(&self.setpoints.ticks[0]);
        SimLink::new(SimController::new(
            cycle_ms,
            SIM_TAU_S,
            SIM_DELAY_CYCLES,
            start,
        ))
    }

    /// Streams the run over `link` under `guards`, writing `record`; `stop` (set by a signal
    /// handler) asks for the stop ramp.
    ///
    /// # Errors
    /// [`StreamError`].
    pub fn stream(
        &self,
        link: &mut dyn Link,
        guards: Guards,
        record: Option<&mut Record>,
        stop: &AtomicBool,
    ) -> Result<(Outcome, Tally), StreamError> {
        let mut session = self.session(guards);
        run(&mut session, link, record, stop, guards.timeout_ms)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stream::ramp::Rates;
    use crate::stream::setpoints::Setpoint;

    #[test]
    fn only_the_runs_own_external_axes_are_streamed() {
        let tick = |k: f64| Setpoint {
            joints_deg: [k; 6],
            track_mm: Some(10.0 * k),
            rotary_deg: Some(-k),
        };
        let setpoints = Setpoints {
            period_s: 0.004,
            ticks: (0..5).map(|k| tick(k as f64)).collect(),
            path_mm: (0..5).map(|k| k as f64).collect(),
            on_line: vec![true; 5],
        };
        let limits = |has_track, has_rotary| RunLimits {
            joints: [Rates::default(); 6],
            track: Rates::default(),
            rotary: Rates::default(),
            path_line: Rates::default(),
            path_other: Rates::default(),
            has_track,
            has_rotary,
        };
        let only_rotary = Streamer::new(setpoints.clone(), &limits(false, true));
        let s = only_rotary.ramps().setpoint(2.0);
        assert_eq!((s.track_mm, s.rotary_deg), (None, Some(-2.0)));
        let both = Streamer::new(setpoints.clone(), &limits(true, true));
        let s = both.ramps().setpoint(3.0);
        assert_eq!((s.track_mm, s.rotary_deg), (Some(30.0), Some(-3.0)));
        let neither = Streamer::new(setpoints, &limits(false, false));
        assert!(neither
            .setpoints()
            .ticks
            .iter()
            .all(|s| s.track_mm.is_none() && s.rotary_deg.is_none()));
    }
}
