//! Surface-tension models: one trait, and the models that implement it.
//!
//! The solver asks a model for an acceleration per particle at the start of a step; the
//! projection is untouched by the choice of model.

use crate::Vector;
use crate::neighbors::NeighborList;
use crate::particles::Particles;

/// Per-particle output of a surface-tension model.
#[derive(Clone, Debug, Default)]
pub struct SurfaceForce<const D: usize> {
    /// Acceleration `F_s / rho`.
    pub accel: Vec<Vector<D>>,
    /// Total curvature used (zero where the model applies no force).
    pub curvature: Vec<f64>,
    /// Unit outward interface normal used (zero where none).
    pub normal: Vec<Vector<D>>,
    /// The pressure jump `chi sigma kappa_i` whose share the force applies at each particle (zero
    /// outside the band): with `|grad C_sph|` the acceleration is `jump |grad C_sph| / rho`.
    pub jump: Vec<f64>,
    /// The one-phase correction `chi` the force was made with.
    pub chi: f64,
}

impl<const D: usize> SurfaceForce<D> {
    /// Keeps the first `n` particles' values: a force computed on a set with extra particles
    /// (the walls' images, [`crate::walls::wetting`]) cut back to the fluid.
    pub fn truncate(&mut self, n: usize) {
        self.accel.truncate(n);
        self.curvature.truncate(n);
        self.normal.truncate(n);
        self.jump.truncate(n);
    }
}

/// `model`'s force on `particles` computed beside `extra` points (a wall's images of the fluid,
/// a periodic box's images across its faces), cut back to the particles. Without extra points it
/// is the model on the particles alone, with the step's neighbour list `nl`; with them the model
/// searches the whole set itself.
pub fn compute_beside<const D: usize>(
    model: &mut dyn SurfaceTension<D>,
    particles: &Particles<D>,
    nl: &NeighborList<D>,
    extra: Vec<Vector<D>>,
    out: &mut SurfaceForce<D>,
) -> Result<(), String> {
    if extra.is_empty() {
        return model.compute(particles, nl, out);
    }
    let n = particles.len();
    let mut pos = Vec::with_capacity(n + extra.len());
    pos.extend_from_slice(&particles.pos);
    pos.extend(extra);
    let with_extra = Particles {
        pos,
        mass: particles.mass,
        rho0: particles.rho0,
        ..Particles::default()
    };
    model.compute(&with_extra, nl, out)?;
    out.truncate(n);
    Ok(())
}

/// A surface-tension model: acceleration of every particle from the current positions.
pub trait SurfaceTension<const D: usize>: Send {
    /// Name for reports (`rbf`, `morris`, `none`).
    fn name(&self) -> &'static str;
    /// The acceleration on every particle, written into `out` (whose vectors the step keeps
    /// from one step to the next); `nl` is the neighbour list at the current positions.
    fn compute(
        &mut self,
        particles: &Particles<D>,
        nl: &NeighborList<D>,
        out: &mut SurfaceForce<D>,
    ) -> Result<(), String>;
    /// Surface-tension coefficient `sigma` (zero for no model), for the capillary time-step limit.
    fn sigma(&self) -> f64;
}

/// No surface tension.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoSurfaceTension;

impl<const D: usize> SurfaceTension<D> for NoSurfaceTension {
    fn name(&self) -> &'static str {
        "none"
    }
    fn compute(
        &mut self,
        particles: &Particles<D>,
        _nl: &NeighborList<D>,
        out: &mut SurfaceForce<D>,
    ) -> Result<(), String> {
        let n = particles.len();
        out.chi = 0.0;
        for v in [&mut out.accel, &mut out.normal] {
            v.clear();
            v.resize(n, Vector::<D>::zeros());
        }
        for v in [&mut out.curvature, &mut out.jump] {
            v.clear();
            v.resize(n, 0.0);
        }
        Ok(())
    }
    fn sigma(&self) -> f64 {
        0.0
    }
}

use crate::interface::contour::colour_contour_near;
use crate::interface::{
    self, ColorSampler, Reconstruction, ReconstructionParams, color, isosurface,
};
use crate::kernel::{AnyKernel, Kernel};
use crate::neighbors::Domain;
use rayon::prelude::*;
use std::any::Any;

/// How the one-phase correction `chi` of the surface delta function is set (paper Section IV-B).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Chi {
    /// [`Chi::Interface`] in 2D, [`CHI_FALLBACK`] in 3D. In 3D Eq. 5's `chi` exceeds 2 by the
    /// band's curvature (2.15, 2.08, 2.03 on lattice spheres of R/dx 6, 10, 20), and the surface
    /// pressure `chi sigma kappa / 2` the projection balances the force with carries that excess
    /// into the jump: a sphere's Laplace jump is +10.7% / +6.1% at R/dx 6 / 10 with it, +2.5% /
    /// +1.7% with 2. In 2D Eq. 5 gives 2.07 to 1.99 over R/dx 6 to 40 and the studies are
    /// validated with it.
    Auto,
    /// So that Eq. 5 holds on the current particles: `sum_band V chi |grad C_sph| / [C]` equals the
    /// length (2D) or area (3D) of the model's interface: the reconstructed one for `rbf`, the
    /// level set `C_sph = C_I` for `morris`.
    Interface,
    /// A fixed value.
    Fixed(f64),
}

impl Chi {
    /// Whether `chi` comes from the interface's measure in dimension `d`.
    fn measured(self, d: usize) -> bool {
        match self {
            Chi::Interface => true,
            Chi::Auto => d == 2,
            Chi::Fixed(_) => false,
        }
    }
}

/// `chi` wherever no interface length or area is available (no band, other dimensions, `auto`
/// in 3D): the two-phase delta function integrates to one over both sides of the interface, one
/// phase holds about half of it.
pub const CHI_FALLBACK: f64 = 2.0;

/// `chi = measure / sum_band V |grad C_sph|`, the measure the interface's length (2D) or area
/// (3D).
fn chi_from_measure(measure: f64, weights: &[f64], volume: f64) -> f64 {
    let s: f64 = weights.iter().sum::<f64>() * volume;
    if s > 0.0 && measure > 0.0 {
        measure / s
    } else {
        CHI_FALLBACK
    }
}

/// Which way the `rbf` model's force points at a band particle (`surface_tension.force_direction`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ForceDirection {
    /// Along the fit's normal, `-jump |grad C_sph| n_rbf / rho` (the paper's Section IV-B).
    #[default]
    Fit,
    /// Along the SPH colour gradient, `jump grad C_sph / rho`, the fit giving the curvature only,
    /// with the part of the surface pressure's gradient along the interface that the cut kernel
    /// misses added (`tangential_pressure_deficit`). With the symmetric pressure gradient a
    /// uniform pressure `P` pushes a particle by `2 P grad C_sph / rho`
    /// ([`crate::projection::surface_pressure`]), so on a drop of uniform curvature this force is
    /// that push for `P = jump / 2` whatever the particles' staircase: a balanced force. Along the
    /// fit's normal the difference between that normal and the colour's direction is left
    /// unbalanced, and drives the currents of a drop at rest. The price is in the damping of a
    /// moving drop and at walls, so [`ForceDirection::Fit`] is the default
    /// (`docs/validation/currents.md` measures both).
    Colour,
}

/// What the pressure gradient of the surface pressure `p_s` ([`surface_pressure`]) misses along
/// the interface at each band particle: `(I - n n^T) (A^-1 - I) G`, with
/// `G = sum_j V (p_j - p_i) grad W_ij` the difference form of its gradient and
/// `A = -sum_j V grad W_ij r_ij^T` the kernel's first moment, the identity in the bulk and about
/// half of it where the free surface cuts the kernel.
///
/// Why: along the colour's gradient the force and the push of `p_s` cancel where the jump is
/// uniform, and what drives a deformed drop is `G`, the difference of `p_s` between neighbours
/// along the interface. At the surface the kernel is cut, so `G` is about half of `grad p_s`
/// there, and the mode-2 stiffness of one step was 0.977 (R/dx 20) with the periods 1-5% long.
/// Adding the missing part, renormalised by `A^-1`, gives 1.067 and periods 2-3% short when
/// all of it is added; its tangential part alone gives 1.007 (`examples/force_direction.rs`).
/// It vanishes where `p_s` is uniform, so the balance at rest is kept. A particle whose moment
/// has a trace below `0.3 D` (a sliver) gets none.
///
/// [`surface_pressure`]: crate::projection::surface_pressure
fn tangential_pressure_deficit<const D: usize>(
    nl: &NeighborList<D>,
    jump: &[f64],
    normal: &[Vector<D>],
    volume: f64,
) -> Vec<Vector<D>> {
    let mut ps = Vec::new();
    if !crate::projection::surface_pressure(jump, &mut ps) {
        return vec![Vector::<D>::zeros(); jump.len()];
    }
    (0..jump.len())
        .into_par_iter()
        .map(|i| {
            if jump[i] == 0.0 {
                return Vector::<D>::zeros();
            }
            let mut g = Vector::<D>::zeros();
            let mut a = nalgebra::SMatrix::<f64, D, D>::zeros();
            for pair in nl.of(i) {
                let gw = pair.grad_w();
                g += gw * (ps[pair.j()] - ps[i]);
                a -= gw * pair.rij().transpose();
            }
            let (g, a) = (g * volume, a * volume);
            match a.try_inverse() {
                Some(inv) if a.trace() > 0.3 * D as f64 => {
                    let missing = inv * g - g;
                    missing - normal[i] * normal[i].dot(&missing)
                }
                _ => Vector::<D>::zeros(),
            }
        })
        .collect()
}

/// The CSF force of both models from the curvature, unit outward normal and weight
/// `|grad C_sph|` of every particle (zero outside the band): the jump `chi sigma kappa_i` and the
/// acceleration `-jump_i |grad C_sph,i| n_i / rho`, inward on a convex drop, or with the
/// colour's gradient given `jump_i grad C_sph,i / rho` ([`ForceDirection::Colour`]).
fn csf<const D: usize>(
    sigma: f64,
    chi: f64,
    rho: f64,
    curvature: Vec<f64>,
    normal: Vec<Vector<D>>,
    weights: &[f64],
    colour_gradient: Option<&[Vector<D>]>,
) -> SurfaceForce<D> {
    let jump: Vec<f64> = curvature
        .iter()
        .zip(weights)
        .map(|(k, &w)| if w > 0.0 { sigma * k * chi } else { 0.0 })
        .collect();
    let accel = match colour_gradient {
        Some(g) => g.iter().zip(&jump).map(|(g, j)| g * (j / rho)).collect(),
        None => normal
            .iter()
            .zip(&jump)
            .zip(weights)
            .map(|((n, j), w)| n * (-j * w / rho))
            .collect(),
    };
    SurfaceForce {
        accel,
        curvature,
        normal,
        jump,
        chi,
    }
}

/// The paper's model (Section IV-B): normal and curvature from the smoothing RBF fit `C_rbf`,
/// delta function `chi |grad C_sph| / [C]` from the SPH colour, `[C] = 1`:
/// `a_i = sigma kappa_i n_i chi |grad C_sph,i| / rho_i`, directed inward for a convex drop.
pub struct RbfCsf {
    /// `sigma`, N/m.
    pub sigma: f64,
    /// Reconstruction parameters.
    pub params: ReconstructionParams,
    /// The `chi` rule.
    pub chi: Chi,
    /// Which way the force points.
    pub direction: ForceDirection,
    /// `chi` of the last step.
    pub last_chi: f64,
    /// Interface length (2D) or area (3D) of the last step (0 where not computed).
    pub last_measure: f64,
    /// Data points of the last fit.
    pub last_data_points: usize,
}

impl RbfCsf {
    /// The model with surface tension `sigma`.
    pub fn new(sigma: f64, params: ReconstructionParams, chi: Chi) -> Self {
        Self {
            sigma,
            params,
            chi,
            direction: ForceDirection::Fit,
            last_chi: f64::NAN,
            last_measure: 0.0,
            last_data_points: 0,
        }
    }
}

/// Length of the `C_rbf = C_I` contour (2D) or area of its surface (3D); `None` in other
/// dimensions.
fn rbf_interface_measure<const D: usize>(rec: &Reconstruction<D>) -> Option<f64> {
    if let Some(rec3) = (rec as &dyn Any).downcast_ref::<Reconstruction<3>>() {
        return Some(rec3.area());
    }
    let rec2 = (rec as &dyn Any).downcast_ref::<Reconstruction<2>>()?;
    Some(rec2.length())
}

/// Length (2D) or area (3D) of the `C_sph = C_I` level set near the particles `near` (for the
/// Morris model); `None` in other dimensions. In 3D the surface is followed from the particles
/// projected onto the level set, within [`interface::SURFACE_REACH`] smoothing lengths of them
/// ([`isosurface::isosurface_near`]).
#[allow(clippy::ptr_arg)] // `Vec` rather than a slice: it is what `Any` can recognise
fn sph_interface_measure<const D: usize>(
    positions: &Vec<Vector<D>>,
    near: &[bool],
    kernel: AnyKernel,
    spacing: f64,
) -> Option<f64> {
    if let Some(pos3) = (positions as &dyn Any).downcast_ref::<Vec<Vector<3>>>() {
        let sampler = ColorSampler::new(pos3, kernel, spacing);
        let seeds: Vec<Vector<3>> = pos3
            .par_iter()
            .zip(near)
            .filter(|(_, n)| **n)
            .filter_map(|(x, _)| sampler.project(x, color::C_INTERFACE, 2.0 * kernel.h()))
            .collect();
        let surface = |g: f64| {
            isosurface::isosurface_near(
                |x| sampler.value(x),
                &seeds,
                g,
                color::C_INTERFACE,
                interface::SURFACE_REACH * kernel.h(),
            )
        };
        return Some(isosurface::extrapolated_area(surface, spacing));
    }
    let pos2: &[Vector<2>] = (positions as &dyn Any).downcast_ref::<Vec<Vector<2>>>()?;
    let sampler = ColorSampler::new(pos2, kernel, spacing);
    let seeds: Vec<Vector<2>> = pos2
        .iter()
        .zip(near)
        .filter(|(_, n)| **n)
        .map(|(x, _)| *x)
        .collect();
    Some(colour_contour_near(|x| sampler.value(x), &seeds, spacing / 4.0, kernel.h()).length)
}

impl<const D: usize> SurfaceTension<D> for RbfCsf {
    fn name(&self) -> &'static str {
        "rbf"
    }
    fn compute(
        &mut self,
        particles: &Particles<D>,
        nl: &NeighborList<D>,
        out: &mut SurfaceForce<D>,
    ) -> Result<(), String> {
        let rec = interface::reconstruct_with_neighbors(&particles.pos, nl, &self.params)
            .map_err(|e| e.to_string())?;
        let weights: Vec<f64> = rec
            .grad_c_sph
            .iter()
            .zip(&rec.in_band)
            .map(|(g, &b)| if b { g.norm() } else { 0.0 })
            .collect();
        let volume = particles.volume();
        let chi = match self.chi {
            Chi::Fixed(c) => c,
            m if !m.measured(D) => CHI_FALLBACK,
            _ => match rbf_interface_measure(&rec) {
                Some(measure) => {
                    self.last_measure = measure;
                    chi_from_measure(measure, &weights, volume)
                }
                None => CHI_FALLBACK,
            },
        };
        self.last_chi = chi;
        self.last_data_points = rec.data_points.len();
        *out = csf(
            self.sigma,
            chi,
            particles.rho0,
            rec.kappa,
            rec.normal,
            &weights,
            (self.direction == ForceDirection::Colour).then_some(rec.grad_c_sph.as_slice()),
        );
        if self.direction == ForceDirection::Colour && nl.len() == particles.len() {
            let extra = tangential_pressure_deficit(nl, &out.jump, &out.normal, volume);
            for (a, e) in out.accel.iter_mut().zip(extra) {
                *a -= e / particles.rho0;
            }
        }
        Ok(())
    }
    fn sigma(&self) -> f64 {
        self.sigma
    }
}

/// The baseline (Morris 2000): CSF with the SPH colour gradient and `kappa = -div n_hat` over
/// neighbours with a valid normal; the same band threshold and `chi` rule as [`RbfCsf`], with
/// "near the interface" meaning a neighbour with a valid normal (there is no reconstruction to
/// measure a depth from), and the interface length from the `C_sph = C_I` contour.
pub struct MorrisCsf {
    /// `sigma`, N/m.
    pub sigma: f64,
    /// Kernel of the colour function.
    pub kernel: AnyKernel,
    /// Particle spacing.
    pub spacing: f64,
    /// The `chi` rule.
    pub chi: Chi,
    /// `chi` of the last step.
    pub last_chi: f64,
}

impl<const D: usize> SurfaceTension<D> for MorrisCsf {
    fn name(&self) -> &'static str {
        "morris"
    }
    fn compute(
        &mut self,
        particles: &Particles<D>,
        nl: &NeighborList<D>,
        out: &mut SurfaceForce<D>,
    ) -> Result<(), String> {
        // The colour's pair sums need the step's list to be of this model's kernel.
        let own;
        let nl = if nl.len() == particles.len() && nl.support() == self.kernel.support() {
            nl
        } else {
            own = NeighborList::build(&particles.pos, &self.kernel, &Domain::Free);
            &own
        };
        let (_, grads) = color::colour_at_particles(nl, &self.kernel, self.spacing);
        let curvature = interface::morris_curvature_in(
            nl,
            &grads,
            &self.kernel,
            self.spacing,
            interface::DEFAULT_BAND_THRESHOLD,
        );
        let in_band: Vec<bool> = curvature.iter().map(|k| k.is_some()).collect();
        let kappa: Vec<f64> = curvature.iter().map(|k| k.unwrap_or(0.0)).collect();
        let weights: Vec<f64> = grads
            .iter()
            .zip(&in_band)
            .map(|(g, &b)| if b { g.norm() } else { 0.0 })
            .collect();
        let chi = match self.chi {
            Chi::Fixed(c) => c,
            m if !m.measured(D) => CHI_FALLBACK,
            _ => match sph_interface_measure(&particles.pos, &in_band, self.kernel, self.spacing) {
                Some(measure) => chi_from_measure(measure, &weights, particles.volume()),
                None => CHI_FALLBACK,
            },
        };
        self.last_chi = chi;
        let normal: Vec<Vector<D>> = grads
            .iter()
            .zip(&in_band)
            .map(|(g, &b)| {
                if b {
                    -g / g.norm()
                } else {
                    Vector::<D>::zeros()
                }
            })
            .collect();
        *out = csf(
            self.sigma,
            chi,
            particles.rho0,
            kappa,
            normal,
            &weights,
            None,
        );
        Ok(())
    }
    fn sigma(&self) -> f64 {
        self.sigma
    }
}

#[cfg(test)]
mod tests {
    use super::tangential_pressure_deficit;
    use crate::Vector;
    use crate::interface::shapes::lattice_particles;
    use crate::kernel::{AnyKernel, KernelKind};
    use crate::neighbors::{Domain, NeighborList};

    /// A lattice disc of radius 10 with a band of the outer two rows, its outward normals, and
    /// its neighbour list with the quintic kernel at `h = dx = 1`.
    fn disc() -> (Vec<Vector<2>>, Vec<bool>, Vec<Vector<2>>, NeighborList<2>) {
        let x = lattice_particles(|x: &Vector<2>| x.norm() < 10.0, 11.0, 1.0);
        let band = x.iter().map(|p| p.norm() > 8.0).collect();
        let normal = x.iter().map(|p| p.normalize()).collect();
        let kernel = AnyKernel::new(KernelKind::default(), 1.0, 2);
        let nl = NeighborList::build(&x, &kernel, &Domain::Free);
        (x, band, normal, nl)
    }

    /// A uniform jump gives a uniform surface pressure, whose gradient nothing misses: the balance
    /// at rest is kept.
    #[test]
    fn a_uniform_jump_misses_nothing() {
        let (x, band, normal, nl) = disc();
        let jump: Vec<f64> = band.iter().map(|&b| if b { 3.0 } else { 0.0 }).collect();
        let deficit = tangential_pressure_deficit(&nl, &jump, &normal, 1.0);
        assert_eq!(deficit.len(), x.len());
        assert!(deficit.iter().all(|d| d.norm() < 1e-12));
    }

    /// A jump varying along the interface as `cos 2 theta`: the deficit is along the interface,
    /// on band particles only, and pushes the same way as the difference form's gradient (it
    /// adds what the cut kernel misses, rather than turning it).
    #[test]
    fn a_varying_jump_adds_along_the_interface() {
        let (x, band, normal, nl) = disc();
        let jump: Vec<f64> = x
            .iter()
            .zip(&band)
            .map(|(p, &b)| {
                if b {
                    1.0 + 0.5 * (2.0 * p[1].atan2(p[0])).cos()
                } else {
                    0.0
                }
            })
            .collect();
        let deficit = tangential_pressure_deficit(&nl, &jump, &normal, 1.0);
        let mut along = 0.0;
        for i in 0..x.len() {
            if !band[i] {
                assert_eq!(deficit[i], Vector::<2>::zeros());
                continue;
            }
            assert!(deficit[i].dot(&normal[i]).abs() < 1e-12);
            // The surface pressure `jump / 2` rises towards theta = 0 from theta in (0, pi / 2):
            // its gradient along the interface points clockwise there.
            let theta = x[i][1].atan2(x[i][0]);
            let t = Vector::<2>::new(-theta.sin(), theta.cos());
            along += deficit[i].dot(&t) * (2.0 * theta).sin();
        }
        assert!(along < 0.0, "{along}");
    }
}
