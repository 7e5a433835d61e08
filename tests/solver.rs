//! End-to-end physics of the projection solver (no surface tension).

mod support;

use meniscus::case::{self, Case};
use meniscus::run::run;
use std::path::PathBuf;
use support::{parse, quiet, slope};

fn load(path: &str) -> Case<2> {
    let root = env!("CARGO_MANIFEST_DIR");
    case::read(&PathBuf::from(root).join(path))
        .unwrap()
        .validate::<2>("test")
        .unwrap()
}

#[test]
fn taylor_green_energy_decays_at_the_viscous_rate() {
    let case = load("cases/taylor_green.toml");
    let (mut t, mut ln_ke) = (Vec::new(), Vec::new());
    run(&case, &quiet("tg"), |sim, _| {
        t.push(sim.time);
        ln_ke.push(sim.particles.kinetic_energy().ln());
    })
    .unwrap();
    let nu = case.viscosity / case.density;
    let expected = 16.0 * std::f64::consts::PI.powi(2) * nu; // L = 1
    let rate = -slope(&t, &ln_ke);
    let err = (rate - expected).abs() / expected;
    eprintln!(
        "Taylor-Green Re = 100: KE decay rate {rate:.4} vs {expected:.4} ({:.2}%)",
        100.0 * err
    );
    assert!(*t.last().unwrap() >= 1.0 - 1e-9, "one convective time");
    assert!(err < 0.02, "decay rate {rate} vs {expected}");
}

const DROP: &str = r#"
dimension = 2
[fluid]
density = 1000.0
viscosity = 0.1
[particles]
spacing = 1e-4
shape = { kind = "circle", center = [0.0, 0.0], radius = 1e-3 }
[time]
end = 1.0
fixed_dt = 1e-5
"#;

#[test]
fn a_drop_at_rest_stays_at_rest_with_zero_pressure() {
    let case = parse(&DROP.replace("end = 1.0", "end = 1e-2"));
    let mut max_speed: f64 = 0.0;
    let mut max_p: f64 = 0.0;
    let mut steps = 0;
    run(&case, &quiet("rest"), |sim, _| {
        max_speed = max_speed.max(sim.particles.max_speed());
        max_p = sim
            .particles
            .pressure
            .iter()
            .fold(max_p, |m, p| m.max(p.abs()));
        steps = sim.step_count;
    })
    .unwrap();
    assert_eq!(steps, 1000);
    // The velocity scale of a drop at rest is the viscous one, mu / (rho R).
    let scale = case.viscosity / (case.density * 1e-3);
    assert!(max_speed < 1e-8 * scale, "max speed {max_speed}");
    assert!(max_p < 1e-12, "pressure {max_p}");
}

#[test]
fn a_free_oscillating_drop_conserves_momentum_and_loses_energy() {
    let text = DROP.replace("end = 1.0", "end = 3e-3")
        + "[initial_velocity]\nkind = \"oscillation\"\nu0 = 0.1\nr0 = 4e-4\n";
    let case = parse(&text);
    let mut ke = Vec::new();
    let mut worst_p: f64 = 0.0;
    let mut worst_l: f64 = 0.0;
    run(&case, &quiet("osc"), |sim, _| {
        let p = &sim.particles;
        let c = p.centroid();
        let (mut mom, mut ang, mut sum_mv, mut sum_mrv) =
            (meniscus::Vector::<2>::zeros(), 0.0, 0.0, 0.0);
        for (x, v) in p.pos.iter().zip(&p.vel) {
            let r = x - c;
            mom += v * p.mass;
            ang += p.mass * (r.x * v.y - r.y * v.x);
            sum_mv += p.mass * v.norm();
            sum_mrv += p.mass * r.norm() * v.norm();
        }
        worst_p = worst_p.max(mom.norm() / sum_mv);
        worst_l = worst_l.max(ang.abs() / sum_mrv);
        ke.push(p.kinetic_energy());
    })
    .unwrap();
    assert!(ke.len() > 200);
    assert!(worst_p < 1e-10, "linear momentum / sum m|v| = {worst_p:e}");
    assert!(
        worst_l < 1e-8,
        "angular momentum / sum m|r||v| = {worst_l:e}"
    );
    for w in ke.windows(2) {
        assert!(
            w[1] <= w[0],
            "kinetic energy rose from {} to {}",
            w[0],
            w[1]
        );
    }
    assert!(
        ke.last().unwrap() < &(0.9 * ke[0]),
        "viscosity should take energy"
    );
}

/// The same, long and with particle shifting: the timestep study's run without surface tension
/// (R/dx = 20, mu = 0.02, U0 = 0.1, a fixed step of 5.2e-5 s, 1794 steps to 2 sqrt(rho R^3 /
/// sigma)). The kinetic energy falls every step. Before the shift's speed floor
/// (`shifting::shift_vectors`) the lattice opened at the drop's centre, a stagnation point, and an
/// odd-even pressure mode took the kinetic energy to 1.68 times its initial value at step 1078.
#[test]
fn a_long_shifted_free_drop_loses_energy_every_step() {
    use meniscus::validate::{OscillationSpec, run_oscillation};
    let spec = OscillationSpec::timestep("none", 20.0, 0.25);
    let dir = std::env::temp_dir().join(format!("meniscus-test-long-{}", std::process::id()));
    let tr = run_oscillation(&spec, &dir).unwrap();
    assert!(tr.error.is_none(), "{:?}", tr.error);
    assert!(tr.steps > 1700, "{} steps", tr.steps);
    let ke = &tr.kinetic_energy;
    let (k, rise) = ke.windows(2).map(|w| w[1] / w[0] - 1.0).enumerate().fold(
        (0, f64::NEG_INFINITY),
        |a, (k, r)| if r > a.1 { (k, r) } else { a },
    );
    eprintln!(
        "long shifted free drop: {} steps, kinetic energy {:.3} of its initial value at the end, largest step-to-step change {rise:+.2e} (step {k})",
        tr.steps,
        ke.last().unwrap() / ke[0]
    );
    assert!(rise < 0.0, "kinetic energy rose by {rise:e} at step {k}");
}
