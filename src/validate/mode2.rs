//! The drop strained into the mode-2 shape: one step from rest gives the stiffness of the discrete
//! force balance, without the initial velocity field's other modes or a fit's noise, to tell a
//! wrong force from a wrong oscillation (the run released from rest is in [`super::modes`]).

use super::modes::mode_moment;
use super::oscillation::{OSC_DENSITY, OscillationSpec};
use crate::surface_tension::ForceDirection;

/// Strains the particles into the mode-2 shape, `x (1 + eps)`, `y (1 - eps)` about the origin.
fn strain_mode2(p: &mut crate::particles::Particles<2>, eps: f64) {
    for x in p.pos.iter_mut() {
        x[0] *= 1.0 + eps;
        x[1] *= 1.0 - eps;
    }
}

/// The mode-2 stiffness of a model's discrete force balance, `(omega_num / omega)^2`: one step
/// from rest of the oscillation study's drop (`R = 4.8e-3` m, `sigma = 0.2`, `mu = 0.02`, no
/// shifting) whose lattice is strained to `x (1 + eps)`, `y (1 - eps)`, the state of the mode-2
/// flow at its largest deformation `a = eps R`. Linear theory accelerates the drop by
/// `-omega^2 (x, -y) eps`; the ratio is the least-squares coefficient of the particles'
/// acceleration `v / dt` along `(x, -y)` (weighted by mass and `r^2`, the mode's generalised
/// force) over that. A ratio of 1.1 makes the period 5% short. `None` when the step fails.
pub fn mode2_stiffness(model: &str, resolution: f64, eps: f64) -> Option<f64> {
    mode2_stiffness_along(model, ForceDirection::Fit, resolution, eps)
}

/// [`mode2_stiffness`] with the `rbf` force along `direction`.
pub fn mode2_stiffness_along(
    model: &str,
    direction: ForceDirection,
    resolution: f64,
    eps: f64,
) -> Option<f64> {
    let (rho, sigma) = (OSC_DENSITY, 0.2);
    let mut spec = OscillationSpec::linear(model, sigma, resolution, 1.0);
    spec.force_direction = direction;
    spec.u0 = 0.0;
    spec.shifting = false;
    let dx = spec.spacing();
    let case = spec.case();
    let mut sim = case.build();
    strain_mode2(&mut sim.particles, eps);
    let n = sim.particles.len() as f64;
    // The strain keeps the area: R from the particle count, a from the mode-2 moment.
    let radius = (n * dx * dx / std::f64::consts::PI).sqrt();
    let c = sim.particles.centroid();
    let amplitude = mode_moment(&sim.particles, 2) / radius;
    let dt = sim.step().ok()?.dt;
    let (mut num, mut den) = (0.0, 0.0);
    for (x, v) in sim.particles.pos.iter().zip(&sim.particles.vel) {
        let (x0, y0) = (x[0] - c[0], x[1] - c[1]);
        num += (v[0] * x0 - v[1] * y0) / dt;
        den += x0 * x0 + y0 * y0;
    }
    let omega2 = 6.0 * sigma / (rho * radius.powi(3));
    Some(-(num / den) / (omega2 * amplitude / radius))
}
