//! One scan line: the probe held at normal incidence over one section, its ticks placed at
//! the arc lengths of the quantised trapezoid along the probe's own path, and slowed down
//! where the surface bends too sharply for the angular speed limit.
//!
//! The probe path q(v) = X(v) − h·b(v) (X the surface point, b the unit beam direction, h the
//! standoff, v ∈ [0, V] the curve parameter counted from the line's start) is tabulated on
//! panels of at most [`PANEL_MM`] whose nodes include the section curve's knots (a spline's
//! third derivative jumps there, so q's speed has a kink, which a panel straddling it would
//! smooth over: on a smoothing spline of examples/blade-scan, uniform panels put the ticks
//! 0.05 % too far apart): at each node its speed σ = |dq/dv| by a central difference (step
//! [`FD_STEP_MM`], relative error ~1e-9), and its arc length by Simpson's rule on each panel
//! (σ at the panel's middle too). The tick with arc length S_k is found by inverting the
//! cubic Hermite interpolant of s(v) through the nodes' (s, σ) (Newton, bracketed), then the
//! surface point, normal and pose are evaluated exactly at that v: the pose is exactly normal
//! to the fitted surface whatever the table's error, which only moves the tick along the path
//! by ~h⁴ s⁽⁴⁾/384 (below 1e-8 mm for panels of [`PANEL_MM`] on a blade).
//!
//! Files, bottom first (each imports only from the ones before it): `orientation_step.rs` (the
//! slowdown's test for a step in the orientation, which both rules run), `geometry.rs` (the
//! probe's path), `hermite_panel.rs` and `probe_table.rs` (its arc-length table), `plan.rs`
//! (what a line's plan holds), `slowdown.rs` (the local rule), `speed.rs` (the whole-line rule
//! and the choice between them), `surface_arc.rs` and `pulser.rs` (the beam's path on the surface and the
//! pulser's speed caps), `link.rs` (the line's linked axes), `one.rs` (one line
//! planned whole: its side, table, linked axes and speed plan).

mod geometry;
mod hermite_panel;
pub(crate) mod link;
pub(crate) mod one;
pub(crate) mod orientation_step;
mod plan;
pub(crate) mod probe_table;
pub(crate) mod pulser;
pub(crate) mod slowdown;
mod speed;
pub mod surface_arc;
mod tables;

pub use geometry::{tool_pose, x_sense, LineGeometry, ProbeSample};
pub use plan::LineSlowing;
pub use probe_table::{LineCursor, ProbeTable};
pub use tables::{share_bytes, LineTables, TableFacts};

#[cfg(test)]
pub(super) mod plan_tests;
#[cfg(test)]
pub(super) mod tests;
