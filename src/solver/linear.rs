//! The Newton matrix of the implicit stages on the DAE's sparse pattern, and its LU
//! factorisation. The fill-reducing column order (faer's COLAMD) is computed once per system;
//! a factorisation with partial pivoting (faer's) fixes the pivot sequence, and the matrices
//! after it are refactorised on that sequence (`static_lu`) until a pivot grows too small.
//!
//! For x = (y, z) the stage equations are M (y - base) - c f(y, z) = 0 on the state rows and
//! g(y, z) = 0 on the algebraic rows, so the matrix is W = M - c J on the state rows and -J on
//! the algebraic rows (not scaled by c, so that partial pivoting sees rows of their own size).

use super::static_lu::{Columns, StaticLu};
use crate::system::System;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::perm::PermRef;
use faer::sparse::linalg::colamd;
use faer::sparse::linalg::lu::simplicial::{
    factorize_simplicial_numeric_lu, factorize_simplicial_numeric_lu_scratch, SimplicialLu,
};
use faer::sparse::{SparseColMat, Triplet};

/// Why the Newton matrix could not be factorised, with the unknowns (indices into the DAE's
/// unknowns) involved.
#[derive(Debug)]
pub enum FactorError {
    /// The Jacobian has NaN or infinite entries in the rows and columns of these unknowns.
    NonFinite(Vec<usize>),
    /// The LU factorisation met a zero pivot; `empty` are the unknowns whose row or column is
    /// all zeros (empty when the singularity is not that simple).
    Singular { detail: String, empty: Vec<usize> },
}

pub struct NewtonMatrix {
    mat: SparseColMat<usize, f64>,
    /// Mass-matrix value at each stored entry, in storage order.
    mass_vals: Vec<f64>,
    /// Per state row: whether its mass row is the unit row (most are) ...
    unit_mass_row: Vec<bool>,
    /// ... and the mass matrix's entries on the other rows (the brake pipe's consistent
    /// finite-element mass), as (row, column, value) in the pattern's order.
    other_mass: Vec<(u32, u32, f64)>,
    /// Whether each stored entry is on an algebraic row.
    algebraic: Vec<bool>,
    /// The fill-reducing column order and its inverse, computed once.
    col_perm: Vec<usize>,
    col_perm_inv: Vec<usize>,
    /// The last pivoting factorisation (faer's simplicial LU) and its row order.
    pivoting: SimplicialLu<usize, f64>,
    row_perm: Vec<usize>,
    row_perm_inv: Vec<usize>,
    pivot_scratch: MemBuffer,
    /// The factors in use: the pivoting factorisation's, refactorised since (`None` before the
    /// first factorisation and after a failed one).
    factors: Option<StaticLu>,
}

/// How a factorisation went.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Factored {
    /// On the last pivot sequence.
    Refactored,
    /// With a search for the pivots (the first, or a pivot of the last sequence fell too small).
    Pivoted,
}

impl NewtonMatrix {
    pub fn new(sys: &System) -> Result<NewtonMatrix, String> {
        let n = sys.n_unknowns();
        let n_y = sys.n_states();
        let cols = &sys.patterns().dae_columns();
        let mut trip = Vec::with_capacity(cols.iter().map(Vec::len).sum());
        for (j, rows) in cols.iter().enumerate() {
            for &r in rows {
                trip.push(Triplet::new(r, j, 0.0));
            }
        }
        let mat = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &trip).map_err(|e| format!("{e:?}"))?;
        // Storage order is column-major with sorted rows: the order of `Patterns::dae_columns`.
        let mut pos = std::collections::HashMap::new();
        let mut algebraic = Vec::new();
        for (j, rows) in cols.iter().enumerate() {
            for &r in rows {
                pos.insert((r, j), algebraic.len());
                algebraic.push(r >= n_y);
            }
        }
        let mut mass_vals = vec![0.0; algebraic.len()];
        let mut entries_in_row = vec![0usize; n_y];
        for &(r, c, v) in sys.patterns().mass() {
            mass_vals[pos[&(r, c)]] += v;
            entries_in_row[r] += 1;
        }
        let mut unit_mass_row = vec![false; n_y];
        let mut other_mass = Vec::new();
        for &(r, c, v) in sys.patterns().mass() {
            if entries_in_row[r] == 1 && r == c && v == 1.0 {
                unit_mass_row[r] = true;
            } else {
                other_mass.push((r as u32, c as u32, v));
            }
        }
        // Simplicial (left-looking, partial pivoting) rather than supernodal: on the 50-car rack
        // and the 75-car train the supernodal factorisation took about twice as long (few, small
        // supernodes).
        let mut col_perm = vec![0; n];
        let mut col_perm_inv = vec![0; n];
        let a = mat.symbolic();
        let req = colamd::order_scratch::<usize>(n, n, a.compute_nnz());
        let mut scratch = MemBuffer::try_new(req).map_err(|e| format!("{e:?}"))?;
        colamd::order(&mut col_perm, &mut col_perm_inv, a, Default::default(), MemStack::new(&mut scratch))
            .map_err(|e| format!("{e:?}"))?;
        let pivot_scratch = MemBuffer::try_new(factorize_simplicial_numeric_lu_scratch::<usize, f64>(n, n))
            .map_err(|e| format!("{e:?}"))?;
        Ok(NewtonMatrix {
            mat,
            mass_vals,
            unit_mass_row,
            other_mass,
            algebraic,
            col_perm,
            col_perm_inv,
            pivoting: SimplicialLu::new(),
            row_perm: vec![0; n],
            row_perm_inv: vec![0; n],
            pivot_scratch,
            factors: None,
        })
    }

    /// Factorise W = M - c J (state rows) and -J (algebraic rows), J given per column in the
    /// order of `Patterns::dae_columns`.
    pub fn factor(&mut self, c: f64, jac: &[Vec<f64>]) -> Result<Factored, FactorError> {
        {
            let vals = self.mat.val_mut();
            let mut k = 0;
            for col in jac {
                for &v in col {
                    vals[k] = if self.algebraic[k] { -v } else { self.mass_vals[k] - c * v };
                    k += 1;
                }
            }
        }
        if self.mat.val().iter().any(|v| !v.is_finite()) {
            self.factors = None;
            return Err(FactorError::NonFinite(self.unknowns_where(|v| !v.is_finite())));
        }
        let columns = Columns {
            col_ptr: self.mat.symbolic().col_ptr(),
            row_idx: self.mat.symbolic().row_idx(),
            val: self.mat.val(),
        };
        if let Some(lu) = self.factors.as_mut() {
            if lu.refactor(&columns) {
                return Ok(Factored::Refactored);
            }
        }
        self.factor_pivoting()
    }

    /// Drops the pivot sequence in hand: the next factorisation searches for its pivots again
    /// (for benchmarks and tests that compare the two ways).
    pub fn forget_pivots(&mut self) {
        self.factors = None;
    }

    /// A factorisation that searches for its pivots (faer's), whose sequence the next
    /// factorisations reuse.
    fn factor_pivoting(&mut self) -> Result<Factored, FactorError> {
        // A refused refactorisation left the factors half overwritten.
        self.factors = None;
        // faer's LU does not fail on a zero pivot (the solve then returns NaN): an empty row or
        // column, the common singular case (an equation that depends on nothing), is found here.
        let empty = self.empty_lines();
        if !empty.is_empty() {
            return Err(FactorError::Singular { detail: "a row or a column of zeros".into(), empty });
        }
        let col_perm = PermRef::new_checked(&self.col_perm, &self.col_perm_inv, self.col_perm.len());
        let factored = factorize_simplicial_numeric_lu(
            &mut self.row_perm,
            &mut self.row_perm_inv,
            &mut self.pivoting,
            self.mat.as_ref(),
            col_perm,
            MemStack::new(&mut self.pivot_scratch),
        );
        if let Err(e) = factored {
            return Err(FactorError::Singular { detail: format!("{e:?}"), empty: self.empty_lines() });
        }
        self.factors = Some(StaticLu::from_pivoting(&self.pivoting, &self.row_perm, &self.col_perm));
        Ok(Factored::Pivoted)
    }

    /// Unknowns (rows and columns of W) holding an entry for which `bad` holds, sorted.
    fn unknowns_where(&self, bad: impl Fn(f64) -> bool) -> Vec<usize> {
        let (cp, ri, vals) = (self.mat.symbolic().col_ptr(), self.mat.symbolic().row_idx(), self.mat.val());
        let mut out = Vec::new();
        for j in 0..cp.len() - 1 {
            for k in cp[j]..cp[j + 1] {
                if bad(vals[k]) {
                    out.extend([ri[k], j]);
                }
            }
        }
        out.sort_unstable();
        out.dedup();
        out
    }

    /// Unknowns whose row or column of W is all zeros: the equation or the unknown that makes
    /// the matrix singular.
    fn empty_lines(&self) -> Vec<usize> {
        let (cp, ri, vals) = (self.mat.symbolic().col_ptr(), self.mat.symbolic().row_idx(), self.mat.val());
        let n = cp.len() - 1;
        let mut row_used = vec![false; n];
        let mut out = Vec::new();
        for j in 0..n {
            let mut col_used = false;
            for k in cp[j]..cp[j + 1] {
                if vals[k] != 0.0 {
                    col_used = true;
                    row_used[ri[k]] = true;
                }
            }
            if !col_used {
                out.push(j);
            }
        }
        out.extend((0..n).filter(|&i| !row_used[i]));
        out.sort_unstable();
        out.dedup();
        out
    }

    /// Solve W x = b in place.
    pub fn solve(&mut self, b: &mut [f64]) {
        self.factors.as_mut().expect("factor before solve").solve(b);
    }

    /// out = M x on the state rows (the algebraic rows of M are zero).
    pub fn mass_times(&self, sys: &System, x: &[f64], out: &mut [f64]) {
        let n_y = sys.n_states();
        if sys.patterns().mass_is_identity() {
            out[..n_y].copy_from_slice(&x[..n_y]);
        } else {
            for ((o, &xi), &unit) in out[..n_y].iter_mut().zip(&x[..n_y]).zip(&self.unit_mass_row) {
                *o = if unit { xi } else { 0.0 };
            }
            for &(r, c, v) in &self.other_mass {
                out[r as usize] += v * x[c as usize];
            }
        }
        out[n_y..].iter_mut().for_each(|v| *v = 0.0);
    }
}
