//! Shape-following smoothing: the smoothing length is the largest patch size over which the data
//! contour is a conic to within the lattice noise.
//!
//! With a quadratic tail the heavy-smoothing limit of a fit is the least-squares conic of its data
//! (the algebraic conic fit of the colour values, [`CubicRbf::fit_polynomial`]). That limit is
//! what averages the lattice staircase best, and it is exact for a circle or an ellipse; but a
//! shape that is not a conic (a lobed drop, a square) is replaced by its best conic, which "takes a
//! short cut" (paper Fig. 3). Here the conic is fitted over a hierarchy of scales and used only
//! where it fits:
//!
//! 1. the global conic of all data points;
//! 2. patches of radius `max_radius`, `max_radius / 2`, ... down to `min_radius` (units of `dx`),
//!    centred on data points that no accepted patch covers yet, `spacing * radius` apart. A patch
//!    takes the global conic if that conic's RMS distance from the patch's data points is at most
//!    `tolerance` (in `dx`), else its own least-squares conic if that one fits within `tolerance`;
//!    otherwise, unless conics of half its size fit its data markedly better (the misfit is then
//!    the data's scatter, not the shape: [`DEFAULT_NOISE_RATIO`]), its points go to the next,
//!    smaller, level. On the last level every patch keeps its own conic. An accepted patch covers
//!    the data points within `spacing * radius` of its centre.
//! 3. the accepted patches are blended by Wendland weights of their own radii (a
//!    [`PartitionOfUnity`] with diffuse derivatives), trusted within [`REACH`] of the interface
//!    points only (beyond, the nearest patch's linearisation, so that no spurious level set
//!    appears deep inside or far outside the drop); if every patch took the global conic the
//!    global conic itself is returned.
//!
//! The distance of a data point `x_k` (value `f_k`) from a fit `S` is `(S(x_k) - f_k) / |grad S|`,
//! so the test compares geometry, whatever the slope of the data. Every step is linear in the
//! number of data points (a patch holds a bounded number of them, and a conic fit is `O(n)`).

use super::color::C_INTERFACE;
use super::data_points::{on_level, on_level_points, thin_greedy};
use super::local::PartitionOfUnity;
use super::noise::{DISCREPANCY_FACTOR, estimate_noise};
use super::rbf::{CubicRbf, FieldEval};
use super::spectral::SpectralFit;
use super::{Fit, InterfaceError};
use crate::Vector;
use crate::neighbors::CellGrid;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Scale hierarchy of [`super::SolverKind::Adaptive`]; lengths in units of `dx`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct AdaptiveParams {
    /// Largest RMS distance (units of `dx`) of a patch's data points from the conic it accepts.
    pub tolerance: f64,
    /// Largest distance (units of `dx`) of any of a patch's data points from the conic it accepts.
    pub max_distance: f64,
    /// Radius of the largest patches, below the global fit.
    pub max_radius: f64,
    /// Radius of the smallest patches (the last level; its patches are always accepted).
    pub min_radius: f64,
    /// Patch-centre spacing over the patch radius (in `(0, 1)`).
    pub spacing: f64,
    /// Smoothing of a patch's own fit (scaled coordinates): infinite for the least-squares conic,
    /// finite for a cubic RBF with a quadratic tail ([`CubicRbf::fit_poly`]).
    pub patch_rho: f64,
    /// Largest ratio of a patch's RMS misfit to that of the conics of its half-size sub-patches
    /// at which the misfit is taken for the data's scatter rather than for the shape (see
    /// [`DEFAULT_NOISE_RATIO`]); infinite to refine on the tolerance alone.
    pub noise_ratio: f64,
    /// Correct the global conic of a closed 2D interface by a Fourier series of its residual
    /// ([`SpectralFit`]) where the conic fits the data, and use that series instead of the
    /// patches where it fits the data as well as small conics do.
    #[serde(default = "series_default")]
    pub series: bool,
}

impl Default for AdaptiveParams {
    fn default() -> Self {
        Self {
            tolerance: DEFAULT_TOLERANCE,
            max_distance: DEFAULT_MAX_DISTANCE,
            max_radius: 32.0,
            min_radius: 4.0,
            spacing: 0.5,
            patch_rho: f64::INFINITY,
            noise_ratio: DEFAULT_NOISE_RATIO,
            series: true,
        }
    }
}

fn series_default() -> bool {
    true
}

/// Default [`AdaptiveParams::tolerance`] in `dx`. The `C_sph = C_I` contour of a lattice circle
/// scatters about the circle by 0.13-0.17 dx RMS (R/dx 10-160, h = dx; 0.38 dx at most), more at
/// larger R: at 0.2 the global conic is refused on windows of the R/dx 320 circle (and patches
/// then give 139%); at 0.25 every circle and the ellipse keep it, while the lobed drop and the
/// square, whose conics miss by dx, are refined.
pub const DEFAULT_TOLERANCE: f64 = 0.25;

/// Default [`AdaptiveParams::max_distance`] in `dx`: rejects a conic that cuts a corner (the square's
/// contour stays within 0.12 dx of the particle set's boundary with it, 0.37 dx without).
pub const DEFAULT_MAX_DISTANCE: f64 = 0.5;

/// Default [`AdaptiveParams::noise_ratio`]. A patch of 16 dx or more (at most half of its
/// interface) whose conics, the global one and its own, both miss its data by more than the
/// tolerance is refined only where conics of half its size fit its data better by more than this
/// ratio of RMS distances; otherwise the misfit is the scatter of the data, not the shape, and the
/// patch keeps the global conic, or else its own, where that lies within twice the tolerance
/// (the guards: `NOISE_MAX`, `MIN_SUB_RADIUS`, `MAX_SHARE` in this module). On lattice and Poisson-disc
/// circles and ellipses (R/dx 10 to 80, ellipses 2:1 and 3:1) the global conic misses the data of
/// a patch of 16 dx by 1.0-1.63 times what its half-size conics do; on lobed drops, Cassini ovals
/// and rounded rectangles by 1.8-40 times. A disordered particle set's interface wanders about
/// the shape over more than the 4 dx the scatter estimate ([`estimate_noise`]) sees: without this
/// test the global conic is refused on half the windows of a Poisson-disc circle of R/dx 80, and
/// the 4 dx patches left give it 61% RMS curvature error (536% at worst); with it 2.4% (11.6%).
/// `docs/validation/reconstruction.md` has the measurements.
pub const DEFAULT_NOISE_RATIO: f64 = 1.5;

/// How far (in tolerances) a fit kept by the [`AdaptiveParams::noise_ratio`] test may miss a
/// patch's data (RMS).
const NOISE_REACH: f64 = 2.0;

/// How far (in RMS distances of the half-size conics, and at least `max_distance`) any data point
/// of a patch may lie from a fit kept by the [`AdaptiveParams::noise_ratio`] test. Scatter puts
/// few points beyond four RMS; a conic that cuts a corner misses the corner's points by more
/// (the square droplet's first step: 0.73-0.89 dx against half-size conics of 0.11-0.13 dx RMS),
/// and without this bound the test kept such conics and moved the square droplet's
/// kinetic-energy history by 7.5% of its peak.
const NOISE_MAX: f64 = 4.0;

/// Smallest sub-patch radius (units of `dx`) of the [`AdaptiveParams::noise_ratio`] test: below
/// it the half-size conics follow the lattice staircase (on the circles and ellipses their ratio
/// to the global conic spreads over 1.1-3.3 at 8 dx, against 1.0-1.6 at 16 dx).
const MIN_SUB_RADIUS: f64 = 8.0;

/// Largest share of an interface's tested points that a patch of the
/// [`AdaptiveParams::noise_ratio`] test may hold. A patch over most of a small interface has no
/// context of its own (its conic is the global one), and there the half-size conics are the only
/// local view: on the images of a wall that a sessile drop of 120 or 150 degrees is mirrored in,
/// whose kink at the wall no conic fits, they read the kink as scatter (the sessile study's
/// settled pressure at 120 degrees 5.0% from `sigma / R` against 3.0%).
const MAX_SHARE: f64 = 0.5;

/// Most data points a patch's own conic is fitted to. The patches of a 2D interface stay below
/// it (a patch of 32 dx holds about 400 points at the solver's spacing); those of a 3D surface
/// hold up to `r^2` times more, and with every data point the large patches of a shape that no
/// conic fits cost more than the rest of the reconstruction.
pub const MAX_FIT_POINTS: usize = 1000;

/// How far (units of `dx`) from the interface points the patch conics are trusted; band
/// particles lie within about 1.5 dx of the interface, inside the untouched `REACH / 2`.
pub const REACH: f64 = 3.0;

fn distance<const D: usize>(fit: &CubicRbf<D>, x: &Vector<D>, f: f64, scale: f64) -> f64 {
    distance_of(&fit.eval(x), f, scale)
}

/// The distance (units of `scale`) of a data point valued `f` from the level set through it of
/// a field evaluated there as `e`; infinite where the field has no slope.
fn distance_of<const D: usize>(e: &FieldEval<D>, f: f64, scale: f64) -> f64 {
    let g = e.gradient.norm();
    if g > 0.0 && g.is_finite() {
        (e.value - f) / (g * scale)
    } else {
        f64::INFINITY
    }
}

/// Whether distances `d` pass: RMS at most `tol` and none above `max`.
fn passes(d: impl Iterator<Item = f64>, tol: f64, max: f64) -> bool {
    let (mut s, mut n) = (0.0, 0usize);
    for v in d {
        if v.is_nan() || v.abs() > max {
            return false;
        }
        s += v * v;
        n += 1;
    }
    n > 0 && (s / n as f64).sqrt() <= tol
}

/// RMS of `d`; infinite when it is empty or holds a NaN.
fn rms(d: impl Iterator<Item = f64>) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for v in d {
        s += v * v;
        n += 1;
    }
    if n == 0 || s.is_nan() {
        f64::INFINITY
    } else {
        (s / n as f64).sqrt()
    }
}

/// The data points among `idx` (and their values) that a patch's own fit is made of. A large
/// patch of a surface in 3D holds thousands of points; its fit is made of every `stride`-th group
/// of three (a normal triple), at most about [`MAX_FIT_POINTS`], and tested on them all.
fn fitted_points<const D: usize>(
    points: &[Vector<D>],
    values: &[f64],
    idx: &[usize],
) -> (Vec<Vector<D>>, Vec<f64>) {
    let stride = idx.len().div_ceil(MAX_FIT_POINTS);
    idx.iter()
        .filter(|&&k| (k / 3) % stride == 0)
        .map(|&k| (points[k], values[k]))
        .unzip()
}

/// The least-squares conic of the data points `idx` ([`fitted_points`]), centred at `centre`.
fn patch_conic<const D: usize>(
    points: &[Vector<D>],
    values: &[f64],
    idx: &[usize],
    centre: Vector<D>,
    scale: f64,
    degree: usize,
) -> Option<CubicRbf<D>> {
    let (pts, vals) = fitted_points(points, values, idx);
    CubicRbf::fit_polynomial(&pts, &vals, centre, scale, degree).ok()
}

/// RMS distance of the tested data points among `idx` from the conics of sub-patches of radius
/// `r` (centres `spacing * r` apart, each fitted to the points of `idx` within `r`), each point
/// measured against the conic of its nearest sub-patch centre.
#[allow(clippy::too_many_arguments)]
fn sub_patch_rms<const D: usize>(
    points: &[Vector<D>],
    values: &[f64],
    tested: &[bool],
    idx: &[usize],
    r: f64,
    spacing: f64,
    scale: f64,
    degree: usize,
) -> f64 {
    let centres = thin(points, idx, spacing * r);
    let fits: Vec<Option<CubicRbf<D>>> = centres
        .iter()
        .map(|&c| {
            let sub: Vec<usize> = idx
                .iter()
                .copied()
                .filter(|&k| (points[k] - points[c]).norm() <= r)
                .collect();
            patch_conic(points, values, &sub, points[c], scale, degree)
        })
        .collect();
    rms(idx.iter().filter(|&&k| tested[k]).map(|&k| {
        let nearest = (0..centres.len())
            .min_by(|&a, &b| {
                let da = (points[centres[a]] - points[k]).norm_squared();
                let db = (points[centres[b]] - points[k]).norm_squared();
                da.total_cmp(&db)
            })
            .expect("a patch holds its own centre");
        fits[nearest]
            .as_ref()
            .map_or(f64::INFINITY, |f| distance(f, &points[k], values[k], scale))
    }))
}

/// A patch's data points (`idx` into `points`, `values`), with the points its fits are tested on
/// and the number of such points on its interface.
struct Patch<'a, const D: usize> {
    points: &'a [Vector<D>],
    values: &'a [f64],
    tested: &'a [bool],
    idx: &'a [usize],
    n_tested: usize,
}

impl<const D: usize> Patch<'_, D> {
    fn tested(&self) -> impl Iterator<Item = usize> + '_ {
        self.idx.iter().copied().filter(|&k| self.tested[k])
    }

    /// The [`AdaptiveParams::noise_ratio`] test on a patch that neither the global conic (its
    /// distances `d_global`) nor its own conic `own` fits within the tolerance: `Some(false)` to
    /// keep the global conic, `Some(true)` its own, `None` to refine. `r_sub` is the radius of
    /// the half-size sub-patches.
    fn keeps_for_scatter(
        &self,
        d_global: &[f64],
        own: &CubicRbf<D>,
        r_sub: f64,
        scale: f64,
        degree: usize,
        ap: &AdaptiveParams,
    ) -> Option<bool> {
        if self.tested().count() as f64 > MAX_SHARE * self.n_tested as f64 {
            return None;
        }
        let (points, values) = (self.points, self.values);
        let rms_sub = sub_patch_rms(
            points,
            values,
            self.tested,
            self.idx,
            r_sub,
            ap.spacing,
            scale,
            degree,
        );
        if rms_sub > ap.tolerance {
            return None;
        }
        let d_own = |k: usize| distance(own, &points[k], values[k], scale);
        let max_d = ap.max_distance.max(NOISE_MAX * rms_sub);
        let rms_bound = (ap.noise_ratio * rms_sub).min(NOISE_REACH * ap.tolerance);
        let kept = |d: &dyn Fn(usize) -> f64| passes(self.tested().map(d), rms_bound, max_d);
        if kept(&|k| d_global[k]) {
            Some(false)
        } else if kept(&d_own) {
            Some(true)
        } else {
            None
        }
    }
}

/// The Fourier-series correction of the global conic of a closed 2D interface
/// ([`SpectralFit`], [`AdaptiveParams::series`]).
struct Series<'a, const D: usize> {
    points: &'a [Vector<D>],
    values: &'a [f64],
    tested: &'a [bool],
    global: &'a CubicRbf<D>,
    scale: f64,
    degree: usize,
}

impl<const D: usize> Series<'_, D> {
    /// The series of the tested points, with `floor` (units of `dx`) for the smallest amplitude
    /// of a mode kept. Where the global conic fits every patch it is added as it is (on a
    /// disordered set with the tolerance for `floor`, so that the long waves of its scatter are
    /// not taken for the shape).
    fn fit(&self, floor: f64) -> Option<SpectralFit<D>> {
        let on: Vec<Vector<D>> = self.tested().map(|k| self.points[k]).collect();
        SpectralFit::fit(self.global, &on, C_INTERFACE, self.scale, floor)
    }

    fn tested(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.points.len()).filter(|&k| self.tested[k])
    }

    /// Where the global conic does not fit: the series if it lies within the tolerance of the
    /// data, no point beyond [`NOISE_MAX`] times its RMS distance (or `max_distance`), and the
    /// conics of patches of [`MIN_SUB_RADIUS`] fit the data no better than [`SERIES_RATIO`]
    /// times less (else the shape has detail the series lacks: a corner, a waist).
    fn instead_of_patches(&self, ap: &AdaptiveParams) -> Option<SpectralFit<D>> {
        let fit = self.fit(0.0)?;
        let (points, values, scale) = (self.points, self.values, self.scale);
        let d: Vec<f64> = self
            .tested()
            .map(|k| distance_of(&fit.eval(&points[k]), values[k], scale))
            .collect();
        let r = rms(d.iter().copied());
        if !passes(
            d.into_iter(),
            ap.tolerance,
            ap.max_distance.max(NOISE_MAX * r),
        ) {
            return None;
        }
        let all: Vec<usize> = (0..points.len()).collect();
        let r_sub = sub_patch_rms(
            points,
            values,
            self.tested,
            &all,
            MIN_SUB_RADIUS * scale,
            ap.spacing,
            scale,
            self.degree,
        );
        (r <= SERIES_RATIO * r_sub).then_some(fit)
    }
}

/// Largest ratio of the RMS distance of the data from the series ([`Series::instead_of_patches`])
/// to that from conics of patches of [`MIN_SUB_RADIUS`]. On lobed drops (m = 3 to 6), lattice,
/// jittered and Poisson-disc, it is 0.93-1.34; on rounded squares and rectangles (flat sides,
/// corners of 8 dx) 1.45-1.91 and on Cassini ovals 8.5-25, where the series misses the shape.
const SERIES_RATIO: f64 = 1.4;

/// Indices of `candidates` at least `min_dist` apart (greedy, in the given order).
fn thin<const D: usize>(points: &[Vector<D>], candidates: &[usize], min_dist: f64) -> Vec<usize> {
    let sub: Vec<Vector<D>> = candidates.iter().map(|&k| points[k]).collect();
    thin_greedy(&sub, min_dist, min_dist)
        .into_iter()
        .map(|i| candidates[i])
        .collect()
}

/// The tolerances of `ap` raised to the scatter of the data where it exceeds them: when
/// [`DISCREPANCY_FACTOR`] times the scatter the interface points show about a smooth interface
/// ([`estimate_noise`]) is above `tolerance`, it becomes the tolerance and `max_distance` three
/// times that (a point of a disordered set may lie three RMS from the curve).
///
/// The fixed tolerances are set by the lattice staircase (scatter 0.10-0.134 dx, times 1.8 below
/// 0.25 dx, so lattice sets keep them, and with them the square's corners). A disordered particle set scatters more: on a Poisson-disc
/// filling at the lattice density its points miss even the exact conic of a circle by more than
/// 0.5 dx, the global conic is refused, and the 4 dx patches left give 35% (R/dx 20) and 87%
/// (R/dx 40) curvature error on circles; following the scatter they take the conic (0.23%, 0.65%).
fn follow_the_scatter<const D: usize>(
    points: &[Vector<D>],
    values: &[f64],
    scale: f64,
    ap: AdaptiveParams,
) -> AdaptiveParams {
    let on = on_level_points(points, values);
    let Some(scatter) = estimate_noise(&on, scale) else {
        return ap;
    };
    let tolerance = DISCREPANCY_FACTOR * scatter;
    if tolerance <= ap.tolerance {
        return ap;
    }
    AdaptiveParams {
        tolerance,
        max_distance: ap.max_distance.max(3.0 * tolerance),
        ..ap
    }
}

/// Fits the scale hierarchy described in the module docs.
pub(crate) fn fit_adaptive<const D: usize>(
    points: &[Vector<D>],
    values: &[f64],
    scale: f64,
    ap: AdaptiveParams,
    degree: usize,
) -> Result<Fit<D>, InterfaceError> {
    let bad = |name, value, allowed| InterfaceError::InvalidParameter {
        name,
        value,
        allowed,
    };
    if !(ap.tolerance >= 0.0 && ap.tolerance.is_finite()) {
        return Err(bad(
            "adaptive.tolerance",
            ap.tolerance,
            ">= 0 (units of dx)",
        ));
    }
    if ap.max_distance.is_nan() || ap.max_distance < 0.0 {
        return Err(bad(
            "adaptive.max_distance",
            ap.max_distance,
            ">= 0 (units of dx)",
        ));
    }
    if !(ap.min_radius > 0.0 && ap.max_radius >= ap.min_radius && ap.max_radius.is_finite()) {
        return Err(bad(
            "adaptive.min_radius",
            ap.min_radius,
            "> 0 and <= max_radius (units of dx)",
        ));
    }
    if !(ap.spacing > 0.0 && ap.spacing < 1.0) {
        return Err(bad("adaptive.spacing", ap.spacing, "in (0, 1)"));
    }
    let m = points.len();
    let given_tolerance = ap.tolerance;
    let ap = follow_the_scatter(points, values, scale, ap);
    let disordered = ap.tolerance > given_tolerance;
    let origin = points.iter().sum::<Vector<D>>() / m.max(1) as f64;
    let global = CubicRbf::fit_polynomial(points, values, origin, scale, degree)?;
    // The distance test uses the points on the interface level when there are such points (the
    // centres of the normal triples): the least-squares conic of lattice data has a smaller slope
    // than the data (the contour points scatter by about 0.15 dx across the interface, which
    // attenuates the fitted slope), so the off-level points sit at a spurious distance from
    // their level sets.
    let on_level: Vec<bool> = values.iter().map(|&f| on_level(f)).collect();
    let n_on = on_level.iter().filter(|&&b| b).count();
    let tested: Vec<bool> = if 10 * n_on >= m {
        on_level
    } else {
        vec![true; m]
    };
    let n_tested = tested.iter().filter(|&&b| b).count();
    let d_global: Vec<f64> = points
        .par_iter()
        .zip(values)
        .map(|(x, &f)| distance(&global, x, f, scale))
        .collect();

    let mut radii = vec![ap.max_radius];
    while radii[radii.len() - 1] * 0.5 > ap.min_radius * (1.0 + 1e-9) {
        let r = radii[radii.len() - 1] * 0.5;
        radii.push(r);
    }
    if radii[radii.len() - 1] > ap.min_radius {
        radii.push(ap.min_radius);
    }

    let mut covered = vec![false; m];
    let mut patches: Vec<(Vector<D>, f64, CubicRbf<D>)> = Vec::new();
    let mut all_global = true;
    for (level, &r_dx) in radii.iter().enumerate() {
        let last = level + 1 == radii.len();
        let uncovered: Vec<usize> = (0..m).filter(|&k| !covered[k]).collect();
        if uncovered.is_empty() {
            break;
        }
        let r = r_dx * scale;
        let step = ap.spacing * r;
        let centres = thin(points, &uncovered, step);
        let grid = CellGrid::new(points, r);
        let accepted: Vec<(usize, Option<CubicRbf<D>>)> = centres
            .par_iter()
            .filter_map(|&c| {
                let mut idx = Vec::new();
                grid.for_each_near(points, &points[c], r, |j, _, _| idx.push(j));
                let global_ok = passes(
                    idx.iter().filter(|&&k| tested[k]).map(|&k| d_global[k]),
                    ap.tolerance,
                    ap.max_distance,
                );
                if global_ok {
                    return Some((c, None));
                }
                let own = if ap.patch_rho.is_finite() {
                    let (pts, vals) = fitted_points(points, values, &idx);
                    CubicRbf::fit_poly(
                        &pts,
                        &vals,
                        points[c],
                        scale,
                        super::RhoChoice::Fixed(ap.patch_rho),
                        degree,
                    )
                    .ok()
                } else {
                    patch_conic(points, values, &idx, points[c], scale, degree)
                }?;
                let d_own = |k: usize| distance(&own, &points[k], values[k], scale);
                let fits = passes(
                    idx.iter().filter(|&&k| tested[k]).map(|&k| d_own(k)),
                    ap.tolerance,
                    ap.max_distance,
                );
                if last || fits {
                    return Some((c, Some(own)));
                }
                if !ap.noise_ratio.is_finite() || 0.5 * r_dx < MIN_SUB_RADIUS {
                    return None;
                }
                let patch = Patch {
                    points,
                    values,
                    tested: &tested,
                    idx: &idx,
                    n_tested,
                };
                patch
                    .keeps_for_scatter(&d_global, &own, 0.5 * r, scale, degree, &ap)
                    .map(|keep_own| (c, keep_own.then_some(own)))
            })
            .collect();
        let cgrid = CellGrid::new(points, step);
        for (c, own) in accepted {
            cgrid.for_each_near(points, &points[c], step, |j, _, _| covered[j] = true);
            all_global &= own.is_none();
            patches.push((points[c], r, own.unwrap_or_else(|| global.clone())));
        }
    }
    if ap.series {
        let series = Series {
            points,
            values,
            tested: &tested,
            global: &global,
            scale,
            degree,
        };
        let fit = if all_global || patches.is_empty() {
            series.fit(if disordered { ap.tolerance } else { 0.0 })
        } else {
            series.instead_of_patches(&ap)
        };
        if let Some(f) = fit {
            return Ok(Fit::Spectral(Box::new(f)));
        }
    }
    if all_global || patches.is_empty() {
        return Ok(Fit::Global(global));
    }
    let interface: Vec<Vector<D>> = (0..m).filter(|&k| tested[k]).map(|k| points[k]).collect();
    Ok(Fit::Local(PartitionOfUnity::from_patches(
        patches,
        interface,
        REACH * scale,
    )))
}
