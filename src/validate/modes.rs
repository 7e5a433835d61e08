//! A drop deformed into one mode `r = R + a cos(n theta)` and released from rest: the period of
//! that mode alone, with no initial velocity field and no fit, for n = 2 (the paper's mode) and the
//! higher modes whose lobes the curvature must follow.

use super::oscillation::{OSC_DENSITY, OscillationSpec};
use super::theory::mode_damped_period;
use crate::Vector;
use crate::particles::Particles;
use crate::solver::Simulation;
use std::time::Instant;

/// `Re((z - c)^n)` of a point `x` about `c`, `z = x + i y`.
fn re_power(x: &Vector<2>, c: &Vector<2>, n: u32) -> f64 {
    let (a, b) = (x[0] - c[0], x[1] - c[1]);
    let (mut re, mut im) = (1.0, 0.0);
    for _ in 0..n {
        (re, im) = (re * a - im * b, re * b + im * a);
    }
    re
}

/// `mean Re((z - c)^n)` over the particles about their centroid: `a R^(n-1)` for an edge
/// `r = R + a cos(n theta)` (for n = 2, `mean((x - cx)^2 - (y - cy)^2) = R a`).
pub fn mode_moment(p: &Particles<2>, n: u32) -> f64 {
    let c = p.centroid();
    p.pos.iter().map(|x| re_power(x, &c, n)).sum::<f64>() / p.len().max(1) as f64
}

/// Moves the particles by the incompressible, irrotational displacement
/// `xi = eps R^(2-n) grad(r^n cos(n theta)) / n = eps R^(2-n) (Re z^(n-1), -Im z^(n-1))` about the
/// origin, which moves an edge at `R` to `R + eps R cos(n theta)` (for n = 2 the strain
/// `x (1 + eps)`, `y (1 - eps)`).
pub fn deform_into_mode(p: &mut Particles<2>, n: u32, eps: f64, radius: f64) {
    let scale = eps * radius.powi(2 - n as i32);
    for x in p.pos.iter_mut() {
        let (a, b) = (x[0], x[1]);
        let (mut re, mut im) = (1.0, 0.0);
        for _ in 0..n - 1 {
            (re, im) = (re * a - im * b, re * b + im * a);
        }
        x[0] = a + scale * re;
        x[1] = b - scale * im;
    }
}

/// A drop deformed into mode `n` and released from rest ([`released_mode`]).
#[derive(Clone, Copy, Debug)]
pub struct ReleasedDrop {
    /// Mode number.
    pub mode: u32,
    /// Time between the first two zero crossings of the mode's deformation (NaN if not seen).
    pub half_period: f64,
    /// The damped linear oscillator's, `pi / sqrt(omega_n^2 - gamma_n^2)`.
    pub analytic_half_period: f64,
    /// Deformation `a / R` at release and its most negative value after it.
    pub initial: f64,
    pub overshoot: f64,
    pub steps: usize,
    /// Simulated time the run reached.
    pub time: f64,
    pub wall_seconds: f64,
}

/// The oscillation study's drop (`R = 4.8e-3` m, `mu = 0.02`, shifting as in the study) deformed to
/// `r = R (1 + eps cos(n theta))` ([`deform_into_mode`]) and released from rest, run to the second
/// zero crossing of its deformation `mode_moment / R^n` (less that of the undeformed lattice,
/// whose four-fold symmetry gives mode 4 a small moment of its own). The half period between the
/// two crossings is linear theory's `pi / sqrt(omega_n^2 - gamma_n^2)`, with
/// `omega_n^2 = n (n^2 - 1) sigma / (rho R^3)` and `gamma_n = 2 n (n - 1) nu / R^2`. `Err` when the
/// run stops.
pub fn released_mode(
    model: &str,
    n: u32,
    sigma: f64,
    resolution: f64,
    eps: f64,
) -> Result<ReleasedDrop, String> {
    released_run(
        OscillationSpec::linear(model, sigma, resolution, 1.0),
        n,
        eps,
    )
}

/// [`released_mode`] of the run `spec` (its velocity field and end are replaced: released from
/// rest, run to at most two analytic periods).
pub fn released_run(spec: OscillationSpec, n: u32, eps: f64) -> Result<ReleasedDrop, String> {
    if n < 2 {
        return Err(format!("mode {n}: modes start at 2"));
    }
    let (mut spec, sigma) = (spec.clone(), spec.sigma);
    spec.u0 = 0.0;
    let half = 0.5 * mode_damped_period(n, sigma, spec.viscosity, OSC_DENSITY, spec.radius);
    if !half.is_finite() {
        return Err(format!("mode {n} is overdamped at sigma = {sigma}"));
    }
    spec.end = 4.0 * half;
    let mut sim = spec.case().build();
    let rn = spec.radius.powi(n as i32);
    let base = mode_moment(&sim.particles, n) / rn;
    deform_into_mode(&mut sim.particles, n, eps, spec.radius);
    let deformation = |p: &Particles<2>| mode_moment(p, n) / rn - base;
    run_to_second_crossing(&mut sim, deformation, n, half, spec.end)
}

/// Steps a released drop until its `deformation` has crossed zero twice (or until `end`): the
/// time between the crossings is the half period of the mode, against `analytic_half_period`.
pub(super) fn run_to_second_crossing<const D: usize>(
    sim: &mut Simulation<D>,
    deformation: impl Fn(&Particles<D>) -> f64,
    mode: u32,
    analytic_half_period: f64,
    end: f64,
) -> Result<ReleasedDrop, String> {
    let start = Instant::now();
    let initial = deformation(&sim.particles);
    let (mut d_prev, mut t_prev, mut overshoot) = (initial, sim.time, 0.0f64);
    let mut crossings = Vec::new();
    while crossings.len() < 2 && sim.time < end {
        sim.step().map_err(|e| e.to_string())?;
        let d = deformation(&sim.particles);
        overshoot = overshoot.min(d);
        if d.signum() != d_prev.signum() {
            crossings.push(t_prev + (sim.time - t_prev) * d_prev / (d_prev - d));
        }
        (d_prev, t_prev) = (d, sim.time);
    }
    Ok(ReleasedDrop {
        mode,
        half_period: if crossings.len() == 2 {
            crossings[1] - crossings[0]
        } else {
            f64::NAN
        },
        analytic_half_period,
        initial,
        overshoot,
        steps: sim.step_count,
        time: sim.time,
        wall_seconds: start.elapsed().as_secs_f64(),
    })
}

/// [`released_mode`] for mode 2: the lattice strained to `x (1 + eps)`, `y (1 - eps)`.
pub fn released_drop(
    model: &str,
    sigma: f64,
    resolution: f64,
    eps: f64,
) -> Result<ReleasedDrop, String> {
    released_mode(model, 2, sigma, resolution, eps)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The displacement moves the edge of a disc to `R (1 + eps cos(n theta))` and keeps the area
    /// to second order; the moment of the displaced disc is `eps R^n` over `R^n`.
    #[test]
    fn the_displacement_makes_the_mode() {
        let r = 1.0;
        for n in 2..=5u32 {
            let eps = 0.01;
            let pos: Vec<Vector<2>> = (0..360)
                .map(|i| {
                    let t = (i as f64).to_radians();
                    Vector::<2>::new(t.cos(), t.sin()) * r
                })
                .collect();
            let vel = vec![Vector::<2>::zeros(); pos.len()];
            let mut edge = Particles::<2>::new(pos, vel, 1.0, 1.0);
            deform_into_mode(&mut edge, n, eps, r);
            for (i, x) in edge.pos.iter().enumerate() {
                let t = (i as f64).to_radians();
                let want = r * (1.0 + eps * (n as f64 * t).cos());
                assert!((x.norm() - want).abs() < 3.0 * eps * eps, "n {n} at {i}");
            }
        }
    }
}
