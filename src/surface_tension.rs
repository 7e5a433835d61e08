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
}

/// A surface-tension model: acceleration of every particle from the current positions.
pub trait SurfaceTension<const D: usize>: Send {
    /// Name for reports (`rbf`, `morris`, `none`).
    fn name(&self) -> &'static str;
    /// The acceleration on every particle; `nl` is the neighbour list at the current positions.
    fn compute(
        &mut self,
        particles: &Particles<D>,
        nl: &NeighborList<D>,
    ) -> Result<SurfaceForce<D>, String>;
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
    ) -> Result<SurfaceForce<D>, String> {
        let n = particles.len();
        Ok(SurfaceForce {
            accel: vec![Vector::<D>::zeros(); n],
            curvature: vec![0.0; n],
            normal: vec![Vector::<D>::zeros(); n],
        })
    }
    fn sigma(&self) -> f64 {
        0.0
    }
}
