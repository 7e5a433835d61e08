//! Connected pieces: particle clusters that reconstruct on their own, and the separate interfaces
//! (closed curves or surfaces of data points) within one cluster, each with its own fit.
//!
//! Two drops a few spacings apart share no particles but, with one colour field, share the
//! kernel's reach: the `C_sph = C_I` contour of each is pulled toward the other and one fit of
//! both blends them (two drops of R = 20 dx, 2 dx apart: 27% curvature error against 0.26% for
//! a lone drop). Each cluster of particles therefore gets the colour of its own particles, and
//! each connected set of data points (an annulus has two, a drop with a bubble inside two) its
//! own fit. Where two interfaces of one cluster come within the kernel's support of each other
//! (a film or a thread thinner than the support) their colours are not separable; the band
//! particles there are flagged, not silently blended.

use super::Fit;
use super::data_points::on_level;
use super::rbf::FieldEval;
use crate::Vector;
use crate::neighbors::{CellGrid, NeighborList};

/// Particles closer than this (units of `dx`) belong to one cluster: above the nearest-neighbour
/// distance of a lattice (1), of a lattice jittered by 0.1 dx (up to 1.28) and of a relaxed
/// disordered packing (about 1.1-1.4), below that of two lattice drops whose surfaces are 2 dx
/// apart (their nearest particles are 2.5-3 dx apart).
pub const CLUSTER_LINK: f64 = 1.75;

/// Interface points (the data points on `C_sph = C_I`) closer than this (units of the
/// tangential spacing times `dx`) belong to one interface: consecutive points kept by the
/// greedy thinning are at most about twice the tangential spacing apart.
pub const INTERFACE_LINK: f64 = 2.5;

/// Labels `0..count` of the connected components of the graph with an edge `(i, j)` for every
/// pair the iterator yields; labels in order of first appearance by index.
pub fn label_pairs(n: usize, pairs: impl Iterator<Item = (usize, usize)>) -> (Vec<u32>, usize) {
    let mut parent: Vec<u32> = (0..n as u32).collect();
    fn root(parent: &mut [u32], mut i: u32) -> u32 {
        while parent[i as usize] != i {
            let p = parent[i as usize];
            parent[i as usize] = parent[p as usize];
            i = p;
        }
        i
    }
    for (i, j) in pairs {
        let (a, b) = (root(&mut parent, i as u32), root(&mut parent, j as u32));
        if a != b {
            parent[a.max(b) as usize] = a.min(b);
        }
    }
    let mut label = vec![u32::MAX; n];
    let mut count = 0usize;
    let mut out = vec![0u32; n];
    for (i, o) in out.iter_mut().enumerate() {
        let r = root(&mut parent, i as u32) as usize;
        if label[r] == u32::MAX {
            label[r] = count as u32;
            count += 1;
        }
        *o = label[r];
    }
    (out, count)
}

/// Connected components of `points` with an edge between points closer than `link`.
pub fn label_within<const D: usize>(points: &[Vector<D>], link: f64) -> (Vec<u32>, usize) {
    if points.is_empty() {
        return (Vec::new(), 0);
    }
    use rayon::prelude::*;
    let grid = CellGrid::new(points, link);
    // The pair search runs in parallel (a 3D surface has about twenty links a point); the
    // union, in the pairs' order, after it.
    let pairs: Vec<(u32, u32)> = points
        .par_iter()
        .enumerate()
        .flat_map_iter(|(i, x)| {
            let mut near = Vec::new();
            grid.for_each_near(points, x, link, |j, _, _| {
                if j > i {
                    near.push((i as u32, j as u32));
                }
            });
            near
        })
        .collect();
    label_pairs(
        points.len(),
        pairs.into_iter().map(|(i, j)| (i as usize, j as usize)),
    )
}

/// Connected components of the particles of `nl` with an edge between particles closer than
/// `link` (at most the list's support), minimum-image in a periodic box.
pub fn label_from_list<const D: usize>(nl: &NeighborList<D>, link: f64) -> (Vec<u32>, usize) {
    use rayon::prelude::*;
    let l2 = link * link;
    // The pair scan streams the whole list; it runs in parallel, the union of the few edges it
    // keeps (about two per particle on a lattice) runs after it.
    let edges: Vec<(u32, u32)> = (0..nl.len())
        .into_par_iter()
        .flat_map_iter(|i| {
            nl.of(i)
                .iter()
                .filter(move |p| p.j() > i && p.r2() < l2)
                .map(move |p| (i as u32, p.j() as u32))
        })
        .collect();
    label_pairs(
        nl.len(),
        edges.into_iter().map(|(i, j)| (i as usize, j as usize)),
    )
}

/// Labels of the interfaces of one cluster's data points: the points on the `C_I` level are
/// linked within `link`, every other point takes the label of the nearest point on the level
/// (within `link`; label 0 if there is none). Returns the labels and their count; with no point
/// on the level (grid placement), one interface.
pub fn label_interfaces<const D: usize>(
    points: &[Vector<D>],
    values: &[f64],
    link: f64,
) -> (Vec<u32>, usize) {
    let on: Vec<usize> = (0..points.len()).filter(|&k| on_level(values[k])).collect();
    if on.is_empty() {
        return (vec![0; points.len()], 1);
    }
    let on_pts: Vec<Vector<D>> = on.iter().map(|&k| points[k]).collect();
    let (on_label, count) = label_within(&on_pts, link);
    if count == 1 {
        return (vec![0; points.len()], 1);
    }
    use rayon::prelude::*;
    let grid = CellGrid::new(&on_pts, link);
    let labels = points
        .par_iter()
        .map(|x| {
            let mut best = (f64::INFINITY, 0u32);
            grid.for_each_near(&on_pts, x, link, |j, _, r| {
                if r < best.0 {
                    best = (r, on_label[j]);
                }
            });
            best.1
        })
        .collect();
    (labels, count)
}

/// Several fits, one per interface, each used nearest its own interface points.
#[derive(Clone, Debug)]
pub struct SplitFit<const D: usize> {
    fits: Vec<Fit<D>>,
    /// Interface points of every fit and the fit each belongs to.
    points: Vec<Vector<D>>,
    owner: Vec<u32>,
    grid: CellGrid<D>,
    reach: f64,
}

impl<const D: usize> SplitFit<D> {
    /// `fits[k]` with its interface points `points[k]`; `reach` is the search radius for the
    /// nearest interface point (beyond it every point is searched).
    pub fn new(fits: Vec<(Fit<D>, Vec<Vector<D>>)>, reach: f64) -> Self {
        let mut points = Vec::new();
        let mut owner = Vec::new();
        let mut out = Vec::with_capacity(fits.len());
        for (k, (fit, pts)) in fits.into_iter().enumerate() {
            owner.extend(std::iter::repeat_n(k as u32, pts.len()));
            points.extend(pts);
            out.push(fit);
        }
        let grid = CellGrid::new(&points, reach);
        Self {
            fits: out,
            points,
            owner,
            grid,
            reach,
        }
    }

    /// Number of fits.
    pub fn len(&self) -> usize {
        self.fits.len()
    }

    /// Whether there is no fit.
    pub fn is_empty(&self) -> bool {
        self.fits.is_empty()
    }

    /// The fits.
    pub fn fits(&self) -> &[Fit<D>] {
        &self.fits
    }

    /// Index of the fit whose interface point is nearest `x` among the fits `accept` admits.
    pub fn nearest(&self, x: &Vector<D>, accept: impl Fn(usize) -> bool) -> Option<usize> {
        let mut best = (f64::INFINITY, None);
        self.grid
            .for_each_near(&self.points, x, self.reach, |j, _, r| {
                let k = self.owner[j] as usize;
                if r < best.0 && accept(k) {
                    best = (r, Some(k));
                }
            });
        if best.1.is_none() {
            for (j, p) in self.points.iter().enumerate() {
                let k = self.owner[j] as usize;
                let r = (p - x).norm();
                if r < best.0 && accept(k) {
                    best = (r, Some(k));
                }
            }
        }
        best.1
    }

    /// The distinct fits with an interface point within `radius` (at most the reach) of `x`.
    pub fn fits_within(&self, x: &Vector<D>, radius: f64) -> Vec<usize> {
        let mut found = Vec::new();
        self.grid
            .for_each_near(&self.points, x, radius.min(self.reach), |j, _, _| {
                let k = self.owner[j] as usize;
                if !found.contains(&k) {
                    found.push(k);
                }
            });
        found
    }

    /// The nearest fit's field at `x`.
    pub fn eval(&self, x: &Vector<D>) -> FieldEval<D> {
        match self.nearest(x, |_| true) {
            Some(k) => self.fits[k].eval(x),
            None => FieldEval::zero(),
        }
    }

    /// The nearest fit's value at `x`.
    pub fn value(&self, x: &Vector<D>) -> f64 {
        match self.nearest(x, |_| true) {
            Some(k) => self.fits[k].value(x),
            None => 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pairs_give_components_in_order() {
        let (l, n) = label_pairs(6, [(4, 5), (0, 2), (2, 3)].into_iter());
        assert_eq!(n, 3);
        assert_eq!(l, vec![0, 1, 0, 0, 2, 2]);
    }

    #[test]
    fn points_split_by_distance() {
        let pts: Vec<Vector<2>> = (0..10)
            .map(|i| Vector::<2>::new(i as f64 + if i >= 5 { 3.0 } else { 0.0 }, 0.0))
            .collect();
        let (l, n) = label_within(&pts, 1.5);
        assert_eq!(n, 2);
        assert!(l[..5].iter().all(|&v| v == 0) && l[5..].iter().all(|&v| v == 1));
    }
}
