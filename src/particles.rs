//! Particle state in structure-of-arrays form.

use crate::Vector;

/// The state of all particles. Every per-particle vector has the same length; reordering
/// (for memory locality) moves every field together, and `id` keeps each particle's identity.
#[derive(Clone, Debug, Default)]
pub struct Particles<const D: usize> {
    /// Positions.
    pub pos: Vec<Vector<D>>,
    /// Velocities.
    pub vel: Vec<Vector<D>>,
    /// Pressure from the last projection.
    pub pressure: Vec<f64>,
    /// `dp/dt` over the last step, for the extrapolated warm start of the pressure solve.
    pub pressure_rate: Vec<f64>,
    /// Summation density `m sum_j W_ij` (a diagnostic: the solver itself is incompressible).
    pub density: Vec<f64>,
    /// Free-surface flag of the last projection (pressure held at zero).
    pub free_surface: Vec<bool>,
    /// Curvature used by the surface-tension model (zero where none).
    pub curvature: Vec<f64>,
    /// Interface normal used by the surface-tension model (zero where none).
    pub normal: Vec<Vector<D>>,
    /// Surface-tension acceleration of the last step.
    pub surface_accel: Vec<Vector<D>>,
    /// The pressure jump `chi sigma kappa` the surface force carries (zero outside the band),
    /// kept with the acceleration so that a force reused over several steps
    /// ([`crate::solver::TimeStepping::force_interval`]) keeps its surface pressure.
    pub surface_jump: Vec<f64>,
    /// Permanent particle number, kept through reordering.
    pub id: Vec<u32>,
    /// Mass of every particle (all equal).
    pub mass: f64,
    /// Reference density `rho_0`.
    pub rho0: f64,
}

impl<const D: usize> Particles<D> {
    /// Particles at `pos` with velocities `vel`, each of mass `rho0 * spacing^D`.
    pub fn new(pos: Vec<Vector<D>>, vel: Vec<Vector<D>>, rho0: f64, spacing: f64) -> Self {
        assert_eq!(pos.len(), vel.len());
        let n = pos.len();
        Self {
            pos,
            vel,
            pressure: vec![0.0; n],
            pressure_rate: vec![0.0; n],
            density: vec![rho0; n],
            free_surface: vec![false; n],
            curvature: vec![0.0; n],
            normal: vec![Vector::<D>::zeros(); n],
            surface_accel: vec![Vector::<D>::zeros(); n],
            surface_jump: vec![0.0; n],
            id: (0..n as u32).collect(),
            mass: rho0 * spacing.powi(D as i32),
            rho0,
        }
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// True when there is no particle.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Nominal particle volume `m / rho_0`.
    pub fn volume(&self) -> f64 {
        self.mass / self.rho0
    }

    /// Puts particle `order[k]` at place `k`, for every field.
    pub fn reorder(&mut self, order: &[u32]) {
        fn permute<T: Copy>(v: &mut Vec<T>, order: &[u32]) {
            *v = order.iter().map(|&k| v[k as usize]).collect();
        }
        permute(&mut self.pos, order);
        permute(&mut self.vel, order);
        permute(&mut self.pressure, order);
        permute(&mut self.pressure_rate, order);
        permute(&mut self.density, order);
        permute(&mut self.free_surface, order);
        permute(&mut self.curvature, order);
        permute(&mut self.normal, order);
        permute(&mut self.surface_accel, order);
        permute(&mut self.surface_jump, order);
        permute(&mut self.id, order);
    }

    /// Total kinetic energy `sum m |v|^2 / 2`.
    pub fn kinetic_energy(&self) -> f64 {
        0.5 * self.mass * self.vel.iter().map(|v| v.norm_squared()).sum::<f64>()
    }

    /// Largest particle speed.
    pub fn max_speed(&self) -> f64 {
        self.vel.iter().map(|v| v.norm()).fold(0.0, f64::max)
    }

    /// Centre of mass.
    pub fn centroid(&self) -> Vector<D> {
        let mut c = Vector::<D>::zeros();
        for x in &self.pos {
            c += x;
        }
        c / self.len().max(1) as f64
    }

    /// Total linear momentum.
    pub fn momentum(&self) -> Vector<D> {
        let mut p = Vector::<D>::zeros();
        for v in &self.vel {
            p += v;
        }
        p * self.mass
    }
}
