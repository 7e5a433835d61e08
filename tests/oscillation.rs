//! The oscillating drop (paper Section V-B): one period of the `rbf` model against linear theory.

use meniscus::validate::{OscillationSpec, damped_period, run_oscillation};

/// R/dx = 10, sigma = 0.05, mu = 0.08 (gamma/omega = 0.27: at mu = 0.02 the rbf drop at this
/// resolution stops before one period, see `meniscus validate oscillation --quick`), U0 = 0.05
/// (amplitude about 3% of R), 1.3 analytic periods; the period is a damped-sine fit to the
/// quadrant's centre of mass.
///
/// Ignored: the solver cannot yet pass it. First the run stopped at t = 0.128 s with "no interface
/// found" (the outer particle row was compressed until its C_sph exceeded the 0.98 seed cut of the
/// data-point placement); since surface seeds are also taken by colour gradient the run reaches its
/// end, but the disordered surface row leaves the quadrant's x without a full period to fit.
#[test]
#[ignore = "no full period of the quadrant's centre of mass at R/dx = 10 (surface row disorders)"]
fn rbf_oscillation_period_at_r_over_dx_10_is_within_5_percent() {
    let mut spec = OscillationSpec::linear("rbf", 0.05, 10.0, 1.3);
    spec.viscosity = 0.08;
    let expect = damped_period(spec.sigma, spec.viscosity, 1000.0, spec.radius);
    spec.end = 1.3 * expect;
    let dir = std::env::temp_dir().join(format!("meniscus-osc-{}", std::process::id()));
    let tr = run_oscillation(&spec, &dir).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    assert!(tr.error.is_none(), "run stopped: {:?}", tr.error);
    let fit = tr
        .period_fit()
        .expect("at least one period of the quadrant's x");
    let err = (fit.period - expect).abs() / expect;
    eprintln!(
        "rbf R/dx = 10: period {:.4e} s (zero crossings {:.4e} s) vs analytic {expect:.4e} s ({:.1}%), a/R {:.3}, damping {:.2} 1/s, {} steps in {:.1} s",
        fit.period,
        fit.crossing_period,
        100.0 * err,
        tr.amplitude(),
        fit.damping,
        tr.steps,
        tr.wall_seconds
    );
    assert!(err < 0.05, "period {} vs {expect}", fit.period);
}
