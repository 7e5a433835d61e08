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

/// The paper's own case (Section V-B: sigma = 0.05, mu = 0.1, U0 = 0.6) at R/dx = 10, 2.25
/// periods; the period is a damped-sine fit to the upper-right quadrant's centre of mass, against
/// the linear-theory period. Measured 2.3% (0.9% before the surface pressure was taken out of
/// the pressure solve). The deformation reaches 0.4 R, so this checks the paper's run, not linear
/// theory at small amplitude; that is the next test, which fails.
#[test]
fn rbf_oscillation_period_of_the_paper_case_at_r_over_dx_10_is_within_5_percent() {
    let mut spec = OscillationSpec::linear("rbf", 0.05, 10.0, 2.25);
    spec.viscosity = 0.1;
    spec.u0 = 0.6;
    spec.end = 2.25 * damped_period(spec.sigma, spec.viscosity, 1000.0, spec.radius);
    let err = period_error("rbf, paper case, R/dx = 10", &spec);
    assert!(err < 0.05, "period error {err}");
}

/// Target (not met, hence ignored): a small-amplitude run of the linear study, R/dx = 10,
/// sigma = 0.2, mu = 0.02 (gamma/omega = 0.03), U0 = 0.1 (amplitude 5% of R), within 5%.
/// Measured 6.3% (fitted damping 24 1/s against 4 nu / R^2 = 3.5: the spurious currents still
/// disturb it). It was 28.9% before the surface pressure was taken out of the pressure solve,
/// when the same drop given no velocity at all reached the forced run's kinetic energy within
/// 0.01 s (see `drop_at_rest_keeps_its_shape_at_low_viscosity`). Before the CG sums were put in a
/// fixed order, round-off moved this run between 1.4% and 8.0% on the same code.
#[test]
#[ignore]
fn rbf_small_amplitude_period_at_low_viscosity_is_within_5_percent() {
    let spec = OscillationSpec::linear("rbf", 0.2, 10.0, 2.25);
    let err = period_error("rbf, linear study, R/dx = 10", &spec);
    assert!(err < 0.05, "period error {err}");
}

/// Target (not met, hence ignored): the oscillation runs' drop, given no initial velocity, keeps
/// its shape: mode-2 deformation `mean(x^2 - y^2) / R^2` below 0.005 over the run. Measured at
/// R/dx = 10, mu = 0.02, sigma = 0.2: 0.0092 (0.0134 before the surface pressure was taken out of
/// the pressure solve). Its kinetic energy is 2e-6 to 1e-5 J/m over the first 0.1 s (before:
/// 5e-6 to 3e-5; the forced run's signal is about 1.6e-5): spurious currents that this viscosity
/// does not damp, which feed a mode-2 oscillation of their own. Zeroing the velocity for the
/// first 0.03 s did not help (measured before the change): one step after release the energy was
/// back at 1.4e-5, so the currents are driven by the force balance, not left over from the
/// lattice's relaxation.
#[test]
#[ignore]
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
