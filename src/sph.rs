//! The discrete SPH operators of the paper (Section II) over a [`NeighborList`].
//!
//! All particles have the same mass `m`; the projection method keeps the density at `rho_0`, so the
//! operators use `rho_0` and the nominal volume `V = m / rho_0` throughout. The operators the
//! step calls every step write into a caller's vector (`out`), which the step keeps, so that no
//! step allocates them again.

use crate::Vector;
use crate::kernel::Kernel;
use crate::neighbors::NeighborList;
use rayon::prelude::*;

/// Summation density `rho_i = m (W(0) + sum_j W_ij)`.
pub fn summation_density<const D: usize>(
    nl: &NeighborList<D>,
    kernel: &impl Kernel,
    mass: f64,
) -> Vec<f64> {
    let w0 = kernel.w(0.0);
    (0..nl.len())
        .into_par_iter()
        .map(|i| mass * (w0 + nl.of(i).iter().map(|p| kernel.w(p.r())).sum::<f64>()))
        .collect()
}

/// Divergence of position `div r_i = -sum_j V r_ij . grad W_ij`: `D` in the bulk, about half of
/// that at a free surface (the free-surface criterion).
pub fn position_divergence<const D: usize>(nl: &NeighborList<D>, volume: f64, out: &mut Vec<f64>) {
    (0..nl.len())
        .into_par_iter()
        .map(|i| -volume * nl.of(i).iter().map(|p| p.rij_dot_grad_w()).sum::<f64>())
        .collect_into_vec(out)
}

/// Velocity divergence `div v_i = sum_j V (v_j - v_i) . grad W_ij`.
pub fn divergence<const D: usize>(
    nl: &NeighborList<D>,
    v: &[Vector<D>],
    volume: f64,
    out: &mut Vec<f64>,
) {
    (0..nl.len())
        .into_par_iter()
        .map(|i| {
            volume
                * nl.of(i)
                    .iter()
                    .map(|p| (v[p.j()] - v[i]).dot(&p.grad_w()))
                    .sum::<f64>()
        })
        .collect_into_vec(out)
}

/// The pair term of a discrete pressure gradient `sum_j m / rho^2 term(p_i, p_j) grad W_ij`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GradientForm {
    /// `p_i + p_j`: pair forces cancel and linear momentum is conserved; a pressure `P` on a
    /// particle whose kernel a free surface cuts pushes it by `2 P grad C / rho` (the balance of
    /// the surface-tension force, [`crate::projection::surface_pressure`]).
    Symmetric,
    /// `p_j - p_i`: zero for a uniform pressure wherever the kernel is cut, so a free surface is
    /// not pushed by the pressure it carries (used for the part of the pressure the hydrostatic
    /// pressure leaves, [`crate::solver::Simulation::hydrostatic`]).
    Difference,
}

impl GradientForm {
    /// The pair's pressure term.
    #[inline]
    pub fn term(self, p_i: f64, p_j: f64) -> f64 {
        match self {
            GradientForm::Symmetric => p_i + p_j,
            GradientForm::Difference => p_j - p_i,
        }
    }
}

/// Pressure acceleration `grad p_i / rho_i = sum_j m (p_i/rho^2 + p_j/rho^2) grad W_ij`: the
/// symmetric form, so that pair forces cancel and linear momentum is conserved.
pub fn pressure_gradient<const D: usize>(
    nl: &NeighborList<D>,
    p: &[f64],
    mass: f64,
    rho: f64,
    out: &mut Vec<Vector<D>>,
) {
    pressure_gradient_in(GradientForm::Symmetric, nl, p, mass, rho, out)
}

/// Pressure acceleration `sum_j m / rho^2 form(p_i, p_j) grad W_ij` in either [`GradientForm`].
pub fn pressure_gradient_in<const D: usize>(
    form: GradientForm,
    nl: &NeighborList<D>,
    p: &[f64],
    mass: f64,
    rho: f64,
    out: &mut Vec<Vector<D>>,
) {
    let c = mass / (rho * rho);
    (0..nl.len())
        .into_par_iter()
        .map(|i| {
            let mut g = Vector::<D>::zeros();
            for q in nl.of(i) {
                g += q.grad_w() * form.term(p[i], p[q.j()]);
            }
            g * c
        })
        .collect_into_vec(out)
}

/// The discrete viscous term of the predictor.
///
/// Both are pairwise (momentum is conserved) and both converge to `nu lap v` inside the fluid;
/// they differ where the kernel is cut by a free surface. Morris's form dissipates
/// `mu |v_i - v_j|^2`-like pair energy, whose continuum limit is `mu int |grad v|^2`; the
/// Monaghan form dissipates `(v_ij . r_ij)^2`, whose limit is `2 mu int e : e` (`e` the strain
/// rate), the dissipation of a Newtonian fluid with a stress-free surface. For the potential
/// flow of an oscillating drop `|grad v|^2 = e : e`, so Morris's form damps at half the rate.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ViscousForm {
    /// Morris, Fox & Zhu (1997), the paper's viscous term (Section II) (see [`viscous_acceleration`]).
    #[default]
    Morris,
    /// Monaghan & Gingold (1983) / Monaghan (2005): `sum_j 2 (D + 2) nu m/rho (v_ij . r_ij)
    /// grad W_ij / (r_ij^2 + zeta^2 h^2)`. It reads the fourth moment of the particle layout,
    /// which on a square lattice at h = dx is anisotropic: a shear along a lattice axis sees 17%
    /// less viscosity, one at 45 degrees 6% more (1.1% and 0.4% at h = 2 dx). Measured on the
    /// oscillating drop (R/dx = 20, mu = 0.02, h = dx): damping 4.28 / 4.11 1/s at sigma = 0.05 /
    /// 0.2 against Lamb's 3.47 (Morris: 1.25 / 2.34), but periods +4.6 / +5.3% long (Morris:
    /// +2.6 / +1.1%), so it is not the default.
    Monaghan,
    /// Morris's term plus the divergence of the transposed velocity gradient, `(mu / rho) div
    /// (grad v)^T` ([`add_transposed_stress`]): together the divergence of the Newtonian stress
    /// `mu (grad v + grad v^T)`. At a free surface the two differ: the Laplacian form alone
    /// dissipates `mu int |grad v|^2`, half of the Newtonian `2 mu int D : D` in a pure strain
    /// (a lattice disc in the strain `(x, -y)`: 0.456 / 0.472 / 0.481 of `16 nu / R^2` at R/dx 10
    /// / 20 / 40 with Morris's term alone, 0.946 / 0.948 / 0.952 with the transposed part,
    /// `tests/newtonian.rs`). In the
    /// bulk of an incompressible flow the added part is `mu grad (div v)`, zero to the
    /// projection's tolerance.
    Newtonian,
}

/// Viscous acceleration `(mu/rho_i) lap v_i` in `form`. Morris et al. (1997):
/// `sum_j 8 mu m (v_i - v_j) r_ij . grad W_ij / ((rho_i + rho_j)^2 (r_ij^2 + zeta^2 h^2))`;
/// Monaghan: see [`ViscousForm::Monaghan`].
#[allow(clippy::too_many_arguments)]
pub fn viscous_acceleration<const D: usize>(
    nl: &NeighborList<D>,
    v: &[Vector<D>],
    form: ViscousForm,
    mu: f64,
    mass: f64,
    rho: f64,
    eps2: f64,
    out: &mut Vec<Vector<D>>,
) {
    match form {
        ViscousForm::Morris | ViscousForm::Newtonian => {
            pair_sums(nl, v, 8.0 * mu * mass / (4.0 * rho * rho), out, |vij, p| {
                vij * (p.rij_dot_grad_w() / (p.r2() + eps2))
            });
            if form == ViscousForm::Newtonian {
                add_transposed_stress(nl, v, mu, mass / rho, rho, out);
            }
        }
        ViscousForm::Monaghan => {
            let c = 2.0 * (D as f64 + 2.0) * mu * mass / (rho * rho);
            pair_sums(nl, v, c, out, |vij, p| {
                p.grad_w() * (vij.dot(&p.rij()) / (p.r2() + eps2))
            })
        }
    }
}

/// Where the kernel's first moment `M_i` (the identity in the bulk, about 0.5 along the normal
/// of a free surface) has an inverse of Frobenius norm above `1 / MOMENT_FLOOR` (an eigenvalue
/// below it, or near it), [`corrected_velocity_gradient`] leaves the gradient uncorrected: a
/// particle with too few neighbours to span the space.
pub const MOMENT_FLOOR: f64 = 0.25;

/// The velocity gradient corrected by the kernel's first moment, `G~_i = G_i M_i^-1` with
/// `M_i = sum_j V (x_j - x_i) (x) grad W_ij` and `G_i` of [`velocity_gradient`] (exact for a
/// linear field at every particle with a full-rank `M_i`, free-surface ones included), and the
/// correction `K_i = M_i^-T` (the identity where `M_i` is nearly singular, [`MOMENT_FLOOR`]).
pub fn corrected_velocity_gradient<const D: usize>(
    nl: &NeighborList<D>,
    v: &[Vector<D>],
    volume: f64,
) -> Vec<(crate::Matrix<D>, crate::Matrix<D>)> {
    (0..nl.len())
        .into_par_iter()
        .map(|i| corrected_gradient_at(nl, v, volume, i))
        .collect()
}

/// Particle `i`'s `(G~_i, K_i)` of [`corrected_velocity_gradient`].
fn corrected_gradient_at<const D: usize>(
    nl: &NeighborList<D>,
    v: &[Vector<D>],
    volume: f64,
    i: usize,
) -> (crate::Matrix<D>, crate::Matrix<D>) {
    let (mut g, mut m) = (crate::Matrix::<D>::zeros(), crate::Matrix::<D>::zeros());
    for p in nl.of(i) {
        let gw = p.grad_w().transpose();
        g += (v[p.j()] - v[i]) * gw;
        m -= p.rij() * gw;
    }
    let (g, m) = (g * volume, m * volume);
    // `M` is symmetric positive semi-definite; the Frobenius norm of its inverse bounds the
    // inverse of its smallest eigenvalue.
    match m
        .try_inverse()
        .filter(|inv| inv.norm() <= 1.0 / MOMENT_FLOOR)
    {
        Some(inv) => (g * inv, inv.transpose()),
        None => (g, crate::Matrix::<D>::identity()),
    }
}

/// Adds `(mu / rho) div (grad v)^T` to `out`: the stress `S_i = mu G~_i^T K_i` of the corrected
/// gradient ([`corrected_velocity_gradient`]) in the symmetric divergence of the pressure
/// gradient, `(V / rho) sum_j (S_i + S_j) grad W_ij`. That divergence is the adjoint of the
/// difference gradient, so the term's power is exactly `-mu sum_i V tr(G~_i G~_i)`: for a linear
/// field `mu int tr(grad v grad v)` to quadrature, at a free surface too (no stress beyond it, as
/// no pressure is in the corrector), and on disordered particles, where the uncorrected gradient's
/// `tr(G G)` of a vortex does not integrate to zero (Taylor–Green with shifting: 2.7% less
/// dissipation than Morris's form alone).
pub fn add_transposed_stress<const D: usize>(
    nl: &NeighborList<D>,
    v: &[Vector<D>],
    mu: f64,
    volume: f64,
    rho: f64,
    out: &mut [Vector<D>],
) {
    let stress: Vec<crate::Matrix<D>> = (0..nl.len())
        .into_par_iter()
        .map(|i| {
            let (g, k) = corrected_gradient_at(nl, v, volume, i);
            g.transpose() * k * mu
        })
        .collect();
    let c = volume / rho;
    out.par_iter_mut().enumerate().for_each(|(i, o)| {
        let mut a = Vector::<D>::zeros();
        for p in nl.of(i) {
            a += (stress[i] + stress[p.j()]) * p.grad_w();
        }
        *o += a * c;
    });
}

/// `out_i = c sum_j term(v_i - v_j, pair_ij)`, in parallel over particles.
fn pair_sums<const D: usize>(
    nl: &NeighborList<D>,
    v: &[Vector<D>],
    c: f64,
    out: &mut Vec<Vector<D>>,
    term: impl Fn(Vector<D>, &crate::neighbors::Pair<D>) -> Vector<D> + Sync,
) {
    (0..nl.len())
        .into_par_iter()
        .map(|i| {
            let mut a = Vector::<D>::zeros();
            for p in nl.of(i) {
                a += term(v[i] - v[p.j()], p);
            }
            a * c
        })
        .collect_into_vec(out)
}

/// Weight `a_ij >= 0` of the Cummins–Rudman Laplacian `lap p_i / rho = sum_j a_ij (p_j - p_i)`:
/// `a_ij = 8 m / (rho_i + rho_j)^2 (-r_ij . grad W_ij) / (r_ij^2 + zeta^2 h^2)`.
#[inline]
pub fn laplacian_weight<const D: usize>(
    p: &crate::neighbors::Pair<D>,
    mass: f64,
    rho: f64,
    eps2: f64,
) -> f64 {
    8.0 * mass / (4.0 * rho * rho) * (-p.rij_dot_grad_w()) / (p.r2() + eps2)
}

/// Gradient of a scalar field in its difference form, `sum_j V (f_j - f_i) grad W_ij`.
pub fn gradient_difference<const D: usize>(
    nl: &NeighborList<D>,
    f: &[f64],
    volume: f64,
) -> Vec<Vector<D>> {
    (0..nl.len())
        .into_par_iter()
        .map(|i| {
            let mut g = Vector::<D>::zeros();
            for p in nl.of(i) {
                g += p.grad_w() * (f[p.j()] - f[i]);
            }
            g * volume
        })
        .collect()
}

/// Velocity gradient `(grad v)_i = sum_j V (v_j - v_i) (x) grad W_ij`, as the matrix
/// `G[a][b] = d v_a / d x_b`, so that `G dr` is the change of `v` over a displacement `dr`.
pub fn velocity_gradient<const D: usize>(
    nl: &NeighborList<D>,
    v: &[Vector<D>],
    volume: f64,
    out: &mut Vec<crate::Matrix<D>>,
) {
    (0..nl.len())
        .into_par_iter()
        .map(|i| {
            let mut g = crate::Matrix::<D>::zeros();
            for p in nl.of(i) {
                g += (v[p.j()] - v[i]) * p.grad_w().transpose();
            }
            g * volume
        })
        .collect_into_vec(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::QuinticSpline;
    use crate::neighbors::Domain;

    /// The transposed stress is the adjoint pair of the difference gradient: its power on any
    /// velocity field is `-mu sum_i V tr(G_i G_i)`, here on a lattice disc (a free surface all
    /// round) with a random field.
    #[test]
    fn the_transposed_stress_dissipates_exactly_its_quadratic_form() {
        let dx = 0.1;
        let mut seed = 7u64;
        let mut rand = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        // A disc of jittered lattice particles, so that the moments differ from particle to
        // particle.
        let x: Vec<Vector<2>> =
            crate::interface::shapes::lattice_particles(|p: &Vector<2>| p.norm() < 1.0, 1.2, dx)
                .into_iter()
                .map(|p| p + Vector::<2>::new(rand(), rand()) * (0.2 * dx))
                .collect();
        let k = QuinticSpline::new(dx, 2);
        let nl = NeighborList::build(&x, &k, &Domain::Free);
        let v: Vec<Vector<2>> = x.iter().map(|_| Vector::<2>::new(rand(), rand())).collect();
        let (vol, mu, rho) = (dx * dx, 0.3, 2.0);
        let mut a = vec![Vector::<2>::zeros(); x.len()];
        add_transposed_stress(&nl, &v, mu, vol, rho, &mut a);
        let power: f64 = v.iter().zip(&a).map(|(v, a)| rho * vol * v.dot(a)).sum();
        let form: f64 = corrected_velocity_gradient(&nl, &v, vol)
            .iter()
            .map(|(g, _)| -mu * vol * (g * g).trace())
            .sum();
        assert!(
            (power - form).abs() < 1e-10 * form.abs(),
            "{power} against {form}"
        );
        // The corrected gradient of a linear field is exact at every particle with a full moment
        // (to the pairs' single precision).
        let b = crate::Matrix::<2>::new(0.3, -1.1, 0.7, 0.2);
        let lin: Vec<Vector<2>> = x.iter().map(|p| b * p).collect();
        let exact = corrected_velocity_gradient(&nl, &lin, vol)
            .iter()
            .filter(|(g, _)| (g - b).norm() < 1e-5)
            .count();
        assert!(
            exact as f64 > 0.95 * x.len() as f64,
            "{exact} of {}",
            x.len()
        );
    }

    fn periodic_lattice(n: usize) -> (Vec<Vector<2>>, Domain<2>, f64) {
        let dx = 1.0 / n as f64;
        let x = (0..n * n)
            .map(|k| Vector::<2>::new(((k % n) as f64 + 0.5) * dx, ((k / n) as f64 + 0.5) * dx))
            .collect();
        let d = Domain::Periodic {
            min: Vector::<2>::zeros(),
            max: Vector::<2>::repeat(1.0),
        };
        (x, d, dx)
    }

    #[test]
    fn divergence_of_a_linear_field_and_of_position() {
        let (x, dom, dx) = periodic_lattice(40);
        let k = QuinticSpline::new(dx, 2);
        let nl = NeighborList::build(&x, &k, &dom);
        let vol = dx * dx;
        let mut divr = Vec::new();
        position_divergence(&nl, vol, &mut divr);
        assert!(divr.iter().all(|d| (d - 2.0).abs() < 5e-3), "{}", divr[0]);
        let rho = summation_density(&nl, &k, vol);
        assert!(rho.iter().all(|r| (r - 1.0).abs() < 1e-3), "{}", rho[0]);
    }

    #[test]
    fn viscous_operator_is_the_laplacian_of_a_sine() {
        let (x, dom, dx) = periodic_lattice(50);
        let kw = 2.0 * std::f64::consts::PI;
        let v: Vec<Vector<2>> = x
            .iter()
            .map(|p| Vector::<2>::new((kw * p.y).sin(), 0.0))
            .collect();
        let accel = |form, h: f64| {
            let k = QuinticSpline::new(h, 2);
            let nl = NeighborList::build(&x, &k, &dom);
            let mut a = Vec::new();
            viscous_acceleration(&nl, &v, form, 1.0, dx * dx, 1.0, 0.01 * h * h, &mut a);
            a
        };
        let max_diff = |a: &[Vector<2>], b: &[Vector<2>]| {
            a.iter()
                .zip(b)
                .map(|(a, b)| (a - b).norm())
                .fold(0.0, f64::max)
                / (kw * kw)
        };
        let exact: Vec<Vector<2>> = v.iter().map(|v| -v * (kw * kw)).collect();
        let morris = accel(ViscousForm::Morris, dx);
        assert!(
            max_diff(&morris, &exact) < 0.01,
            "{}",
            max_diff(&morris, &exact)
        );
        // The Monaghan form reads the lattice's fourth moment, which at h = dx is 17% from
        // isotropic for a shear along a lattice axis and 1.1% at h = 2 dx (Morris's form reads
        // only the second, isotropic on a square lattice); at h = 2 dx both carry the same
        // smoothing error (2.3% at k h = 0.25), so they are compared with each other there.
        let (morris2, monaghan2) = (
            accel(ViscousForm::Morris, 2.0 * dx),
            accel(ViscousForm::Monaghan, 2.0 * dx),
        );
        let d = max_diff(&monaghan2, &morris2);
        assert!(d < 0.015, "Monaghan against Morris at h = 2 dx: {d}");
    }

    /// The dissipation `-sum_i m v_i . a_i` of the strain `v = (x, -y)` on a disc of radius 1
    /// (a potential flow; `a = 0` inside, so all of it comes from the rows the surface cuts):
    /// a Newtonian fluid with a free surface dissipates `2 mu int e : e = 4 mu pi`, Morris's form
    /// `mu int |grad v|^2 = 2 mu pi`, half of it. Measured at h = 1.5 dx: 0.477 and 0.987 of the
    /// Newtonian rate; at h = dx, 0.483 and 1.130 (the lattice anisotropy of the Monaghan form,
    /// see [`ViscousForm::Monaghan`]); at h = 2 dx, 0.471 and 0.952. The Newtonian form (Morris's
    /// plus the transposed part) at h = 1.5 dx: 0.977.
    #[test]
    fn monaghan_form_dissipates_a_free_strain_at_the_newtonian_rate() {
        let dx = 1.0 / 30.0;
        let x = crate::layout::Shape::Circle {
            center: Vector::<2>::zeros(),
            radius: 1.0,
        }
        .lattice(dx);
        let k = QuinticSpline::new(1.5 * dx, 2);
        let nl = NeighborList::build(&x, &k, &Domain::Free);
        let v: Vec<Vector<2>> = x.iter().map(|p| Vector::<2>::new(p.x, -p.y)).collect();
        let (mu, mass) = (1.0, dx * dx);
        let area = x.len() as f64 * mass;
        let newtonian = 4.0 * mu * area;
        let mut ratios = Vec::new();
        for form in [
            ViscousForm::Morris,
            ViscousForm::Monaghan,
            ViscousForm::Newtonian,
        ] {
            let mut a = Vec::new();
            viscous_acceleration(&nl, &v, form, mu, mass, 1.0, 0.01 * dx * dx, &mut a);
            let p: f64 = -a.iter().zip(&v).map(|(a, v)| mass * a.dot(v)).sum::<f64>();
            ratios.push(p / newtonian);
        }
        eprintln!(
            "dissipation / (2 mu int e:e): Morris {:.4}, Monaghan {:.4}, Newtonian {:.4}",
            ratios[0], ratios[1], ratios[2]
        );
        assert!((ratios[0] - 0.5).abs() < 0.04, "Morris {}", ratios[0]);
        assert!((ratios[1] - 1.0).abs() < 0.03, "Monaghan {}", ratios[1]);
        assert!((ratios[2] - 1.0).abs() < 0.05, "Newtonian {}", ratios[2]);
    }

    #[test]
    fn pressure_gradient_of_a_linear_field() {
        let (x, dom, dx) = periodic_lattice(40);
        let k = QuinticSpline::new(dx, 2);
        let nl = NeighborList::build(&x, &k, &dom);
        let kw = 2.0 * std::f64::consts::PI;
        let p: Vec<f64> = x.iter().map(|q| (kw * q.x).cos()).collect();
        let mut g = Vec::new();
        pressure_gradient(&nl, &p, dx * dx, 1.0, &mut g);
        for (gi, xi) in g.iter().zip(&x) {
            assert!((gi.x + kw * (kw * xi.x).sin()).abs() < 0.01 * kw);
            assert!(gi.y.abs() < 1e-9);
        }
    }
}
