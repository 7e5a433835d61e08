//! The pressure Poisson equation of the Cummins & Rudman (1999) projection:
//! `div(grad p / rho) = div v* / dt`, with `p = 0` on free-surface particles.
//!
//! With the Dirichlet particles eliminated, `-lap` is a symmetric, weakly diagonally dominant
//! M-matrix, positive definite whenever every connected cluster touches the free surface; a fully
//! periodic box leaves the constant null space, handled by solving in the zero-mean subspace.

use crate::neighbors::NeighborList;
use crate::sph::laplacian_weight;
use rayon::prelude::*;

/// Free-surface flags from the position divergence: `div r < threshold`.
pub fn detect_free_surface(div_r: &[f64], threshold: f64) -> Vec<bool> {
    div_r.iter().map(|&d| d < threshold).collect()
}

/// The default free-surface threshold on `div r` (`D` in the bulk): 1.5 in 2D, 2.4 in 3D.
pub fn default_surface_threshold(dim: usize) -> f64 {
    match dim {
        1 => 0.75,
        2 => 1.5,
        _ => 2.4,
    }
}

/// One row of `A` as assembled: the diagonal, the boundary part of the right-hand side, and the
/// off-diagonal `(column, value)` entries.
type AssembledRow = (f64, f64, Vec<(u32, f64)>);

/// `A = -lap` restricted to the particles that are not on the free surface, in CSR form.
#[derive(Clone, Debug)]
pub struct PoissonMatrix {
    /// Unknown index of each particle (`None` on the free surface).
    pub unknown_of: Vec<Option<u32>>,
    /// Particle of each unknown.
    pub particle_of: Vec<u32>,
    row_ptr: Vec<usize>,
    col: Vec<u32>,
    val: Vec<f64>,
    /// Diagonal of `A`.
    pub diag: Vec<f64>,
    /// True when no particle is on the free surface (pressure defined up to a constant).
    pub singular: bool,
    /// `sum_j a_ij p_j` over the free-surface neighbours `j` of each unknown, for the boundary
    /// pressures given to [`PoissonMatrix::assemble_with_boundary`] (zero for `p = 0`).
    pub boundary_rhs: Vec<f64>,
}

impl PoissonMatrix {
    /// Assembles `A` from the neighbour list at `r*`, with `p = 0` on the free surface.
    pub fn assemble<const D: usize>(
        nl: &NeighborList<D>,
        free_surface: &[bool],
        mass: f64,
        rho: f64,
        eps2: f64,
    ) -> Self {
        Self::assemble_with_boundary(nl, free_surface, None, mass, rho, eps2)
    }

    /// Assembles `A`, with the free-surface particles held at `boundary[i]` (zero when `None`);
    /// their contribution to the unknowns' rows goes to [`PoissonMatrix::boundary_rhs`].
    pub fn assemble_with_boundary<const D: usize>(
        nl: &NeighborList<D>,
        free_surface: &[bool],
        boundary: Option<&[f64]>,
        mass: f64,
        rho: f64,
        eps2: f64,
    ) -> Self {
        let n = nl.len();
        let mut unknown_of = vec![None; n];
        let mut particle_of = Vec::with_capacity(n);
        for i in 0..n {
            if !free_surface[i] {
                unknown_of[i] = Some(particle_of.len() as u32);
                particle_of.push(i as u32);
            }
        }
        let rows: Vec<AssembledRow> = particle_of
            .par_iter()
            .map(|&i| {
                let mut diag = 0.0;
                let mut known = 0.0;
                let mut off = Vec::with_capacity(nl.of(i as usize).len());
                for p in nl.of(i as usize) {
                    let a = laplacian_weight(p, mass, rho, eps2);
                    diag += a;
                    match unknown_of[p.j] {
                        Some(u) => off.push((u, -a)),
                        None => {
                            if let Some(b) = boundary {
                                known += a * b[p.j];
                            }
                        }
                    }
                }
                (diag, known, off)
            })
            .collect();
        let mut row_ptr = Vec::with_capacity(rows.len() + 1);
        row_ptr.push(0);
        let mut col = Vec::new();
        let mut val = Vec::new();
        let mut diag = Vec::with_capacity(rows.len());
        let mut boundary_rhs = Vec::with_capacity(rows.len());
        for (d, known, off) in rows {
            diag.push(d);
            boundary_rhs.push(known);
            for (c, v) in off {
                col.push(c);
                val.push(v);
            }
            row_ptr.push(col.len());
        }
        let singular = particle_of.len() == n && n > 0;
        Self {
            unknown_of,
            particle_of,
            row_ptr,
            col,
            val,
            diag,
            singular,
            boundary_rhs,
        }
    }

    /// Number of unknowns.
    pub fn n(&self) -> usize {
        self.diag.len()
    }

    /// `y = A x`.
    pub fn apply(&self, x: &[f64], y: &mut [f64]) {
        y.par_iter_mut().enumerate().for_each(|(r, yr)| {
            let mut s = self.diag[r] * x[r];
            for k in self.row_ptr[r]..self.row_ptr[r + 1] {
                s += self.val[k] * x[self.col[k] as usize];
            }
            *yr = s;
        });
    }

    /// The off-diagonal entries of row `r` as `(column, value)`.
    pub fn row(&self, r: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        (self.row_ptr[r]..self.row_ptr[r + 1]).map(|k| (self.col[k] as usize, self.val[k]))
    }
}

/// Result of an iterative solve.
#[derive(Clone, Copy, Debug, Default)]
pub struct SolveInfo {
    /// Iterations taken.
    pub iterations: usize,
    /// Final `|r| / |b|`.
    pub relative_residual: f64,
    /// Whether the tolerance was reached.
    pub converged: bool,
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.par_iter().zip(b).map(|(x, y)| x * y).sum()
}

fn remove_mean(x: &mut [f64]) {
    let m = x.iter().sum::<f64>() / x.len().max(1) as f64;
    x.iter_mut().for_each(|v| *v -= m);
}

/// Jacobi-preconditioned conjugate gradients for `A x = b`, starting from `x` (warm start).
pub fn pcg(
    a: &PoissonMatrix,
    b: &[f64],
    x: &mut [f64],
    tolerance: f64,
    max_iterations: usize,
) -> SolveInfo {
    let n = a.n();
    let mut b = b.to_vec();
    if a.singular {
        remove_mean(&mut b);
    }
    let bnorm = dot(&b, &b).sqrt();
    if n == 0 || bnorm == 0.0 {
        x.iter_mut().for_each(|v| *v = 0.0);
        return SolveInfo {
            iterations: 0,
            relative_residual: 0.0,
            converged: true,
        };
    }
    let mut r = vec![0.0; n];
    a.apply(x, &mut r);
    r.par_iter_mut().zip(&b).for_each(|(ri, bi)| *ri = bi - *ri);
    let inv_diag: Vec<f64> = a
        .diag
        .iter()
        .map(|&d| if d > 0.0 { 1.0 / d } else { 1.0 })
        .collect();
    let mut z: Vec<f64> = r.iter().zip(&inv_diag).map(|(r, d)| r * d).collect();
    let mut p = z.clone();
    let mut q = vec![0.0; n];
    let mut rz = dot(&r, &z);
    let mut rnorm = dot(&r, &r).sqrt();
    let mut it = 0;
    while rnorm > tolerance * bnorm && it < max_iterations {
        a.apply(&p, &mut q);
        let alpha = rz / dot(&p, &q);
        x.par_iter_mut()
            .zip(&p)
            .for_each(|(xi, pi)| *xi += alpha * pi);
        r.par_iter_mut()
            .zip(&q)
            .for_each(|(ri, qi)| *ri -= alpha * qi);
        z.par_iter_mut()
            .zip(&r)
            .zip(&inv_diag)
            .for_each(|((zi, ri), di)| *zi = ri * di);
        let rz_new = dot(&r, &z);
        let beta = rz_new / rz;
        rz = rz_new;
        p.par_iter_mut()
            .zip(&z)
            .for_each(|(pi, zi)| *pi = zi + beta * *pi);
        rnorm = dot(&r, &r).sqrt();
        it += 1;
        if !rnorm.is_finite() {
            break;
        }
    }
    if a.singular {
        remove_mean(x);
    }
    SolveInfo {
        iterations: it,
        relative_residual: rnorm / bnorm,
        converged: rnorm <= tolerance * bnorm,
    }
}

/// Sparse Cholesky solve of `A x = b` (faer): the exact reference for the iterative solver.
/// Not for singular (fully periodic) systems.
pub fn direct_solve(a: &PoissonMatrix, b: &[f64]) -> Result<Vec<f64>, String> {
    use faer::linalg::solvers::Solve;
    use faer::sparse::{SparseColMat, Triplet};
    let n = a.n();
    let mut trip = Vec::with_capacity(a.val.len() + n);
    for r in 0..n {
        trip.push(Triplet::new(r, r, a.diag[r]));
        for (c, v) in a.row(r) {
            trip.push(Triplet::new(r, c, v));
        }
    }
    let m = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &trip)
        .map_err(|e| format!("{e:?}"))?;
    let llt = m
        .sp_cholesky(faer::Side::Lower)
        .map_err(|e| format!("{e:?}"))?;
    let rhs = faer::Col::<f64>::from_fn(n, |i| b[i]);
    let x = llt.solve(&rhs);
    Ok((0..n).map(|i| x[i]).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Vector;
    use crate::kernel::QuinticSpline;
    use crate::layout::Shape;
    use crate::neighbors::Domain;
    use crate::sph::position_divergence;

    fn square(n: usize) -> (Vec<Vector<2>>, f64) {
        let dx = 1.0 / n as f64;
        let s = Shape::Rectangle {
            center: Vector::<2>::zeros(),
            size: Vector::<2>::repeat(1.0),
        };
        (s.lattice(dx), dx)
    }

    #[test]
    fn free_surface_is_the_outer_layer_of_a_square() {
        let (x, dx) = square(30);
        let k = QuinticSpline::new(dx, 2);
        let nl = NeighborList::build(&x, &k, &Domain::Free);
        let fs = detect_free_surface(&position_divergence(&nl, dx * dx), 1.5);
        for (xi, f) in x.iter().zip(&fs) {
            let outer = xi.x.abs().max(xi.y.abs()) > 0.5 - dx;
            assert_eq!(
                *f, outer,
                "particle at {xi:?}: flag {f}, outer layer {outer}"
            );
        }
    }

    #[test]
    fn pcg_matches_the_sparse_direct_solve() {
        let (x, dx) = square(40);
        let k = QuinticSpline::new(dx, 2);
        let nl = NeighborList::build(&x, &k, &Domain::Free);
        let fs = detect_free_surface(&position_divergence(&nl, dx * dx), 1.5);
        let a = PoissonMatrix::assemble(&nl, &fs, dx * dx, 1.0, 0.01 * dx * dx);
        let b: Vec<f64> = a
            .particle_of
            .iter()
            .map(|&i| (3.0 * x[i as usize].x).sin() + x[i as usize].y)
            .collect();
        let exact = direct_solve(&a, &b).unwrap();
        let mut it = vec![0.0; a.n()];
        let info = pcg(&a, &b, &mut it, 1e-12, 5000);
        assert!(info.converged, "{info:?}");
        let scale = exact.iter().map(|v| v.abs()).fold(0.0, f64::max);
        for (e, i) in exact.iter().zip(&it) {
            assert!((e - i).abs() < 1e-8 * scale, "{e} vs {i}");
        }
        // Warm start from the answer converges at once.
        let info = pcg(&a, &b, &mut it, 1e-8, 5000);
        assert!(info.iterations <= 1, "{info:?}");
    }
}
