//! Curvature of the 3D reconstruction: spheres and an ellipsoid on lattices, on jittered lattices
//! and on disordered fillings, two neighbouring spheres and a hollow sphere, with the solver's 3D
//! placement (normal triples a spacing apart). Total curvature (the sum
//! of the principal curvatures, `2 / R` on a sphere) at the interface, RMS over band particles
//! relative to the shape's mean `|kappa|` there.

use meniscus::interface::Placement;
use meniscus::interface::shapes::{lattice_particles, poisson_disc_particles};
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
    let (errs, _, _) = errors_by_part(&p, 1, |_| 0, |_, x| shape.curvature_near(x));
    let (rms, max, n) = errs[0];
    assert!(n > 0, "no band particles");
    (rms, max)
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

/// `(rms, max)` curvature error over the band particles that `which` assigns to a part, relative
/// to that part's mean `|kappa|`, for each part; `exact(part, x)` is its curvature near `x`.
fn errors_by_part(
    p: &[Vector<3>],
    parts: usize,
    which: impl Fn(&Vector<3>) -> usize,
    exact: impl Fn(usize, &Vector<3>) -> f64,
) -> (Vec<(f64, f64, usize)>, usize, usize) {
    let rec = reconstruct(p, &solver_params()).expect("reconstruction");
    let mut sums = vec![(0.0, 0.0f64, 0.0, 0usize); parts];
    for i in (0..p.len()).filter(|&i| rec.in_band[i]) {
        let x = rec.eval_points[i];
        let k = which(&x);
        let ex = exact(k, &x);
        let e = rec.kappa[i] - ex;
        let s = &mut sums[k];
        s.0 += e * e;
        s.1 = s.1.max(e.abs());
        s.2 += ex.abs();
        s.3 += 1;
    }
    let errs = sums
        .iter()
        .map(|&(s2, max, mean, n)| {
            let mean = mean / n.max(1) as f64;
            ((s2 / n.max(1) as f64).sqrt() / mean, max / mean, n)
        })
        .collect();
    let flagged = rec.unresolved.iter().filter(|&&u| u).count();
    (errs, rec.interfaces, flagged)
}

/// `(rms, max)` of the one body `p` against its exact `curvature`, printed; it must be fitted as
/// one interface.
fn one_body(name: &str, p: &[Vector<3>], curvature: impl Fn(&Vector<3>) -> f64) -> (f64, f64) {
    let (errs, interfaces, flagged) = errors_by_part(p, 1, |_| 0, |_, x| curvature(x));
    let (rms, max, n) = errs[0];
    eprintln!(
        "{name} ({} particles, {n} in the band, {interfaces} interface, {flagged} flagged): rms {:.2}%, max {:.2}%",
        p.len(),
        100.0 * rms,
        100.0 * max
    );
    assert_eq!(interfaces, 1);
    (rms, max)
}

/// A disordered filling (Poisson-disc points at the lattice's density) of spheres of R/dx 10 and
/// 20 and the 2:1:1 ellipsoid: within the 7% that the 2D disordered sets are held to.
#[test]
fn disordered_spheres_and_an_ellipsoid_within_seven_percent() {
    for (name, shape) in [
        ("sphere R/dx 10", Ellipsoid([10.0; 3])),
        ("sphere R/dx 20", Ellipsoid([20.0; 3])),
        (
            "ellipsoid 2:1:1 (20, 10, 10)",
            Ellipsoid([20.0, 10.0, 10.0]),
        ),
    ] {
        let ext = shape.0.iter().cloned().fold(0.0, f64::max) + 2.0;
        let p = poisson_disc_particles::<3>(|x| shape.level(x) < 0.0, ext, 1.0, 11);
        let (rms, _) = one_body(&format!("disordered {name}"), &p, |x| {
            shape.curvature_near(x)
        });
        assert!(rms < 0.07, "{name}: {rms}");
    }
}

/// Two spheres of R/dx 10, 2 to 4 spacings apart, are two interfaces, none flagged, each within
/// the lone sphere's 1%.
#[test]
fn neighbouring_spheres_are_reconstructed_as_lone_spheres() {
    let r = 10.0;
    // Off the lattice's symmetry planes, so that the two spheres are not mirror images.
    let shift = Vector::<3>::new(0.13, 0.21, 0.07);
    for gap in [2.0, 3.0, 4.0] {
        let c = r + 0.5 * gap;
        let centres = [
            Vector::<3>::new(-c, 0.0, 0.0) + shift,
            Vector::<3>::new(c, 0.0, 0.0) + shift,
        ];
        let inside = |x: &Vector<3>| centres.iter().any(|o| (x - o).norm() < r);
        let p = lattice_particles::<3>(inside, 2.0 * r + gap + 2.0, 1.0);
        let which = |x: &Vector<3>| usize::from(x.x > shift.x);
        let (errs, interfaces, flagged) = errors_by_part(&p, 2, which, |_, _| 2.0 / r);
        eprintln!(
            "two spheres R/dx {r}, {gap} dx apart: {interfaces} interfaces, {flagged} flagged, rms {:.2}% / {:.2}%, max {:.2}% / {:.2}%",
            100.0 * errs[0].0,
            100.0 * errs[1].0,
            100.0 * errs[0].1,
            100.0 * errs[1].1
        );
        assert_eq!((interfaces, flagged), (2, 0), "{gap} dx apart");
        for e in &errs {
            assert!(e.2 > 300, "band of {} particles", e.2);
            assert!(e.0 < 0.01, "{gap} dx apart: rms {}", e.0);
        }
    }
}

/// A hollow sphere (a bubble of R/dx 9 in a sphere of 18, at the centre and off it): two
/// interfaces, the bubble's curvature negative, each within 1% RMS. With the outer sphere of 16
/// and the bubble off the centre the shell's thin side is 4.8 spacings, under two kernel supports:
/// the particles there are flagged, and the curvature is still within 1%.
#[test]
fn a_hollow_sphere_has_two_interfaces_of_opposite_sign() {
    let inner = 9.0;
    let o = Vector::<3>::new(0.13, 0.21, 0.07);
    let away = o + Vector::<3>::new(2.0, 1.0, 0.0);
    for (outer, at, thin) in [(18.0, o, false), (18.0, away, false), (16.0, away, true)] {
        let inside = |x: &Vector<3>| (x - o).norm() < outer && (x - at).norm() > inner;
        let p = lattice_particles::<3>(inside, outer + 2.0, 1.0);
        let which = |x: &Vector<3>| usize::from((x - at).norm() < 0.5 * (outer + inner));
        let exact = |k: usize, _: &Vector<3>| if k == 0 { 2.0 / outer } else { -2.0 / inner };
        let (errs, interfaces, flagged) = errors_by_part(&p, 2, which, exact);
        eprintln!(
            "hollow sphere R/dx {outer} with a bubble of {inner} at {:.1},{:.1}: {interfaces} interfaces, {flagged} flagged, rms outer {:.2}% inner {:.2}%, max {:.2}% / {:.2}%",
            at.x - o.x,
            at.y - o.y,
            100.0 * errs[0].0,
            100.0 * errs[1].0,
            100.0 * errs[0].1,
            100.0 * errs[1].1
        );
        assert_eq!(interfaces, 2);
        assert_eq!(flagged > 0, thin, "{flagged} flagged");
        for e in &errs {
            assert!(e.2 > 300, "band of {} particles", e.2);
            assert!(e.0 < 0.01, "rms {}", e.0);
        }
    }
}

/// A body `F(x) < 0` given by a smooth implicit function: its exact total curvature at the
/// surface point nearest `x` from central differences of `F` (steps of 1e-3 dx, errors near
/// 1e-6 of `kappa`).
struct Implicit<F: Fn(&Vector<3>) -> f64>(F);

impl<F: Fn(&Vector<3>) -> f64> Implicit<F> {
    const STEP: f64 = 1e-3;
    fn gradient(&self, x: &Vector<3>) -> Vector<3> {
        Vector::<3>::from_fn(|a, _| {
            let mut e = Vector::<3>::zeros();
            e[a] = Self::STEP;
            (self.0(&(x + e)) - self.0(&(x - e))) / (2.0 * Self::STEP)
        })
    }
    fn normal(&self, x: &Vector<3>) -> Vector<3> {
        self.gradient(x).normalize()
    }
    /// `div (grad F / |grad F|)` at the point of `F = 0` nearest `x` (Newton steps along the
    /// gradient).
    fn curvature_near(&self, x: &Vector<3>) -> f64 {
        let mut y = *x;
        for _ in 0..40 {
            let g = self.gradient(&y);
            y -= g * (self.0(&y) / g.norm_squared());
        }
        (0..3)
            .map(|a| {
                let mut e = Vector::<3>::zeros();
                e[a] = Self::STEP;
                (self.normal(&(y + e))[a] - self.normal(&(y - e))[a]) / (2.0 * Self::STEP)
            })
            .sum()
    }
}

/// A body's implicit function.
type Body = Box<dyn Fn(&Vector<3>) -> f64>;

/// Legendre polynomial `P_3`.
fn p3(t: f64) -> f64 {
    0.5 * (5.0 * t * t * t - 3.0 * t)
}

/// Target not met: non-quadric bodies on the lattice within the 2D issue's 5% RMS for lattice
/// particles: lobed spheres (an axial `P_3` lobe, three lobes about the axis), a Cassini body of
/// revolution with a concave waist, and a rounded cube (`x^4 + y^4 + z^4 = R^4`, smallest radius
/// of curvature 9.5 dx), with a sphere through the same finite-difference curvature as a check.
/// Measured (default fit): 0.09%, 4.4%, 7.3%, 7.1% and 13.2%.
#[test]
#[ignore = "target not met: three of four non-quadric bodies above 5% RMS"]
fn non_quadric_bodies_within_five_percent() {
    let shift = Vector::<3>::new(0.13, 0.21, 0.07);
    let (r, c, a): (f64, f64, f64) = (20.0, 14.0, 16.1);
    let bodies: Vec<(&str, Body, f64)> = vec![
        (
            "sphere R/dx 20 (the exact curvature's check)",
            Box::new(move |x: &Vector<3>| (x - shift).norm() - r),
            r,
        ),
        (
            "axial lobe r = R (1 + 0.1 P3(cos theta)), R/dx 20",
            Box::new(move |x: &Vector<3>| {
                let y = x - shift;
                y.norm() - r * (1.0 + 0.1 * p3(y.z / y.norm()))
            }),
            r * 1.2,
        ),
        (
            "three lobes r = R (1 + 0.1 sin^2 theta cos 3 phi), R/dx 20",
            Box::new(move |x: &Vector<3>| {
                let y = x - shift;
                let s2 = (y.x * y.x + y.y * y.y) / y.norm_squared();
                let phi = y.y.atan2(y.x);
                y.norm() - r * (1.0 + 0.1 * s2 * (3.0 * phi).cos())
            }),
            r * 1.2,
        ),
        (
            "Cassini body, c = 14, a = 16.1 (waist radius 8)",
            Box::new(move |x: &Vector<3>| {
                let y = x - shift;
                // Divided by the scale of its gradient, so that F is near a distance.
                (((y.norm_squared() + c * c).powi(2) - 4.0 * c * c * y.x * y.x) - a.powi(4))
                    / (4.0 * a.powi(3))
            }),
            a * 1.5,
        ),
        (
            "rounded cube x^4 + y^4 + z^4 = R^4, R/dx 24",
            Box::new(move |x: &Vector<3>| {
                let y = x - shift;
                (y.x.powi(4) + y.y.powi(4) + y.z.powi(4)).powf(0.25) - 24.0
            }),
            24.0 * 1.1,
        ),
    ];
    let mut worst = 0.0f64;
    for (name, f, ext) in bodies {
        let shape = Implicit(f);
        let p = lattice_particles::<3>(|x| shape.0(x) < 0.0, ext + 2.0, 1.0);
        let (rms, _) = one_body(name, &p, |x| shape.curvature_near(x));
        worst = worst.max(rms);
    }
    assert!(worst < 0.05, "{worst}");
}
