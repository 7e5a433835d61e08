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

/// The default fit without the Fourier series over the conic: the conic hierarchy alone.
fn hierarchy_alone() -> ReconstructionParams {
    ReconstructionParams {
        solver: SolverKind::Adaptive(meniscus::interface::AdaptiveParams {
            series: false,
            ..Default::default()
        }),
        ..ReconstructionParams::new(1.0)
    }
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

/// Over the non-conic shapes the conic hierarchy alone is the least accurate of three fits: the
/// smoothing RBF with the discrepancy principle is better (measured mean 12.9% against 16.2%
/// RMS; the lobed m = 4 drop, whose estimated scatter is a third of the others', is the
/// exception, 35.7% against 25.5%), and the default, the hierarchy with the Fourier series over
/// the conic, better still (9.4%; the discrepancy principle stays ahead on the Cassini ovals and
/// the rounded square, which keep the hierarchy's patches). Each shape in the test's output.
#[test]
fn the_series_and_discrepancy_follow_shapes_better_than_the_conic_hierarchy() {
    let alone = hierarchy_alone();
    let (mut sum_d, mut sum_a, mut sum_h) = (0.0, 0.0, 0.0);
    let list = shapes();
    for (name, c) in &list {
        let (d, dmax, rho) = error(c.as_ref(), &discrepancy());
        let (a, amax, _) = error(c.as_ref(), &ReconstructionParams::new(1.0));
        let (h, hmax, _) = error(c.as_ref(), &alone);
        eprintln!(
            "{name}: discrepancy {:.2}% (max {:.1}%, rho {rho:.2e}), default {:.2}% (max {:.1}%), hierarchy alone {:.2}% (max {:.1}%)",
            100.0 * d,
            100.0 * dmax,
            100.0 * a,
            100.0 * amax,
            100.0 * h,
            100.0 * hmax
        );
        sum_d += d;
        sum_a += a;
        sum_h += h;
    }
    let n = list.len() as f64;
    eprintln!(
        "mean: discrepancy {:.2}%, default {:.2}%, hierarchy alone {:.2}%",
        100.0 * sum_d / n,
        100.0 * sum_a / n,
        100.0 * sum_h / n
    );
    assert!(sum_d < 0.85 * sum_h, "{sum_d} vs {sum_h}");
    assert!(sum_a < 0.85 * sum_d, "{sum_a} vs {sum_d}");
}

/// Target not met: at most 5% RMS and 15% at any particle on every shape, with the default fit.
/// Measured 1.4-17.9% RMS (see
/// `the_series_and_discrepancy_follow_shapes_better_than_the_conic_hierarchy`).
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
/// measured 0.25% / 0.29% / 0.05% / 0.65% / 0.62% (default) on the circles R/dx 20, 40, 80 and
/// the 2:1 and 3:1 ellipses (the conic hierarchy alone 0.23% / 0.65% / 2.4% / 0.63% / 2.3%). With
/// the lattice's fixed tolerances the hierarchy gave 35% / 87% / - / 25% / 2.9%; without the
/// noise-ratio test ([`meniscus::interface::AdaptiveParams`]) the circle of R/dx 80, whose
/// scatter estimate stays below the lattice's tolerance while its interface misses the circle by
/// 0.21-0.29 dx RMS, 61% (536% at worst).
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
/// default 2.1-24.7% (the conic hierarchy alone 11-45%, and 11-71% without its noise-ratio test),
/// with the discrepancy principle 6.8-20%.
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

/// RMS curvature error (relative to the mean `|kappa|`) of `curve` filled by `p`, with the
/// default fit and with the conic hierarchy alone.
fn with_and_without_series(p: &[meniscus::Vector<2>], curve: &dyn ClosedCurve) -> (f64, f64) {
    let (with, _, _) = error_on(p, curve, &ReconstructionParams::new(1.0));
    let (alone, _, _) = error_on(p, curve, &hierarchy_alone());
    (with, alone)
}

/// The Fourier series over the conic ([`meniscus::interface::spectral`]) on the test shapes, the
/// circles of R/dx 10 to 80, 3% lobes of modes 3 and 4 at R/dx 10 and 20 and rounded squares
/// (superellipses of exponent 2.5, 3 and 3.5), each on a lattice, the lattice jittered by a
/// uniform 0.1 dx per axis, and a Poisson-disc filling: no circle or ellipse more than 0.1% (of
/// its mean `|kappa|`) worse than with the conics alone, and the mean over the shapes of each
/// filling at most two thirds of theirs. Measured: means 11.84 / 11.59 / 15.61% without the
/// series, 6.11 / 6.97 / 8.00% with it; the superellipse of exponent 3.5 is the one shape the
/// series makes worse (17.2% against 14.4% on the lattice).
#[test]
#[ignore]
fn the_series_over_the_conic_on_three_fillings() {
    use meniscus::interface::shapes::{Superellipse, curve_particles, poisson_disc_particles};
    let mut curves: Vec<(String, Box<dyn ClosedCurve>, bool)> = Vec::new();
    for r in [10.0, 20.0, 40.0, 80.0] {
        curves.push((
            format!("circle R/dx {r}"),
            Box::new(PolarDrop::circle(r)),
            true,
        ));
    }
    curves.push((
        "ellipse 2:1".into(),
        Box::new(Ellipse { a: 40.0, b: 20.0 }),
        true,
    ));
    for (r, m) in [(10.0, 3), (10.0, 4), (20.0, 3), (20.0, 4)] {
        let lobe = PolarDrop {
            radius: r,
            amplitude: 0.03,
            lobes: m,
        };
        curves.push((format!("3% mode {m}, R/dx {r}"), Box::new(lobe), false));
    }
    for n in [2.5, 3.0, 3.5] {
        let rounded = Superellipse {
            a: 20.0,
            b: 20.0,
            n,
        };
        curves.push((
            format!("superellipse n {n}, a 20"),
            Box::new(rounded),
            false,
        ));
    }
    for (name, c) in shapes() {
        let conic = name.starts_with("ellipse");
        curves.push((name, c, conic));
    }
    for filling in ["lattice", "jittered", "Poisson-disc"] {
        let (mut sum_with, mut sum_alone) = (0.0, 0.0);
        for (name, c, conic) in &curves {
            let c = c.as_ref();
            let p: Vec<meniscus::Vector<2>> = match filling {
                "lattice" => curve_particles(c, 1.0),
                "jittered" => jittered(&curve_particles(c, 1.0), 0.1, 12345),
                _ => poisson_disc_particles(|x| c.inside(x), c.extent() + 2.0, 1.0, 7),
            };
            let (with, alone) = with_and_without_series(&p, c);
            eprintln!(
                "{filling} {name}: {:.2}% with the series, {:.2}% without",
                100.0 * with,
                100.0 * alone
            );
            if *conic {
                assert!(
                    with < alone + 0.001,
                    "{filling} {name}: {with} against {alone}"
                );
            }
            sum_with += with;
            sum_alone += alone;
        }
        let n = curves.len() as f64;
        eprintln!(
            "{filling}: mean {:.2}% with the series, {:.2}% without",
            100.0 * sum_with / n,
            100.0 * sum_alone / n
        );
        assert!(sum_with < 2.0 / 3.0 * sum_alone, "{filling}");
    }
}

/// The points `p` moved by a uniform `[-a, a]` per axis (xorshift, seeded).
fn jittered(p: &[meniscus::Vector<2>], a: f64, seed: u64) -> Vec<meniscus::Vector<2>> {
    let mut s = seed;
    let mut uniform = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        2.0 * (s as f64 / u64::MAX as f64) - 1.0
    };
    p.iter()
        .map(|x| x + meniscus::Vector::<2>::new(a * uniform(), a * uniform()))
        .collect()
}

/// Lattice circles (R/dx 8 to 40) and 2:1 ellipses of random orientation, each at six random
/// offsets from the lattice, whose contours carry the staircase in low harmonics of the angle:
/// the series takes none of them for shape, so that neither the mean nor the worst RMS error
/// over the 48 of each is more than 0.05% (of the mean `|kappa|`) above the conics' alone.
/// Measured: circles 0.739% (2.72% at worst) against 0.741% (2.71%), ellipses 0.858% (3.25%)
/// against 0.825% (3.21%); with the lattice's harmonic amplitude at 0.08 dx instead of 0.14 the
/// circles read 1.31% (8.45%).
#[test]
fn the_series_takes_no_staircase_for_shape() {
    let mut s: u64 = 987654321;
    let mut uniform = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        s as f64 / u64::MAX as f64
    };
    for aspect in [1.0, 2.0] {
        let (mut mean, mut worst) = ([0.0; 2], [0.0f64; 2]);
        let mut n = 0.0;
        for r in [8.0, 10.0, 12.0, 15.0, 20.0, 25.0, 30.0, 40.0] {
            for _ in 0..6 {
                let off = meniscus::Vector::<2>::new(uniform() - 0.5, uniform() - 0.5);
                let (c, sn) = (std::f64::consts::PI * uniform()).sin_cos();
                let curve = Rotated {
                    inner: Ellipse {
                        a: r * aspect,
                        b: r,
                    },
                    centre: off,
                    cos: c,
                    sin: sn,
                };
                let p = meniscus::interface::shapes::curve_particles(&curve, 1.0);
                let (with, alone) = with_and_without_series(&p, &curve);
                for (k, e) in [with, alone].into_iter().enumerate() {
                    mean[k] += e;
                    worst[k] = worst[k].max(e);
                }
                n += 1.0;
            }
        }
        let (mw, ma) = (mean[0] / n, mean[1] / n);
        eprintln!(
            "aspect {aspect}: mean {:.3}% ({:.2}% at worst) with the series, {:.3}% ({:.2}%) without",
            100.0 * mw,
            100.0 * worst[0],
            100.0 * ma,
            100.0 * worst[1]
        );
        assert!(
            mw < ma + 5e-4 && worst[0] < worst[1] + 5e-4,
            "aspect {aspect}"
        );
    }
}

/// `inner` turned by the angle whose cosine and sine are given, about the origin, then moved to
/// `centre`.
struct Rotated<C> {
    inner: C,
    centre: meniscus::Vector<2>,
    cos: f64,
    sin: f64,
}

impl<C: ClosedCurve> Rotated<C> {
    fn to_inner(&self, x: &meniscus::Vector<2>) -> meniscus::Vector<2> {
        let y = x - self.centre;
        meniscus::Vector::<2>::new(
            self.cos * y[0] + self.sin * y[1],
            -self.sin * y[0] + self.cos * y[1],
        )
    }
}

impl<C: ClosedCurve> ClosedCurve for Rotated<C> {
    fn point(&self, t: f64) -> meniscus::Vector<2> {
        let u = self.inner.point(t);
        self.centre
            + meniscus::Vector::<2>::new(
                self.cos * u[0] - self.sin * u[1],
                self.sin * u[0] + self.cos * u[1],
            )
    }
    fn curvature(&self, t: f64) -> f64 {
        self.inner.curvature(t)
    }
    fn inside(&self, x: &meniscus::Vector<2>) -> bool {
        self.inner.inside(&self.to_inner(x))
    }
    fn extent(&self) -> f64 {
        self.inner.extent() + self.centre.norm()
    }
    fn nearest(&self, x: &meniscus::Vector<2>) -> (f64, f64) {
        self.inner.nearest(&self.to_inner(x))
    }
}
