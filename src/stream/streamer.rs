//! A run ready to stream: its folder read back whole ([`RunFolder`]), its setpoints, its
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
        Ok(Streamer::new(setpoints, &limits))
    }

    /// `setpoints` under `limits` (a run in memory).
    pub fn new(setpoints: Setpoints, limits: &RunLimits) -> Streamer {
        let ramps = Ramps::new(&setpoints, limits);
        Streamer { setpoints, ramps }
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
