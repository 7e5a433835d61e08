//! The Newtonian viscous term (`numerics.viscous_form = "newtonian"`): Morris's Laplacian plus the
//! divergence of the transposed velocity gradient. At a free surface the Laplacian form alone
//! dissipates half the Newtonian rate; these tests measure both on a drop in a pure strain, where
//! the exact rate is known, and check that without a free surface the two forms agree.

mod support;

use meniscus::run::run;
use support::{parse, quiet, slope};

/// A disc of R = 4.8e-3 m, rho = 1000, mu = 0.1 Pa s, without surface tension, released in the
/// strain `u = e (x, -y)` with e = 1 1/s (the `oscillation` field with `r0` a thousand radii, where
/// it is the strain to 1e-3), to 100 steps of 3 us. Exactly, `dE/dt = -2 mu int D : D` at any
/// free-surface flow, so the kinetic energy starts to fall at `16 nu / R^2` (69.4 1/s).
const STRAINED_DISC: &str = r#"
dimension = 2
[fluid]
density = 1000.0
viscosity = 0.1
[particles]
spacing = SPACING
shape = { kind = "circle", center = [0.0, 0.0], radius = 4.8e-3 }
[initial_velocity]
kind = "oscillation"
u0 = 4.8
r0 = 4.8
[time]
end = 3.0e-4
[numerics]
viscous_form = "FORM"
viscosity_solver = "SOLVER"
[output]
vtk = false
"#;

/// The strained disc's kinetic-energy decay rate over `16 nu / R^2`.
fn strained_decay(resolution: f64, form: &str, solver: &str) -> f64 {
    let text = STRAINED_DISC
        .replace("SPACING", &format!("{:e}", 4.8e-3 / resolution))
        .replace("FORM", form)
        .replace("SOLVER", solver);
    let case = parse(&text);
    let (mut t, mut ln_ke) = (Vec::new(), Vec::new());
    run(
        &case,
        &quiet(&format!("strain-{form}-{solver}-{resolution}")),
        |sim, _| {
            t.push(sim.time);
            ln_ke.push(sim.particles.kinetic_energy().ln());
        },
    )
    .unwrap();
    let exact = 16.0 * case.viscosity / case.density / 4.8e-3f64.powi(2);
    -slope(&t, &ln_ke) / exact
}

/// Measured (rate over `16 nu / R^2`, R/dx 10 / 20 / 40): morris 0.456 / 0.472 / 0.481,
/// newtonian 0.946 / 0.948 / 0.952 (explicit and implicit alike, to 1e-3).
#[test]
fn a_strained_disc_loses_its_energy_at_the_newtonian_rate() {
    let newtonian: Vec<f64> = [10.0, 20.0, 40.0]
        .iter()
        .map(|&r| strained_decay(r, "newtonian", "explicit"))
        .collect();
    let morris = strained_decay(20.0, "morris", "explicit");
    let implicit = strained_decay(20.0, "newtonian", "implicit");
    eprintln!(
        "strained disc, decay over 16 nu / R^2: newtonian R/dx 10 / 20 / 40 {:.3} / {:.3} / {:.3}, implicit at 20 {implicit:.3}, morris at 20 {morris:.3}",
        newtonian[0], newtonian[1], newtonian[2]
    );
    assert!(
        (newtonian[1] - 1.0).abs() < 0.07,
        "newtonian at R/dx 20: {}",
        newtonian[1]
    );
    assert!(
        newtonian
            .windows(2)
            .all(|w| (w[1] - 1.0).abs() < (w[0] - 1.0).abs()),
        "the newtonian rate converges: {newtonian:?}"
    );
    assert!(
        (implicit - newtonian[1]).abs() < 0.01,
        "implicit {implicit} against explicit {}",
        newtonian[1]
    );
    // The Laplacian form alone: about half, the free-surface deficit the Newtonian form removes.
    assert!(morris < 0.55, "morris at R/dx 20: {morris}");
}

/// The bundled Taylor–Green vortices (`cases/taylor_green.toml`, 50 x 50 particles in a periodic
/// box, Re = 100, shifting on), to t = 0.1: without a free surface the transposed part is
/// `mu grad (div v)`, and the two forms decay alike.
#[test]
fn without_a_free_surface_the_forms_agree() {
    let rate = |form: &str| {
        let text = include_str!("../cases/taylor_green.toml")
            .replace("end = 1.0 ", "end = 0.1 ")
            .replace(
                "[numerics]",
                &format!("[numerics]\nviscous_form = \"{form}\""),
            );
        let case = parse(&text);
        let (mut t, mut ln_ke) = (Vec::new(), Vec::new());
        run(&case, &quiet(&format!("tg-{form}")), |sim, _| {
            t.push(sim.time);
            ln_ke.push(sim.particles.kinetic_energy().ln());
        })
        .unwrap();
        assert!(
            t.last().is_some_and(|&end| (end - 0.1).abs() < 1e-9),
            "the run reaches t = 0.1"
        );
        -slope(&t, &ln_ke)
    };
    let (morris, newtonian) = (rate("morris"), rate("newtonian"));
    let expected = 16.0 * std::f64::consts::PI.powi(2) * 0.01;
    eprintln!(
        "Taylor-Green decay: morris {morris:.4}, newtonian {newtonian:.4}, analytic {expected:.4}"
    );
    // The transposed part is `mu grad (div v)` only to the quadrature of the shifted particles:
    // measured 0.58% less dissipation (2.7% with the uncorrected gradient), against the scheme's
    // own 1.3% from the analytic rate over this short run.
    assert!(
        (newtonian / morris - 1.0).abs() < 0.01,
        "{newtonian} against {morris}"
    );
    assert!(
        (newtonian / expected - 1.0).abs() < 0.03,
        "{newtonian} against {expected}"
    );
}
