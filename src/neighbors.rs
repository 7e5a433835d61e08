//! Neighbour search: a uniform cell grid (cell size = kernel support), optionally periodic, and
//! per-step neighbour lists in compressed-row form with the kernel evaluated once per pair.

use crate::Vector;
use crate::kernel::Kernel;
use rayon::prelude::*;

/// The region particles live in.
#[derive(Clone, Debug, PartialEq)]
pub enum Domain<const D: usize> {
    /// Unbounded space; the grid covers the particles' bounding box.
    Free,
    /// A box `[min, max)` wrapped in every direction.
    Periodic { min: Vector<D>, max: Vector<D> },
}

impl<const D: usize> Domain<D> {
    /// The minimum-image form of a separation `d = x_i - x_j` of two points inside the box.
    #[inline]
    pub fn wrap_delta(&self, mut d: Vector<D>) -> Vector<D> {
        if let Domain::Periodic { min, max } = self {
            // Both points lie in the box, so one shift by the box length is enough (and much
            // cheaper than `round`, which this hot path would otherwise call for every pair).
            for a in 0..D {
                let l = max[a] - min[a];
                if d[a] > 0.5 * l {
                    d[a] -= l;
                } else if d[a] < -0.5 * l {
                    d[a] += l;
                }
            }
        }
        d
    }

    /// A position mapped back into the box.
    #[inline]
    pub fn wrap_position(&self, mut x: Vector<D>) -> Vector<D> {
        if let Domain::Periodic { min, max } = self {
            for a in 0..D {
                let l = max[a] - min[a];
                x[a] = min[a] + (x[a] - min[a]).rem_euclid(l);
                if x[a] >= max[a] {
                    x[a] = min[a];
                }
            }
        }
        x
    }
}

/// A uniform grid of cells holding particle indices, sorted by cell.
#[derive(Clone, Debug)]
pub struct CellGrid<const D: usize> {
    origin: Vector<D>,
    cell_size: f64,
    dims: [usize; D],
    /// `cell_start[c]..cell_start[c+1]` indexes `order` for the particles in cell `c`.
    cell_start: Vec<u32>,
    order: Vec<u32>,
    periodic: Option<Domain<D>>,
}

impl<const D: usize> CellGrid<D> {
    /// Grid over `positions` in free space with the given cell size.
    pub fn new(positions: &[Vector<D>], cell_size: f64) -> Self {
        Self::with_domain(positions, cell_size, &Domain::Free)
    }

    /// Grid over `positions` in `domain`. In a periodic box the cells tile the box exactly
    /// (at least `cell_size` wide, at least three per direction).
    pub fn with_domain(positions: &[Vector<D>], cell_size: f64, domain: &Domain<D>) -> Self {
        assert!(cell_size > 0.0, "cell size must be positive");
        let (origin, dims, cell, periodic) = match domain {
            Domain::Free => {
                let mut lo = Vector::<D>::repeat(f64::INFINITY);
                let mut hi = Vector::<D>::repeat(f64::NEG_INFINITY);
                for x in positions {
                    lo = lo.inf(x);
                    hi = hi.sup(x);
                }
                if positions.is_empty() {
                    lo = Vector::<D>::zeros();
                    hi = lo;
                }
                let mut dims = [1usize; D];
                for a in 0..D {
                    dims[a] = (((hi[a] - lo[a]) / cell_size).floor() as usize + 1).max(1);
                }
                (lo, dims, cell_size, None)
            }
            Domain::Periodic { min, max } => {
                let mut dims = [1usize; D];
                let mut cell = f64::INFINITY;
                for a in 0..D {
                    let l = max[a] - min[a];
                    dims[a] = ((l / cell_size).floor() as usize).max(1);
                    cell = cell.min(l / dims[a] as f64);
                }
                (*min, dims, cell, Some(domain.clone()))
            }
        };
        let mut grid = Self {
            origin,
            cell_size: cell,
            dims,
            cell_start: Vec::new(),
            order: Vec::new(),
            periodic,
        };
        let n_cells: usize = dims.iter().product();
        let cells: Vec<u32> = positions.iter().map(|x| grid.cell_of(x) as u32).collect();
        let mut count = vec![0u32; n_cells + 1];
        for &c in &cells {
            count[c as usize + 1] += 1;
        }
        for c in 0..n_cells {
            count[c + 1] += count[c];
        }
        let mut fill = count.clone();
        let mut order = vec![0u32; positions.len()];
        for (i, &c) in cells.iter().enumerate() {
            order[fill[c as usize] as usize] = i as u32;
            fill[c as usize] += 1;
        }
        grid.cell_start = count;
        grid.order = order;
        grid
    }

    /// Cells per direction.
    pub(crate) fn dims(&self) -> [usize; D] {
        self.dims
    }

    /// Whether the grid wraps (a periodic box).
    pub(crate) fn is_periodic(&self) -> bool {
        self.periodic.is_some()
    }

    /// Whether the cell of linear index `cell` holds a particle.
    pub(crate) fn occupied(&self, cell: usize) -> bool {
        self.cell_start[cell + 1] > self.cell_start[cell]
    }

    /// The cell coordinates of `x` (wrapped in a periodic box, clamped to the grid otherwise).
    #[inline]
    pub(crate) fn cell_coords(&self, x: &Vector<D>) -> [usize; D] {
        let mut c = [0usize; D];
        for a in 0..D {
            let k = ((x[a] - self.origin[a]) / self.cell_size).floor();
            c[a] = if self.periodic.is_some() {
                (k as i64).rem_euclid(self.dims[a] as i64) as usize
            } else {
                (k.max(0.0) as usize).min(self.dims[a] - 1)
            };
        }
        c
    }

    /// The linear index of cell coordinates `c` (the first axis fastest).
    #[inline]
    pub(crate) fn linear(&self, c: &[usize; D]) -> usize {
        let mut idx = 0;
        for a in (0..D).rev() {
            idx = idx * self.dims[a] + c[a];
        }
        idx
    }

    #[inline]
    fn cell_of(&self, x: &Vector<D>) -> usize {
        self.linear(&self.cell_coords(x))
    }

    /// Particle indices in cell order: a permutation that puts neighbours close in memory.
    pub fn cell_order(&self) -> &[u32] {
        &self.order
    }

    /// Calls `f(j, x - x_j, |x - x_j|)` for every particle `j` with `|x - x_j| < radius`
    /// (`radius` must not exceed the cell size). Separations are minimum-image in a periodic box.
    pub fn for_each_near(
        &self,
        positions: &[Vector<D>],
        x: &Vector<D>,
        radius: f64,
        mut f: impl FnMut(usize, Vector<D>, f64),
    ) {
        debug_assert!(radius <= self.cell_size * (1.0 + 1e-12));
        let r2 = radius * radius;
        self.for_each_cell_near(x, |cell| self.scan(positions, x, r2, cell, &mut f));
    }

    /// Calls `f(j, x - x_j, |x - x_j|)` for the particles `j` of `cell` closer than `sqrt(r2)`.
    #[inline]
    fn scan(
        &self,
        positions: &[Vector<D>],
        x: &Vector<D>,
        r2: f64,
        cell: &[u32],
        f: &mut impl FnMut(usize, Vector<D>, f64),
    ) {
        for &j in cell {
            let j = j as usize;
            let d = self.separation(x, &positions[j]);
            let d2 = d.norm_squared();
            if d2 < r2 {
                f(j, d, d2.sqrt());
            }
        }
    }

    /// Calls `f(j, x - x_j, |x - x_j|)` for every particle `j` with `|x - x_j| < radius`, for a
    /// radius of any size against the cells: the cells that the box `x +- radius` meets are
    /// visited, a run of cells along the first axis at a time (their particles are contiguous
    /// in the cell order). With cells a fraction of the radius the search examines fewer
    /// particles outside the ball than [`Self::for_each_near`]'s `3^D` cells of the radius'
    /// size. A periodic grid needs `radius` at most the cell size and searches as
    /// [`Self::for_each_near`] does.
    pub fn for_each_within(
        &self,
        positions: &[Vector<D>],
        x: &Vector<D>,
        radius: f64,
        mut f: impl FnMut(usize, Vector<D>, f64),
    ) {
        if self.periodic.is_some() {
            return self.for_each_near(positions, x, radius, f);
        }
        let mut lo = [0usize; D];
        let mut hi = [0usize; D];
        for a in 0..D {
            let l = ((x[a] - radius - self.origin[a]) / self.cell_size).floor();
            let h = ((x[a] + radius - self.origin[a]) / self.cell_size).floor();
            let last = (self.dims[a] - 1) as f64;
            if h < 0.0 || l > last || l.is_nan() || h.is_nan() {
                return;
            }
            lo[a] = l.max(0.0) as usize;
            hi[a] = h.min(last) as usize;
        }
        let r2 = radius * radius;
        let mut c = lo;
        loop {
            let (first, end) = {
                c[0] = lo[0];
                let a = self.linear(&c);
                c[0] = hi[0];
                let b = self.linear(&c);
                (self.cell_start[a] as usize, self.cell_start[b + 1] as usize)
            };
            self.scan(positions, x, r2, &self.order[first..end], &mut f);
            // The next run: advance the axes above the first like an odometer.
            let mut a = 1;
            while a < D {
                if c[a] < hi[a] {
                    c[a] += 1;
                    break;
                }
                c[a] = lo[a];
                a += 1;
            }
            if a == D {
                return;
            }
        }
    }

    /// Whether some particle lies within `radius` of `x` (`radius` at most the cell size); the
    /// search stops at the first one found.
    pub fn any_near(&self, positions: &[Vector<D>], x: &Vector<D>, radius: f64) -> bool {
        debug_assert!(radius <= self.cell_size * (1.0 + 1e-12));
        let r2 = radius * radius;
        let mut found = false;
        self.for_each_cell_near(x, |cell| {
            if !found {
                found = cell
                    .iter()
                    .any(|&j| self.separation(x, &positions[j as usize]).norm_squared() < r2);
            }
        });
        found
    }

    /// `x - y`, minimum-image in a periodic box.
    #[inline]
    fn separation(&self, x: &Vector<D>, y: &Vector<D>) -> Vector<D> {
        match &self.periodic {
            Some(dom) => dom.wrap_delta(x - y),
            None => x - y,
        }
    }

    /// Calls `f(indices)` once for each distinct cell of the `3^D` around the cell of `x`.
    #[inline]
    fn for_each_cell_near(&self, x: &Vector<D>, mut f: impl FnMut(&[u32])) {
        let center = self.cell_coords(x);
        // Offsets -1..=1 per axis; in a periodic grid with fewer than 3 cells an axis would visit a
        // cell twice, so duplicates are skipped by visiting distinct cells only.
        let mut visited: [usize; 27] = [usize::MAX; 27];
        let mut n_visited = 0;
        let n_offsets = 3usize.pow(D as u32);
        for o in 0..n_offsets {
            let mut c = [0usize; D];
            let mut rem = o;
            let mut inside = true;
            for a in 0..D {
                let off = (rem % 3) as i64 - 1;
                rem /= 3;
                let k = center[a] as i64 + off;
                let dim = self.dims[a] as i64;
                if self.periodic.is_some() {
                    c[a] = k.rem_euclid(dim) as usize;
                } else if k < 0 || k >= dim {
                    inside = false;
                    break;
                } else {
                    c[a] = k as usize;
                }
            }
            if !inside {
                continue;
            }
            let lin = self.linear(&c);
            if visited[..n_visited].contains(&lin) {
                continue;
            }
            visited[n_visited] = lin;
            n_visited += 1;
            let (s, e) = (
                self.cell_start[lin] as usize,
                self.cell_start[lin + 1] as usize,
            );
            f(&self.order[s..e]);
        }
    }
}

/// One neighbour `j` of particle `i`, with the kernel derivative evaluated for the pair.
///
/// 16 bytes in 2D: every SPH loop of a step streams the whole list, and those loops are
/// memory-bound (about 8 GB/s on the 2-core machine), so the pair is stored in single precision
/// and `|rij|` and `grad W` are derived on use (the same fields in double precision take 32
/// bytes a pair, and 56 with `|rij|` and `grad W` stored as well).
/// Single precision costs nothing the method can see: its relative error, 6e-8, is four orders
/// below the discretisation error of any SPH sum, and the exact antisymmetry of `grad W` that
/// momentum conservation rests on survives it (`x_j - x_i` is exactly `-(x_i - x_j)`, and both
/// directions round the same `r`). Every accessor returns double precision, so the sums are
/// carried in double.
#[derive(Clone, Copy, Debug)]
pub struct Pair<const D: usize> {
    rij: nalgebra::SVector<f32, D>,
    dw_over_r: f32,
    j: u32,
}

impl<const D: usize> Default for Pair<D> {
    fn default() -> Self {
        Self {
            rij: nalgebra::SVector::<f32, D>::zeros(),
            dw_over_r: 0.0,
            j: 0,
        }
    }
}

impl<const D: usize> Pair<D> {
    /// The pair with neighbour `j` at separation `rij = x_i - x_j` and `W'(r) / r`.
    #[inline]
    pub(crate) fn new(rij: Vector<D>, dw_over_r: f64, j: usize) -> Self {
        Self {
            rij: rij.cast::<f32>(),
            dw_over_r: dw_over_r as f32,
            j: j as u32,
        }
    }

    /// Index of the neighbour.
    #[inline]
    pub fn j(&self) -> usize {
        self.j as usize
    }
    /// `x_i - x_j` (minimum image).
    #[inline]
    pub fn rij(&self) -> Vector<D> {
        self.rij.cast::<f64>()
    }
    /// `W'(r) / r`, so that `grad_i W = rij W'(r) / r` (zero at `r = 0`).
    #[inline]
    pub fn dw_over_r(&self) -> f64 {
        self.dw_over_r as f64
    }
    /// `|x_i - x_j|`.
    #[inline]
    pub fn r(&self) -> f64 {
        self.r2().sqrt()
    }
    /// `|x_i - x_j|^2`.
    #[inline]
    pub fn r2(&self) -> f64 {
        self.rij().norm_squared()
    }
    /// `grad_i W(|x_i - x_j|)`, exactly antisymmetric in `i, j`.
    #[inline]
    pub fn grad_w(&self) -> Vector<D> {
        self.rij() * self.dw_over_r()
    }
    /// `rij . grad_i W = r W'(r)`.
    #[inline]
    pub fn rij_dot_grad_w(&self) -> f64 {
        self.r2() * self.dw_over_r()
    }
}

/// Particles per chunk of a [`NeighborList`]: each chunk is built by one task into one buffer,
/// which keeps allocation to a few large blocks (a buffer per particle cost more than the search).
const CHUNK: usize = 256;

/// The pairs of a run of `CHUNK` consecutive particles, and their Verlet candidates.
#[derive(Clone, Debug, Default)]
struct Chunk<const D: usize> {
    offsets: Vec<u32>,
    pairs: Vec<Pair<D>>,
    candidate_offsets: Vec<u32>,
    candidates: Vec<u32>,
}

/// Verlet skin, in units of the kernel support: candidates are the particles within
/// `(1 + SKIN) support`, valid until some particle has moved `SKIN support / 2` from where it was
/// when they were found.
const SKIN: f64 = 0.1;

/// Neighbour lists of all particles (self excluded), in compressed-row form per chunk of
/// consecutive particles.
///
/// A rebuild filters a Verlet list of candidates (Verlet 1967) instead of searching the cell
/// grid: the grid visits `3^D` cells, about three candidates per neighbour in 2D, and its search
/// cost as much as the rest of the rebuild; the candidates are 1.2 per neighbour. They are found
/// again by the grid once a particle has moved half the skin, so at the viscous or capillary
/// step limits (a few hundredths of a spacing per step) one search serves many steps, and at the
/// CFL limit (a quarter of `h` per step for the fastest particle) nearly every step searches.
/// The pairs are the same either way: every pair closer than the support at the new positions
/// was closer than support plus skin at the reference positions.
#[derive(Clone, Debug, Default)]
pub struct NeighborList<const D: usize> {
    n: usize,
    chunks: Vec<Chunk<D>>,
    /// Positions when the candidates were found (empty: none yet), the support they were found
    /// for, and the domain.
    reference: Vec<Vector<D>>,
    reference_support: f64,
    reference_domain: Option<Domain<D>>,
    searches: usize,
}

impl<const D: usize> NeighborList<D> {
    /// All pairs closer than the kernel support, with `W` and `grad W` evaluated.
    pub fn build(positions: &[Vector<D>], kernel: &impl Kernel, domain: &Domain<D>) -> Self {
        let mut nl = Self::default();
        nl.rebuild(positions, kernel, domain);
        nl
    }

    /// Cell-grid searches for candidates so far (the rest of the rebuilds reused them).
    pub fn searches(&self) -> usize {
        self.searches
    }

    /// Whether every particle is within half the skin of its reference position.
    fn candidates_valid(&self, positions: &[Vector<D>], support: f64, domain: &Domain<D>) -> bool {
        if self.reference.len() != positions.len()
            || self.reference_support != support
            || self.reference_domain.as_ref() != Some(domain)
        {
            return false;
        }
        let limit2 = (0.5 * SKIN * support).powi(2);
        positions
            .par_iter()
            .zip(&self.reference)
            .all(|(x, r)| domain.wrap_delta(x - r).norm_squared() < limit2)
    }

    /// Finds every particle's candidates, the particles within `(1 + SKIN) support`.
    fn search_candidates(&mut self, positions: &[Vector<D>], support: f64, domain: &Domain<D>) {
        let radius = (1.0 + SKIN) * support;
        let grid = CellGrid::with_domain(positions, radius, domain);
        self.chunks
            .par_iter_mut()
            .zip(positions.par_chunks(CHUNK))
            .enumerate()
            .for_each(|(c, (chunk, xs))| {
                chunk.candidate_offsets.clear();
                chunk.candidates.clear();
                chunk.candidate_offsets.push(0);
                for (k, xi) in xs.iter().enumerate() {
                    let i = c * CHUNK + k;
                    grid.for_each_near(positions, xi, radius, |j, _, _| {
                        if j != i {
                            chunk.candidates.push(j as u32);
                        }
                    });
                    chunk.candidate_offsets.push(chunk.candidates.len() as u32);
                }
            });
        self.reference.clear();
        self.reference.extend_from_slice(positions);
        self.reference_support = support;
        self.reference_domain = Some(domain.clone());
        self.searches += 1;
    }

    /// As [`NeighborList::build`], reusing this list's buffers (a list is megabytes at 40k
    /// particles; allocated afresh every step, its pages would be faulted in again each time) and,
    /// while they are valid, its Verlet candidates.
    pub fn rebuild(&mut self, positions: &[Vector<D>], kernel: &impl Kernel, domain: &Domain<D>) {
        let support = kernel.support();
        self.chunks
            .resize_with(positions.len().div_ceil(CHUNK), Chunk::default);
        if !self.candidates_valid(positions, support, domain) {
            self.search_candidates(positions, support, domain);
        }
        let r2 = support * support;
        self.chunks
            .par_iter_mut()
            .zip(positions.par_chunks(CHUNK))
            .for_each(|(chunk, xs)| {
                chunk.offsets.clear();
                chunk.pairs.clear();
                chunk.offsets.reserve(xs.len() + 1);
                chunk.pairs.reserve(chunk.candidates.len());
                chunk.offsets.push(0);
                for (k, xi) in xs.iter().enumerate() {
                    let (s, e) = (
                        chunk.candidate_offsets[k] as usize,
                        chunk.candidate_offsets[k + 1] as usize,
                    );
                    for &j in &chunk.candidates[s..e] {
                        let d = domain.wrap_delta(xi - positions[j as usize]);
                        let d2 = d.norm_squared();
                        if d2 < r2 {
                            chunk.pairs.push(Pair {
                                rij: d.cast::<f32>(),
                                dw_over_r: kernel.dw_over_r(d2.sqrt()) as f32,
                                j,
                            });
                        }
                    }
                    chunk.offsets.push(chunk.pairs.len() as u32);
                }
            });
        self.n = positions.len();
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.n
    }

    /// The support the list was built for (0 before the first build).
    pub fn support(&self) -> f64 {
        self.reference_support
    }

    /// True when the list holds no particle.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// The neighbours of particle `i`.
    #[inline]
    pub fn of(&self, i: usize) -> &[Pair<D>] {
        let c = &self.chunks[i / CHUNK];
        let k = i % CHUNK;
        &c.pairs[c.offsets[k] as usize..c.offsets[k + 1] as usize]
    }

    /// Total number of (directed) pairs.
    pub fn n_pairs(&self) -> usize {
        self.chunks.iter().map(|c| c.pairs.len()).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::QuinticSpline;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn brute<const D: usize>(
        x: &[Vector<D>],
        radius: f64,
        domain: &Domain<D>,
    ) -> Vec<Vec<(usize, f64)>> {
        (0..x.len())
            .map(|i| {
                let mut v: Vec<(usize, f64)> = (0..x.len())
                    .filter(|&j| j != i)
                    .map(|j| (j, domain.wrap_delta(x[i] - x[j]).norm()))
                    .filter(|&(_, r)| r < radius)
                    .collect();
                v.sort_by_key(|p| p.0);
                v
            })
            .collect()
    }

    fn check<const D: usize>(seed: u64, n: usize, domain: Domain<D>) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (lo, hi) = match &domain {
            Domain::Free => (Vector::<D>::repeat(-1.0), Vector::<D>::repeat(2.0)),
            Domain::Periodic { min, max } => (*min, *max),
        };
        let x: Vec<Vector<D>> = (0..n)
            .map(|_| Vector::<D>::from_fn(|a, _| rng.random_range(lo[a]..hi[a])))
            .collect();
        let kernel = QuinticSpline::new(0.12, D);
        let nl = NeighborList::build(&x, &kernel, &domain);
        let expect = brute(&x, kernel.support(), &domain);
        let mut total = 0;
        for i in 0..n {
            let mut got: Vec<(usize, f64)> = nl.of(i).iter().map(|p| (p.j(), p.r())).collect();
            got.sort_by_key(|p| p.0);
            assert_eq!(got.len(), expect[i].len(), "particle {i}: neighbour count");
            for (g, e) in got.iter().zip(&expect[i]) {
                assert_eq!(g.0, e.0);
                assert!((g.1 - e.1).abs() < 1e-7 * e.1);
            }
            for p in nl.of(i) {
                let d = domain.wrap_delta(x[i] - x[p.j()]);
                assert!((p.rij() - d).norm() < 1e-7 * d.norm());
            }
            total += got.len();
        }
        assert!(total > n, "the test set should have neighbours");
    }

    #[test]
    fn free_pairs_match_brute_force_2d_3d() {
        check::<2>(1, 800, Domain::Free);
        check::<3>(2, 1500, Domain::Free);
    }

    #[test]
    fn periodic_pairs_match_brute_force_2d_3d() {
        check::<2>(
            3,
            800,
            Domain::Periodic {
                min: Vector::<2>::new(-0.5, 0.0),
                max: Vector::<2>::new(0.7, 1.1),
            },
        );
        check::<3>(
            4,
            1500,
            Domain::Periodic {
                min: Vector::<3>::zeros(),
                max: Vector::<3>::new(1.0, 0.9, 1.2),
            },
        );
        // A box only a little wider than two supports per side exercises the small-grid path.
        check::<2>(
            5,
            100,
            Domain::Periodic {
                min: Vector::<2>::zeros(),
                max: Vector::<2>::new(0.75, 0.8),
            },
        );
    }

    /// Pairs of `nl` as sorted `(i, j, r)`.
    fn pairs_of<const D: usize>(nl: &NeighborList<D>) -> Vec<(usize, usize, f64)> {
        let mut v: Vec<(usize, usize, f64)> = (0..nl.len())
            .flat_map(|i| nl.of(i).iter().map(move |p| (i, p.j(), p.r())))
            .collect();
        v.sort_by_key(|a| (a.0, a.1));
        v
    }

    /// A rebuild from kept Verlet candidates gives exactly the pairs of a fresh search, while
    /// the particles move less than half the skin (one search), and searches again once one
    /// moves more; free and periodic.
    #[test]
    fn rebuilds_from_verlet_candidates_match_a_fresh_search() {
        for domain in [
            Domain::Free,
            Domain::Periodic {
                min: Vector::<2>::zeros(),
                max: Vector::<2>::repeat(3.0),
            },
        ] {
            let mut rng = ChaCha8Rng::seed_from_u64(7);
            let mut x: Vec<Vector<2>> = (0..2000)
                .map(|_| Vector::<2>::from_fn(|_, _| rng.random_range(0.0..3.0)))
                .collect();
            let kernel = QuinticSpline::new(0.05, 2);
            let step = 0.2 * SKIN * kernel.support();
            let mut nl = NeighborList::build(&x, &kernel, &domain);
            for k in 0..4 {
                for p in &mut x {
                    let dir = Vector::<2>::from_fn(|_, _| rng.random_range(-1.0..1.0));
                    *p = domain.wrap_position(*p + dir.normalize() * step);
                }
                nl.rebuild(&x, &kernel, &domain);
                assert_eq!(nl.searches(), if k < 2 { 1 } else { 2 + (k - 2) / 2 });
                let fresh = NeighborList::build(&x, &kernel, &domain);
                let (got, want) = (pairs_of(&nl), pairs_of(&fresh));
                assert_eq!(got.len(), want.len(), "move {k}: pair count");
                for (g, w) in got.iter().zip(&want) {
                    assert_eq!((g.0, g.1), (w.0, w.1));
                    assert!((g.2 - w.2).abs() <= 1e-12 * w.2);
                }
            }
        }
    }

    #[test]
    fn wrap_position_maps_into_box() {
        let d = Domain::Periodic {
            min: Vector::<2>::new(0.0, -1.0),
            max: Vector::<2>::new(1.0, 1.0),
        };
        let x = d.wrap_position(Vector::<2>::new(1.25, -3.5));
        assert!((x - Vector::<2>::new(0.25, 0.5)).norm() < 1e-12);
    }
}
