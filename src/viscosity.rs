//! The viscous term of the predictor, integrated implicitly (backward Euler).
//!
//! The explicit predictor `v* = v^n + dt (L v^n + a_st + g)`, with `L` the discrete viscous
//! operator of [`ViscousForm`] (`L v ~ nu lap v`), is stable only for `dt <= viscous rho h^2 / mu`
//! (coefficient 0.125, see [`crate::solver::TimeStepping`]): forward Euler on the stiffest mode of
//! `L`, whose eigenvalue grows like `nu / h^2`. Backward Euler,
//!
//! ```text
//! (I - dt L) v* = v^n + dt (a_st + g),
//! ```
//!
//! is unconditionally stable for a negative semi-definite `L`, so the step is left to the
//! advective and capillary limits. Both forms qualify. `L` is built from the pair list at `r^n`
//! (the one the step builds anyway), pairwise and symmetric:
//!
//! - Morris, Fox & Zhu (1997): `L v_i = sum_j w_ij (v_i - v_j)` with the scalar
//!   `w_ij = 2 mu m / rho^2 r_ij . grad W_ij / (r_ij^2 + zeta^2 h^2) <= 0` (the kernel decreases),
//!   the same matrix for every component;
//! - Monaghan & Gingold (1983): `L v_i = sum_j B_ij (v_i - v_j)` with the `D x D` block
//!   `B_ij = 2 (D + 2) mu m / rho^2 W'(r)/r r_ij r_ij^T / (r_ij^2 + zeta^2 h^2)`, negative
//!   semi-definite, which couples the components.
//!
//! With `w_ij = w_ji` (`B_ij = B_ji`) the quadratic form is
//! `v . L v = 1/2 sum_ij (v_i - v_j) . B_ij (v_i - v_j) <= 0`, so `A = I - dt L` is symmetric
//! positive definite on the whole `D N` vector, its eigenvalues in `[1, 1 + dt |L|]`, and
//! conjugate gradients apply (Hestenes & Stiefel 1952). The diagonal block of `A`,
//! `I - dt sum_j B_ij`, is inverted per particle as the preconditioner (block Jacobi; for
//! Morris's form a scalar). The same implicit SPH viscosity is used by, among others, Rook,
//! Schwegler & Dreher (2007) and Weiler, Koschier, Brand & Bender (2018, "A physically
//! consistent implicit viscosity solver for SPH fluids"), both with CG.
//!
//! The system is applied matrix-free: one pass over the pair list per CG iteration, the pair's
//! weight computed from the single-precision pair as the explicit term computes it.
//!
//! Measured on the square droplet (`cases/square_droplet.toml`, 1225 particles, mu = 0.3,
//! `dt nu / h^2` = 0.54 at the capillary limit, 4.3 times the explicit bound): 12.7 CG
//! iterations a step (10-17) to the relative residual 1e-10 from the explicit predictor's `v*`
//! (14.5 from `v^n`), Morris's form; the steps fall from 1291 to 302 and the run from
//! 10.7-11.0 s to 3.3-3.7 s (2 cores). On Taylor–Green at ten explicit limits
//! (`tests/viscosity.rs`), 5.9 iterations a step.
//! The kinetic-energy peak of the square droplet is 2.5% low and 1.4% late against the explicit
//! run at the capillary limit, within 0.1% at the explicit run's step (see `docs/method.md`).
//!
//! Reductions are added in a fixed order (one partial sum per block of particles, summed
//! serially), so a run is bit-for-bit reproducible on a given machine and thread count; the
//! solve's vectors are kept between steps in [`ViscousBuffers`].

use crate::neighbors::{NeighborList, Pair};
use crate::projection::SolveInfo;
use crate::sph::ViscousForm;
use crate::{Matrix, Vector};
use rayon::prelude::*;

/// Relative residual `|b - A v*| / |b|` at which the implicit solve stops. The velocity it gives
/// differs from the exact solution of the system by about this fraction of `|v|`, ten orders
/// below the time-discretisation error.
pub const TOLERANCE: f64 = 1e-10;

/// Iteration cap of the implicit solve (it converges in about ten).
pub const MAX_ITERATIONS: usize = 500;

/// Particles per parallel block (and per partial sum) of the solve.
const BLOCK: usize = 256;

/// How the predictor integrates the viscous term (`numerics.viscosity_solver`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ViscositySolver {
    /// Backward Euler, `(I - dt L) v* = v^n + dt (a_st + g)`, solved by block-Jacobi CG; the
    /// viscous step limit does not apply.
    Implicit,
    /// Forward Euler, `v* = v^n + dt (L v^n + a_st + g)`, under the viscous step limit. The
    /// default: at the implicit term's larger step the square droplet's spurious-current floor
    /// is five times higher (`docs/method.md`).
    #[default]
    Explicit,
}

/// The discrete viscous operator `L` of one [`ViscousForm`], pair by pair.
#[derive(Clone, Copy, Debug)]
pub struct ViscousOperator {
    form: ViscousForm,
    /// `2 mu m / rho^2` (Morris) or `2 (D + 2) mu m / rho^2` (Monaghan).
    c: f64,
    eps2: f64,
}

impl ViscousOperator {
    /// `L` of `form` for viscosity `mu`, particle mass `mass`, density `rho` and the
    /// regularisation `eps2 = zeta^2 h^2`, in `dim` dimensions.
    pub fn new(form: ViscousForm, mu: f64, mass: f64, rho: f64, eps2: f64, dim: usize) -> Self {
        let c = match form {
            ViscousForm::Morris | ViscousForm::Newtonian => 8.0 * mu * mass / (4.0 * rho * rho),
            ViscousForm::Monaghan => 2.0 * (dim as f64 + 2.0) * mu * mass / (rho * rho),
        };
        Self { form, c, eps2 }
    }

    /// The pair's contribution to `(L v)_i` for `d = v_i - v_j`.
    #[inline]
    fn term<const D: usize>(&self, p: &Pair<D>, d: Vector<D>) -> Vector<D> {
        match self.form {
            ViscousForm::Morris | ViscousForm::Newtonian => {
                d * (self.c * p.rij_dot_grad_w() / (p.r2() + self.eps2))
            }
            ViscousForm::Monaghan => {
                let rij = p.rij();
                let r2 = rij.norm_squared();
                rij * (self.c * p.dw_over_r() * rij.dot(&d) / (r2 + self.eps2))
            }
        }
    }

    /// The pair's contribution to the diagonal block of `L` (negative semi-definite).
    #[inline]
    pub(crate) fn block<const D: usize>(&self, p: &Pair<D>) -> Matrix<D> {
        match self.form {
            ViscousForm::Morris | ViscousForm::Newtonian => {
                Matrix::<D>::identity() * (self.c * p.rij_dot_grad_w() / (p.r2() + self.eps2))
            }
            ViscousForm::Monaghan => {
                let rij = p.rij();
                let r2 = rij.norm_squared();
                rij * rij.transpose() * (self.c * p.dw_over_r() / (r2 + self.eps2))
            }
        }
    }

    /// `(L v)_i`.
    #[inline]
    fn apply_row<const D: usize>(
        &self,
        nl: &NeighborList<D>,
        v: &[Vector<D>],
        i: usize,
    ) -> Vector<D> {
        let vi = v[i];
        let mut a = Vector::<D>::zeros();
        for p in nl.of(i) {
            a += self.term(p, vi - v[p.j()]);
        }
        a
    }

    /// `out = L v`: the viscous acceleration, as [`crate::sph::viscous_acceleration`] computes it
    /// (to rounding).
    pub fn apply<const D: usize>(
        &self,
        nl: &NeighborList<D>,
        v: &[Vector<D>],
        out: &mut Vec<Vector<D>>,
    ) {
        (0..nl.len())
            .into_par_iter()
            .map(|i| self.apply_row(nl, v, i))
            .collect_into_vec(out)
    }
}

/// The vectors of the implicit solve (residual, preconditioned residual, search direction, its
/// image, the inverse diagonal blocks, the per-block partial sums), kept by the step.
#[derive(Clone, Debug, Default)]
pub struct ViscousBuffers<const D: usize> {
    r: Vec<Vector<D>>,
    z: Vec<Vector<D>>,
    p: Vec<Vector<D>>,
    q: Vec<Vector<D>>,
    inv_diag: Vec<Matrix<D>>,
    partial: Vec<f64>,
    partial2: Vec<(f64, f64)>,
}

/// `sum x . y` in a fixed order: one partial sum per block, added serially.
fn dot<const D: usize>(x: &[Vector<D>], y: &[Vector<D>], partial: &mut [f64]) -> f64 {
    x.par_chunks(BLOCK)
        .zip(y.par_chunks(BLOCK))
        .zip(partial.par_iter_mut())
        .for_each(|((x, y), s)| *s = x.iter().zip(y).map(|(a, b)| a.dot(b)).sum());
    partial.iter().sum()
}

/// `y = (I - dt L) x`, returning `x . y` (fixed order). `wall_diag` (empty without walls) is
/// the walls' diagonal block of `L` per particle ([`crate::walls::sums::viscous_terms`]).
fn apply_dot<const D: usize>(
    nl: &NeighborList<D>,
    op: &ViscousOperator,
    wall_diag: &[Matrix<D>],
    dt: f64,
    x: &[Vector<D>],
    y: &mut [Vector<D>],
    partial: &mut [f64],
) -> f64 {
    y.par_chunks_mut(BLOCK)
        .zip(partial.par_iter_mut())
        .enumerate()
        .for_each(|(b, (ys, s))| {
            let mut acc = 0.0;
            for (k, yi) in ys.iter_mut().enumerate() {
                let i = b * BLOCK + k;
                let mut lx = op.apply_row(nl, x, i);
                if let Some(d) = wall_diag.get(i) {
                    lx += d * x[i];
                }
                *yi = x[i] - lx * dt;
                acc += x[i].dot(yi);
            }
            *s = acc;
        });
    partial.iter().sum()
}

/// Solves `(I - dt L) x = b` by block-Jacobi-preconditioned conjugate gradients from the `x`
/// given (the warm start), to `|b - A x| <= tolerance |b|`. `L` is `op` over the pairs of `nl`,
/// plus `wall_diag[i]` on the diagonal of particle `i` where walls are (empty: none).
#[allow(clippy::too_many_arguments)]
pub fn solve_backward_euler<const D: usize>(
    nl: &NeighborList<D>,
    op: &ViscousOperator,
    wall_diag: &[Matrix<D>],
    dt: f64,
    b: &[Vector<D>],
    x: &mut [Vector<D>],
    tolerance: f64,
    max_iterations: usize,
    buffers: &mut ViscousBuffers<D>,
) -> SolveInfo {
    let n = b.len();
    assert_eq!(x.len(), n, "one unknown per particle");
    let ViscousBuffers {
        r,
        z,
        p,
        q,
        inv_diag,
        partial,
        partial2,
    } = buffers;
    let blocks = n.div_ceil(BLOCK);
    partial.clear();
    partial.resize(blocks, 0.0);
    partial2.clear();
    partial2.resize(blocks, (0.0, 0.0));
    let bnorm = dot(b, b, partial).sqrt();
    if n == 0 || bnorm == 0.0 {
        x.iter_mut().for_each(|v| *v = Vector::<D>::zeros());
        return SolveInfo {
            iterations: 0,
            relative_residual: 0.0,
            converged: true,
        };
    }
    for v in [&mut *r, &mut *z, &mut *p, &mut *q] {
        v.clear();
        v.resize(n, Vector::<D>::zeros());
    }
    inv_diag.clear();
    inv_diag.resize(n, Matrix::<D>::identity());
    inv_diag
        .par_chunks_mut(BLOCK)
        .enumerate()
        .for_each(|(blk, ds)| {
            for (k, d) in ds.iter_mut().enumerate() {
                let i = blk * BLOCK + k;
                let mut a = Matrix::<D>::identity();
                for pair in nl.of(i) {
                    a -= op.block(pair) * dt;
                }
                if let Some(w) = wall_diag.get(i) {
                    a -= w * dt;
                }
                *d = a.try_inverse().unwrap_or_else(Matrix::<D>::identity);
            }
        });
    apply_dot(nl, op, wall_diag, dt, x, r, partial);
    r.par_iter_mut().zip(b).for_each(|(ri, bi)| *ri = bi - *ri);
    z.par_iter_mut()
        .zip(&*r)
        .zip(&*inv_diag)
        .for_each(|((zi, ri), d)| *zi = d * ri);
    p.clone_from(z);
    let mut rz = dot(r, z, partial);
    let mut rnorm = dot(r, r, partial).sqrt();
    let mut it = 0;
    while rnorm > tolerance * bnorm && it < max_iterations {
        let pq = apply_dot(nl, op, wall_diag, dt, p, q, partial);
        let alpha = rz / pq;
        x.par_chunks_mut(BLOCK)
            .zip(r.par_chunks_mut(BLOCK))
            .zip(z.par_chunks_mut(BLOCK))
            .zip(p.par_chunks(BLOCK))
            .zip(q.par_chunks(BLOCK))
            .zip(inv_diag.par_chunks(BLOCK))
            .zip(partial2.par_iter_mut())
            .for_each(|((((((x, r), z), p), q), d), s)| {
                let (mut rz, mut rr) = (0.0, 0.0);
                for k in 0..x.len() {
                    x[k] += p[k] * alpha;
                    r[k] -= q[k] * alpha;
                    z[k] = d[k] * r[k];
                    rz += r[k].dot(&z[k]);
                    rr += r[k].norm_squared();
                }
                *s = (rz, rr);
            });
        let (rz_new, rr) = partial2
            .iter()
            .fold((0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1));
        let beta = rz_new / rz;
        rz = rz_new;
        p.par_iter_mut()
            .zip(&*z)
            .for_each(|(pi, zi)| *pi = zi + *pi * beta);
        rnorm = rr.sqrt();
        it += 1;
        if !rnorm.is_finite() {
            break;
        }
    }
    SolveInfo {
        iterations: it,
        relative_residual: rnorm / bnorm,
        converged: rnorm <= tolerance * bnorm,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::QuinticSpline;
    use crate::layout::Shape;
    use crate::neighbors::Domain;
    use crate::sph::viscous_acceleration;

    /// A disc of R/dx = 15 with a smooth, non-trivial velocity field.
    fn disc() -> (NeighborList<2>, Vec<Vector<2>>, f64) {
        let dx = 1.0 / 15.0;
        let x = Shape::Circle {
            center: Vector::<2>::zeros(),
            radius: 1.0,
        }
        .lattice(dx);
        let k = QuinticSpline::new(dx, 2);
        let nl = NeighborList::build(&x, &k, &Domain::Free);
        let v = x
            .iter()
            .map(|p| Vector::<2>::new((2.0 * p.y).sin() + p.x * p.x, p.x * p.y - (3.0 * p.x).cos()))
            .collect();
        (nl, v, dx)
    }

    /// The largest eigenvalue of `-L` (`mu = rho = dx = h = 1`) on a lattice disc of R/dx 20, by
    /// power iteration with the Rayleigh quotient: forward Euler on `L` is stable for
    /// `dt <= 2 / lambda_max`.
    fn largest_eigenvalue(form: ViscousForm) -> f64 {
        let x = Shape::Circle {
            center: Vector::<2>::zeros(),
            radius: 20.0,
        }
        .lattice(1.0);
        let nl = NeighborList::build(&x, &QuinticSpline::new(1.0, 2), &Domain::Free);
        let op = ViscousOperator::new(form, 1.0, 1.0, 1.0, 0.01, 2);
        // A rough start, so that the lattice's shortest modes are in it.
        let mut v: Vec<Vector<2>> = (0..x.len())
            .map(|i| {
                Vector::<2>::new(
                    ((i * 7919) % 1009) as f64 / 1009.0 - 0.5,
                    ((i * 104_729) % 997) as f64 / 997.0 - 0.5,
                )
            })
            .collect();
        let (mut out, mut lambda) = (Vec::new(), 0.0);
        for _ in 0..2000 {
            op.apply(&nl, &v, &mut out);
            let vv: f64 = v.iter().map(|a| a.norm_squared()).sum();
            lambda = -out.iter().zip(&v).map(|(a, b)| a.dot(b)).sum::<f64>() / vv;
            let norm = out.iter().map(|a| a.norm_squared()).sum::<f64>().sqrt();
            v = out.iter().map(|a| a / norm).collect();
        }
        lambda
    }

    /// The explicit viscous limit `dt <= 0.125 rho h^2 / mu` (`time.viscous`) against forward
    /// Euler's bound `2 / lambda_max` on a disc of R/dx 20 (quintic, h = dx): measured
    /// `lambda_max h^2 / nu` = 3.80 for Morris's form (bound 0.526, four times the default
    /// coefficient; the periodic lattice gives the same) and 10.36 for Monaghan's (bound 0.193,
    /// 1.5 times). The Newtonian form (Morris's plus the explicit transposed part) measures 4.02,
    /// bound 0.497.
    #[test]
    fn the_viscous_limit_is_within_forward_eulers_bound() {
        let morris = 2.0 / largest_eigenvalue(ViscousForm::Morris);
        let monaghan = 2.0 / largest_eigenvalue(ViscousForm::Monaghan);
        eprintln!("forward-Euler bound dt nu / h^2: Morris {morris:.4}, Monaghan {monaghan:.4}");
        assert!((0.50..0.55).contains(&morris), "Morris {morris}");
        assert!((0.18..0.21).contains(&monaghan), "Monaghan {monaghan}");
    }

    /// `L` is the explicit term, for both forms.
    #[test]
    fn the_operator_is_the_explicit_viscous_term() {
        let (nl, v, dx) = disc();
        let (mu, mass, rho, eps2) = (0.7, dx * dx, 1.0, 0.01 * dx * dx);
        for form in [ViscousForm::Morris, ViscousForm::Monaghan] {
            let mut explicit = Vec::new();
            viscous_acceleration(&nl, &v, form, mu, mass, rho, eps2, &mut explicit);
            let mut lv = Vec::new();
            ViscousOperator::new(form, mu, mass, rho, eps2, 2).apply(&nl, &v, &mut lv);
            let scale = explicit.iter().map(|a| a.norm()).fold(0.0, f64::max);
            for (a, b) in explicit.iter().zip(&lv) {
                assert!((a - b).norm() < 1e-12 * scale, "{form:?}: {a:?} vs {b:?}");
            }
        }
    }

    /// The solve reaches the solution of `(I - dt L) x = b` (checked by applying the operator)
    /// at `dt` forty times the explicit limit, for both forms, and repeats bit for bit. Measured:
    /// 53 (Morris) and 94 (Monaghan) iterations to 1e-12.
    #[test]
    fn the_solve_inverts_i_minus_dt_l_for_both_forms() {
        let (nl, v, dx) = disc();
        let (mu, mass, rho, eps2) = (1.0, dx * dx, 1.0, 0.01 * dx * dx);
        let dt = 40.0 * 0.125 * rho * dx * dx / mu;
        for form in [ViscousForm::Morris, ViscousForm::Monaghan] {
            let op = ViscousOperator::new(form, mu, mass, rho, eps2, 2);
            let mut x = v.clone();
            let mut buffers = ViscousBuffers::default();
            let info =
                solve_backward_euler(&nl, &op, &[], dt, &v, &mut x, 1e-12, 500, &mut buffers);
            eprintln!("{form:?}, dt = 40 explicit limits: {info:?}");
            assert!(info.converged && info.iterations < 150, "{info:?}");
            let mut lx = Vec::new();
            op.apply(&nl, &x, &mut lx);
            let bnorm = v.iter().map(|a| a.norm_squared()).sum::<f64>().sqrt();
            let res = x
                .iter()
                .zip(&lx)
                .zip(&v)
                .map(|((x, l), b)| (x - l * dt - b).norm_squared())
                .sum::<f64>()
                .sqrt();
            assert!(res < 1e-11 * bnorm, "{form:?}: residual {res} of {bnorm}");
            let mut again = v.clone();
            solve_backward_euler(&nl, &op, &[], dt, &v, &mut again, 1e-12, 500, &mut buffers);
            assert!(x == again, "two solves of one system differ");
            // Dissipative: the solve takes energy out of the field.
            let e = |u: &[Vector<2>]| u.iter().map(|a| a.norm_squared()).sum::<f64>();
            assert!(e(&x) < e(&v), "{form:?}: energy {} -> {}", e(&v), e(&x));
        }
    }
}
