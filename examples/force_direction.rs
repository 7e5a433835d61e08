//! The `rbf` force along the fit's normal and along the colour's gradient
//! (`surface_tension.force_direction`) on the oscillating drop: the mode-2 stiffness of one step
//! from rest and the half periods of modes 2, 3 and 4 released from rest at 3% amplitude, each
//! against linear theory; and the mode-2 tilt of each direction at the band particles of a lattice
//! drop strained to `x (1 + eps)`, `y (1 - eps)`, against that of the strained circle's level set
//! through each particle (the `sin 2 theta` component of the tangential part, weighted by
//! `|grad C_sph|`); and the l = 2 half period of the 3D drop at R/dx 8 (sigma = 0.2), against
//! Lamb's.
//!
//! `cargo run --release --example force_direction -- [R/dx]` (default 20)

use meniscus::interface::shapes::lattice_particles;
use meniscus::surface_tension::ForceDirection;
use meniscus::validate::oscillation::{OSC_DENSITY, OSC_RADIUS, OSC_VISCOSITY};
use meniscus::validate::{
    OscillationSpec, mode2_stiffness_along, released_run, released_sphere_along,
};
use meniscus::{ReconstructionParams, Vector, reconstruct};

/// The mode-2 tilt of the strained circle's normal, the fit's normal and the colour's direction.
fn tilts(resolution: f64, eps: f64) -> (f64, f64, f64) {
    let r = resolution;
    let mut p: Vec<Vector<2>> = lattice_particles(|x: &Vector<2>| x.norm() < r, r + 2.0, 1.0);
    for x in p.iter_mut() {
        x[0] *= 1.0 + eps;
        x[1] *= 1.0 - eps;
    }
    let rec = reconstruct(&p, &ReconstructionParams::new(1.0)).expect("a drop");
    let (mut exact, mut fit, mut colour, mut norm) = (0.0, 0.0, 0.0, 0.0);
    for (i, x) in p.iter().enumerate().filter(|(i, _)| rec.in_band[*i]) {
        let theta = x[1].atan2(x[0]);
        let t = Vector::<2>::new(-theta.sin(), theta.cos());
        let level = Vector::<2>::new(x[0] / (1.0 + eps).powi(2), x[1] / (1.0 - eps).powi(2));
        let g = rec.grad_c_sph[i];
        let w = g.norm() * (2.0 * theta).sin();
        exact += w * level.normalize().dot(&t);
        fit += w * rec.normal[i].dot(&t);
        colour += w * (-g.normalize()).dot(&t);
        norm += w * (2.0 * theta).sin();
    }
    (exact / norm, fit / norm, colour / norm)
}

fn main() {
    let resolution: f64 = std::env::args()
        .nth(1)
        .map(|a| a.parse().expect("R/dx is a number"))
        .unwrap_or(20.0);
    println!(
        "| force along | R/dx | mode-2 stiffness | mode 2 | mode 3 | mode 4 | mode-2 amplitude after half a period / at release |"
    );
    println!("| --- | --- | --- | --- | --- | --- | --- |");
    let mut decay = String::new();
    for direction in [ForceDirection::Fit, ForceDirection::Colour] {
        let stiffness = mode2_stiffness_along("rbf", direction, resolution, 0.01);
        let mut row = format!(
            "| {direction:?} | {resolution} | {} |",
            stiffness.map_or("failed".into(), |k| format!("{k:.4}"))
        );
        for n in [2, 3, 4] {
            let mut spec = OscillationSpec::linear("rbf", 0.2, resolution, 1.0);
            spec.force_direction = direction;
            row += &match released_run(spec, n, 0.03) {
                Ok(rd) => {
                    if n == 2 {
                        // Linear theory's decay over the half period, exp(-gamma_2 T / 2).
                        let gamma = 4.0 * OSC_VISCOSITY / OSC_DENSITY / OSC_RADIUS.powi(2);
                        decay = format!(
                            " {:.3} (viscous decay {:.3}) |",
                            -rd.overshoot / rd.initial,
                            (-gamma * rd.analytic_half_period).exp()
                        );
                    }
                    format!(
                        " {:+.2}% |",
                        100.0 * (rd.half_period / rd.analytic_half_period - 1.0)
                    )
                }
                Err(e) => format!(" {e} |"),
            };
        }
        println!("{row}{decay}");
    }
    println!("\n| force along | 3D l = 2 half period, R/dx 8 |\n| --- | --- |");
    for direction in [ForceDirection::Fit, ForceDirection::Colour] {
        let cell = match released_sphere_along("rbf", direction, 0.2, 8.0, 0.03) {
            Ok(d) => format!(
                "{:+.2}%",
                100.0 * (d.half_period / d.analytic_half_period - 1.0)
            ),
            Err(e) => e,
        };
        println!("| {direction:?} | {cell} |");
    }
    println!("\n| R/dx | eps | level set's tilt | fit's normal / it | colour's direction / it |");
    println!("| --- | --- | --- | --- | --- |");
    for eps in [0.01, 0.05] {
        let (exact, fit, colour) = tilts(resolution, eps);
        println!(
            "| {resolution} | {eps} | {exact:.5} | {:.4} | {:.4} |",
            fit / exact,
            colour / exact
        );
    }
}
