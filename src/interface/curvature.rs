//! Normal and curvature of the level sets of a fitted colour field (paper Section IV-B, Eq. 4).

use super::rbf::FieldEval;
use crate::Vector;
use serde::{Deserialize, Serialize};

/// Where the curvature of a particle is evaluated.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EvalAt {
    /// At the particle (the paper's choice, Section IV-B): measures the level set through the
    /// particle, whose curvature is `1/(R - s)` a distance `s` inside a circle.
    Particle,
    /// At the point of `C_rbf = C_I` reached by Newton steps along the gradient from the particle.
    #[default]
    Interface,
}

/// Unit outward normal `-grad C / |grad C|` (C decreases outward) and total curvature
/// `(d - 1) kappa_Eq4` (the sum of principal curvatures: `1/R` on a circle, `2/R` on a sphere),
/// positive for a convex drop. Eq. 4 gives the mean curvature
/// `kappa = (g^T H g - |g|^2 tr H) / ((d - 1) |g|^3)`; `None` where the gradient vanishes.
pub fn normal_and_curvature<const D: usize>(e: &FieldEval<D>) -> Option<(Vector<D>, f64)> {
    let g = e.gradient;
    let g2 = g.norm_squared();
    let gn = g2.sqrt();
    if gn.is_nan() || gn <= 0.0 || !gn.is_finite() {
        return None;
    }
    let ghg = (g.transpose() * e.hessian * g)[(0, 0)];
    let kappa_total = (ghg - g2 * e.hessian.trace()) / (g2 * gn);
    Some((-g / gn, kappa_total))
}

/// Newton projection of `x` onto `value = level` along the gradient: `x <- x - (S - level) g / |g|^2`,
/// each step capped at `max_step` (the field is only locally linear); `None` if the gradient
/// vanishes on the way. `at_x`, when given, is the field at `x` already evaluated.
///
/// The iteration stops after a step below `1e-6 max_step`: Newton's error after a step `s` is
/// about `s^2` over the level set's radius, so the point is then within `1e-12 max_step` of the
/// level set, and the evaluation that would confirm it is saved.
pub fn project_to_level<const D: usize>(
    eval: impl Fn(&Vector<D>) -> FieldEval<D>,
    x: &Vector<D>,
    mut at_x: Option<FieldEval<D>>,
    level: f64,
    iterations: usize,
    max_step: f64,
) -> Option<Vector<D>> {
    let mut y = *x;
    for _ in 0..iterations {
        let e = at_x.take().unwrap_or_else(|| eval(&y));
        let g2 = e.gradient.norm_squared();
        if g2.is_nan() || g2 <= 0.0 {
            return None;
        }
        let step = e.gradient * ((level - e.value) / g2);
        let s = step.norm();
        y += if s > max_step {
            step * (max_step / s)
        } else {
            step
        };
        if s < 1e-6 * max_step {
            break;
        }
    }
    y.iter().all(|v| v.is_finite()).then_some(y)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SMatrix;

    /// `C = 1 - r/R` near a circle/sphere of radius R: gradient `-x/r / R`,
    /// Hessian `-(I - x x^T / r^2) / (r R)`.
    fn radial<const D: usize>(x: Vector<D>, big_r: f64) -> FieldEval<D> {
        let r = x.norm();
        let u = x / r;
        FieldEval {
            value: 1.0 - r / big_r,
            gradient: -u / big_r,
            hessian: -(SMatrix::<f64, D, D>::identity() - u * u.transpose()) / (r * big_r),
        }
    }

    #[test]
    fn total_curvature_of_circle_and_sphere() {
        let (n, k) = normal_and_curvature(&radial(Vector::<2>::new(3.0, 4.0), 7.0)).unwrap();
        assert!((k - 1.0 / 5.0).abs() < 1e-14);
        assert!((n - Vector::<2>::new(0.6, 0.8)).norm() < 1e-14);
        let (_, k3) = normal_and_curvature(&radial(Vector::<3>::new(1.0, 2.0, 2.0), 7.0)).unwrap();
        assert!((k3 - 2.0 / 3.0).abs() < 1e-14);
    }
}
