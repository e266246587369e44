//! Streaming placement of points at increasing arc length along a [`Section`].
//!
//! Each call continues from the previous point: the arc length from X_0 is accumulated
//! incrementally (in double-double, so that ten million increments lose nothing to round-off)
//! and the new parameter is found by safeguarded Newton iteration on
//! F(u) = arc(u_prev, u) − (S_k − S_{k−1}), started from a second-order Taylor predictor
//! u(s) ≈ u_prev + s/σ − σ' s²/(2σ³) (σ = |X'|). A typical tick costs one 4-point
//! Gauss-Legendre rule, one Newton step with its curvature term (whose tiny arc is then
//! σδ + σ'δ²/2) and the evaluation of X, X', X'' at the result; nothing is allocated.

use nalgebra::Vector3;

use super::{arc_between, Curve, PathError, Pieces, Section, ARC_SLACK_MM};

/// A point placed on the section.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placed {
    /// Curve parameter of the point.
    pub u: f64,
    /// X(u), mm.
    pub position: Vector3<f64>,
    /// Unit tangent in the scan direction (from X_0 towards X_N).
    pub tangent: Vector3<f64>,
}

/// Streams the points X_k at increasing arc lengths S_k from X_0 (eqs. (19)-(21): arc length,
/// not chord). Created by [`Section::cursor`].
#[derive(Debug, Clone)]
pub struct ArcCursor<'a> {
    section: &'a Section,
    /// +1 or −1: the sign of du along the scan.
    dir: f64,
    /// Parameter of the last point placed.
    u: f64,
    /// Arc length from X_0 to X(u), as an unevaluated sum hi + lo.
    arc_hi: f64,
    arc_lo: f64,
    /// Largest arc length asked so far.
    last_s: f64,
    /// Polynomial or spline piece containing u.
    piece: usize,
    /// X, X', X'' at u.
    x: Vector3<f64>,
    d1: Vector3<f64>,
    d2: Vector3<f64>,
    /// Last unit tangent (kept where the speed vanishes).
    tangent: Vector3<f64>,
}

/// Newton iterations allowed per call; bisection safeguards guarantee progress, so this is
/// only reached by curves whose speed is near zero over long stretches.
const MAX_ITERATIONS: usize = 200;

impl<'a> ArcCursor<'a> {
    pub(crate) fn new(section: &'a Section) -> Self {
        let dir = section.direction();
        let u = section.u_start;
        let (piece, (x, d1, d2)) = match &section.curve {
            Curve::Polynomial(p) => {
                let i = p.locate(u, 0);
                (i, p.eval_in(i, u))
            }
            Curve::Spline(s) => {
                let i = s.locate(u, 0);
                (i, s.eval_in(i, u))
            }
            Curve::SmoothingSpline(s) => {
                let s = s.spline();
                let i = s.locate(u, 0);
                (i, s.eval_in(i, u))
            }
            c => (0, (c.point(u), c.derivative(u), Vector3::zeros())),
        };
        let mut cursor = ArcCursor {
            section,
            dir,
            u,
            arc_hi: 0.0,
            arc_lo: 0.0,
            last_s: 0.0,
            piece,
            x,
            d1,
            d2,
            tangent: Vector3::zeros(),
        };
        cursor.tangent = cursor.unit_tangent(d1);
        if let Curve::Polyline(p) = &section.curve {
            cursor.tangent = p.direction_of(p.segment_towards(u, dir)) * dir;
        }
        cursor
    }

    /// The section being scanned.
    pub fn section(&self) -> &'a Section {
        self.section
    }

    /// The point whose arc length from X_0 along the curve is `s_mm`: |arc(X_0, X) − s| < 1e-9 mm
    /// (in practice ~1e-12 mm). s = 0 gives X_0 and s = length gives X_N exactly.
    ///
    /// `s_mm` must be finite, within [0, length] (requests up to [`ARC_SLACK_MM`] outside are
    /// clamped) and not smaller than the previous request (again with that slack): the cursor
    /// only moves forward. O(1) per call when successive requests are close, as the ticks of
    /// a plan are.
    pub fn at(&mut self, s_mm: f64) -> Result<Placed, PathError> {
        let length = self.section.length_mm;
        if !s_mm.is_finite() {
            return Err(PathError::NonFinite {
                what: format!("the arc length asked of the cursor ({s_mm} mm)"),
            });
        }
        if s_mm < -ARC_SLACK_MM || s_mm > length + ARC_SLACK_MM {
            return Err(PathError::ArcOutOfRange {
                s_mm,
                length_mm: length,
            });
        }
        if s_mm < self.last_s - ARC_SLACK_MM {
            return Err(PathError::ArcDecreasing {
                previous_mm: self.last_s,
                requested_mm: s_mm,
            });
        }
        let s = s_mm.clamp(0.0, length).max(self.last_s);
        self.last_s = s;
        if s >= length {
            return Ok(self.finish());
        }
        match &self.section.curve {
            Curve::Line(l) => {
                let u = self.section.u_start + self.dir * s;
                Ok(Placed {
                    u,
                    position: l.point(u),
                    tangent: self.tangent,
                })
            }
            Curve::Polyline(p) => {
                let u = self.section.u_start + self.dir * s;
                let i = p.segment_towards(u, self.dir);
                Ok(Placed {
                    u,
                    position: p.point_on(i, u),
                    tangent: p.direction_of(i) * self.dir,
                })
            }
            Curve::Polynomial(p) => self.advance(p, s),
            Curve::Spline(sp) => self.advance(sp, s),
            Curve::SmoothingSpline(sp) => self.advance(sp.spline(), s),
        }
    }

    /// The placement at X_N, setting the state there.
    fn finish(&mut self) -> Placed {
        let u = self.section.u_end;
        let curve = &self.section.curve;
        let tangent = match curve {
            Curve::Polyline(p) => {
                // The last segment travelled: the one ending at u_end, in scan direction.
                p.direction_of(p.segment_towards(u, -self.dir)) * self.dir
            }
            _ => self.unit_tangent(curve.derivative(u)),
        };
        self.u = u;
        self.x = curve.point(u);
        self.tangent = tangent;
        Placed {
            u,
            position: self.x,
            tangent,
        }
    }

    fn unit_tangent(&self, d1: Vector3<f64>) -> Vector3<f64> {
        let n = d1.norm();
        if n > 0.0 && n.is_finite() {
            d1 * (self.dir / n)
        } else {
            self.tangent
        }
    }

    fn placed(&self) -> Placed {
        Placed {
            u: self.u,
            position: self.x,
            tangent: self.tangent,
        }
    }

    /// Newton from the previous point to arc length s on a smooth piecewise curve.
    #[inline]
    fn advance<P: Pieces>(&mut self, p: &P, s: f64) -> Result<Placed, PathError> {
        let ds = (s - self.arc_hi) - self.arc_lo;
        if ds.is_nan() || ds <= 0.0 {
            return Ok(self.placed());
        }
        let dir = self.dir;
        let u0 = self.u;
        // Parameter distance left to the end of the section, in the scan direction.
        let v_max = (self.section.u_end - u0) * dir;
        let sigma0 = self.d1.norm();
        // Tolerance on the residual: 1e-12 mm, or what the parameter's resolution allows.
        let tol = 1e-12f64.max(8.0 * f64::EPSILON * u0.abs().max(1.0) * sigma0);
        let mut v = if sigma0 > 0.0 {
            let dsigma = dir * self.d1.dot(&self.d2) / sigma0;
            let linear = ds / sigma0;
            let second = linear - dsigma * ds * ds / (2.0 * sigma0 * sigma0 * sigma0);
            if second > 0.0 && second < v_max {
                second
            } else {
                linear
            }
        } else {
            0.5 * v_max
        };
        if !(v > 0.0 && v < v_max) {
            v = 0.5 * v_max;
        }
        let (mut lo, mut hi) = (0.0, v_max);
        let mut hint = self.piece;
        let mut u_prev = u0;
        let mut arc = 0.0;
        let mut residual = ds;
        for _ in 0..MAX_ITERATIONS {
            let u = u0 + dir * v;
            arc += dir * arc_between(p, u_prev, u, &mut hint);
            u_prev = u;
            residual = ds - arc;
            if residual.abs() <= tol || hi - lo <= f64::EPSILON * u0.abs().max(v_max) {
                return Ok(self.accept(p, u, arc, hint));
            }
            if residual > 0.0 {
                lo = v;
            } else {
                hi = v;
            }
            let (_, d1, d2) = p.eval_in(hint, u);
            let sigma = d1.norm();
            let mut next = 0.5 * (lo + hi);
            if sigma > 0.0 {
                // Newton with the curvature term: solve σδ + σ'δ²/2 = r to O(δ³).
                let dsigma = dir * d1.dot(&d2) / sigma;
                let step = residual / sigma;
                let step = step - dsigma * step * step / (2.0 * sigma);
                let candidate = v + step;
                if candidate > lo && candidate < hi {
                    next = candidate;
                    // Short last step: its arc is σδ + σ'δ²/2, the neglected σ''δ³/6 being
                    // ~δ/panel times the σ'δ² term, itself below the tolerance.
                    if (dsigma * step * step).abs() <= tol && step.abs() <= 1e-3 * p.panel(hint) {
                        let u_new = u0 + dir * next;
                        let delta = (u_new - u) * dir;
                        arc += sigma * delta + 0.5 * dsigma * delta * delta;
                        let piece = p.locate(u_new, hint);
                        return Ok(self.accept(p, u_new, arc, piece));
                    }
                }
            }
            if next == v {
                return Ok(self.accept(p, u, arc, hint));
            }
            v = next;
        }
        Err(PathError::NoConvergence {
            s_mm: s,
            residual_mm: residual.abs(),
        })
    }

    #[inline]
    fn accept<P: Pieces>(&mut self, p: &P, u: f64, arc: f64, piece: usize) -> Placed {
        // Two-sum: arc_hi + arc_lo += arc exactly.
        let sum = self.arc_hi + arc;
        let bb = sum - self.arc_hi;
        let err = (self.arc_hi - (sum - bb)) + (arc - bb);
        self.arc_hi = sum;
        self.arc_lo += err;
        self.u = u;
        self.piece = piece;
        let (x, d1, d2) = p.eval_in(piece, u);
        self.x = x;
        self.d1 = d1;
        self.d2 = d2;
        self.tangent = self.unit_tangent(d1);
        self.placed()
    }
}
