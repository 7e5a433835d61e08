//! The implicit viscous term (`numerics.viscosity_solver = "implicit"`, `meniscus::viscosity`)
//! against the analytic Taylor–Green decay at ten times the explicit step limit, and against the
//! explicit term on the oscillating drop and the square droplet.

mod support;

use meniscus::case;
use meniscus::run::run;
use meniscus::validate::{OscillationSpec, run_oscillation};
use meniscus::viscosity::ViscositySolver;
use std::path::PathBuf;
use support::{parse, quiet, slope};

/// Taylor–Green vortices, L = 1, 100 x 100 particles (h = dx = 0.01), nu = 0.1, U = 0.1
/// (Re = 1), without shifting. The explicit limit `0.125 h^2 / nu = 1.25e-4` is the binding one
/// (the CFL limit is 0.025); the run takes the fixed step 1.25e-3, ten times it, to t = 0.1.
const TAYLOR_GREEN: &str = r#"
dimension = 2
[fluid]
density = 1.0
viscosity = 0.1
[particles]
spacing = 0.01
shape = { kind = "rectangle", center = [0.5, 0.5], size = [1.0, 1.0] }
[initial_velocity]
kind = "taylor_green"
amplitude = 0.1
[domain]
kind = "periodic"
min = [0.0, 0.0]
max = [1.0, 1.0]
[time]
end = 0.1
[numerics]
viscosity_solver = "SOLVER"
[output]
vtk = false
"#;

/// The kinetic energy decays at `16 pi^2 nu / L^2` within 2% with the implicit term at ten
/// explicit limits, where the explicit term blows up. Measured: see the message.
#[test]
fn taylor_green_decays_at_the_viscous_rate_at_ten_explicit_limits() {
    let limits = parse(&TAYLOR_GREEN.replace("SOLVER", "explicit"));
    let sim = limits.build();
    let viscous_limit = 0.125 * limits.density * limits.h().powi(2) / limits.viscosity;
    assert!(
        (sim.time_step() - viscous_limit).abs() < 1e-12 * viscous_limit,
        "the viscous limit binds: {} vs {viscous_limit}",
        sim.time_step()
    );
    let fixed = format!("end = 0.1\nfixed_dt = {:e}", 10.0 * viscous_limit);
    let implicit = parse(
        &TAYLOR_GREEN
            .replace("SOLVER", "implicit")
            .replace("end = 0.1", &fixed),
    );
    let (mut t, mut ln_ke, mut iterations) = (Vec::new(), Vec::new(), Vec::new());
    run(&implicit, &quiet("tg"), |sim, info| {
        t.push(sim.time);
        ln_ke.push(sim.particles.kinetic_energy().ln());
        iterations.push(info.viscous.iterations);
    })
    .unwrap();
    let expected = 16.0 * std::f64::consts::PI.powi(2) * implicit.viscosity / implicit.density;
    let rate = -slope(&t, &ln_ke);
    let err = (rate - expected) / expected;
    let mean_it = iterations[1..].iter().sum::<usize>() as f64 / (iterations.len() - 1) as f64;
    eprintln!(
        "Taylor-Green, dt = 10 explicit limits, implicit: KE decay rate {rate:.4} vs {expected:.4} ({:+.2}%), {} steps, {mean_it:.1} CG iterations a step",
        100.0 * err,
        t.len() - 1
    );
    assert!(err.abs() < 0.02, "decay rate {rate} vs {expected}");

    // The explicit term at the same step is unstable.
    let mut explicit = implicit.clone();
    explicit.viscosity_solver = ViscositySolver::Explicit;
    let mut sim = explicit.build();
    let ke0 = sim.particles.kinetic_energy();
    let blew_up = (0..80).any(|_| sim.step().is_err() || sim.particles.kinetic_energy() > ke0);
    assert!(blew_up, "the explicit term held at ten explicit limits");
}

/// The low-viscosity oscillating drop of `tests/oscillation.rs` (rbf, R/dx = 10, sigma = 0.2,
/// mu = 0.02, 2.25 periods), whose step is the capillary limit with either term: the implicit
/// term's period within 0.5% and damping rate within 2% of the explicit term's.
#[test]
fn oscillating_drop_period_and_damping_match_the_explicit_term() {
    let fit = |solver: ViscositySolver| {
        let mut spec = OscillationSpec::linear("rbf", 0.2, 10.0, 2.25);
        spec.viscosity_solver = solver;
        let dir = std::env::temp_dir().join(format!(
            "meniscus-visc-osc-{solver:?}-{}",
            std::process::id()
        ));
        let tr = run_oscillation(&spec, &dir).unwrap();
        let _ = std::fs::remove_dir_all(&dir);
        assert!(tr.error.is_none(), "{solver:?}: {:?}", tr.error);
        let fit = tr.period_fit().expect("a period");
        (fit, tr.steps)
    };
    let (explicit, steps_e) = fit(ViscositySolver::Explicit);
    let (implicit, steps_i) = fit(ViscositySolver::Implicit);
    let dp = (implicit.period - explicit.period) / explicit.period;
    let dg = (implicit.damping - explicit.damping) / explicit.damping;
    eprintln!(
        "oscillating drop, R/dx = 10: period {:.5e} / {:.5e} s ({:+.3}%), damping {:.3} / {:.3} 1/s ({:+.2}%), explicit / implicit, {steps_e} / {steps_i} steps",
        explicit.period,
        implicit.period,
        100.0 * dp,
        explicit.damping,
        implicit.damping,
        100.0 * dg
    );
    assert!(dp.abs() < 0.005, "period {dp:+e}");
    assert!(dg.abs() < 0.02, "damping {dg:+e}");
}

/// The peak of a kinetic-energy history: the vertex `(t, E)` of the least-squares parabola
/// through the samples above 95% of the largest (the peak is flat: the samples within 1% of
/// it span 0.62-0.73 ms on the square droplet, so the largest sample's time is noise).
fn peak(t: &[f64], e: &[f64]) -> (f64, f64) {
    let top = e.iter().cloned().fold(0.0, f64::max);
    let (mut a, mut b) = (
        nalgebra::Matrix3::<f64>::zeros(),
        nalgebra::Vector3::<f64>::zeros(),
    );
    let t0 = t[e.iter().position(|&x| x == top).unwrap()];
    for (&ti, &ei) in t.iter().zip(e) {
        if ei > 0.95 * top {
            let s = (ti - t0) / t0;
            let row = nalgebra::Vector3::new(1.0, s, s * s);
            a += row * row.transpose();
            b += row * ei;
        }
    }
    let c = a.lu().solve(&b).expect("a parabola");
    let s = -c[1] / (2.0 * c[2]);
    (t0 * (1.0 + s), c[0] + c[1] * s + c[2] * s * s)
}

/// The square droplet (`cases/square_droplet.toml`) to 1 ms, explicit (1.63e-6 s steps, the
/// viscous limit) and implicit (7.0e-6 s, the capillary limit): the implicit kinetic-energy
/// peak's time within 2% and its value within 3% of the explicit run's. Measured: see the
/// message; at the explicit run's step the implicit peak is within 0.1% (the value's difference
/// at the capillary limit comes with the step, not the viscous term: Crank–Nicolson in its place
/// gives -2.1%).
#[test]
fn square_droplet_kinetic_energy_peak_matches_the_explicit_term() {
    let root = env!("CARGO_MANIFEST_DIR");
    let file = case::read(&PathBuf::from(root).join("cases/square_droplet.toml")).unwrap();
    let history = |solver: ViscositySolver| {
        let mut case = file.validate::<2>("square").unwrap();
        case.end_time = 1.0e-3;
        case.viscosity_solver = solver;
        // The default viscous coefficient and the force of every step, so that the two runs
        // differ by the viscous term alone.
        case.time_stepping.viscous = 0.125;
        case.time_stepping.force_interval = None;
        let (mut t, mut e) = (Vec::new(), Vec::new());
        let summary = run(&case, &quiet(&format!("square-{solver:?}")), |sim, _| {
            t.push(sim.time);
            e.push(sim.particles.kinetic_energy());
        })
        .unwrap();
        (t, e, summary.steps)
    };
    let (te, ee, steps_e) = history(ViscositySolver::Explicit);
    let (ti, ei, steps_i) = history(ViscositySolver::Implicit);
    let ((tpe, kpe), (tpi, kpi)) = (peak(&te, &ee), peak(&ti, &ei));
    let (dt, dk) = ((tpi - tpe) / tpe, (kpi - kpe) / kpe);
    eprintln!(
        "square droplet: kinetic-energy peak {kpe:.4e} J/m at {tpe:.4e} s explicit ({steps_e} steps), {kpi:.4e} J/m at {tpi:.4e} s implicit ({steps_i} steps): value {:+.2}%, time {:+.2}%",
        100.0 * dk,
        100.0 * dt
    );
    assert!(steps_i * 4 < steps_e, "{steps_i} vs {steps_e} steps");
    assert!(dt.abs() < 0.02, "peak time {dt:+e}");
    assert!(dk.abs() < 0.03, "peak value {dk:+e}");
}
