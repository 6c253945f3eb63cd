//! Fixed-pivot sparse LU: the factorisation structure is chosen once per topology, each pose
//! only refills numbers and repeats the same eliminations.
//!
//! Analysis (once): Markowitz ordering with threshold pivoting (|pivot| ≥ 0.1 × the column's
//! largest remaining entry) on a sample of the numbers and on the *structural* pattern (block
//! nonzeros from the topology, so entries that are zero by coincidence of geometry stay in
//! the pattern). It yields the pivot sequence and, per pivot, the rows it eliminates and the
//! columns it updates. Factor (per pose): the same operations on the new numbers; a pivot
//! that has become small (below [`PIVOT_TOL`] of its column's size) makes `factor` return
//! false and the caller falls back to the rank-revealing QR.

#![allow(clippy::needless_range_loop)] // index loops mirror the elimination formulas

/// Relative size below which a pivot is rejected at solve time.
pub const PIVOT_TOL: f64 = 1e-8;

/// Analysed structure and numeric storage (row-major m × n).
#[derive(Debug, Clone)]
pub(crate) struct SparseLu {
    m: usize,
    n: usize,
    prow: Vec<usize>,
    pcol: Vec<usize>,
    lstart: Vec<usize>,
    lrows: Vec<usize>,
    ustart: Vec<usize>,
    ucols: Vec<usize>,
    leftover: Vec<usize>,
    w: Vec<f64>,
    colmax: Vec<f64>,
}

impl SparseLu {
    /// Analyse `pattern` (row-major m × n, structural nonzeros) with sample numbers `values`.
    /// None when the sample has dependent columns (the caller keeps the QR path).
    pub(crate) fn analyse(m: usize, n: usize, pattern: &[bool], values: &[f64]) -> Option<Self> {
        let mut pat = pattern.to_vec();
        let mut v = values.to_vec();
        let mut row_done = vec![false; m];
        let mut col_done = vec![false; n];
        let colnorm: Vec<f64> = (0..n)
            .map(|j| (0..m).map(|i| v[i * n + j].abs()).fold(0.0, f64::max))
            .collect();
        let (mut prow, mut pcol) = (Vec::with_capacity(n), Vec::with_capacity(n));
        let (mut lstart, mut lrows, mut ustart, mut ucols) = (vec![0], vec![], vec![0], vec![]);
        for _ in 0..n {
            let rcount: Vec<usize> = (0..m)
                .map(|i| (0..n).filter(|&j| !col_done[j] && pat[i * n + j]).count())
                .collect();
            let mut best: Option<(usize, usize, usize, f64)> = None;
            for j in (0..n).filter(|&j| !col_done[j]) {
                let rows: Vec<usize> = (0..m).filter(|&i| !row_done[i] && pat[i * n + j]).collect();
                let big = rows.iter().map(|&i| v[i * n + j].abs()).fold(0.0, f64::max);
                if big <= 1e-9 * colnorm[j].max(f64::MIN_POSITIVE) {
                    continue;
                }
                for &i in &rows {
                    let a = v[i * n + j].abs();
                    if a < 0.1 * big {
                        continue;
                    }
                    let cost = (rcount[i] - 1) * (rows.len() - 1);
                    let better = match best {
                        None => true,
                        Some((_, _, c, bv)) => cost < c || (cost == c && a > bv),
                    };
                    if better {
                        best = Some((i, j, cost, a));
                    }
                }
            }
            let (r, c, _, _) = best?;
            row_done[r] = true;
            col_done[c] = true;
            let rows: Vec<usize> = (0..m).filter(|&i| !row_done[i] && pat[i * n + c]).collect();
            let cols: Vec<usize> = (0..n).filter(|&j| !col_done[j] && pat[r * n + j]).collect();
            let p = v[r * n + c];
            for &i in &rows {
                let l = v[i * n + c] / p;
                v[i * n + c] = l;
                for &j in &cols {
                    v[i * n + j] -= l * v[r * n + j];
                    pat[i * n + j] = true;
                }
            }
            prow.push(r);
            pcol.push(c);
            lrows.extend(&rows);
            lstart.push(lrows.len());
            ucols.extend(&cols);
            ustart.push(ucols.len());
        }
        let leftover = (0..m).filter(|&i| !row_done[i]).collect();
        Some(SparseLu {
            m,
            n,
            prow,
            pcol,
            lstart,
            lrows,
            ustart,
            ucols,
            leftover,
            w: vec![0.0; m * n],
            colmax: vec![0.0; n],
        })
    }

    /// Storage to fill before `factor` (row-major m × n; every entry must be written).
    pub(crate) fn values_mut(&mut self) -> &mut [f64] {
        &mut self.w
    }

    /// Factor the current numbers; false when a pivot is too small.
    pub(crate) fn factor(&mut self) -> bool {
        let (m, n) = (self.m, self.n);
        let w = &mut self.w;
        for j in 0..n {
            self.colmax[j] = 0.0;
        }
        for i in 0..m {
            for j in 0..n {
                self.colmax[j] = self.colmax[j].max(w[i * n + j].abs());
            }
        }
        for k in 0..n {
            let (r, c) = (self.prow[k], self.pcol[k]);
            let p = w[r * n + c];
            if p.is_nan() || p.abs() <= PIVOT_TOL * self.colmax[c] {
                return false;
            }
            let cols = &self.ucols[self.ustart[k]..self.ustart[k + 1]];
            for &i in &self.lrows[self.lstart[k]..self.lstart[k + 1]] {
                let l = w[i * n + c] / p;
                w[i * n + c] = l;
                for &j in cols {
                    w[i * n + j] -= l * w[r * n + j];
                }
            }
        }
        true
    }

    /// Solve with the factors: `b` (length m) is overwritten, `x` (length n) receives the
    /// solution; returns the norm of the unpivoted rows after elimination (zero when the
    /// equations are consistent).
    pub(crate) fn solve(&self, b: &mut [f64], x: &mut [f64]) -> f64 {
        let n = self.n;
        let w = &self.w;
        for k in 0..n {
            let (r, c) = (self.prow[k], self.pcol[k]);
            let br = b[r];
            for &i in &self.lrows[self.lstart[k]..self.lstart[k + 1]] {
                b[i] -= w[i * n + c] * br;
            }
        }
        for k in (0..n).rev() {
            let (r, c) = (self.prow[k], self.pcol[k]);
            let mut s = b[r];
            for &j in &self.ucols[self.ustart[k]..self.ustart[k + 1]] {
                s -= w[r * n + j] * x[j];
            }
            x[c] = s / w[r * n + c];
        }
        self.leftover
            .iter()
            .map(|&i| b[i] * b[i])
            .sum::<f64>()
            .sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::super::testing::SplitMix64;
    use super::*;

    #[test]
    fn fixed_pivot_lu_solves_a_sparse_system_and_rejects_a_lost_pivot() {
        let mut rng = SplitMix64::new(3);
        let (m, n) = (7, 6);
        // Banded pattern plus one consistent extra row.
        let mut pattern = vec![false; m * n];
        for i in 0..n {
            for j in i.saturating_sub(1)..(i + 2).min(n) {
                pattern[i * n + j] = true;
            }
        }
        for j in 0..n {
            pattern[(m - 1) * n + j] = true;
        }
        let values: Vec<f64> = pattern
            .iter()
            .map(|&p| if p { rng.uniform(0.5, 2.0) } else { 0.0 })
            .collect();
        let mut lu = SparseLu::analyse(m, n, &pattern, &values).unwrap();
        let x_true: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let mut b: Vec<f64> = (0..m)
            .map(|i| (0..n).map(|j| values[i * n + j] * x_true[j]).sum())
            .collect();
        lu.values_mut().copy_from_slice(&values);
        assert!(lu.factor());
        let mut x = vec![0.0; n];
        let leftover = lu.solve(&mut b, &mut x);
        assert!(leftover < 1e-12);
        for j in 0..n {
            assert!((x[j] - x_true[j]).abs() < 1e-12);
        }
        // Zero the first pivot's column: the factorisation must refuse, not divide by zero.
        let mut broken = values.clone();
        let c = lu.pcol[0];
        for i in 0..m {
            broken[i * n + c] = 0.0;
        }
        lu.values_mut().copy_from_slice(&broken);
        assert!(!lu.factor());
    }
}
