//! Rayleigh–Plateau in CI: a periodic column at Rayleigh's fastest mode grows at Rayleigh's rate.

use meniscus::surface_tension::ForceDirection;
use meniscus::validate::jet::{
    JET_DENSITY, JET_SIGMA, JET_VISCOSITY, JetSpec, run_jet, viscous_growth_rate,
};

/// R/dx 6, `k R` = 0.698, released from rest at 15% (the lattice holds 0.155 R), 4 ms: the
/// growth rate of `a0 cosh(omega t)` with the rbf force along the colour's gradient. Measured
/// +6% of Rayleigh's rate with Weber's viscous correction (161.2 1/s); at 5% (0.027 R on the
/// lattice) +17-21%, as the curvature's error is then of the mode's size; along the fit's normal
/// -48% (docs/validation/sphere.md).
#[test]
fn a_column_at_the_fastest_mode_grows_at_rayleighs_rate() {
    let spec = JetSpec {
        model: "rbf".into(),
        x: 0.7,
        resolution: 6.0,
        eps: 0.15,
        end: 4.0e-3,
        shifting: true,
        direction: ForceDirection::Colour,
    };
    let run = run_jet(&spec, 0.3);
    assert!(run.error.is_none(), "{:?}", run.error);
    let x = spec.wavenumber() * spec.radius();
    let theory = viscous_growth_rate(x, JET_SIGMA, JET_VISCOSITY, JET_DENSITY, spec.radius());
    let error = run.rate / theory - 1.0;
    println!(
        "k R = {x:.3}: a/R {:.4} -> {:.4} in {} steps, rate {:.2} 1/s against {theory:.2} ({:+.1}%)",
        run.amplitude[0],
        run.amplitude.last().unwrap(),
        run.steps,
        run.rate,
        100.0 * error
    );
    assert!(
        error.abs() < 0.1,
        "growth rate {:+.1}% of Rayleigh's",
        100.0 * error
    );
}
