//! The pressure Poisson equation of the Cummins & Rudman (1999) projection:
//! `div(grad p / rho) = div v* / dt`, with `p = 0` on free-surface particles, or with the
//! surface pressure of the surface-tension force taken out of the solve ([`surface_pressure`]).
//!
//! With the Dirichlet particles eliminated, `-lap` is a symmetric, weakly diagonally dominant
//! M-matrix, positive definite whenever every connected cluster touches the free surface; a fully
//! periodic box leaves the constant null space, handled by solving in the zero-mean subspace.

use crate::Vector;
use crate::multigrid::{Csr, Multigrid, dot, remove_mean};
use crate::neighbors::NeighborList;
use crate::sph::laplacian_weight;
use crate::walls::WallPairs;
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

/// The surface pressure `p_s` of a surface-tension force whose per-particle jumps are `jump`
/// (`chi sigma kappa_i` in the band, zero elsewhere): `jump_i / 2` in the band, and the band's
/// mean of it everywhere else.
///
/// Why: with the symmetric pressure gradient `sum_j (p_i + p_j) grad W_ij m / rho^2`, a pressure
/// `P` on a particle whose kernel the free surface cuts pushes it outward by `2 P grad C_sph /
/// rho`. The CSF force `chi sigma kappa |grad C_sph| n / rho` on a circle (uniform `kappa`, `n`
/// along `grad C_sph`) is exactly that push for `P = chi sigma kappa / 2`: the drop at rest is in
/// discrete balance with a uniform pressure. The Cummins-Rudman Laplacian of the projection,
/// though, is not the divergence of this gradient where the kernel is cut, so a pressure solved
/// with `p = 0` (or any fixed value) on the free surface does not find that balance: the two outer
/// rows of a drop at rest are left with a net acceleration of 40% of `sigma / (rho R dx)`.
/// The solver therefore takes `p_s` out of the solve: `v** = v* - dt grad p_s / rho` and
/// `lap q = rho div v** / dt` with `q = 0` on the free surface, `p = p_s + q`. For the known part of
/// the pressure the projection is exact (the Laplacian of `p_s` is the divergence of its
/// gradient); the solve handles only the remainder. Measured on a lattice drop at rest, R/dx = 10,
/// sigma = 0.2, one step from rest: kinetic energy 8.8e-8 J/m without `p_s` (`p = 0` on the free
/// surface), 8.4e-9 with it; RMS radial acceleration on the outer and second rows 35 and
/// 33 m/s^2 without, 2.7 and 4.1 with (the tangential part, from the RBF normal against the
/// direction of `grad C_sph`, 10 and 8 without, 14 and 4 with).
///
/// Writes `p_s` into `out` and returns `true`; with no jump anywhere, zeros and `false`.
pub fn surface_pressure(jump: &[f64], out: &mut Vec<f64>) -> bool {
    let Some(mean) = surface_pressure_mean(jump) else {
        reset(out, jump.len(), 0.0);
        return false;
    };
    out.clear();
    out.extend(jump.iter().map(|&j| if j != 0.0 { 0.5 * j } else { mean }));
    true
}

/// The surface pressure [`surface_pressure`] gives the particles outside the band: half the
/// band's mean jump; `None` without a jump.
pub fn surface_pressure_mean(jump: &[f64]) -> Option<f64> {
    let (sum, n) = jump
        .iter()
        .filter(|&&j| j != 0.0)
        .fold((0.0, 0usize), |(s, n), j| (s + j, n + 1));
    (n > 0).then(|| 0.5 * sum / n as f64)
}

/// Rows per parallel block of the assembly and of the solver's vector operations: large enough
/// that rayon's per-task cost is small against the work, small enough to balance two to sixteen
/// cores at 10k particles.
const ROW_BLOCK: usize = 1024;

/// `A = -lap` restricted to the particles that are not on the free surface, in CSR form.
#[derive(Clone, Debug, Default)]
pub struct PoissonMatrix {
    /// Unknown index of each particle (`None` on the free surface).
    pub unknown_of: Vec<Option<u32>>,
    /// Particle of each unknown.
    pub particle_of: Vec<u32>,
    /// `A`.
    pub a: Csr,
    /// True when no particle is on the free surface (pressure defined up to a constant).
    pub singular: bool,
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
        let mut m = Self::default();
        m.assemble_into(nl, free_surface, mass, rho, eps2);
        m
    }

    /// [`PoissonMatrix::assemble`] into this matrix's buffers, kept from an earlier step.
    ///
    /// Two passes: the row lengths, then the entries, each row block written in parallel into
    /// its own part of `col` and `val`. Allocating the million entries of a 40k-particle matrix
    /// afresh every step cost more in the kernel's zeroing of new pages than in filling them.
    pub fn assemble_into<const D: usize>(
        &mut self,
        nl: &NeighborList<D>,
        free_surface: &[bool],
        mass: f64,
        rho: f64,
        eps2: f64,
    ) {
        self.assemble_with_walls(nl, None, free_surface, mass, rho, eps2);
    }

    /// [`PoissonMatrix::assemble_into`] with solid walls: one more unknown for each boundary
    /// particle coupled to a fluid neighbour (particle index `n + w` for boundary particle `w`, `n` the
    /// fluid's count), whose row `sum_f w_wf (p_w - p_f)` extrapolates the fluid's pressure to it
    /// (its right-hand side is [`crate::walls::sums::pressure_rows`]). The fluid rows gain the
    /// boundary particles as neighbours with the same weights, so `A` stays symmetric; two
    /// boundary particles are never coupled, so the walls' pressure is the fluid's, extrapolated,
    /// not a field of its own.
    pub fn assemble_with_walls<const D: usize>(
        &mut self,
        nl: &NeighborList<D>,
        walls: Option<&WallPairs<D>>,
        free_surface: &[bool],
        mass: f64,
        rho: f64,
        eps2: f64,
    ) {
        let n = nl.len();
        let n_walls = walls.map_or(0, |w| w.n_walls());
        self.unknown_of.clear();
        self.unknown_of.resize(n + n_walls, None);
        self.particle_of.clear();
        for (i, (unknown, &fs)) in self.unknown_of[..n]
            .iter_mut()
            .zip(free_surface)
            .enumerate()
        {
            if !fs {
                *unknown = Some(self.particle_of.len() as u32);
                self.particle_of.push(i as u32);
            }
        }
        let fluid_rows = self.particle_of.len();
        if let Some(wp) = walls {
            for w in 0..n_walls {
                // A pair at the edge of the support has `W' = 0` in single precision: a row
                // of only such pairs would be empty.
                if wp.fluid_of(w).iter().any(|p| p.dw_over_r() < 0.0) {
                    self.unknown_of[n + w] = Some(self.particle_of.len() as u32);
                    self.particle_of.push((n + w) as u32);
                }
            }
        }
        let (unknown_of, particle_of) = (&self.unknown_of, &self.particle_of);
        let wall_pairs = |i: usize| -> &[crate::neighbors::Pair<D>] {
            match walls {
                Some(wp) if i < n => wp.of(i),
                Some(wp) => wp.fluid_of(i - n),
                None => &[],
            }
        };
        // A fluid row's neighbours: its fluid neighbours, then its boundary particles (columns
        // `n + w`); a boundary particle's row: its fluid neighbours.
        let row_pairs = |i: usize| {
            let fluid: &[crate::neighbors::Pair<D>] = if i < n { nl.of(i) } else { &[] };
            let offset = if i < n { n } else { 0 };
            fluid
                .iter()
                .map(|p| (p, p.j()))
                .chain(wall_pairs(i).iter().map(move |p| (p, p.j() + offset)))
        };
        let rows = particle_of.len();
        let a = &mut self.a;
        a.row_ptr.clear();
        a.row_ptr.resize(rows + 1, 0);
        a.diag.clear();
        a.diag.resize(rows, 0.0);
        a.row_ptr[1..]
            .par_chunks_mut(ROW_BLOCK)
            .zip(particle_of.par_chunks(ROW_BLOCK))
            .for_each(|(lens, block)| {
                for (len, &i) in lens.iter_mut().zip(block) {
                    *len = row_pairs(i as usize)
                        .filter(|&(_, j)| unknown_of[j].is_some())
                        .count();
                }
            });
        for r in 0..rows {
            a.row_ptr[r + 1] += a.row_ptr[r];
        }
        let nnz = a.row_ptr[rows];
        a.col.resize(nnz, 0);
        a.val.resize(nnz, 0.0);
        let mut parts = Vec::with_capacity(rows.div_ceil(ROW_BLOCK));
        let (mut col_rest, mut val_rest) = (&mut a.col[..], &mut a.val[..]);
        for start in (0..rows).step_by(ROW_BLOCK) {
            let end = (start + ROW_BLOCK).min(rows);
            let len = a.row_ptr[end] - a.row_ptr[start];
            let (c, cr) = std::mem::take(&mut col_rest).split_at_mut(len);
            let (v, vr) = std::mem::take(&mut val_rest).split_at_mut(len);
            parts.push((c, v));
            (col_rest, val_rest) = (cr, vr);
        }
        parts
            .into_par_iter()
            .zip(a.diag.par_chunks_mut(ROW_BLOCK))
            .zip(particle_of.par_chunks(ROW_BLOCK))
            .for_each(|(((col, val), diags), block)| {
                let mut k = 0;
                for (d, &i) in diags.iter_mut().zip(block) {
                    let mut diag = 0.0;
                    for (p, j) in row_pairs(i as usize) {
                        let w = laplacian_weight(p, mass, rho, eps2);
                        diag += w;
                        if let Some(u) = unknown_of[j] {
                            col[k] = u;
                            val[k] = -w;
                            k += 1;
                        }
                    }
                    *d = diag;
                }
            });
        self.singular = fluid_rows == n && n > 0;
    }

    /// Adds to `rhs` (one entry per unknown) the coupling of each unknown to the known values
    /// `values` of its free-surface neighbours, `sum_j w_ij values_j` over the eliminated `j`:
    /// the right-hand side of a solve whose free-surface values are not zero.
    #[allow(clippy::too_many_arguments)]
    pub fn add_dirichlet<const D: usize>(
        &self,
        nl: &NeighborList<D>,
        walls: Option<&WallPairs<D>>,
        values: &[f64],
        mass: f64,
        rho: f64,
        eps2: f64,
        rhs: &mut [f64],
    ) {
        let n = nl.len();
        let known = |p: &crate::neighbors::Pair<D>| {
            let j = p.j();
            if self.unknown_of[j].is_none() {
                laplacian_weight(p, mass, rho, eps2) * values[j]
            } else {
                0.0
            }
        };
        rhs.par_iter_mut()
            .zip(self.particle_of.par_iter())
            .for_each(|(b, &i)| {
                let i = i as usize;
                let pairs = if i < n {
                    nl.of(i)
                } else {
                    walls
                        .expect("wall unknowns come from walls")
                        .fluid_of(i - n)
                };
                *b += pairs.iter().map(known).sum::<f64>();
            });
    }

    /// Number of unknowns.
    pub fn n(&self) -> usize {
        self.a.n()
    }

    /// `y = A x`.
    pub fn apply(&self, x: &[f64], y: &mut [f64]) {
        self.a.apply(x, y);
    }

    /// The multigrid hierarchy of this matrix; `positions` are the particles' (all of them, as
    /// the neighbour list), `spacing` their nominal spacing.
    pub fn multigrid<const D: usize>(&self, positions: &[Vector<D>], spacing: f64) -> Multigrid {
        let points: Vec<Vector<D>> = self
            .particle_of
            .iter()
            .map(|&i| positions[i as usize])
            .collect();
        Multigrid::build(&self.a, &points, spacing)
    }

    /// The off-diagonal entries of row `r` as `(column, value)`.
    pub fn row(&self, r: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        (self.a.row_ptr[r]..self.a.row_ptr[r + 1]).map(|k| (self.a.col[k] as usize, self.a.val[k]))
    }
}

/// Preconditioner of the pressure solve's conjugate gradients.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Preconditioner {
    /// One V-cycle of aggregation multigrid ([`crate::multigrid`]), rebuilt every step. Measured
    /// (free 2D drop, tolerance 1e-8, warm start): 10 / 11 iterations at 10k / 40k particles
    /// against 132 / 246 with Jacobi, the pressure solve 4.5x faster at 40k.
    #[default]
    Multigrid,
    /// The inverse diagonal.
    Jacobi,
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

/// Jacobi-preconditioned conjugate gradients for `A x = b`, starting from `x` (warm start).
pub fn pcg(
    a: &PoissonMatrix,
    b: &[f64],
    x: &mut [f64],
    tolerance: f64,
    max_iterations: usize,
) -> SolveInfo {
    let mut buffers = CgBuffers::default();
    pcg_with(
        a,
        MgSource::None,
        b,
        x,
        tolerance,
        max_iterations,
        &mut buffers,
    )
}

/// Conjugate gradients for `A x = b` from `x`, preconditioned by one V-cycle of `mg` (built from
/// `a`, see [`PoissonMatrix::multigrid`]).
pub fn pcg_multigrid(
    a: &PoissonMatrix,
    mg: &mut Multigrid,
    b: &[f64],
    x: &mut [f64],
    tolerance: f64,
    max_iterations: usize,
) -> SolveInfo {
    let mut buffers = CgBuffers::default();
    pcg_with(
        a,
        MgSource::Given(mg),
        b,
        x,
        tolerance,
        max_iterations,
        &mut buffers,
    )
}

/// The pressure solve as the step runs it: CG with `preconditioner`, where `positions` (of all
/// particles) and `spacing` serve the multigrid aggregation, and `cache` holds the hierarchy of
/// an earlier step (see [`MultigridCache`]). No hierarchy is built or refreshed when the warm
/// start already meets the tolerance (a drop at rest, no surface tension). `buffers` holds the
/// CG's vectors from one solve to the next.
#[allow(clippy::too_many_arguments)]
pub fn solve<const D: usize>(
    a: &PoissonMatrix,
    preconditioner: Preconditioner,
    positions: &[Vector<D>],
    spacing: f64,
    b: &[f64],
    x: &mut [f64],
    tolerance: f64,
    max_iterations: usize,
    cache: &mut MultigridCache,
    buffers: &mut CgBuffers,
) -> SolveInfo {
    match preconditioner {
        Preconditioner::Jacobi => {
            pcg_with(a, MgSource::None, b, x, tolerance, max_iterations, buffers)
        }
        Preconditioner::Multigrid => {
            let mut build = || a.multigrid(positions, spacing);
            let info = pcg_with(
                a,
                MgSource::Cached {
                    cache: &mut *cache,
                    build: &mut build,
                },
                b,
                x,
                tolerance,
                max_iterations,
                buffers,
            );
            cache.record(info.iterations);
            info
        }
    }
}

/// A multigrid hierarchy kept from one pressure solve to the next.
///
/// Particles move a fraction of a spacing per step, so the aggregates and coarse matrices of a
/// recent step still approximate the current matrix well; the fine level (its diagonal and
/// single-precision copy) is refreshed from the current matrix every solve, so the smoother is
/// exact. The cycle stays a symmetric positive-definite preconditioner with any symmetric
/// positive-definite coarse matrices, so a stale hierarchy can cost iterations, never
/// correctness. It is rebuilt when the unknowns change (a particle joins or leaves the free
/// surface, or the particles are reordered), after [`MultigridCache::MAX_AGE`] solves, or once
/// a solve needs two iterations more than the first one with this hierarchy did. At 40k
/// particles (free drop) that is one build in 20 steps, at the same 11-12 iterations a solve,
/// and the setup fell from 10-20 ms a step to under 1 ms (the fine-level refresh).
#[derive(Clone, Debug, Default)]
pub struct MultigridCache {
    mg: Option<Multigrid>,
    /// The particle of each unknown when the hierarchy was built.
    rows: Vec<u32>,
    /// Solves since it was built.
    age: usize,
    /// Iterations of the first solve with it.
    fresh_iterations: usize,
    last_iterations: usize,
    builds: usize,
}

impl MultigridCache {
    /// Solves after which the hierarchy is rebuilt in any case.
    pub const MAX_AGE: usize = 20;

    /// Hierarchies built so far.
    pub fn builds(&self) -> usize {
        self.builds
    }

    /// The hierarchy for `a`: the kept one, refreshed, while it is still good for it, else one
    /// built by `build` (and kept).
    fn hierarchy(
        &mut self,
        a: &PoissonMatrix,
        build: &mut dyn FnMut() -> Multigrid,
    ) -> &mut Multigrid {
        // A hierarchy without coarse levels is a dense factor of the whole (small) matrix:
        // rebuilt, it solves in one iteration.
        let fits = self.rows == a.particle_of
            && self.age < Self::MAX_AGE
            && self.last_iterations <= self.fresh_iterations + 2
            && self.mg.as_ref().is_some_and(|m| m.depth() > 1);
        if !fits {
            self.mg = Some(build());
            self.rows.clone_from(&a.particle_of);
            self.age = 0;
            self.builds += 1;
        }
        let mg = self
            .mg
            .as_mut()
            .expect("a hierarchy was just kept or built");
        if fits {
            mg.refresh_fine(&a.a);
        }
        mg
    }

    fn record(&mut self, iterations: usize) {
        if self.mg.is_none() {
            return;
        }
        if self.age == 0 {
            self.fresh_iterations = iterations;
        }
        self.last_iterations = iterations;
        self.age += 1;
    }
}

/// The vectors of a CG solve (right-hand side, residual, preconditioned residual, search
/// direction, its image, inverse diagonal), kept by the step so that the ~6 per-particle vectors
/// of every solve are not allocated and page-faulted in again each step.
#[derive(Clone, Debug, Default)]
pub struct CgBuffers {
    b: Vec<f64>,
    r: Vec<f64>,
    z: Vec<f64>,
    p: Vec<f64>,
    q: Vec<f64>,
    inv_diag: Vec<f64>,
}

/// `v` as `n` entries of `value`, keeping its allocation.
fn reset(v: &mut Vec<f64>, n: usize, value: f64) {
    v.clear();
    v.resize(n, value);
}

/// Where [`pcg_with`] gets its multigrid preconditioner, if any.
enum MgSource<'a> {
    /// Jacobi.
    None,
    Given(&'a mut Multigrid),
    /// The kept hierarchy, or one built by `build` (and kept), once the warm start's residual
    /// is known to miss the tolerance.
    Cached {
        cache: &'a mut MultigridCache,
        build: &'a mut dyn FnMut() -> Multigrid,
    },
}

fn pcg_with(
    a: &PoissonMatrix,
    source: MgSource<'_>,
    b_in: &[f64],
    x: &mut [f64],
    tolerance: f64,
    max_iterations: usize,
    buffers: &mut CgBuffers,
) -> SolveInfo {
    let n = a.n();
    let CgBuffers {
        b,
        r,
        z,
        p,
        q,
        inv_diag,
    } = buffers;
    b.clear();
    b.extend_from_slice(b_in);
    if a.singular {
        remove_mean(b);
    }
    let bnorm = dot(b, b).sqrt();
    if n == 0 || bnorm == 0.0 {
        x.iter_mut().for_each(|v| *v = 0.0);
        return SolveInfo {
            iterations: 0,
            relative_residual: 0.0,
            converged: true,
        };
    }
    reset(r, n, 0.0);
    a.apply(x, r);
    r.par_iter_mut()
        .zip(&*b)
        .for_each(|(ri, bi)| *ri = bi - *ri);
    inv_diag.clear();
    inv_diag.extend(
        a.a.diag
            .iter()
            .map(|&d| if d > 0.0 { 1.0 / d } else { 1.0 }),
    );
    let mut rnorm = dot(r, r).sqrt();
    let needed = rnorm > tolerance * bnorm && max_iterations > 0;
    let mut mg: Option<&mut Multigrid> = match source {
        MgSource::None => None,
        MgSource::Given(m) => Some(m),
        MgSource::Cached { cache, build } if needed => Some(cache.hierarchy(a, build)),
        MgSource::Cached { .. } => None,
    };
    z.clear();
    z.extend(r.iter().zip(&*inv_diag).map(|(r, d)| r * d));
    if let Some(mg) = mg.as_deref_mut() {
        mg.apply(&a.a, r, z);
        if a.singular {
            remove_mean(z);
        }
    }
    p.clone_from(z);
    reset(q, n, 0.0);
    let mut rz = dot(r, z);
    let mut it = 0;
    // Three fused passes per iteration (q = A p with p.q; the x, r, z updates with r.z and r.r;
    // the p update) instead of nine separate ones: with nine, rayon's fork-join per pass is a
    // third of the iteration at 40k particles.
    while rnorm > tolerance * bnorm && it < max_iterations {
        let pq = a.a.apply_dot(p, q);
        let alpha = rz / pq;
        let (mut rz_new, rr) = x
            .par_chunks_mut(ROW_BLOCK)
            .zip(r.par_chunks_mut(ROW_BLOCK))
            .zip(z.par_chunks_mut(ROW_BLOCK))
            .zip(p.par_chunks(ROW_BLOCK))
            .zip(q.par_chunks(ROW_BLOCK))
            .zip(inv_diag.par_chunks(ROW_BLOCK))
            .map(|(((((x, r), z), p), q), d)| {
                let (mut rz, mut rr) = (0.0, 0.0);
                for k in 0..x.len() {
                    x[k] += alpha * p[k];
                    r[k] -= alpha * q[k];
                    z[k] = r[k] * d[k];
                    rz += r[k] * z[k];
                    rr += r[k] * r[k];
                }
                (rz, rr)
            })
            .collect::<Vec<(f64, f64)>>()
            .iter()
            .fold((0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1));
        if let Some(mg) = mg.as_deref_mut() {
            rz_new = mg.apply(&a.a, r, z);
            if a.singular {
                remove_mean(z);
                rz_new = dot(r, z);
            }
        }
        let beta = rz_new / rz;
        rz = rz_new;
        p.par_chunks_mut(ROW_BLOCK)
            .zip(z.par_chunks(ROW_BLOCK))
            .for_each(|(p, z)| {
                for (pi, zi) in p.iter_mut().zip(z) {
                    *pi = zi + beta * *pi;
                }
            });
        rnorm = rr.sqrt();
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
    let mut trip = Vec::with_capacity(a.a.val.len() + n);
    for r in 0..n {
        trip.push(Triplet::new(r, r, a.a.diag[r]));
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
    use crate::kernel::QuinticSpline;
    use crate::layout::Shape;
    use crate::neighbors::Domain;

    fn position_divergence<const D: usize>(nl: &NeighborList<D>, volume: f64) -> Vec<f64> {
        let mut out = Vec::new();
        crate::sph::position_divergence(nl, volume, &mut out);
        out
    }

    fn square(n: usize) -> (Vec<Vector<2>>, f64) {
        let dx = 1.0 / n as f64;
        let s = Shape::Rectangle {
            center: Vector::<2>::zeros(),
            size: Vector::<2>::repeat(1.0),
        };
        (s.lattice(dx), dx)
    }

    /// The pressure matrix of the lattice `x` (spacing `dx`, free space, the default
    /// free-surface threshold) and the right-hand side `sin 3x + y` on its unknowns.
    fn test_system<const D: usize>(x: &[Vector<D>], dx: f64) -> (PoissonMatrix, Vec<f64>) {
        let k = QuinticSpline::new(dx, D);
        let nl = NeighborList::build(x, &k, &Domain::Free);
        let volume = dx.powi(D as i32);
        let fs = detect_free_surface(
            &position_divergence(&nl, volume),
            default_surface_threshold(D),
        );
        let a = PoissonMatrix::assemble(&nl, &fs, volume, 1.0, 0.01 * dx * dx);
        let b: Vec<f64> = a
            .particle_of
            .iter()
            .map(|&i| (3.0 * x[i as usize][0]).sin() + x[i as usize][1])
            .collect();
        (a, b)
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
        let (a, b) = test_system(&x, dx);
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

    /// Multigrid-preconditioned CG reaches the direct solution in a small, nearly size-independent
    /// number of iterations, in 2D and in 3D.
    #[test]
    fn multigrid_pcg_matches_the_direct_solve() {
        fn check<const D: usize>(x: &[Vector<D>], dx: f64) -> (usize, usize) {
            let (a, b) = test_system(x, dx);
            let exact = direct_solve(&a, &b).unwrap();
            let mut mg = a.multigrid(x, dx);
            assert!(mg.depth() >= 2, "depth {}", mg.depth());
            let mut sol = vec![0.0; a.n()];
            let info = pcg_multigrid(&a, &mut mg, &b, &mut sol, 1e-10, 500);
            assert!(info.converged, "{info:?}");
            let scale = exact.iter().map(|v| v.abs()).fold(0.0, f64::max);
            for (e, s) in exact.iter().zip(&sol) {
                assert!((e - s).abs() < 1e-7 * scale, "{e} vs {s}");
            }
            let mut jac = vec![0.0; a.n()];
            let jinfo = pcg(&a, &b, &mut jac, 1e-10, 5000);
            (info.iterations, jinfo.iterations)
        }
        let (x, dx) = square(80);
        let (mg, jacobi) = check(&x, dx);
        eprintln!("2D 80x80: multigrid {mg} iterations, Jacobi {jacobi}");
        assert!(mg <= 25 && 5 * mg < jacobi, "{mg} vs {jacobi}");
        let dx = 1.0 / 18.0;
        let cube = Shape::Rectangle {
            center: Vector::<3>::zeros(),
            size: Vector::<3>::repeat(1.0),
        }
        .lattice(dx);
        let (mg, jacobi) = check(&cube, dx);
        eprintln!("3D 18^3: multigrid {mg} iterations, Jacobi {jacobi}");
        assert!(mg <= 25 && 2 * mg < jacobi, "{mg} vs {jacobi}");
    }

    /// The step's solve keeps its hierarchy: on particles moved by up to 0.1 dx it is reused
    /// (one build for both solves), and the second solve still reaches the direct solution of its
    /// own matrix. Repeated, the solve gives the same bits (the CG sums are added in a fixed
    /// order, so a run is reproducible).
    #[test]
    fn a_kept_hierarchy_solves_the_next_matrix_and_solves_repeat_bit_for_bit() {
        let (x, dx) = square(120);
        let mut cache = MultigridCache::default();
        let (a, b) = test_system(&x, dx);
        let mut first = vec![0.0; a.n()];
        let fresh = solve(
            &a,
            Preconditioner::Multigrid,
            &x,
            dx,
            &b,
            &mut first,
            1e-10,
            500,
            &mut cache,
            &mut CgBuffers::default(),
        );
        assert!(fresh.converged, "{fresh:?}");
        let mut again = vec![0.0; a.n()];
        let mut other = MultigridCache::default();
        solve(
            &a,
            Preconditioner::Multigrid,
            &x,
            dx,
            &b,
            &mut again,
            1e-10,
            500,
            &mut other,
            &mut CgBuffers::default(),
        );
        assert!(first == again, "two solves of one system differ");

        // Interior particles moved by up to 0.1 dx (the outer layer stays, so the unknowns do).
        let moved: Vec<Vector<2>> = x
            .iter()
            .map(|p| {
                if p.x.abs().max(p.y.abs()) > 0.5 - 2.0 * dx {
                    *p
                } else {
                    p + Vector::<2>::new((37.0 * p.y).sin(), (29.0 * p.x).cos()) * (0.07 * dx)
                }
            })
            .collect();
        let (a2, b2) = test_system(&moved, dx);
        assert_eq!(a2.particle_of, a.particle_of);
        let exact = direct_solve(&a2, &b2).unwrap();
        let mut sol = vec![0.0; a2.n()];
        let kept = solve(
            &a2,
            Preconditioner::Multigrid,
            &moved,
            dx,
            &b2,
            &mut sol,
            1e-10,
            500,
            &mut cache,
            &mut CgBuffers::default(),
        );
        eprintln!(
            "fresh hierarchy {} iterations, kept {}",
            fresh.iterations, kept.iterations
        );
        assert_eq!(cache.builds(), 1, "the hierarchy was rebuilt");
        assert!(
            kept.converged && kept.iterations <= fresh.iterations + 2,
            "{kept:?} vs {fresh:?}"
        );
        let scale = exact.iter().map(|v| v.abs()).fold(0.0, f64::max);
        for (e, s) in exact.iter().zip(&sol) {
            assert!((e - s).abs() < 1e-7 * scale, "{e} vs {s}");
        }

        // One particle fewer among the unknowns: the kept hierarchy no longer fits, and is rebuilt.
        let k = QuinticSpline::new(dx, 2);
        let nl = NeighborList::build(&moved, &k, &Domain::Free);
        let mut fs = detect_free_surface(&position_divergence(&nl, dx * dx), 1.5);
        let inner = fs.iter().position(|f| !f).unwrap();
        fs[inner] = true;
        let a3 = PoissonMatrix::assemble(&nl, &fs, dx * dx, 1.0, 0.01 * dx * dx);
        let b3 = vec![1.0; a3.n()];
        let mut sol3 = vec![0.0; a3.n()];
        let info = solve(
            &a3,
            Preconditioner::Multigrid,
            &moved,
            dx,
            &b3,
            &mut sol3,
            1e-10,
            500,
            &mut cache,
            &mut CgBuffers::default(),
        );
        assert!(info.converged, "{info:?}");
        assert_eq!(cache.builds(), 2, "a changed set of unknowns must rebuild");
    }

    /// A fully periodic box (no free surface: the matrix is singular, constants are its null
    /// space) converges as fast as a drop; the single-precision smoothing once left a constant
    /// part in the coarse right-hand side that the shifted coarse factor blew up.
    #[test]
    fn multigrid_pcg_converges_on_a_periodic_box() {
        let n = 60;
        let dx = 1.0 / n as f64;
        // Jittered, as the particles of a periodic run are after a few steps.
        let mut rng = 12345u64;
        let mut jitter = || {
            rng = rng
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((rng >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.2 * dx
        };
        let x: Vec<Vector<2>> = Shape::Rectangle {
            center: Vector::<2>::repeat(0.5),
            size: Vector::<2>::repeat(1.0),
        }
        .lattice(dx)
        .into_iter()
        .map(|p| p + Vector::<2>::new(jitter(), jitter()))
        .collect();
        let domain = Domain::Periodic {
            min: Vector::<2>::zeros(),
            max: Vector::<2>::repeat(1.0),
        };
        let k = QuinticSpline::new(dx, 2);
        let nl = NeighborList::build(&x, &k, &domain);
        let a = PoissonMatrix::assemble(&nl, &vec![false; x.len()], dx * dx, 1.0, 0.01 * dx * dx);
        assert!(a.singular);
        let b: Vec<f64> = x
            .iter()
            .map(|p| {
                (2.0 * std::f64::consts::PI * p.x).sin() * (2.0 * std::f64::consts::PI * p.y).cos()
            })
            .collect();
        let mut mg = a.multigrid(&x, dx);
        let mut sol = vec![0.0; a.n()];
        let info = pcg_multigrid(&a, &mut mg, &b, &mut sol, 1e-8, 500);
        eprintln!("periodic 60x60: {info:?}");
        assert!(info.converged && info.iterations <= 30, "{info:?}");
    }
}
