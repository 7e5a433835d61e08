//! Particle shifting (Lind, Xu, Stansby & Rogers 2012): a small move down the gradient of the
//! particle concentration, which keeps long projection runs from clustering particles along
//! streamlines. Particles near a free surface move only tangentially, so the surface is not
//! smeared.

use crate::Vector;
use crate::kernel::Kernel;
use crate::neighbors::NeighborList;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Shifting parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShiftingParams {
    /// `A` in `D = A h |v| dt` (Lind et al. use 1 to 6).
    #[serde(default = "default_coefficient")]
    pub coefficient: f64,
    /// Largest shift per step, in units of the particle spacing.
    #[serde(default = "default_max_shift")]
    pub max_shift: f64,
}

fn default_coefficient() -> f64 {
    2.0
}
fn default_max_shift() -> f64 {
    0.1
}

impl Default for ShiftingParams {
    fn default() -> Self {
        Self {
            coefficient: default_coefficient(),
            max_shift: default_max_shift(),
        }
    }
}

/// Shift vectors `dr_i = -A h |v_i| dt grad C_i` with Lind's anti-clumping term
/// `(1 + 0.2 (W_ij / W(dx))^4)`; on free-surface particles and every particle within the kernel
/// support of one, the normal part (along `grad C`) is removed.
///
/// Why the whole support, not the free-surface row alone: below the surface `grad C` points at
/// the void, so the second and third rows were shifted outward, into the surface, at a rate that
/// follows `|v|`. On an oscillating drop that lengthened the period and damped it: released from
/// the mode-2 shape (eps = 0.03, R/dx = 20, sigma = 0.2, mu = 0.02), the half period between the
/// first two zero crossings of the deformation was 6.7% long with the surface row alone, 0.4%
/// long without shifting, 0.3% short with the whole support; at sigma = 0.0125 / 0.05 it is 0.4 /
/// 0.6% long.
#[allow(clippy::too_many_arguments)]
pub fn shift_vectors<const D: usize>(
    nl: &NeighborList<D>,
    kernel: &impl Kernel,
    vel: &[Vector<D>],
    free_surface: &[bool],
    volume: f64,
    spacing: f64,
    dt: f64,
    params: &ShiftingParams,
) -> Vec<Vector<D>> {
    let w_dx = kernel.w(spacing);
    let h = kernel.h();
    let cap = params.max_shift * spacing;
    (0..nl.len())
        .into_par_iter()
        .map(|i| {
            let mut g = Vector::<D>::zeros();
            for p in nl.of(i) {
                let ratio = kernel.w(p.r()) / w_dx;
                g += p.grad_w() * (1.0 + 0.2 * ratio * ratio * ratio * ratio);
            }
            g *= volume;
            let mut dr = g * (-params.coefficient * h * vel[i].norm() * dt);
            let near_surface = free_surface[i] || nl.of(i).iter().any(|p| free_surface[p.j()]);
            if near_surface {
                let gn = g.norm();
                if gn > 0.0 {
                    let n = g / gn;
                    dr -= n * n.dot(&dr);
                }
            }
            let len = dr.norm();
            if len > cap {
                dr *= cap / len;
            }
            dr
        })
        .collect()
}
