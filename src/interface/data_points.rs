//! Where the RBF data points go and which colour values they carry (paper Section IV-A).

use super::InterfaceError;
use super::color::{C_INTERFACE, ColorSampler};
use crate::Vector;
use crate::neighbors::CellGrid;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Data-point placement for the RBF fit.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Placement {
    /// The paper's placement (Section IV-A): `C_sph` on a grid `refine` times finer than `dx`,
    /// keeping nodes with `|C_sph - C_I| < 1.5 |grad C_sph| dx / refine`, i.e. about three nodes
    /// on any line across the interface.
    Grid { refine: usize },
    /// Points on the `C_sph = C_I` contour at a tangential spacing of `tangential_spacing * dx`
    /// (a minimum distance; Newton-projected seeds thinned greedily), each with two more points at
    /// `+-offset * dx` along the colour gradient carrying their sampled `C_sph`.
    Normal {
        tangential_spacing: f64,
        offset: f64,
        /// Off-contour values: sampled `C_sph` (`true`), or `C_I -+ offset * dx * g0` with one
        /// slope `g0` (the mean `|grad C_sph|` on the contour) for every triple (`false`), which
        /// keeps slope variations of `C_sph` along the interface out of the data.
        sampled_values: bool,
    },
}

/// Default: tangential spacing 1 dx, offset 0.5 dx, off-contour values `C_I -+ offset dx g0`. At
/// 0.5 dx rather than 0.1 dx the linear colour profile the off points impose reaches half a
/// spacing either side, which keeps a local conic from bending back (a hyperbola's second branch)
/// within that distance: the square's contour stays within 0.12 dx of the particle set's boundary
/// (2.25 dx with 0.1). Circles and the ellipse change by at most 0.08% of curvature.
impl Default for Placement {
    fn default() -> Self {
        Placement::Normal {
            tangential_spacing: 1.0,
            offset: 0.5,
            sampled_values: false,
        }
    }
}

/// Whether a data value is the interface level itself (the centre of a normal triple, placed on
/// `C_sph = C_I` and given `C_I` exactly).
pub(crate) fn on_level(value: f64) -> bool {
    (value - C_INTERFACE).abs() < 1e-12
}

/// The data points whose values are on the interface level ([`on_level`]).
pub(crate) fn on_level_points<const D: usize>(
    points: &[Vector<D>],
    values: &[f64],
) -> Vec<Vector<D>> {
    points
        .iter()
        .zip(values)
        .filter(|(_, v)| on_level(**v))
        .map(|(x, _)| *x)
        .collect()
}

/// Data points and their values.
pub(crate) struct DataPoints<const D: usize> {
    pub points: Vec<Vector<D>>,
    pub values: Vec<f64>,
}

/// The data points of `placement`; `colour` is `C_sph` and its gradient at each of `positions`.
pub(crate) fn place<const D: usize>(
    sampler: &ColorSampler<'_, D>,
    positions: &[Vector<D>],
    colour: (&[f64], &[Vector<D>]),
    spacing: f64,
    placement: Placement,
) -> Result<DataPoints<D>, InterfaceError> {
    let dp = match placement {
        Placement::Grid { refine } => {
            if refine == 0 {
                return Err(InterfaceError::InvalidParameter {
                    name: "placement.refine",
                    value: 0.0,
                    allowed: ">= 1",
                });
            }
            grid_points(sampler, positions, spacing, refine)
        }
        Placement::Normal {
            tangential_spacing,
            offset,
            sampled_values,
        } => {
            if !(tangential_spacing > 0.0 && tangential_spacing.is_finite()) {
                return Err(InterfaceError::InvalidParameter {
                    name: "placement.tangential_spacing",
                    value: tangential_spacing,
                    allowed: "> 0 (units of dx)",
                });
            }
            if !(offset > 0.0 && offset < 1.0) {
                return Err(InterfaceError::InvalidParameter {
                    name: "placement.offset",
                    value: offset,
                    allowed: "in (0, 1) (units of dx)",
                });
            }
            normal_triples(
                sampler,
                positions,
                colour,
                spacing,
                tangential_spacing,
                offset,
                sampled_values,
            )
        }
    };
    if dp.points.is_empty() {
        return Err(InterfaceError::NoInterface);
    }
    Ok(dp)
}

fn grid_points<const D: usize>(
    sampler: &ColorSampler<'_, D>,
    positions: &[Vector<D>],
    spacing: f64,
    refine: usize,
) -> DataPoints<D> {
    let step = spacing / refine as f64;
    let pad = sampler_support(sampler);
    let mut lo = Vector::<D>::repeat(f64::INFINITY);
    let mut hi = Vector::<D>::repeat(f64::NEG_INFINITY);
    for p in positions {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    lo -= Vector::repeat(pad);
    hi += Vector::repeat(pad);
    let mut n = [0usize; D];
    for a in 0..D {
        n[a] = ((hi[a] - lo[a]) / step).ceil() as usize + 1;
    }
    let total: usize = n.iter().product();
    let found: Vec<(Vector<D>, f64)> = (0..total)
        .into_par_iter()
        .filter_map(|mut id| {
            let mut x = lo;
            for a in 0..D {
                x[a] += (id % n[a]) as f64 * step;
                id /= n[a];
            }
            let (c, g) = sampler.value_and_gradient(&x);
            ((c - C_INTERFACE).abs() < 1.5 * g.norm() * step).then_some((x, c))
        })
        .collect();
    DataPoints {
        points: found.iter().map(|f| f.0).collect(),
        values: found.iter().map(|f| f.1).collect(),
    }
}

fn sampler_support<const D: usize>(sampler: &ColorSampler<'_, D>) -> f64 {
    use crate::kernel::Kernel;
    sampler.kernel().support()
}

/// Points on the `C_sph = C_I` contour at least `spacing * tangential` apart (paper Section IV-A's
/// suggested tangential coarsening), for [`Placement::Normal`], each with the colour gradient
/// there; `colour` is `C_sph` and its gradient at each of `positions`. In 3D the seeds lie on
/// the tangent planes ([`tangent_seeded_points`]); in 2D they fill each surface particle's cell
/// ([`cell_seeded_points`]).
///
/// 2D keeps the cell seeds, though at the solver's spacing (16 seeds a surface particle) they
/// are half of its reconstruction (3.0 of 5.7 ms on the square droplet, one thread; 0.55 ms with
/// the tangent seeds). The tangent seeds give the 2D shapes the same curvature within the
/// lattice's scatter, but they move the no-slip sessile drop of 60 degrees from 59.9 to 63.0
/// degrees and its pressure from 1.03 to 0.91 `sigma / R` (`tests/wetting.rs`).
pub(crate) fn contour_points<const D: usize>(
    sampler: &ColorSampler<'_, D>,
    positions: &[Vector<D>],
    colour: (&[f64], &[Vector<D>]),
    spacing: f64,
    tangential: f64,
) -> Vec<(Vector<D>, Vector<D>)> {
    if D >= 3 {
        return tangent_seeded_points(sampler, positions, colour, spacing, tangential);
    }
    cell_seeded_points(sampler, positions, colour, spacing, tangential)
        .into_par_iter()
        .map(|x| (x, sampler.value_and_gradient(&x).1))
        .collect()
}

/// The contour points of seeds on a sub-lattice of each surface particle's cell, fine enough
/// that the projected seeds are denser than the target spacing even where the interface is
/// aligned with the lattice (there every particle of a lattice column projects to the same
/// contour point); every seed is projected.
fn cell_seeded_points<const D: usize>(
    sampler: &ColorSampler<'_, D>,
    positions: &[Vector<D>],
    colour: (&[f64], &[Vector<D>]),
    spacing: f64,
    tangential: f64,
) -> Vec<Vector<D>> {
    let k = ((2.0 / tangential).ceil() as usize).max(2);
    let sub = spacing / k as f64;
    let per_particle = k.pow(D as u32);
    let h = crate::kernel::Kernel::h(sampler.kernel());
    let mut candidates: Vec<Vector<D>> = positions
        .par_iter()
        .zip(colour.0)
        .zip(colour.1)
        .filter(|((_, c), g)| is_surface(**c, g, h))
        .map(|((p, _), _)| p)
        .flat_map_iter(|p| {
            (0..per_particle).filter_map(move |mut id| {
                let mut x = *p;
                for a in 0..D {
                    x[a] += ((id % k) as f64 + 0.5) * sub - 0.5 * spacing;
                    id /= k;
                }
                sampler.project(&x, C_INTERFACE, 3.0 * spacing)
            })
        })
        .collect();
    candidates.sort_by(lexicographic);
    let min_dist = tangential * spacing;
    thin_greedy(&candidates, min_dist, min_dist)
        .into_iter()
        .map(|i| candidates[i])
        .collect()
}

/// The contour points of seeds on the tangent planes, each with the colour gradient its last
/// Newton step was taken with (less than `1e-10 h` from the point once the iteration has
/// converged).
///
/// Each surface particle is first projected onto the contour along the colour gradient (its
/// foot, from its own colour, so the first Newton step costs no sampling). The particles of a
/// column across the interface share a foot, so the feet are merged within a fraction of the
/// seed spacing. Each foot's tangent plane is then seeded, over the shadow of a particle's cell,
/// on a sub-lattice fine enough that the seeds are denser than the target spacing; the seeds are
/// thinned to that spacing and only the ones kept are projected.
///
/// Seeding the tangent plane rather than the particle's whole cell makes the seeds per particle
/// `k^(D-1)` rather than `k^D`, each starting within a curvature term of the contour. Against
/// seeding and projecting the whole cell (64 seeds a particle in 3D at the solver's spacing) the
/// curvature is the same to 0.01% of `|kappa|` on spheres and a 2:1:1 ellipsoid and within the
/// lattice's scatter on the 2D shapes, and the placement is 7-20 times cheaper in 3D.
fn tangent_seeded_points<const D: usize>(
    sampler: &ColorSampler<'_, D>,
    positions: &[Vector<D>],
    colour: (&[f64], &[Vector<D>]),
    spacing: f64,
    tangential: f64,
) -> Vec<(Vector<D>, Vector<D>)> {
    let k = ((2.0 / tangential).ceil() as usize).max(2);
    let sub = spacing / k as f64;
    let h = crate::kernel::Kernel::h(sampler.kernel());
    let reach = 3.0 * spacing;
    let mut feet: Vec<(Vector<D>, Vector<D>)> = positions
        .par_iter()
        .zip(colour.0)
        .zip(colour.1)
        // A particle whose first Newton step already leaves the reach (the interior of a
        // disordered set, where the colour ripples below one with a small gradient) is not
        // projected: its projection would be refused after a few steps.
        .filter(|((_, c), g)| is_surface(**c, g, h) && (**c - C_INTERFACE).abs() < reach * g.norm())
        .filter_map(|((p, c), g)| sampler.project_from(p, Some((*c, *g)), C_INTERFACE, reach))
        .collect();
    feet.sort_by(|a, b| lexicographic(&a.0, &b.0));
    let foot_points: Vec<Vector<D>> = feet.iter().map(|f| f.0).collect();
    let unique = thin_greedy(&foot_points, 0.5 * sub, spacing);
    let mut seeds: Vec<Vector<D>> = unique
        .par_iter()
        .flat_map_iter(|&i| {
            let (foot, g) = feet[i];
            let basis = tangent_basis(&g);
            // The seeds cover the shadow of the particle's cell on the tangent plane, so that
            // an oblique interface is covered as the whole cell's seeds covered it: along `t`
            // the cell of side `dx` spans `dx sum_a |t_a|`.
            let counts: Vec<usize> = basis
                .iter()
                .map(|t| ((t.abs().sum() * spacing / sub - 1e-9).ceil() as usize).max(1))
                .collect();
            let total: usize = counts.iter().product();
            let basis_counts: Vec<(Vector<D>, usize)> = basis.into_iter().zip(counts).collect();
            (0..total).map(move |mut id| {
                let mut x = foot;
                for (t, n) in &basis_counts {
                    x += t * (((id % n) as f64 + 0.5 - 0.5 * *n as f64) * sub);
                    id /= n;
                }
                x
            })
        })
        .collect();
    // A seed lies within a curvature term of the contour and projects almost along the normal,
    // so the seeds are thinned to the data points' spacing before they are projected, and only
    // those left are projected; a second sweep then removes the near pairs the projection makes
    // (seeds of neighbouring feet at different heights that project to nearly one point).
    let min_dist = tangential * spacing;
    seeds.par_sort_unstable_by(lexicographic);
    let mut candidates: Vec<(Vector<D>, Vector<D>)> =
        thin_greedy(&seeds, (1.0 - TIE_MARGIN) * min_dist, min_dist)
            .par_iter()
            .filter_map(|&i| sampler.project_from(&seeds[i], None, C_INTERFACE, reach))
            .collect();
    candidates.par_sort_unstable_by(|a, b| lexicographic(&a.0, &b.0));
    let points: Vec<Vector<D>> = candidates.iter().map(|c| c.0).collect();
    let kept = thin_greedy(&points, SEED_THINNING * min_dist, min_dist);
    kept.into_iter().map(|i| candidates[i]).collect()
}

/// On a face along the lattice the seeds lie a sub-lattice step apart and the data points'
/// spacing is a whole number of steps, so seeds exactly that far apart are kept: thinned at the
/// spacing itself, rounding would keep some of those pairs and drop others (the square's contour
/// then strays 2.5 dx at dx = 6.25e-5 and not at dx = 1).
const TIE_MARGIN: f64 = 1e-6;

/// The projected seeds are thinned to this fraction of the data points' spacing: far enough
/// below it that the spacing the seeds were thinned to survives the projection.
const SEED_THINNING: f64 = 0.9;

/// A surface particle is one with colour below one or a steep colour gradient: when the surface
/// row is compressed its colour can exceed one, but its gradient stays large.
fn is_surface<const D: usize>(c: f64, g: &Vector<D>, h: f64) -> bool {
    c < 0.98 || g.norm() * h > 0.1
}

/// The lexicographic order of two points, by `total_cmp` of their coordinates.
pub(crate) fn lexicographic<const D: usize>(a: &Vector<D>, b: &Vector<D>) -> std::cmp::Ordering {
    a.iter()
        .zip(b.iter())
        .map(|(x, y)| x.total_cmp(y))
        .find(|o| o.is_ne())
        .unwrap_or(std::cmp::Ordering::Equal)
}

/// Indices of `points` kept by a greedy sweep that drops every point within `min_dist` of one
/// kept before it. In lexicographic order the sweep walks along the interface rather than at
/// random, which keeps the kept spacing close to the minimum distance.
/// `cell` (at least `min_dist`) sizes the search grid, which covers the points' bounding box.
pub(crate) fn thin_greedy<const D: usize>(
    points: &[Vector<D>],
    min_dist: f64,
    cell: f64,
) -> Vec<usize> {
    let grid = CellGrid::new(points, cell.max(min_dist));
    let mut suppressed = vec![false; points.len()];
    let mut kept = Vec::new();
    for i in 0..points.len() {
        if suppressed[i] {
            continue;
        }
        kept.push(i);
        grid.for_each_near(points, &points[i], min_dist, |j, _, _| suppressed[j] = true);
    }
    kept
}

/// `D - 1` orthonormal vectors perpendicular to `g` (which must not vanish): the coordinate
/// axes least aligned with `g`, orthogonalised.
fn tangent_basis<const D: usize>(g: &Vector<D>) -> Vec<Vector<D>> {
    let n = g.normalize();
    let mut axes: Vec<usize> = (0..D).collect();
    axes.sort_by(|&a, &b| n[a].abs().total_cmp(&n[b].abs()));
    let mut basis: Vec<Vector<D>> = Vec::with_capacity(D - 1);
    for &a in &axes[..D - 1] {
        let mut t = Vector::<D>::zeros();
        t[a] = 1.0;
        t -= n * n.dot(&t);
        for b in &basis {
            t -= b * b.dot(&t);
        }
        basis.push(t.normalize());
    }
    basis
}

fn normal_triples<const D: usize>(
    sampler: &ColorSampler<'_, D>,
    positions: &[Vector<D>],
    colour: (&[f64], &[Vector<D>]),
    spacing: f64,
    tangential: f64,
    offset: f64,
    sampled_values: bool,
) -> DataPoints<D> {
    let (centres, grads): (Vec<Vector<D>>, Vec<Vector<D>>) =
        contour_points(sampler, positions, colour, spacing, tangential)
            .into_iter()
            .unzip();
    let mean_slope = grads.iter().map(|g| g.norm()).sum::<f64>() / grads.len().max(1) as f64;
    let triples: Vec<[(Vector<D>, f64); 3]> = centres
        .par_iter()
        .zip(&grads)
        .filter_map(|(x, g)| {
            let gn = g.norm();
            if gn == 0.0 {
                return None;
            }
            let d = g * (offset * spacing / gn);
            let (xp, xm) = (x + d, x - d);
            let (cp, cm) = if sampled_values {
                (sampler.value(&xp), sampler.value(&xm))
            } else {
                let dc = offset * spacing * mean_slope;
                (C_INTERFACE + dc, C_INTERFACE - dc)
            };
            Some([(*x, C_INTERFACE), (xp, cp), (xm, cm)])
        })
        .collect();
    let flat: Vec<(Vector<D>, f64)> = triples.into_iter().flatten().collect();
    DataPoints {
        points: flat.iter().map(|f| f.0).collect(),
        values: flat.iter().map(|f| f.1).collect(),
    }
}
