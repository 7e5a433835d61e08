//! The walls' parts of the step's SPH sums, added to what the fluid-only sums of [`crate::sph`]
//! computed. Each is the fluid sum's own pair term with the boundary particle as the neighbour.

use super::{Slip, WallPairs, Walls};
use crate::kernel::Kernel;
use crate::shifting::anti_clumping;
use crate::sph::GradientForm;
use crate::viscosity::ViscousOperator;
use crate::{Matrix, Vector};
use rayon::prelude::*;

/// `div r_i += -V sum_w r_iw . grad W_iw`: beside a wall the position divergence is that of the
/// bulk, so the free-surface test does not flag the fluid that touches it.
pub fn add_position_divergence<const D: usize>(wp: &WallPairs<D>, volume: f64, out: &mut [f64]) {
    out.par_iter_mut().enumerate().for_each(|(i, d)| {
        *d -= volume * wp.of(i).iter().map(|p| p.rij_dot_grad_w()).sum::<f64>();
    });
}

/// `div v_i += V sum_w (v_w - v_i) . grad W_iw` with `v_wall` the velocity extended into the
/// wall ([`extended_velocity`]): the wall's normal condition is the pressure rows' Neumann
/// condition ([`pressure_rows`]), so the divergence must not count it a second time. With the
/// walls at rest in the divergence instead (`v_w = 0`), a column at rest under gravity is
/// compressed against its floor every step, and its bottom rows gain 57% of the hydrostatic
/// pressure and rise at 0.3 m/s after one step (0.2 x 0.4 m, dx = 0.01 m).
pub fn add_divergence<const D: usize>(
    wp: &WallPairs<D>,
    v: &[Vector<D>],
    v_wall: &[Vector<D>],
    volume: f64,
    out: &mut [f64],
) {
    out.par_iter_mut().enumerate().for_each(|(i, d)| {
        *d += volume
            * wp.of(i)
                .iter()
                .map(|p| (v_wall[p.j()] - v[i]).dot(&p.grad_w()))
                .sum::<f64>();
    });
}

/// The fluid's velocity `v` extended to each boundary particle: its kernel-weighted mean over
/// the boundary particle's fluid neighbours (Shepard); zero where it has none.
pub fn extended_velocity<const D: usize>(
    wp: &WallPairs<D>,
    v: &[Vector<D>],
    kernel: &impl Kernel,
    out: &mut Vec<Vector<D>>,
) {
    (0..wp.n_walls())
        .into_par_iter()
        .map(|w| {
            let (mut s, mut sw) = (Vector::<D>::zeros(), 0.0);
            for p in wp.fluid_of(w) {
                let k = kernel.w(p.r());
                s += v[p.j()] * k;
                sw += k;
            }
            if sw > 0.0 { s / sw } else { s }
        })
        .collect_into_vec(out)
}

/// The pressure acceleration of [`crate::sph::pressure_gradient_in`] over the fluid's pairs `nl`,
/// plus, with walls (`wp`), the boundary particles' part with their pressures `p_wall`.
#[allow(clippy::too_many_arguments)]
pub fn pressure_gradient<const D: usize>(
    form: GradientForm,
    nl: &crate::neighbors::NeighborList<D>,
    wp: Option<&WallPairs<D>>,
    p: &[f64],
    p_wall: &[f64],
    mass: f64,
    rho: f64,
    out: &mut Vec<Vector<D>>,
) {
    crate::sph::pressure_gradient_in(form, nl, p, mass, rho, out);
    if let Some(wp) = wp {
        add_pressure_gradient(form, wp, p, p_wall, mass, rho, out);
    }
}

/// `grad p_i / rho += m / rho^2 sum_w form(p_i, p_w) grad W_iw`: the walls' part of
/// [`crate::sph::pressure_gradient_in`], with the boundary particles' pressures `p_wall`.
pub fn add_pressure_gradient<const D: usize>(
    form: GradientForm,
    wp: &WallPairs<D>,
    p: &[f64],
    p_wall: &[f64],
    mass: f64,
    rho: f64,
    out: &mut [Vector<D>],
) {
    let c = mass / (rho * rho);
    out.par_iter_mut().enumerate().for_each(|(i, g)| {
        for q in wp.of(i) {
            *g += q.grad_w() * (form.term(p[i], p_wall[q.j()]) * c);
        }
    });
}

/// The least `det M_i / |M_i|_F^(D-1)` (a lower bound on the smallest singular value of a
/// particle's gradient moment `M_i`, see [`renormalise_gradient`]) for which its inverse is
/// applied: 0.71 in the bulk of a 2D lattice, 0.45 at a flat free surface, 0.35 in a corner; in 3D
/// 0.33, 0.22 and 0.17. Below it the particle has too few neighbours (a droplet of spray, a sheet
/// one particle thick) for the inverse to be more than noise.
pub const MIN_MOMENT: f64 = 0.1;

/// The determinant of a 2x2 or 3x3 matrix (nalgebra's needs bounds a `const D` lacks).
fn determinant<const D: usize>(m: &Matrix<D>) -> f64 {
    match D {
        1 => m[(0, 0)],
        2 => m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)],
        3 => {
            m[(0, 0)] * (m[(1, 1)] * m[(2, 2)] - m[(1, 2)] * m[(2, 1)])
                - m[(0, 1)] * (m[(1, 0)] * m[(2, 2)] - m[(1, 2)] * m[(2, 0)])
                + m[(0, 2)] * (m[(1, 0)] * m[(2, 1)] - m[(1, 1)] * m[(2, 0)])
        }
        _ => unreachable!("meniscus is 2D or 3D"),
    }
}

/// `g_i <- M_i^-1 g_i`, `M_i = V sum_j grad W_ij (x_j - x_i)^T` over the fluid and the boundary
/// particles (Bonet & Lok 1999), for the difference-form gradient `g` of the part of the pressure
/// solved beside the hydrostatic pressure ([`crate::solver::Simulation::hydrostatic`]); where
/// `M_i` is near singular ([`MIN_MOMENT`]), `g_i <- g_i - (I - M_i) gravity` instead.
///
/// The uncorrected gradient of a linear field is `M_i` times the exact one, so beside the exact
/// `grad p_h` a particle whose kernel a free surface cuts feels gravity as `M_i g`: right at rest,
/// where its pressure's gradient is `M_i rho g` too, but wrong once it moves. At the tip of a
/// dam break's tongue, with fluid behind it and above, `M_i` has an off-diagonal part and
/// `M_i g` pushes the tip forward; a droplet of spray (`M_i` near zero) flies on without
/// gravity. Measured on `cases/dam_break.toml` (H / dx = 40) against the peer's front
/// ([`crate::validate::dam_break()`]), the worst error over the run: -4.1% and -5.6% in two runs
/// without the inverse, 0.9% and 1.1% with it; a column at rest stays at rest to rounding with
/// either. Where the inverse is not taken, the fallback is the difference form of the whole
/// pressure with gravity in full, under which an isolated particle falls at `g`.
pub fn renormalise_gradient<const D: usize>(
    nl: &crate::neighbors::NeighborList<D>,
    wp: Option<&WallPairs<D>>,
    volume: f64,
    gravity: Vector<D>,
    g: &mut [Vector<D>],
) {
    g.par_iter_mut().enumerate().for_each(|(i, gi)| {
        let mut m = Matrix::<D>::zeros();
        for p in nl.of(i) {
            m -= p.grad_w() * p.rij().transpose();
        }
        if let Some(wp) = wp {
            for p in wp.of(i) {
                m -= p.grad_w() * p.rij().transpose();
            }
        }
        m *= volume;
        let inverse = (determinant(&m) >= MIN_MOMENT * m.norm().powi(D as i32 - 1))
            .then(|| m.try_inverse())
            .flatten();
        match inverse {
            Some(inv) => *gi = inv * *gi,
            None => *gi -= (Matrix::<D>::identity() - m) * gravity,
        }
    });
}

/// Per fluid particle: on the free surface with no neighbour off it, so that no fluid inside
/// holds it up (a sheet or spray on a wall, see [`pressure_rows`]).
pub fn unsupported<const D: usize>(
    nl: &crate::neighbors::NeighborList<D>,
    free_surface: &[bool],
    out: &mut Vec<bool>,
) {
    (0..nl.len())
        .into_par_iter()
        .map(|i| free_surface[i] && nl.of(i).iter().all(|p| free_surface[p.j()]))
        .collect_into_vec(out)
}

/// The most a boundary particle's mirrored velocity may exceed the fluid particle's,
/// `1 + d_w / d_i <= BETA_MAX`, for fluid particles very close to the wall. Morris, Fox & Zhu
/// (1997) take 1.5; on a lattice that clips the first layer's mirror (`d_w = d_i = dx / 2`,
/// `beta = 2`), and Poiseuille flow 20 particles across is then 4.6% slow on the axis (2.5% at
/// 40 across), against 0.94% (0.70%) with this bound.
pub const BETA_MAX: f64 = 100.0;

/// The no-slip walls' part of the viscous operator `L` at each fluid particle, as the diagonal
/// block `D_i = sum_w beta_iw B_iw` and the source `s_i` (zero here), so that
/// `(L v)_i += D_i v_i - s_i` ([`crate::viscosity`]).
///
/// Each boundary particle shows fluid particle `i` the mirror of its velocity through the wall,
/// `v_w = -(d_w / d_i) v_i`, `d` the distances to the wall's surface (Morris, Fox & Zhu 1997),
/// so `v_i - v_w = beta v_i` with `beta = min(1 + d_w / d_i, BETA_MAX)`: a linear shear profile
/// is continued through the wall exactly and vanishes on its surface, and the block keeps the
/// implicit system symmetric. The kernel-weighted mean of the fluid's velocity mirrored onto a
/// boundary particle instead (Adami, Hu & Adams 2012) is a mean over fluid particles at their
/// own distances, not the mirror point: Poiseuille flow 20 particles across is then 1.0% fast on
/// the axis (0.73% at 40 across).
pub fn viscous_terms<const D: usize>(
    wp: &WallPairs<D>,
    walls: &Walls<D>,
    op: &ViscousOperator,
    fluid: &[Vector<D>],
    spacing: f64,
    diag: &mut Vec<Matrix<D>>,
    source: &mut Vec<Vector<D>>,
) {
    (0..wp.len())
        .into_par_iter()
        .map(|i| {
            let mut d = Matrix::<D>::zeros();
            let pairs = wp.of(i);
            if !pairs.is_empty() {
                // A fluid particle in a wall's solid is counted at a small distance in front.
                let di = walls.signed_distance(&fluid[i]).max(0.05 * spacing);
                for p in pairs {
                    if walls.wall_of(p.j()).slip == Slip::NoSlip {
                        let beta = (1.0 + walls.depth[p.j()] / di).min(BETA_MAX);
                        d += op.block(p) * beta;
                    }
                }
            }
            (d, Vector::<D>::zeros())
        })
        .unzip_into_vecs(diag, source);
}

/// `(L v)_i += D_i v_i - s_i`: the walls' part of the explicit viscous acceleration.
pub fn add_viscous<const D: usize>(
    v: &[Vector<D>],
    diag: &[Matrix<D>],
    source: &[Vector<D>],
    out: &mut [Vector<D>],
) {
    out.par_iter_mut().enumerate().for_each(|(i, a)| {
        *a += diag[i] * v[i] - source[i];
    });
}

/// The walls' part of the shifting's concentration gradient, with Lind's anti-clumping weight
/// (see [`crate::shifting::shift_vectors`]): without it the fluid beside a wall, short of
/// neighbours on that side, is shifted into the wall.
pub fn shifting_gradient<const D: usize>(
    wp: &WallPairs<D>,
    kernel: &impl Kernel,
    spacing: f64,
    out: &mut Vec<Vector<D>>,
) {
    let w_dx = kernel.w(spacing);
    (0..wp.len())
        .into_par_iter()
        .map(|i| {
            wp.of(i)
                .iter()
                .map(|p| p.grad_w() * anti_clumping(kernel.w(p.r()), w_dx))
                .sum()
        })
        .collect_into_vec(out)
}

/// The right-hand side of each boundary particle's row of the pressure solve. Its pressure is
/// the fluid's extrapolated with the momentum balance at the wall (Adami, Hu & Adams 2012, for a
/// wall at rest):
///
/// ```text
/// sum_f w_wf (p_w - p_f) = sum_f w_wf rho (a_f . (x_w - x_f) + (v_f . n_w / dt) (n_w . (x_w - x_f))),
/// ```
///
/// `w_wf` the Laplacian's weights ([`crate::sph::laplacian_weight`]), `a_f = (v*_f - v_f) / dt`
/// the predictor's acceleration (gravity, viscosity, surface tension), along the whole
/// separation, as a hydrostatic pressure is extrapolated in every direction (above a free
/// surface's level a tank's wall then holds a pressure near zero, not the fluid's below it);
/// and the corrector's Neumann condition on the fluid's velocity `v_f`, normal part only, which
/// removes a velocity into the wall in one step while a flow along the wall adds nothing. Where
/// part of the pressure (`known`, the surface pressure, and `known_wall` on the walls) is taken
/// out of the solve, `known_f - known_wall` is added to each term.
///
/// With the hydrostatic split ([`crate::solver::Simulation::hydrostatic`]) the predictor's
/// acceleration holds no gravity and the rows extrapolate the solved part only, so that the
/// wall's whole pressure is the fluid's with `rho g` along the whole separation. From a fluid
/// particle that nothing holds up (`unsupported`, with the split's gravity: a free-surface
/// particle without a neighbour inside the fluid, a sheet or spray on the wall) only the normal
/// part of gravity is extrapolated, `rho (g . n_w) (n_w . (x_w - x_f))`: the tangential part
/// gave the boundary particles beside it the hydrostatic pressure of a column it is not in, and
/// they held it up against gravity (on `cases/dam_break.toml` past the impact a particle struck
/// off the film on the far wall slid up it at 16 m/s for 0.06 s without slowing, and the fluid's
/// energy rose by 2.5% to a largest speed of 17.6 m/s; with the normal part only, 0.23% and
/// 9.3 m/s, the impact's spray, `validate dam-break`). The top rows
/// of a column at rest have neighbours inside the fluid and keep the whole extrapolation; taking
/// the normal part alone from every free-surface particle let the 2D column of
/// `tests/walls.rs` blow up at t = 2.0 s.
#[allow(clippy::too_many_arguments)]
pub fn pressure_rows<const D: usize>(
    wp: &WallPairs<D>,
    walls: &Walls<D>,
    v: &[Vector<D>],
    v_star: &[Vector<D>],
    dt: f64,
    known: &[f64],
    known_wall: f64,
    unsupported: Option<(&[bool], Vector<D>)>,
    mass: f64,
    rho: f64,
    eps2: f64,
    out: &mut Vec<f64>,
) {
    (0..wp.n_walls())
        .into_par_iter()
        .map(|w| {
            let n = walls.normal[w];
            wp.fluid_of(w)
                .iter()
                .map(|p| {
                    let k = crate::sph::laplacian_weight(p, mass, rho, eps2);
                    let shift = if known.is_empty() {
                        0.0
                    } else {
                        known[p.j()] - known_wall
                    };
                    let f = p.j();
                    let r = p.rij();
                    let accel = (v_star[f] - v[f]) / dt;
                    let mut momentum = rho * (accel.dot(&r) + v[f].dot(&n) / dt * n.dot(&r));
                    if let Some((unsupported, g)) = unsupported
                        && unsupported[f]
                    {
                        momentum -= rho * (g - n * g.dot(&n)).dot(&r);
                    }
                    k * (momentum + shift)
                })
                .sum()
        })
        .collect_into_vec(out)
}
