//! Surface tension in the solver: the Laplace jump of a static drop, and the square droplet.

use meniscus::case;

mod common;
use meniscus::neighbors::NeighborList;
use meniscus::run::{RunOptions, equivalent_radius, run};

fn quiet(name: &str) -> RunOptions {
    RunOptions {
        out_dir: std::env::temp_dir().join(format!("meniscus-st-{name}-{}", std::process::id())),
        quiet: true,
        frames: false,
        ..Default::default()
    }
}

fn static_drop(model: &str, radius_over_dx: f64) -> case::Case<2> {
    let dx = 6.25e-5;
    common::droplet_case(model, dx, &common::circle(radius_over_dx * dx), 3.0e-4)
}

/// Mean centre pressure over the last third of the run, and `sigma / R` of the drop's area.
fn laplace(model: &str, radius_over_dx: f64) -> (f64, f64) {
    jump(&static_drop(model, radius_over_dx), model)
}

/// Mean centre pressure of `case` after t = 2e-4 s, and the Laplace jump `(D - 1) sigma / R`
/// with `R` from the drop's area (volume in 3D).
fn jump<const D: usize>(case: &case::Case<D>, name: &str) -> (f64, f64) {
    let mut samples = Vec::new();
    let mut analytic = 0.0;
    run(case, &quiet(name), |sim, _| {
        let r = equivalent_radius(sim);
        analytic = (D - 1) as f64 * case.sigma / r;
        if sim.time > 2.0e-4 {
            samples.push(sim.center_pressure(0.5 * r));
        }
    })
    .unwrap();
    (samples.iter().sum::<f64>() / samples.len() as f64, analytic)
}

/// The low-resolution check, R/dx = 10: within 5% (measured 3.4%; with the band threshold at
/// 0.05, 2.8%, and with `surface_pressure = false` as well, the whole pressure solved with `p = 0`
/// on the free surface, 4.1%; see `projection::surface_pressure`).
#[test]
fn rbf_laplace_jump_at_r_over_dx_10_is_within_5_percent() {
    let (p, expect) = laplace("rbf", 10.0);
    let (pm, _) = laplace("morris", 10.0);
    let err = (p - expect).abs() / expect;
    eprintln!(
        "Laplace R/dx = 10: rbf {p:.2} Pa, morris {pm:.2} Pa, sigma/R {expect:.2} Pa (rbf {:.1}%, morris {:.1}%)",
        100.0 * err,
        100.0 * (pm - expect).abs() / expect
    );
    assert!(err < 0.05, "rbf jump {p} vs {expect}");
}

/// The validation target at the paper's resolution, R/dx = 20: within 2% (measured 1.62%; with
/// the band threshold at 0.05, 1.32%, and with `surface_pressure = false` as well, 1.94%).
#[test]
fn rbf_laplace_jump_at_r_over_dx_20_is_within_2_percent() {
    let (p, expect) = laplace("rbf", 20.0);
    let err = (p - expect).abs() / expect;
    eprintln!(
        "Laplace R/dx = 20: rbf {p:.2} Pa, sigma/R {expect:.2} Pa ({:.2}%)",
        100.0 * err
    );
    assert!(err < 0.02, "rbf jump {p} vs {expect}");
}

/// Kinetic energy over its peak at the end of the square droplet (paper Section V-A, 18 x 18
/// particles, R/dx = 10), run to `end` with the explicit viscous term, at its step limit
/// (6.15e-6 s). The floor follows the step: the implicit term at the same step gives 3.49e-4 at
/// t = 20 ms (explicit 3.76e-4), at the capillary limit (1.89e-5 s) 1.91e-3.
fn square_final_over_peak(model: &str, end: f64) -> f64 {
    let side = 2.1875e-3;
    let mut case = common::droplet_case(model, side / 18.0, &common::square(side), end);
    case.viscosity_solver = meniscus::viscosity::ViscositySolver::Explicit;
    let (mut peak, mut last) = (0.0f64, 0.0);
    run(&case, &quiet(&format!("square-{model}")), |sim, _| {
        last = sim.particles.kinetic_energy();
        peak = peak.max(last);
    })
    .unwrap();
    last / peak
}

/// The target: the square droplet's kinetic energy decays below 1e-3 of its peak.
/// Measured at t = 20 ms (almost three viscous-capillary times `mu R / sigma`): rbf 3.76e-4, and
/// still falling (4.1e-4 at 18 ms, 1.9e-4 at 40 ms). With the band threshold at 0.05 it is
/// 9.46e-4, on a floor that holds at 9.1e-4 to 9.4e-4 from 18 ms to 40 ms; with
/// `surface_pressure = false` as well, 1.08e-3, wandering between 1.1e-3 and 2.7e-3 over the same
/// span. (Morris, not asserted here, gives 3.4e-6: `meniscus validate square` compares them.)
#[test]
fn square_droplet_kinetic_energy_decays_below_1e_3_of_its_peak() {
    let rbf = square_final_over_peak("rbf", 0.02);
    eprintln!("square droplet, R/dx = 10, t = 20 ms: final / peak kinetic energy rbf {rbf:.3e}");
    assert!(rbf < 1e-3, "rbf {rbf:.3e}");
}

/// The discrete force balance has linear theory's mode-2 stiffness: one step from rest of a drop
/// strained into the mode-2 shape, the acceleration's generalised force over `omega^2 a`
/// (`validate::mode2_stiffness`), within 2% at R/dx = 20. Measured 0.998 (R/dx 10 / 30: 0.976 /
/// 0.998); with the band threshold at 0.05 it is 1.110 (1.071 / 1.114), which makes every
/// period of the oscillation study at R/dx = 20 short by 2.3-3.8%.
#[test]
fn mode2_stiffness_matches_linear_theory() {
    let k = meniscus::validate::mode2_stiffness("rbf", 20.0, 0.01).expect("the step runs");
    eprintln!("mode-2 stiffness, R/dx = 20, eps = 0.01: rbf {k:.4}");
    assert!((k - 1.0).abs() < 0.02, "stiffness {k}");
}

/// The same generic code in 3D: a sphere, R/dx = 6, rbf, 100 steps to 3e-4 s, against
/// `2 sigma / R` with `R` from the drop's volume (measured 170.4 Pa against 166.2 Pa, 2.5%). The
/// bound, 5%, is the 2D low-resolution one; R/dx = 6 is coarser than any 2D check.
#[test]
fn rbf_laplace_jump_of_a_3d_sphere_is_within_5_percent() {
    let text = r#"
dimension = 3
[fluid]
density = 1000.0
viscosity = 0.3
surface_tension = 0.05
[particles]
spacing = 1.0e-4
shape = { kind = "circle", center = [0.0, 0.0, 0.0], radius = 6.0e-4 }
[surface_tension]
model = "rbf"
[time]
end = 3.0e-4
"#;
    let case = case::parse(text).unwrap().validate::<3>("sphere").unwrap();
    let (p, analytic) = jump(&case, "sphere");
    let err = (p - analytic).abs() / analytic;
    eprintln!(
        "3D sphere R/dx = 6: {p:.1} Pa against 2 sigma / R = {analytic:.1} Pa ({:.1}%)",
        100.0 * err
    );
    assert!(err < 0.05, "3D jump {p} vs {analytic}");
}

/// `chi` in 3D: 2 with `auto`, Eq. 5's with `interface` (the band's `sum V chi |grad C_sph|`
/// equal to the reconstructed surface's area), above 2 by the band's curvature on a sphere of
/// R/dx = 6 (measured 2.15). Morris's `interface` comes from its own level set `C_sph = C_I`.
#[test]
fn chi_in_3d_is_two_by_default_and_eq5_on_request() {
    use meniscus::surface_tension::SurfaceForce;
    let case_with = |model: &str, chi: &str| {
        let text = format!(
            "dimension = 3\n[fluid]\ndensity = 1000.0\nviscosity = 0.3\nsurface_tension = 0.05\n[particles]\nspacing = 1.0e-4\nshape = {{ kind = \"circle\", center = [0.0, 0.0, 0.0], radius = 6.0e-4 }}\n[surface_tension]\nmodel = \"{model}\"\nchi = \"{chi}\"\n[time]\nend = 1.0e-4\n"
        );
        case::parse(&text).unwrap().validate::<3>("sphere").unwrap()
    };
    let chi_of = |model: &str, chi: &str| {
        let case = case_with(model, chi);
        let mut sim = case.build();
        let nl = NeighborList::build(&sim.particles.pos, &sim.kernel, &sim.domain);
        let mut out = SurfaceForce::default();
        sim.surface_tension
            .compute(&sim.particles, &nl, &mut out)
            .unwrap();
        let volume = sim.particles.volume();
        (out.chi, case, sim.particles.pos, volume)
    };
    for model in ["rbf", "morris"] {
        assert_eq!(chi_of(model, "auto").0, 2.0, "{model}");
    }
    let (chi, case, pos, volume) = chi_of("rbf", "interface");
    let sim = case.build();
    let nl = NeighborList::build(&pos, &sim.kernel, &sim.domain);
    let rec =
        meniscus::interface::reconstruct_with_neighbors(&pos, &nl, &case.reconstruction).unwrap();
    let band: f64 = rec
        .grad_c_sph
        .iter()
        .zip(&rec.in_band)
        .filter(|(_, b)| **b)
        .map(|(g, _)| g.norm() * volume)
        .sum();
    let area = rec.area();
    eprintln!("rbf chi = {chi:.4}, area {area:.4e}, band sum {band:.4e}");
    assert!(
        (chi * band / area - 1.0).abs() < 1e-9,
        "{chi} {band} {area}"
    );
    assert!(chi > 2.05 && chi < 2.3, "{chi}");
    let (chi_m, ..) = chi_of("morris", "interface");
    eprintln!("morris chi = {chi_m:.4}");
    assert!(chi_m > 2.0 && chi_m < 2.5, "{chi_m}");
}

/// A liquid column through a periodic box, R/dx = 6 and 12 spacings long (`k R = pi`, stable):
/// the models see the particles' periodic images across the box's faces
/// (`periodic_images::surface_force_periodic`), so the column has no ends and its jump is the
/// cylinder's `sigma / R`, one curvature. Without the images the reconstruction ends at the
/// faces: +34.6%. Measured +4.2% (R/dx 10: +2.3%; Morris +11.1% and +21.8%).
#[test]
fn rbf_laplace_jump_of_a_periodic_column_is_within_5_percent() {
    let text = r#"
dimension = 3
[fluid]
density = 1000.0
viscosity = 0.3
surface_tension = 0.05
[particles]
spacing = 1.0e-4
shape = { kind = "cylinder", center = [0.0, 0.0, 0.0], radius = 6.0e-4, axis = "z", length = 1.2e-3 }
[domain]
kind = "periodic"
min = [-1.8e-3, -1.8e-3, -6.0e-4]
max = [1.8e-3, 1.8e-3, 6.0e-4]
[surface_tension]
model = "rbf"
[time]
end = 3.0e-4
"#;
    let case = case::parse(text).unwrap().validate::<3>("column").unwrap();
    let mut samples = Vec::new();
    let mut radius = 0.0;
    run(&case, &quiet("column"), |sim, _| {
        // R from the volume per unit length.
        let v = sim.particles.len() as f64 * sim.particles.volume() / 1.2e-3;
        radius = (v / std::f64::consts::PI).sqrt();
        if sim.time > 2.0e-4 {
            samples.push(sim.center_pressure(0.5 * radius));
        }
    })
    .unwrap();
    let p = samples.iter().sum::<f64>() / samples.len() as f64;
    let analytic = case.sigma / radius;
    let err = (p - analytic) / analytic;
    eprintln!(
        "periodic column R/dx = 6: {p:.2} Pa against sigma / R = {analytic:.2} Pa ({:+.1}%)",
        100.0 * err
    );
    assert!(err.abs() < 0.05, "column jump {p} vs {analytic}");
}

/// Largest particle speed over the last quarter of a 2 ms run of a drop at rest, over the
/// capillary velocity `sigma / mu` (the `validate currents` measure).
fn settled_currents(direction: meniscus::surface_tension::ForceDirection) -> f64 {
    let end = 2.0e-3;
    let mut case = common::droplet_case("rbf", 6.25e-5, &common::circle(10.0 * 6.25e-5), end);
    case.force_direction = direction;
    let (mut sum, mut count) = (0.0, 0usize);
    run(
        &case,
        &quiet(&format!("currents-{direction:?}")),
        |sim, _| {
            if sim.time > 0.75 * end {
                sum += sim.particles.max_speed();
                count += 1;
            }
        },
    )
    .unwrap();
    assert!(count > 100, "{count} steps in the last quarter");
    sum / count as f64 / (case.sigma / case.viscosity)
}

/// The force along the colour's gradient is balanced by the surface pressure on a drop of uniform
/// curvature: its currents at R/dx = 10 are within the 5e-3 `sigma / mu` asked at R/dx = 20, and
/// a hundredth of those of the force along the fit's normal (measured 3.9e-5 against 1.7e-2).
#[test]
fn the_colour_direction_keeps_a_drop_at_rest() {
    use meniscus::surface_tension::ForceDirection;
    let colour = settled_currents(ForceDirection::Colour);
    let fit = settled_currents(ForceDirection::Fit);
    assert!(colour < 5e-3, "colour {colour:e}");
    assert!(colour < fit / 100.0, "colour {colour:e} fit {fit:e}");
}
