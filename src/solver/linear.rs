//! The Newton matrix of the implicit stages on the DAE's sparse pattern, and its LU
//! factorisation by faer. The symbolic factorisation is computed once per system.
//!
//! For x = (y, z) the stage equations are M (y - base) - c f(y, z) = 0 on the state rows and
//! g(y, z) = 0 on the algebraic rows, so the matrix is W = M - c J on the state rows and -J on
//! the algebraic rows (not scaled by c, so that partial pivoting sees rows of their own size).

use crate::system::System;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::lu::{factorize_symbolic_lu, LuRef, LuSymbolicParams, NumericLu, SymbolicLu};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMat, Triplet};
use faer::{Conj, Par};

pub struct NewtonMatrix {
    mat: SparseColMat<usize, f64>,
    /// Mass-matrix value at each stored entry, in storage order.
    mass_vals: Vec<f64>,
    /// Whether each stored entry is on an algebraic row.
    algebraic: Vec<bool>,
    /// The symbolic factorisation (fill-reducing ordering), computed once; the numeric
    /// factors and the scratch memory are reused by every factorisation and solve.
    symbolic: SymbolicLu<usize>,
    numeric: NumericLu<usize, f64>,
    factored: bool,
    factor_scratch: MemBuffer,
    solve_scratch: MemBuffer,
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
        for &(r, c, v) in sys.patterns().mass() {
            mass_vals[pos[&(r, c)]] += v;
        }
        // Simplicial (left-looking, partial pivoting): on the 50-car rack and the 75-car train
        // the supernodal factorisation took about twice as long (few, small supernodes).
        let params = LuSymbolicParams {
            supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SIMPLICIAL,
            ..Default::default()
        };
        let symbolic = factorize_symbolic_lu(mat.symbolic(), params).map_err(|e| format!("{e:?}"))?;
        let factor_scratch =
            MemBuffer::try_new(symbolic.factorize_numeric_lu_scratch::<f64>(Par::Seq, Default::default()))
                .map_err(|e| format!("{e:?}"))?;
        let solve_scratch =
            MemBuffer::try_new(symbolic.solve_in_place_scratch::<f64>(1, Par::Seq)).map_err(|e| format!("{e:?}"))?;
        Ok(NewtonMatrix {
            mat,
            mass_vals,
            algebraic,
            symbolic,
            numeric: NumericLu::new(),
            factored: false,
            factor_scratch,
            solve_scratch,
        })
    }

    /// Factorise W = M - c J (state rows) and -J (algebraic rows), J given per column in the
    /// order of `Patterns::dae_columns`.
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
        self.factored = false;
        self.symbolic
            .factorize_numeric_lu(
                &mut self.numeric,
                self.mat.as_ref(),
                Par::Seq,
                MemStack::new(&mut self.factor_scratch),
                Default::default(),
            )
            .map_err(|e| format!("LU factorisation failed: {e:?}"))?;
        self.factored = true;
        Ok(())
    }

    /// Solve W x = b in place.
    pub fn solve(&mut self, b: &mut [f64]) {
        assert!(self.factored, "factor before solve");
        let n = b.len();
        LuRef::new_unchecked(&self.symbolic, &self.numeric).solve_in_place_with_conj(
            Conj::No,
            faer::MatMut::from_column_major_slice_mut(b, n, 1),
            Par::Seq,
            MemStack::new(&mut self.solve_scratch),
        );
    }

    /// out = M x on the state rows (the algebraic rows of M are zero).
    pub fn mass_times(&self, sys: &System, x: &[f64], out: &mut [f64]) {
        let n_y = sys.n_states();
        if sys.patterns().mass_is_identity() {
            out[..n_y].copy_from_slice(&x[..n_y]);
        } else {
            out[..n_y].iter_mut().for_each(|v| *v = 0.0);
            for &(r, c, v) in sys.patterns().mass() {
                out[r] += v * x[c];
            }
        }
        out[n_y..].iter_mut().for_each(|v| *v = 0.0);
    }
}
