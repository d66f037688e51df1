//! The Newton matrix of the implicit stages on the DAE's sparse pattern, and its LU
//! factorisation by faer. The symbolic factorisation is computed once per system.
//!
//! For x = (y, z) the stage equations are M (y - base) - c f(y, z) = 0 on the state rows and
//! g(y, z) = 0 on the algebraic rows, so the matrix is W = M - c J on the state rows and -J on
//! the algebraic rows (not scaled by c, so that partial pivoting sees rows of their own size).

use crate::system::System;
use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Lu, SymbolicLu};
use faer::sparse::{SparseColMat, Triplet};

pub struct NewtonMatrix {
    mat: SparseColMat<usize, f64>,
    /// Mass-matrix value at each stored entry, in storage order.
    mass_vals: Vec<f64>,
    /// Whether each stored entry is on an algebraic row.
    algebraic: Vec<bool>,
    symbolic: SymbolicLu<usize>,
    lu: Option<Lu<usize, f64>>,
}

impl NewtonMatrix {
    pub fn new(sys: &System) -> Result<NewtonMatrix, String> {
        let n = sys.n_unknowns();
        let n_y = sys.n_states();
        let cols = &sys.dae_cols;
        let mut trip = Vec::with_capacity(cols.iter().map(Vec::len).sum());
        for (j, rows) in cols.iter().enumerate() {
            for &r in rows {
                trip.push(Triplet::new(r, j, 0.0));
            }
        }
        let mat = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &trip).map_err(|e| format!("{e:?}"))?;
        // Storage order is column-major with sorted rows: the order of `dae_cols`.
        let mut pos = std::collections::HashMap::new();
        let mut algebraic = Vec::new();
        for (j, rows) in cols.iter().enumerate() {
            for &r in rows {
                pos.insert((r, j), algebraic.len());
                algebraic.push(r >= n_y);
            }
        }
        let mut mass_vals = vec![0.0; algebraic.len()];
        for &(r, c, v) in &sys.mass {
            mass_vals[pos[&(r, c)]] += v;
        }
        let symbolic = SymbolicLu::try_new(mat.symbolic()).map_err(|e| format!("{e:?}"))?;
        Ok(NewtonMatrix { mat, mass_vals, algebraic, symbolic, lu: None })
    }

    /// Factorise W = M - c J (state rows) and -J (algebraic rows), J given per column in the
    /// order of `dae_cols`.
    pub fn factor(&mut self, c: f64, jac: &[Vec<f64>]) -> Result<(), String> {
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
            return Err("the Jacobian has a non-finite entry".into());
        }
        let lu = Lu::try_new_with_symbolic(self.symbolic.clone(), self.mat.as_ref())
            .map_err(|e| format!("LU factorisation failed: {e:?}"))?;
        self.lu = Some(lu);
        Ok(())
    }

    /// Solve W x = b in place.
    pub fn solve(&self, b: &mut [f64]) {
        let n = b.len();
        let lu = self.lu.as_ref().expect("factor before solve");
        lu.solve_in_place(faer::MatMut::from_column_major_slice_mut(b, n, 1));
    }

    /// out = M x on the state rows (the algebraic rows of M are zero).
    pub fn mass_times(&self, sys: &System, x: &[f64], out: &mut [f64]) {
        let n_y = sys.n_states();
        if sys.mass_identity {
            out[..n_y].copy_from_slice(&x[..n_y]);
        } else {
            out[..n_y].iter_mut().for_each(|v| *v = 0.0);
            for &(r, c, v) in &sys.mass {
                out[r] += v * x[c];
            }
        }
        out[n_y..].iter_mut().for_each(|v| *v = 0.0);
    }
}
