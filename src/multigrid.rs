//! Aggregation multigrid: a V-cycle preconditioner for the pressure Poisson matrix.
//!
//! Jacobi-preconditioned CG needs iterations growing like `sqrt(N)` (246 at 40k particles),
//! each one a sparse product that is memory-bound; a multigrid cycle keeps the count nearly flat.
//! The hierarchy is rebuilt every step, so it must be cheap: the unknowns are aggregated
//! geometrically, by boxes of side `2^(l+1) dx` at level `l` (about `2^D` points each), with a
//! piecewise-constant prolongation `P` and the Galerkin coarse matrix `P^T A P`, all `O(nnz)`.
//! Smoothing is damped Jacobi, one sweep before and one after the coarse correction, so the
//! cycle is a symmetric positive-definite operator, as CG requires. Piecewise-constant
//! prolongation under-corrects smooth errors; the coarse correction is scaled by
//! [`OVER_CORRECTION`] (a standard remedy for unsmoothed aggregation).

use crate::Vector;
use rayon::prelude::*;
use std::collections::HashMap;

/// Rows per parallel block.
const BLOCK: usize = 1024;
/// Damping of the Jacobi smoother. CG iterations to 1e-8 on a 40k-particle drop (from a warm
/// start) for damping 0.5 / 0.6 / 0.7 / 0.8 / 0.9 / 1.0 (over-correction 1.6): 18 / 15 / 13 /
/// 12 / 11 / 11. Gershgorin bounds the eigenvalues of `D^-1 A` by 2 (weak diagonal dominance),
/// so damping below 1 keeps the smoother, and the cycle, definite; 0.85 leaves a margin.
pub const JACOBI_DAMPING: f64 = 0.85;
/// Scaling of the coarse-grid correction, in `(1, 2)`: iterations at damping 0.7 for 1.0 / 1.4
/// / 1.6 / 1.8 / 1.95: 21 / 14 / 13 / 13 / 14.
pub const OVER_CORRECTION: f64 = 1.7;
/// The coarsest level is solved by a dense Cholesky factorisation at or below this size.
const COARSEST: usize = 600;

/// A symmetric sparse matrix: diagonal plus off-diagonal entries in CSR form.
#[derive(Clone, Debug, Default)]
pub struct Csr {
    pub diag: Vec<f64>,
    pub row_ptr: Vec<usize>,
    pub col: Vec<u32>,
    pub val: Vec<f64>,
}

impl Csr {
    /// Number of rows.
    pub fn n(&self) -> usize {
        self.diag.len()
    }

    /// `(A x)_r`, with the off-diagonal values taken from `val` (this matrix's own, or a copy
    /// of them in another precision).
    #[inline]
    fn row_product<V: Copy + Into<f64>>(&self, val: &[V], r: usize, x: &[f64]) -> f64 {
        let mut s = self.diag[r] * x[r];
        for e in self.row_ptr[r]..self.row_ptr[r + 1] {
            s += val[e].into() * x[self.col[e] as usize];
        }
        s
    }

    /// The rows of `blocks`, one block after the other (each block's `row_ptr` starts at 0).
    /// The entries are copied in parallel, each block into its own part: a serial join of the
    /// million entries of a 40k-particle matrix took longer than building the blocks.
    pub fn concat(blocks: &[Csr]) -> Csr {
        let rows: usize = blocks.iter().map(|b| b.n()).sum();
        let nnz: usize = blocks.iter().map(|b| b.col.len()).sum();
        let mut out = Csr {
            diag: Vec::with_capacity(rows),
            row_ptr: Vec::with_capacity(rows + 1),
            col: vec![0; nnz],
            val: vec![0.0; nnz],
        };
        out.row_ptr.push(0);
        for blk in blocks {
            let base = *out.row_ptr.last().unwrap();
            out.row_ptr
                .extend(blk.row_ptr[1..].iter().map(|e| base + e));
            out.diag.extend_from_slice(&blk.diag);
        }
        let mut parts = Vec::with_capacity(blocks.len());
        let (mut col_rest, mut val_rest) = (&mut out.col[..], &mut out.val[..]);
        for blk in blocks {
            let (c, cr) = col_rest.split_at_mut(blk.col.len());
            let (v, vr) = val_rest.split_at_mut(blk.val.len());
            parts.push((c, v));
            (col_rest, val_rest) = (cr, vr);
        }
        parts.into_par_iter().zip(blocks).for_each(|((c, v), blk)| {
            c.copy_from_slice(&blk.col);
            v.copy_from_slice(&blk.val);
        });
        out
    }

    /// `y = A x`.
    pub fn apply(&self, x: &[f64], y: &mut [f64]) {
        y.par_chunks_mut(BLOCK).enumerate().for_each(|(b, ys)| {
            for (k, yr) in ys.iter_mut().enumerate() {
                *yr = self.row_product(&self.val, b * BLOCK + k, x);
            }
        });
    }

    /// `y = A x`, returning `x . y` (one pass for CG).
    pub fn apply_dot(&self, x: &[f64], y: &mut [f64]) -> f64 {
        ordered_sum(y.par_chunks_mut(BLOCK).enumerate().map(|(b, ys)| {
            let mut xy = 0.0;
            for (k, yr) in ys.iter_mut().enumerate() {
                let r = b * BLOCK + k;
                *yr = self.row_product(&self.val, r, x);
                xy += x[r] * *yr;
            }
            xy
        }))
    }
}

/// One coarsening: the aggregate (coarse row) of each fine row, and the coarse matrix.
#[derive(Clone, Debug)]
struct Level {
    aggregate: Vec<u32>,
    /// Fine rows of each aggregate, CSR-like (`members[member_ptr[c]..member_ptr[c + 1]]`).
    member_ptr: Vec<usize>,
    members: Vec<u32>,
    /// `P^T A P`.
    coarse: Csr,
}

/// The multigrid hierarchy below a fine matrix (which is not stored: [`Multigrid::apply`] is
/// given it, so that building costs no copy of it).
#[derive(Clone, Debug)]
pub struct Multigrid {
    levels: Vec<Level>,
    /// Dense Cholesky factor of the coarsest matrix (shifted when singular).
    factor: nalgebra::Cholesky<f64, nalgebra::Dyn>,
    /// Whether the coarsest matrix annihilates constants (a fully periodic system): then its
    /// right-hand side and solution are kept mean-free. The single-precision smoothing leaves a
    /// constant part of relative size 1e-7 in the restricted residual, which the shifted factor
    /// would amplify by 1e10 (the Taylor-Green test went from 10 s to 330 s on it).
    singular: bool,
    /// Right-hand sides and solutions of the coarse levels, kept between cycles (a fresh
    /// allocation per cycle costs page faults at these sizes).
    work_b: Vec<Vec<f64>>,
    work_x: Vec<Vec<f64>>,
    /// `omega / diag` of every level, the fine one first.
    scaled_inv_diag: Vec<Vec<f64>>,
    /// The smoothed iterate `y` of every level, the fine one first.
    work_y: Vec<Vec<f64>>,
    /// The off-diagonal values of every smoothed level's matrix in single precision, the fine
    /// one first: the cycle's passes are memory-bound, and a preconditioner needs no more (it
    /// stays symmetric, since `a_ij = a_ji` round alike; CG itself stays in double precision).
    vals32: Vec<Vec<f32>>,
}

/// Aggregates of `points` by boxes of side `size`: the aggregate of each point, and the count.
fn aggregate_by_box<const D: usize>(points: &[Vector<D>], size: f64) -> (Vec<u32>, usize) {
    let mut lo = Vector::<D>::repeat(f64::INFINITY);
    let mut hi = Vector::<D>::repeat(f64::NEG_INFINITY);
    for p in points {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    // Box faces a quarter box off the lowest point: on a lattice no point then sits on a face,
    // where rounding would split neighbouring rows unevenly.
    lo -= Vector::<D>::repeat(0.25 * size);
    let dims: [usize; D] = std::array::from_fn(|a| ((hi[a] - lo[a]) / size).floor() as usize + 1);
    let cells = dims.iter().try_fold(1usize, |acc, &d| acc.checked_mul(d));
    let key = |p: &Vector<D>| -> [usize; D] {
        std::array::from_fn(|a| (((p[a] - lo[a]) / size).floor() as usize).min(dims[a] - 1))
    };
    // A dense table of boxes when it is small against the points (a compact drop), else a map.
    match cells {
        Some(cells) if cells <= 4 * points.len() + 1024 => {
            let mut id_of = vec![u32::MAX; cells];
            let mut next = 0u32;
            let agg = points
                .iter()
                .map(|p| {
                    let k = key(p);
                    let lin = (0..D).rev().fold(0, |acc, a| acc * dims[a] + k[a]);
                    if id_of[lin] == u32::MAX {
                        id_of[lin] = next;
                        next += 1;
                    }
                    id_of[lin]
                })
                .collect();
            (agg, next as usize)
        }
        _ => {
            let mut ids: HashMap<[usize; D], u32> = HashMap::with_capacity(points.len() / 2);
            let agg = points
                .iter()
                .map(|p| {
                    let next = ids.len() as u32;
                    *ids.entry(key(p)).or_insert(next)
                })
                .collect();
            (agg, ids.len())
        }
    }
}

/// The Galerkin coarse matrix `P^T A P` of the piecewise-constant prolongation of `aggregate`,
/// assembled in parallel blocks of coarse rows, each with one scratch buffer.
fn galerkin(a: &Csr, member_ptr: &[usize], members: &[u32], aggregate: &[u32]) -> Csr {
    let nc = member_ptr.len() - 1;
    let rows: Vec<usize> = (0..nc).collect();
    let blocks: Vec<Csr> = rows
        .par_chunks(BLOCK / 4)
        .map(|cs| {
            let mut blk = Csr::default();
            blk.row_ptr.push(0);
            let mut entries: Vec<(u32, f64)> = Vec::new();
            for &c in cs {
                let mut diag = 0.0;
                entries.clear();
                for &i in &members[member_ptr[c]..member_ptr[c + 1]] {
                    let i = i as usize;
                    diag += a.diag[i];
                    for e in a.row_ptr[i]..a.row_ptr[i + 1] {
                        let j = aggregate[a.col[e] as usize];
                        if j as usize == c {
                            diag += a.val[e];
                        } else {
                            entries.push((j, a.val[e]));
                        }
                    }
                }
                entries.sort_unstable_by_key(|e| e.0);
                for &(j, v) in &entries {
                    if blk.col.len() > *blk.row_ptr.last().unwrap() && blk.col.last() == Some(&j) {
                        *blk.val.last_mut().unwrap() += v;
                    } else {
                        blk.col.push(j);
                        blk.val.push(v);
                    }
                }
                blk.diag.push(diag);
                blk.row_ptr.push(blk.col.len());
            }
            blk
        })
        .collect();
    Csr::concat(&blocks)
}

/// Rows of each aggregate, grouped (a counting sort).
fn members_of(aggregate: &[u32], n_coarse: usize) -> (Vec<usize>, Vec<u32>) {
    let mut ptr = vec![0usize; n_coarse + 1];
    for &c in aggregate {
        ptr[c as usize + 1] += 1;
    }
    for c in 0..n_coarse {
        ptr[c + 1] += ptr[c];
    }
    let mut fill = ptr.clone();
    let mut members = vec![0u32; aggregate.len()];
    for (i, &c) in aggregate.iter().enumerate() {
        members[fill[c as usize]] = i as u32;
        fill[c as usize] += 1;
    }
    (ptr, members)
}

impl Multigrid {
    /// Builds the hierarchy below `a`, whose row `k` belongs to the point `points[k]`, for
    /// points about `spacing` apart.
    pub fn build<const D: usize>(a: &Csr, points: &[Vector<D>], spacing: f64) -> Self {
        let mut levels: Vec<Level> = Vec::new();
        let mut points = points.to_vec();
        let mut size = 2.0 * spacing;
        loop {
            let fine = levels.last().map_or(a, |l| &l.coarse);
            if fine.n() <= COARSEST {
                break;
            }
            let (aggregate, nc) = aggregate_by_box(&points, size);
            if nc * 10 > fine.n() * 9 {
                // Too little coarsening (scattered points); solve this level directly.
                break;
            }
            let (member_ptr, members) = members_of(&aggregate, nc);
            let coarse = galerkin(fine, &member_ptr, &members, &aggregate);
            points = (0..nc)
                .into_par_iter()
                .map(|c| {
                    let m = &members[member_ptr[c]..member_ptr[c + 1]];
                    m.iter().map(|&i| points[i as usize]).sum::<Vector<D>>() / m.len() as f64
                })
                .collect();
            levels.push(Level {
                aggregate,
                member_ptr,
                members,
                coarse,
            });
            size *= 2.0;
        }
        let coarsest = levels.last().map_or(a, |l| &l.coarse);
        let factor = dense_factor(coarsest);
        let singular = (0..coarsest.n()).all(|r| {
            let sum: f64 = coarsest.val[coarsest.row_ptr[r]..coarsest.row_ptr[r + 1]]
                .iter()
                .sum::<f64>()
                + coarsest.diag[r];
            sum.abs() <= 1e-9 * coarsest.diag[r].abs()
        });
        let work_b = levels.iter().map(|l| vec![0.0; l.coarse.n()]).collect();
        let work_x = levels.iter().map(|l| vec![0.0; l.coarse.n()]).collect();
        // The smoothed levels: the fine matrix and every coarse one but the (dense) coarsest.
        let smoothed = || {
            std::iter::once(a)
                .chain(levels.iter().map(|l| &l.coarse))
                .take(levels.len())
        };
        let scaled_inv_diag: Vec<Vec<f64>> = smoothed()
            .map(|m| m.diag.iter().map(|d| JACOBI_DAMPING / d).collect())
            .collect();
        let work_y = scaled_inv_diag.iter().map(|d| vec![0.0; d.len()]).collect();
        let vals32: Vec<Vec<f32>> = smoothed()
            .map(|m| m.val.par_iter().map(|&v| v as f32).collect())
            .collect();
        Self {
            levels,
            factor,
            singular,
            work_b,
            work_x,
            scaled_inv_diag,
            work_y,
            vals32,
        }
    }

    /// Takes the fine level's diagonal and single-precision values from `a`, a matrix on the
    /// same rows as the one this hierarchy was built from (see
    /// [`crate::projection::MultigridCache`]); the coarse levels stay as they are.
    pub fn refresh_fine(&mut self, a: &Csr) {
        if self.levels.is_empty() {
            // The dense factor is of the fine matrix itself; a stale one still preconditions.
            return;
        }
        self.scaled_inv_diag[0]
            .par_iter_mut()
            .zip(&a.diag)
            .for_each(|(s, d)| *s = JACOBI_DAMPING / d);
        self.vals32[0].resize(a.val.len(), 0.0);
        self.vals32[0]
            .par_iter_mut()
            .zip(&a.val)
            .for_each(|(s, &v)| *s = v as f32);
    }

    /// Number of levels, the fine and the coarsest (dense) one included.
    pub fn depth(&self) -> usize {
        self.levels.len() + 1
    }

    /// `z = M^-1 r`, one V-cycle from zero on the fine matrix `a` (the one given to
    /// [`Multigrid::build`]); returns `r . z`.
    ///
    /// Each level costs two passes over its matrix. Going down, the pre-smoothed iterate
    /// `y = omega D^-1 b` is never stored: the residual `b - A y` is formed from `b` on the fly
    /// and summed into the coarse right-hand side. Going up, the corrected iterate
    /// `y + c P e` is likewise formed on the fly inside the post-smoothing sweep.
    pub fn apply(&mut self, a: &Csr, r: &[f64], z: &mut [f64]) -> f64 {
        let depth = self.levels.len();
        if depth == 0 {
            let x = self.factor.solve(&nalgebra::DVector::from_column_slice(r));
            z.copy_from_slice(x.as_slice());
            return dot(r, z);
        }
        for k in 0..depth {
            let (done, rest) = self.work_b.split_at_mut(k);
            let b: &[f64] = if k == 0 { r } else { &done[k - 1] };
            let m = if k == 0 {
                a
            } else {
                &self.levels[k - 1].coarse
            };
            let lev = &self.levels[k];
            let v32 = &self.vals32[k];
            let y = &mut self.work_y[k];
            y.par_iter_mut()
                .zip(b)
                .zip(&self.scaled_inv_diag[k])
                .for_each(|((y, b), d)| *y = b * d);
            let y = &*y;
            rest[0]
                .par_chunks_mut(BLOCK)
                .enumerate()
                .for_each(|(blk, bc)| {
                    for (o, out) in bc.iter_mut().enumerate() {
                        let c = blk * BLOCK + o;
                        let mut sum = 0.0;
                        for &i in &lev.members[lev.member_ptr[c]..lev.member_ptr[c + 1]] {
                            let i = i as usize;
                            sum += b[i] - m.row_product(v32, i, y);
                        }
                        *out = sum;
                    }
                });
        }
        if self.singular {
            remove_mean(&mut self.work_b[depth - 1]);
        }
        let coarsest = self.factor.solve(&nalgebra::DVector::from_column_slice(
            &self.work_b[depth - 1],
        ));
        self.work_x[depth - 1].copy_from_slice(coarsest.as_slice());
        if self.singular {
            remove_mean(&mut self.work_x[depth - 1]);
        }
        let mut rz = 0.0;
        for k in (0..depth).rev() {
            let (below, from_k) = self.work_x.split_at_mut(k);
            let e: &[f64] = &from_k[0];
            let b: &[f64] = if k == 0 { r } else { &self.work_b[k - 1] };
            let m = if k == 0 {
                a
            } else {
                &self.levels[k - 1].coarse
            };
            let agg = &self.levels[k].aggregate;
            let dinv = &self.scaled_inv_diag[k];
            let v32 = &self.vals32[k];
            let y = &mut self.work_y[k];
            y.par_iter_mut()
                .zip(agg)
                .for_each(|(y, &c)| *y += OVER_CORRECTION * e[c as usize]);
            let y = &*y;
            let out: &mut [f64] = if k == 0 { &mut *z } else { &mut below[k - 1] };
            let dot_rz = ordered_sum(out.par_chunks_mut(BLOCK).enumerate().map(|(blk, xs)| {
                let mut s = 0.0;
                for (o, x) in xs.iter_mut().enumerate() {
                    let i = blk * BLOCK + o;
                    *x = y[i] + dinv[i] * (b[i] - m.row_product(v32, i, y));
                    s += *x * b[i];
                }
                s
            }));
            if k == 0 {
                rz = dot_rz;
            }
        }
        rz
    }
}

/// Subtracts the mean of `x` from every entry.
pub(crate) fn remove_mean(x: &mut [f64]) {
    let m = x.iter().sum::<f64>() / x.len().max(1) as f64;
    x.iter_mut().for_each(|v| *v -= m);
}

/// `a . b`, summed in a fixed order (see [`ordered_sum`]).
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    ordered_sum(
        a.par_chunks(BLOCK)
            .zip(b.par_chunks(BLOCK))
            .map(|(x, y)| x.iter().zip(y).map(|(x, y)| x * y).sum::<f64>()),
    )
}

/// The sum of per-block partial sums, added in block order. Rayon's own `sum` adds the partials
/// in an order that depends on which thread stole which half, so with it the last bits of every
/// CG scalar change from run to run, and a run is not reproducible: on a drop that is sensitive
/// to round-off (the oscillation test at R/dx 10) the measured period comes out 1.4% or 8.0%.
pub(crate) fn ordered_sum<I>(partials: I) -> f64
where
    I: IndexedParallelIterator<Item = f64>,
{
    partials.collect::<Vec<f64>>().iter().sum()
}

/// Dense Cholesky of the coarsest matrix. A fully periodic system is singular (constants); a
/// shift of `1e-10` of the largest diagonal makes it definite without changing the cycle on the
/// mean-free residuals CG gives it.
fn dense_factor(a: &Csr) -> nalgebra::Cholesky<f64, nalgebra::Dyn> {
    let n = a.n();
    let mut m = nalgebra::DMatrix::<f64>::zeros(n, n);
    for r in 0..n {
        m[(r, r)] = a.diag[r];
        for e in a.row_ptr[r]..a.row_ptr[r + 1] {
            m[(r, a.col[e] as usize)] = a.val[e];
        }
    }
    let top = a
        .diag
        .iter()
        .fold(0.0f64, |t, d| t.max(d.abs()))
        .max(1e-300);
    let mut shift = 0.0;
    loop {
        let mut s = m.clone();
        for r in 0..n {
            s[(r, r)] += shift;
        }
        if let Some(f) = s.cholesky() {
            return f;
        }
        shift = if shift == 0.0 {
            1e-10 * top
        } else {
            shift * 100.0
        };
    }
}
