//! The probe path's arc-length table of one line ([`ProbeTable`]): panels of at most
//! [`PANEL_MM`] whose nodes include the section curve's knots, σ = |dq/dv| at each node by a
//! central difference, Simpson's rule on each panel, and the cubic Hermite inverse (the
//! module doc of [`crate::scan::line`] derives it), and the cursor that walks the line's path
//! by arc length through it ([`LineCursor`]).

use nalgebra::Vector3;

use crate::scan::error::SurfaceError;
use crate::scan::surface::Warm;
use crate::so3;

use super::geometry::{LineGeometry, ProbeSample};
use super::hermite_panel::HermitePanel;

/// Target panel length of the probe-path table, mm of curve parameter.
pub const PANEL_MM: f64 = 0.25;

/// Fewest panels of a table.
pub(crate) const MIN_PANELS: usize = 64;

/// Most panels of a table (a 1 km section at 0.25 mm): bounds the memory a config can ask for.
pub(crate) const MAX_PANELS: usize = 4_000_000;

/// Step of the central difference for the probe path's speed, mm of parameter: balances the
/// truncation error δ²|q'''|/6 (~1e-10 for curvature radii of ~10 mm) against round-off
/// ε|q|/δ (~2e-10 for coordinates of ~300 mm).
pub const FD_STEP_MM: f64 = 2.5e-4;

/// Arc length of the probe path against the line's parameter, tabulated.
#[derive(Debug, Clone)]
pub struct ProbeTable {
    /// The nodes v_j, mm of curve parameter from the line's start (v_0 = 0, v_M = V).
    pub v: Vec<f64>,
    /// s at the nodes, mm (s_0 = 0).
    pub s: Vec<f64>,
    /// ds/dv at the nodes.
    pub sigma: Vec<f64>,
    /// Largest rotation per mm of probe path over a panel, rad/mm.
    pub max_turn_rad_mm: f64,
    /// Arc length s at the middle of that panel, mm.
    pub max_turn_at_mm: f64,
    /// The tool's turning along the whole line, rad: the sum over the panels of the angle
    /// between their end orientations (a lower bound of the turning, to the panels'
    /// sampling), for the ticks the angular speed limit asks at least (`budget.rs`).
    pub total_turn_rad: f64,
    /// Arc-weighted mean of the outward normal (unit), part frame.
    pub mean_normal: Vector3<f64>,
    /// Surface length of the line, mm (∫|X'| dv by Simpson on the same panels).
    pub surface_length_mm: f64,
}

impl ProbeTable {
    /// The nodes v_0 = 0 < … < v_M = V: the curve's knots inside the line, each gap cut into
    /// equal panels of at most [`PANEL_MM`] (smaller for a short line, so that M ≥ about
    /// [`MIN_PANELS`]; larger for a huge one, so that M ≤ about [`MAX_PANELS`]).
    pub(super) fn nodes(line: &LineGeometry<'_>) -> Vec<f64> {
        let big_v = line.parameter_length();
        let panel = PANEL_MM
            .min(big_v / MIN_PANELS as f64)
            .max(big_v / MAX_PANELS as f64);
        let curve = line.surface.curve(line.index);
        let dir = line.direction();
        let mut breaks: Vec<f64> = curve
            .knots_between(line.u_start, line.u_end)
            .iter()
            .map(|&u| (u - line.u_start) * dir)
            .filter(|&v| v > 0.0 && v < big_v)
            .collect();
        if dir < 0.0 {
            breaks.reverse();
        }
        breaks.push(big_v);
        let mut nodes = Vec::with_capacity((big_v / panel) as usize + breaks.len() + 1);
        nodes.push(0.0);
        let mut from = 0.0;
        for &to in &breaks {
            let count = ((to - from) / panel).ceil().max(1.0) as usize;
            let h = (to - from) / count as f64;
            for k in 1..count {
                nodes.push(from + h * k as f64);
            }
            nodes.push(to);
            from = to;
        }
        nodes
    }

    /// Tabulates the probe path of `line`.
    pub fn build(line: &LineGeometry<'_>) -> Result<ProbeTable, SurfaceError> {
        let nodes = ProbeTable::nodes(line);
        let panels = nodes.len() - 1;
        let mut warm = Warm::default();
        let d = FD_STEP_MM;
        let speed = |v: f64, warm: &mut Warm| -> Result<(f64, f64), SurfaceError> {
            let a = line.at(v - d, warm)?;
            let b = line.at(v + d, warm)?;
            Ok((
                (b.position - a.position).norm() / (2.0 * d),
                (b.surface.position - a.surface.position).norm() / (2.0 * d),
            ))
        };
        let mut s = Vec::with_capacity(panels + 1);
        let mut sigma = Vec::with_capacity(panels + 1);
        let mut prev = line.at(0.0, &mut warm)?;
        let (mut sig_prev, mut surf_prev) = speed(0.0, &mut warm)?;
        s.push(0.0);
        sigma.push(sig_prev);
        let mut surface_length = 0.0;
        let mut max_turn = 0.0f64;
        let mut max_turn_at = 0.0;
        let mut total_turn = 0.0;
        let mut normal_sum = prev.surface.normal * 0.0;
        for j in 1..=panels {
            let v = nodes[j];
            let h = v - nodes[j - 1];
            let (sig_mid, surf_mid) = speed(v - 0.5 * h, &mut warm)?;
            let here = line.at(v, &mut warm)?;
            let (sig, surf) = speed(v, &mut warm)?;
            let ds = h / 6.0 * (sig_prev + 4.0 * sig_mid + sig);
            let s_prev = s[j - 1];
            s.push(s_prev + ds);
            sigma.push(sig);
            surface_length += h / 6.0 * (surf_prev + 4.0 * surf_mid + surf);
            let angle = so3::distance(&prev.rotation, &here.rotation);
            total_turn += angle;
            let turn = angle / ds;
            if turn > max_turn {
                max_turn = turn;
                max_turn_at = s_prev + 0.5 * ds;
            }
            normal_sum += (prev.surface.normal + here.surface.normal) * (0.5 * ds);
            prev = here;
            sig_prev = sig;
            surf_prev = surf;
        }
        let mean_normal = normal_sum.try_normalize(0.0).unwrap_or(prev.surface.normal);
        Ok(ProbeTable {
            v: nodes,
            s,
            sigma,
            max_turn_rad_mm: max_turn,
            max_turn_at_mm: max_turn_at,
            total_turn_rad: total_turn,
            mean_normal,
            surface_length_mm: surface_length,
        })
    }

    /// Length of the probe path, mm.
    pub fn length_mm(&self) -> f64 {
        self.s[self.s.len() - 1]
    }

    /// Panels.
    pub fn panels(&self) -> usize {
        self.s.len() - 1
    }

    /// The probe arc length s(v) and its derivative ds/dv at the parameter `v_mm` (clamped to
    /// [0, V]), from the same cubic Hermite interpolant [`ProbeTable::invert`] inverts (so
    /// `arc_at(invert(s)) = s` to round-off), searching from panel `*hint` (updated).
    pub fn arc_at(&self, v_mm: f64, hint: &mut usize) -> (f64, f64) {
        let v = v_mm.clamp(0.0, self.v[self.panels()]);
        let j = panel_holding(&self.v, v, *hint);
        *hint = j;
        let h = self.v[j + 1] - self.v[j];
        let tau = ((v - self.v[j]) / h).clamp(0.0, 1.0);
        let panel = self.panel(j);
        (panel.arc_mm(self.s[j], tau), panel.slope_mm(tau) / h)
    }

    /// Panel `j`'s cubic Hermite of s over τ = (v − v_j)/h.
    pub(super) fn panel(&self, j: usize) -> HermitePanel {
        let h = self.v[j + 1] - self.v[j];
        HermitePanel {
            ds_mm: self.s[j + 1] - self.s[j],
            m0_mm: h * self.sigma[j],
            m1_mm: h * self.sigma[j + 1],
        }
    }

    /// The parameter v at probe arc length `s_mm`, searching forward from panel `*hint` (which
    /// is updated). `s_mm` is clamped to [0, length]; the end returns V exactly.
    pub fn invert(&self, s_mm: f64, hint: &mut usize) -> f64 {
        let m = self.panels();
        if s_mm <= 0.0 {
            *hint = 0;
            return 0.0;
        }
        if s_mm >= self.length_mm() {
            *hint = m - 1;
            return self.v[m];
        }
        let j = panel_holding(&self.s, s_mm, *hint);
        *hint = j;
        let h = self.v[j + 1] - self.v[j];
        let tau = self
            .panel(j)
            .root(
                s_mm - self.s[j],
                super::hermite_panel::stopping_residual_mm(s_mm),
            )
            .tau;
        self.v[j] + h * tau
    }
}

/// The panel j of the increasing `nodes` (v or s of a table of M = len − 1 panels) with
/// nodes[j] ≤ x < nodes[j + 1], or the last panel for x at or past its start, or the first for
/// x below nodes[1]: searched from panel `hint` (clamped to the last), down then up, so that
/// a cursor's increasing x costs O(1) a step.
fn panel_holding(nodes: &[f64], x: f64, hint: usize) -> usize {
    let m = nodes.len() - 1;
    let mut j = hint.min(m - 1);
    while j > 0 && nodes[j] > x {
        j -= 1;
    }
    while j + 1 < m && nodes[j + 1] <= x {
        j += 1;
    }
    j
}

/// Streams the probe samples of a line at increasing probe arc length, through its table
/// borrowed (`T = &ProbeTable`) or shared (`T = Arc<ProbeTable>`: a table built for the
/// cursor, `tables.rs`).
#[derive(Debug, Clone)]
pub struct LineCursor<'a, T = &'a ProbeTable> {
    line: LineGeometry<'a>,
    table: T,
    hint: usize,
    warm: Warm,
}

impl<'a, T: std::ops::Deref<Target = ProbeTable>> LineCursor<'a, T> {
    /// A cursor at the line's start.
    pub fn new(line: LineGeometry<'a>, table: T) -> LineCursor<'a, T> {
        LineCursor {
            line,
            table,
            hint: 0,
            warm: Warm::default(),
        }
    }

    /// The probe at arc length `s_mm` of its path from the line's start.
    pub fn at(&mut self, s_mm: f64) -> Result<ProbeSample, SurfaceError> {
        let v = self.table.invert(s_mm, &mut self.hint);
        self.line.at(v, &mut self.warm)
    }
}
