//! Reinsch's system for a closed (periodic) profile: the cyclic counterpart of the banded
//! system in `smoothing/`, solved and inverted within its band in O(n).
//!
//! Knots t_0 < … < t_{n−1} round a closed curve of period P (mm), spacings h_i = t_{i+1} − t_i
//! with the closing chord h_{n−1} = t_0 + P − t_{n−1}; indices run modulo n. The periodic
//! smoothing spline g minimises Σ_i (y_i − g(t_i))² + λ ∮ g''² dt among periodic C² cubics
//! (Green & Silverman, *Nonparametric Regression and Generalized Linear Models*, § 2.3 with
//! every index cyclic): with γ_i = g''(t_i) at *every* knot, Qᵀg = Rγ where Q is n × n with
//! column j holding 1/h_{j−1}, −1/h_{j−1} − 1/h_j, 1/h_j in rows j − 1, j, j + 1, and R the
//! cyclic tridiagonal Gram matrix, R_jj = (h_{j−1} + h_j)/3, R_{j,j+1} = h_j/6. Then
//! (R + λ QᵀQ) γ = Qᵀy and g = y − λQγ, as in the open case (Green & Silverman eq. 2.21).
//! M = R + λQᵀQ is symmetric positive definite (R is) and cyclic pentadiagonal: nonzero where
//! the cyclic distance of i and j is at most 2.
//!
//! **Solve.** M is bordered: its leading (n − 2)² block B is pentadiagonal (no pair of its
//! indices is cyclically within 2 across the seam: those pairs involve n − 2 or n − 1), the
//! last two rows and columns carry the corners. With E = M[0..n−2, n−2..n], C the last 2 × 2
//! block, W = B⁻¹E (two banded solves) and the Schur complement S = C − EᵀW (2 × 2, positive
//! definite): x₂ = S⁻¹(b₂ − Eᵀ B⁻¹ b₁), x₁ = B⁻¹b₁ − W x₂. This is the Sherman–Morrison–Woodbury
//! correction of the banded solver by the two seam columns, O(n).
//!
//! **Band of M⁻¹.** The influence matrix A = I − λQM⁻¹Qᵀ needs, for its diagonal, the entries
//! of M⁻¹ whose indices are cyclically within 2. By the block inverse
//! M⁻¹ = [B⁻¹ + W S⁻¹ Wᵀ, −W S⁻¹; −S⁻¹Wᵀ, S⁻¹]: the band of B⁻¹ by Hutchinson and de Hoog's
//! recursion on B's factors, plus the rank-2 term, O(1) per entry. `tests` check the result
//! against the dense inverse of the same matrix, and tests/closed.rs the whole fit against a
//! dense numpy solve.
//!
//! λ = 0 gives the periodic interpolating cubic spline (γ = R⁻¹Qᵀy, g = y).

use super::pentadiagonal::Factors;
use super::PathError;

/// The cyclic system on fixed spacings; see the module docs.
#[derive(Debug, Clone)]
pub(crate) struct Cyclic {
    /// h_0 … h_{n−1} (the last the closing chord), mm.
    h: Vec<f64>,
    /// 1/h_i.
    inv: Vec<f64>,
    /// R_{i,i+d} and (QᵀQ)_{i,i+d} (indices mod n) for d = 0, 1, 2, computed once from
    /// [`Cyclic::r`] and [`Cyclic::q`]: M at any λ is read from them (a solve per λ does no
    /// index arithmetic mod n).
    r_diag: [Vec<f64>; 3],
    qq_diag: [Vec<f64>; 3],
}

/// The factored cyclic M at one λ.
pub(crate) struct CyclicFactors {
    /// B = M[0..p, 0..p], p = n − 2.
    b: Factors,
    /// The two seam columns of M above C: E[k][i] = M[i][p + k].
    e: [Vec<f64>; 2],
    /// W = B⁻¹E.
    w: [Vec<f64>; 2],
    /// S⁻¹, S = C − EᵀW.
    s_inv: [[f64; 2]; 2],
}

impl Cyclic {
    /// The system on the cyclic spacings `h` (n ≥ 3, each finite and > 0: the caller checks).
    pub(crate) fn new(h: Vec<f64>) -> Cyclic {
        let n = h.len();
        let inv = h.iter().map(|x| 1.0 / x).collect();
        let mut c = Cyclic {
            h,
            inv,
            r_diag: Default::default(),
            qq_diag: Default::default(),
        };
        let r_diag = std::array::from_fn(|d| (0..n).map(|i| c.r(i, (i + d) % n)).collect());
        let qq_diag = std::array::from_fn(|d| (0..n).map(|i| c.qq(i, (i + d) % n)).collect());
        c.r_diag = r_diag;
        c.qq_diag = qq_diag;
        c
    }

    /// Number of knots n.
    pub(crate) fn len(&self) -> usize {
        self.h.len()
    }

    fn prev(&self, i: usize) -> usize {
        (i + self.len() - 1) % self.len()
    }

    fn next(&self, i: usize) -> usize {
        (i + 1) % self.len()
    }

    /// Q_{kj}: column j is 1/h_{j−1}, −1/h_{j−1} − 1/h_j, 1/h_j in rows j − 1, j, j + 1 (distinct
    /// for n ≥ 3). Q is symmetric.
    fn q(&self, k: usize, j: usize) -> f64 {
        let pj = self.prev(j);
        if k == j {
            -self.inv[pj] - self.inv[j]
        } else if k == pj {
            self.inv[pj]
        } else if k == self.next(j) {
            self.inv[j]
        } else {
            0.0
        }
    }

    /// R_ij.
    fn r(&self, i: usize, j: usize) -> f64 {
        if i == j {
            (self.h[self.prev(i)] + self.h[i]) / 3.0
        } else if j == self.next(i) {
            self.h[i] / 6.0
        } else if j == self.prev(i) {
            self.h[j] / 6.0
        } else {
            0.0
        }
    }

    /// (QᵀQ)_ij = Σ_k Q_ki Q_kj (k over the rows of column i).
    fn qq(&self, i: usize, j: usize) -> f64 {
        [self.prev(i), i, self.next(i)]
            .iter()
            .map(|&k| self.q(k, i) * self.q(k, j))
            .sum()
    }

    /// M_ij = R_ij + λ (QᵀQ)_ij, from the stored diagonals (zero beyond cyclic distance 2).
    #[inline]
    fn m(&self, lambda: f64, i: usize, j: usize) -> f64 {
        let n = self.len();
        let ahead = (j + n - i) % n;
        let (d, from) = if ahead <= 2 {
            (ahead, i)
        } else if n - ahead <= 2 {
            (n - ahead, j)
        } else {
            return 0.0;
        };
        self.r_diag[d][from] + lambda * self.qq_diag[d][from]
    }

    /// Factors M at λ ≥ 0; refuses a system that is not positive definite to round-off.
    pub(crate) fn factor(&self, lambda: f64) -> Result<CyclicFactors, PathError> {
        let n = self.len();
        let p = n - 2;
        let b = Factors::new(
            p,
            |i| self.m(lambda, i, i),
            |i| self.m(lambda, i, i + 1),
            |i| self.m(lambda, i, i + 2),
        )?;
        let e: [Vec<f64>; 2] =
            std::array::from_fn(|k| (0..p).map(|i| self.m(lambda, i, p + k)).collect());
        let w: [Vec<f64>; 2] = std::array::from_fn(|k| {
            let mut x = e[k].clone();
            // B⁻¹ of a column nonzero only at its ends decays towards the middle
            b.solve_decaying_in_place(&mut x);
            x
        });
        let dot = |a: &[f64], c: &[f64]| a.iter().zip(c).map(|(x, y)| x * y).sum::<f64>();
        let s = [
            [
                self.m(lambda, p, p) - dot(&e[0], &w[0]),
                self.m(lambda, p, p + 1) - dot(&e[0], &w[1]),
            ],
            [
                self.m(lambda, p + 1, p) - dot(&e[1], &w[0]),
                self.m(lambda, p + 1, p + 1) - dot(&e[1], &w[1]),
            ],
        ];
        // S is symmetric in exact arithmetic; its two off-diagonals agree to round-off
        let off = 0.5 * (s[0][1] + s[1][0]);
        let det = s[0][0] * s[1][1] - off * off;
        if !(det.is_finite() && det > 0.0 && s[0][0] > 0.0) {
            return Err(PathError::SingularSystem {
                what: "periodic smoothing spline's",
            });
        }
        let s_inv = [[s[1][1] / det, -off / det], [-off / det, s[0][0] / det]];
        Ok(CyclicFactors { b, e, w, s_inv })
    }

    /// (Qᵀy)_j = δ_j − δ_{j−1}, δ_i = (y_{i+1} − y_i)/h_i (cyclic).
    pub(crate) fn qt(&self, y: &[f64]) -> Vec<f64> {
        let n = self.len();
        let delta: Vec<f64> = (0..n)
            .map(|i| (y[self.next(i)] - y[i]) * self.inv[i])
            .collect();
        (0..n).map(|j| delta[j] - delta[self.prev(j)]).collect()
    }

    /// g = y − λQγ.
    pub(crate) fn values(&self, lambda: f64, y: &[f64], gamma: &[f64]) -> Vec<f64> {
        let mut g = y.to_vec();
        for (j, &gj) in gamma.iter().enumerate() {
            let s = lambda * gj;
            let pj = self.prev(j);
            g[pj] -= s * self.inv[pj];
            g[j] += s * (self.inv[pj] + self.inv[j]);
            g[self.next(j)] -= s * self.inv[j];
        }
        g
    }

    /// 1 − A_ii = λ (Q M⁻¹ Qᵀ)_ii for every knot, from the band of M⁻¹ (module docs).
    pub(crate) fn free(&self, lambda: f64, f: &CyclicFactors) -> Vec<f64> {
        let n = self.len();
        let p = n - 2;
        let (s0, s1, s2) = f.b.band_inverse();
        let binv = |j: usize, k: usize| {
            let (lo, hi) = if j <= k { (j, k) } else { (k, j) };
            match hi - lo {
                0 => s0[lo],
                1 => s1[lo],
                2 => s2[lo],
                // pairs of B cyclically within 2 are within 2 in B's own order (module docs)
                _ => unreachable!("B⁻¹ asked outside its band"),
            }
        };
        let minv = |j: usize, k: usize| -> f64 {
            match (j < p, k < p) {
                (true, true) => {
                    let mut v = binv(j, k);
                    for a in 0..2 {
                        for b in 0..2 {
                            v += f.w[a][j] * f.s_inv[a][b] * f.w[b][k];
                        }
                    }
                    v
                }
                (true, false) => -(0..2).map(|b| f.w[b][j] * f.s_inv[b][k - p]).sum::<f64>(),
                (false, true) => -(0..2).map(|b| f.w[b][k] * f.s_inv[b][j - p]).sum::<f64>(),
                (false, false) => f.s_inv[j - p][k - p],
            }
        };
        (0..n)
            .map(|i| {
                // row i of Q (symmetric): 1/h_{i−1}, −1/h_{i−1} − 1/h_i, 1/h_i in columns
                // i − 1, i, i + 1
                let pi = self.prev(i);
                let cols = [pi, i, self.next(i)];
                let row = [self.inv[pi], -self.inv[pi] - self.inv[i], self.inv[i]];
                let mut quad = 0.0;
                for (a, &j) in cols.iter().enumerate() {
                    for (b, &k) in cols.iter().enumerate() {
                        quad += row[a] * row[b] * minv(j, k);
                    }
                }
                lambda * quad
            })
            .collect()
    }
}

impl CyclicFactors {
    /// x ← M⁻¹ x (the bordered solve of the module docs).
    pub(crate) fn solve_in_place(&self, x: &mut [f64]) {
        let p = x.len() - 2;
        let (b1, b2) = x.split_at_mut(p);
        self.b.solve_in_place(b1);
        let r: [f64; 2] = std::array::from_fn(|k| {
            b2[k]
                - self.e[k]
                    .iter()
                    .zip(b1.iter())
                    .map(|(a, c)| a * c)
                    .sum::<f64>()
        });
        let x2: [f64; 2] =
            std::array::from_fn(|k| self.s_inv[k][0] * r[0] + self.s_inv[k][1] * r[1]);
        for (i, v) in b1.iter_mut().enumerate() {
            *v -= self.w[0][i] * x2[0] + self.w[1][i] * x2[1];
        }
        b2.copy_from_slice(&x2);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    fn spacings(n: usize) -> Vec<f64> {
        (0..n).map(|i| 1.0 + 0.4 * (1.3 * i as f64).sin()).collect()
    }

    /// The dense M, Q and R of the same system, built from the definitions (not from `m`).
    fn dense(h: &[f64], lambda: f64) -> (DMatrix<f64>, DMatrix<f64>) {
        let n = h.len();
        let mut q = DMatrix::zeros(n, n);
        let mut r = DMatrix::zeros(n, n);
        for j in 0..n {
            let (pj, nj) = ((j + n - 1) % n, (j + 1) % n);
            q[(pj, j)] += 1.0 / h[pj];
            q[(j, j)] += -1.0 / h[pj] - 1.0 / h[j];
            q[(nj, j)] += 1.0 / h[j];
            r[(j, j)] += (h[pj] + h[j]) / 3.0;
            r[(j, nj)] += h[j] / 6.0;
            r[(nj, j)] += h[j] / 6.0;
        }
        let m = &r + q.transpose() * &q * lambda;
        (m, q)
    }

    #[test]
    fn bordered_solve_and_band_match_the_dense_inverse() {
        for n in [3usize, 4, 5, 6, 7, 12, 31] {
            let c = Cyclic::new(spacings(n));
            for lambda in [0.0, 1e-3, 0.7, 30.0, 1e4] {
                let (m, q) = dense(&c.h, lambda);
                let f = c.factor(lambda).unwrap();
                let mi = m.clone().try_inverse().unwrap();
                let sv = m.singular_values();
                let cond = sv.max() / sv.min();
                // the dense and the bordered routes each err by about ε·cond(M)
                let tol = 1e-15 * cond.max(1e2);
                let b: Vec<f64> = (0..n).map(|i| (0.7 * i as f64).cos()).collect();
                let mut x = b.clone();
                f.solve_in_place(&mut x);
                let exact = &mi * DVector::from_column_slice(&b);
                for i in 0..n {
                    assert!(
                        (x[i] - exact[i]).abs() < 10.0 * tol * exact.amax().max(1.0),
                        "n {n} λ {lambda} i {i}: {} vs {}",
                        x[i],
                        exact[i]
                    );
                }
                // 1 − A_ii against the dense λ (Q M⁻¹ Qᵀ)_ii
                let k = &q * &mi * q.transpose() * lambda;
                let free = c.free(lambda, &f);
                let scale = k.amax().max(1.0);
                for i in 0..n {
                    assert!(
                        (free[i] - k[(i, i)]).abs() < 10.0 * tol * scale,
                        "n {n} λ {lambda} i {i}: {} vs {}",
                        free[i],
                        k[(i, i)]
                    );
                }
            }
        }
    }
}
