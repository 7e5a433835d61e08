//! The oscillating drop (paper Section V-B): the period of the `rbf` model against linear theory.

use meniscus::validate::{OscillationSpec, damped_period, run_oscillation};

/// R/dx = 10, sigma = 0.2, mu = 0.02 (gamma/omega = 0.03), U0 = 0.1 (amplitude about 4% of R),
/// 2.25 analytic periods, as in `meniscus validate oscillation --quick`; the period is a damped-sine
/// fit to the upper-right quadrant's centre of mass. sigma = 0.2 has the smallest gamma/omega of the
/// study, where the weak-damping formula is best. Measured 3.1%; at this resolution the study's
/// other sigma values give 4.4 / 6.9 / 4.5 / 4.0% (sigma = 0.0125 / 0.025 / 0.05 / 0.1).
#[test]
fn rbf_oscillation_period_at_r_over_dx_10_is_within_5_percent() {
    let spec = OscillationSpec::linear("rbf", 0.2, 10.0, 2.25);
    let expect = damped_period(spec.sigma, spec.viscosity, 1000.0, spec.radius);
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
