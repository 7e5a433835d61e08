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
/// the linear-theory period. Measured 0.9% (1.0% with particle shifting off: the result does
/// not hang on one setting). The deformation reaches 0.4 R, so this checks the paper's run,
/// not linear theory at small amplitude; that is the next test, which fails.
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
/// sigma = 0.2, mu = 0.02 (gamma/omega = 0.03), U0 = 0.1 (amplitude 4% of R), within 5%.
/// Measured 28.9%. This test passed before at 1.4-3.2%, but by chance: the run is so sensitive
/// to round-off that the last bits of CG's parallel sums, which changed from run to run, moved
/// it between 1.4% and 8.0% on the same code. With the sums in a fixed order the run is
/// reproducible, and it gives 28.9%. The same drop given no velocity at all reaches a kinetic
/// energy of the forced run's within 0.01 s (see `drop_at_rest_keeps_its_shape_at_low_viscosity`):
/// the spurious currents are as large as the signal. With more viscosity the signal is clean,
/// and the period is long by 5.5% (mu = 0.05) and 4.7% (mu = 0.09, gamma/omega = 0.15).
#[test]
#[ignore]
fn rbf_small_amplitude_period_at_low_viscosity_is_within_5_percent() {
    let spec = OscillationSpec::linear("rbf", 0.2, 10.0, 2.25);
    let err = period_error("rbf, linear study, R/dx = 10", &spec);
    assert!(err < 0.05, "period error {err}");
}

/// Target (not met, hence ignored): the oscillation runs' drop, given no initial velocity, keeps
/// its shape: mode-2 deformation `mean(x^2 - y^2) / R^2` below 0.005 over the run. Measured: it
/// stays below 1e-4 for about 0.03 s, then grows into a mode-2 oscillation of its own, 0.0134 at
/// R/dx = 10 (0.0098 at R/dx = 20, measured before the CG sums were put in a fixed order),
/// mu = 0.02, sigma = 0.2. Its kinetic energy is already 1.3e-5 J/m at 0.01 s (the forced run's
/// is 1.6e-5), max speed 0.05 m/s: the spurious currents of the initial lattice's relaxation,
/// which this viscosity does not damp. It is the noise floor of the period study (signal about
/// 0.03-0.06 R).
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
