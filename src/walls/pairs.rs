//! The fluid–wall pairs of a step: for every fluid particle the boundary particles within the
//! kernel support, and for every boundary particle its fluid neighbours (the transpose).

use super::Walls;
use crate::Vector;
use crate::kernel::Kernel;
use crate::neighbors::{Domain, Pair};
use rayon::prelude::*;

/// Fluid particles per parallel block of the search.
const BLOCK: usize = 512;

/// Fluid–wall pairs in compressed-row form, both ways. In a pair of [`WallPairs::of`] `j` is a
/// boundary particle and `rij = x_i - x_w`; in one of [`WallPairs::fluid_of`] `j` is a fluid
/// particle and `rij = x_w - x_f`, the same pair with its separation negated (exactly, so the
/// sums that rest on the antisymmetry of `grad W` keep it).
#[derive(Clone, Debug, Default)]
pub struct WallPairs<const D: usize> {
    offsets: Vec<u32>,
    pairs: Vec<Pair<D>>,
    wall_offsets: Vec<u32>,
    wall_pairs: Vec<Pair<D>>,
    /// Per-block buffers of the search.
    blocks: Vec<(Vec<u32>, Vec<Pair<D>>)>,
}

impl<const D: usize> WallPairs<D> {
    /// Finds the pairs of the fluid at `positions` with the boundary particles of `walls`.
    pub fn rebuild(
        &mut self,
        positions: &[Vector<D>],
        walls: &mut Walls<D>,
        kernel: &impl Kernel,
        domain: &Domain<D>,
    ) {
        let support = kernel.support();
        walls.ensure_grid(support, domain);
        let grid = walls.grid();
        let wall_pos = &walls.pos;
        let n = positions.len();
        self.blocks.resize_with(n.div_ceil(BLOCK), Default::default);
        self.blocks
            .par_iter_mut()
            .zip(positions.par_chunks(BLOCK))
            .for_each(|((lens, pairs), xs)| {
                lens.clear();
                pairs.clear();
                for x in xs {
                    let before = pairs.len();
                    grid.for_each_near(wall_pos, x, support, |w, d, r| {
                        pairs.push(Pair::new(d, kernel.dw_over_r(r), w));
                    });
                    lens.push((pairs.len() - before) as u32);
                }
            });
        self.offsets.clear();
        self.offsets.push(0);
        self.pairs.clear();
        for (lens, pairs) in &self.blocks {
            for &l in lens {
                let last = *self.offsets.last().expect("starts with 0");
                self.offsets.push(last + l);
            }
            self.pairs.extend_from_slice(pairs);
        }
        // The transpose, by counting: the fluid neighbours of each boundary particle in the
        // order of the fluid particles, so sums over them are reproducible.
        let m = walls.len();
        self.wall_offsets.clear();
        self.wall_offsets.resize(m + 1, 0);
        for p in &self.pairs {
            self.wall_offsets[p.j() + 1] += 1;
        }
        for w in 0..m {
            self.wall_offsets[w + 1] += self.wall_offsets[w];
        }
        let mut fill: Vec<u32> = self.wall_offsets[..m].to_vec();
        self.wall_pairs.clear();
        self.wall_pairs.resize(self.pairs.len(), Pair::default());
        for i in 0..n {
            let (s, e) = (self.offsets[i] as usize, self.offsets[i + 1] as usize);
            for p in &self.pairs[s..e] {
                let w = p.j();
                self.wall_pairs[fill[w] as usize] = Pair::new(-p.rij(), p.dw_over_r(), i);
                fill[w] += 1;
            }
        }
    }

    /// Number of fluid particles.
    pub fn len(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// True when there is no fluid particle.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Number of boundary particles.
    pub fn n_walls(&self) -> usize {
        self.wall_offsets.len().saturating_sub(1)
    }

    /// The boundary particles near fluid particle `i`.
    #[inline]
    pub fn of(&self, i: usize) -> &[Pair<D>] {
        &self.pairs[self.offsets[i] as usize..self.offsets[i + 1] as usize]
    }

    /// The fluid particles near boundary particle `w`.
    #[inline]
    pub fn fluid_of(&self, w: usize) -> &[Pair<D>] {
        &self.wall_pairs[self.wall_offsets[w] as usize..self.wall_offsets[w + 1] as usize]
    }

    /// Total number of fluid–wall pairs.
    pub fn n_pairs(&self) -> usize {
        self.pairs.len()
    }
}
