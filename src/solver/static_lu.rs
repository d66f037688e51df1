//! Sparse LU on a fixed pivot sequence, as KLU's refactorisation does.
//!
//! A pivoting factorisation (faer's left-looking LU with partial pivoting) fixes the row order and
//! the patterns of L and U. The Newton matrices that follow have the same pattern and change
//! slowly, so they are factorised on that sequence: no depth-first search for the pattern, no
//! pivot search, no allocation. A pivot that falls below [`PIVOT_TOLERANCE`] of its column's
//! largest candidate refuses the refactorisation, and the caller pivots again.
//!
//! Row and column indices of L and U are pivot positions: P A Q = L U, with L unit lower
//! triangular (its diagonal not stored) and U upper triangular (its diagonal apart).

use faer::sparse::linalg::lu::simplicial::SimplicialLu;

/// The smallest accepted |pivot| against the largest |candidate| in its column: KLU's default
/// pivot tolerance (Davis and Palamadai Natarajan 2010, `Common.tol` = 0.001). On the S-4200 rack
/// it leaves 274 of 3700 factorisations to pivot, and the same steps and evaluations as
/// pivoting every time; at 0.1 (UMFPACK's) 990 pivot.
pub const PIVOT_TOLERANCE: f64 = 0.001;

/// A compressed-column triangle: the entries of column k are `idx[ptr[k]..ptr[k + 1]]`. The
/// indices are u32 (the model's size is bounded, limits.rs): on the 300-car train L and U hold
/// 33 000 entries, and the refactorisation streams through them from beyond the L2 cache.
#[derive(Debug, Default)]
struct Triangle {
    ptr: Vec<u32>,
    idx: Vec<u32>,
    val: Vec<f64>,
}

impl Triangle {
    fn column(&self, k: usize) -> (&[u32], &[f64]) {
        let range = self.ptr[k] as usize..self.ptr[k + 1] as usize;
        (&self.idx[range.clone()], &self.val[range])
    }
}

#[derive(Debug)]
pub struct StaticLu {
    /// Pivot position k -> the original column and row eliminated there (u32, as the
    /// triangles' indices: the solve streams them too).
    col_perm: Vec<u32>,
    row_perm: Vec<u32>,
    /// Original row -> its pivot position.
    row_position: Vec<usize>,
    /// Per stored entry of the matrix refactorised (its compressed columns, the pattern of the
    /// pivoting factorisation's), its row's pivot position; filled at the first refactorisation.
    entry_position: Vec<u32>,
    /// Strictly lower part of L, rows in no particular order.
    lower: Triangle,
    /// Strictly upper part of U, rows ascending (an order in which the column's elimination
    /// may run: L is lower triangular).
    upper: Triangle,
    diagonal: Vec<f64>,
    /// 1 / diagonal: the backward sweep multiplies (a division's latency was on its critical path).
    inverse_diagonal: Vec<f64>,
    /// Dense scratch column, zero between uses.
    work: Vec<f64>,
}

/// A matrix in compressed columns, as faer stores it: column j's rows `row_idx[col_ptr[j]..col_ptr[j + 1]]`.
pub struct Columns<'a> {
    pub col_ptr: &'a [usize],
    pub row_idx: &'a [usize],
    pub val: &'a [f64],
}

impl StaticLu {
    /// Takes the pivot sequence and the patterns from faer's factorisation `lu` of P A Q, with
    /// `row_perm[k]` and `col_perm[k]` the original row and column at pivot position k.
    pub fn from_pivoting(lu: &SimplicialLu<usize, f64>, row_perm: &[usize], col_perm: &[usize]) -> StaticLu {
        let n = row_perm.len();
        let (l, u) = (lu.l_factor_unsorted(), lu.u_factor_unsorted());
        let narrow = |i: usize| u32::try_from(i).expect("pivot positions fit in 32 bits (limits.rs bounds the model)");
        let mut lower = Triangle { ptr: vec![0], ..Default::default() };
        let mut upper = Triangle { ptr: vec![0], ..Default::default() };
        let mut diagonal = vec![0.0; n];
        let mut column: Vec<(usize, f64)> = Vec::new();
        for (k, diagonal_k) in diagonal.iter_mut().enumerate() {
            for (i, &v) in l.row_idx_of_col(k).zip(l.val_of_col(k)) {
                if i != k {
                    lower.idx.push(narrow(i));
                    lower.val.push(v);
                }
            }
            lower.ptr.push(narrow(lower.idx.len()));
            column.clear();
            for (i, &v) in u.row_idx_of_col(k).zip(u.val_of_col(k)) {
                if i == k {
                    *diagonal_k = v;
                } else {
                    column.push((i, v));
                }
            }
            column.sort_unstable_by_key(|&(i, _)| i);
            upper.idx.extend(column.iter().map(|&(i, _)| narrow(i)));
            upper.val.extend(column.iter().map(|&(_, v)| v));
            upper.ptr.push(narrow(upper.idx.len()));
        }
        let mut row_position = vec![0; n];
        for (k, &r) in row_perm.iter().enumerate() {
            row_position[r] = k;
        }
        StaticLu {
            col_perm: col_perm.iter().map(|&c| narrow(c)).collect(),
            row_perm: row_perm.iter().map(|&r| narrow(r)).collect(),
            row_position,
            entry_position: Vec::new(),
            lower,
            upper,
            inverse_diagonal: diagonal.iter().map(|d| 1.0 / d).collect(),
            diagonal,
            work: vec![0.0; n],
        }
    }

    /// Factorises `a` (the pattern of the pivoting factorisation's matrix) on the fixed pivot
    /// sequence. False when a pivot is zero or below [`PIVOT_TOLERANCE`] of its column's largest
    /// candidate: the factors are then unusable, and the matrix needs pivoting again.
    pub fn refactor(&mut self, a: &Columns) -> bool {
        if self.entry_position.len() != a.row_idx.len() {
            let position = |&r: &usize| u32::try_from(self.row_position[r]).expect("pivot positions fit in 32 bits");
            self.entry_position = a.row_idx.iter().map(position).collect();
        }
        let x = &mut self.work;
        for k in 0..self.col_perm.len() {
            let j = self.col_perm[k] as usize;
            for p in a.col_ptr[j]..a.col_ptr[j + 1] {
                x[self.entry_position[p] as usize] = a.val[p];
            }
            // Left-looking: subtract the earlier columns of L that U's pattern names, in
            // ascending order.
            for p in self.upper.ptr[k] as usize..self.upper.ptr[k + 1] as usize {
                let i = self.upper.idx[p] as usize;
                let u_ik = x[i];
                x[i] = 0.0;
                self.upper.val[p] = u_ik;
                if u_ik != 0.0 {
                    let (rows, vals) = self.lower.column(i);
                    for (&r, &l) in rows.iter().zip(vals) {
                        x[r as usize] -= l * u_ik;
                    }
                }
            }
            let pivot = x[k];
            x[k] = 0.0;
            let (start, end) = (self.lower.ptr[k] as usize, self.lower.ptr[k + 1] as usize);
            let largest = self.lower.idx[start..end].iter().fold(0.0f64, |m, &r| m.max(x[r as usize].abs()));
            if pivot == 0.0 || pivot.abs() < PIVOT_TOLERANCE * largest {
                self.lower.idx[start..end].iter().for_each(|&r| x[r as usize] = 0.0);
                return false;
            }
            self.diagonal[k] = pivot;
            self.inverse_diagonal[k] = 1.0 / pivot;
            for p in start..end {
                let r = self.lower.idx[p] as usize;
                self.lower.val[p] = x[r] / pivot;
                x[r] = 0.0;
            }
        }
        true
    }

    /// Solves A x = b in place.
    pub fn solve(&mut self, b: &mut [f64]) {
        let w = &mut self.work;
        for (k, &r) in self.row_perm.iter().enumerate() {
            w[k] = b[r as usize];
        }
        for k in 0..w.len() {
            let wk = w[k];
            if wk != 0.0 {
                let (rows, vals) = self.lower.column(k);
                for (&r, &l) in rows.iter().zip(vals) {
                    w[r as usize] -= l * wk;
                }
            }
        }
        for k in (0..w.len()).rev() {
            let wk = w[k] * self.inverse_diagonal[k];
            w[k] = wk;
            if wk != 0.0 {
                let (rows, vals) = self.upper.column(k);
                for (&r, &u) in rows.iter().zip(vals) {
                    w[r as usize] -= u * wk;
                }
            }
        }
        for (k, &c) in self.col_perm.iter().enumerate() {
            b[c as usize] = w[k];
            w[k] = 0.0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::perm::PermRef;
    use faer::sparse::linalg::colamd;
    use faer::sparse::linalg::lu::simplicial::{
        factorize_simplicial_numeric_lu, factorize_simplicial_numeric_lu_scratch,
    };
    use faer::sparse::{SparseColMat, Triplet};

    /// A 6x6 unsymmetric pattern with a zero diagonal entry (row 2 needs a pivot from
    /// elsewhere) and off-diagonal couplings both ways, as the DAE's algebraic rows have.
    const PATTERN: [(usize, usize); 17] = [
        (0, 0),
        (1, 0),
        (4, 0),
        (0, 1),
        (1, 1),
        (3, 1),
        (1, 2),
        (3, 2),
        (2, 3),
        (3, 3),
        (5, 3),
        (0, 4),
        (4, 4),
        (5, 4),
        (2, 5),
        (4, 5),
        (5, 5),
    ];

    fn matrix(values: impl Fn(usize) -> f64) -> SparseColMat<usize, f64> {
        let trip: Vec<_> = PATTERN.iter().enumerate().map(|(k, &(r, c))| Triplet::new(r, c, values(k))).collect();
        SparseColMat::try_new_from_triplets(6, 6, &trip).unwrap()
    }

    fn columns(a: &SparseColMat<usize, f64>) -> Columns<'_> {
        Columns { col_ptr: a.symbolic().col_ptr(), row_idx: a.symbolic().row_idx(), val: a.val() }
    }

    /// faer's pivoting factorisation of `a`, as `NewtonMatrix` makes it.
    fn pivoting(a: &SparseColMat<usize, f64>) -> StaticLu {
        let n = a.nrows();
        let (mut cp, mut cpi) = (vec![0; n], vec![0; n]);
        let mut mem = MemBuffer::new(colamd::order_scratch::<usize>(n, n, a.compute_nnz()));
        colamd::order(&mut cp, &mut cpi, a.symbolic(), Default::default(), MemStack::new(&mut mem)).unwrap();
        let (mut rp, mut rpi) = (vec![0; n], vec![0; n]);
        let mut lu = SimplicialLu::new();
        let mut mem = MemBuffer::new(factorize_simplicial_numeric_lu_scratch::<usize, f64>(n, n));
        let perm = PermRef::new_checked(&cp, &cpi, n);
        factorize_simplicial_numeric_lu(&mut rp, &mut rpi, &mut lu, a.as_ref(), perm, MemStack::new(&mut mem)).unwrap();
        StaticLu::from_pivoting(&lu, &rp, &cp)
    }

    /// max |A x - b| for the x that `lu` returns.
    fn residual(a: &SparseColMat<usize, f64>, lu: &mut StaticLu, b: &[f64]) -> f64 {
        let mut x = b.to_vec();
        lu.solve(&mut x);
        let mut ax = vec![0.0; b.len()];
        let c = columns(a);
        for (j, &xj) in x.iter().enumerate() {
            for p in c.col_ptr[j]..c.col_ptr[j + 1] {
                ax[c.row_idx[p]] += c.val[p] * xj;
            }
        }
        ax.iter().zip(b).map(|(l, r)| (l - r).abs()).fold(0.0, f64::max)
    }

    #[test]
    fn refactorised_factors_solve_a_matrix_of_the_same_pattern() {
        let b = [1.0, -2.0, 0.5, 3.0, -1.0, 2.0];
        let a0 = matrix(|k| 1.0 + (k as f64 * 0.37).sin() * 3.0);
        let mut lu = pivoting(&a0);
        assert!(residual(&a0, &mut lu, &b) < 1e-12);
        // New values on the same pattern, near enough for the pivots to stay acceptable.
        let a1 = matrix(|k| 1.0 + (k as f64 * 0.37).sin() * 3.0 + 0.2 * (k as f64 * 1.3).cos());
        assert!(lu.refactor(&columns(&a1)));
        assert!(residual(&a1, &mut lu, &b) < 1e-12, "{}", residual(&a1, &mut lu, &b));
        // Twice in a row: the scratch column is clean between uses.
        assert!(lu.refactor(&columns(&a1)));
        assert!(residual(&a1, &mut lu, &b) < 1e-12);
    }

    #[test]
    fn a_pivot_that_vanishes_refuses_the_refactorisation() {
        let a0 = matrix(|k| 1.0 + (k as f64 * 0.37).sin() * 3.0);
        let mut lu = pivoting(&a0);
        // The first pivot position's entry goes to zero: that pivot is now 0.
        let (j, r) = (lu.col_perm[0] as usize, lu.row_perm[0] as usize);
        let k0 = PATTERN.iter().position(|&(rr, cc)| (rr, cc) == (r, j)).unwrap();
        let a1 = matrix(|k| if k == k0 { 0.0 } else { 1.0 + (k as f64 * 0.37).sin() * 3.0 });
        assert!(!lu.refactor(&columns(&a1)));
        // A fresh pivoting factorisation of the same matrix solves it, and the refused attempt
        // left the scratch clean for the factors still in hand.
        let b = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0];
        assert!(residual(&a1, &mut pivoting(&a1), &b) < 1e-12);
        assert!(lu.refactor(&columns(&a0)));
        assert!(residual(&a0, &mut lu, &b) < 1e-12);
    }
}
