//! Released modes 2 and 3 of the free drop (rbf, sigma = 0.2, mu = 0.02, 3% amplitude): the half
//! period against linear theory and the amplitude after it against Lamb's viscous decay
//! `exp(-gamma_n T / 2)`, `gamma_n = 2 n (n - 1) nu / R^2`, for one discrete viscous term
//! (`numerics.viscous_form`, default `morris`) and force direction (default the fit's normal).
//!
//! `cargo run --release --example viscous_decay -- R_OVER_DX [morris|monaghan|newtonian] [colour] [no-shifting] [capillary=C] [force=F]`
//!
//! (`capillary=C` sets the step's capillary coefficient, `time.capillary`, default 0.25;
//! `force=F` the surface force's interval in capillary limits, `time.force_interval`, default
//! every step.)

use meniscus::sph::ViscousForm;
use meniscus::surface_tension::ForceDirection;
use meniscus::validate::oscillation::{OSC_DENSITY, OSC_RADIUS, OSC_VISCOSITY};
use meniscus::validate::{OscillationSpec, released_run};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let resolution: f64 = args.get(1).map_or(10.0, |a| a.parse().expect("R/dx"));
    let colour = args.iter().any(|a| a == "colour");
    let capillary: Option<f64> = args
        .iter()
        .find_map(|a| a.strip_prefix("capillary="))
        .map(|c| c.parse().expect("capillary=C takes a number"));
    let force_interval: Option<f64> = args
        .iter()
        .find_map(|a| a.strip_prefix("force="))
        .map(|c| c.parse().expect("force=F takes a number"));
    let form = if args.iter().any(|a| a == "monaghan") {
        ViscousForm::Monaghan
    } else if args.iter().any(|a| a == "newtonian") {
        ViscousForm::Newtonian
    } else {
        ViscousForm::Morris
    };
    for n in [2u32, 3] {
        let mut spec = OscillationSpec::linear("rbf", 0.2, resolution, 1.0);
        if colour {
            spec.force_direction = ForceDirection::Colour;
        }
        spec.viscous_form = form;
        if args.iter().any(|a| a == "no-shifting") {
            spec.shifting = false;
        }
        spec.capillary = capillary;
        spec.force_interval = force_interval;
        let nu = OSC_VISCOSITY / OSC_DENSITY;
        let gamma = 2.0 * (n * (n - 1)) as f64 * nu / OSC_RADIUS.powi(2);
        match released_run(spec, n, 0.03) {
            Ok(rd) => println!(
                "{form:?}, mode {n}, R/dx {resolution}: half period {:+.2}%, amplitude ratio {:.4} (theory {:.4}), {} steps {:.1} s",
                100.0 * (rd.half_period / rd.analytic_half_period - 1.0),
                -rd.overshoot / rd.initial,
                (-gamma * rd.analytic_half_period).exp(),
                rd.steps,
                rd.wall_seconds
            ),
            Err(e) => println!("mode {n}: {e}"),
        }
    }
}
