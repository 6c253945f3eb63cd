//! Householder QR with column pivoting on a column-equilibrated matrix: the rank decisions and
//! the least-squares and null-space solves behind every Davies solve.
//!
//! Each column is scaled to unit length before factoring, so lengths and forces, rates and
//! speeds, mix without one unit dominating the rank decision. A pivot is zero when it is below
//! [`RANK_TOL`] times the largest one. Storage is allocated once ([`Qr::new`]); `factor` and
//! the solves allocate nothing.

#![allow(clippy::needless_range_loop)] // index loops mirror the matrix formulas

use nalgebra::DMatrix;

/// Relative pivot tolerance of the rank decisions.
pub const RANK_TOL: f64 = 1e-9;

/// Relative tolerance on the equation residual beyond which a system is inconsistent.
pub const RESIDUAL_TOL: f64 = 1e-9;

/// In-place Householder QR with column pivoting on column-scaled storage.
#[derive(Debug, Clone)]
pub(crate) struct Qr {
    a: DMatrix<f64>,
    tau: Vec<f64>,
    perm: Vec<usize>,
    scale: Vec<f64>,
    norms: Vec<f64>,
    m: usize,
    n: usize,
    rank: usize,
}

impl Qr {
    pub(crate) fn new(m: usize, n: usize) -> Self {
        Qr {
            a: DMatrix::zeros(m.max(1), n.max(1)),
            tau: vec![0.0; n.max(1)],
            perm: (0..n.max(1)).collect(),
            scale: vec![1.0; n.max(1)],
            norms: vec![0.0; n.max(1)],
            m,
            n,
            rank: 0,
        }
    }

    /// Storage to fill (capacity rows × columns; only the top-left m × n block is used).
    pub(crate) fn matrix_mut(&mut self) -> &mut DMatrix<f64> {
        &mut self.a
    }

    pub(crate) fn rank(&self) -> usize {
        self.rank
    }

    /// The column permutation: factored column k is original column `perm()[k]`.
    pub(crate) fn perm(&self) -> &[usize] {
        &self.perm
    }

    /// Factor the top-left `m × n` block.
    pub(crate) fn factor(&mut self, m: usize, n: usize) {
        self.m = m;
        self.n = n;
        let a = &mut self.a;
        for j in 0..n {
            let norm = (0..m).map(|i| a[(i, j)] * a[(i, j)]).sum::<f64>().sqrt();
            let s = if norm > 0.0 { 1.0 / norm } else { 1.0 };
            self.scale[j] = s;
            for i in 0..m {
                a[(i, j)] *= s;
            }
            self.perm[j] = j;
        }
        let steps = m.min(n);
        let mut first = 0.0;
        self.rank = 0;
        for k in 0..steps {
            for j in k..n {
                self.norms[j] = (k..m).map(|i| a[(i, j)] * a[(i, j)]).sum::<f64>();
            }
            let p = (k..n)
                .max_by(|&x, &y| self.norms[x].total_cmp(&self.norms[y]))
                .unwrap_or(k);
            if p != k {
                a.swap_columns(p, k);
                self.perm.swap(p, k);
                self.scale.swap(p, k);
                self.norms.swap(p, k);
            }
            let alpha = self.norms[k].sqrt();
            if k == 0 {
                first = alpha;
            }
            if alpha <= RANK_TOL * first || alpha == 0.0 {
                break;
            }
            self.rank = k + 1;
            // Householder reflector H = I − τ v vᵀ with v[k] = 1, mapping column k to ∓alpha e_k.
            let x0 = a[(k, k)];
            let beta = if x0 >= 0.0 { -alpha } else { alpha };
            let v0 = x0 - beta;
            for i in k + 1..m {
                a[(i, k)] /= v0;
            }
            let tau = (beta - x0) / beta;
            self.tau[k] = tau;
            a[(k, k)] = beta;
            for j in k + 1..n {
                let mut dot = a[(k, j)];
                for i in k + 1..m {
                    dot += a[(i, k)] * a[(i, j)];
                }
                dot *= tau;
                a[(k, j)] -= dot;
                for i in k + 1..m {
                    let vi = a[(i, k)];
                    a[(i, j)] -= dot * vi;
                }
            }
        }
    }

    /// b ← Qᵀ b (length m).
    pub(crate) fn apply_qt(&self, b: &mut [f64]) {
        for k in 0..self.rank {
            let mut dot = b[k];
            for i in k + 1..self.m {
                dot += self.a[(i, k)] * b[i];
            }
            dot *= self.tau[k];
            b[k] -= dot;
            for i in k + 1..self.m {
                b[i] -= dot * self.a[(i, k)];
            }
        }
    }

    /// Back-substitute R11 y = c in place on the first `rank` entries of `c`.
    fn back_substitute(&self, c: &mut [f64]) {
        for k in (0..self.rank).rev() {
            let mut s = c[k];
            for j in k + 1..self.rank {
                s -= self.a[(k, j)] * c[j];
            }
            c[k] = s / self.a[(k, k)];
        }
    }

    /// Basic least-squares solution of A x = b (`b` is overwritten); returns the residual norm
    /// of the factored system.
    pub(crate) fn solve_basic(&self, b: &mut [f64], x: &mut [f64]) -> f64 {
        self.apply_qt(b);
        let residual = b[self.rank..self.m]
            .iter()
            .map(|r| r * r)
            .sum::<f64>()
            .sqrt();
        self.back_substitute(b);
        x[..self.n].fill(0.0);
        for k in 0..self.rank {
            x[self.perm[k]] = b[k] * self.scale[k];
        }
        residual
    }

    /// Null-space vector `j` (0 ≤ j < n − rank) into `x`, using `work` (length ≥ m).
    pub(crate) fn null_vector(&self, j: usize, work: &mut [f64], x: &mut [f64]) {
        let col = self.rank + j;
        for k in 0..self.rank {
            work[k] = -self.a[(k, col)];
        }
        self.back_substitute(work);
        x[..self.n].fill(0.0);
        for k in 0..self.rank {
            x[self.perm[k]] = work[k] * self.scale[k];
        }
        x[self.perm[col]] = self.scale[col];
    }

    /// Row `i < rank` of R·Pᵀ·S⁻¹: the independent equations in the original unknowns.
    pub(crate) fn reduced_row(&self, i: usize, row: &mut [f64]) {
        row[..self.n].fill(0.0);
        for k in i..self.n {
            row[self.perm[k]] = self.a[(i, k)] / self.scale[k];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::testing::SplitMix64;
    use super::*;

    #[test]
    fn pivoted_qr_solves_and_finds_null_space() {
        let mut rng = SplitMix64::new(7);
        for &(m, n, r) in &[(9, 9, 9), (9, 7, 7), (6, 9, 6), (9, 9, 7), (12, 10, 8)] {
            // A = L·R with inner dimension r gives rank r.
            let l = DMatrix::from_fn(m, r, |_, _| rng.uniform(-1.0, 1.0));
            let rr = DMatrix::from_fn(r, n, |_, _| rng.uniform(-1.0, 1.0) * 10.0);
            let mut a = &l * &rr;
            a.column_mut(0).scale_mut(1e3);
            let x_true = DMatrix::from_fn(n, 1, |_, _| rng.uniform(-1.0, 1.0));
            let b = &a * &x_true;
            let mut qr = Qr::new(m, n);
            qr.matrix_mut().copy_from(&a);
            qr.factor(m, n);
            assert_eq!(qr.rank(), r, "{m}x{n}");
            let mut bb: Vec<f64> = b.iter().copied().collect();
            let mut x = vec![0.0; n];
            let res = qr.solve_basic(&mut bb, &mut x);
            let ax = &a * DMatrix::from_column_slice(n, 1, &x);
            assert!((ax - &b).norm() < 1e-9 * b.norm(), "{m}x{n} residual {res}");
            let mut work = vec![0.0; m.max(n)];
            for j in 0..n - r {
                qr.null_vector(j, &mut work, &mut x);
                let an = &a * DMatrix::from_column_slice(n, 1, &x);
                assert!(an.norm() < 1e-9 * a.norm(), "{m}x{n} null {j}");
            }
        }
    }
}
