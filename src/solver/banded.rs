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
}

impl BandedLu {
    /// A zero m x m matrix with `kl` diagonals below the main one and `ku` above.
    pub fn new(m: usize, kl: usize, ku: usize) -> BandedLu {
        let width = 2 * kl + ku + 1;
        BandedLu { m, kl, ku, width, values: vec![0.0; m * width], pivots: vec![0; m] }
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
                for c in k..=right {
                    let (a, b) = (self.at(k, c), self.at(p, c));
                    self.values.swap(a, b);
                }
            }
            for i in k + 1..=last {
                let ik = self.at(i, k);
                let l = self.values[ik] / pivot;
                self.values[ik] = l;
                if l != 0.0 {
                    for c in k + 1..=right {
                        let (ic, kc) = (self.at(i, c), self.at(k, c));
                        self.values[ic] -= l * self.values[kc];
                    }
                }
            }
        }
        true
    }

    /// Solves A x = b in place with the factorisation.
    pub fn solve(&self, b: &mut [f64]) {
        let (m, kl, width) = (self.m, self.kl, self.width);
        // Row i's entry in column c sits at i * width + c + kl - i: column k's entries below
        // the diagonal step by width - 1.
        for k in 0..m {
            b.swap(k, self.pivots[k]);
            let bk = b[k];
            if bk != 0.0 {
                let last = (k + kl).min(m - 1);
                for (j, i) in (k + 1..=last).enumerate() {
                    b[i] -= self.values[k * width + kl + (j + 1) * (width - 1)] * bk;
                }
            }
        }
        for k in (0..m).rev() {
            let right = (k + kl + self.ku).min(m - 1);
            let start = k * width + kl;
            let row = &self.values[start..=start + (right - k)];
            let s: f64 = row[1..].iter().zip(&b[k + 1..=right]).map(|(a, x)| a * x).sum::<f64>();
            b[k] = (b[k] - s) / row[0];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A banded matrix that needs pivoting (zero leading diagonal entries) against nalgebra's
    /// dense LU on the same matrix: the solutions agree to rounding.
    #[test]
    fn solves_as_the_dense_lu_does() {
        let (m, kl, ku) = (12, 2, 3);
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
        assert!(band.factor());
        let mut x = b.clone();
        band.solve(&mut x);
        let reference = dense.clone().lu().solve(&nalgebra::DVector::from_vec(b.clone())).unwrap();
        for i in 0..m {
            assert!(
                (x[i] - reference[i]).abs() <= 1e-10 * (1.0 + reference[i].abs()),
                "x[{i}] {} vs {}",
                x[i],
                reference[i]
            );
        }
        // And the residual itself.
        let r = &dense * nalgebra::DVector::from_vec(x) - nalgebra::DVector::from_vec(b);
        assert!(r.amax() < 1e-10, "residual {}", r.amax());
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
