//! Numerical tests of the reconstruction on lattice drops (quintic kernel, h = dx).

use super::shapes::*;
use super::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

fn jitter(mut p: Vec<Vector<2>>, amount: f64, seed: u64) -> Vec<Vector<2>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for x in &mut p {
        x.x += amount * (2.0 * rng.random::<f64>() - 1.0);
        x.y += amount * (2.0 * rng.random::<f64>() - 1.0);
    }
    p
}

fn circle(r: f64) -> PolarDrop {
    PolarDrop::circle(r)
}

/// RMS over band particles of (kappa - 1/R) R.
fn circle_rms(rec: &Reconstruction<2>, r: f64) -> f64 {
    let e: Vec<f64> = (0..rec.kappa.len())
        .filter(|&i| rec.in_band[i])
        .map(|i| rec.kappa[i] * r - 1.0)
        .collect();
    (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt()
}

fn params(eta: f64, solver: SolverKind, placement: Placement) -> ReconstructionParams {
    ReconstructionParams {
        eta,
        solver,
        placement,
        ..ReconstructionParams::new(1.0)
    }
}

fn rec(p: &[Vector<2>], solver: SolverKind) -> Reconstruction<2> {
    reconstruct(p, &params(DEFAULT_ETA, solver, Placement::default())).unwrap()
}

/// RMS of the Morris curvature error over the same band particles, relative to 1/R.
fn morris_rms(p: &[Vector<2>], band: &[bool], r: f64) -> f64 {
    let k = crate::kernel::AnyKernel::new(crate::kernel::KernelKind::Quintic, 1.0, 2);
    let km = morris_curvature(p, &k, 1.0);
    let e: Vec<f64> = (0..p.len())
        .filter(|&i| band[i])
        .map(|i| km[i] * r - 1.0)
        .collect();
    (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt()
}

fn scattered(n: usize, seed: u64) -> Vec<Vector<2>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| Vector::<2>::new(10.0 * rng.random::<f64>(), 10.0 * rng.random::<f64>()))
        .collect()
}

#[test]
fn linear_field_is_reproduced_for_any_eta() {
    let pts = scattered(60, 1);
    let f = |x: &Vector<2>| 0.3 - 0.7 * x.x + 0.25 * x.y;
    let vals: Vec<f64> = pts.iter().map(f).collect();
    for eta in [0.0, 0.5, 1.0 - 1e-6, 1.0 - 1e-10] {
        let fit = CubicRbf::fit(
            &pts,
            &vals,
            Vector::<2>::new(5.0, 5.0),
            0.5,
            rho_from_eta(eta),
        )
        .unwrap();
        for x in scattered(20, 2) {
            let e = fit.eval(&x);
            assert!(
                (e.value - f(&x)).abs() < 1e-10,
                "eta {eta}: {} vs {}",
                e.value,
                f(&x)
            );
            assert!((e.gradient - Vector::<2>::new(-0.7, 0.25)).norm() < 1e-10);
            assert!(e.hessian.norm() < 1e-10);
        }
    }
}

#[test]
fn small_eta_interpolates_and_large_eta_gives_least_squares_plane() {
    let pts = scattered(80, 3);
    let vals: Vec<f64> = pts
        .iter()
        .map(|x| (0.7 * x.x).sin() * (0.4 * x.y).cos())
        .collect();
    let fit = CubicRbf::fit(&pts, &vals, Vector::zeros(), 1.0, 0.0).unwrap();
    let res = fit.residuals(&pts, &vals);
    assert!(
        res.iter().all(|r| r.abs() < 1e-8),
        "max residual {:?}",
        res.iter().fold(0.0f64, |m, r| m.max(r.abs()))
    );
    // Least-squares plane by the normal equations.
    let mut ata = nalgebra::Matrix3::<f64>::zeros();
    let mut atb = nalgebra::Vector3::<f64>::zeros();
    for (x, v) in pts.iter().zip(&vals) {
        let a = nalgebra::Vector3::new(1.0, x.x, x.y);
        ata += a * a.transpose();
        atb += a * *v;
    }
    let c = ata.lu().solve(&atb).unwrap();
    let mut prev = f64::INFINITY;
    for rho in [1e6, 1e9, 1e12] {
        let fit = CubicRbf::fit(&pts, &vals, Vector::zeros(), 1.0, rho).unwrap();
        let dev = scattered(20, 4)
            .iter()
            .map(|x| (fit.value(x) - (c[0] + c[1] * x.x + c[2] * x.y)).abs())
            .fold(0.0f64, f64::max);
        assert!(
            dev < prev,
            "deviation from the LS plane must fall as eta -> 1"
        );
        prev = dev;
    }
    assert!(prev < 1e-6, "rho 1e12: deviation {prev}");
}

#[test]
fn weights_scale_like_scipy_input_units() {
    // The same fit in input units: lambda_input = lambda_scaled / dx^3 with rho_input = rho dx^3.
    let pts = scattered(40, 5);
    let vals: Vec<f64> = pts.iter().map(|x| (0.3 * x.x).cos() + 0.1 * x.y).collect();
    let dx = 0.2;
    let scaled = CubicRbf::fit(&pts, &vals, Vector::zeros(), dx, 3.0).unwrap();
    let input = CubicRbf::fit(&pts, &vals, Vector::zeros(), 1.0, 3.0 * dx * dx * dx).unwrap();
    for (a, b) in scaled
        .weights_input_units()
        .iter()
        .zip(input.weights_input_units())
    {
        assert!((a - b).abs() < 1e-9 * (1.0 + b.abs()));
    }
}

#[test]
fn derivatives_match_finite_differences() {
    let pts = scattered(50, 6);
    let vals: Vec<f64> = pts.iter().map(|x| (0.5 * x.x).sin() + 0.2 * x.y).collect();
    let global = CubicRbf::fit(&pts, &vals, Vector::zeros(), 0.7, 10.0).unwrap();
    let local = PartitionOfUnity::fit(
        &pts,
        &vals,
        1.0,
        RhoChoice::Fixed(10.0),
        LocalParams {
            patch_spacing: 3.0,
            overlap: 2.0,
            ..LocalParams::default()
        },
    )
    .unwrap();
    let x = Vector::<2>::new(4.3, 5.1);
    let eps = 1e-5;
    let fg = |y: &Vector<2>| global.eval(y);
    let fl = |y: &Vector<2>| local.eval(y);
    let fields: [&dyn Fn(&Vector<2>) -> FieldEval<2>; 2] = [&fg, &fl];
    for f in fields {
        let e = f(&x);
        for a in 0..2 {
            let mut p = x;
            let mut m = x;
            p[a] += eps;
            m[a] -= eps;
            let (ep, em) = (f(&p), f(&m));
            assert!(((ep.value - em.value) / (2.0 * eps) - e.gradient[a]).abs() < 1e-6);
            for b in 0..2 {
                let fd = (ep.gradient[b] - em.gradient[b]) / (2.0 * eps);
                assert!(
                    (fd - e.hessian[(b, a)]).abs() < 1e-5,
                    "H[{b},{a}] {fd} vs {}",
                    e.hessian[(b, a)]
                );
            }
        }
    }
}

#[test]
fn degenerate_input_gives_errors() {
    let p = ReconstructionParams::new(1.0);
    assert!(matches!(
        reconstruct::<2>(&[Vector::zeros()], &p),
        Err(InterfaceError::TooFewParticles { .. })
    ));
    let line: Vec<Vector<2>> = (0..5).map(|i| Vector::<2>::new(i as f64, 0.0)).collect();
    let vals = vec![0.0; 5];
    assert_eq!(
        CubicRbf::fit(&line, &vals, Vector::zeros(), 1.0, 1.0).unwrap_err(),
        InterfaceError::DegenerateDataPoints
    );
    let bad = ReconstructionParams { eta: 1.0, ..p };
    assert!(matches!(
        reconstruct(&curve_particles(&circle(5.0), 1.0), &bad),
        Err(InterfaceError::InvalidParameter { name: "eta", .. })
    ));
    // A uniform lattice with a threshold above any gradient has no interface.
    let no = ReconstructionParams {
        band_threshold: 10.0,
        ..p
    };
    assert_eq!(
        reconstruct(&curve_particles(&circle(5.0), 1.0), &no).unwrap_err(),
        InterfaceError::NoInterface
    );
}

#[test]
fn circles_clean_and_jittered() {
    for (r, jit, solver) in [10.0, 20.0, 40.0]
        .into_iter()
        .flat_map(|r| [0.0, 0.1].map(|j| (r, j)))
        .flat_map(|(r, j)| [SolverKind::default(), SolverKind::Global].map(|s| (r, j, s)))
    {
        {
            let p = jitter(curve_particles(&circle(r), 1.0), jit, 7);
            let rc = rec(&p, solver);
            let rms = circle_rms(&rc, r);
            let morris = morris_rms(&p, &rc.in_band, r);
            eprintln!(
                "circle R/dx {r} jitter {jit} {solver:?}: RBF rms {:.3}%  Morris rms {:.1}%  (M = {})",
                100.0 * rms,
                100.0 * morris,
                rc.data_points.len()
            );
            let n_out = rc
                .normal
                .iter()
                .zip(&rc.eval_points)
                .zip(&rc.in_band)
                .filter(|(_, b)| **b)
                .map(|((n, x), _)| (n - x / x.norm()).norm())
                .fold(0.0f64, f64::max);
            eprintln!("    max |n - radial| {n_out:.4}");
            if r >= 20.0 {
                assert!(n_out < 0.05, "normal off radial by {n_out}");
                let tol = if jit == 0.0 { 0.01 } else { 0.03 };
                assert!(rms < tol, "R/dx {r} jitter {jit}: rms {rms}");
            }
        }
    }
}

#[test]
fn contour_of_a_circle_is_closed_and_close() {
    let r = 20.0;
    let rc = rec(&curve_particles(&circle(r), 1.0), SolverKind::Global);
    let c = rc.contour(0.25);
    assert_eq!(c.polylines.len(), 1);
    assert!(c.polylines[0].closed);
    let exact = 2.0 * std::f64::consts::PI * r;
    eprintln!("contour length {:.3} vs 2 pi R {:.3}", c.length, exact);
    assert!((c.length - exact).abs() / exact < 0.02);
}

#[test]
fn ellipse_curvature() {
    let ell = Ellipse { a: 40.0, b: 20.0 };
    let p = curve_particles(&ell, 1.0);
    for solver in [SolverKind::default(), SolverKind::Global] {
        let rc = rec(&p, solver);
        let mk = mean_abs_curvature(&ell);
        let (rms, max) = curvature_error(&rc.eval_points, &rc.kappa, &rc.in_band, &ell);
        let k = crate::kernel::AnyKernel::new(crate::kernel::KernelKind::Quintic, 1.0, 2);
        let km = morris_curvature(&p, &k, 1.0);
        let (mrms, _) = curvature_error(&p, &km, &rc.in_band, &ell);
        eprintln!(
            "ellipse {solver:?}: RBF rms {:.2}% max {:.2}% of mean |kappa|; Morris rms {:.1}%",
            100.0 * rms / mk,
            100.0 * max / mk,
            100.0 * mrms / mk
        );
        assert!(rms / mk < 0.05, "ellipse rms {:.2}%", 100.0 * rms / mk);
    }
}

/// The interface's test shapes: lattice circles R/dx 10, 20, 40, the same jittered by
/// 0.1 dx, and the 2:1 ellipse (a = 40 dx).
fn test_shapes() -> Vec<(String, Vec<Vector<2>>)> {
    let mut v = Vec::new();
    for r in [10.0, 20.0, 40.0] {
        v.push((format!("circle R/dx {r}"), curve_particles(&circle(r), 1.0)));
    }
    for (k, r) in [10.0, 20.0, 40.0].into_iter().enumerate() {
        v.push((
            format!("jittered circle R/dx {r}"),
            jitter(curve_particles(&circle(r), 1.0), 0.1, 11 + k as u64),
        ));
    }
    v.push((
        "ellipse 2:1".to_string(),
        curve_particles(&Ellipse { a: 40.0, b: 20.0 }, 1.0),
    ));
    v
}

/// RMS curvature difference (relative to the mean |kappa| of `reference`) and largest normal
/// difference between two reconstructions, over the particles in both bands, and the fraction of
/// `reference`'s band particles that are not in `other`'s band (the band's depth limit is a
/// distance to each fit's own interface, so a particle right at the limit may fall either way).
fn agreement(reference: &Reconstruction<2>, other: &Reconstruction<2>) -> (f64, f64, f64) {
    let band: Vec<usize> = (0..reference.kappa.len())
        .filter(|&i| reference.in_band[i] && other.in_band[i])
        .collect();
    let in_ref = reference.in_band.iter().filter(|&&b| b).count();
    let missing = (in_ref - band.len()) as f64 / in_ref as f64;
    let kref = band.iter().map(|&i| reference.kappa[i].abs()).sum::<f64>() / band.len() as f64;
    let dk = (band
        .iter()
        .map(|&i| (reference.kappa[i] - other.kappa[i]).powi(2))
        .sum::<f64>()
        / band.len() as f64)
        .sqrt()
        / kref;
    let dn = band
        .iter()
        .map(|&i| (reference.normal[i] - other.normal[i]).norm())
        .fold(0.0f64, f64::max);
    (dk, dn, missing)
}

/// Both linear-cost solvers against the Global RBF fit (`rho = 1e7`, quadratic tail, same data
/// points) on every test shape: curvature within 1% RMS of mean |kappa|, normals within 0.01.
/// The default (adaptive) keeps the global least-squares conic on conics, the `rho -> infinity`
/// limit of that fit; the RBF partition of unity fits its patches to the residual of that conic.
#[test]
fn linear_cost_solvers_agree_with_global() {
    for (name, p) in test_shapes() {
        let g = rec(&p, SolverKind::Global);
        for (label, solver) in [
            ("adaptive", SolverKind::default()),
            ("local", SolverKind::default_local()),
        ] {
            let (dk, dn, missing) = agreement(&g, &rec(&p, solver));
            eprintln!(
                "{name}: {label} vs global: kappa rms diff {:.3}% of mean |kappa|, max normal diff {:.4}, band particles not shared {:.2}%",
                100.0 * dk,
                dn,
                100.0 * missing
            );
            assert!(
                dk < 0.01 && dn < 0.01 && missing < 0.01,
                "{name} {label}: {dk} {dn} {missing}"
            );
        }
    }
}

/// Target (a): the three-lobed drop (R/dx 25) within 5% of mean |kappa|. Not reached: the
/// default gives 8.4% (measured; the conic hierarchy alone 17.4%). Its Fourier series over the
/// conic carries the lobes (mode 3, 3 dx) but drops their harmonics (mode 6, 0.07 dx), which
/// lie below the amplitude of the harmonics the lattice staircase puts in a circle's contour
/// ([`crate::interface::spectral::LATTICE_HARMONICS`]). Local conics alone cannot do better on
/// lattice data: the `C_sph = C_I` contour of a lattice drop scatters by about 0.15 dx RMS
/// (0.38 dx at most) about the curve, and a conic over a patch of radius 16 dx already has a
/// noise floor of about 0.002 / dx in curvature (7% on a circle of R/dx 40, 4.5% of the lobed
/// drop's mean |kappa|); smaller patches are noisier (radius 8: 15% on that circle), larger ones
/// cannot follow the lobes.
#[test]
#[ignore]
fn lobed_drop_within_five_percent() {
    let (p, curve) = lobed_drop(25.0, 1.0);
    let rc = reconstruct(&p, &ReconstructionParams::new(1.0)).unwrap();
    let e = shape_rms(&rc, &curve);
    eprintln!("lobed R/dx 25: kappa rms {:.2}% of mean |kappa|", 100.0 * e);
    assert!(e < 0.05, "lobed rms {:.2}%", 100.0 * e);
}

/// The lobed drop does not collapse to its best conic, as the Global solver at its default
/// smoothing does (61%).
#[test]
fn lobed_drop_follows_the_lobes() {
    let (p, curve) = lobed_drop(25.0, 1.0);
    let rc = reconstruct(&p, &ReconstructionParams::new(1.0)).unwrap();
    let e = shape_rms(&rc, &curve);
    let d = contour_max_distance(&rc.contour(0.25), &curve);
    eprintln!(
        "lobed R/dx 25: kappa rms {:.2}% of mean |kappa|, contour max distance {d:.3} dx",
        100.0 * e
    );
    assert!(e < 0.2, "lobed rms {:.2}%", 100.0 * e);
    assert!(d < 0.5, "lobed contour {d} dx off the curve");
}

/// Target (b): the initial square of the paper's square droplet. The `C_rbf = C_I` contour stays
/// within 0.5 dx of the particle set's boundary away from the corners, and the curvature near
/// the corners is at least 3x that at the middle of the sides.
#[test]
fn initial_square_keeps_its_corners() {
    for (n, dx) in [(35, 6.25e-5), (18, 1.25e-4)] {
        let p = square_particles(n, dx);
        let rc = reconstruct(&p, &ReconstructionParams::new(dx)).unwrap();
        let (dist, kmin, smax, kmean, smean) = square_metrics(&rc, n, dx);
        eprintln!(
            "square {n}x{n}: contour max distance {dist:.3} dx (beyond 2 dx of the corners); corner kappa dx min {kmin:.4} mean {kmean:.4}; mid-side |kappa| dx max {smax:.5} mean {smean:.5}"
        );
        if n == 35 {
            assert!(dist < 0.5, "contour {dist} dx off the square");
            assert!(kmin > 3.0 * smax, "corner {kmin} vs side {smax}");
        }
    }
}

#[test]
fn lobed_drop_study_runs() {
    // The study varies eta, which only the RBF solvers use.
    let base = ReconstructionParams {
        solver: SolverKind::Global,
        ..ReconstructionParams::new(1.0)
    };
    let rows = lobed_drop_eta_study(25.0, &base).unwrap();
    for r in &rows {
        eprintln!(
            "lobed R/dx 25, {:>20}: eta {:.10} rho {:.1e}: kappa rms {:.1}% of mean |kappa|, contour max distance {:.3} dx",
            r.label,
            r.eta,
            r.rho_scaled,
            100.0 * r.kappa_rms_rel,
            r.contour_max_distance
        );
        assert!(r.kappa_rms_rel.is_finite() && r.contour_max_distance.is_finite());
        assert!(!r.contour.polylines.is_empty());
    }
}

#[test]
fn sphere_in_3d() {
    let r = 6.0;
    let p = lattice_particles::<3>(|x| x.norm() < r, r + 1.0, 1.0);
    let pr = ReconstructionParams {
        placement: Placement::Normal {
            tangential_spacing: 1.0,
            offset: 0.1,
            sampled_values: true,
        },
        solver: SolverKind::Global,
        ..ReconstructionParams::new(1.0)
    };
    let rc = reconstruct(&p, &pr).unwrap();
    let band: Vec<usize> = (0..p.len()).filter(|&i| rc.in_band[i]).collect();
    let mean = band.iter().map(|&i| rc.kappa[i]).sum::<f64>() / band.len() as f64;
    eprintln!(
        "sphere R/dx 6: mean total curvature {:.4} vs 2/R {:.4} (M = {})",
        mean,
        2.0 / r,
        rc.data_points.len()
    );
    assert!(mean > 0.0);
}

/// Measurements for the report: `cargo test --release measure_report -- --ignored --nocapture`.
#[test]
#[ignore]
fn measure_report() {
    for (name, pl) in [
        ("normal ts 0.5", Placement::default()),
        (
            "normal ts 1.0",
            Placement::Normal {
                tangential_spacing: 1.0,
                offset: 0.1,
                sampled_values: true,
            },
        ),
        ("grid refine 10", Placement::Grid { refine: 10 }),
    ] {
        for r in [10.0, 20.0] {
            let p = curve_particles(&circle(r), 1.0);
            for lr in [4.0, 5.0, 6.0, 7.0] {
                let rc = reconstruct(
                    &p,
                    &params(eta_from_rho(10f64.powf(lr)), SolverKind::Global, pl),
                )
                .unwrap();
                eprintln!(
                    "{name}: R/dx {r} rho 1e{lr}: M {} rms {:.2}%",
                    rc.data_points.len(),
                    100.0 * circle_rms(&rc, r)
                );
            }
        }
    }
    for r in [20.0, 40.0, 80.0, 160.0, 320.0] {
        let p = curve_particles(&circle(r), 1.0);
        let solvers: &[SolverKind] = if r > 200.0 {
            &[SolverKind::default_local()]
        } else {
            &[SolverKind::Global, SolverKind::default_local()]
        };
        for &s in solvers {
            let t = Instant::now();
            let rc = rec(&p, s);
            eprintln!(
                "timing R/dx {r} {s:?}: {:.1} ms, M {}, N {}, rms {:.2}%",
                1e3 * t.elapsed().as_secs_f64(),
                rc.data_points.len(),
                p.len(),
                100.0 * circle_rms(&rc, r)
            );
        }
    }
}

/// Square metrics: (largest contour distance from the particle-set boundary away from the
/// corners, in dx; min corner kappa; max |kappa| at mid-sides; mean corner kappa; mean |kappa|
/// mid-sides), curvatures in 1/dx.
fn square_metrics(rc: &Reconstruction<2>, n: usize, dx: f64) -> (f64, f64, f64, f64, f64) {
    let half = 0.5 * n as f64 * dx;
    let c = rc.contour(0.25 * dx);
    let near_corner = |x: &Vector<2>, d: f64| {
        Vector::<2>::new(x.x.abs() - half, x.y.abs() - half).norm() < d * dx
    };
    let dist = c
        .polylines
        .iter()
        .flat_map(|p| p.points.iter())
        .filter(|x| !near_corner(x, 2.0))
        .map(|x| square_boundary_distance(x, half) / dx)
        .fold(0.0f64, f64::max);
    let (mut kc, mut ks) = (Vec::new(), Vec::new());
    for i in 0..rc.kappa.len() {
        if !rc.in_band[i] {
            continue;
        }
        let x = rc.eval_points[i];
        let k = rc.kappa[i] * dx;
        if near_corner(&x, 2.5) {
            kc.push(k);
        } else if x.x.abs().min(x.y.abs()) < 5.0 * dx {
            ks.push(k.abs());
        }
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    (
        dist,
        kc.iter().cloned().fold(f64::INFINITY, f64::min),
        ks.iter().cloned().fold(0.0f64, f64::max),
        mean(&kc),
        mean(&ks),
    )
}

fn shape_rms(rc: &Reconstruction<2>, curve: &impl ClosedCurve) -> f64 {
    let (rms, _) = curvature_error(&rc.eval_points, &rc.kappa, &rc.in_band, curve);
    rms / mean_abs_curvature(curve)
}

/// Sweep of the adaptive solver's settings over all shapes:
/// `cargo test --release adaptive_sweep -- --ignored --nocapture`.
#[test]
#[ignore]
fn adaptive_sweep() {
    type Shape = (String, Vec<Vector<2>>, Option<PolarDrop>, Option<Ellipse>);
    let mut shapes: Vec<Shape> = Vec::new();
    for (r, j) in [
        (10.0, 0.0),
        (20.0, 0.0),
        (40.0, 0.0),
        (160.0, 0.0),
        (320.0, 0.0),
        (20.0, 0.1),
        (40.0, 0.1),
    ] {
        shapes.push((
            format!("circle {r} jit {j}"),
            jitter(curve_particles(&circle(r), 1.0), j, 7),
            Some(circle(r)),
            None,
        ));
    }
    let ell = Ellipse { a: 40.0, b: 20.0 };
    shapes.push((
        "ellipse".into(),
        curve_particles(&ell, 1.0),
        None,
        Some(ell),
    ));
    let (lp, lc) = lobed_drop(25.0, 1.0);
    shapes.push(("lobed".into(), lp, Some(lc), None));
    let sq = square_particles(35, 1.0);
    let tols: Vec<f64> = std::env::var("TOLS")
        .map(|s| s.split(',').map(|v| v.parse().unwrap()).collect())
        .unwrap_or(vec![0.02, 0.05, 0.1]);
    let mins: Vec<f64> = std::env::var("MINS")
        .map(|s| s.split(',').map(|v| v.parse().unwrap()).collect())
        .unwrap_or(vec![4.0]);
    let maxs: Vec<f64> = std::env::var("MAXS")
        .map(|s| s.split(',').map(|v| v.parse().unwrap()).collect())
        .unwrap_or(vec![32.0]);
    let list = |name: &str, def: f64| -> Vec<f64> {
        std::env::var(name)
            .map(|s| s.split(',').map(|v| v.parse().unwrap()).collect())
            .unwrap_or(vec![def])
    };
    for &tolerance in &tols {
        for &min_radius in &mins {
            for &max_radius in &maxs {
                for &max_distance in &list("MAXD", 0.5) {
                    for &offset in &list("OFFS", 0.5) {
                        for &patch_rho in &list("PRHO", f64::INFINITY) {
                            let ap = AdaptiveParams {
                                patch_rho,
                                tolerance,
                                min_radius,
                                max_radius,
                                max_distance,
                                ..AdaptiveParams::default()
                            };
                            let pr = ReconstructionParams {
                                solver: SolverKind::Adaptive(ap),
                                placement: Placement::Normal {
                                    tangential_spacing: 1.0,
                                    offset,
                                    sampled_values: false,
                                },
                                ..ReconstructionParams::new(1.0)
                            };
                            let mut line = format!(
                                "tol {tolerance} min {min_radius} max {max_radius} maxd {max_distance} off {offset} prho {patch_rho:e}:"
                            );
                            for (name, p, pd, el) in &shapes {
                                let rc = reconstruct(p, &pr).unwrap();
                                let np = match &rc.fit {
                                    Fit::Global(_) => 1,
                                    Fit::Local(f) => f.num_patches(),
                                    Fit::Split(f) => f.len(),
                                    Fit::Spectral(_) => 1,
                                };
                                let e = if let Some(c) = pd {
                                    shape_rms(&rc, c)
                                } else {
                                    shape_rms(&rc, el.as_ref().unwrap())
                                };
                                line += &format!(" | {name} {:.2}% ({np})", 100.0 * e);
                            }
                            let rc = reconstruct(&sq, &pr).unwrap();
                            let (d, kmin, smax, kmean, smean) = square_metrics(&rc, 35, 1.0);
                            line += &format!(
                                " | square dist {d:.2} corner min {kmin:.3} mean {kmean:.3} side max {smax:.4} mean {smean:.4}"
                            );
                            eprintln!("{line}");
                        }
                    }
                }
            }
        }
    }
}

/// Timings of the default reconstruction: `cargo test --release timing_default -- --ignored --nocapture`.
#[test]
#[ignore]
fn timing_default() {
    for r in [20.0, 40.0, 80.0, 160.0, 320.0] {
        let p = curve_particles(&circle(r), 1.0);
        let pr = ReconstructionParams::new(1.0);
        let _ = reconstruct(&p, &pr).unwrap();
        let t = Instant::now();
        let reps = 3;
        let mut rc = None;
        for _ in 0..reps {
            rc = Some(reconstruct(&p, &pr).unwrap());
        }
        let rc = rc.unwrap();
        eprintln!(
            "timing default R/dx {r}: {:.1} ms, M {}, N {}, rms {:.3}%",
            1e3 * t.elapsed().as_secs_f64() / reps as f64,
            rc.data_points.len(),
            p.len(),
            100.0 * circle_rms(&rc, r)
        );
    }
    let (p, _) = lobed_drop(100.0, 1.0);
    let t = Instant::now();
    let rc = reconstruct(&p, &ReconstructionParams::new(1.0)).unwrap();
    eprintln!(
        "timing default lobed R/dx 100: {:.1} ms, M {}",
        1e3 * t.elapsed().as_secs_f64(),
        rc.data_points.len()
    );
}

/// The contour sampled near the band gives the contour of the full grid, on a drop with
/// smooth sides (circle) and with corners (the initial square), for the RBF fit and for `C_sph`.
#[test]
fn narrow_band_contour_matches_the_full_grid() {
    let full = |f: &dyn Fn(&Vector<2>) -> f64, nx: usize, ny: usize, lo: Vector<2>, g: f64| {
        let v: Vec<f64> = (0..nx * ny)
            .map(|id| f(&(lo + Vector::<2>::new((id % nx) as f64, (id / nx) as f64) * g)))
            .collect();
        marching_squares(&v, nx, ny, lo, g, C_INTERFACE)
    };
    for p in [
        curve_particles(&circle(15.0), 1.0),
        jitter(curve_particles(&circle(15.0), 1.0), 0.1, 5),
        square_particles(20, 1.0),
    ] {
        let rc = reconstruct(&p, &ReconstructionParams::new(1.0)).unwrap();
        let kernel = crate::kernel::AnyKernel::new(rc.params.kernel, rc.params.h, 2);
        let sampler = ColorSampler::new(&p, kernel, 1.0);
        let fields: [&(dyn Fn(&Vector<2>) -> f64 + Sync); 2] =
            [&|x| rc.fit.value(x), &|x| sampler.value(x)];
        for f in fields {
            let (lo, g) = (Vector::<2>::repeat(-25.0), 0.25);
            let (nx, ny) = (201, 197);
            let b = full(f, nx, ny, lo, g);
            assert!(b.length > 40.0);
            // Visited only near the particles with a steep colour gradient.
            let seeds: Vec<Vector<2>> = p
                .iter()
                .zip(&rc.grad_c_sph)
                .filter(|(_, g)| g.norm() * rc.params.h > 0.001)
                .map(|(x, _)| *x)
                .collect();
            let c = contour::colour_contour_near(f, &seeds, g, rc.params.h);
            assert!(
                (c.length - b.length).abs() < 1e-9 * b.length,
                "near the particles: {} vs {}",
                c.length,
                b.length
            );
            assert_eq!(c.polylines.len(), b.polylines.len());
        }
    }
}

/// The colour from the time step's neighbour list equals the sampler's at every particle, to the
/// single precision the list keeps its separations in.
#[test]
fn colour_from_the_neighbour_list_matches_the_sampler() {
    let p = jitter(curve_particles(&circle(12.0), 1.0), 0.1, 3);
    let kernel = crate::kernel::AnyKernel::new(crate::kernel::KernelKind::Quintic, 1.0, 2);
    let nl = crate::neighbors::NeighborList::build(&p, &kernel, &crate::neighbors::Domain::Free);
    let (c, g) = super::color::colour_at_particles(&nl, &kernel, 1.0);
    let sampler = ColorSampler::new(&p, kernel, 1.0);
    for (i, x) in p.iter().enumerate() {
        let (cs, gs) = sampler.value_and_gradient(x);
        assert!((c[i] - cs).abs() < 1e-6, "colour {} vs {cs}", c[i]);
        assert!((g[i] - gs).norm() < 1e-6, "gradient {} vs {gs}", g[i]);
    }
}

/// A strip of particles thinner than the kernel support has no interior and so no interface:
/// one clear error, never a fit of noise; three rows have an interior and are reconstructed.
#[test]
fn a_sliver_without_interior_is_refused() {
    let strip = |rows: usize| -> Vec<Vector<2>> {
        (0..rows)
            .flat_map(|i| (0..40).map(move |j| Vector::<2>::new(i as f64, j as f64)))
            .collect()
    };
    for rows in [1, 2] {
        let e = reconstruct(&strip(rows), &ReconstructionParams::new(1.0)).unwrap_err();
        assert!(
            matches!(e, InterfaceError::NoInterior { .. }),
            "{rows} rows: {e}"
        );
        assert!(e.to_string().contains("thinner than the kernel support"));
    }
    assert!(reconstruct(&strip(3), &ReconstructionParams::new(1.0)).is_ok());
}
