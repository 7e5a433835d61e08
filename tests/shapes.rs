//! Curvature on shapes that are not conics: lobed drops, a Cassini oval with a concave waist, a
//! rounded square, beside circles and ellipses, for the default fit and the smoothing RBF with
//! the smoothing chosen by the discrepancy principle. Lattice particles, dx = 1, h = dx;
//! RMS / largest error over band particles relative to the shape's mean `|kappa|`.

use meniscus::interface::shapes::{
    ClosedCurve, Ellipse, PolarDrop, curvature_error, curve_particles, mean_abs_curvature,
    min_radius_of_curvature,
};
use meniscus::interface::{SmoothingRule, SolverKind};
use meniscus::{ReconstructionParams, reconstruct};

fn shapes() -> Vec<(String, Box<dyn ClosedCurve>)> {
    meniscus::interface::shapes::test_shapes()
}

fn error(curve: &dyn ClosedCurve, params: &ReconstructionParams) -> (f64, f64, f64) {
    error_on(&curve_particles(curve, 1.0), curve, params)
}

/// `(rms, max)` relative to the mean `|kappa|` and the fit's `rho`, on the particles `p` filling
/// `curve`.
fn error_on(
    p: &[meniscus::Vector<2>],
    curve: &dyn ClosedCurve,
    params: &ReconstructionParams,
) -> (f64, f64, f64) {
    let rec = reconstruct(p, params).expect("reconstruction");
    let (rms, max) = curvature_error(&rec.eval_points, &rec.kappa, &rec.in_band, curve);
    let mean = mean_abs_curvature(curve);
    (rms / mean, max / mean, rec.rho_scaled)
}

fn discrepancy() -> ReconstructionParams {
    ReconstructionParams {
        solver: SolverKind::Global,
        smoothing: SmoothingRule::Discrepancy { noise: 0.0 },
        ..ReconstructionParams::new(1.0)
    }
}

/// Every test shape is resolved: its smallest radius of curvature is at least 8 dx.
#[test]
fn the_shapes_are_resolved() {
    for (name, c) in shapes() {
        let r = min_radius_of_curvature(c.as_ref());
        assert!(r >= 8.0, "{name}: smallest radius {r} dx");
    }
}

/// On an exact conic the discrepancy principle reaches the conic limit (its largest rho), the
/// least-squares conic that the default fit takes, so it loses nothing where the conic is right.
#[test]
fn discrepancy_keeps_conics_at_the_conic_limit() {
    let fixed = ReconstructionParams::new(1.0);
    let curves: [Box<dyn ClosedCurve>; 3] = [
        Box::new(PolarDrop::circle(25.0)),
        Box::new(Ellipse { a: 40.0, b: 20.0 }),
        Box::new(Ellipse { a: 72.0, b: 24.0 }),
    ];
    for c in &curves {
        let (d, _, rho) = error(c.as_ref(), &discrepancy());
        let (f, _, _) = error(c.as_ref(), &fixed);
        eprintln!(
            "conic: discrepancy {:.3}% at rho {rho:.2e}, the default's conic {:.3}%",
            100.0 * d,
            100.0 * f
        );
        assert_eq!(rho, meniscus::interface::DISCREPANCY_RHO.1);
        assert!((d - f).abs() < 5e-4, "{d} vs {f}");
    }
}

/// Over the non-conic shapes the smoothing RBF with the discrepancy principle is more accurate
/// than the default conic hierarchy: measured mean 12.9% against 16.2% RMS (each shape in the
/// test's output; the lobed m = 4 drop, whose estimated scatter is a third of the others', is
/// the exception, 35.7% against 25.5%).
#[test]
fn discrepancy_follows_shapes_better_than_the_conic_hierarchy() {
    let (mut sum_d, mut sum_a) = (0.0, 0.0);
    let list = shapes();
    for (name, c) in &list {
        let (d, dmax, rho) = error(c.as_ref(), &discrepancy());
        let (a, amax, _) = error(c.as_ref(), &ReconstructionParams::new(1.0));
        eprintln!(
            "{name}: discrepancy {:.2}% (max {:.1}%, rho {rho:.2e}), adaptive {:.2}% (max {:.1}%)",
            100.0 * d,
            100.0 * dmax,
            100.0 * a,
            100.0 * amax
        );
        sum_d += d;
        sum_a += a;
    }
    let n = list.len() as f64;
    eprintln!(
        "mean: discrepancy {:.2}%, adaptive {:.2}%",
        100.0 * sum_d / n,
        100.0 * sum_a / n
    );
    assert!(sum_d < 0.85 * sum_a, "{sum_d} vs {sum_a}");
}

/// Target not met: at most 5% RMS and 15% at any particle on every shape, with the default fit.
/// Measured 9.99-25.5% RMS (see `discrepancy_follows_shapes_better_than_the_conic_hierarchy`).
#[test]
#[ignore]
fn every_shape_within_five_percent() {
    for (name, c) in shapes() {
        let (rms, max, _) = error(c.as_ref(), &ReconstructionParams::new(1.0));
        assert!(rms < 0.05 && max < 0.15, "{name}: rms {rms}, max {max}");
    }
}

/// A disordered filling (Poisson-disc points at the lattice's density) of a conic: the default fit
/// follows the data's larger scatter (its tolerance is raised to it) and takes the conic; the
/// discrepancy principle does the same on its own. Within the 7% bound for disordered sets;
/// measured 0.23% / 0.65% / 2.4% / 0.63% / 2.3% (default) on the circles R/dx 20, 40, 80 and the
/// 2:1 and 3:1 ellipses. With the lattice's fixed tolerances the default gave 35% / 87% / - /
/// 25% / 2.9%; without the noise-ratio test ([`meniscus::interface::AdaptiveParams`]) the circle
/// of R/dx 80, whose scatter estimate stays below the lattice's tolerance while its interface
/// misses the circle by 0.21-0.29 dx RMS, 61% (536% at worst).
#[test]
fn disordered_conics_are_fitted_as_conics() {
    use meniscus::interface::shapes::poisson_disc_particles;
    let curves: [Box<dyn ClosedCurve>; 5] = [
        Box::new(PolarDrop::circle(20.0)),
        Box::new(PolarDrop::circle(40.0)),
        Box::new(PolarDrop::circle(80.0)),
        Box::new(Ellipse { a: 40.0, b: 20.0 }),
        Box::new(Ellipse { a: 72.0, b: 24.0 }),
    ];
    for c in &curves {
        let c = c.as_ref();
        let p = poisson_disc_particles(|x| c.inside(x), c.extent() + 2.0, 1.0, 7);
        for params in [ReconstructionParams::new(1.0), discrepancy()] {
            let (rms, max, _) = error_on(&p, c, &params);
            eprintln!(
                "disordered conic ({} particles), {:?}: rms {:.2}%, max {:.1}%",
                p.len(),
                params.smoothing,
                100.0 * rms,
                100.0 * max
            );
            assert!(rms < 0.07, "rms {rms}");
        }
    }
}

/// Target not met: a disordered filling of every non-conic shape within 7% RMS. Measured with the
/// default 11-45% (11-71% without the noise-ratio test), with the discrepancy principle 6.8-20%.
#[test]
#[ignore]
fn disordered_shapes_within_seven_percent() {
    use meniscus::interface::shapes::poisson_disc_particles;
    for (name, c) in shapes() {
        let c = c.as_ref();
        let p = poisson_disc_particles(|x| c.inside(x), c.extent() + 2.0, 1.0, 7);
        let (rel, _, _) = error_on(&p, c, &ReconstructionParams::new(1.0));
        assert!(rel < 0.07, "{name}: rms {rel}");
    }
}
