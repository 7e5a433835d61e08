//! Particle shifting (Lind, Xu, Stansby & Rogers 2012): a small move down the gradient of the
//! particle concentration, which keeps long projection runs from clustering particles along
//! streamlines. Free-surface particles are not shifted, and the rows within the kernel support
//! of the surface only weakly, so that the surface is neither smeared nor pressed outward.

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
    /// Factor on the shift within the kernel support of a free-surface particle (see
    /// [`shift_vectors`]).
    #[serde(default = "default_surface_factor")]
    pub surface_factor: f64,
    /// Largest shift per step, in units of the particle spacing.
    #[serde(default = "default_max_shift")]
    pub max_shift: f64,
    /// The speed in `D = A h |v| dt` is at least this fraction of the fastest particle's (see
    /// [`shift_vectors`]).
    #[serde(default = "default_speed_floor")]
    pub speed_floor: f64,
}

fn default_coefficient() -> f64 {
    2.0
}
fn default_surface_factor() -> f64 {
    0.0
}
fn default_max_shift() -> f64 {
    0.1
}
fn default_speed_floor() -> f64 {
    0.5
}

impl Default for ShiftingParams {
    fn default() -> Self {
        Self {
            coefficient: default_coefficient(),
            surface_factor: default_surface_factor(),
            max_shift: default_max_shift(),
            speed_floor: default_speed_floor(),
        }
    }
}

/// Lind's anti-clumping factor `1 + 0.2 (W_ij / W(dx))^4` of a pair's term in the shift's
/// concentration gradient, for the pair's kernel value `w` and `w_dx = W(dx)`.
#[inline]
pub fn anti_clumping(w: f64, w_dx: f64) -> f64 {
    let ratio = w / w_dx;
    1.0 + 0.2 * ratio * ratio * ratio * ratio
}

/// Shift vectors `dr_i = -A h max(|v_i|, f |v|max) dt grad C_i` with Lind's anti-clumping
/// term `(1 + 0.2 (W_ij / W(dx))^4)`, at most `max_shift` spacings, written into `out`.
///
/// The speed floor `f` (`speed_floor`, default 0.5): with the local speed alone the shift
/// vanishes at a stagnation point, and the lattice that a strain pulls open there (the centre of
/// an oscillating drop) is never closed. The opening's rim is then the interior particle with
/// the largest kernel deficiency (`|sum_j V grad W_ij| h` = 0.40-0.46, against at most 0.36 for
/// the rows below the free surface), and with `f` = 0 it seeds an odd-even pressure mode (the
/// pressure flipping sign and doubling every step, the kinetic energy to 1.68 times its initial
/// value for ten steps) in the timestep study's run without surface tension (R/dx = 20, mu = 0.02,
/// U0 = 0.1, fixed step 5.2e-5 s, step 1078). With `f` = 0.25 the centre stays closed but another
/// spike comes at step 772 (0.13 m/s against 0.036); with 0.5 and 1 none in 1800 steps. With
/// 0.5 the oscillation study's R/dx = 20 periods are +1.5 / +1.8 / +2.5 / +1.9 / +2.2% (without
/// the floor +1.5 / +1.7 / +2.6 / +1.6 / +1.1%), the R/dx = 10 period 0.8% (1.4%), and the
/// Taylor-Green decay rate at A = 2 is 5.5% high (33%): its saddle points are stagnation points.
///
/// `wall_gradient` (empty without walls) is the walls' part of the gradient
/// ([`crate::walls::sums::shifting_gradient`]).
///
/// `outer_surface` flags the free-surface particles that face the void around the fluid (see
/// [`crate::voids::outer_surface`]); they are not shifted. Within their kernel support `grad C`
/// is dominated by the kernel's truncation rather than by disorder: it points at the void, and
/// the full shift moves the rows below the surface outward into it at a rate that follows `|v|`.
/// There the shift is scaled by `surface_factor`. A hole inside the fluid is a lattice defect,
/// not a surface: its rim is shifted in full, which closes it.
///
/// Measured with `speed_floor = 0` on a drop strained into the mode-2 shape (eps = 0.03) and
/// released from rest, R/dx = 20, sigma = 0.2, mu = 0.02 (`validate::released_drop`, the half
/// period against linear theory; no shifting at all: +0.4%), by the factor within the support:
/// 1: +6.7%; 0.5: +2.8%; 0.25: +0.2%; 0.125: -0.5%; 0: -0.3%. The small-amplitude run of the
/// oscillation study at R/dx = 10 (its period fit): 1: -1.7%; 0.5: +1.4%; 0.25: +9.1%, the fit's
/// residual 22% of the amplitude (the third half period stretched); 0.125: +0.1%; 0: +1.4%. The
/// study's five runs at R/dx = 20 (sigma = 0.0125 ... 0.2): with 0.125 +1.1 / +0.7 / +2.6 /
/// +3.1 / -1.6%, fit residuals up to 9% of the amplitude; with 0 +1.5 / +1.7 / +2.6 / +1.6 /
/// +1.1%, residuals 1-2%. Hence 0: the rows within the support of the outer surface are left as
/// the flow moves them.
///
/// With a hole's rim treated as outer surface (every free-surface particle unshifted), the
/// factors 0.125 and 0 let the paper's large-amplitude case (`cases/oscillating_droplet.toml`,
/// R/dx = 20) blow up at t = 10.6 and 12.8 ms (0.25 holds): the strain at the drop's centre
/// opens a hole there, the free-surface test flags its rim, and with the rows around it barely
/// shifted the hole grows until the surface-tension model reconstructs it as an interface.
/// Keeping only the part of the shift tangential to the surface (as delta+-SPH and Khayyer et
/// al.'s optimised shifting do), with the rims treated as outer surface, gives half periods
/// within 0.6% for factors 0.125-0.5, but lets that case blow up or reach 0.8-2.6 m/s (the
/// field's peak is 0.22 m/s); with holes told from the outer surface it is not measured.
#[allow(clippy::too_many_arguments)]
pub fn shift_vectors<const D: usize>(
    nl: &NeighborList<D>,
    kernel: &impl Kernel,
    vel: &[Vector<D>],
    outer_surface: &[bool],
    volume: f64,
    spacing: f64,
    dt: f64,
    params: &ShiftingParams,
    wall_gradient: &[Vector<D>],
    out: &mut Vec<Vector<D>>,
) {
    let w_dx = kernel.w(spacing);
    let h = kernel.h();
    let cap = params.max_shift * spacing;
    let floor = params.speed_floor * vel.par_iter().map(|v| v.norm()).reduce(|| 0.0, f64::max);
    (0..nl.len())
        .into_par_iter()
        .map(|i| {
            if outer_surface[i] {
                return Vector::<D>::zeros();
            }
            let (mut g, mut near_surface) = (Vector::<D>::zeros(), false);
            for p in nl.of(i) {
                g += p.grad_w() * anti_clumping(kernel.w(p.r()), w_dx);
                near_surface |= outer_surface[p.j()];
            }
            if let Some(w) = wall_gradient.get(i) {
                g += w;
            }
            let speed = vel[i].norm().max(floor);
            let mut dr = g * (-params.coefficient * h * speed * dt * volume);
            let len = dr.norm();
            if len > cap {
                dr *= cap / len;
            }
            if near_surface {
                dr *= params.surface_factor;
            }
            dr
        })
        .collect_into_vec(out)
}

/// The change of a shifted particle's velocity, `dv_i = phi_i (grad v)_i dr_i`: the velocity
/// field stays put while the particle moves through it (the first-order Taylor expansion of Xu,
/// Stansby & Laurence 2009), with each component limited (Barth & Jespersen 1989) so that the new
/// velocity stays within the range of the particle's own and its neighbours' velocities, and
/// none on free-surface particles.
///
/// Why: the expansion is exact for a linear field, and the limit leaves it so (a shift of at most
/// `max_shift` spacings stays within the neighbours' range), but where the velocity is not smooth
/// at the scale of a spacing the SPH gradient is not the field's, and the change moves mass into
/// faster fluid without the momentum to match: it puts energy into the flow. Measured on
/// `cases/dam_break.toml` run on past the impact, where the run-up jet falls back and plunges
/// into the spray by the far wall (H / dx = 40 unless said; with the walls' rows extrapolating
/// the whole of gravity from every particle, before [`crate::walls::sums::pressure_rows`] left
/// its tangential part out for a sheet on the wall):
///
/// - unlimited: the change added 0.7 J/m a step at t = 1.18 s and 450 J/m a step at 1.25 s
///   while the corrector removed 0.5-14, and the run blew up at t = 1.25 s (at H / dx = 20, at
///   1.48 s);
/// - limited: it added 3-260 J/m a step from t = 1.5 s, and the run blew up at 1.67 s;
/// - limited and none on free-surface particles (flagged where the kernel is cut or the
///   particles are sparse, where the SPH gradient is least the field's): the runs reach
///   t = 3 s at H / dx = 20 and 40 (at 80, t = 1.7 s, as far as it was run);
/// - no change at all: t = 3 s at H / dx = 40, but at 20 the energy jumps by 3.4% and 2.6% at
///   the plunge, and at 80 the run blows up at t = 1.13 s.
///
/// In smooth flows the limit does not act: the Taylor-Green vortex's decay rate
/// (`cases/taylor_green.toml`) is 0.19% high either way, and the periods of
/// `validate oscillation --quick` agree within 0.005%.
pub fn velocity_correction<const D: usize>(
    nl: &NeighborList<D>,
    vel: &[Vector<D>],
    grad_v: &[crate::Matrix<D>],
    shift: &[Vector<D>],
    free_surface: &[bool],
    out: &mut Vec<Vector<D>>,
) {
    (0..nl.len())
        .into_par_iter()
        .map(|i| {
            let mut dv = grad_v[i] * shift[i];
            if free_surface.get(i).copied().unwrap_or(false) || dv == Vector::<D>::zeros() {
                return Vector::<D>::zeros();
            }
            let (mut lo, mut hi) = (vel[i], vel[i]);
            for p in nl.of(i) {
                lo = lo.inf(&vel[p.j()]);
                hi = hi.sup(&vel[p.j()]);
            }
            for k in 0..D {
                let room = if dv[k] > 0.0 {
                    hi[k] - vel[i][k]
                } else {
                    lo[k] - vel[i][k]
                };
                if dv[k].abs() > room.abs() {
                    dv[k] = room;
                }
            }
            dv
        })
        .collect_into_vec(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Matrix;
    use crate::kernel::QuinticSpline;
    use crate::neighbors::Domain;

    fn lattice(n: usize) -> Vec<Vector<2>> {
        (0..n * n)
            .map(|k| Vector::<2>::new((k % n) as f64, (k / n) as f64))
            .collect()
    }

    #[test]
    fn a_linear_field_is_carried_exactly_and_a_kink_is_not_overshot() {
        let x = lattice(12);
        let kernel = QuinticSpline::new(1.0, 2);
        let mut nl = NeighborList::<2>::default();
        nl.rebuild(&x, &kernel, &Domain::Free);
        let grad = Matrix::<2>::new(0.3, -0.2, 0.1, 0.5);
        let linear: Vec<Vector<2>> = x.iter().map(|p| grad * p).collect();
        let shift = vec![Vector::<2>::new(0.1, -0.05); x.len()];
        let grads = vec![grad; x.len()];
        let mut dv = Vec::new();
        velocity_correction(&nl, &linear, &grads, &shift, &[], &mut dv);
        // Inside the set (on its edge the shifted point can leave the neighbours' hull).
        for (d, p) in dv.iter().zip(&x) {
            if p.x.min(p.y) >= 3.0 && p.x.max(p.y) <= 8.0 {
                assert!((d - grad * shift[0]).norm() < 1e-12);
            }
        }
        // A particle at the velocity's largest value, with a gradient claiming it rises further:
        // the change is cut to nothing, not carried above every neighbour.
        let peak: Vec<Vector<2>> = x
            .iter()
            .map(|p| Vector::<2>::new(-((p.x - 6.0).abs() + (p.y - 6.0).abs()), 0.0))
            .collect();
        let centre = 6 * 12 + 6;
        let steep = vec![Matrix::<2>::new(10.0, 0.0, 0.0, 0.0); x.len()];
        velocity_correction(&nl, &peak, &steep, &shift, &[], &mut dv);
        assert_eq!(dv[centre], Vector::<2>::zeros());
        // On a free-surface particle there is no change at all.
        let mut fs = vec![false; x.len()];
        fs[40] = true;
        velocity_correction(&nl, &linear, &grads, &shift, &fs, &mut dv);
        assert_eq!(dv[40], Vector::<2>::zeros());
        assert!(dv[41].norm() > 0.0);
    }
}
