//! Particle shifting (Lind, Xu, Stansby & Rogers 2012): a small move down the gradient of the
//! particle concentration, which keeps long projection runs from clustering particles along
//! streamlines. Free-surface particles move only tangentially, so the surface is not smeared.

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
/// `(1 + 0.2 (W_ij / W(dx))^4)`; on free-surface particles the normal part (along `grad C`) is
/// removed, which, `dr` being along `grad C`, leaves them unshifted.
///
/// Known cost, measured on an oscillating drop: below the surface `grad C` points at the void, so
/// the second and third rows are shifted outward, into the surface, at a rate that follows `|v|`.
/// Released from the mode-2 shape (eps = 0.03, R/dx = 20, sigma = 0.2, mu = 0.02) the half period
/// is 6.7% long (without shifting 0.4%). Leaving every particle within the kernel support of the
/// surface unshifted brought it to -0.3% and the oscillation study's five R/dx = 20 periods to
/// +1.2-2.6%, but the paper's large-amplitude case (U0 = 0.6, R/dx = 20,
/// `cases/oscillating_droplet.toml`) then blew up at t = 12.8 ms; shifting those rows along the
/// RBF interface's tangent kept it stable but made the half period +2.2% and the R/dx = 10
/// small-amplitude period 5.1%. Not kept: the rows below the surface still need a shift that
/// keeps them regular without moving them along the normal.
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
            if free_surface[i] {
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
