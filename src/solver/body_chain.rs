//! The Newton matrix W = I - c J of a window of car bodies solved by eliminating the positions
//! first. A body's position row reads only its own velocity (x' = v), so each position is an
//! affine function of its velocity; the velocity rows read only their neighbours (the couplers),
//! so what is left is a tridiagonal system in the velocities (W's Schur complement on them),
//! solved by Thomas's algorithm. Against the banded LU of the same matrix (`banded.rs`: 606 rows
//! with 3 multipliers and 5 entries of U each at 300 cars), the solve's dependency chain is 303
//! rows of one multiply-add each way, and the factorisation has no pivot search.
//!
//! Thomas's algorithm does not pivot. It is used only when the tridiagonal matrix is strictly
//! diagonally dominant by rows, for which elimination without pivoting is stable and its
//! multipliers are below one (Golub & Van Loan, "Matrix Computations", 4th ed., 2013, sec. 4.1.1
//! and 4.3); otherwise `factor` says no and the caller factorises the banded LU with pivoting.

/// W's entries of body i's two rows: the position row's at (x_i, x_i) and (x_i, v_i), the
/// velocity row's at the columns x_{i-1}, v_{i-1}, x_i, v_i, x_{i+1}, v_{i+1}.
#[derive(Clone, Copy, Default)]
struct BodyRows {
    position: [f64; 2],
    velocity: [f64; 6],
}

#[derive(Default)]
pub struct BodyChainLu {
    /// Per body: 1 / W(x_i, x_i) and W(x_i, v_i) (a position from its velocity).
    position_inverse: Vec<f64>,
    position_velocity: Vec<f64>,
    /// Per body i, W(v_i, x_k) / W(x_k, x_k) for k = i - 1, i, i + 1 (the positions' right-hand
    /// sides moved into the velocity rows; zero past the ends).
    reduce: Vec<[f64; 3]>,
    /// The tridiagonal factors: the multipliers, the entries right of the diagonal, one over the
    /// pivots.
    lower: Vec<f64>,
    upper: Vec<f64>,
    inverse_diagonal: Vec<f64>,
    /// J, and W = I - c J, in the bodies' row layout.
    jacobian: Vec<BodyRows>,
    rows: Vec<BodyRows>,
}

impl BodyChainLu {
    /// Whether a window's pattern (per column its rows) has the structure: the unknowns in pairs
    /// (position 2i, velocity 2i + 1), row 2i with entries in columns 2i and 2i + 1 only, row
    /// 2i + 1 in the columns of bodies i - 1 ..= i + 1 only.
    pub fn fits(pattern: &[Vec<usize>]) -> bool {
        if pattern.len() < 4 || !pattern.len().is_multiple_of(2) {
            return false;
        }
        pattern.iter().enumerate().all(|(j, rows)| {
            rows.iter().all(|&r| {
                let body = r / 2;
                if r % 2 == 0 {
                    j == r || j == r + 1
                } else {
                    j + 2 >= 2 * body && j <= 2 * body + 3
                }
            })
        })
    }

    /// Factorises W = I - c J for J by columns (`pattern[j]` its rows, `values[j]` the
    /// entries; a pattern that `fits`). False when the velocities' tridiagonal matrix is not
    /// strictly diagonally dominant, or an entry is not finite: the banded LU is then to be used.
    pub fn factor(&mut self, c: f64, pattern: &[Vec<usize>], values: &[Vec<f64>]) -> bool {
        self.load_jacobian(pattern, values);
        self.factor_loaded(c)
    }

    /// Keeps J (by columns, a pattern that `fits`) in the bodies' row layout, for
    /// `factor_loaded`: a window's substeps factorise W for many c between two Jacobians, and
    /// the columns' scatter was half of each factorisation.
    pub fn load_jacobian(&mut self, pattern: &[Vec<usize>], values: &[Vec<f64>]) {
        let n = pattern.len() / 2;
        self.jacobian.clear();
        self.jacobian.resize(n, BodyRows::default());
        for (j, (rows, vals)) in pattern.iter().zip(values).enumerate() {
            for (&r, &v) in rows.iter().zip(vals) {
                let body = &mut self.jacobian[r / 2];
                if r % 2 == 0 {
                    body.position[j - r] += v;
                } else {
                    body.velocity[j + 3 - r] += v;
                }
            }
        }
    }

    /// Factorises W = I - c J for the J of the last `load_jacobian`; false as `factor`.
    pub fn factor_loaded(&mut self, c: f64) -> bool {
        let n = self.jacobian.len();
        self.rows.clear();
        // (identity - c v, as the scatter into I computed it, bit for bit.)
        let w = |identity: f64, v: f64| identity - c * v;
        self.rows.extend(self.jacobian.iter().map(|j| {
            let [p0, p1] = j.position;
            let [v0, v1, v2, v3, v4, v5] = j.velocity;
            BodyRows {
                position: [w(1.0, p0), w(0.0, p1)],
                velocity: [w(0.0, v0), w(0.0, v1), w(0.0, v2), w(1.0, v3), w(0.0, v4), w(0.0, v5)],
            }
        }));
        self.position_inverse.resize(n, 0.0);
        self.position_velocity.resize(n, 0.0);
        for (i, body) in self.rows.iter().enumerate() {
            self.position_inverse[i] = 1.0 / body.position[0];
            self.position_velocity[i] = body.position[1];
        }
        self.reduce.resize(n, [0.0; 3]);
        self.lower.resize(n, 0.0);
        self.upper.resize(n, 0.0);
        self.inverse_diagonal.resize(n, 0.0);
        let mut previous_pivot = 1.0;
        for i in 0..n {
            // The velocity row's entries in body k = i - 1 + e: T(i, k) = W(v_i, v_k) -
            // W(v_i, x_k) W(x_k, v_k) / W(x_k, x_k).
            let mut t = [0.0; 3];
            for (e, t_e) in t.iter_mut().enumerate() {
                let Some(k) = (i + e).checked_sub(1).filter(|&k| k < n) else {
                    self.reduce[i][e] = 0.0;
                    continue;
                };
                let g = self.rows[i].velocity[2 * e] * self.position_inverse[k];
                self.reduce[i][e] = g;
                *t_e = self.rows[i].velocity[2 * e + 1] - g * self.position_velocity[k];
            }
            let dominant = t[1].abs() > t[0].abs() + t[2].abs();
            if !dominant || !t.iter().all(|v| v.is_finite()) {
                return false;
            }
            let l = if i == 0 { 0.0 } else { t[0] / previous_pivot };
            let pivot = t[1] - l * if i == 0 { 0.0 } else { self.upper[i - 1] };
            self.lower[i] = l;
            self.upper[i] = t[2];
            self.inverse_diagonal[i] = 1.0 / pivot;
            previous_pivot = pivot;
        }
        self.position_inverse.iter().all(|v| v.is_finite())
    }

    /// Solves W x = b in place with the factorisation. Two sweeps: down the train the velocity
    /// rows take the positions' right-hand sides and Thomas's elimination, up the train the
    /// velocities are solved and each position follows from its velocity. The chain each sweep
    /// waits on is one value a body, kept in a register; the rest of a row's work is off it.
    pub fn solve(&self, b: &mut [f64]) {
        let n = self.lower.len();
        assert_eq!(b.len(), 2 * n, "right-hand side of the bodies' system");
        let position = |b: &[f64], k: usize| if k < n { b[2 * k] } else { 0.0 };
        let mut y = 0.0;
        for i in 0..n {
            let [g0, g1, g2] = self.reduce[i];
            // (g0 is zero for the first body, g2 for the last.)
            let before = if i == 0 { 0.0 } else { b[2 * i - 2] };
            let reduced = b[2 * i + 1] - g0 * before - g1 * b[2 * i] - g2 * position(b, i + 1);
            y = reduced - self.lower[i] * y;
            b[2 * i + 1] = y;
        }
        let mut v = 0.0;
        for i in (0..n).rev() {
            v = (b[2 * i + 1] - self.upper[i] * v) * self.inverse_diagonal[i];
            b[2 * i + 1] = v;
            b[2 * i] = (b[2 * i] - self.position_velocity[i] * v) * self.position_inverse[i];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::BodyChainLu;

    /// A chain of `n` bodies' J by columns: position rows x' = v (entry 1), velocity rows with
    /// spring and damper entries to the neighbours, of stiffness `k` per mass.
    fn chain(n: usize, k: f64) -> (Vec<Vec<usize>>, Vec<Vec<f64>>) {
        let m = 2 * n;
        let mut dense = vec![vec![0.0; m]; m];
        for i in 0..n {
            dense[2 * i][2 * i + 1] = 1.0;
            for (j, s) in [(i.wrapping_sub(1), 1.0), (i + 1, 1.3)] {
                if j < n {
                    let (kij, dij) = (k * s * (1.0 + 0.1 * i as f64), 0.02 * k * s);
                    dense[2 * i + 1][2 * i] -= kij;
                    dense[2 * i + 1][2 * j] += kij;
                    dense[2 * i + 1][2 * i + 1] -= dij;
                    dense[2 * i + 1][2 * j + 1] += dij;
                }
            }
            dense[2 * i + 1][2 * i + 1] -= 0.01;
        }
        let pattern: Vec<Vec<usize>> = (0..m).map(|j| (0..m).filter(|&r| dense[r][j] != 0.0).collect()).collect();
        let values = pattern.iter().enumerate().map(|(j, rows)| rows.iter().map(|&r| dense[r][j]).collect()).collect();
        (pattern, values)
    }

    /// W x = b solved by positions first agrees with nalgebra's dense LU of the same W.
    #[test]
    fn solves_as_the_dense_lu_does() {
        for (n, k, c) in [(5, 1e3, 2.9e-3), (40, 4e4, 1e-3), (2, 10.0, 0.1)] {
            let (pattern, values) = chain(n, k);
            assert!(BodyChainLu::fits(&pattern));
            let m = 2 * n;
            let mut w = nalgebra::DMatrix::<f64>::identity(m, m);
            for (j, (rows, vals)) in pattern.iter().zip(&values).enumerate() {
                for (&r, &v) in rows.iter().zip(vals) {
                    w[(r, j)] -= c * v;
                }
            }
            let b: Vec<f64> = (0..m).map(|i| ((7 * i + 3) % 11) as f64 - 5.0).collect();
            let expected = w.clone().lu().solve(&nalgebra::DVector::from_vec(b.clone())).expect("regular");
            let mut lu = BodyChainLu::default();
            assert!(lu.factor(c, &pattern, &values), "{n} bodies: diagonally dominant");
            let mut x = b.clone();
            lu.solve(&mut x);
            let scale = expected.amax();
            for i in 0..m {
                assert!(
                    (x[i] - expected[i]).abs() <= 1e-12 * scale,
                    "{n} bodies, unknown {i}: {} against {}",
                    x[i],
                    expected[i]
                );
            }
        }
    }

    /// A J loaded once and factorised for one c after another solves bit for bit as J
    /// factorised anew for each c.
    #[test]
    fn a_loaded_jacobian_factorises_as_a_fresh_one() {
        let (pattern, values) = chain(12, 2e4);
        let mut loaded = BodyChainLu::default();
        loaded.load_jacobian(&pattern, &values);
        let b: Vec<f64> = (0..24).map(|i| ((5 * i + 2) % 7) as f64 - 3.0).collect();
        for c in [2.9e-3, 1e-3, 4e-3] {
            assert!(loaded.factor_loaded(c));
            let mut fresh = BodyChainLu::default();
            assert!(fresh.factor(c, &pattern, &values));
            let (mut x, mut y) = (b.clone(), b.clone());
            loaded.solve(&mut x);
            fresh.solve(&mut y);
            assert_eq!(
                x.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                y.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
            );
        }
    }

    /// A stiffness that makes the velocities' matrix lose its diagonal dominance (a negative
    /// one: a gear's falling branch) is refused, so that the pivoting LU takes it.
    #[test]
    fn refuses_a_matrix_without_diagonal_dominance() {
        let (pattern, values) = chain(6, -2e5);
        let mut lu = BodyChainLu::default();
        assert!(!lu.factor(2.9e-3, &pattern, &values));
    }

    /// A row that reads a body two away does not fit.
    #[test]
    fn a_pattern_beyond_the_neighbours_does_not_fit() {
        let (mut pattern, _) = chain(4, 1e3);
        pattern[6].push(1);
        assert!(!BodyChainLu::fits(&pattern));
        let (mut pattern, _) = chain(4, 1e3);
        pattern[4].push(2);
        assert!(!BodyChainLu::fits(&pattern));
    }
}
