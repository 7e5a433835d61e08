//! SPH colour function `C_sph` of a single phase in vacuum (paper Section IV-A).

use crate::Vector;
use crate::kernel::{AnyKernel, Kernel};
use crate::neighbors::{CellGrid, NeighborList};
use rayon::prelude::*;
use std::sync::Arc;

/// The colour level that defines the interface, `C_I` (paper Section IV: the mean of the two colours).
pub const C_INTERFACE: f64 = 0.5;

/// Cells of the sampler's search grid per kernel support. Sampling is the hot path of the data
/// points' placement: with cells of a third of the support a search in 3D examines about 13
/// support-cubes' worth of particles for the 4.2 of the ball, against 27 with cells of the
/// support (the placement about a fifth faster). 2D keeps cells of the support: there the gain
/// is smaller (5.4 against 9 for the disc's 3.1), and another cell order sums the colour in
/// another order, which moves its validated numbers at the rounding level.
fn sampler_cells(dimension: usize) -> f64 {
    if dimension >= 3 { 3.0 } else { 1.0 }
}

/// Samples `C_sph(x) = sum_j C_j V_n W(|x - x_j|)` (the paper's colour interpolation, Section IV-A)
/// with all `C_j = 1` and the nominal volume `V_n = dx^D`.
///
/// The nominal rather than the actual volume is used so that the colour does not rise spuriously
/// where particles near the free surface have a low summation density.
pub struct ColorSampler<'a, const D: usize> {
    positions: &'a [Vector<D>],
    grid: Arc<CellGrid<D>>,
    kernel: AnyKernel,
    volume: f64,
    /// Only the particles with this cluster label colour the field.
    only: Option<(&'a [u32], u32)>,
}

impl<'a, const D: usize> ColorSampler<'a, D> {
    /// Sampler over `positions` with nominal spacing `spacing` (so `V_n = spacing^D`).
    pub fn new(positions: &'a [Vector<D>], kernel: AnyKernel, spacing: f64) -> Self {
        let grid = Arc::new(CellGrid::new(
            positions,
            kernel.support() / sampler_cells(D),
        ));
        Self {
            positions,
            grid,
            kernel,
            volume: spacing.powi(D as i32),
            only: None,
        }
    }

    /// The colour of the particles labelled `label` in `labels` alone (one per position), with
    /// the same search grid.
    pub fn of_cluster(&self, labels: &'a [u32], label: u32) -> Self {
        Self {
            positions: self.positions,
            grid: Arc::clone(&self.grid),
            kernel: self.kernel,
            volume: self.volume,
            only: Some((labels, label)),
        }
    }

    /// The kernel used for sampling.
    pub fn kernel(&self) -> &AnyKernel {
        &self.kernel
    }

    /// Calls `f(x - x_j, |x - x_j|)` for every particle `j` that colours the field within the
    /// kernel's support of `x`. Two loops rather than a label test per neighbour: the
    /// unrestricted one is the hot path.
    #[inline]
    fn for_each_colouring(&self, x: &Vector<D>, mut f: impl FnMut(Vector<D>, f64)) {
        let support = self.kernel.support();
        match self.only {
            None => self
                .grid
                .for_each_within(self.positions, x, support, |_, d, r| f(d, r)),
            Some((labels, label)) => {
                self.grid
                    .for_each_within(self.positions, x, support, |j, d, r| {
                        if labels[j] == label {
                            f(d, r)
                        }
                    })
            }
        }
    }

    /// `C_sph(x)`.
    pub fn value(&self, x: &Vector<D>) -> f64 {
        let mut c = 0.0;
        self.for_each_colouring(x, |_, r| c += self.kernel.w(r));
        c * self.volume
    }

    /// `C_sph(x)` and its gradient `sum_j V_n grad W(x - x_j)`.
    pub fn value_and_gradient(&self, x: &Vector<D>) -> (f64, Vector<D>) {
        let mut c = 0.0;
        let mut g = Vector::<D>::zeros();
        self.for_each_colouring(x, |d, r| {
            let (w, dw_over_r) = self.kernel.w_and_dw_over_r(r);
            c += w;
            g += d * dw_over_r;
        });
        (c * self.volume, g * self.volume)
    }

    /// Newton projection of `x` onto the level set `C_sph = level` along the colour gradient.
    ///
    /// The iteration stops after a step below `1e-10 h`, not earlier: stopping after one below
    /// `1e-5 h` (where the next step would be about `1e-10 h`) saves a fifth of the 2D
    /// placement's samples, but on a lattice it moves seeds that lie exactly the data points'
    /// spacing apart across the thinning's bound, and the square droplet at 18 x 18 particles
    /// (`validate square --quick`) ends at 0.3271 of its peak kinetic energy instead of 0.3285.
    ///
    /// Returns `None` when the gradient vanishes or the iteration does not settle within
    /// `max_step` of the start, so that seeds far from the interface are dropped rather than
    /// dragged onto a spurious level set.
    pub fn project(&self, x: &Vector<D>, level: f64, max_step: f64) -> Option<Vector<D>> {
        self.project_from(x, None, level, max_step).map(|(y, _)| y)
    }

    /// [`Self::project`] with `C_sph` and its gradient at `x` given (`known`, e.g. a particle's
    /// own colour from the neighbour list) instead of sampled, and the gradient of the last
    /// Newton step returned beside the projected point (within a step's length of it).
    pub fn project_from(
        &self,
        x: &Vector<D>,
        known: Option<(f64, Vector<D>)>,
        level: f64,
        max_step: f64,
    ) -> Option<(Vector<D>, Vector<D>)> {
        let h = self.kernel.h();
        let mut y = *x;
        let mut known = known;
        let mut last = Vector::<D>::zeros();
        for _ in 0..20 {
            let (c, g) = known.take().unwrap_or_else(|| self.value_and_gradient(&y));
            last = g;
            let g2 = g.norm_squared();
            if g2 * h * h < 1e-8 {
                return None;
            }
            let step = g * ((level - c) / g2);
            // Limit the step to a fraction of h: C_sph is only locally linear.
            let s = step.norm();
            y += if s > 0.5 * h {
                step * (0.5 * h / s)
            } else {
                step
            };
            if (y - x).norm() > max_step {
                return None;
            }
            if s < 1e-10 * h {
                return Some((y, last));
            }
        }
        let c = self.value(&y);
        ((c - level).abs() < 1e-6).then_some((y, last))
    }
}

/// `C_sph` and its gradient at every particle, from a neighbour list built with `kernel`: the
/// sums of [`ColorSampler::value_and_gradient`] over the pairs the time step has already found,
/// instead of a cell search per particle (a fifth of the reconstruction's time at 40k particles).
/// The list leaves out the self pair, whose `W(0)` is part of the colour.
pub fn colour_at_particles<const D: usize>(
    nl: &NeighborList<D>,
    kernel: &AnyKernel,
    spacing: f64,
) -> (Vec<f64>, Vec<Vector<D>>) {
    colour_of_clusters(nl, kernel, spacing, None)
}

/// [`colour_at_particles`] with each particle coloured by the particles of its own cluster
/// alone when `labels` (one per particle) are given.
pub fn colour_of_clusters<const D: usize>(
    nl: &NeighborList<D>,
    kernel: &AnyKernel,
    spacing: f64,
    labels: Option<&[u32]>,
) -> (Vec<f64>, Vec<Vector<D>>) {
    let volume = spacing.powi(D as i32);
    (0..nl.len())
        .into_par_iter()
        .map(|i| {
            let mut c = kernel.w(0.0);
            let mut g = Vector::<D>::zeros();
            for p in nl.of(i) {
                if labels.is_none_or(|l| l[p.j()] == l[i]) {
                    c += kernel.w(p.r());
                    g += p.grad_w();
                }
            }
            (c * volume, g * volume)
        })
        .unzip()
}
