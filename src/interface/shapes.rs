//! Lattice drops with known curvature, and the smoothing study on a non-convex drop (the paper's
//! Fig. 3).

use super::{Contour, InterfaceError, ReconstructionParams, reconstruct, rho_from_eta};
use crate::Vector;
use crate::walls::geometry::for_each_index;

/// Particles at `(i + 0.5) dx` (every axis) inside `inside`, searched over `[-extent, extent]^D`.
pub fn lattice_particles<const D: usize>(
    inside: impl Fn(&Vector<D>) -> bool,
    extent: f64,
    dx: f64,
) -> Vec<Vector<D>> {
    let n = (extent / dx).ceil() as i64 + 1;
    let side = (2 * n) as usize;
    let total = side.pow(D as u32);
    let mut out = Vec::new();
    for mut id in 0..total {
        let mut x = Vector::<D>::zeros();
        for a in 0..D {
            x[a] = ((id % side) as i64 - n) as f64 * dx + 0.5 * dx;
            id /= side;
        }
        if inside(&x) {
            out.push(x);
        }
    }
    out
}

/// A closed curve in 2D with a parameter `t` in `[0, 2 pi)`.
pub trait ClosedCurve: Sync {
    /// Point at parameter `t`.
    fn point(&self, t: f64) -> Vector<2>;
    /// Signed curvature at `t` (positive where convex).
    fn curvature(&self, t: f64) -> f64;
    /// Whether `x` is inside.
    fn inside(&self, x: &Vector<2>) -> bool;
    /// Largest distance of the curve from the origin (for the lattice extent).
    fn extent(&self) -> f64;

    /// Parameter and distance of the nearest point of the curve to `x` (dense sampling, then
    /// golden-section refinement).
    fn nearest(&self, x: &Vector<2>) -> (f64, f64) {
        let n = 2048;
        let dt = std::f64::consts::TAU / n as f64;
        let d2 = |t: f64| (self.point(t) - x).norm_squared();
        let mut best = (0.0, f64::INFINITY);
        for i in 0..n {
            let t = i as f64 * dt;
            let d = d2(t);
            if d < best.1 {
                best = (t, d);
            }
        }
        let (mut a, mut b) = (best.0 - dt, best.0 + dt);
        let g = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..60 {
            let c = b - g * (b - a);
            let d = a + g * (b - a);
            if d2(c) < d2(d) {
                b = d;
            } else {
                a = c;
            }
        }
        let t = 0.5 * (a + b);
        (t, d2(t).sqrt())
    }
}

/// `r(theta) = R (1 + amplitude cos(lobes theta))`: a circle for `amplitude = 0`, a three-lobed
/// non-convex drop for `lobes = 3, amplitude = 0.12` (concave necks when
/// `amplitude lobes^2 > 1 + amplitude`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PolarDrop {
    pub radius: f64,
    pub amplitude: f64,
    pub lobes: u32,
}

impl PolarDrop {
    /// The circle of radius `radius` (no lobes).
    pub fn circle(radius: f64) -> Self {
        Self {
            radius,
            amplitude: 0.0,
            lobes: 0,
        }
    }

    fn r(&self, t: f64) -> (f64, f64, f64) {
        let k = self.lobes as f64;
        let (s, c) = (k * t).sin_cos();
        let r = self.radius * (1.0 + self.amplitude * c);
        let r1 = -self.radius * self.amplitude * k * s;
        let r2 = -self.radius * self.amplitude * k * k * c;
        (r, r1, r2)
    }
}

impl ClosedCurve for PolarDrop {
    fn point(&self, t: f64) -> Vector<2> {
        let (r, _, _) = self.r(t);
        Vector::<2>::new(r * t.cos(), r * t.sin())
    }
    fn curvature(&self, t: f64) -> f64 {
        let (r, r1, r2) = self.r(t);
        (r * r + 2.0 * r1 * r1 - r * r2) / (r * r + r1 * r1).powf(1.5)
    }
    fn inside(&self, x: &Vector<2>) -> bool {
        x.norm() < self.r(x.y.atan2(x.x)).0
    }
    fn extent(&self) -> f64 {
        self.radius * (1.0 + self.amplitude.abs())
    }
}

/// Ellipse with semi-axes `a` (along x) and `b`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ellipse {
    pub a: f64,
    pub b: f64,
}

impl ClosedCurve for Ellipse {
    fn point(&self, t: f64) -> Vector<2> {
        Vector::<2>::new(self.a * t.cos(), self.b * t.sin())
    }
    fn curvature(&self, t: f64) -> f64 {
        let (s, c) = t.sin_cos();
        self.a * self.b / (self.a * self.a * s * s + self.b * self.b * c * c).powf(1.5)
    }
    fn inside(&self, x: &Vector<2>) -> bool {
        (x.x / self.a).powi(2) + (x.y / self.b).powi(2) < 1.0
    }
    fn extent(&self) -> f64 {
        self.a.max(self.b)
    }
}

/// The initial square of the paper's square droplet: `n x n` lattice particles of spacing `dx`
/// centred on the origin (the particle set's boundary is the square of side `n dx`).
pub fn square_particles(n: usize, dx: f64) -> Vec<Vector<2>> {
    let off = 0.5 * (n as f64 - 1.0);
    (0..n * n)
        .map(|id| Vector::<2>::new((id % n) as f64 - off, (id / n) as f64 - off) * dx)
        .collect()
}

/// Distance of `x` from the boundary of the square `[-half, half]^2`.
pub fn square_boundary_distance(x: &Vector<2>, half: f64) -> f64 {
    let (ax, ay) = (x.x.abs() - half, x.y.abs() - half);
    if ax <= 0.0 && ay <= 0.0 {
        -(ax.max(ay))
    } else {
        Vector::<2>::new(ax.max(0.0), ay.max(0.0)).norm()
    }
}

/// Lattice particles (spacing `dx`) inside `curve`.
pub fn curve_particles(curve: &(impl ClosedCurve + ?Sized), dx: f64) -> Vec<Vector<2>> {
    lattice_particles(|x| curve.inside(x), curve.extent() + dx, dx)
}

/// The three-lobed drop of the design notes, `r = R (1 + 0.12 cos 3 theta)`, on a lattice of
/// spacing `dx`; returns the particles and the curve.
pub fn lobed_drop(radius: f64, dx: f64) -> (Vec<Vector<2>>, PolarDrop) {
    let curve = PolarDrop {
        radius,
        amplitude: 0.12,
        lobes: 3,
    };
    (curve_particles(&curve, dx), curve)
}

/// Curvature error of band particles against the curve's curvature at the point of the curve
/// nearest to each evaluation site: `(rms, max)` of `kappa - kappa_exact`, absolute.
pub fn curvature_error(
    eval_points: &[Vector<2>],
    kappa: &[f64],
    in_band: &[bool],
    curve: &(impl ClosedCurve + ?Sized),
) -> (f64, f64) {
    use rayon::prelude::*;
    let errs: Vec<f64> = (0..kappa.len())
        .into_par_iter()
        .filter(|&i| in_band[i])
        .map(|i| kappa[i] - curve.curvature(curve.nearest(&eval_points[i]).0))
        .collect();
    let rms = (errs.iter().map(|e| e * e).sum::<f64>() / errs.len().max(1) as f64).sqrt();
    (rms, errs.iter().fold(0.0f64, |m, e| m.max(e.abs())))
}

/// Mean `|kappa|` of the curve over arc length.
pub fn mean_abs_curvature(curve: &(impl ClosedCurve + ?Sized)) -> f64 {
    let n = 4096;
    let dt = std::f64::consts::TAU / n as f64;
    let (mut num, mut len) = (0.0, 0.0);
    for i in 0..n {
        let t = (i as f64 + 0.5) * dt;
        let ds = (curve.point(t + 0.5 * dt) - curve.point(t - 0.5 * dt)).norm();
        num += curve.curvature(t).abs() * ds;
        len += ds;
    }
    num / len
}

/// Largest distance of the contour's vertices from the curve.
pub fn contour_max_distance(contour: &Contour, curve: &impl ClosedCurve) -> f64 {
    use rayon::prelude::*;
    contour
        .polylines
        .par_iter()
        .flat_map_iter(|p| p.points.iter().map(|x| curve.nearest(x).1))
        .reduce(|| 0.0, f64::max)
}

/// One row of [`lobed_drop_eta_study`].
#[derive(Clone, Debug)]
pub struct EtaStudyRow {
    pub label: &'static str,
    pub eta: f64,
    pub rho_scaled: f64,
    /// RMS of `kappa - kappa_exact` over band particles, relative to the mean `|kappa|` of the curve.
    pub kappa_rms_rel: f64,
    /// Largest distance of the `C_rbf = C_I` contour from the true curve, in units of `dx`.
    pub contour_max_distance: f64,
    /// The contour itself (grid spacing `dx / 4`), for plotting.
    pub contour: Contour,
}

/// The paper's Fig. 3 study on the three-lobed drop of radius `radius_over_dx` (in `dx = 1`):
/// interpolation (`eta = 0`), the default, and too smooth (`rho = 1e10`), each with `base`'s
/// other settings.
pub fn lobed_drop_eta_study(
    radius_over_dx: f64,
    base: &ReconstructionParams,
) -> Result<Vec<EtaStudyRow>, InterfaceError> {
    let dx = 1.0;
    let (particles, curve) = lobed_drop(radius_over_dx, dx);
    let mean_k = mean_abs_curvature(&curve);
    let too_smooth = 1e10 / (1.0 + 1e10);
    let mut rows = Vec::new();
    for (label, eta) in [
        ("interpolation", 0.0),
        ("trade-off (default)", base.eta),
        ("too smooth", too_smooth),
    ] {
        let params = ReconstructionParams {
            spacing: dx,
            h: base.h / base.spacing * dx,
            eta,
            ..*base
        };
        let rec = reconstruct(&particles, &params)?;
        let (rms, _) = curvature_error(&rec.eval_points, &rec.kappa, &rec.in_band, &curve);
        let contour = rec.contour(0.25 * dx);
        rows.push(EtaStudyRow {
            label,
            eta,
            rho_scaled: rho_from_eta(eta),
            kappa_rms_rel: rms / mean_k,
            contour_max_distance: contour_max_distance(&contour, &curve) / dx,
            contour,
        });
    }
    Ok(rows)
}

/// Total curvature `(r^2 + 2 r'^2 - r r'') / (r^2 + r'^2)^(3/2)` of a polar curve `r(t)`, by
/// central differences (the shapes' reference values, accurate to about 1e-7 relative).
fn polar_curvature(r: impl Fn(f64) -> f64, t: f64) -> f64 {
    let e = 1e-4;
    let (rm, r0, rp) = (r(t - e), r(t), r(t + e));
    let r1 = (rp - rm) / (2.0 * e);
    let r2 = (rp - 2.0 * r0 + rm) / (e * e);
    (r0 * r0 + 2.0 * r1 * r1 - r0 * r2) / (r0 * r0 + r1 * r1).powf(1.5)
}

/// Cassini oval `(x^2 + y^2)^2 - 2 a^2 (x^2 - y^2) = b^4 - a^4` with `b > a` (one loop), in
/// polar form `r^2 = a^2 cos 2t + sqrt(b^4 - a^4 sin^2 2t)`; its waist on the y axis is concave
/// when `b < a sqrt 2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cassini {
    pub a: f64,
    pub b: f64,
}

impl Cassini {
    fn r(&self, t: f64) -> f64 {
        let (a2, b4) = (self.a * self.a, self.b.powi(4));
        let s = (2.0 * t).sin();
        (a2 * (2.0 * t).cos() + (b4 - a2 * a2 * s * s).sqrt()).sqrt()
    }
}

impl ClosedCurve for Cassini {
    fn point(&self, t: f64) -> Vector<2> {
        Vector::<2>::new(t.cos(), t.sin()) * self.r(t)
    }
    fn curvature(&self, t: f64) -> f64 {
        polar_curvature(|s| self.r(s), t)
    }
    fn inside(&self, x: &Vector<2>) -> bool {
        x.norm() < self.r(x.y.atan2(x.x))
    }
    fn extent(&self) -> f64 {
        (self.a * self.a + self.b * self.b).sqrt()
    }
}

/// Superellipse `|x / a|^n + |y / b|^n = 1`: flat sides joined by rounded corners with a
/// continuous curvature (`n = 2` is the ellipse; `n = 4` a rounded rectangle). A rectangle with
/// circular-arc corners has a curvature jump that no smooth reconstruction can follow at the
/// particles beside it; this one has none.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Superellipse {
    pub a: f64,
    pub b: f64,
    pub n: f64,
}

impl Superellipse {
    fn r(&self, t: f64) -> f64 {
        let (s, c) = t.sin_cos();
        ((c / self.a).abs().powf(self.n) + (s / self.b).abs().powf(self.n)).powf(-1.0 / self.n)
    }
}

impl ClosedCurve for Superellipse {
    fn point(&self, t: f64) -> Vector<2> {
        Vector::<2>::new(t.cos(), t.sin()) * self.r(t)
    }
    fn curvature(&self, t: f64) -> f64 {
        polar_curvature(|s| self.r(s), t)
    }
    fn inside(&self, x: &Vector<2>) -> bool {
        (x.x / self.a).abs().powf(self.n) + (x.y / self.b).abs().powf(self.n) < 1.0
    }
    fn extent(&self) -> f64 {
        self.a.max(self.b) * 2f64.sqrt()
    }
}

/// Smallest radius of curvature of `curve` (dense sampling), for checking that a test shape is
/// resolved (at least 8 dx).
pub fn min_radius_of_curvature(curve: &dyn ClosedCurve) -> f64 {
    let n = 4096;
    (0..n)
        .map(|i| {
            1.0 / curve
                .curvature(i as f64 / n as f64 * std::f64::consts::TAU)
                .abs()
        })
        .fold(f64::INFINITY, f64::min)
}

/// One boundary of a region: a closed curve moved to `centre`, bounding liquid (a drop) or a
/// hole in it (a bubble, the inside of an annulus; its curvature is negative).
pub struct Boundary {
    pub curve: Box<dyn ClosedCurve>,
    pub centre: Vector<2>,
    pub hole: bool,
}

impl Boundary {
    /// A drop bounded by `curve` at `centre`.
    pub fn drop(curve: impl ClosedCurve + 'static, centre: Vector<2>) -> Self {
        Self {
            curve: Box::new(curve),
            centre,
            hole: false,
        }
    }
    /// A hole bounded by `curve` at `centre`.
    pub fn hole(curve: impl ClosedCurve + 'static, centre: Vector<2>) -> Self {
        Self {
            curve: Box::new(curve),
            centre,
            hole: true,
        }
    }
    /// Signed curvature (outward normal of the liquid) at the nearest point, and the distance.
    pub fn curvature_near(&self, x: &Vector<2>) -> (f64, f64) {
        let (t, d) = self.curve.nearest(&(x - self.centre));
        let k = self.curve.curvature(t);
        (if self.hole { -k } else { k }, d)
    }
}

/// Lattice particles (spacing `dx`) inside any drop of `parts` and outside every hole.
pub fn region_particles(parts: &[Boundary], dx: f64) -> Vec<Vector<2>> {
    let extent = parts
        .iter()
        .map(|b| b.centre.abs().max() + b.curve.extent())
        .fold(0.0, f64::max)
        + dx;
    lattice_particles(
        |x| {
            parts
                .iter()
                .any(|b| !b.hole && b.curve.inside(&(x - b.centre)))
                && !parts
                    .iter()
                    .any(|b| b.hole && b.curve.inside(&(x - b.centre)))
        },
        extent,
        dx,
    )
}

/// Curvature error of each boundary of `parts`: band particles go to the boundary nearest their
/// evaluation site; `(rms, max, count)` of `kappa - kappa_exact` relative to that boundary's
/// mean `|kappa|`.
pub fn region_errors(
    eval_points: &[Vector<2>],
    kappa: &[f64],
    in_band: &[bool],
    parts: &[Boundary],
) -> Vec<(f64, f64, usize)> {
    use rayon::prelude::*;
    let nearest: Vec<(usize, f64)> = (0..kappa.len())
        .into_par_iter()
        .filter(|&i| in_band[i])
        .map(|i| {
            let (mut best, mut out) = (f64::INFINITY, (0, 0.0));
            for (b, part) in parts.iter().enumerate() {
                let (k, d) = part.curvature_near(&eval_points[i]);
                if d < best {
                    best = d;
                    out = (b, kappa[i] - k);
                }
            }
            out
        })
        .collect();
    parts
        .iter()
        .enumerate()
        .map(|(b, part)| {
            let mean = mean_abs_curvature(part.curve.as_ref());
            let e: Vec<f64> = nearest
                .iter()
                .filter(|(k, _)| *k == b)
                .map(|(_, e)| e / mean)
                .collect();
            let rms = (e.iter().map(|v| v * v).sum::<f64>() / e.len().max(1) as f64).sqrt();
            (rms, e.iter().fold(0.0f64, |m, v| m.max(v.abs())), e.len())
        })
        .collect()
}

/// The test shapes of the curvature studies (every smallest radius of curvature at least 8 dx, in
/// `dx = 1`): lobed drops `r = R (1 + eps cos m t)` for m = 3 to 6 and R/dx 25 to 60, two Cassini
/// ovals with a concave waist, a rounded square and rectangle (superellipses of exponent 4) and a
/// 3:1 ellipse.
pub fn test_shapes() -> Vec<(String, Box<dyn ClosedCurve>)> {
    let lobed = |radius: f64, amplitude: f64, lobes: u32| -> Box<dyn ClosedCurve> {
        Box::new(PolarDrop {
            radius,
            amplitude,
            lobes,
        })
    };
    let superellipse =
        |a: f64, b: f64| -> Box<dyn ClosedCurve> { Box::new(Superellipse { a, b, n: 4.0 }) };
    vec![
        ("lobed m 3, R/dx 25".into(), lobed(25.0, 0.12, 3)),
        ("lobed m 4, R/dx 30".into(), lobed(30.0, 0.08, 4)),
        ("lobed m 5, R/dx 40".into(), lobed(40.0, 0.04, 5)),
        ("lobed m 6, R/dx 50".into(), lobed(50.0, 0.03, 6)),
        ("lobed m 3, R/dx 60".into(), lobed(60.0, 0.12, 3)),
        (
            "Cassini 20 / 24".into(),
            Box::new(Cassini { a: 20.0, b: 24.0 }),
        ),
        (
            "Cassini 30 / 32".into(),
            Box::new(Cassini { a: 30.0, b: 32.0 }),
        ),
        ("rounded square 25, n 4".into(), superellipse(25.0, 25.0)),
        (
            "rounded rectangle 40 x 25, n 4".into(),
            superellipse(40.0, 25.0),
        ),
        ("ellipse 3:1".into(), Box::new(Ellipse { a: 72.0, b: 24.0 })),
    ]
}

/// Arc length of `curve` from `t = 0` to each of `ts` (trapezoidal on 4096 chords) and the
/// curve's length.
pub fn arc_lengths(curve: &(impl ClosedCurve + ?Sized), ts: &[f64]) -> (Vec<f64>, f64) {
    let n = 4096;
    let dt = std::f64::consts::TAU / n as f64;
    let mut cumulative = vec![0.0; n + 1];
    for i in 0..n {
        let ds = (curve.point((i + 1) as f64 * dt) - curve.point(i as f64 * dt)).norm();
        cumulative[i + 1] = cumulative[i] + ds;
    }
    let at = |t: f64| {
        let t = t.rem_euclid(std::f64::consts::TAU) / dt;
        let i = (t.floor() as usize).min(n - 1);
        cumulative[i] + (t - i as f64) * (cumulative[i + 1] - cumulative[i])
    };
    (ts.iter().map(|&t| at(t)).collect(), cumulative[n])
}

/// A disordered filling at the lattice's density: Poisson-disc points (Bridson's algorithm,
/// minimum distance `0.8 dx`, deterministic for a `seed`) over `[-extent, extent]^D`, rescaled so
/// that their number density is exactly `1 / dx^D` over the box, kept where `inside`.
pub fn poisson_disc_particles<const D: usize>(
    inside: impl Fn(&Vector<D>) -> bool,
    extent: f64,
    dx: f64,
    seed: u64,
) -> Vec<Vector<D>> {
    let r = 0.8 * dx;
    let side = 2.0 * extent;
    // A cell's diagonal is `r`, so that a cell holds at most one point; then the points within
    // `r` of one lie within two cells of its own.
    let cell = r / (D as f64).sqrt();
    let n = (side / cell).ceil() as usize + 1;
    let mut grid: Vec<Option<usize>> = vec![None; n.pow(D as u32)];
    let mut state = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15).wrapping_add(1);
    let mut uniform = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let index = |p: &Vector<D>| -> [i64; D] {
        std::array::from_fn(|a| ((p[a] / cell) as usize).min(n - 1) as i64)
    };
    let linear = |c: &[i64]| c.iter().rev().fold(0, |acc, &k| acc * n + k as usize);
    let mut points: Vec<Vector<D>> = vec![Vector::<D>::repeat(0.5 * side)];
    grid[linear(&index(&points[0]))] = Some(0);
    let mut active = vec![0usize];
    while let Some(&k) = active.last() {
        let centre = points[k];
        let mut placed = false;
        for _ in 0..30 {
            // A direction uniform on the circle or the sphere, then a distance in [r, 2 r).
            let dir = if D == 2 {
                let a = std::f64::consts::TAU * uniform();
                Vector::<D>::from_fn(|i, _| if i == 0 { a.cos() } else { a.sin() })
            } else {
                let phi = std::f64::consts::TAU * uniform();
                let z: f64 = 2.0 * uniform() - 1.0;
                let s = (1.0 - z * z).sqrt();
                Vector::<D>::from_fn(|i, _| [s * phi.cos(), s * phi.sin(), z][i])
            };
            let d = r * (1.0 + uniform());
            let p = centre + dir * d;
            if (0..D).any(|a| p[a] < 0.0 || p[a] >= side) {
                continue;
            }
            let c = index(&p);
            let lo: [i64; D] = std::array::from_fn(|a| (c[a] - 2).max(0));
            let hi: [i64; D] = std::array::from_fn(|a| (c[a] + 2).min(n as i64 - 1));
            let mut free = true;
            for_each_index(&lo, &hi, |q| {
                if free
                    && let Some(j) = grid[linear(q)]
                    && (points[j] - p).norm() < r
                {
                    free = false;
                }
            });
            if free {
                grid[linear(&c)] = Some(points.len());
                active.push(points.len());
                points.push(p);
                placed = true;
                break;
            }
        }
        if !placed {
            active.pop();
        }
    }
    // In the order of the 2D products, so that 2D fillings stay the same to the bit.
    let (mut count, mut volume) = (points.len() as f64, side);
    for _ in 0..D {
        count *= dx;
    }
    for _ in 1..D {
        volume *= side;
    }
    let scale = if D == 2 {
        (count / volume).sqrt()
    } else {
        (count / volume).powf(1.0 / D as f64)
    };
    points
        .into_iter()
        .map(|p| (p - Vector::<D>::repeat(0.5 * side)) * scale)
        .filter(|p| inside(p))
        .collect()
}
