//! Partition-of-unity RBF: many small smoothing fits blended by compactly supported weights.
//!
//! `S(x) = sum_p w_p(x) S_p(x) / sum_p w_p(x)`, with `S_p` the global fit ([`CubicRbf`]) of the
//! data points within the patch radius and `w_p` a Wendland C2 bump. The cost is linear in the
//! number of data points for a fixed patch size (each patch holds a bounded number of points).
//!
//! Default: quadratic tail, `rho = 1e7`, patches every 60 dx of radius 120 dx, at most 300
//! points each (a larger patch keeps every k-th triple), fitted to the residual of the global
//! least-squares conic of all data points ([`LocalParams::global_tail`]) with a linear tail.
//! Measured against the global fit (`linear_cost_solvers_agree_with_global`): RMS curvature
//! difference at most 0.16% of mean |kappa| on the circles (R/dx 10-40, clean and jittered) and
//! 0.15% on the 2:1 ellipse; without the global conic each thinned patch re-fits its own, and the
//! ellipse differs by 2.6%. With a quadratic tail a patch's heavy-smoothing limit is a conic, so
//! its size has to average the lattice staircase, not exceed a smoothing length (24 dx patches
//! re-fitting their own conics: 1.9% at R/dx 20, 6% at 40, 27% at 160).

use super::InterfaceError;
use super::rbf::{CubicRbf, FieldEval, RhoChoice};
use crate::Vector;
use crate::neighbors::CellGrid;
use nalgebra::SMatrix;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// Patch layout of the partition-of-unity solver, in units of `dx`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LocalParams {
    /// Patch centres: one per occupied cell of this size (the mean of the data points in it).
    pub patch_spacing: f64,
    /// Patch radius over patch spacing (> 1 for overlap).
    pub overlap: f64,
    /// Most data points one patch fits (0: no limit). A larger patch keeps every `k`-th group of
    /// `group` consecutive data points (the triples of [`super::Placement::Normal`]), so the cost
    /// per patch stays bounded while the patch still spans its full radius.
    pub max_points: usize,
    /// Size of the groups that are kept or dropped together when a patch is thinned.
    pub group: usize,
    /// Fit the patches to the residual of the global least-squares polynomial of all data
    /// points (an `O(M)` fit), and add that polynomial back: the coarse, global part of the
    /// field then comes from all the data, as in the global fit, and the patches carry only the
    /// local correction. Without it each (thinned) patch re-fits its own conic, which differs
    /// from the global one by the lattice noise of its subset (2.6% in curvature on the 2:1
    /// ellipse against the global fit; with it 0.15%, see `linear_cost_solvers_agree_with_global`).
    pub global_tail: bool,
}

impl Default for LocalParams {
    fn default() -> Self {
        Self {
            patch_spacing: 60.0,
            overlap: 2.0,
            max_points: 300,
            group: 3,
            global_tail: true,
        }
    }
}

/// A partition-of-unity fit.
#[derive(Clone, Debug)]
pub struct PartitionOfUnity<const D: usize> {
    centres: Vec<Vector<D>>,
    /// Support radius of each patch's weight (input units).
    radii: Vec<f64>,
    patches: Vec<CubicRbf<D>>,
    /// The patches grouped by radius, each group with a search grid of its own radius, so that
    /// a point meets only the patches that can reach it however much larger other patches are.
    levels: Vec<PatchLevel<D>>,
    /// Derivatives as the weighted means of the patches' derivatives, without the weights' own
    /// derivatives (see [`PartitionOfUnity::eval`]).
    diffuse: bool,
    /// Diffuse fits only: the interface points, a grid over them and the reach `delta` (input
    /// units) of the patches; see [`PartitionOfUnity::eval`].
    reach: Option<(Vec<Vector<D>>, CellGrid<D>, f64)>,
    /// Global polynomial added to the blend ([`LocalParams::global_tail`]).
    base: Option<Box<CubicRbf<D>>>,
}

/// The patches of one radius and a search grid over their centres.
#[derive(Clone, Debug)]
struct PatchLevel<const D: usize> {
    radius: f64,
    /// Indices of the level's patches.
    patches: Vec<usize>,
    centres: Vec<Vector<D>>,
    grid: CellGrid<D>,
}

/// The patches of `centres` grouped by equal radius (in order of first appearance).
fn patch_levels<const D: usize>(centres: &[Vector<D>], radii: &[f64]) -> Vec<PatchLevel<D>> {
    let mut groups: Vec<(f64, Vec<usize>)> = Vec::new();
    for (p, &r) in radii.iter().enumerate() {
        match groups.iter_mut().find(|g| g.0 == r) {
            Some(g) => g.1.push(p),
            None => groups.push((r, vec![p])),
        }
    }
    groups
        .into_iter()
        .map(|(radius, patches)| {
            let centres: Vec<Vector<D>> = patches.iter().map(|&p| centres[p]).collect();
            PatchLevel {
                radius,
                grid: CellGrid::new(&centres, radius),
                patches,
                centres,
            }
        })
        .collect()
}

/// Wendland C2 bump `(1 - q)^4 (4 q + 1)`, `q = r / radius`: its value alone, the same bits as
/// [`weight`]'s (the diffuse blend and every value-only evaluation need no more).
#[inline]
fn weight_value<const D: usize>(d: &Vector<D>, radius: f64) -> f64 {
    let q = d.norm() / radius;
    if q >= 1.0 {
        return 0.0;
    }
    (1.0 - q).powi(4) * (4.0 * q + 1.0)
}

/// Wendland C2 bump `(1 - q)^4 (4 q + 1)`, `q = r / radius`: value, gradient, Hessian in `x`.
fn weight<const D: usize>(d: &Vector<D>, radius: f64) -> (f64, Vector<D>, SMatrix<f64, D, D>) {
    let r = d.norm();
    let q = r / radius;
    if q >= 1.0 {
        return (0.0, Vector::zeros(), SMatrix::zeros());
    }
    let t = 1.0 - q;
    let r2 = radius * radius;
    let w = t.powi(4) * (4.0 * q + 1.0);
    // psi'(r)/r = -20 (1-q)^3 / R^2 is regular at r = 0.
    let dpsi_over_r = -20.0 * t.powi(3) / r2;
    let grad = d * dpsi_over_r;
    let mut hess = SMatrix::<f64, D, D>::identity() * dpsi_over_r;
    if r > 0.0 {
        hess += (d * d.transpose()) * (60.0 * t * t / (r2 * radius * r));
    }
    (w, grad, hess)
}

impl<const D: usize> PartitionOfUnity<D> {
    /// Fits the patches (in parallel) with smoothing `rho` in coordinates scaled by `scale` (= dx).
    pub fn fit(
        points: &[Vector<D>],
        values: &[f64],
        scale: f64,
        rho: RhoChoice,
        params: LocalParams,
    ) -> Result<Self, InterfaceError> {
        Self::fit_poly(points, values, scale, rho, params, 1)
    }

    /// As [`PartitionOfUnity::fit`] with a polynomial tail of degree `degree` in every patch.
    pub fn fit_poly(
        points: &[Vector<D>],
        values: &[f64],
        scale: f64,
        rho: RhoChoice,
        params: LocalParams,
        degree: usize,
    ) -> Result<Self, InterfaceError> {
        if !(params.patch_spacing > 0.0 && params.overlap > 1.0) {
            return Err(InterfaceError::InvalidParameter {
                name: "local.overlap",
                value: params.overlap,
                allowed: "> 1, with patch_spacing > 0",
            });
        }
        let cell = params.patch_spacing * scale;
        let radius = params.overlap * cell;
        let mut bins: HashMap<Vec<i64>, (Vector<D>, usize)> = HashMap::new();
        for p in points {
            let key: Vec<i64> = p.iter().map(|x| (x / cell).floor() as i64).collect();
            let e = bins.entry(key).or_insert((Vector::zeros(), 0));
            e.0 += p;
            e.1 += 1;
        }
        let mut seeds: Vec<(Vec<i64>, Vector<D>)> = bins
            .into_iter()
            .map(|(k, (s, n))| (k, s / n as f64))
            .collect();
        // HashMap order is random; sort so the fit is reproducible.
        seeds.sort_by(|a, b| a.0.cmp(&b.0));
        let base = if params.global_tail {
            let n = points.len().max(1) as f64;
            let origin = points.iter().sum::<Vector<D>>() / n;
            Some(Box::new(CubicRbf::fit_polynomial(
                points, values, origin, scale, degree,
            )?))
        } else {
            None
        };
        let residual: Vec<f64> = match &base {
            Some(b) => points
                .par_iter()
                .zip(values)
                .map(|(p, f)| f - b.value(p))
                .collect(),
            None => values.to_vec(),
        };
        let values = &residual[..];
        // The residual has no global polynomial part left; a patch of the same degree would only
        // re-fit (on its subset) what the global polynomial already took out.
        let patch_degree = if base.is_some() { 1 } else { degree };
        let data_grid = CellGrid::new(points, radius);
        let fitted: Vec<(Vector<D>, CubicRbf<D>)> = seeds
            .par_iter()
            .filter_map(|(_, c)| {
                let mut idx = Vec::new();
                data_grid.for_each_near(points, c, radius, |j, _, _| idx.push(j));
                let g = params.group.max(1);
                if params.max_points > 0 && idx.len() > params.max_points {
                    idx.sort_unstable();
                    let stride = idx.len().div_ceil(params.max_points);
                    idx.retain(|j| (j / g).is_multiple_of(stride));
                }
                let pts: Vec<Vector<D>> = idx.iter().map(|&j| points[j]).collect();
                let vals: Vec<f64> = idx.iter().map(|&j| values[j]).collect();
                // A patch too small to fix the linear part is left out; its neighbours cover it.
                CubicRbf::fit_poly(&pts, &vals, *c, scale, rho, patch_degree)
                    .ok()
                    .map(|f| (*c, f))
            })
            .collect();
        if fitted.is_empty() {
            return Err(InterfaceError::TooFewDataPoints {
                got: points.len(),
                need: D + 2,
            });
        }
        let centres: Vec<Vector<D>> = fitted.iter().map(|f| f.0).collect();
        let patches = fitted.into_iter().map(|f| f.1).collect();
        let radii = vec![radius; centres.len()];
        Ok(Self {
            levels: patch_levels(&centres, &radii),
            radii,
            centres,
            patches,
            diffuse: false,
            reach: None,
            base,
        })
    }

    /// A partition of unity of given patches, each with its own weight radius (input units), with
    /// diffuse derivatives (see [`PartitionOfUnity::eval`]).
    /// The patches are trusted within `reach` (input units) of the `interface` points only; see
    /// [`PartitionOfUnity::eval`].
    pub(crate) fn from_patches(
        patches: Vec<(Vector<D>, f64, CubicRbf<D>)>,
        interface: Vec<Vector<D>>,
        reach: f64,
    ) -> Self {
        assert!(!patches.is_empty(), "at least one patch");
        let centres: Vec<Vector<D>> = patches.iter().map(|p| p.0).collect();
        let radii: Vec<f64> = patches.iter().map(|p| p.1).collect();
        Self {
            levels: patch_levels(&centres, &radii),
            centres,
            radii,
            patches: patches.into_iter().map(|p| p.2).collect(),
            diffuse: true,
            reach: Some((interface.clone(), CellGrid::new(&interface, reach), reach)),
            base: None,
        }
    }

    /// Whether [`PartitionOfUnity::eval`] returns diffuse derivatives.
    pub fn diffuse_derivatives(&self) -> bool {
        self.diffuse
    }

    /// Weight radius of each patch (input units).
    pub fn patch_radii(&self) -> &[f64] {
        &self.radii
    }

    /// The `rho` of each patch (differs between patches under GCV).
    pub fn patch_rhos(&self) -> Vec<f64> {
        self.patches.iter().map(|p| p.rho()).collect()
    }

    /// Patch centres.
    pub fn centres_ref(&self) -> &[Vector<D>] {
        &self.centres
    }

    /// The fit of patch `p`.
    pub fn patch_ref(&self, p: usize) -> &CubicRbf<D> {
        &self.patches[p]
    }

    /// Number of patches.
    pub fn num_patches(&self) -> usize {
        self.patches.len()
    }

    /// Blended value, gradient and Hessian; the derivatives include those of the weights
    /// (quotient rule on `N / W` with `N = sum w_p S_p`, `W = sum w_p`), except for a fit with
    /// diffuse derivatives (the adaptive solver's): there the gradient and Hessian are the
    /// weighted means `sum w_p grad S_p / W`, `sum w_p H S_p / W`. The exact derivatives carry
    /// the patches' disagreement `S_p - S` times the weights' derivatives (`~ 20 / r^2` for the
    /// Hessian), which with lattice data (contour noise about 0.15 dx) dominates the curvature
    /// of small patches; the diffuse ones differ from the exact ones by that term only.
    ///
    /// Outside every patch the nearest patch's own fit is returned, so the field stays defined
    /// (for contouring a box) though not smooth there; that happens only far from the data.
    pub fn eval(&self, x: &Vector<D>) -> FieldEval<D> {
        let e = self.eval_patches(x);
        match &self.base {
            None => e,
            Some(b) => {
                let p = b.eval(x);
                FieldEval {
                    value: e.value + p.value,
                    gradient: e.gradient + p.gradient,
                    hessian: e.hessian + p.hessian,
                }
            }
        }
    }

    /// The blend of the patches alone (without [`LocalParams::global_tail`]'s polynomial).
    fn eval_patches(&self, x: &Vector<D>) -> FieldEval<D> {
        let mut n = FieldEval::<D>::zero();
        let mut w = FieldEval::<D>::zero();
        let mut visit = |p: usize, d: Vector<D>| {
            if self.diffuse {
                let wp = weight_value(&d, self.radii[p]);
                if wp <= 0.0 {
                    return;
                }
                let s = self.patches[p].eval(x);
                n.value += wp * s.value;
                n.gradient += s.gradient * wp;
                n.hessian += s.hessian * wp;
                w.value += wp;
                return;
            }
            let (wp, gw, hw) = weight(&d, self.radii[p]);
            if wp <= 0.0 {
                return;
            }
            let s = self.patches[p].eval(x);
            let cross = gw * s.gradient.transpose();
            n.value += wp * s.value;
            n.gradient += s.gradient * wp + gw * s.value;
            n.hessian += s.hessian * wp + cross + cross.transpose() + hw * s.value;
            w.value += wp;
            w.gradient += gw;
            w.hessian += hw;
        };
        for l in &self.levels {
            l.grid
                .for_each_near(&l.centres, x, l.radius, |k, d, _| visit(l.patches[k], d));
        }
        if self.diffuse {
            return self.diffuse_blend(x, n, w.value);
        }
        if w.value <= 0.0 {
            let nearest = self.nearest_patch(x);
            return self.patches[nearest].eval(x);
        }
        let s = n.value / w.value;
        let g = (n.gradient - w.gradient * s) / w.value;
        let cross = g * w.gradient.transpose();
        let h = (n.hessian - cross - cross.transpose() - w.hessian * s) / w.value;
        FieldEval {
            value: s,
            gradient: g,
            hessian: h,
        }
    }

    /// Diffuse blend `n / w`, made to fall back, beyond the patches' reach `delta` from the
    /// interface points, to the linearisation of the nearest patch at its centre
    /// (`tau S + (1 - tau) L`, `tau = 1` within `delta / 2`, a C1 step to 0 at `delta`). A patch's
    /// conic is fitted to data within a few `dx` of the interface; farther out its level sets are
    /// extrapolation (a hyperbola's second branch, a line continued past a corner), which would
    /// put spurious pieces of `C_rbf = C_I` deep inside or outside the drop. The linearisation keeps
    /// the sign of `C - C_I` there.
    fn diffuse_blend(&self, x: &Vector<D>, n: FieldEval<D>, w: f64) -> FieldEval<D> {
        let tau = self.reach_weight(x);
        let blended = (w > 0.0).then(|| FieldEval {
            value: n.value / w,
            gradient: n.gradient / w,
            hessian: n.hessian / w,
        });
        if let (Some(b), true) = (blended, tau >= 1.0) {
            return b;
        }
        let lin = self.nearest_linearisation(x);
        match blended {
            None => lin,
            Some(b) => FieldEval {
                value: tau * b.value + (1.0 - tau) * lin.value,
                gradient: b.gradient * tau + lin.gradient * (1.0 - tau),
                hessian: b.hessian * tau + lin.hessian * (1.0 - tau),
            },
        }
    }

    /// The linearisation at its centre of the patch nearest to `x`, evaluated at `x`: what the
    /// diffuse blend falls back to beyond the patches' reach.
    fn nearest_linearisation(&self, x: &Vector<D>) -> FieldEval<D> {
        let nearest = self.nearest_patch(x);
        let c = self.centres[nearest];
        let e = self.patches[nearest].eval(&c);
        FieldEval {
            value: e.value + e.gradient.dot(&(x - c)),
            gradient: e.gradient,
            hessian: SMatrix::zeros(),
        }
    }

    /// The diffuse blend's share `tau` at `x`: one within half the reach of the interface
    /// points, a C1 step to zero at the reach ([`Self::diffuse_blend`]).
    fn reach_weight(&self, x: &Vector<D>) -> f64 {
        match &self.reach {
            None => 1.0,
            // Most points asked for lie well within the reach, and one interface point within
            // half of it settles `tau`.
            Some((pts, grid, delta)) if grid.any_near(pts, x, 0.5 * delta) => 1.0,
            Some((pts, grid, delta)) => {
                let mut d2 = f64::INFINITY;
                grid.for_each_near(pts, x, *delta, |_, _, r| d2 = d2.min(r));
                let q = ((d2 - 0.5 * delta) / (0.5 * delta)).clamp(0.0, 1.0);
                1.0 - q * q * (3.0 - 2.0 * q)
            }
        }
    }

    /// The patch whose centre is nearest to `x`.
    fn nearest_patch(&self, x: &Vector<D>) -> usize {
        (0..self.centres.len())
            .min_by(|&a, &b| {
                (x - self.centres[a])
                    .norm_squared()
                    .total_cmp(&(x - self.centres[b]).norm_squared())
            })
            .expect("at least one patch")
    }

    /// Blended value only: [`Self::eval`]'s value to the bit, without the derivatives (the
    /// contour of `chi`'s length and the projections ask for nothing else).
    pub fn value(&self, x: &Vector<D>) -> f64 {
        let (mut n, mut w) = (0.0, 0.0);
        for l in &self.levels {
            l.grid.for_each_near(&l.centres, x, l.radius, |k, d, _| {
                let p = l.patches[k];
                let wp = weight_value(&d, self.radii[p]);
                if wp > 0.0 {
                    n += wp * self.patches[p].value(x);
                    w += wp;
                }
            });
        }
        let blend = if self.diffuse {
            self.diffuse_value(x, n, w)
        } else if w <= 0.0 {
            self.patches[self.nearest_patch(x)].value(x)
        } else {
            n / w
        };
        match &self.base {
            None => blend,
            Some(b) => blend + b.value(x),
        }
    }

    /// [`Self::diffuse_blend`]'s value alone.
    fn diffuse_value(&self, x: &Vector<D>, n: f64, w: f64) -> f64 {
        let tau = self.reach_weight(x);
        if w > 0.0 && tau >= 1.0 {
            return n / w;
        }
        let lin = self.nearest_linearisation(x).value;
        if w > 0.0 {
            tau * (n / w) + (1.0 - tau) * lin
        } else {
            lin
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weight_derivatives_match_finite_differences() {
        let d = Vector::<2>::new(0.3, -0.45);
        let (_, g, h) = weight(&d, 1.1);
        let eps = 1e-6;
        for a in 0..2 {
            let mut p = d;
            let mut m = d;
            p[a] += eps;
            m[a] -= eps;
            let (wp, gp, _) = weight(&p, 1.1);
            let (wm, gm, _) = weight(&m, 1.1);
            assert!(((wp - wm) / (2.0 * eps) - g[a]).abs() < 1e-8);
            for b in 0..2 {
                assert!(((gp[b] - gm[b]) / (2.0 * eps) - h[(b, a)]).abs() < 1e-7);
            }
        }
    }
}
