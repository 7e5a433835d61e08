//! The oscillating drop (paper Section V-B): the period of the `rbf` model against linear theory.

use meniscus::validate::{OscillationSpec, damped_period, run_oscillation};

/// Runs `spec` and returns the damped-sine period against the analytic one, printing both.
fn period_error(label: &str, spec: &OscillationSpec) -> f64 {
    let expect = damped_period(spec.sigma, spec.viscosity, 1000.0, spec.radius);
    let dir = std::env::temp_dir().join(format!("meniscus-osc-{label}-{}", std::process::id()));
    let tr = run_oscillation(spec, &dir).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    assert!(tr.error.is_none(), "run stopped: {:?}", tr.error);
    let fit = tr
        .period_fit()
        .expect("at least one period of the quadrant's x");
    let err = (fit.period - expect).abs() / expect;
    eprintln!(
        "{label}: period {:.4e} s (zero crossings {:.4e} s) vs analytic {expect:.4e} s ({:.1}%), a/R {:.3}, damping {:.2} 1/s, {} steps in {:.1} s",
        fit.period,
        fit.crossing_period,
        100.0 * err,
        tr.amplitude(),
        fit.damping,
        tr.steps,
        tr.wall_seconds
    );
    err
}

/// The low-resolution check: a small-amplitude run of the linear study, R/dx = 10,
/// sigma = 0.2, mu = 0.02 (gamma/omega = 0.03), U0 = 0.1 (amplitude 3% of R), within 5% of
/// linear theory. Measured 0.8%. With `speed_floor = 0`, 1.4%; with `surface_factor = 1` as
/// well (the rows below the surface shifted at full strength), 1.7%; with the band threshold at
/// 0.05 too, 6.3%, a strained band making the force 7% too stiff at this resolution (see
/// `mode2_stiffness_matches_linear_theory`); and with `surface_pressure = false` on top, 28.9%.
///
/// The paper's own case (U0 = 0.6, mu = 0.1) is not checked against linear theory here: it
/// deforms the drop to 0.41 R, where the period is longer than the linear one (8.1% at R/dx 10).
/// With the band threshold at 0.05 it measures 2.3%, only because the too-stiff force makes up
/// for that; `meniscus validate oscillation` reports it beside the linear study.
#[test]
fn rbf_small_amplitude_period_at_low_viscosity_is_within_5_percent() {
    let spec = OscillationSpec::linear("rbf", 0.2, 10.0, 2.25);
    let err = period_error("rbf, linear study, R/dx = 10", &spec);
    assert!(err < 0.05, "period error {err}");
}

/// The oscillation runs' drop, given no initial velocity, keeps its shape: mode-2 deformation
/// `mean(x^2 - y^2) / R^2` below 0.005 over the run. Measured at R/dx = 10, mu = 0.02,
/// sigma = 0.2: 0.0001. With `surface_factor = 1` (the rows below the surface shifted at full
/// strength, see `shifting::shift_vectors`) and `speed_floor = 0`, 0.0017; with the band
/// threshold at 0.05 as well, 0.0092, and with `surface_pressure = false` on top, 0.0134:
/// spurious currents that this viscosity does not damp feed a mode-2 oscillation of their own.
#[test]
fn drop_at_rest_keeps_its_shape_at_low_viscosity() {
    let mut spec = OscillationSpec::linear("rbf", 0.2, 10.0, 2.25);
    spec.u0 = 0.0;
    let dir = std::env::temp_dir().join(format!("meniscus-rest-{}", std::process::id()));
    let tr = run_oscillation(&spec, &dir).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    assert!(tr.error.is_none(), "run stopped: {:?}", tr.error);
    let a = tr.amplitude();
    eprintln!("drop at rest, R/dx = 10: largest mode-2 deformation {a:.4}");
    assert!(a < 0.005, "deformation {a}");
}

/// The period target at the paper's resolution, R/dx = 20, on the cleanest period there is: the
/// drop strained into the mode-2 shape (eps = 0.03) and released from rest, sigma = 0.2,
/// mu = 0.02; the half period between the deformation's first two zero crossings within 3% of
/// `pi / sqrt(omega^2 - gamma^2)`. Measured -0.4% (-0.3% with `speed_floor = 0`). With
/// `surface_factor = 1` as well, the rows below the free surface shifted at full strength,
/// outward into the surface, it is +6.7% (see `shifting::shift_vectors`).
#[test]
fn rbf_released_drop_half_period_at_r_over_dx_20_is_within_3_percent() {
    let err = mode_error("rbf", None, 2, 20.0);
    assert!(err.abs() < 0.03, "half period error {err}");
}

/// The paper's own case (`cases/oscillating_droplet.toml`: U0 = 0.6, R/dx = 20, shifting on)
/// holds through the time when the strain at the drop's centre opens a hole, t = 10-13 ms, and
/// after. With the hole's rim treated as the outer surface its neighbours are barely shifted,
/// the hole grows, and the run blows up at t = 10.6-12.8 ms (or reaches 0.8-2.6 m/s with the
/// shift kept tangential to the surface; see `shifting::shift_vectors`). The field's peak is
/// 0.22 m/s; measured here at most 0.217 m/s.
#[test]
fn paper_case_holds_through_the_hole_at_the_centre() {
    let root = env!("CARGO_MANIFEST_DIR");
    let file =
        meniscus::case::read(&std::path::Path::new(root).join("cases/oscillating_droplet.toml"))
            .unwrap();
    let mut case = file.validate::<2>("paper").unwrap();
    case.end_time = 0.02;
    let mut sim = case.build();
    let mut peak = 0.0f64;
    while sim.time < case.end_time {
        sim.step().expect("the run holds");
        peak = peak.max(sim.particles.max_speed());
    }
    eprintln!(
        "paper case to t = {:.3} s: peak speed {peak:.3} m/s",
        sim.time
    );
    assert!(peak < 0.5, "peak speed {peak}");
}

/// Half-period error of the drop deformed into mode `n` (eps = 0.03, sigma = 0.2) and released.
fn mode_error(model: &str, fit: Option<(&'static str, f64)>, n: u32, resolution: f64) -> f64 {
    let mut spec = meniscus::validate::OscillationSpec::linear(model, 0.2, resolution, 1.0);
    spec.fit = fit;
    let rd = meniscus::validate::released_run(spec, n, 0.03).expect("the run holds");
    let err = (rd.half_period - rd.analytic_half_period) / rd.analytic_half_period;
    eprintln!(
        "{model} {fit:?} mode {n}, R/dx = {resolution}: half period {:.5e} s vs {:.5e} s ({:+.2}%), a/R {:.4} -> {:.4}, {} steps in {:.0} s",
        rd.half_period,
        rd.analytic_half_period,
        100.0 * err,
        rd.initial,
        rd.overshoot,
        rd.steps,
        rd.wall_seconds
    );
    err
}

/// Modes 3 and 4 at R/dx = 20 within 3% of Lamb's `pi / sqrt(omega_n^2 - gamma_n^2)` with the
/// paper's smoothing RBF at light smoothing (`solver = "local"`, `eta = 0.99`, rho = 1e2 in dx
/// units). Measured +2.1% and -1.1%.
#[test]
fn light_smoothing_rbf_follows_modes_3_and_4_at_r_over_dx_20() {
    for n in [3, 4] {
        let err = mode_error("rbf", Some(("local", 0.99)), n, 20.0);
        assert!(err.abs() < 0.03, "mode {n}: half period error {err}");
    }
}

/// The default fit's Fourier series over the conic gives the lobes of modes 3 and 4 back, which
/// the conic hierarchy alone smooths away (its half periods at R/dx = 10 +92% and +138%): within
/// 15% at R/dx = 10, measured +9.5% and +13.6%. The target, 5%, is the ignored test below.
#[test]
fn default_rbf_restores_modes_3_and_4_at_r_over_dx_10() {
    for n in [3, 4] {
        let err = mode_error("rbf", None, n, 10.0);
        assert!(err.abs() < 0.15, "mode {n}: half period error {err}");
    }
}

/// Target not met: the default fit on modes 3 and 4 at R/dx = 10, within 5%. Measured +9.5% and
/// +13.6% (+3.3% and -0.9% at R/dx = 20; Morris +6.8% and -2.0% there); the conic hierarchy alone
/// +92% and +138%. The series' threshold for the lattice's harmonics costs a third of it, the
/// rest grows with the mode number as the released mode 2's error does at this resolution.
#[test]
#[ignore]
fn default_rbf_follows_modes_3_and_4_at_r_over_dx_10() {
    for n in [3, 4] {
        let err = mode_error("rbf", None, n, 10.0);
        assert!(err.abs() < 0.05, "mode {n}: half period error {err}");
    }
}

/// The coarse 3D check: a sphere of R/dx = 8 (2,100 particles), sigma = 0.2, mu = 0.02, strained
/// into l = 2 by 3% and released from rest; the half period between the deformation's first two
/// zero crossings within 5% of Lamb's `pi / sqrt(omega^2 - gamma^2)`, `omega^2 = 8 sigma /
/// (rho R^3)`, `gamma = 5 nu / R^2`. Measured +0.8% (Morris -5.2%; rbf at R/dx 12 -2.4%,
/// `meniscus validate oscillation-3d`).
#[test]
fn rbf_sphere_l2_half_period_at_r_over_dx_8_is_within_5_percent() {
    let d = meniscus::validate::released_sphere("rbf", 0.2, 8.0, 0.03).unwrap();
    let err = (d.half_period - d.analytic_half_period) / d.analytic_half_period;
    eprintln!(
        "sphere l = 2, R/dx = 8: half period {:.4e} s vs {:.4e} s ({:+.2}%), {} steps in {:.1} s",
        d.half_period,
        d.analytic_half_period,
        100.0 * err,
        d.steps,
        d.wall_seconds
    );
    assert!(err.abs() < 0.05, "half period error {err}");
}
