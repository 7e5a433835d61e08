//! Curvature of the 3D reconstruction: spheres and an ellipsoid on lattices and on jittered
//! lattices, with the solver's 3D placement (normal triples a spacing apart). Total curvature (the sum
//! of the principal curvatures, `2 / R` on a sphere) at the interface, RMS over band particles
//! relative to the shape's mean `|kappa|` there.

use meniscus::interface::Placement;
use meniscus::interface::shapes::lattice_particles;
use meniscus::{ReconstructionParams, Vector, reconstruct};

/// An ellipsoid `sum (x_a / s_a)^2 = 1` (a sphere when the semi-axes are equal).
struct Ellipsoid([f64; 3]);

impl Ellipsoid {
    fn level(&self, x: &Vector<3>) -> f64 {
        (0..3).map(|a| (x[a] / self.0[a]).powi(2)).sum::<f64>() - 1.0
    }
    fn gradient(&self, x: &Vector<3>) -> Vector<3> {
        Vector::<3>::from_fn(|a, _| 2.0 * x[a] / self.0[a].powi(2))
    }
    /// The total curvature `div n` of the surface at the point nearest `x` (Newton steps along
    /// the gradient): `(tr H |g|^2 - g.H g) / |g|^3` with the diagonal Hessian `H`.
    fn curvature_near(&self, x: &Vector<3>) -> f64 {
        let mut y = *x;
        for _ in 0..30 {
            let g = self.gradient(&y);
            y -= g * (self.level(&y) / g.norm_squared());
        }
        let g = self.gradient(&y);
        let hd = Vector::<3>::from_fn(|a, _| 2.0 / self.0[a].powi(2));
        let g2 = g.norm_squared();
        let ghg: f64 = (0..3).map(|a| g[a] * g[a] * hd[a]).sum();
        (hd.sum() * g2 - ghg) / (g2 * g2.sqrt())
    }
}

/// Positions moved by up to `amplitude` per axis (uniform, a fixed-seed generator).
fn jittered(p: &[Vector<3>], amplitude: f64) -> Vec<Vector<3>> {
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    p.iter()
        .map(|x| x + Vector::<3>::from_fn(|_, _| amplitude * (2.0 * next() - 1.0)))
        .collect()
}

fn solver_params() -> ReconstructionParams {
    let mut p = ReconstructionParams::new(1.0);
    if let Placement::Normal {
        tangential_spacing, ..
    } = &mut p.placement
    {
        *tangential_spacing = meniscus::case::DEFAULT_TANGENTIAL_SPACING[1];
    }
    p
}

/// `(rms, max)` curvature error over band particles relative to the mean `|kappa|`.
fn error(shape: &Ellipsoid, jitter: f64) -> (f64, f64) {
    let ext = shape.0.iter().cloned().fold(0.0, f64::max) + 1.0;
    let p = lattice_particles::<3>(|x| shape.level(x) < 0.0, ext, 1.0);
    let p = if jitter > 0.0 {
        jittered(&p, jitter)
    } else {
        p
    };
    let rec = reconstruct(&p, &solver_params()).expect("reconstruction");
    let (mut s2, mut max, mut mean, mut n) = (0.0, 0.0f64, 0.0, 0usize);
    for i in (0..p.len()).filter(|&i| rec.in_band[i]) {
        let exact = shape.curvature_near(&rec.eval_points[i]);
        let e = rec.kappa[i] - exact;
        s2 += e * e;
        max = max.max(e.abs());
        mean += exact.abs();
        n += 1;
    }
    assert!(n > 0, "no band particles");
    let mean = mean / n as f64;
    ((s2 / n as f64).sqrt() / mean, max / mean)
}

fn report(name: &str, shape: &Ellipsoid, jitter: f64) -> (f64, f64) {
    let (rms, max) = error(shape, jitter);
    eprintln!(
        "{name}, jitter {jitter} dx: rms {:.2}%, max {:.2}% of mean |kappa|",
        100.0 * rms,
        100.0 * max
    );
    (rms, max)
}

#[test]
fn spheres_within_a_percent() {
    for jitter in [0.0, 0.1] {
        let (rms, _) = report("sphere R/dx 10", &Ellipsoid([10.0; 3]), jitter);
        assert!(rms < 0.01, "{rms}");
    }
}

#[test]
fn a_sphere_of_twenty_spacings_within_half_a_percent() {
    for jitter in [0.0, 0.1] {
        let (rms, _) = report("sphere R/dx 20", &Ellipsoid([20.0; 3]), jitter);
        assert!(rms < 0.005, "{rms}");
    }
}

#[test]
fn an_ellipsoid_within_three_percent() {
    for jitter in [0.0, 0.1] {
        let (rms, _) = report(
            "ellipsoid 2:1:1 (20, 10, 10)",
            &Ellipsoid([20.0, 10.0, 10.0]),
            jitter,
        );
        assert!(rms < 0.03, "{rms}");
    }
}
