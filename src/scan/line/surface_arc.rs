//! The beam's path on the surface along one line ([`SurfaceArc`]): the section curve's arc
//! length U(v) under the probe, by 8-point Gauss-Legendre on the probe table's panels, and its
//! inverse by bracketed Newton (the derivation is `crate::scan::cscan`'s module doc).

use crate::path::quadrature::gauss8;

use super::geometry::LineGeometry;
use super::probe_table::ProbeTable;

/// Tolerance of a pulse's surface arc length, mm: Newton stops when |U(v) − i·pitch| is
/// below it (round-off of U is ~1e-13 mm on a 1 m line).
const ARC_TOL_MM: f64 = 1e-12;

/// Newton iterations allowed per pulse (converges in 3 to 5 on a smooth panel).
const MAX_NEWTON: usize = 50;

/// The surface arc length of a line's beam path against the line's parameter v, tabulated at
/// the nodes of its [`ProbeTable`].
#[derive(Debug, Clone)]
pub struct SurfaceArc {
    /// The nodes v_j, mm (the probe table's).
    v: Vec<f64>,
    /// U(v_j), mm, U(0) = 0.
    u: Vec<f64>,
}

/// |dX/dv| = |C_i'(u)| at v: the beam's surface speed per unit of line parameter.
pub(crate) fn surface_rate(line: &LineGeometry<'_>, v: f64) -> f64 {
    let u = line.u_start + line.direction() * v;
    line.surface.curve(line.index).derivative(u).norm()
}

impl SurfaceArc {
    /// Tabulates U on the probe table's nodes.
    pub fn build(line: &LineGeometry<'_>, table: &ProbeTable) -> SurfaceArc {
        let f = |v: f64| surface_rate(line, v);
        let mut u = Vec::with_capacity(table.v.len());
        u.push(0.0);
        for w in table.v.windows(2) {
            let last = u[u.len() - 1];
            u.push(last + gauss8(&f, w[0], w[1]));
        }
        SurfaceArc {
            v: table.v.clone(),
            u,
        }
    }

    /// The surface length of the line, mm.
    pub fn length_mm(&self) -> f64 {
        self.u[self.u.len() - 1]
    }

    fn panel(&self, v: f64, hint: &mut usize) -> usize {
        let m = self.v.len() - 1;
        let mut j = (*hint).min(m - 1);
        while j > 0 && self.v[j] > v {
            j -= 1;
        }
        while j + 1 < m && self.v[j + 1] <= v {
            j += 1;
        }
        *hint = j;
        j
    }

    /// U(v), mm, v clamped to [0, V].
    pub fn at(&self, line: &LineGeometry<'_>, v: f64, hint: &mut usize) -> f64 {
        let v = v.clamp(0.0, self.v[self.v.len() - 1]);
        let j = self.panel(v, hint);
        self.u[j] + gauss8(&|w| surface_rate(line, w), self.v[j], v)
    }

    /// The parameter v where U(v) = `target_mm` (clamped to [0, length]), searching from
    /// panel `*hint` (updated).
    pub fn invert(&self, line: &LineGeometry<'_>, target_mm: f64, hint: &mut usize) -> f64 {
        let m = self.v.len() - 1;
        if target_mm <= 0.0 {
            return 0.0;
        }
        if target_mm >= self.length_mm() {
            *hint = m - 1;
            return self.v[m];
        }
        let mut j = (*hint).min(m - 1);
        while j > 0 && self.u[j] > target_mm {
            j -= 1;
        }
        while j + 1 < m && self.u[j + 1] <= target_mm {
            j += 1;
        }
        *hint = j;
        let (v0, v1) = (self.v[j], self.v[j + 1]);
        let (u0, u1) = (self.u[j], self.u[j + 1]);
        let (mut lo, mut hi) = (v0, v1);
        let mut v = v0 + (v1 - v0) * ((target_mm - u0) / (u1 - u0)).clamp(0.0, 1.0);
        let f = |w: f64| surface_rate(line, w);
        for _ in 0..MAX_NEWTON {
            let r = u0 + gauss8(&f, v0, v) - target_mm;
            if r.abs() <= ARC_TOL_MM {
                break;
            }
            if r > 0.0 {
                hi = v;
            } else {
                lo = v;
            }
            let g = f(v);
            let next = if g > 0.0 { v - r / g } else { f64::NAN };
            v = if next > lo && next < hi {
                next
            } else {
                0.5 * (lo + hi)
            };
            if hi - lo <= 4.0 * f64::EPSILON * hi.abs().max(1.0) {
                break;
            }
        }
        v
    }
}
