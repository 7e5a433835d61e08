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
#[derive(Clone, Debug, PartialEq)]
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
    if seeds.is_empty() {
        return Contour {
            polylines: Vec::new(),
            length: 0.0,
        };
    }
    let (k, margin) = if spacing <= 0.25 * h {
        (COARSE, COLOUR_MARGIN)
    } else {
        (1, 0.0)
    };
    let cs = spacing * k as f64;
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
    let node = |i: usize, j: usize, step: f64| lo + Vector::<2>::new(i as f64, j as f64) * step;
    let ids: Vec<usize> = (0..needed.len()).filter(|&id| needed[id]).collect();
    let values: Vec<f64> = ids
        .par_iter()
        .map(|&id| f(&node(id % cx, id / cx, cs)) - C_INTERFACE)
        .collect();
    let mut coarse = vec![f64::NAN; needed.len()];
    for (&id, &v) in ids.iter().zip(&values) {
        coarse[id] = v;
    }
    let cells: Vec<usize> = (0..active.len())
        .filter(|&id| {
            if !active[id] {
                return false;
            }
            let (i, j) = (id % ncx, id / ncx);
            let c = [
                coarse[j * cx + i],
                coarse[j * cx + i + 1],
                coarse[(j + 1) * cx + i],
                coarse[(j + 1) * cx + i + 1],
            ];
            let lo_c = c.iter().cloned().fold(f64::INFINITY, f64::min);
            let hi_c = c.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            lo_c < margin && hi_c > -margin
        })
        .collect();
    let segments: Vec<Segment> = cells
        .par_iter()
        .flat_map_iter(|&id| {
            let (ci, cj) = (id % ncx, id / ncx);
            let n = k + 1;
            let fine: Vec<f64> = (0..n * n)
                .map(|m| {
                    let (a, b) = (m % n, m / n);
                    match (a % k, b % k) {
                        (0, 0) => coarse[(cj + b / k) * cx + ci + a / k],
                        _ => f(&node(ci * k + a, cj * k + b, spacing)) - C_INTERFACE,
                    }
                })
                .collect();
            let mut out = Vec::new();
            for b in 0..k {
                for a in 0..k {
                    let v = |a: usize, b: usize| fine[b * n + a];
                    let c = [v(a, b), v(a + 1, b), v(a + 1, b + 1), v(a, b + 1)];
                    let (i, j) = (ci * k + a, cj * k + b);
                    cell_segments(c, i, j, node(i, j, spacing), spacing, &mut out);
                }
            }
            out
        })
        .collect();
    join_segments(&segments)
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
}
