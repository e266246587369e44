//! lieplan: pose planning for a six-axis manipulator carrying an ultrasonic probe.
//!
//! The method follows "A Manipulator Pose Planning Algorithm Based on Matrix Information
//! Geometry" (2024), with the corrections recorded in `docs/errata.md`:
//! positions are placed along a scan curve on a trapezoidal velocity profile quantised to the
//! controller period (eqs. 16-21, [`profile`], [`path`]); orientations come from linear
//! interpolation in so(3) (Algorithm 1, eqs. 22-24) beside geodesic and Euler-angle rivals
//! ([`plan`]); [`analysis`] measures the result and [`robot`] turns poses into joints.
//!
//! Units: lengths in mm, time in s, angles in rad unless a name says `_deg`.
#![forbid(unsafe_code)]

pub mod analysis;
pub mod bench;
pub mod cli;
pub mod demo;
pub mod error;
pub mod io;
pub mod path;
pub mod plan;
pub mod profile;
pub mod report;
pub mod robot;
pub mod run;
pub mod scan;
pub mod so3;
pub mod tol;

pub use error::Error;
