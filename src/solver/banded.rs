//! A banded LU with partial pivoting (the scheme of LAPACK's `dgbtrf`/`dgbtrs`) for the Newton
//! matrix of a window of car bodies (`multirate.rs`). The bodies couple only to their neighbours,
//! so in the window's order the matrix has a few diagonals on each side of the main one, and a
//! window of every body of a 300-car train (606 unknowns) factorises in O(m) work where a dense
//! LU would take O(m³).
//!
//! Row i is stored over the columns i - kl ..= i + kl + ku: pivoting brings rows up to kl below
//! into row i's place, widening U's band by kl.

pub struct BandedLu {
    m: usize,
    kl: usize,
    ku: usize,
    /// Stored width of a row: 2 kl + ku + 1.
    width: usize,
    values: Vec<f64>,
    /// The row swapped with row k at elimination step k.
    pivots: Vec<usize>,
    /// The factors as the solve reads them, copied out by `factor`: per column k the kl
    /// multipliers below its pivot (zero past the last row), per row k of U the kl + ku entries
    /// right of its diagonal (zero past the last column), and one over each diagonal entry. The
    /// band's own storage strides through a column, and a division sat on the backward sweep's
    /// critical path.
    lower: Vec<f64>,
    upper: Vec<f64>,
    inverse_diagonal: Vec<f64>,
}

impl BandedLu {
    /// A zero m x m matrix with `kl` diagonals below the main one and `ku` above.
    pub fn new(m: usize, kl: usize, ku: usize) -> BandedLu {
        let width = 2 * kl + ku + 1;
        BandedLu {
            m,
            kl,
            ku,
            width,
            values: vec![0.0; m * width],
            pivots: vec![0; m],
            lower: vec![0.0; m * kl],
            upper: vec![0.0; m * (kl + ku)],
            inverse_diagonal: vec![0.0; m],
        }
    }

    /// The lower and upper bandwidths of a pattern (per column, its rows).
    pub fn bandwidths(columns: &[Vec<usize>]) -> (usize, usize) {
        let (mut kl, mut ku) = (0, 0);
        for (c, rows) in columns.iter().enumerate() {
            for &r in rows {
                kl = kl.max(r.saturating_sub(c));
                ku = ku.max(c.saturating_sub(r));
            }
        }
        (kl, ku)
    }

    fn at(&self, i: usize, c: usize) -> usize {
        debug_assert!(c + self.kl >= i && c + self.kl - i < self.width, "({i}, {c}) outside the band");
        i * self.width + c + self.kl - i
    }

    /// Sets every entry to zero (before the matrix is assembled anew).
    pub fn clear(&mut self) {
        self.values.iter_mut().for_each(|v| *v = 0.0);
    }

    /// Adds `v` to entry (i, c), which must lie within the bandwidths given to `new`.
    pub fn add(&mut self, i: usize, c: usize, v: f64) {
        assert!(c <= i + self.ku && i <= c + self.kl, "entry ({i}, {c}) outside the band ({}, {})", self.kl, self.ku);
        let k = self.at(i, c);
        self.values[k] += v;
    }

    /// Sets I - c A for A given by columns (`pattern[j]` its rows, `values[j]` the entries),
    /// within the bandwidths given to `new`, in place of what was stored.
    pub fn set_identity_minus(&mut self, c: f64, pattern: &[Vec<usize>], values: &[Vec<f64>]) {
        self.clear();
        for (j, (rows, vals)) in pattern.iter().zip(values).enumerate() {
            let d = self.at(j, j);
            self.values[d] += 1.0;
            for (&r, &v) in rows.iter().zip(vals) {
                assert!(
                    j <= r + self.ku && r <= j + self.kl,
                    "entry ({r}, {j}) outside the band ({}, {})",
                    self.kl,
                    self.ku
                );
                let k = self.at(r, j);
                self.values[k] -= c * v;
            }
        }
    }

    /// Factorises in place; false when a pivot column is zero or not finite (singular).
    pub fn factor(&mut self) -> bool {
        let m = self.m;
        for k in 0..m {
            let last = (k + self.kl).min(m - 1);
            let right = (k + self.kl + self.ku).min(m - 1);
            let mut p = k;
            for i in k + 1..=last {
                if self.values[self.at(i, k)].abs() > self.values[self.at(p, k)].abs() {
                    p = i;
                }
            }
            let pivot = self.values[self.at(p, k)];
            if pivot == 0.0 || !pivot.is_finite() {
                return false;
            }
            self.pivots[k] = p;
            if p != k {
                // Both rows' columns k ..= right are contiguous; row p's come later.
                let (a, b, n) = (self.at(k, k), self.at(p, k), right - k + 1);
                let (head, tail) = self.values.split_at_mut(b);
                head[a..a + n].swap_with_slice(&mut tail[..n]);
            }
            let n = right - k;
            for i in k + 1..=last {
                let ik = self.at(i, k);
                let l = self.values[ik] / pivot;
                self.values[ik] = l;
                if l != 0.0 {
                    // Row k's columns k + 1 ..= right and row i's same columns, both contiguous;
                    // row i's start (i - k)(width - 1) >= kl + ku entries after row k's.
                    let (src, dst) = (self.at(k, k + 1), self.at(i, k + 1));
                    let (head, tail) = self.values.split_at_mut(dst);
                    for (x, &y) in tail[..n].iter_mut().zip(&head[src..src + n]) {
                        *x -= l * y;
                    }
                }
            }
        }
        self.copy_out_factors();
        true
    }

    /// Copies L's multipliers, U's rows and U's inverse diagonal into the solve's layout.
    fn copy_out_factors(&mut self) {
        let (m, kl, ku, width) = (self.m, self.kl, self.ku, self.width);
        let wu = kl + ku;
        for k in 0..m {
            // Column k's entries below the diagonal step by width - 1 through the band.
            for j in 0..kl {
                self.lower[k * kl + j] =
                    if k + 1 + j < m { self.values[k * width + kl + (j + 1) * (width - 1)] } else { 0.0 };
            }
            let row = k * width + kl;
            for j in 0..wu {
                self.upper[k * wu + j] = if k + 1 + j < m { self.values[row + 1 + j] } else { 0.0 };
            }
            self.inverse_diagonal[k] = 1.0 / self.values[row];
        }
    }

    /// Solves A x = b in place with the factorisation.
    pub fn solve(&self, b: &mut [f64]) {
        let (m, kl, wu) = (self.m, self.kl, self.kl + self.ku);
        assert_eq!(b.len(), m, "right-hand side of the banded system");
        for k in 0..m {
            let p = self.pivots[k];
            if p != k {
                b.swap(k, p);
            }
            let bk = b[k];
            if bk != 0.0 {
                let n = kl.min(m - 1 - k);
                let l = &self.lower[k * kl..k * kl + n];
                for (x, &lj) in b[k + 1..k + 1 + n].iter_mut().zip(l) {
                    *x -= lj * bk;
                }
            }
        }
        for k in (0..m).rev() {
            let n = wu.min(m - 1 - k);
            if n == 0 {
                b[k] *= self.inverse_diagonal[k];
                continue;
            }
            let u = &self.upper[k * wu..k * wu + n];
            let x = &b[k + 1..k + 1 + n];
            // The entry next to the diagonal last: it multiplies the value just computed, so the
            // others are summed while that one is still on its way.
            let far: f64 = u[1..].iter().zip(&x[1..]).map(|(a, y)| a * y).sum();
            b[k] = (b[k] - far - u[0] * x[0]) * self.inverse_diagonal[k];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Banded matrices that need pivoting (zero leading diagonal entries) against nalgebra's
    /// dense LU on the same matrix: the solutions agree to rounding. The bandwidths include a car
    /// body's window's (kl 3, ku 2).
    #[test]
    fn solves_as_the_dense_lu_does() {
        for (m, kl, ku) in [(12, 2, 3), (40, 3, 2), (9, 1, 1), (30, 5, 1), (25, 2, 6), (3, 4, 4)] {
            let mut band = BandedLu::new(m, kl, ku);
            let mut dense = nalgebra::DMatrix::<f64>::zeros(m, m);
            for i in 0..m {
                for c in i.saturating_sub(kl)..=(i + ku).min(m - 1) {
                    // Deterministic entries; the diagonal is zero on every third row.
                    let v = if i == c && i % 3 == 0 { 0.0 } else { ((i * 7 + c * 3) % 11) as f64 - 4.5 };
                    band.add(i, c, v);
                    dense[(i, c)] = v;
                }
            }
            let b: Vec<f64> = (0..m).map(|i| (i as f64).sin()).collect();
            assert!(band.factor(), "({m}, {kl}, {ku})");
            let mut x = b.clone();
            band.solve(&mut x);
            let reference = dense.clone().lu().solve(&nalgebra::DVector::from_vec(b.clone())).unwrap();
            for i in 0..m {
                assert!(
                    (x[i] - reference[i]).abs() <= 1e-10 * (1.0 + reference[i].abs()),
                    "({m}, {kl}, {ku}): x[{i}] {} vs {}",
                    x[i],
                    reference[i]
                );
            }
            // And the residual itself.
            let r = &dense * nalgebra::DVector::from_vec(x) - nalgebra::DVector::from_vec(b);
            assert!(r.amax() < 1e-10, "({m}, {kl}, {ku}): residual {}", r.amax());
        }
    }

    #[test]
    fn a_zero_column_is_singular() {
        let mut band = BandedLu::new(3, 1, 1);
        band.add(0, 0, 1.0);
        band.add(2, 2, 1.0);
        band.add(0, 1, 0.0);
        assert!(!band.factor());
    }
}
