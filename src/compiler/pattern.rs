//! Stage 6: Jacobian patterns and colouring, derived from the declared dependencies, never
//! probed numerically.
//!
//! - `jac_cols`: the pattern of ∂ẏ/∂y of the ODE f(y), every unknown solved inside f;
//! - `dae_cols`: the pattern of the DAE in x = (y, z_dae), only the unknowns solved inside f
//!   closed over (row n_y + k is the residual matched to the k-th DAE unknown);
//!
//! both plus the diagonal and the mass-matrix entries. An unknown depends on what its matched
//! row depends on, closed through the unknowns that row reads, block after block in topological
//! order. The closures are kept per block (every unknown of a block has the same), and each
//! pattern column is collected with duplicates, then sorted: the same sets as ordered sets give,
//! linear in their size. A greedy column colouring of each pattern lets a finite-difference
//! Jacobian cost one evaluation per colour.

use super::build::Parts;
use super::deps::Deps;
use super::layout::Vectors;
use super::nets::Nets;
use super::structure::Structure;
use std::collections::BTreeSet;

/// The Jacobian patterns (per column, the rows it enters), their colours and the mass matrix.
pub(super) struct Patterns {
    pub jac_cols: Vec<Vec<usize>>,
    pub colours: Vec<Vec<usize>>,
    pub dae_cols: Vec<Vec<usize>>,
    pub dae_colours: Vec<Vec<usize>>,
    /// Constant mass matrix (row, col, value).
    pub mass: Vec<(usize, usize, f64)>,
    pub mass_identity: bool,
}

pub(super) fn derive(parts: &Parts, nets: &Nets, vectors: &Vectors, s: &Structure) -> Patterns {
    let n_y = vectors.n_y();
    let n_x = n_y + s.dae_z.len();
    let closure = Closure::new(s, n_y);
    let mut cols: Vec<Vec<usize>> = vec![Vec::new(); n_y];
    let mut dae_cols: Vec<Vec<usize>> = vec![Vec::new(); n_x];
    // State-derivative rows.
    for ci in 0..parts.comps.len() {
        for k in 0..vectors.n_states[ci] {
            let row = vectors.layouts[ci].state_offset + k;
            let d = s.deps.of_deriv(ci, k, &vectors.layouts, &nets.nets);
            closure.ode_columns(&d, |j| cols[j].push(row));
            cols[row].push(row);
            closure.dae_columns(&d, |j| dae_cols[j].push(row));
            dae_cols[row].push(row);
        }
    }
    // The residuals matched to the DAE's unknowns.
    for (k, &z) in s.dae_z.iter().enumerate() {
        closure.dae_columns(&s.row_deps[s.row_of_z[z]], |j| dae_cols[j].push(n_y + k));
        dae_cols[n_y + k].push(n_y + k);
    }
    let (mass, mass_identity) = mass_matrix(parts, vectors, &mut cols, &mut dae_cols);
    for c in cols.iter_mut().chain(dae_cols.iter_mut()) {
        c.sort_unstable();
        c.dedup();
    }
    Patterns {
        colours: colour(&cols, n_y),
        jac_cols: cols,
        dae_colours: colour(&dae_cols, n_x),
        dae_cols,
        mass,
        mass_identity,
    }
}

/// Each block's dependences closed through the unknowns it reads: on the states alone (`ode`)
/// and on the DAE's columns (`dae`, only the unknowns solved inside f closed).
struct Closure<'a> {
    s: &'a Structure,
    /// The DAE column of each unknown the stepper solves (`usize::MAX` for the others).
    dae_col_of_z: Vec<usize>,
    ode: Vec<Vec<usize>>,
    dae: Vec<Vec<usize>>,
}

impl<'a> Closure<'a> {
    fn new(s: &'a Structure, n_y: usize) -> Self {
        let mut dae_col_of_z = vec![usize::MAX; s.z_in_f.len()];
        for (k, &z) in s.dae_z.iter().enumerate() {
            dae_col_of_z[z] = n_y + k;
        }
        let mut c = Closure { s, dae_col_of_z, ode: Vec::new(), dae: Vec::new() };
        for (b, block) in s.blocks.iter().enumerate() {
            let (mut ode, mut dae) = (BTreeSet::new(), BTreeSet::new());
            // The earlier blocks this one reads, each closed over once.
            let mut earlier = Vec::new();
            for &z in block {
                let d = &s.row_deps[s.row_of_z[z]];
                ode.extend(d.y.iter().copied());
                dae.extend(d.y.iter().copied());
                for &z2 in &d.z {
                    if s.block_of_z[z2] == b {
                        continue;
                    }
                    earlier.push(s.block_of_z[z2]);
                    if !s.z_in_f[z2] {
                        dae.insert(c.dae_col_of_z[z2]);
                    }
                }
                if !s.z_in_f[z] {
                    dae.extend(d.z.iter().filter(|&&z2| !s.z_in_f[z2]).map(|&z2| c.dae_col_of_z[z2]));
                }
            }
            earlier.sort_unstable();
            earlier.dedup();
            for b2 in earlier {
                ode.extend(c.ode[b2].iter().copied());
                if s.algebraic_blocks[b2].solved_in_f {
                    dae.extend(c.dae[b2].iter().copied());
                }
            }
            c.ode.push(ode.into_iter().collect());
            c.dae.push(dae.into_iter().collect());
        }
        c
    }

    /// The blocks of the unknowns in `z`, each once.
    fn blocks_of<'z>(&self, z: impl Iterator<Item = &'z usize>) -> Vec<usize> {
        let mut b: Vec<usize> = z.map(|&z| self.s.block_of_z[z]).collect();
        b.sort_unstable();
        b.dedup();
        b
    }

    /// The states an input set enters through, every unknown solved inside f (with repeats).
    fn ode_columns(&self, d: &Deps, mut f: impl FnMut(usize)) {
        d.y.iter().for_each(|&j| f(j));
        for b in self.blocks_of(d.z.iter()) {
            self.ode[b].iter().for_each(|&j| f(j));
        }
    }

    /// The DAE columns an input set (states and unknowns) enters (with repeats).
    fn dae_columns(&self, d: &Deps, mut f: impl FnMut(usize)) {
        d.y.iter().for_each(|&j| f(j));
        for &z in d.z.iter().filter(|&&z| !self.s.z_in_f[z]) {
            f(self.dae_col_of_z[z]);
        }
        for b in self.blocks_of(d.z.iter().filter(|&&z| self.s.z_in_f[z])) {
            self.dae[b].iter().for_each(|&j| f(j));
        }
    }
}

/// The mass matrix, its entries added to both patterns; identity for components that declare
/// none. Returns the entries and whether the whole matrix is the identity.
fn mass_matrix(
    parts: &Parts,
    vectors: &Vectors,
    cols: &mut [Vec<usize>],
    dae_cols: &mut [Vec<usize>],
) -> (Vec<(usize, usize, f64)>, bool) {
    let mut mass = Vec::new();
    let mut identity = true;
    for (ci, c) in parts.comps.iter().enumerate() {
        let off = vectors.layouts[ci].state_offset;
        match c.mass_matrix() {
            Some(entries) => {
                identity = false;
                for (r, cc, v) in entries {
                    mass.push((off + r, off + cc, v));
                    cols[off + cc].push(off + r);
                    dae_cols[off + cc].push(off + r);
                }
            }
            None => {
                for k in 0..vectors.n_states[ci] {
                    mass.push((off + k, off + k, 1.0));
                }
            }
        }
    }
    (mass, identity)
}

/// Greedy colouring of columns so that no row has two columns of one colour, largest first:
/// columns in order of how many other columns share a row with them, each taking the smallest
/// colour none of its rows has yet. The order matters: in natural order the ECP models took 13
/// colours where their densest rows (12 entries) bound it below by 12, and largest first reaches
/// 12 (Welsh and Powell 1967; Coleman and Moré 1983 for the Jacobian's column groups).
fn colour(cols: &[Vec<usize>], n_rows_hint: usize) -> Vec<Vec<usize>> {
    colour_columns(cols, n_rows_hint, |_| true)
}

/// [`colour`] of the columns `keep` selects only (the others are in no colour): the stepper's
/// refresh of the bodies' columns alone. Each colour's columns are in ascending order.
pub fn colour_columns(cols: &[Vec<usize>], n_rows_hint: usize, keep: impl Fn(usize) -> bool) -> Vec<Vec<usize>> {
    let n_rows = cols.iter().flat_map(|c| c.iter()).copied().max().map(|m| m + 1).unwrap_or(0).max(n_rows_hint);
    let mut row_columns: Vec<Vec<usize>> = vec![Vec::new(); n_rows];
    for (j, rows) in cols.iter().enumerate().filter(|&(j, _)| keep(j)) {
        for &r in rows {
            row_columns[r].push(j);
        }
    }
    // How many other kept columns share a row with each kept column.
    let mut seen = vec![usize::MAX; cols.len()];
    let mut order: Vec<(usize, usize)> = Vec::new();
    for (j, rows) in cols.iter().enumerate().filter(|&(j, _)| keep(j)) {
        let mut degree = 0;
        for &k in rows.iter().flat_map(|&r| &row_columns[r]) {
            if seen[k] != j {
                seen[k] = j;
                degree += 1;
            }
        }
        order.push((j, degree));
    }
    order.sort_by_key(|&(j, degree)| (std::cmp::Reverse(degree), j));
    let mut row_colours: Vec<Vec<usize>> = vec![Vec::new(); n_rows];
    let mut groups: Vec<Vec<usize>> = Vec::new();
    // `forbidden_for[c] == j + 1`: colour c is taken in a row of column j.
    let mut forbidden_for: Vec<usize> = Vec::new();
    for &(j, _) in &order {
        let rows = &cols[j];
        for &r in rows {
            for &c in &row_colours[r] {
                forbidden_for[c] = j + 1;
            }
        }
        let c = (0..groups.len()).find(|&c| forbidden_for[c] != j + 1).unwrap_or(groups.len());
        if c == groups.len() {
            groups.push(Vec::new());
            forbidden_for.push(0);
        }
        groups[c].push(j);
        for &r in rows {
            row_colours[r].push(c);
        }
    }
    groups.iter_mut().for_each(|g| g.sort_unstable());
    groups
}
