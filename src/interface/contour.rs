//! Marching squares for the reconstructed interface in 2D (for pictures and the interface length).

use super::color::C_INTERFACE;
use crate::Vector;
use rayon::prelude::*;

/// One contour line; `closed` when it returns to its start.
#[derive(Clone, Debug, PartialEq)]
pub struct Polyline {
    pub points: Vec<Vector<2>>,
    pub closed: bool,
}

impl Polyline {
    /// The points to draw, with the first repeated at the end of a closed line.
    pub fn drawn_points(&self) -> Vec<Vector<2>> {
        let mut pts = self.points.clone();
        if self.closed && !pts.is_empty() {
            pts.push(pts[0]);
        }
        pts
    }
}

/// The level set `value(x) = level` on a box, as polylines.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Contour {
    pub polylines: Vec<Polyline>,
    /// Total length of all polylines (the closing segment included for closed ones).
    pub length: f64,
}

/// Coarse cells per side of the narrow-band sampling in [`colour_contour_near`].
const COARSE: usize = 4;

/// [`colour_contour_near`]'s margin for colour fields (values 0 to 1, level 0.5) on a grid of
/// spacing `h / 4` or finer. A coarse cell is refined only where its corner values come within
/// this of the level; elsewhere no contour can cross it, because within a cell of side `L` the
/// field departs from the bilinear interpolant of its corners by about `L^2 |f''| / 8`, and a
/// colour field bends on the scale `h` (`|f''| h^2 <= 1`): with `L = h`, `1 / 8`, here with a
/// factor 2 to spare.
pub const COLOUR_MARGIN: f64 = 0.25;

/// Identifies a crossing by the grid edge it lies on: (i, j, 0) horizontal from node (i, j),
/// (i, j, 1) vertical; shared by the two cells on either side, which is what joins segments.
type EdgeId = (usize, usize, u8);

/// A contour segment across one cell: its two crossings, each with the edge it lies on.
type Segment = [(EdgeId, Vector<2>); 2];

/// The segments of the level set `c = 0` across the cell with lower-left node `(i, j)` and
/// lower-left corner `x0`, from its corner values `c` counter-clockwise from `(i, j)`.
///
/// Saddle cells are resolved by the mean of the four corners, which keeps the inside connected
/// when the centre is inside.
fn cell_segments(
    c: [f64; 4],
    i: usize,
    j: usize,
    x0: Vector<2>,
    spacing: f64,
    out: &mut Vec<Segment>,
) {
    let inside = c.map(|x| x > 0.0);
    // Edge k joins corner k and k+1.
    let edges: [EdgeId; 4] = [(i, j, 0), (i + 1, j, 1), (i, j + 1, 0), (i, j, 1)];
    let corner = [
        Vector::<2>::new(0.0, 0.0),
        Vector::<2>::new(1.0, 0.0),
        Vector::<2>::new(1.0, 1.0),
        Vector::<2>::new(0.0, 1.0),
    ];
    // Each crossing is interpolated from the edge's lower node to its upper one, so that the two
    // cells sharing an edge compute the same point.
    let crossing = |k: usize| -> (EdgeId, Vector<2>) {
        let (a, b) = if k < 2 { (k, k + 1) } else { ((k + 1) % 4, k) };
        let (va, vb) = (c[a], c[b]);
        let t = if va == vb { 0.5 } else { va / (va - vb) };
        (
            edges[k],
            x0 + (corner[a] + (corner[b] - corner[a]) * t) * spacing,
        )
    };
    let cut: Vec<usize> = (0..4)
        .filter(|&k| inside[k] != inside[(k + 1) % 4])
        .collect();
    match cut.len() {
        2 => out.push([crossing(cut[0]), crossing(cut[1])]),
        4 => {
            let centre_inside = c.iter().sum::<f64>() > 0.0;
            // Pair each edge with the neighbour that keeps the centre's side connected.
            if centre_inside == inside[0] {
                out.push([crossing(0), crossing(1)]);
                out.push([crossing(2), crossing(3)]);
            } else {
                out.push([crossing(3), crossing(0)]);
                out.push([crossing(1), crossing(2)]);
            }
        }
        _ => {}
    }
}

/// Joins segments through their shared edges into polylines.
///
/// An edge holds one crossing, and each of the (at most) two cells beside it gives it at most one
/// segment, so every segment end has at most one partner. The partners are found by sorting the
/// ends by edge: a hash map of the ends cost more than the marching itself on long contours.
fn join_segments(segments: &[Segment]) -> Contour {
    // Ends as (edge, segment, side), sorted by edge, then partner[2 s + side] = the other
    // segment's end on the same edge.
    let mut ends: Vec<(EdgeId, usize)> = segments
        .iter()
        .enumerate()
        .flat_map(|(s, seg)| [(seg[0].0, 2 * s), (seg[1].0, 2 * s + 1)])
        .collect();
    ends.sort_unstable();
    let mut partner = vec![usize::MAX; 2 * segments.len()];
    for w in ends.windows(2) {
        if w[0].0 == w[1].0 {
            partner[w[0].1] = w[1].1;
            partner[w[1].1] = w[0].1;
        }
    }
    let mut used = vec![false; segments.len()];
    let mut polylines = Vec::new();
    for start in 0..segments.len() {
        if used[start] {
            continue;
        }
        used[start] = true;
        // Walk forward from the start's second end, then backward from its first.
        let mut forward = vec![segments[start][0].1, segments[start][1].1];
        let mut closed = false;
        let mut end = 2 * start + 1;
        while let Some(&next) = partner.get(end).filter(|&&p| p != usize::MAX) {
            let s = next / 2;
            if used[s] {
                closed = s == start;
                break;
            }
            used[s] = true;
            // Leave by the segment's other end.
            end = next ^ 1;
            forward.push(segments[s][end % 2].1);
        }
        let mut backward = Vec::new();
        if !closed {
            let mut end = 2 * start;
            while let Some(&next) = partner.get(end).filter(|&&p| p != usize::MAX) {
                let s = next / 2;
                if used[s] {
                    break;
                }
                used[s] = true;
                end = next ^ 1;
                backward.push(segments[s][end % 2].1);
            }
        }
        if closed {
            // The last point is the first one again.
            forward.pop();
        }
        backward.reverse();
        backward.extend(forward);
        polylines.push(Polyline {
            points: backward,
            closed,
        });
    }
    let length = polylines
        .iter()
        .map(|p| {
            let open: f64 = p.points.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
            let close = if p.closed && p.points.len() > 1 {
                (p.points[0] - p.points[p.points.len() - 1]).norm()
            } else {
                0.0
            };
            open + close
        })
        .sum();
    Contour { polylines, length }
}

/// Marching squares of `values` (row-major `ny x nx` nodes at `lo + (i, j) * spacing`) at `level`.
pub fn marching_squares(
    values: &[f64],
    nx: usize,
    ny: usize,
    lo: Vector<2>,
    spacing: f64,
    level: f64,
) -> Contour {
    assert_eq!(values.len(), nx * ny);
    let v = |i: usize, j: usize| values[j * nx + i] - level;
    let mut segments = Vec::new();
    for j in 0..ny.saturating_sub(1) {
        for i in 0..nx.saturating_sub(1) {
            let c = [v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1)];
            let x0 = lo + Vector::<2>::new(i as f64, j as f64) * spacing;
            cell_segments(c, i, j, x0, spacing, &mut segments);
        }
    }
    join_segments(&segments)
}

/// The grid of [`colour_contour_near`] and [`level_contour_near`]: coarse cells of side `cs`
/// (given to [`NearGrid::new`]) within `2 h` of a seed, with the field less `C_I` at their
/// corners.
struct NearGrid {
    lo: Vector<2>,
    ncx: usize,
    active: Vec<bool>,
    /// Node values less `C_I`, NaN at nodes of no active cell; `(ncx + 1)` nodes a row.
    coarse: Vec<f64>,
}

impl NearGrid {
    /// The grid about `seeds`; `None` without seeds.
    fn new(
        f: &(impl Fn(&Vector<2>) -> f64 + Sync),
        seeds: &[Vector<2>],
        cs: f64,
        h: f64,
    ) -> Option<Self> {
        if seeds.is_empty() {
            return None;
        }
        let reach = (2.0 * h / cs).ceil() as usize;
        let mut lo = Vector::<2>::repeat(f64::INFINITY);
        let mut hi = Vector::<2>::repeat(f64::NEG_INFINITY);
        for x in seeds {
            lo = lo.inf(x);
            hi = hi.sup(x);
        }
        // Nodes on multiples of the coarse spacing, so that the grid does not move with the seeds.
        let pad = (reach + 1) as f64 * cs;
        lo = ((lo - Vector::<2>::repeat(pad)) / cs).map(f64::floor) * cs;
        hi += Vector::<2>::repeat(pad);
        // Coarse cells per side; nodes are one more.
        let ncx = ((hi.x - lo.x) / cs).ceil() as usize;
        let ncy = ((hi.y - lo.y) / cs).ceil() as usize;
        let mut active = vec![false; ncx * ncy];
        for x in seeds {
            let ci = ((x.x - lo.x) / cs) as usize;
            let cj = ((x.y - lo.y) / cs) as usize;
            for j in cj.saturating_sub(reach)..(cj + reach + 1).min(ncy) {
                for i in ci.saturating_sub(reach)..(ci + reach + 1).min(ncx) {
                    active[j * ncx + i] = true;
                }
            }
        }
        let cx = ncx + 1;
        let mut needed = vec![false; cx * (ncy + 1)];
        for (id, _) in active.iter().enumerate().filter(|(_, a)| **a) {
            let (i, j) = (id % ncx, id / ncx);
            for (di, dj) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                needed[(j + dj) * cx + i + di] = true;
            }
        }
        let ids: Vec<usize> = (0..needed.len()).filter(|&id| needed[id]).collect();
        let values: Vec<f64> = ids
            .par_iter()
            .map(|&id| {
                f(&(lo + Vector::<2>::new((id % cx) as f64, (id / cx) as f64) * cs)) - C_INTERFACE
            })
            .collect();
        let mut coarse = vec![f64::NAN; needed.len()];
        for (&id, &v) in ids.iter().zip(&values) {
            coarse[id] = v;
        }
        Some(Self {
            lo,
            ncx,
            active,
            coarse,
        })
    }

    /// Node `(i, j)` of a grid `step` apart anchored at the coarse grid's origin.
    fn node(&self, i: usize, j: usize, step: f64) -> Vector<2> {
        self.lo + Vector::<2>::new(i as f64, j as f64) * step
    }

    /// The corner values of coarse cell `id`, counter-clockwise from its lower-left node.
    fn corners(&self, id: usize) -> [f64; 4] {
        let (i, j, cx) = (id % self.ncx, id / self.ncx, self.ncx + 1);
        [
            self.coarse[j * cx + i],
            self.coarse[j * cx + i + 1],
            self.coarse[(j + 1) * cx + i + 1],
            self.coarse[(j + 1) * cx + i],
        ]
    }

    /// The active cells whose corner values come within `margin` of the level. A corner on the
    /// level counts as outside, as in [`cell_segments`], so that with no margin a cell with a
    /// corner on it and the others inside is kept: its segment joins its neighbours' there.
    fn cells_near_level(&self, margin: f64) -> Vec<usize> {
        (0..self.active.len())
            .filter(|&id| {
                if !self.active[id] {
                    return false;
                }
                let c = self.corners(id);
                let lo_c = c.iter().cloned().fold(f64::INFINITY, f64::min);
                let hi_c = c.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
                lo_c <= margin && hi_c > -margin
            })
            .collect()
    }
}

/// The contour `C = C_I` of a colour field `f` (values 0 to 1, slope on the scale `h`) near the
/// points `seeds`, on a grid of spacing `spacing`.
///
/// Only the coarse cells (side `COARSE spacing` when `spacing <= h / 4`, else `spacing`) within
/// `2 h` of a seed are visited, and of those only the ones whose corner values come within
/// [`COLOUR_MARGIN`] of the level are refined. The seeds must come
/// within `2 h` of every part of the contour that is wanted (band particles, or particles with a
/// steep colour gradient, do): the cost is then linear in the length of the interface, where a
/// grid over the drop's bounding box costs its area.
pub fn colour_contour_near(
    f: impl Fn(&Vector<2>) -> f64 + Sync,
    seeds: &[Vector<2>],
    spacing: f64,
    h: f64,
) -> Contour {
    let (k, margin) = if spacing <= 0.25 * h {
        (COARSE, COLOUR_MARGIN)
    } else {
        (1, 0.0)
    };
    let Some(grid) = NearGrid::new(&f, seeds, spacing * k as f64, h) else {
        return Contour::default();
    };
    let cx = grid.ncx + 1;
    let segments: Vec<Segment> = grid
        .cells_near_level(margin)
        .par_iter()
        .flat_map_iter(|&id| {
            let (ci, cj) = (id % grid.ncx, id / grid.ncx);
            let n = k + 1;
            let fine: Vec<f64> = (0..n * n)
                .map(|m| {
                    let (a, b) = (m % n, m / n);
                    match (a % k, b % k) {
                        (0, 0) => grid.coarse[(cj + b / k) * cx + ci + a / k],
                        _ => f(&grid.node(ci * k + a, cj * k + b, spacing)) - C_INTERFACE,
                    }
                })
                .collect();
            let mut out = Vec::new();
            for b in 0..k {
                for a in 0..k {
                    let v = |a: usize, b: usize| fine[b * n + a];
                    let c = [v(a, b), v(a + 1, b), v(a + 1, b + 1), v(a, b + 1)];
                    let (i, j) = (ci * k + a, cj * k + b);
                    cell_segments(c, i, j, grid.node(i, j, spacing), spacing, &mut out);
                }
            }
            out
        })
        .collect();
    join_segments(&segments)
}

/// Regula falsi (Illinois) steps on a grid edge: the level crossing of `f` (less the level)
/// between `a` and `b`, where it takes the values `fa` and `fb` of opposite signs.
fn solve_on_edge(
    f: &impl Fn(&Vector<2>) -> f64,
    a: Vector<2>,
    b: Vector<2>,
    mut fa: f64,
    mut fb: f64,
) -> Vector<2> {
    let (mut ta, mut tb) = (0.0, 1.0);
    let mut side = 0;
    for _ in 0..EDGE_ITERATIONS {
        let t = if fa == fb {
            0.5 * (ta + tb)
        } else {
            (ta * fb - tb * fa) / (fb - fa)
        };
        if tb - ta < EDGE_TOLERANCE {
            return a + (b - a) * t;
        }
        let ft = f(&(a + (b - a) * t));
        if ft == 0.0 {
            return a + (b - a) * t;
        }
        if (ft > 0.0) == (fa > 0.0) {
            ta = t;
            fa = ft;
            if side == -1 {
                fb *= 0.5;
            }
            side = -1;
        } else {
            tb = t;
            fb = ft;
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        }
    }
    a + (b - a) * (0.5 * (ta + tb))
}

/// The bracket on a grid edge within which [`solve_on_edge`] stops, a fraction of the edge.
const EDGE_TOLERANCE: f64 = 1e-9;

/// At most this many regula falsi steps on an edge: a bound only, the Illinois steps converge
/// superlinearly and the bracket's tolerance ends them first.
const EDGE_ITERATIONS: usize = 40;

/// The level set `f = C_I` of a smooth field `f` (a fit, values about 0 to 1, slope on the scale
/// `h`) near the points `seeds`, on a grid of spacing `spacing` within `2 h` of a seed, each
/// vertex solved onto the level on its grid edge; the length is that of the circular arcs through
/// each vertex and its two neighbours rather than of the chords.
///
/// The vertices lie on the level set, so the chords miss only the arcs' bulge, a relative
/// `kappa^2 c^2 / 24` for a chord `c` (2.2e-3 at R/dx 5 on a grid of `dx`), which the arcs
/// remove: circles to rounding, an ellipse of axes 12 and 7 spacings within 4.4e-6 (the unit
/// tests); on 22 of the 28 fits of the 2D reconstruction shapes within 1e-5 of the same measure
/// on a grid of `dx / 16` (`docs/method.md`; on the other six 0.3-2%, stray crossings of the fit
/// beside the shape). For the contour of a field that wiggles between grid nodes (the SPH
/// colour) the interpolated contour of [`colour_contour_near`] at `dx / 4` is the one to take.
pub fn level_contour_near(
    f: impl Fn(&Vector<2>) -> f64 + Sync,
    seeds: &[Vector<2>],
    spacing: f64,
    h: f64,
) -> Contour {
    let Some(grid) = NearGrid::new(&f, seeds, spacing, h) else {
        return Contour::default();
    };
    let mut segments = Vec::new();
    for id in grid.cells_near_level(0.0) {
        let (i, j) = (id % grid.ncx, id / grid.ncx);
        cell_segments(
            grid.corners(id),
            i,
            j,
            grid.node(i, j, spacing),
            spacing,
            &mut segments,
        );
    }
    // Each crossing edge once, solved in parallel, then written back into both segments beside it.
    let mut edges: Vec<EdgeId> = segments.iter().flat_map(|s| [s[0].0, s[1].0]).collect();
    edges.sort_unstable();
    edges.dedup();
    let cx = grid.ncx + 1;
    let solved: Vec<Vector<2>> = edges
        .par_iter()
        .map(|&(i, j, dir)| {
            let (i2, j2) = if dir == 0 { (i + 1, j) } else { (i, j + 1) };
            let (fa, fb) = (grid.coarse[j * cx + i], grid.coarse[j2 * cx + i2]);
            solve_on_edge(
                &|x: &Vector<2>| f(x) - C_INTERFACE,
                grid.node(i, j, spacing),
                grid.node(i2, j2, spacing),
                fa,
                fb,
            )
        })
        .collect();
    for seg in &mut segments {
        for end in seg.iter_mut() {
            let k = edges
                .binary_search(&end.0)
                .expect("every crossing edge is listed");
            end.1 = solved[k];
        }
    }
    let mut contour = join_segments(&segments);
    // A vertex on a grid node ends the zero-length segments of the cells around the node: the
    // repeated points would give the arcs beside them no curvature.
    let tiny = 1e-9 * spacing;
    for line in &mut contour.polylines {
        line.points.dedup_by(|b, a| (*b - *a).norm() <= tiny);
        while line.closed
            && line.points.len() > 1
            && (line.points[line.points.len() - 1] - line.points[0]).norm() <= tiny
        {
            line.points.pop();
        }
    }
    contour.length = contour.polylines.iter().map(arc_length).sum();
    contour
}

/// The length of a polyline whose vertices lie on a smooth curve: each chord `c` as the arc
/// `2 asin(kappa c / 2) / kappa` of the mean curvature `kappa` of the circles through each of its
/// ends and that end's two neighbours.
fn arc_length(p: &Polyline) -> f64 {
    let n = p.points.len();
    if n < 2 {
        return 0.0;
    }
    let segments = if p.closed { n } else { n - 1 };
    // Menger curvature of the circle through three points: 4 area / (product of the sides).
    let menger = |a: &Vector<2>, b: &Vector<2>, c: &Vector<2>| {
        let (u, v) = (b - a, c - a);
        let area2 = (u.x * v.y - u.y * v.x).abs();
        let sides = u.norm() * v.norm() * (c - b).norm();
        if sides > 0.0 {
            2.0 * area2 / sides
        } else {
            0.0
        }
    };
    // Each vertex's curvature once; none at the ends of an open line.
    let curvature: Vec<Option<f64>> = (0..n)
        .map(|k| {
            let prev = if k > 0 {
                k - 1
            } else if p.closed {
                n - 1
            } else {
                return None;
            };
            let next = if k + 1 < n {
                k + 1
            } else if p.closed {
                0
            } else {
                return None;
            };
            (n >= 3).then(|| menger(&p.points[prev], &p.points[k], &p.points[next]))
        })
        .collect();
    (0..segments)
        .map(|s| {
            let (a, b) = (s, (s + 1) % n);
            let c = (p.points[b] - p.points[a]).norm();
            let ks: Vec<f64> = [curvature[a], curvature[b]].into_iter().flatten().collect();
            let kappa = if ks.is_empty() {
                0.0
            } else {
                ks.iter().sum::<f64>() / ks.len() as f64
            };
            let half = 0.5 * kappa * c;
            if half < 1e-4 {
                c * (1.0 + half * half / 6.0)
            } else {
                c * half.min(1.0).asin() / half
            }
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circle_gives_one_closed_loop_of_the_right_length() {
        let (n, s) = (81, 0.05);
        let lo = Vector::<2>::new(-2.0, -2.0);
        let mut vals = vec![0.0; n * n];
        for j in 0..n {
            for i in 0..n {
                let x = lo + Vector::<2>::new(i as f64, j as f64) * s;
                vals[j * n + i] = 1.0 - x.norm();
            }
        }
        let c = marching_squares(&vals, n, n, lo, s, 0.0);
        assert_eq!(c.polylines.len(), 1);
        assert!(c.polylines[0].closed);
        let exact = 2.0 * std::f64::consts::PI;
        assert!(
            (c.length - exact).abs() / exact < 2e-3,
            "length {}",
            c.length
        );
    }

    /// A colour-like field with a circular level set of radius `r` (slope `1 / (2 h)`, `h = 1`).
    fn disc(r: f64) -> impl Fn(&Vector<2>) -> f64 + Sync {
        move |x: &Vector<2>| 0.5 + 0.5 * (r - x.norm())
    }

    /// Seeds on a ring of radius `r`, about a spacing apart.
    fn ring(r: f64) -> Vec<Vector<2>> {
        let n = (std::f64::consts::TAU * r).ceil() as usize;
        (0..n)
            .map(|i| {
                let t = std::f64::consts::TAU * i as f64 / n as f64;
                Vector::<2>::new(r * t.cos(), r * t.sin())
            })
            .collect()
    }

    /// On a grid of one spacing the solved vertices and the arcs give a circle's length to
    /// rounding (the arcs are circles'), centred on a node or off it, from R/dx 5 up; the chords
    /// alone are 2.2e-3 short at R/dx 5 and 1e-4 at R/dx 20, the interpolated contour at
    /// `dx / 4` 1.5e-4 and 1e-5.
    #[test]
    fn the_solved_level_set_has_the_circles_length() {
        for r in [5.0, 10.3, 20.0] {
            for shift in [0.0, 0.37] {
                let c = Vector::<2>::new(shift, 0.5 * shift);
                let f = disc(r);
                let g = |x: &Vector<2>| f(&(x - c));
                let seeds: Vec<Vector<2>> = ring(r).iter().map(|x| x + c).collect();
                let exact = std::f64::consts::TAU * r;
                let solved = level_contour_near(g, &seeds, 1.0, 1.0);
                assert_eq!(solved.polylines.len(), 1);
                assert!(solved.polylines[0].closed);
                let chords: f64 = {
                    let p = &solved.polylines[0].points;
                    (0..p.len())
                        .map(|i| (p[(i + 1) % p.len()] - p[i]).norm())
                        .sum()
                };
                let fine = colour_contour_near(g, &seeds, 0.25, 1.0).length;
                let err = solved.length / exact - 1.0;
                eprintln!(
                    "R {r}, shift {shift}: arcs {err:+.2e}, chords {:+.2e}, dx / 4 {:+.2e}",
                    chords / exact - 1.0,
                    fine / exact - 1.0
                );
                assert!(err.abs() < 1e-6, "R {r}: {err}");
                assert!(chords < solved.length);
            }
        }
    }

    /// Each vertex is on the level (the field there is the level to the edge solver's
    /// tolerance), and the length of an ellipse of axes 12 and 7 spacings is within 2e-5 of its
    /// perimeter (measured 4.4e-6; the chords alone 6.1e-4 short).
    #[test]
    fn the_solved_vertices_lie_on_the_level() {
        let f = |x: &Vector<2>| 0.5 + 0.5 * (1.0 - (x.x / 12.0).powi(2) - (x.y / 7.0).powi(2));
        let seeds: Vec<Vector<2>> = (0..80)
            .map(|i| {
                let t = std::f64::consts::TAU * i as f64 / 80.0;
                Vector::<2>::new(12.0 * t.cos(), 7.0 * t.sin())
            })
            .collect();
        let c = level_contour_near(f, &seeds, 1.0, 1.0);
        assert_eq!(c.polylines.len(), 1);
        for x in &c.polylines[0].points {
            assert!((f(x) - C_INTERFACE).abs() < 1e-8, "{x:?}: {}", f(x));
        }
        // The perimeter by the midpoint rule on 20,000 chords (converged to 1e-9).
        let n = 20_000;
        let at = |t: f64| Vector::<2>::new(12.0 * t.cos(), 7.0 * t.sin());
        let perimeter: f64 = (0..n)
            .map(|i| {
                let (a, b) = (i as f64, (i + 1) as f64);
                let dt = std::f64::consts::TAU / n as f64;
                (at(b * dt) - at(a * dt)).norm()
            })
            .sum();
        let p = &c.polylines[0].points;
        let chords: f64 = (0..p.len())
            .map(|i| (p[(i + 1) % p.len()] - p[i]).norm())
            .sum();
        let err = c.length / perimeter - 1.0;
        eprintln!(
            "ellipse: arcs {err:+.2e}, chords {:+.2e}",
            chords / perimeter - 1.0
        );
        assert!(err.abs() < 2e-5, "{err}");
    }
}
