//! The smoothing cubic RBF fit (paper Section III, Eq. 3 and the approximation criterion).
//!
//! `S(x) = sum_k lambda_k |x - x_k|^3 + c_0 + c.x` solves
//! `[[A + rho I, P], [P^T, 0]] [lambda; c] = [f; 0]`, which is the minimiser of the paper's
//! `eta |S|_N^2 + (1 - eta) |e|^2` with `rho = eta / (1 - eta)`.
//!
//! # Scaling and the meaning of `rho`
//! The fit is made in coordinates `y = (x - origin) / dx`, so that one `rho` (and one `eta`)
//! means the same smoothing at every resolution. With `phi = r^3`, `A_input = dx^3 A_scaled`,
//! so the same function is obtained in input units with
//! `rho_input = rho_scaled * dx^3`, `lambda_input = lambda_scaled / dx^3`, and the linear
//! part unchanged as a function. `scipy.interpolate.RBFInterpolator(points, values,
//! kernel="cubic", degree=2, smoothing=rho_input)` (the quadratic tail of
//! [`super::DEFAULT_POLY_DEGREE`]; `degree=1` with `poly_degree = 1`) reproduces the fit: scipy's `"cubic"` kernel is
//! `+r^3` (scipy negates only `linear` and `quintic`, so that each kernel is conditionally
//! positive definite with its sign; `r^3` is conditionally positive definite of order 2 as it
//! stands), its default `epsilon = 1` does not rescale a polyharmonic kernel, and it adds
//! `smoothing` to the diagonal exactly as here. The paper's own `eta` was given in its
//! (unstated) units; its "good" `eta = 1 - 5e-3` is `rho_input = 199`, which would be
//! `rho_scaled = 199 / dx^3` if the paper fitted in metres.

use super::InterfaceError;
use crate::Vector;
use faer::linalg::solvers::Solve;
use faer::{Mat, Side};
use nalgebra::SMatrix;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Value, gradient and Hessian of a fitted field at one point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FieldEval<const D: usize> {
    pub value: f64,
    pub gradient: Vector<D>,
    pub hessian: SMatrix<f64, D, D>,
}

impl<const D: usize> FieldEval<D> {
    pub(crate) fn zero() -> Self {
        Self {
            value: 0.0,
            gradient: Vector::zeros(),
            hessian: SMatrix::zeros(),
        }
    }
}

/// Converts `eta` in `[0, 1)` to `rho = eta / (1 - eta)` (paper Section III-B).
pub fn rho_from_eta(eta: f64) -> f64 {
    eta / (1.0 - eta)
}

/// Converts `rho >= 0` back to `eta = rho / (1 + rho)`.
pub fn eta_from_rho(rho: f64) -> f64 {
    rho / (1.0 + rho)
}

/// A cubic RBF with a linear polynomial, fitted by the smoothing system above.
#[derive(Clone, Debug)]
pub struct CubicRbf<const D: usize> {
    origin: Vector<D>,
    scale: f64,
    /// Centres in scaled coordinates.
    centres: Vec<Vector<D>>,
    lambda: Vec<f64>,
    c0: f64,
    c: Vector<D>,
    /// Quadratic part `y^T q y` (symmetric; zero for degree 1).
    quad: SMatrix<f64, D, D>,
    rho: f64,
}

/// Monomials of the polynomial tail at `y`: `1, y_a` and, for degree 2, `y_a y_b` (`a <= b`).
fn monomial<const D: usize>(y: &Vector<D>, degree: usize, j: usize) -> f64 {
    if j == 0 {
        return 1.0;
    }
    if j <= D {
        return y[j - 1];
    }
    debug_assert!(degree >= 2);
    let (a, b) = quad_index::<D>(j - 1 - D);
    y[a] * y[b]
}

/// All monomials of the tail at `y` in [`monomial`]'s order, written into `row` (one per
/// coefficient).
fn monomials<const D: usize>(y: &Vector<D>, degree: usize, row: &mut [f64]) {
    row[0] = 1.0;
    row[1..=D].copy_from_slice(y.as_slice());
    if degree >= 2 {
        let mut j = D + 1;
        for a in 0..D {
            for b in a..D {
                row[j] = y[a] * y[b];
                j += 1;
            }
        }
    }
}

/// The `k`-th pair `(a, b)`, `a <= b`, in row order.
fn quad_index<const D: usize>(mut k: usize) -> (usize, usize) {
    for a in 0..D {
        let n = D - a;
        if k < n {
            return (a, a + k);
        }
        k -= n;
    }
    unreachable!("quadratic monomial index out of range")
}

/// The polynomial `c0 + c.y + y^T Q y` from its monomial coefficients (constant, linear, then the
/// quadratic monomials in [`quad_index`] order) fitted in coordinates `z = y / ext`.
#[allow(clippy::type_complexity)]
fn polynomial_from_coefficients<const D: usize>(
    coef: &[f64],
    ext: f64,
) -> Result<(f64, Vector<D>, SMatrix<f64, D, D>), InterfaceError> {
    let c0 = coef[0];
    let c = Vector::<D>::from_fn(|a, _| coef[a + 1] / ext);
    let mut quad = SMatrix::<f64, D, D>::zeros();
    for (k, &co) in coef.iter().enumerate().skip(D + 1) {
        let co = co / (ext * ext);
        let (a, b) = quad_index::<D>(k - 1 - D);
        if a == b {
            quad[(a, a)] = co;
        } else {
            quad[(a, b)] = 0.5 * co;
            quad[(b, a)] = 0.5 * co;
        }
    }
    if !c0.is_finite() || c.iter().any(|x| !x.is_finite()) || quad.iter().any(|x| !x.is_finite()) {
        return Err(InterfaceError::SolveFailed);
    }
    Ok((c0, c, quad))
}

/// Checks the input of a fit of `m` points with `n_values` values and a tail of `degree`;
/// returns the number of polynomial terms.
fn check_fit_input<const D: usize>(
    m: usize,
    n_values: usize,
    degree: usize,
) -> Result<usize, InterfaceError> {
    if !(1..=2).contains(&degree) {
        return Err(InterfaceError::InvalidParameter {
            name: "poly_degree",
            value: degree as f64,
            allowed: "1 or 2",
        });
    }
    let q = poly_terms(D, degree);
    if n_values != m {
        return Err(InterfaceError::InvalidInput(
            "data points and values differ in length",
        ));
    }
    if m <= q {
        return Err(InterfaceError::TooFewDataPoints {
            got: m,
            need: q + 1,
        });
    }
    Ok(q)
}

/// Number of polynomial terms of degree `degree` (1 or 2) in `D` dimensions.
pub fn poly_terms(dim: usize, degree: usize) -> usize {
    match degree {
        1 => dim + 1,
        _ => 1 + dim + dim * (dim + 1) / 2,
    }
}

/// Below this size the dense kernels run serially: rayon's overhead would dominate, and patch
/// fits are already parallel one level up.
const SERIAL_BELOW: usize = 256;

impl<const D: usize> CubicRbf<D> {
    /// Fits `values` at `points` with smoothing `rho` (in scaled coordinates, see the module docs).
    ///
    /// Solved through the null space of `P^T`: with the Householder QR `P = Q [R; 0]` and
    /// `Z` the last `M - D - 1` columns of `Q`, `lambda = Z mu` with
    /// `Z^T (A + rho I) Z mu = Z^T f`, which is positive definite for the conditionally positive
    /// definite (order 2) `r^3` with distinct points and `rho >= 0`, so Cholesky applies; the
    /// reflectors are applied implicitly (`O(M^2 D)` rather than forming `Q`). If Cholesky
    /// still fails (duplicate points, round-off at `rho = 0`) a Bunch-Kaufman `L B L^T` solve is
    /// used.
    pub fn fit(
        points: &[Vector<D>],
        values: &[f64],
        origin: Vector<D>,
        scale: f64,
        rho: f64,
    ) -> Result<Self, InterfaceError> {
        Self::fit_with(points, values, origin, scale, RhoChoice::Fixed(rho))
    }

    /// As [`CubicRbf::fit_with`] with a linear polynomial tail.
    pub fn fit_with(
        points: &[Vector<D>],
        values: &[f64],
        origin: Vector<D>,
        scale: f64,
        rho_choice: RhoChoice,
    ) -> Result<Self, InterfaceError> {
        Self::fit_poly(points, values, origin, scale, rho_choice, 1)
    }

    /// As [`CubicRbf::fit`], with `rho` fixed or chosen by generalised cross-validation, and a
    /// polynomial tail of degree `degree` (1: the paper's linear tail; 2: a quadratic tail, whose
    /// level sets include every conic, so that heavy smoothing tends to the least-squares
    /// quadratic, which keeps a circle's curvature, instead of to a plane). `r^3` is
    /// conditionally positive definite of order 2, so either degree keeps the reduced system
    /// positive definite.
    pub fn fit_poly(
        points: &[Vector<D>],
        values: &[f64],
        origin: Vector<D>,
        scale: f64,
        rho_choice: RhoChoice,
        degree: usize,
    ) -> Result<Self, InterfaceError> {
        let m = points.len();
        let q = check_fit_input::<D>(m, values.len(), degree)?;
        let rho = match rho_choice {
            RhoChoice::Fixed(r) => r,
            RhoChoice::Gcv { lo, .. } | RhoChoice::Discrepancy { lo, .. } => lo,
        };
        if !(rho >= 0.0 && rho.is_finite()) {
            return Err(InterfaceError::InvalidParameter {
                name: "rho",
                value: rho,
                allowed: "finite and >= 0",
            });
        }
        let centres: Vec<Vector<D>> = points.iter().map(|p| (p - origin) / scale).collect();

        // Householder QR of P = [1, y]; reflector k is stored over rows k.. (unit norm, H = I - 2 v v^T).
        let mut p: Vec<Vec<f64>> = (0..q)
            .map(|j| centres.iter().map(|y| monomial(y, degree, j)).collect())
            .collect();
        let mut refl: Vec<Vec<f64>> = Vec::with_capacity(q);
        let mut r_mat = vec![0.0; q * q];
        for k in 0..q {
            let col_norm: f64 = p[k].iter().map(|v| v * v).sum::<f64>().sqrt();
            let x = &p[k][k..];
            let norm = x.iter().map(|v| v * v).sum::<f64>().sqrt();
            if norm <= 1e-9 * col_norm.max(1.0) {
                return Err(InterfaceError::DegenerateDataPoints);
            }
            let alpha = if x[0] > 0.0 { -norm } else { norm };
            let mut v = x.to_vec();
            v[0] -= alpha;
            let vn = v.iter().map(|a| a * a).sum::<f64>().sqrt();
            v.iter_mut().for_each(|a| *a /= vn);
            for col in p.iter_mut().skip(k) {
                reflect(&v, &mut col[k..]);
            }
            for j in k..q {
                r_mat[k * q + j] = p[j][k];
            }
            refl.push(v);
        }

        // A, column-major; rho is added after the reduction since Z^T (A + rho I) Z = Z^T A Z + rho I.
        let mut b = vec![0.0; m * m];
        let fill = |(j, col): (usize, &mut [f64])| {
            for (i, bij) in col.iter_mut().enumerate() {
                let r = (centres[i] - centres[j]).norm();
                *bij = r * r * r;
            }
        };
        if m < SERIAL_BELOW {
            b.chunks_mut(m).enumerate().for_each(fill);
        } else {
            b.par_chunks_mut(m).enumerate().for_each(fill);
        }
        // B <- H_k B H_k on the trailing block: H B H = B - v a^T - a v^T, a = 2 w - 2 (v.w) v, w = B v.
        for (k, v) in refl.iter().enumerate() {
            let dot_col = |col: &[f64]| -> f64 { col[k..].iter().zip(v).map(|(x, y)| x * y).sum() };
            let w: Vec<f64> = if m < SERIAL_BELOW {
                b.chunks(m).skip(k).map(dot_col).collect()
            } else {
                b.par_chunks(m).skip(k).map(dot_col).collect()
            };
            let vw: f64 = v.iter().zip(&w).map(|(x, y)| x * y).sum();
            let a: Vec<f64> = w
                .iter()
                .zip(v)
                .map(|(wi, vi)| 2.0 * wi - 2.0 * vw * vi)
                .collect();
            let upd = |(jj, col): (usize, &mut [f64])| {
                let (vj, aj) = (v[jj], a[jj]);
                for (i, bij) in col[k..].iter_mut().enumerate() {
                    *bij -= v[i] * aj + a[i] * vj;
                }
            };
            if m < SERIAL_BELOW {
                b.chunks_mut(m).skip(k).enumerate().for_each(upd);
            } else {
                b.par_chunks_mut(m).skip(k).enumerate().for_each(upd);
            }
        }
        let n = m - q;
        let reduced = Mat::<f64>::from_fn(n, n, |i, j| b[(i + q) + (j + q) * m]);
        drop(b);

        let mut g = values.to_vec();
        for (k, v) in refl.iter().enumerate() {
            reflect(v, &mut g[k..]);
        }
        let rho = match rho_choice {
            RhoChoice::Fixed(r) => r,
            RhoChoice::Gcv { lo, hi } => gcv_rho(&reduced, &g[q..], lo, hi)?,
            RhoChoice::Discrepancy { lo, hi, rms } => {
                discrepancy_rho(&reduced, &g[q..], m, lo, hi, rms)?
            }
        };
        let mut reduced = reduced;
        for i in 0..n {
            reduced[(i, i)] += rho;
        }
        let mut rhs = Mat::<f64>::from_fn(n, 1, |i, _| g[i + q]);
        match reduced.llt(Side::Lower) {
            Ok(llt) => llt.solve_in_place(&mut rhs),
            Err(_) => reduced.lblt(Side::Lower).solve_in_place(&mut rhs),
        }
        let mut lambda = vec![0.0; m];
        for i in 0..n {
            lambda[i + q] = rhs[(i, 0)];
        }
        if lambda.iter().any(|l| !l.is_finite()) {
            return Err(InterfaceError::SolveFailed);
        }
        for (k, v) in refl.iter().enumerate().rev() {
            reflect(v, &mut lambda[k..]);
        }

        // Polynomial part from R c = Q_1^T (f - (A + rho I) lambda).
        let resid_at = |i: usize| -> f64 {
            let yi = centres[i];
            let s: f64 = centres
                .iter()
                .zip(&lambda)
                .map(|(yk, lk)| {
                    let r = (yi - yk).norm();
                    lk * r * r * r
                })
                .sum();
            values[i] - s - rho * lambda[i]
        };
        let mut t: Vec<f64> = if m < SERIAL_BELOW {
            (0..m).map(resid_at).collect()
        } else {
            (0..m).into_par_iter().map(resid_at).collect()
        };
        for (k, v) in refl.iter().enumerate() {
            reflect(v, &mut t[k..]);
        }
        let mut coef = vec![0.0; q];
        for k in (0..q).rev() {
            let mut s = t[k];
            for j in k + 1..q {
                s -= r_mat[k * q + j] * coef[j];
            }
            coef[k] = s / r_mat[k * q + k];
        }
        let (c0, c, quad) = polynomial_from_coefficients::<D>(&coef, 1.0)?;
        Ok(Self {
            origin,
            scale,
            centres,
            lambda,
            c0,
            c,
            quad,
            rho,
        })
    }

    /// The heavy-smoothing limit `rho -> infinity` of [`CubicRbf::fit_poly`]: the least-squares
    /// polynomial of degree `degree` (no RBF centres; for degree 2 an algebraic conic fit of the
    /// colour values), with `rho()` reported as infinite.
    ///
    /// Solved by the normal equations in coordinates scaled by the data's extent about `origin`
    /// (so their condition number does not grow with the patch size), through a symmetric
    /// eigen-decomposition with a pseudo-inverse: directions the data do not determine (all points
    /// on one line for the quadratic terms) get a zero coefficient instead of an error.
    pub fn fit_polynomial(
        points: &[Vector<D>],
        values: &[f64],
        origin: Vector<D>,
        scale: f64,
        degree: usize,
    ) -> Result<Self, InterfaceError> {
        let m = points.len();
        let q = check_fit_input::<D>(m, values.len(), degree)?;
        let ys: Vec<Vector<D>> = points.iter().map(|p| (p - origin) / scale).collect();
        let ext = ys
            .iter()
            .map(|y| y.norm())
            .fold(0.0f64, f64::max)
            .max(1e-300);
        // The lower triangle of the normal equations, row by row in one flat array: this loop
        // over the data points is the adaptive fit's hot path.
        let mut lower = vec![0.0; q * (q + 1) / 2];
        let mut atb = nalgebra::DVector::<f64>::zeros(q);
        let mut row = vec![0.0; q];
        for (y, &f) in ys.iter().zip(values) {
            monomials(&(y / ext), degree, &mut row);
            let mut k = 0;
            for a in 0..q {
                let ra = row[a];
                atb[a] += ra * f;
                for (l, rb) in lower[k..k + a + 1].iter_mut().zip(&row[..=a]) {
                    *l += ra * rb;
                }
                k += a + 1;
            }
        }
        let mut ata = nalgebra::DMatrix::<f64>::zeros(q, q);
        let mut k = 0;
        for a in 0..q {
            for b in 0..=a {
                ata[(a, b)] = lower[k];
                ata[(b, a)] = lower[k];
                k += 1;
            }
        }
        let eig = ata.symmetric_eigen();
        let top = eig.eigenvalues.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if !(top > 0.0 && top.is_finite()) {
            return Err(InterfaceError::DegenerateDataPoints);
        }
        let ut_b = eig.eigenvectors.transpose() * &atb;
        let mut coef_z = nalgebra::DVector::<f64>::zeros(q);
        for k in 0..q {
            let ev = eig.eigenvalues[k];
            if ev > 1e-13 * top {
                coef_z += eig.eigenvectors.column(k) * (ut_b[k] / ev);
            }
        }
        // Back from z = y / ext: linear terms scale by 1/ext, quadratic by 1/ext^2.
        let (c0, c, quad) = polynomial_from_coefficients::<D>(&coef_z.as_slice()[..q], ext)?;
        Ok(Self {
            origin,
            scale,
            centres: Vec::new(),
            lambda: Vec::new(),
            c0,
            c,
            quad,
            rho: f64::INFINITY,
        })
    }

    /// The smoothing `rho` (scaled coordinates) this fit was made with.
    pub fn rho(&self) -> f64 {
        self.rho
    }

    /// Number of RBF centres.
    pub fn len(&self) -> usize {
        self.centres.len()
    }

    /// Whether the fit has no RBF centres (true only for [`CubicRbf::fit_polynomial`]).
    pub fn is_empty(&self) -> bool {
        self.centres.is_empty()
    }

    /// RBF weights in input units (`lambda_scaled / dx^3`), e.g. for comparison with scipy.
    pub fn weights_input_units(&self) -> Vec<f64> {
        let s3 = self.scale.powi(3);
        self.lambda.iter().map(|l| l / s3).collect()
    }

    /// `S(x)`: [`Self::eval`]'s value to the bit (the same sums in the same order).
    pub fn value(&self, x: &Vector<D>) -> f64 {
        let y = (x - self.origin) / self.scale;
        let mut s = 0.0;
        for (yk, &lk) in self.centres.iter().zip(&self.lambda) {
            let r = (y - yk).norm();
            s += lk * r * r * r;
        }
        s + (self.c0 + self.c.dot(&y) + y.dot(&(self.quad * y)))
    }

    /// `S`, `grad S` and `H S` at `x` (paper Section III-C with `phi = r^3`:
    /// `grad phi = 3 r (x - x_k)`, `H phi = 3 (r I + (x - x_k)(x - x_k)^T / r)`, both zero at `r = 0`).
    pub fn eval(&self, x: &Vector<D>) -> FieldEval<D> {
        let y = (x - self.origin) / self.scale;
        let mut e = FieldEval::<D>::zero();
        for (yk, &lk) in self.centres.iter().zip(&self.lambda) {
            let d = y - yk;
            let r = d.norm();
            e.value += lk * r * r * r;
            if r > 1e-14 {
                e.gradient += d * (3.0 * lk * r);
                e.hessian += (d * d.transpose()) * (3.0 * lk / r);
                for a in 0..D {
                    e.hessian[(a, a)] += 3.0 * lk * r;
                }
            }
        }
        e.value += self.c0 + self.c.dot(&y) + y.dot(&(self.quad * y));
        e.gradient += self.c + self.quad * y * 2.0;
        e.hessian += self.quad * 2.0;
        e.gradient /= self.scale;
        e.hessian /= self.scale * self.scale;
        e
    }

    /// Residuals `S(x_k) - f_k` at the data points.
    pub fn residuals(&self, points: &[Vector<D>], values: &[f64]) -> Vec<f64> {
        points
            .par_iter()
            .zip(values)
            .map(|(p, f)| self.value(p) - f)
            .collect()
    }
}

/// How `rho` (scaled coordinates) is set for one fit.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RhoChoice {
    Fixed(f64),
    /// Minimiser of the GCV score `M |e|^2 / tr(I - H)^2` over `[lo, hi]` (log grid).
    Gcv {
        lo: f64,
        hi: f64,
    },
    /// The discrepancy principle: the `rho` in `[lo, hi]` at which the RMS residual of the fit at
    /// its data points equals `rms` (the data's own noise, in value units).
    Discrepancy {
        lo: f64,
        hi: f64,
        rms: f64,
    },
}

/// The eigenvalues `mu` of `K = Z^T A Z` and the coordinates `b = U^T Z^T f` of the data in its
/// eigenvectors: the residual of the fit at `rho` is `e = rho Z U diag(1/(mu + rho)) b`, so
/// `|e|^2 = sum (rho b_k / (mu_k + rho))^2` costs `O(M)` per `rho` once `K` is decomposed.
fn spectrum(k: &Mat<f64>, g2: &[f64]) -> Result<(Vec<f64>, Vec<f64>), InterfaceError> {
    let n = k.nrows();
    let evd = k
        .self_adjoint_eigen(Side::Lower)
        .map_err(|_| InterfaceError::SolveFailed)?;
    let u = evd.U();
    let mu: Vec<f64> = (0..n).map(|i| evd.S()[i].max(0.0)).collect();
    let b: Vec<f64> = (0..n)
        .map(|j| (0..n).map(|i| u[(i, j)] * g2[i]).sum())
        .collect();
    Ok((mu, b))
}

/// The discrepancy principle: the `rho` in `[lo, hi]` whose fit leaves an RMS residual of
/// `rms` over the `m` data points (bisection in `log rho`; the residual grows with `rho`). If even
/// `hi` leaves less, `hi` (the data are as smooth as the polynomial tail); if `lo` leaves more,
/// `lo`.
fn discrepancy_rho(
    k: &Mat<f64>,
    g2: &[f64],
    m: usize,
    lo: f64,
    hi: f64,
    rms: f64,
) -> Result<f64, InterfaceError> {
    let (mu, b) = spectrum(k, g2)?;
    let residual = |rho: f64| -> f64 {
        let e2: f64 = mu
            .iter()
            .zip(&b)
            .map(|(mk, bk)| (rho * bk / (mk + rho)).powi(2))
            .sum();
        (e2 / m as f64).sqrt()
    };
    if residual(hi) <= rms {
        return Ok(hi);
    }
    if residual(lo) >= rms {
        return Ok(lo);
    }
    let (mut a, mut c) = (lo.ln(), hi.ln());
    for _ in 0..60 {
        let mid = 0.5 * (a + c);
        if residual(mid.exp()) > rms {
            c = mid;
        } else {
            a = mid;
        }
    }
    Ok((0.5 * (a + c)).exp())
}

/// GCV over a log grid, through the eigenvalues `mu` of `K = Z^T A Z`: with `b = U^T Z^T f`,
/// the residual is `e = rho Z U diag(1/(mu + rho)) b` and `tr(I - H) = sum rho / (mu + rho)`.
fn gcv_rho(k: &Mat<f64>, g2: &[f64], lo: f64, hi: f64) -> Result<f64, InterfaceError> {
    let n = k.nrows();
    let (mu, b) = spectrum(k, g2)?;
    let m = n as f64;
    let steps = ((hi / lo).log10() * 20.0).ceil().max(1.0) as usize;
    let mut best = (lo, f64::INFINITY);
    for s in 0..=steps {
        let rho = lo * (hi / lo).powf(s as f64 / steps as f64);
        let (mut e2, mut tr) = (0.0, 0.0);
        for (mk, bk) in mu.iter().zip(&b) {
            let f = rho / (mk + rho);
            e2 += (f * bk).powi(2);
            tr += f;
        }
        let score = m * e2 / (tr * tr);
        if score < best.1 {
            best = (rho, score);
        }
    }
    Ok(best.0)
}

/// Applies `I - 2 v v^T` (with `|v| = 1`) to `x` in place.
fn reflect(v: &[f64], x: &mut [f64]) {
    let d: f64 = v.iter().zip(x.iter()).map(|(a, b)| a * b).sum();
    for (xi, vi) in x.iter_mut().zip(v) {
        *xi -= 2.0 * d * vi;
    }
}
