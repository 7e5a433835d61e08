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
/// suggested tangential coarsening), for [`Placement::Normal`]; `colour` is `C_sph` and its
/// gradient at each of `positions`.
pub(crate) fn contour_points<const D: usize>(
    sampler: &ColorSampler<'_, D>,
    positions: &[Vector<D>],
    colour: (&[f64], &[Vector<D>]),
    spacing: f64,
    tangential: f64,
) -> Vec<Vector<D>> {
    // Seeds on a sub-lattice of each surface particle's cell, fine enough that the projected seeds
    // are denser than the target spacing even where the interface is aligned with the lattice
    // (there every particle of a lattice column projects to the same contour point).
    let k = ((2.0 / tangential).ceil() as usize).max(2);
    let sub = spacing / k as f64;
    let per_particle = k.pow(D as u32);
    let h = crate::kernel::Kernel::h(sampler.kernel());
    let mut candidates: Vec<Vector<D>> = positions
        .par_iter()
        .zip(colour.0)
        .zip(colour.1)
        // A surface particle is one with colour below one or a steep colour gradient: when the
        // surface row is compressed its colour can exceed one, but its gradient stays large.
        .filter(|((_, c), g)| **c < 0.98 || g.norm() * h > 0.1)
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
    // Lexicographic order makes the greedy sweep walk along the interface rather than at random,
    // which keeps the kept spacing close to the minimum distance.
    candidates.sort_by(|a, b| {
        a.iter()
            .zip(b.iter())
            .map(|(x, y)| x.total_cmp(y))
            .find(|o| o.is_ne())
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    let min_dist = tangential * spacing;
    let grid = CellGrid::new(&candidates, min_dist);
    let mut suppressed = vec![false; candidates.len()];
    let mut kept = Vec::new();
    for i in 0..candidates.len() {
        if suppressed[i] {
            continue;
        }
        kept.push(candidates[i]);
        grid.for_each_near(&candidates, &candidates[i], min_dist, |j, _, _| {
            suppressed[j] = true
        });
    }
    kept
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
    let centres = contour_points(sampler, positions, colour, spacing, tangential);
    let grads: Vec<Vector<D>> = centres
        .par_iter()
        .map(|x| sampler.value_and_gradient(x).1)
        .collect();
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
