//! A C² function of the probe's arc length for an external axis that moves during a line
//! (the linked rotary θ(s), rad, and track d(s), mm): the not-a-knot cubic spline through
//! values on equally spaced samples s_j = j·h, j = 0..=n.
//!
//! Not-a-knot (the third derivative continuous at s_1 and s_{n−1}) rather than natural: a
//! natural spline forces y″ = 0 at the ends, which bends a rotary law whose target is curved
//! there by O(h²·y″); not-a-knot reproduces every cubic exactly (so a linear law, the rotary of
//! a cylinder scanned round its axis, to round-off). With the moments M_j = y″(s_j):
//!
//! ```text
//! M_{j−1} + 4 M_j + M_{j+1} = 6 (y_{j+1} − 2 y_j + y_{j−1}) / h²,   j = 1..n−1
//! M_0 = 2 M_1 − M_2,   M_n = 2 M_{n−1} − M_{n−2}                  (not-a-knot)
//! ```
//!
//! The end conditions fold into rows 1 and n−1 (6 M_1 = r_1, 6 M_{n−1} = r_{n−1}), and the
//! rows between form a diagonally dominant tridiagonal system (the Thomas algorithm, stable).

/// Fewest segments: the not-a-knot rows need n ≥ 4.
pub const MIN_SEGMENTS: usize = 4;

/// A cubic spline through equally spaced samples; see the module's doc.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisSpline {
    h: f64,
    y: Vec<f64>,
    m: Vec<f64>,
}

impl AxisSpline {
    /// The spline through `y` at s_j = j·length/(y.len() − 1). `None` when there are fewer
    /// than [`MIN_SEGMENTS`] + 1 values, the length is not finite and positive, or a value is
    /// not finite.
    pub fn through(length: f64, y: Vec<f64>) -> Option<AxisSpline> {
        let n = y.len().checked_sub(1)?;
        if n < MIN_SEGMENTS || !(length.is_finite() && length > 0.0) {
            return None;
        }
        if !y.iter().all(|v| v.is_finite()) {
            return None;
        }
        let h = length / n as f64;
        let r: Vec<f64> = (0..=n)
            .map(|j| {
                if j == 0 || j == n {
                    0.0
                } else {
                    6.0 * (y[j + 1] - 2.0 * y[j] + y[j - 1]) / (h * h)
                }
            })
            .collect();
        let mut m = vec![0.0; n + 1];
        m[1] = r[1] / 6.0;
        m[n - 1] = r[n - 1] / 6.0;
        // rows 2..=n−2 (n ≥ 4: at least one): M_{j−1} + 4 M_j + M_{j+1} = r_j, with M_1 and
        // M_{n−1} moved to the right-hand side; Thomas: forward sweep, back substitution
        let (lo, hi) = (2, n - 2);
        let mut c = vec![0.0; n + 1];
        let mut d = vec![0.0; n + 1];
        for j in lo..=hi {
            let rhs =
                r[j] - if j == lo { m[1] } else { 0.0 } - if j == hi { m[n - 1] } else { 0.0 };
            let (c_prev, d_prev) = if j == lo {
                (0.0, 0.0)
            } else {
                (c[j - 1], d[j - 1])
            };
            let denom = 4.0 - c_prev;
            c[j] = 1.0 / denom;
            d[j] = (rhs - d_prev) / denom;
        }
        m[hi] = d[hi];
        for j in (lo..hi).rev() {
            m[j] = d[j] - c[j] * m[j + 1];
        }
        m[0] = 2.0 * m[1] - m[2];
        m[n] = 2.0 * m[n - 1] - m[n - 2];
        Some(AxisSpline { h, y, m })
    }

    /// Number of segments n.
    pub fn segments(&self) -> usize {
        self.y.len() - 1
    }

    /// The length covered, mm (n·h).
    pub fn length(&self) -> f64 {
        self.h * self.segments() as f64
    }

    /// Sample spacing h, mm.
    pub fn spacing(&self) -> f64 {
        self.h
    }

    /// The segment of `s` and the offset in it; `s` is clamped to [0, length].
    fn locate(&self, s: f64) -> (usize, f64) {
        let n = self.segments();
        let s = s.clamp(0.0, self.length());
        let j = ((s / self.h).floor() as usize).min(n - 1);
        (j, s - j as f64 * self.h)
    }

    /// y(s), y′(s), y″(s) (per mm and per mm²); `s` is clamped to [0, length], so the value
    /// at the ends is held (the axis at rest before and after the line).
    pub fn eval(&self, s: f64) -> (f64, f64, f64) {
        let (j, t) = self.locate(s);
        let h = self.h;
        let (m0, m1) = (self.m[j], self.m[j + 1]);
        let (y0, y1) = (self.y[j], self.y[j + 1]);
        let u = h - t;
        let a = y0 / h - m0 * h / 6.0;
        let b = y1 / h - m1 * h / 6.0;
        let y = m0 * u * u * u / (6.0 * h) + m1 * t * t * t / (6.0 * h) + a * u + b * t;
        let d1 = -m0 * u * u / (2.0 * h) + m1 * t * t / (2.0 * h) - a + b;
        let d2 = (m0 * u + m1 * t) / h;
        (y, d1, d2)
    }

    /// y(s).
    pub fn value(&self, s: f64) -> f64 {
        self.eval(s).0
    }

    /// The largest |y′| and |y″| on segment `j`, exactly: y″ is linear on it (its largest
    /// magnitude at an end), y′ quadratic (at an end or where y″ = 0).
    pub fn segment_bounds(&self, j: usize) -> (f64, f64) {
        let h = self.h;
        let (m0, m1) = (self.m[j], self.m[j + 1]);
        let s0 = j as f64 * h;
        let mut d1 = self.eval(s0).1.abs().max(self.eval(s0 + h).1.abs());
        if (m0 > 0.0) != (m1 > 0.0) && m0 != m1 {
            let t = h * m0 / (m0 - m1);
            if t > 0.0 && t < h {
                d1 = d1.max(self.eval(s0 + t).1.abs());
            }
        }
        (d1, m0.abs().max(m1.abs()))
    }

    /// The values at the samples.
    pub fn samples(&self) -> &[f64] {
        &self.y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cubic_is_reproduced_exactly() {
        // not-a-knot reproduces cubics: y = 1 + 2s − 0.3s² + 0.01s³ on [0, 10]
        let f = |s: f64| 1.0 + 2.0 * s - 0.3 * s * s + 0.01 * s * s * s;
        let n = 20;
        let y = (0..=n).map(|j| f(10.0 * j as f64 / n as f64)).collect();
        let sp = AxisSpline::through(10.0, y).unwrap();
        for i in 0..=1000 {
            let s = 10.0 * i as f64 / 1000.0;
            let (v, d1, d2) = sp.eval(s);
            assert!((v - f(s)).abs() < 1e-12, "{s}: {v} vs {}", f(s));
            assert!((d1 - (2.0 - 0.6 * s + 0.03 * s * s)).abs() < 1e-11);
            assert!((d2 - (-0.6 + 0.06 * s)).abs() < 1e-10);
        }
    }

    #[test]
    fn it_interpolates_and_is_c2_on_a_smooth_function() {
        let n = 64;
        let y: Vec<f64> = (0..=n).map(|j| (3.0 * j as f64 / n as f64).sin()).collect();
        let sp = AxisSpline::through(3.0, y.clone()).unwrap();
        let h = sp.spacing();
        for (j, yj) in y.iter().enumerate() {
            assert!((sp.value(j as f64 * h) - yj).abs() < 1e-15);
        }
        // continuity of y′ and y″ across every knot
        for j in 1..n {
            let s = j as f64 * h;
            let (_, a1, a2) = sp.eval(s - 1e-12);
            let (_, b1, b2) = sp.eval(s + 1e-12);
            assert!((a1 - b1).abs() < 1e-9 && (a2 - b2).abs() < 1e-9);
        }
        // the error of a cubic spline: h⁴·max|y⁗|·5/384 ≈ 3e-8 here
        for i in 0..=999 {
            let s = 3.0 * i as f64 / 999.0;
            assert!((sp.value(s) - s.sin()).abs() < 3e-8);
            assert!((sp.eval(s).2 + s.sin()).abs() < 1e-3);
        }
        // the segment bounds hold on a fine sampling of each segment
        for j in 0..n {
            let (d1, d2) = sp.segment_bounds(j);
            for i in 0..=50 {
                let (_, e1, e2) = sp.eval((j as f64 + i as f64 / 50.0) * h);
                assert!(e1.abs() <= d1 * (1.0 + 1e-12) && e2.abs() <= d2 * (1.0 + 1e-12));
            }
        }
    }

    #[test]
    fn too_few_or_bad_samples_are_refused() {
        assert!(AxisSpline::through(1.0, vec![0.0; 4]).is_none());
        assert!(AxisSpline::through(0.0, vec![0.0; 10]).is_none());
        assert!(AxisSpline::through(1.0, vec![0.0, 1.0, f64::NAN, 0.0, 0.0, 0.0]).is_none());
        assert!(AxisSpline::through(1.0, vec![0.0; 5]).is_some());
        // fewer values still, down to none
        for k in 0..4 {
            assert!(
                AxisSpline::through(1.0, vec![0.0; k]).is_none(),
                "{k} values"
            );
        }
        // a length that is not finite and positive, a value that is not finite
        for length in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN, -1.0] {
            assert!(
                AxisSpline::through(length, vec![0.0; 10]).is_none(),
                "{length}"
            );
        }
        assert!(AxisSpline::through(1.0, vec![0.0, 1.0, f64::INFINITY, 0.0, 0.0]).is_none());
    }

    /// y = s − (s − c)³/3: y′ = 1 − (s − c)², y″ = −2(s − c), a cubic (reproduced exactly).
    fn peaked_cubic(c: f64) -> impl Fn(f64) -> (f64, f64, f64) {
        move |s: f64| {
            (
                s - (s - c).powi(3) / 3.0,
                1.0 - (s - c).powi(2),
                -2.0 * (s - c),
            )
        }
    }

    #[test]
    fn a_cubic_is_reproduced_exactly_with_the_fewest_segments() {
        // n = 4 and 5: the not-a-knot rows fold into the one or two rows of the system
        let f = peaked_cubic(1.3);
        for n in [MIN_SEGMENTS, MIN_SEGMENTS + 1] {
            let y = (0..=n).map(|j| f(3.0 * j as f64 / n as f64).0).collect();
            let sp = AxisSpline::through(3.0, y).unwrap();
            for i in 0..=300 {
                let s = 3.0 * i as f64 / 300.0;
                let (v, d1, d2) = sp.eval(s);
                let (w, w1, w2) = f(s);
                // values of magnitude ≤ 3, a few hundred ulps of round-off in the moments
                assert!(
                    (v - w).abs() < 1e-13 && (d1 - w1).abs() < 1e-12,
                    "n = {n}, s = {s}"
                );
                assert!((d2 - w2).abs() < 1e-11, "n = {n}, s = {s}: {d2} vs {w2}");
            }
        }
    }

    #[test]
    fn the_segment_bounds_are_the_exact_maxima() {
        // on [0, 10] with h = 0.4, c = 4.3 lies inside segment 10 ([4.0, 4.4]): there |y′|
        // peaks at 1 between the ends (0.91 and 0.99) and y″ changes sign (0.6 to −0.2, and
        // −0.6 to 0.2 for −y); on the other segments both maxima are at an end. Exact up to
        // the spline's round-off (|y′| ≤ 33 here, 1e-12 of it).
        let c = 4.3;
        let f = peaked_cubic(c);
        let n = 25;
        for sign in [1.0, -1.0] {
            let y = (0..=n)
                .map(|j| sign * f(10.0 * j as f64 / n as f64).0)
                .collect();
            let sp = AxisSpline::through(10.0, y).unwrap();
            let h = sp.spacing();
            let mut peaked = 0;
            for j in 0..n {
                let (a, b) = (j as f64 * h, (j + 1) as f64 * h);
                let end1 = f(a).1.abs().max(f(b).1.abs());
                let want1 = if a < c && c < b {
                    peaked += 1;
                    1.0
                } else {
                    end1
                };
                let want2 = f(a).2.abs().max(f(b).2.abs());
                let (d1, d2) = sp.segment_bounds(j);
                assert!(
                    (d1 - want1).abs() < 1e-10,
                    "{sign}y, segment {j}: |y′| ≤ {d1}, want {want1}"
                );
                assert!(
                    (d2 - want2).abs() < 1e-10,
                    "{sign}y, segment {j}: |y″| ≤ {d2}, want {want2}"
                );
            }
            assert_eq!(peaked, 1);
        }
    }

    #[test]
    fn outside_the_line_the_ends_are_held() {
        let f = peaked_cubic(4.3);
        let n = 25;
        let y: Vec<f64> = (0..=n).map(|j| f(10.0 * j as f64 / n as f64).0).collect();
        let sp = AxisSpline::through(10.0, y.clone()).unwrap();
        assert_eq!(sp.segments(), n);
        assert_eq!(sp.samples(), &y[..]);
        // h = 10/25 rounded, times 25: within an ulp of 10
        assert!((sp.length() - 10.0).abs() < 2e-15, "{}", sp.length());
        assert!((sp.spacing() - 0.4).abs() < 1e-16);
        for s in [-5.0, -1e-3] {
            assert_eq!(sp.eval(s), sp.eval(0.0), "{s}");
        }
        for s in [10.0 + 1e-3, 15.0, 1e6] {
            assert_eq!(sp.eval(s), sp.eval(10.0), "{s}");
        }
        assert!((sp.value(-5.0) - f(0.0).0).abs() < 1e-12);
        assert!((sp.value(15.0) - f(10.0).0).abs() < 1e-12);
    }
}
