//! A banded LU with partial pivoting (the scheme of LAPACK's `dgbtrf`/`dgbtrs`) for the Newton
//! matrix of a window of car bodies (`multirate.rs`). The bodies couple only to their neighbours,
//! so in the window's order the matrix has a few diagonals on each side of the main one, and a
//! window of every body of a 300-car train (606 unknowns) factorises in O(m) work where a dense
//! LU would take O(m³).
//!
//! Row i is stored over the columns i - kl ..= i + kl + ku: pivoting brings rows up to kl below
//! into row i's place, widening U's band by kl.

/// The bandwidths a factorisation or solve runs with: constants for the common ones (`Fixed`,
/// chosen by `by_widths!`), else the run-time values (`Any`).
trait Widths: Copy {
    fn kl(self) -> usize;
    fn ku(self) -> usize;
}

#[derive(Clone, Copy)]
struct Fixed<const KL: usize, const KU: usize>;

impl<const KL: usize, const KU: usize> Widths for Fixed<KL, KU> {
    #[inline(always)]
    fn kl(self) -> usize {
        KL
    }
    #[inline(always)]
    fn ku(self) -> usize {
        KU
    }
}

#[derive(Clone, Copy)]
struct Any {
    kl: usize,
    ku: usize,
}

impl Widths for Any {
    #[inline(always)]
    fn kl(self) -> usize {
        self.kl
    }
    #[inline(always)]
    fn ku(self) -> usize {
        self.ku
    }
}

/// Runs `$body` with `$w` bound to the bandwidths (kl, ku) as a `Widths`: as constants for
/// kl and ku from 1 to 4 (a window of car bodies has 3 and 2), else as run-time values.
macro_rules! by_widths {
    ($kl:expr, $ku:expr, |$w:ident| $body:expr) => {
        by_widths!(@arms ($kl, $ku), $w, $body, [1, 2, 3, 4], [1, 2, 3, 4])
    };
    (@arms $pair:expr, $w:ident, $body:expr, [$($l:literal),*], $us:tt) => {
        by_widths!(@expand $pair, $w, $body, [$($l),*], $us, [])
    };
    (@expand $pair:expr, $w:ident, $body:expr, [$l:literal $(, $ls:literal)*], [$($u:literal),*], [$($done:tt)*]) => {
        by_widths!(@expand $pair, $w, $body, [$($ls),*], [$($u),*], [$($done)* $(($l, $u))*])
    };
    (@expand $pair:expr, $w:ident, $body:expr, [], $us:tt, [$(($l:literal, $u:literal))*]) => {
        match $pair {
            $(($l, $u) => {
                let $w = Fixed::<$l, $u>;
                $body
            })*
            (kl, ku) => {
                let $w = Any { kl, ku };
                $body
            }
        }
    };
}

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
        let (kl, ku, width) = (self.kl, self.ku, self.width);
        for (j, (rows, vals)) in pattern.iter().zip(values).enumerate() {
            // (r, j) is stored at r * width + j + kl - r.
            self.values[j * width + kl] += 1.0;
            let (mut first, mut last) = (j, j);
            for (&r, &v) in rows.iter().zip(vals) {
                (first, last) = (first.min(r), last.max(r));
                self.values[r * (width - 1) + j + kl] -= c * v;
            }
            // (Checked after the column: an entry outside the band lands in another's place.)
            assert!(
                first + ku >= j && last <= j + kl,
                "column {j}'s rows {first} ..= {last} outside the band ({kl}, {ku})"
            );
        }
    }

    /// Factorises in place; false when a pivot column is zero or not finite (singular).
    pub fn factor(&mut self) -> bool {
        let ok = by_widths!(self.kl, self.ku, |widths| self.factor_with(widths));
        if ok {
            self.copy_out_factors();
        }
        ok
    }

    /// `factor` for the bandwidths `widths` gives: where they are constants, the rows' inner
    /// loops are unrolled (a car body's window has kl 3 and ku 2, and loops of a run-time length
    /// that short cost more in their control than in their arithmetic).
    #[inline(always)]
    fn factor_with<B: Widths>(&mut self, widths: B) -> bool {
        let (m, kl, ku) = (self.m, widths.kl(), widths.ku());
        debug_assert_eq!((kl, ku), (self.kl, self.ku));
        for k in 0..m {
            // Inside the band's end the row lengths are the constants, at its end they shrink.
            let ok = if k + kl + ku < m {
                self.eliminate(widths, k, k + kl, k + kl + ku)
            } else {
                self.eliminate(widths, k, (k + kl).min(m - 1), (k + kl + ku).min(m - 1))
            };
            if !ok {
                return false;
            }
        }
        true
    }

    /// Elimination step k: the pivot among rows k ..= last, then rows k + 1 ..= last reduced
    /// over columns k + 1 ..= right. False when the pivot is zero or not finite.
    #[inline(always)]
    fn eliminate<B: Widths>(&mut self, widths: B, k: usize, last: usize, right: usize) -> bool {
        let (kl, width) = (widths.kl(), 2 * widths.kl() + widths.ku() + 1);
        // (i, c) is stored at i * width + c + kl - i.
        let at = |i: usize, c: usize| i * width + c + kl - i;
        let mut p = k;
        for i in k + 1..=last {
            if self.values[at(i, k)].abs() > self.values[at(p, k)].abs() {
                p = i;
            }
        }
        let pivot = self.values[at(p, k)];
        if pivot == 0.0 || !pivot.is_finite() {
            return false;
        }
        self.pivots[k] = p;
        if p != k {
            // Both rows' columns k ..= right are contiguous; row p's come later.
            let (a, b, n) = (at(k, k), at(p, k), right - k + 1);
            let (head, tail) = self.values.split_at_mut(b);
            head[a..a + n].swap_with_slice(&mut tail[..n]);
        }
        let n = right - k;
        for i in k + 1..=last {
            let ik = at(i, k);
            let l = self.values[ik] / pivot;
            self.values[ik] = l;
            // Row k's columns k + 1 ..= right and row i's same columns, both contiguous;
            // row i's start (i - k)(width - 1) >= kl + ku entries after row k's.
            let (src, dst) = (at(k, k + 1), at(i, k + 1));
            let (head, tail) = self.values.split_at_mut(dst);
            for (x, &y) in tail[..n].iter_mut().zip(&head[src..src + n]) {
                *x -= l * y;
            }
        }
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
        assert_eq!(b.len(), self.m, "right-hand side of the banded system");
        by_widths!(self.kl, self.ku, |widths| self.solve_with(widths, b))
    }

    /// `solve` for the bandwidths `widths` gives (as `factor_with`). The rows within the band's
    /// reach of the last one take the same steps with shorter lengths (`forward_row`,
    /// `backward_row`); the others' lengths are the bandwidths themselves.
    #[inline(always)]
    fn solve_with<B: Widths>(&self, widths: B, b: &mut [f64]) {
        let (m, kl, wu) = (self.m, widths.kl(), widths.kl() + widths.ku());
        let forward_end = m.saturating_sub(kl);
        for k in 0..forward_end {
            self.forward_row(widths, b, k, kl);
        }
        for k in forward_end..m {
            self.forward_row(widths, b, k, m - 1 - k);
        }
        let backward_end = m.saturating_sub(wu);
        for k in (backward_end..m).rev() {
            self.backward_row(widths, b, k, m - 1 - k);
        }
        for k in (0..backward_end).rev() {
            self.backward_row(widths, b, k, wu);
        }
    }

    /// Forward step k: the pivot's swap, then the n multipliers below it (L's multipliers past
    /// the last row are stored as zeros, but b ends there).
    #[inline(always)]
    fn forward_row<B: Widths>(&self, widths: B, b: &mut [f64], k: usize, n: usize) {
        let p = self.pivots[k];
        if p != k {
            b.swap(k, p);
        }
        let bk = b[k];
        let l = &self.lower[k * widths.kl()..][..n];
        for (x, &lj) in b[k + 1..][..n].iter_mut().zip(l) {
            *x -= lj * bk;
        }
    }

    /// Backward step k over the n entries of U right of its diagonal.
    #[inline(always)]
    fn backward_row<B: Widths>(&self, widths: B, b: &mut [f64], k: usize, n: usize) {
        if n == 0 {
            b[k] *= self.inverse_diagonal[k];
            return;
        }
        let wu = widths.kl() + widths.ku();
        let u = &self.upper[k * wu..][..n];
        let x = &b[k + 1..][..n];
        // The entry next to the diagonal last: it multiplies the value just computed, so the
        // others are summed while that one is still on its way.
        let far: f64 = u[1..].iter().zip(&x[1..]).map(|(a, y)| a * y).sum();
        b[k] = (b[k] - far - u[0] * x[0]) * self.inverse_diagonal[k];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Banded matrices that need pivoting (zero leading diagonal entries) against nalgebra's
    /// dense LU on the same matrix: the solutions agree to rounding. The bandwidths cover those
    /// factorised with constant widths (`by_widths!`: a car body's window has kl 3, ku 2) and
    /// those with run-time ones (kl 5 or ku 6).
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
