//! SPH smoothing kernels.
//!
//! A kernel is a radial function `W(r)` with compact support, normalised so that its integral over
//! `R^D` is one. Both kernels here are written in the scaled distance `q = r / h`.

use crate::Vector;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// A radial smoothing kernel in `D` dimensions.
pub trait Kernel: Send + Sync {
    /// Smoothing length `h`.
    fn h(&self) -> f64;
    /// Radius of support (the kernel is zero for `r >= support`).
    fn support(&self) -> f64;
    /// Kernel value `W(r)`.
    fn w(&self, r: f64) -> f64;
    /// Radial derivative `dW/dr` (zero at `r = 0`, non-positive everywhere).
    fn dw(&self, r: f64) -> f64;

    /// `W'(r) / r`, zero at `r = 0` (where `grad W` vanishes): `grad_i W = (x_i - x_j) W'(r) / r`.
    #[inline]
    fn dw_over_r(&self, r: f64) -> f64 {
        over_r(self.dw(r), r, self.h())
    }

    /// `W(r)` and `W'(r) / r` together, each the value of [`Kernel::w`] and
    /// [`Kernel::dw_over_r`] to the last bit; a kernel whose two share their arithmetic computes
    /// it once (the colour's samples, the reconstruction's hot path, take both at every pair).
    #[inline]
    fn w_and_dw_over_r(&self, r: f64) -> (f64, f64) {
        (self.w(r), self.dw_over_r(r))
    }

    /// Gradient with respect to `x_i` of `W(|x_i - x_j|)`, given `rij = x_i - x_j` and `r = |rij|`.
    #[inline]
    fn grad_w<const D: usize>(&self, rij: &Vector<D>, r: f64) -> Vector<D>
    where
        Self: Sized,
    {
        rij * self.dw_over_r(r)
    }
}

/// `dw / r`, zero at `r = 0` (below `1e-12 h`), where `grad W` vanishes.
#[inline]
fn over_r(dw: f64, r: f64, h: f64) -> f64 {
    if r <= 1e-12 * h { 0.0 } else { dw / r }
}

/// The quintic spline of Morris, Fox & Zhu (1997), support `3h` (the paper's kernel, Section II).
#[derive(Clone, Copy, Debug)]
pub struct QuinticSpline {
    h: f64,
    alpha: f64,
}

impl QuinticSpline {
    /// Kernel for smoothing length `h` in `dim` dimensions (1, 2 or 3).
    pub fn new(h: f64, dim: usize) -> Self {
        let alpha = match dim {
            1 => 1.0 / (120.0 * h),
            2 => 7.0 / (478.0 * PI * h * h),
            // The often-quoted 3/(359 pi) is 0.3% off: the integral of the bracket is 120 pi.
            3 => 1.0 / (120.0 * PI * h * h * h),
            _ => panic!("QuinticSpline: dimension must be 1, 2 or 3"),
        };
        Self { h, alpha }
    }
}

impl Kernel for QuinticSpline {
    fn h(&self) -> f64 {
        self.h
    }
    fn support(&self) -> f64 {
        3.0 * self.h
    }
    #[inline]
    fn w(&self, r: f64) -> f64 {
        // The colour sums this over every pair, with `q` at random across the pieces. A piece
        // that is cut off adds an exact zero, so the value is the piecewise form's to the last
        // bit.
        let [(_, a5), (_, b5), (_, c5)] = self.truncated_powers(r);
        self.alpha * (a5 - 6.0 * b5 + 15.0 * c5)
    }
    #[inline]
    fn dw(&self, r: f64) -> f64 {
        // The neighbour search evaluates this for every pair in a loop that then vectorises. It
        // is the same function as the piecewise form, piece for piece.
        let [(a4, _), (b4, _), (c4, _)] = self.truncated_powers(r);
        self.alpha * (-5.0 * a4 + 30.0 * b4 - 75.0 * c4) / self.h
    }
    #[inline]
    fn w_and_dw_over_r(&self, r: f64) -> (f64, f64) {
        let [(a4, a5), (b4, b5), (c4, c5)] = self.truncated_powers(r);
        let w = self.alpha * (a5 - 6.0 * b5 + 15.0 * c5);
        let dw = self.alpha * (-5.0 * a4 + 30.0 * b4 - 75.0 * c4) / self.h;
        (w, over_r(dw, r, self.h))
    }
}

impl QuinticSpline {
    /// The three pieces as truncated powers without branches: `((k - q)_+^4, (k - q)_+^5)` for
    /// `k = 3, 2, 1`, `q = r / h`, the fifth power as the fourth times `(k - q)_+` (inlined,
    /// each caller keeps only the powers it uses).
    #[inline]
    fn truncated_powers(&self, r: f64) -> [(f64, f64); 3] {
        let q = r / self.h;
        [3.0, 2.0, 1.0].map(|k: f64| {
            let x = (k - q).max(0.0);
            let x2 = x * x;
            let x4 = x2 * x2;
            (x4, x4 * x)
        })
    }
}

/// The Wendland C2 kernel, support `2h`: `W = alpha (1 - q/2)^4 (2q + 1)` in 2D and 3D
/// (and the C2 form `(1 - q/2)^3 (1.5 q + 1)` in 1D).
#[derive(Clone, Copy, Debug)]
pub struct WendlandC2 {
    h: f64,
    alpha: f64,
    dim: usize,
}

impl WendlandC2 {
    /// Kernel for smoothing length `h` in `dim` dimensions (1, 2 or 3).
    pub fn new(h: f64, dim: usize) -> Self {
        let alpha = match dim {
            1 => 5.0 / (8.0 * h),
            2 => 7.0 / (4.0 * PI * h * h),
            3 => 21.0 / (16.0 * PI * h * h * h),
            _ => panic!("WendlandC2: dimension must be 1, 2 or 3"),
        };
        Self { h, alpha, dim }
    }
}

impl Kernel for WendlandC2 {
    fn h(&self) -> f64 {
        self.h
    }
    fn support(&self) -> f64 {
        2.0 * self.h
    }
    #[inline]
    fn w(&self, r: f64) -> f64 {
        let q = r / self.h;
        if q >= 2.0 {
            return 0.0;
        }
        let t = 1.0 - 0.5 * q;
        if self.dim == 1 {
            self.alpha * t * t * t * (1.5 * q + 1.0)
        } else {
            self.alpha * t * t * t * t * (2.0 * q + 1.0)
        }
    }
    #[inline]
    fn dw(&self, r: f64) -> f64 {
        let q = r / self.h;
        if q >= 2.0 {
            return 0.0;
        }
        let t = 1.0 - 0.5 * q;
        let v = if self.dim == 1 {
            // d/dq [t^3 (1.5q + 1)] = -1.5 t^2 (1.5 q + 1) + 1.5 t^3 = -3 q t^2
            -3.0 * q * t * t
        } else {
            // d/dq [t^4 (2q + 1)] = -2 t^3 (2q + 1) + 2 t^4 = -5 q t^3
            -5.0 * q * t * t * t
        };
        self.alpha * v / self.h
    }
}

/// Which kernel a case uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum KernelKind {
    /// [`QuinticSpline`], support `3h`.
    #[default]
    Quintic,
    /// [`WendlandC2`], support `2h`.
    WendlandC2,
}

/// A kernel chosen at run time; dispatch is a branch, cheap beside the kernel arithmetic.
#[derive(Clone, Copy, Debug)]
pub enum AnyKernel {
    Quintic(QuinticSpline),
    WendlandC2(WendlandC2),
}

impl AnyKernel {
    /// The kernel of kind `kind` for smoothing length `h` in `dim` dimensions.
    pub fn new(kind: KernelKind, h: f64, dim: usize) -> Self {
        match kind {
            KernelKind::Quintic => Self::Quintic(QuinticSpline::new(h, dim)),
            KernelKind::WendlandC2 => Self::WendlandC2(WendlandC2::new(h, dim)),
        }
    }
}

impl Kernel for AnyKernel {
    fn h(&self) -> f64 {
        match self {
            Self::Quintic(k) => k.h(),
            Self::WendlandC2(k) => k.h(),
        }
    }
    fn support(&self) -> f64 {
        match self {
            Self::Quintic(k) => k.support(),
            Self::WendlandC2(k) => k.support(),
        }
    }
    #[inline]
    fn w(&self, r: f64) -> f64 {
        match self {
            Self::Quintic(k) => k.w(r),
            Self::WendlandC2(k) => k.w(r),
        }
    }
    #[inline]
    fn dw(&self, r: f64) -> f64 {
        match self {
            Self::Quintic(k) => k.dw(r),
            Self::WendlandC2(k) => k.dw(r),
        }
    }
    #[inline]
    fn w_and_dw_over_r(&self, r: f64) -> (f64, f64) {
        match self {
            Self::Quintic(k) => k.w_and_dw_over_r(r),
            Self::WendlandC2(k) => k.w_and_dw_over_r(r),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The joint value and derivative are the separate ones to the last bit, across every piece
    /// of each kernel, at zero and beyond the support.
    #[test]
    fn the_joint_value_and_derivative_are_the_separate_ones() {
        for dim in 1..=3 {
            for k in [
                AnyKernel::new(KernelKind::Quintic, 0.7, dim),
                AnyKernel::new(KernelKind::WendlandC2, 0.7, dim),
            ] {
                for i in 0..=4000 {
                    let r = i as f64 * 1e-3 * k.support() / 3.0;
                    let (w, d) = k.w_and_dw_over_r(r);
                    assert_eq!(w.to_bits(), k.w(r).to_bits(), "W at {r}");
                    assert_eq!(d.to_bits(), k.dw_over_r(r).to_bits(), "W'/r at {r}");
                }
            }
        }
    }

    /// Integral of `W` over `R^dim` by the midpoint rule on a fine grid.
    fn integrate(k: &impl Kernel, dim: usize, n: usize) -> f64 {
        let s = k.support();
        let d = 2.0 * s / n as f64;
        let coord = |i: usize| -s + (i as f64 + 0.5) * d;
        let mut sum = 0.0;
        match dim {
            1 => (0..n).for_each(|i| sum += k.w(coord(i).abs())),
            2 => {
                for i in 0..n {
                    for j in 0..n {
                        sum += k.w(coord(i).hypot(coord(j)));
                    }
                }
            }
            3 => {
                for i in 0..n {
                    for j in 0..n {
                        for l in 0..n {
                            let (x, y, z) = (coord(i), coord(j), coord(l));
                            sum += k.w((x * x + y * y + z * z).sqrt());
                        }
                    }
                }
            }
            _ => unreachable!(),
        }
        sum * d.powi(dim as i32)
    }

    #[test]
    fn kernels_are_normalised_in_1d_2d_3d() {
        for dim in 1..=3 {
            let n = [0, 20000, 1200, 200][dim];
            for kind in [KernelKind::Quintic, KernelKind::WendlandC2] {
                let k = AnyKernel::new(kind, 0.7, dim);
                let integral = integrate(&k, dim, n);
                assert!(
                    (integral - 1.0).abs() < 1e-4,
                    "{kind:?} in {dim}D integrates to {integral}"
                );
            }
        }
    }

    #[test]
    fn derivative_matches_finite_differences() {
        for dim in 1..=3 {
            for kind in [KernelKind::Quintic, KernelKind::WendlandC2] {
                let k = AnyKernel::new(kind, 1.3, dim);
                let eps = 1e-6;
                let mut r = 0.01;
                while r < k.support() {
                    let fd = (k.w(r + eps) - k.w(r - eps)) / (2.0 * eps);
                    let scale = k.w(0.0) / k.h();
                    assert!(
                        (fd - k.dw(r)).abs() < 1e-6 * scale,
                        "{kind:?} {dim}D at r = {r}: fd {fd} vs {}",
                        k.dw(r)
                    );
                    r += 0.0137;
                }
                assert_eq!(k.w(k.support()), 0.0);
                assert_eq!(k.dw(k.support() * 1.01), 0.0);
            }
        }
    }

    #[test]
    fn gradient_vector_matches_finite_differences() {
        let k = QuinticSpline::new(1.0, 2);
        let rij = Vector::<2>::new(0.8, -1.1);
        let g = k.grad_w(&rij, rij.norm());
        let eps = 1e-6;
        for a in 0..2 {
            let mut p = rij;
            let mut m = rij;
            p[a] += eps;
            m[a] -= eps;
            let fd = (k.w(p.norm()) - k.w(m.norm())) / (2.0 * eps);
            assert!((fd - g[a]).abs() < 1e-7, "component {a}: {fd} vs {}", g[a]);
        }
        assert_eq!(k.grad_w(&Vector::<2>::zeros(), 0.0), Vector::<2>::zeros());
    }
}
