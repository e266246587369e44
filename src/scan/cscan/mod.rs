//! The C-scan grid (docs/cscan.md): pulses at a fixed pitch of the beam's path on
//! the surface, the pulse rate that needs, and the spacing of neighbouring lines against the
//! beam ([`spacing`]). Pure maths, no I/O: the pulses are streamed ([`LinePulses`]) and
//! written by [`crate::scan::Scan::write`] as `triggers.csv`.
//!
//! The beam's surface point on line i is the section point X(v) = C_i(u_start ± v) the probe
//! is posed over ([`super::line::tool_pose`]: the tool point is X less the standoff along the
//! beam, tilt included), so the beam's surface path is the section curve itself and its arc
//! length is U(v) = ∫₀ᵛ |C_i'(u(w))| dw, by 8-point Gauss-Legendre on the probe table's panels
//! (split at the curve's knots, where the integrand is smooth: error ~1e-15 relative on
//! 0.25 mm panels). Pulse i sits where U(v) = i·pitch (Newton on U' = |C'|, bracketed in the
//! panel), at probe arc length s* = s(v) (the probe table's Hermite interpolant, the one the
//! ticks are placed by). Between ticks k and k+1 the probe runs at the tick's constant speed
//! along its path (the quantised trapezoid's model, eq. 19), so the pulse's time is
//! t = (k + τ)·T with τ = (s* − S_k)/(S_{k+1} − S_k), and the tool orientation at t is the
//! geodesic R_k·exp(τ·log(R_kᵀR_{k+1})) (eq. 14) between the ticks' poses.
//!
//! Files: `pulses.rs` (the pulses, streamed), `spacing.rs` (neighbouring lines against the
//! beam), `grid.rs` (the C-scan grid of a planned scan), `summary.rs` (`summary.json`'s
//! `cscan` block). The pulser's speed caps and the beam's surface arc are a line's
//! (`scan/line/pulser.rs`, `scan/line/surface_arc.rs`).

pub mod grid;
pub mod pulses;
pub mod spacing;
pub mod summary;

pub use pulses::{PulseLine, ScanPulses};
