//! The global conic of a closed 2D interface moved along its gradient by a Fourier series of its
//! residual.
//!
//! A conic follows a circle or an ellipse exactly, and there it averages the lattice staircase
//! better than any finer fit; but a drop in mode 3 or 4, a lobed drop, is not a conic. On patches
//! of it the conics of the adaptive hierarchy ([`super::adaptive`]) take the lobes' short cut, and
//! where the lobes are smaller than the hierarchy's tolerance the global conic is accepted and
//! the lobes are lost (a 3% mode 3 at R/dx = 10 is 0.3 dx). Here the interface is the global
//! conic `S` moved by a distance `delta(t)`, a Fourier series in the conic's own angle `t`:
//!
//! `S'(x) = S(x) - |grad S(x)| delta(t(x))`,
//!
//! with `delta` the least-squares series of the interface points' distances from the conic to
//! mode `M`, each mode `m` shrunk by the factor `1 - 2 v / A_m^2 - (tau / A_m)^8` (zero if that
//! is negative), where `A_m` is its amplitude and:
//!
//! - `v` is the variance that the scatter of the points gives one coefficient,
//!   `2 sigma^2 ell / P` for a residual RMS `sigma` correlated over [`CORRELATION_LENGTH`] along
//!   a perimeter `P` (positive-part James-Stein);
//! - `tau` is the amplitude of the harmonics that the lattice staircase itself puts in the
//!   contour of a circle ([`LATTICE_HARMONICS`]); the eighth power keeps a mode of twice that
//!   amplitude to 0.4% (a fourth power: 6%), so that an oscillating drop keeps its restoring
//!   force until its amplitude nears `tau`.
//!
//! The highest mode `M` is set by the staircase's facets, `2 sqrt(2 R_c dx)` long where the
//! conic's radius of curvature `R_c` is largest: a mode shorter than [`FACET_WAVELENGTHS`]
//! facets would follow them. `docs/validation/reconstruction.md` has the measurements.

use super::rbf::{CubicRbf, FieldEval};
use crate::Vector;
use nalgebra::{DMatrix, DVector, Matrix2, SMatrix, Vector2};

/// Shortest wavelength of a mode of the series, in facets of the lattice staircase. The contour
/// of a lattice circle centred on a lattice point has its staircase in modes whose wavelength is
/// 0.6-1.8 facets, with amplitudes of 0.02-0.12 dx (R/dx 10 to 80), and above 2 facets 0.05 dx or
/// less; off the lattice's symmetry the staircase spreads over every mode
/// ([`LATTICE_HARMONICS`]).
pub const FACET_WAVELENGTHS: f64 = 1.5;

/// Length (units of `dx`) over which the scatter of the interface points is correlated.
pub const CORRELATION_LENGTH: f64 = 2.0;

/// Amplitude (units of `dx`) below which a mode is taken for the lattice staircase. Among the
/// modes the series may use, the contours of lattice circles of R/dx 8 to 40 placed off the
/// lattice's symmetry hold harmonics of up to about 0.13 dx: at 0.08 dx such circles get up to
/// 8.5% RMS curvature error, at 0.12 dx 2:1 ellipses up to 3.0% (1.7% as conics), at 0.14 dx
/// neither is worse than its conic. Modes 3 and 4 of a 3% drop at R/dx 10 (0.3 dx) lose
/// restoring force to it: half periods +9.5% / +13.6% at 0.14 dx, +4.7% / +8.5% with none.
pub const LATTICE_HARMONICS: f64 = 0.14;

/// Most modes of the series.
pub const MAX_MODES: usize = 32;

/// A conic moved along its gradient by a Fourier series in its angle (module docs).
#[derive(Clone, Debug)]
pub struct SpectralFit<const D: usize> {
    conic: CubicRbf<D>,
    centre: Vector<D>,
    /// `u = map (x - centre)` takes the conic's level sets to circles; `t` is the angle of `u`.
    map: Matrix2<f64>,
    /// `(a_m, b_m)` of `a_m cos(m t) + b_m sin(m t)`, `m = 0..=M`, in the input's length units.
    coeffs: Vec<(f64, f64)>,
}

/// The least-squares Fourier series of `d(t)` to mode `m_max`, `[a_0, a_1, b_1, a_2, ...]`, and
/// the variance of its residual.
fn series(t: &[f64], d: &[f64], m_max: usize) -> Option<(DVector<f64>, f64)> {
    let n = t.len();
    let p = 2 * m_max + 1;
    let a = DMatrix::from_fn(n, p, |r, c| {
        let m = c.div_ceil(2) as f64;
        match c {
            0 => 1.0,
            _ if c % 2 == 1 => (m * t[r]).cos(),
            _ => (m * t[r]).sin(),
        }
    });
    let y = DVector::from_column_slice(d);
    let sol = (a.transpose() * &a)
        .cholesky()?
        .solve(&(a.transpose() * &y));
    let residual = &y - &a * &sol;
    Some((
        sol,
        residual.norm_squared() / n.saturating_sub(p).max(1) as f64,
    ))
}

impl<const D: usize> SpectralFit<D> {
    /// The centre of the conic's ellipse `S = level`, the map to circles and the semi-axes;
    /// `None` in 3D or when that level set is not an ellipse.
    fn frame(
        conic: &CubicRbf<D>,
        level: f64,
        near: &Vector<D>,
    ) -> Option<(Vector<D>, Matrix2<f64>, [f64; 2])> {
        if D != 2 {
            return None;
        }
        let e = conic.eval(near);
        let h = Matrix2::new(
            e.hessian[(0, 0)],
            e.hessian[(0, 1)],
            e.hessian[(1, 0)],
            e.hessian[(1, 1)],
        );
        let shift = h.try_inverse()? * -Vector2::new(e.gradient[0], e.gradient[1]);
        let mut centre = *near;
        centre[0] += shift[0];
        centre[1] += shift[1];
        let eig = h.symmetric_eigen();
        let (l0, l1) = (eig.eigenvalues[0], eig.eigenvalues[1]);
        // S = S(c) + (x - c)^T H (x - c) / 2 reaches the level on an ellipse when both
        // eigenvalues of H have the sign of level - S(c).
        let need = level - conic.value(&centre);
        if !(l0 * need > 0.0 && l1 * need > 0.0) {
            return None;
        }
        let (s0, s1) = (l0.abs().sqrt(), l1.abs().sqrt());
        let (e0, e1) = (eig.eigenvectors.column(0), eig.eigenvectors.column(1));
        let map = Matrix2::new(s0 * e0[0], s0 * e0[1], s1 * e1[0], s1 * e1[1]);
        let r = (2.0 * need.abs()).sqrt();
        Some((centre, map, [r / s0, r / s1]))
    }

    fn u(&self, x: &Vector<D>) -> Vector2<f64> {
        self.map * Vector2::new(x[0] - self.centre[0], x[1] - self.centre[1])
    }

    /// `delta(t)` and its first two derivatives. `cos(m t)` and `sin(m t)` by the angle-addition
    /// recurrence from one `sin_cos`: the series is evaluated at every Newton step of every band
    /// particle.
    fn delta(&self, t: f64) -> (f64, f64, f64) {
        let (s1, c1) = t.sin_cos();
        let (mut s, mut c) = (0.0, 1.0);
        let (mut d, mut d1, mut d2) = (0.0, 0.0, 0.0);
        for (m, &(a, b)) in self.coeffs.iter().enumerate() {
            let mf = m as f64;
            d += a * c + b * s;
            d1 += mf * (b * c - a * s);
            d2 -= mf * mf * (a * c + b * s);
            (s, c) = (s * c1 + c * s1, c * c1 - s * s1);
        }
        (d, d1, d2)
    }

    /// `S'(x)`.
    pub fn value(&self, x: &Vector<D>) -> f64 {
        let e = self.conic.eval(x);
        let u = self.u(x);
        e.value - e.gradient.norm() * self.delta(u[1].atan2(u[0])).0
    }

    /// `S'`, its gradient and Hessian at `x`. `S` is quadratic, so `grad S` is linear and
    /// `|grad S|` has the derivatives used below.
    pub fn eval(&self, x: &Vector<D>) -> FieldEval<D> {
        let e = self.conic.eval(x);
        let g = e.gradient;
        let gn = g.norm();
        let u = self.u(x);
        let rho2 = u.norm_squared();
        if gn == 0.0 || rho2 == 0.0 {
            return e;
        }
        let (d, d1, d2) = self.delta(u[1].atan2(u[0]));
        let h = e.hessian;
        let hg = h * g;
        let grad_gn = hg / gn;
        let hess_gn = (h * h - hg * hg.transpose() / (gn * gn)) / gn;
        // t = atan2(u1, u0) with u = J (x - c): its derivatives in u, mapped back by J.
        let j = SMatrix::<f64, 2, D>::from_fn(|r, c| if c < 2 { self.map[(r, c)] } else { 0.0 });
        let dphi = Vector2::new(-u[1], u[0]) / rho2;
        let r4 = rho2 * rho2;
        let off = (u[1] * u[1] - u[0] * u[0]) / r4;
        let diag = 2.0 * u[0] * u[1] / r4;
        let hphi = Matrix2::new(diag, off, off, -diag);
        let grad_t: Vector<D> = j.transpose() * dphi;
        let hess_t: SMatrix<f64, D, D> = j.transpose() * hphi * j;
        let grad_w = grad_gn * d + grad_t * (gn * d1);
        let hess_w = hess_gn * d
            + (grad_gn * grad_t.transpose() + grad_t * grad_gn.transpose()) * d1
            + (grad_t * grad_t.transpose() * d2 + hess_t * d1) * gn;
        FieldEval {
            value: e.value - gn * d,
            gradient: g - grad_w,
            hessian: h - hess_w,
        }
    }

    /// The series for `conic` from the interface points `on` (data points on `level`); lengths
    /// in units of `scale` (`dx`). `floor` (units of `dx`) raises the lattice's harmonic
    /// amplitude [`LATTICE_HARMONICS`]. `None` in 3D, where the conic is not a closed ellipse,
    /// where the facets leave no mode above 2, or where the points are too few.
    pub fn fit(
        conic: &CubicRbf<D>,
        on: &[Vector<D>],
        level: f64,
        scale: f64,
        floor: f64,
    ) -> Option<Self> {
        if on.is_empty() {
            return None;
        }
        let mean = on.iter().sum::<Vector<D>>() / on.len() as f64;
        let (centre, map, axes) = Self::frame(conic, level, &mean)?;
        let mut fit = Self {
            conic: conic.clone(),
            centre,
            map,
            coeffs: Vec::new(),
        };
        let mut t = Vec::with_capacity(on.len());
        let mut d = Vec::with_capacity(on.len());
        for x in on {
            let e = conic.eval(x);
            let gn = e.gradient.norm();
            if !(gn > 0.0 && gn.is_finite()) {
                return None;
            }
            let u = fit.u(x);
            t.push(u[1].atan2(u[0]));
            d.push((e.value - level) / gn);
        }
        let mean_r = on
            .iter()
            .map(|x| ((x[0] - centre[0]).powi(2) + (x[1] - centre[1]).powi(2)).sqrt())
            .sum::<f64>()
            / on.len() as f64
            / scale;
        let perimeter = std::f64::consts::TAU * mean_r;
        let (a_max, a_min) = (axes[0].max(axes[1]), axes[0].min(axes[1]));
        let flattest = (a_max * a_max / a_min / scale).max(mean_r);
        let facet = 2.0 * (2.0 * flattest).sqrt();
        let m_max = ((perimeter / (FACET_WAVELENGTHS * facet)).floor() as usize)
            .min(MAX_MODES)
            .min(on.len() / 6);
        if m_max < 3 {
            return None;
        }
        let (sol, sigma2) = series(&t, &d, m_max)?;
        let v = 2.0 * sigma2 * CORRELATION_LENGTH / perimeter;
        let tau2 = (LATTICE_HARMONICS.max(floor) * scale).powi(2);
        fit.coeffs = std::iter::once((sol[0], 0.0))
            .chain((1..=m_max).map(|m| {
                let (a, b) = (sol[2 * m - 1], sol[2 * m]);
                let a2 = a * a + b * b;
                let f = if a2 > 0.0 {
                    (1.0 - 2.0 * v / a2 - (tau2 / a2).powi(4)).max(0.0)
                } else {
                    0.0
                };
                (f * a, f * b)
            }))
            .collect();
        Some(fit)
    }

    /// Amplitude of mode `m` of the series (units of the input), 0 beyond its last mode.
    pub fn amplitude(&self, m: usize) -> f64 {
        self.coeffs.get(m).map_or(0.0, |&(a, b)| a.hypot(b))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interface::curvature::normal_and_curvature;
    use crate::interface::shapes::{ClosedCurve, PolarDrop};

    /// Normal triples on a curve (dx = 1): each point and two more at +-0.5 along the normal,
    /// valued `C_I -+ 0.5 g0`, as the data points of [`super::super::data_points`] are.
    fn triples(curve: &PolarDrop, n: usize) -> (Vec<Vector<2>>, Vec<f64>, Vec<Vector<2>>) {
        let (mut pts, mut vals, mut on) = (Vec::new(), Vec::new(), Vec::new());
        for i in 0..n {
            let t = std::f64::consts::TAU * i as f64 / n as f64;
            let x = curve.point(t);
            let tan = curve.point(t + 1e-6) - curve.point(t - 1e-6);
            let nrm = Vector::<2>::new(tan[1], -tan[0]).normalize();
            for (s, v) in [(0.0, 0.5), (0.5, 0.5 - 0.5 * 0.3), (-0.5, 0.5 + 0.5 * 0.3)] {
                pts.push(x + nrm * s);
                vals.push(v);
            }
            on.push(x);
        }
        (pts, vals, on)
    }

    fn fitted(curve: &PolarDrop) -> (SpectralFit<2>, Vec<Vector<2>>) {
        let (pts, vals, on) = triples(curve, 400);
        let origin = pts.iter().sum::<Vector<2>>() / pts.len() as f64;
        let conic = CubicRbf::fit_polynomial(&pts, &vals, origin, 1.0, 2).unwrap();
        let fit = SpectralFit::fit(&conic, &on, 0.5, 1.0, 0.0).expect("a closed conic");
        (fit, on)
    }

    /// The gradient and Hessian are those of the value (central differences).
    #[test]
    fn derivatives_match_the_value() {
        let curve = PolarDrop {
            radius: 20.0,
            amplitude: 0.05,
            lobes: 3,
        };
        let (fit, on) = fitted(&curve);
        let h = 1e-4;
        for x in on.iter().step_by(37) {
            let e = fit.eval(x);
            for i in 0..2 {
                let mut dx = Vector::<2>::zeros();
                dx[i] = h;
                let g = (fit.value(&(x + dx)) - fit.value(&(x - dx))) / (2.0 * h);
                assert!(
                    (g - e.gradient[i]).abs() < 1e-6,
                    "gradient {g} vs {}",
                    e.gradient[i]
                );
                let ep = fit.eval(&(x + dx));
                let em = fit.eval(&(x - dx));
                for j in 0..2 {
                    let hij = (ep.gradient[j] - em.gradient[j]) / (2.0 * h);
                    assert!(
                        (hij - e.hessian[(i, j)]).abs() < 1e-5,
                        "hessian {hij} vs {}",
                        e.hessian[(i, j)]
                    );
                }
            }
        }
    }

    /// On exact data of a 3-lobed drop (R = 20 dx, 5%) the series carries the lobes, which the
    /// conic cannot (it misses by the lobes' whole curvature, 0.4 of the mean): the curvature at
    /// the curve within 3% of the mean (measured 2.5%: the lobes' second harmonic, a few
    /// hundredths of dx, lies below [`LATTICE_HARMONICS`] and is dropped).
    #[test]
    fn the_series_follows_lobes_the_conic_misses() {
        let curve = PolarDrop {
            radius: 20.0,
            amplitude: 0.05,
            lobes: 3,
        };
        let (fit, _) = fitted(&curve);
        assert!(
            (fit.amplitude(3) - 1.0).abs() < 0.02,
            "mode 3: {}",
            fit.amplitude(3)
        );
        let mean = 1.0 / 20.0;
        let mut worst: f64 = 0.0;
        for i in 0..97 {
            let t = std::f64::consts::TAU * i as f64 / 97.0;
            let x = curve.point(t);
            let (_, k) = normal_and_curvature(&fit.eval(&x)).unwrap();
            worst = worst.max((k - curve.curvature(t)).abs() / mean);
        }
        assert!(worst < 0.03, "largest error {worst} of the mean curvature");
    }

    /// A conic that is not an ellipse about the level (a hyperbola) gives no series.
    #[test]
    fn no_series_without_a_closed_conic() {
        let pts: Vec<Vector<2>> = (0..40)
            .map(|i| Vector::<2>::new(i as f64 - 20.0, (i % 3) as f64))
            .collect();
        let vals: Vec<f64> = pts
            .iter()
            .map(|p| 0.5 + 0.01 * (p[0] * p[0] - p[1] * p[1]))
            .collect();
        let conic = CubicRbf::fit_polynomial(&pts, &vals, Vector::<2>::zeros(), 1.0, 2).unwrap();
        assert!(SpectralFit::fit(&conic, &pts, 0.5, 1.0, 0.0).is_none());
    }
}
