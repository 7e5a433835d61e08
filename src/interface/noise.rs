//! The noise of the data points about a smooth interface, estimated from the points themselves:
//! the target residual of the discrepancy principle ([`super::SmoothingRule::Discrepancy`]).
//!
//! Each interface point is predicted from its neighbours by a least-squares quadric height
//! function over their tangent plane (principal axes of the neighbours), leaving the point out.
//! The prediction error `d_k` of a point whose own noise is `sigma` has variance
//! `sigma^2 (1 + h_k)`, with `h_k` the leverage of the point in its neighbours' fit, so
//! `sigma^2 = mean(d_k^2 / (1 + h_k))`. The quadric takes up the interface's own curvature, so what
//! is left is the scatter: the lattice staircase of the sampled contour (about 0.13-0.17 dx on
//! lattice drops, [`super::adaptive::DEFAULT_TOLERANCE`]) or the particles' disorder.

use crate::Vector;
use crate::neighbors::CellGrid;
use nalgebra::{DMatrix, DVector, SMatrix};
use rayon::prelude::*;

/// The least-squares conic of a lattice conic (circles of R/dx 10-80, ellipses 2:1 and 3:1, clean
/// and jittered by 0.1 dx) misses its data points by 1.05-1.63 times the scatter that
/// [`estimate_noise`] finds, because the staircase is correlated over a few spacings and the
/// local quadrics take up part of it (`examples`-free check: the residual of `global` at
/// `rho = 1e10` against the estimate). The discrepancy target is the estimate times this factor,
/// 1.1 times the largest ratio, so that the smoothing of an exact conic reaches the conic.
pub const DISCREPANCY_FACTOR: f64 = 1.8;

/// Most points predicted for one estimate.
pub const MAX_SAMPLES: usize = 256;

/// Radius (units of `dx`) of the neighbourhood each point is predicted from.
pub const NOISE_RADIUS: f64 = 4.0;

/// RMS scatter of `points` (interface points, input units) about a smooth interface, in units of
/// `spacing`; `None` when too few points have enough neighbours.
pub fn estimate_noise<const D: usize>(points: &[Vector<D>], spacing: f64) -> Option<f64> {
    let radius = NOISE_RADIUS * spacing;
    let grid = CellGrid::new(points, radius);
    // Height function: 1, the D - 1 tangent coordinates, their quadratic monomials.
    let t = D - 1;
    let terms = 1 + t + t * (t + 1) / 2;
    // A bounded, evenly spread subset of the points is predicted: the estimate is a mean of
    // squares, and 256 of them fix it to a few percent at a bounded cost.
    let stride = points.len().div_ceil(MAX_SAMPLES).max(1);
    let samples: Vec<(f64, f64)> = points
        .par_iter()
        .enumerate()
        .step_by(stride)
        .filter_map(|(k, x)| {
            let mut nb: Vec<Vector<D>> = Vec::new();
            grid.for_each_near(points, x, radius, |j, _, _| {
                if j != k {
                    nb.push((points[j] - x) / spacing);
                }
            });
            if nb.len() < 2 * terms {
                return None;
            }
            let mean = nb.iter().sum::<Vector<D>>() / nb.len() as f64;
            let mut cov = SMatrix::<f64, D, D>::zeros();
            for y in &nb {
                let d = y - mean;
                cov += d * d.transpose();
            }
            let eig = DMatrix::from_fn(D, D, |i, j| cov[(i, j)]).symmetric_eigen();
            let mut order: Vec<usize> = (0..D).collect();
            order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
            let axis = |i: usize| Vector::<D>::from_fn(|r, _| eig.eigenvectors[(r, i)]);
            let normal = axis(order[0]);
            let tangents: Vec<Vector<D>> = order[1..].iter().map(|&i| axis(i)).collect();
            let row = |y: &Vector<D>| -> Vec<f64> {
                let u: Vec<f64> = tangents.iter().map(|e| e.dot(y)).collect();
                let mut r = Vec::with_capacity(terms);
                r.push(1.0);
                r.extend(&u);
                for a in 0..t {
                    for b in a..t {
                        r.push(u[a] * u[b]);
                    }
                }
                r
            };
            let a = DMatrix::from_fn(nb.len(), terms, |i, j| row(&nb[i])[j]);
            let z = DVector::from_fn(nb.len(), |i, _| normal.dot(&nb[i]));
            let ata = a.transpose() * &a;
            let inv = ata.try_inverse()?;
            let coef = &inv * (a.transpose() * z);
            // The point itself is the origin: height 0 at tangent position 0.
            let d = coef[0];
            let leverage = inv[(0, 0)];
            (d.is_finite() && leverage.is_finite()).then_some((d * d, 1.0 + leverage))
        })
        .collect();
    if samples.len() < 8 {
        return None;
    }
    let s2 = samples.iter().map(|(d2, f)| d2 / f).sum::<f64>() / samples.len() as f64;
    Some(s2.sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Points on a circle with a known scatter give that scatter back; without scatter, nearly
    /// nothing.
    #[test]
    fn the_scatter_of_a_noisy_circle_is_recovered() {
        let (r, n) = (20.0, 126);
        let mut state = 12345u64;
        let mut uniform = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for sigma in [0.0, 0.1, 0.2] {
            let pts: Vec<Vector<2>> = (0..n)
                .map(|i| {
                    let a = i as f64 / n as f64 * std::f64::consts::TAU;
                    // Uniform on [-s sqrt 3, s sqrt 3] has RMS s.
                    let rr = r + sigma * 3f64.sqrt() * uniform();
                    Vector::<2>::new(a.cos(), a.sin()) * rr
                })
                .collect();
            let est = estimate_noise(&pts, 1.0).unwrap();
            eprintln!("circle scatter {sigma}: estimated {est:.4}");
            assert!((est - sigma).abs() < 0.2 * sigma + 0.01, "{est} vs {sigma}");
        }
    }
}
