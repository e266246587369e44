//! L D Lᵀ factors of a symmetric positive definite pentadiagonal matrix, their solves and
//! the band of the inverse (Hutchinson & de Hoog 1985): the banded core that the open
//! smoothing system (`smoothing/`) and the periodic one's leading block (`periodic.rs`)
//! share.

use super::PathError;

/// Below this (in absolute value) a decaying solution is zero: 2^-970, far above the subnormal
/// range (below 2^-1022) and far below anything a coordinate or a leverage can feel.
const NEGLIGIBLE: f64 = 1.0e-292;

/// L D Lᵀ factors of a symmetric positive definite pentadiagonal matrix (the open system's M,
/// and the periodic system's leading block, `periodic.rs`).
pub(crate) struct Factors {
    d: Vec<f64>,
    l1: Vec<f64>,
    l2: Vec<f64>,
}

impl Factors {
    /// L D Lᵀ of the m × m symmetric pentadiagonal matrix with diagonal `a0(i)`, first
    /// off-diagonal `a1(i)` = M_{i,i+1} and second `a2(i)` = M_{i,i+2}, in O(m). Refuses a
    /// pivot that is not finite and > 0 (the matrix is not positive definite to round-off).
    pub(crate) fn new(
        m: usize,
        a0: impl Fn(usize) -> f64,
        a1: impl Fn(usize) -> f64,
        a2: impl Fn(usize) -> f64,
    ) -> Result<Factors, PathError> {
        let mut d = vec![0.0; m];
        let mut l1 = vec![0.0; m]; // l1[i] = L[i][i−1]
        let mut l2 = vec![0.0; m]; // l2[i] = L[i][i−2]
        for i in 0..m {
            let mut di = a0(i);
            if i >= 1 {
                di -= l1[i] * l1[i] * d[i - 1];
            }
            if i >= 2 {
                di -= l2[i] * l2[i] * d[i - 2];
            }
            if !(di.is_finite() && di > 0.0) {
                return Err(PathError::SingularSystem {
                    what: "smoothing spline's",
                });
            }
            d[i] = di;
            if i + 2 < m {
                l2[i + 2] = a2(i) / di;
            }
            if i + 1 < m {
                let carry = if i >= 1 {
                    l2[i + 1] * d[i - 1] * l1[i]
                } else {
                    0.0
                };
                l1[i + 1] = (a1(i) - carry) / di;
            }
        }
        Ok(Factors { d, l1, l2 })
    }

    /// The band of S = M⁻¹ (Hutchinson & de Hoog 1985): S_ii, S_{i,i+1}, S_{i,i+2} (the last
    /// one or two of the off-diagonals are 0), from the last row up:
    /// S_ij = δ_ij/d_i − L_{i+1,i} S_{i+1,j} − L_{i+2,i} S_{i+2,j} for j ≥ i. O(m).
    pub(crate) fn band_inverse(&self) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let m = self.d.len();
        let mut s0 = vec![0.0; m];
        let mut s1 = vec![0.0; m];
        let mut s2 = vec![0.0; m];
        for i in (0..m).rev() {
            let a = if i + 1 < m { self.l1[i + 1] } else { 0.0 };
            let b = if i + 2 < m { self.l2[i + 2] } else { 0.0 };
            let s_next0 = if i + 1 < m { s0[i + 1] } else { 0.0 };
            let s_next1 = if i + 1 < m { s1[i + 1] } else { 0.0 };
            let s_next2 = if i + 2 < m { s0[i + 2] } else { 0.0 };
            s2[i] = -a * s_next1 - b * s_next2;
            s1[i] = -a * s_next0 - b * s_next1;
            s0[i] = 1.0 / self.d[i] - a * s1[i] - b * s2[i];
        }
        (s0, s1, s2)
    }

    /// x ← M⁻¹ x.
    pub(crate) fn solve_in_place(&self, x: &mut [f64]) {
        self.substitute::<false>(x);
    }

    /// x ← M⁻¹ x for a right-hand side whose solution decays away from where it is nonzero
    /// (the periodic system's seam columns, `periodic.rs`): values below [`NEGLIGIBLE`] are
    /// set to zero as they arise. Without it the decaying tail passes through subnormal
    /// numbers, whose arithmetic is some 100 times slower: it made a periodic solve of 200,000
    /// knots five times slower than the open one. A value that small changes nothing an O(1)
    /// entry adds to.
    pub(crate) fn solve_decaying_in_place(&self, x: &mut [f64]) {
        self.substitute::<true>(x);
    }

    #[inline]
    fn substitute<const FLUSH: bool>(&self, x: &mut [f64]) {
        let flush = |v: f64| {
            if FLUSH && v.abs() < NEGLIGIBLE {
                0.0
            } else {
                v
            }
        };
        let m = x.len();
        for i in 0..m {
            let mut v = x[i];
            if i >= 1 {
                v -= self.l1[i] * x[i - 1];
            }
            if i >= 2 {
                v -= self.l2[i] * x[i - 2];
            }
            x[i] = flush(v);
        }
        for (v, d) in x.iter_mut().zip(&self.d) {
            *v /= d;
        }
        for i in (0..m).rev() {
            let mut v = x[i];
            if i + 1 < m {
                v -= self.l1[i + 1] * x[i + 1];
            }
            if i + 2 < m {
                v -= self.l2[i + 2] * x[i + 2];
            }
            x[i] = flush(v);
        }
    }
}
