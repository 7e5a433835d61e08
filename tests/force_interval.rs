//! The surface force evaluated once per capillary interval (`time.force_interval`) instead of
//! every step: where the viscous limit sets the step, the square droplet keeps its kinetic-energy
//! history with a sixth of the force evaluations; without the key the force is evaluated every
//! step; a bad interval is one line naming the key.

use meniscus::case;
use meniscus::run::{RunOptions, RunSummary, run};

mod common;

fn quiet(name: &str) -> RunOptions {
    RunOptions {
        out_dir: std::env::temp_dir().join(format!("meniscus-fi-{name}-{}", std::process::id())),
        quiet: true,
        frames: false,
        ..Default::default()
    }
}

/// The square droplet at 18 x 18 particles (R/dx = 10, mu = 0.3) to 2 ms, explicit viscous term:
/// the step is the viscous limit, 6.15e-6 s, against a capillary limit of 7.56e-5 s. Returns the
/// kinetic energy the run observes (at the start and after every step), the steps' sizes, the steps that evaluated the force, and the
/// run's summary.
fn square(force_interval: Option<f64>) -> (Vec<f64>, Vec<f64>, usize, RunSummary) {
    let side = 2.1875e-3;
    let mut case = common::droplet_case("rbf", side / 18.0, &common::square(side), 2.0e-3);
    case.viscosity_solver = meniscus::viscosity::ViscositySolver::Explicit;
    case.time_stepping.force_interval = force_interval;
    let (mut energy, mut steps, mut evaluated) = (Vec::new(), Vec::new(), 0);
    let name = format!("square-{}", force_interval.unwrap_or(0.0));
    let summary = run(&case, &quiet(&name), |sim, info| {
        energy.push(sim.particles.kinetic_energy());
        steps.push(info.dt);
        evaluated += usize::from(info.force_evaluated);
    })
    .unwrap();
    (energy, steps, evaluated, summary)
}

/// Measured: 326 steps, the force evaluated 55 times with `force_interval = 0.5`, the kinetic
/// energy within 1.26% of the peak of the run that evaluates it every step (its peak 0.84% high,
/// its end 0.28%). With 0.25: 109 evaluations, 1.24%; with 1: 28, 2.12% (the bundled case at
/// R/dx 20, `docs/method.md`: 0.32 / 0.75 / 1.02% at 0.25 / 0.5 / 1).
#[test]
fn a_force_held_for_half_a_capillary_limit_keeps_the_square_droplets_energy() {
    let (every, dt_every, evaluated_every, summary_every) = square(None);
    let (held, dt_held, evaluated_held, summary_held) = square(Some(0.5));
    assert_eq!(dt_every, dt_held, "the viscous limit sets both runs' steps");
    assert_eq!(evaluated_every, summary_every.steps);
    assert_eq!(summary_every.force_evaluations, summary_every.steps);
    assert_eq!(summary_held.force_evaluations, evaluated_held);
    let peak = every.iter().cloned().fold(0.0, f64::max);
    let worst = every
        .iter()
        .zip(&held)
        .map(|(a, b)| (a - b).abs() / peak)
        .fold(0.0, f64::max);
    let peak_held = held.iter().cloned().fold(0.0, f64::max);
    eprintln!(
        "square droplet, R/dx = 10: {} steps, the force evaluated {evaluated_held} times; kinetic energy within {:.2}% of the peak, peak {:+.2}%",
        summary_held.steps,
        100.0 * worst,
        100.0 * (peak_held / peak - 1.0)
    );
    assert!(
        evaluated_held * 5 < summary_held.steps,
        "{evaluated_held} evaluations"
    );
    assert!(
        worst < 0.02,
        "kinetic energy off by {worst:.2e} of the peak"
    );
}

#[test]
fn a_bad_force_interval_is_one_line_naming_the_key() {
    let base = r#"
dimension = 2
[fluid]
density = 1000.0
viscosity = 0.1
surface_tension = 0.05
[particles]
spacing = 1e-4
shape = { kind = "circle", center = [0.0, 0.0], radius = 1e-3 }
[time]
end = 1e-3
"#;
    for bad in ["\"often\"", "0.0", "-1.0", "20.0"] {
        let text = format!("{base}force_interval = {bad}\n");
        let message = match case::parse(&text) {
            Err(e) => e.to_string(),
            Ok(spec) => match spec.validate::<2>("bad") {
                Err(e) => e.to_string(),
                Ok(_) => panic!("force_interval = {bad} accepted"),
            },
        };
        assert!(
            message.contains("time.force_interval") && !message.contains('\n'),
            "force_interval = {bad}: {message}"
        );
    }
    let ok = format!("{base}force_interval = \"step\"\n");
    let case = case::parse(&ok).unwrap().validate::<2>("ok").unwrap();
    assert_eq!(case.time_stepping.force_interval, None);
}
