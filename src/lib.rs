//! lieplan: pose planning for a six-axis manipulator carrying an ultrasonic probe.
//!
//! The method follows "A Manipulator Pose Planning Algorithm Based on Matrix Information
//! Geometry" (2024), with the corrections recorded in `docs/paper.md`:
//! positions are placed along a scan curve on a trapezoidal velocity profile quantised to the
//! controller period (eqs. 16-21, [`profile`], [`path`]); orientations come from linear
//! interpolation in so(3) (Algorithm 1, eqs. 22-24) beside geodesic and Euler-angle rivals
//! ([`orientation`]); [`analysis`] measures the result and [`robot`] turns poses into joints.
//!
//! Units: lengths in mm, time in s, angles in rad unless a name says `_deg`.
//!
//! A plan is a value: [`PlanConfig`] → [`Plan::new`] (every check, the fit, the robot,
//! auto_slow; nothing written) → [`Plan::ticks`] (an iterator, constant memory, exactly
//! `trajectory.csv`'s values) and a typed [`Plan::summary`]; files are one consumer
//! ([`Plan::write`]). A whole-blade [`Scan`] works the same way.
//!
//! ```
//! use lieplan::{Method, Plan, PlanConfig, Scan, ScanConfig, WriteOptions};
//!
//! # fn main() -> Result<(), lieplan::Error> {
//! let config = PlanConfig::read("examples/blade-section/blade-section.toml")?; // points relative to it
//! let plan = Plan::new(&config)?;                         // every check; writes nothing
//! assert_eq!(plan.len() as u64, plan.summary().n + 1);    // ticks k = 0..=N
//! for tick in plan.ticks() {
//!     let _ = (tick.k, tick.t_s, tick.s_mm, tick.v_mm_s, tick.l,
//!              tick.position_mm, tick.rotation, tick.angular_velocity_rad_s,
//!              tick.quaternion_wxyz, tick.rotation_vector_rad, tick.joints_rad);
//! }
//! for tick in plan.rival_ticks(Method::Geodesic)? { let _ = tick; }
//! let summary = plan.summary();                           // serialises to summary.json
//! # let _ = summary;
//! let out = std::env::temp_dir().join(format!("lieplan-doc-{}", std::process::id()));
//! plan.write(out.join("plan"), &WriteOptions::default())?; // the files, atomically
//!
//! let scan = Scan::new(&ScanConfig::read("examples/blade-scan/blade-scan.toml")?)?;
//! for tick in scan.ticks() {
//!     let _ = (tick.k, tick.t_s, tick.section, tick.phase, tick.position_mm, tick.rotation,
//!              tick.quaternion_wxyz, tick.track_mm, tick.track_mm_s, tick.rotary_deg,
//!              tick.rotary_deg_s, tick.joints_rad);
//! }
//! scan.write(out.join("scan"), &WriteOptions::default())?;
//! # std::fs::remove_dir_all(&out).ok();
//! # Ok(())
//! # }
//! ```
#![forbid(unsafe_code)]

pub mod analysis;
pub mod demo;
pub mod error;
pub mod exact;
pub mod io;
pub mod orientation;
pub mod path;
pub mod planner;
pub mod profile;
pub mod report;
pub mod robot;
pub mod scan;
pub mod so3;
pub mod tick;
pub mod tol;
pub mod write;

pub use error::Error;
pub use io::sink::OutputFormat;
pub use orientation::{Method, Methods, PerMethod};
pub use planner::{Plan, PlanConfig, PlanError, Ticks};
pub use scan::{Scan, ScanConfig, ScanError, ScanTicks};
pub use tick::{Phase, ScanTick, Tick};
pub use write::{FileNames, WriteError, WriteOptions};
