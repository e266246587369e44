//! The fitted surface: the sections' curves and, between them, the span direction, so that
//! every point of a section has a surface normal (not only the curve's in-plane normal).
//!
//! At the point X = C_i(u) of section i with unit tangent T = C_i'(u)/|C_i'(u)|, the span
//! direction S comes from the points where the neighbouring sections cross the normal plane
//! of C_i at X, {p : (p − X)·T = 0}: P_j = C_j(w_j) with (C_j(w_j) − X)·T = 0, solved by
//! Newton from the previous solution (warm start) or, the first time, from the nearest point
//! of C_j. S is the derivative, at X, of the parabola through three such points parametrised
//! by chord length (sections i−1, i, i+1 inside the blade; i, i+1, i+2 at the first section
//! and i−2, i−1, i at the last, one-sided; with only two sections, the difference of the
//! two). All three points lie in the normal plane, so S ⟂ T exactly, and the surface normal
//! is n = ±(T × S)/|T × S|, its sign chosen by the outside rule.
//!
//! Why the normal plane rather than the same arc fraction or the nearest point: it needs no
//! correspondence between the sections' ends (a laser line that starts a little earlier on
//! one section changes nothing), and the component of S along T, which is what the
//! nearest-point and same-fraction rules disagree about, does not enter T × S. The parabola
//! makes S accurate to O(h²) in the section spacing h, even when the spacing varies.

use nalgebra::Vector3;

use super::error::SurfaceError;
use super::sections::MeasuredSection;
use crate::path::Curve;

/// Newton iterations allowed for one plane crossing.
const MAX_NEWTON: usize = 64;

/// Relative step at which the plane crossing is converged: the next step would be of the
/// order of its square, far below round-off.
const NEWTON_STEP_REL: f64 = 1e-12;

/// |T × S| below this (for unit T and S) means the span direction runs along the section:
/// the sections do not span a surface there.
const DEGENERATE_SIN: f64 = 1e-9;

/// A point of the surface on a section.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfacePoint {
    /// Curve parameter on the section, mm.
    pub u: f64,
    /// X = C_i(u), mm.
    pub position: Vector3<f64>,
    /// Unit tangent towards increasing u.
    pub tangent: Vector3<f64>,
    /// Unit span direction towards increasing section index, ⟂ tangent.
    pub span: Vector3<f64>,
    /// Unit normal T × S (not yet oriented by the outside rule).
    pub normal: Vector3<f64>,
}

/// Warm starts of the plane crossings on the sections i−2, i−1, i+1, i+2.
#[derive(Debug, Clone, Copy, Default)]
pub struct Warm {
    w: [Option<f64>; 4],
}

/// The sections' curves in scan order.
#[derive(Debug, Clone, Copy)]
pub struct Surface<'a> {
    curves: Curves<'a>,
}

/// Where a [`Surface`]'s curves live.
#[derive(Debug, Clone, Copy)]
enum Curves<'a> {
    /// Curves given one by one.
    Each(&'a [&'a Curve]),
    /// The fitted curves of a scan's measured sections.
    Measured(&'a [MeasuredSection]),
}

/// The root of g(w) = (C(w) − x)·t by Newton's method from `w`, each step at most `max_step`;
/// `damped`: a step that does not reduce |g| is halved until it does (at most
/// [`MAX_HALVINGS`] times). `None` when the derivative vanishes, g is not finite, a damped
/// step finds no decrease, or [`MAX_NEWTON`] steps do not converge.
fn newton(
    curve: &Curve,
    x: &Vector3<f64>,
    t: &Vector3<f64>,
    mut w: f64,
    max_step: f64,
    damped: bool,
) -> Option<f64> {
    let g_at = |w: f64| (curve.point(w) - x).dot(t);
    let mut g = g_at(w);
    for _ in 0..MAX_NEWTON {
        let dg = curve.derivative(w).dot(t);
        if !(dg.abs() > 1e-12 && g.is_finite()) {
            return None;
        }
        let mut step = (g / dg).clamp(-max_step, max_step);
        if damped {
            let mut halvings = 0;
            loop {
                let next = g_at(w - step);
                if next.abs() < g.abs() || step.abs() <= NEWTON_STEP_REL * (1.0 + w.abs()) {
                    g = next;
                    break;
                }
                halvings += 1;
                if halvings > MAX_HALVINGS {
                    return None;
                }
                step *= 0.5;
            }
        }
        w -= step;
        if !damped {
            g = g_at(w);
        }
        if step.abs() <= NEWTON_STEP_REL * (1.0 + w.abs()) {
            return Some(w);
        }
    }
    None
}

/// Halvings of a damped Newton step before it is given up (2⁻⁶⁰ of a step: round-off).
const MAX_HALVINGS: usize = 60;

/// Derivative at `at` of the parabola through (t_m, p_m), m = 0, 1, 2 (distinct t).
fn lagrange_derivative(t: [f64; 3], p: [Vector3<f64>; 3], at: f64) -> Vector3<f64> {
    let l0 = ((at - t[1]) + (at - t[2])) / ((t[0] - t[1]) * (t[0] - t[2]));
    let l1 = ((at - t[0]) + (at - t[2])) / ((t[1] - t[0]) * (t[1] - t[2]));
    let l2 = ((at - t[0]) + (at - t[1])) / ((t[2] - t[0]) * (t[2] - t[1]));
    p[0] * l0 + p[1] * l1 + p[2] * l2
}

impl<'a> Surface<'a> {
    /// The surface of these curves, in scan (span) order; at least two.
    pub fn new(curves: &'a [&'a Curve]) -> Surface<'a> {
        Surface {
            curves: Curves::Each(curves),
        }
    }

    /// The surface of a scan's measured sections, in scan order.
    pub fn of_sections(sections: &'a [MeasuredSection]) -> Surface<'a> {
        Surface {
            curves: Curves::Measured(sections),
        }
    }

    /// Number of sections.
    pub fn len(&self) -> usize {
        match self.curves {
            Curves::Each(c) => c.len(),
            Curves::Measured(s) => s.len(),
        }
    }

    /// Whether there are no sections.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Curve of section `i`.
    #[inline]
    pub fn curve(&self, i: usize) -> &'a Curve {
        match self.curves {
            Curves::Each(c) => c[i],
            Curves::Measured(s) => &s[i].curve,
        }
    }

    /// Where section `j` crosses the plane through `x` normal to `t`, from the warm start.
    fn crossing(
        &self,
        i: usize,
        j: usize,
        u: f64,
        x: &Vector3<f64>,
        t: &Vector3<f64>,
        warm: &mut Option<f64>,
    ) -> Result<Vector3<f64>, SurfaceError> {
        let curve = self.curve(j);
        let (d0, d1) = curve.domain();
        let max_step = 0.25 * (d1 - d0).abs().max(1.0);
        let start = match *warm {
            Some(w) => w,
            None => curve.closest_parameter(x),
        };
        // Newton's steps, and when they do not converge (round a nose of a tapering blade the
        // crossing moves fast, and from the last tick's a full step can overshoot to the far
        // flank and back, for ever) the damped steps from there, then from the nearest point
        let found = newton(curve, x, t, start, max_step, false)
            .or_else(|| newton(curve, x, t, start, max_step, true))
            .or_else(|| {
                let nearest = curve.closest_parameter(x);
                newton(curve, x, t, nearest, max_step, true)
            });
        match found {
            Some(w) => {
                *warm = Some(w);
                Ok(curve.point(w))
            }
            None => Err(SurfaceError::NoCrossing {
                section: i,
                neighbour: j,
                u,
            }),
        }
    }

    /// Where section `j` crosses the normal plane of section `i` at its point `x` (unit
    /// tangent `t`, parameter `u`, for the error): the parameter on `j` and the point, by
    /// Newton from `*warm` (updated) or, when it is `None`, from the nearest point of `j`.
    /// The parameter may lie outside `j`'s domain (the curve extended): callers check.
    ///
    /// # Errors
    /// [`SurfaceError::NoCrossing`] when Newton does not converge.
    pub fn crossing_on(
        &self,
        i: usize,
        j: usize,
        u: f64,
        x: &Vector3<f64>,
        t: &Vector3<f64>,
        warm: &mut Option<f64>,
    ) -> Result<(f64, Vector3<f64>), SurfaceError> {
        let p = self.crossing(i, j, u, x, t, warm)?;
        Ok((warm.unwrap_or(u), p))
    }

    /// The surface point of section `i` at parameter `u`, with its tangent, span direction and
    /// (unoriented) normal. `warm` carries the plane crossings from one call to the next: pass
    /// the same one for nearby points of the same section (a fresh [`Warm::default`] starts
    /// from the nearest points).
    ///
    /// # Errors
    /// [`SurfaceError::NoCrossing`] when a neighbour does not cross the normal plane near the
    /// point, [`SurfaceError::Degenerate`] when the tangent vanishes or the span direction
    /// runs along it.
    pub fn point(&self, i: usize, u: f64, warm: &mut Warm) -> Result<SurfacePoint, SurfaceError> {
        let curve = self.curve(i);
        let x = curve.point(u);
        let d = curve.derivative(u);
        let speed = d.norm();
        if !(speed > 0.0 && speed.is_finite()) {
            return Err(SurfaceError::Degenerate {
                section: i,
                u,
                what: "the curve's tangent vanishes",
            });
        }
        let t = d / speed;
        let n = self.len();
        let mut cross = |offset: isize, slot: usize| -> Result<Vector3<f64>, SurfaceError> {
            let j = (i as isize + offset) as usize;
            Ok(self.crossing(i, j, u, &x, &t, &mut warm.w[slot])? - x)
        };
        // positions relative to X, so that round-off does not depend on where the part sits
        let s = if n == 2 {
            if i == 0 {
                cross(1, 2)?
            } else {
                -cross(-1, 1)?
            }
        } else if i == 0 {
            let p1 = cross(1, 2)?;
            let p2 = cross(2, 3)?;
            let h1 = p1.norm();
            let h2 = (p2 - p1).norm();
            lagrange_derivative([0.0, h1, h1 + h2], [Vector3::zeros(), p1, p2], 0.0)
        } else if i == n - 1 {
            let p1 = cross(-1, 1)?;
            let p0 = cross(-2, 0)?;
            let h2 = p1.norm();
            let h1 = (p1 - p0).norm();
            lagrange_derivative([-(h1 + h2), -h2, 0.0], [p0, p1, Vector3::zeros()], 0.0)
        } else {
            let pm = cross(-1, 1)?;
            let pp = cross(1, 2)?;
            lagrange_derivative(
                [-pm.norm(), 0.0, pp.norm()],
                [pm, Vector3::zeros(), pp],
                0.0,
            )
        };
        let s_norm = s.norm();
        if !(s_norm > 0.0 && s_norm.is_finite()) {
            return Err(SurfaceError::Degenerate {
                section: i,
                u,
                what: "neighbouring sections coincide here: no span direction",
            });
        }
        let span = s / s_norm;
        let c = t.cross(&span);
        let c_norm = c.norm();
        if c_norm < DEGENERATE_SIN {
            return Err(SurfaceError::Degenerate {
                section: i,
                u,
                what: "the span direction runs along the section",
            });
        }
        Ok(SurfacePoint {
            u,
            position: x,
            tangent: t,
            span,
            normal: c / c_norm,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parabola_derivative_is_exact_for_quadratics() {
        // p(t) = (t², 3t, 1): p'(t) = (2t, 3, 0)
        let p = |t: f64| Vector3::new(t * t, 3.0 * t, 1.0);
        let ts = [-0.7, 0.0, 1.3];
        let ps = ts.map(p);
        for (at, want) in [(0.0, 0.0), (-0.7, -1.4), (1.3, 2.6)] {
            let d = lagrange_derivative(ts, ps, at);
            assert!((d - Vector3::new(want, 3.0, 0.0)).norm() < 1e-14, "{d}");
        }
    }
}

#[cfg(test)]
mod examples {
    #[test]
    fn a_plane_rising_along_x_has_its_normal() {
        use crate::path::line;
        use crate::scan::surface::{Surface, Warm};
        use nalgebra::Vector3;
        // two straight sections along y, 10 mm apart along x, the second 1 mm higher: a plane
        // rising along x with slope 0.1
        let a = line(Vector3::new(0.0, 0.0, 0.0), Vector3::new(0.0, 50.0, 0.0)).unwrap();
        let b = line(Vector3::new(10.0, 0.0, 1.0), Vector3::new(10.0, 50.0, 1.0)).unwrap();
        let curves = [&a, &b];
        let surface = Surface::new(&curves);
        let p = surface.point(0, 20.0, &mut Warm::default()).unwrap();
        let want = Vector3::new(-0.1, 0.0, 1.0).normalize();
        assert!((p.normal - want).norm() < 1e-15 || (p.normal + want).norm() < 1e-15);
    }

    #[test]
    fn a_crossing_round_a_nose_is_found_where_newtons_steps_cycle() {
        use crate::path::{fit_points, Curve, FitSpec, OutlierRule};
        use crate::scan::surface::{newton, Surface};
        use nalgebra::Vector3;
        // two closed sections of a tapering blade 15 mm apart (tests/laser_fits.rs): chords 60
        // and 59.25 mm, a 1.2 mm nose; the normal plane at the first's nose crosses the second
        // near its own nose, 5 mm of parameter from the crossing of the tick before
        let section = |x: f64, a: f64| -> Curve {
            let pts: Vec<Vector3<f64>> = (0..400)
                .map(|i| {
                    let t =
                        -0.5 * std::f64::consts::PI + std::f64::consts::TAU * f64::from(i) / 400.0;
                    let thin = 1.0 - 0.9 * ((1.0 + t.cos()) / 2.0).powi(2);
                    let y = a * t.cos();
                    Vector3::new(
                        x,
                        y - a,
                        6.0 * thin * t.sin() + 3.0 * (1.0 - (y / a).powi(2)),
                    )
                })
                .collect();
            let spec = FitSpec::Spline {
                outliers: OutlierRule::Off,
                closed: true,
            };
            fit_points(&pts, &spec).unwrap().curve
        };
        let curves = [section(0.0, 30.0), section(15.0, 29.625)];
        let refs: Vec<&Curve> = curves.iter().collect();
        let surface = Surface::new(&refs);
        let u = 93.280_814_439_511_99;
        let (x, t) = (curves[0].point(u), curves[0].derivative(u).normalize());
        let stale = 97.255_892_527_576_92;
        // Newton's own steps from there: to the far flank and back, never converging
        let (d0, d1) = curves[1].domain();
        assert!(newton(&curves[1], &x, &t, stale, 0.25 * (d1 - d0), false).is_none());
        let mut warm = Some(stale);
        let (w, p) = surface.crossing_on(0, 1, u, &x, &t, &mut warm).unwrap();
        assert!((p - x).dot(&t).abs() < 1e-9, "{}", (p - x).dot(&t));
        // the crossing beside the nose (the plane crosses the section again on the far flank,
        // 23 mm of parameter on)
        assert!((w - 92.27).abs() < 0.05, "w = {w}");
    }

    #[test]
    fn closed_sections_have_the_surface_normal_across_their_seam() {
        use crate::path::{fit_points, Curve, FitSpec, OutlierRule};
        use crate::scan::surface::{Surface, Warm};
        use nalgebra::Vector3;
        use std::f64::consts::TAU;
        // a cylinder of radius 20 mm along z, measured as three closed sections 5 mm apart
        let curves: Vec<Curve> = (0..3)
            .map(|k| {
                let pts: Vec<Vector3<f64>> = (0..180)
                    .map(|i| {
                        let a = TAU * i as f64 / 180.0 + 0.01 * k as f64;
                        Vector3::new(20.0 * a.cos(), 20.0 * a.sin(), 5.0 * k as f64)
                    })
                    .collect();
                fit_points(
                    &pts,
                    &FitSpec::Spline {
                        outliers: OutlierRule::Off,
                        closed: true,
                    },
                )
                .unwrap()
                .curve
            })
            .collect();
        let refs: Vec<&Curve> = curves.iter().collect();
        let surface = Surface::new(&refs);
        let (_, period) = curves[1].domain();
        for u in [
            0.0,
            1e-6,
            0.3,
            0.5 * period,
            period - 0.3,
            period - 1e-6,
            period,
        ] {
            let mut warm = Warm::default();
            let p = surface.point(1, u, &mut warm).unwrap();
            let radial = Vector3::new(p.position.x, p.position.y, 0.0).normalize();
            // the interpolating spline of 180 points on a circle errs by ~R(2π/180)⁴/384 ≈ 8e-8 of
            // the radius: the normal is radial to 1e-6
            let e = p.normal.cross(&radial).norm();
            assert!(e < 1e-6, "u = {u}: normal off the radius by {e:e}");
        }
    }
}
