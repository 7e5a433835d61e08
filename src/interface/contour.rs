//! Marching squares for the reconstructed interface in 2D (for pictures and the interface length).

use crate::Vector;
use std::collections::HashMap;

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

/// Identifies a crossing by the grid edge it lies on: (i, j, 0) horizontal from node (i, j),
/// (i, j, 1) vertical; shared by the two cells on either side, which is what joins segments.
type EdgeId = (usize, usize, u8);

/// Marching squares of `values` (row-major `ny x nx` nodes at `lo + (i, j) * spacing`) at `level`.
///
/// Saddle cells are resolved by the mean of the four corners, which keeps the inside connected
/// when the centre is inside.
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
    let node = |i: usize, j: usize| lo + Vector::<2>::new(i as f64, j as f64) * spacing;
    let crossing = |e: EdgeId| -> Vector<2> {
        let (i, j, dir) = e;
        let (a, b) = if dir == 0 {
            ((i, j), (i + 1, j))
        } else {
            ((i, j), (i, j + 1))
        };
        let (va, vb) = (v(a.0, a.1), v(b.0, b.1));
        let t = if va == vb { 0.5 } else { va / (va - vb) };
        node(a.0, a.1) + (node(b.0, b.1) - node(a.0, a.1)) * t
    };
    let mut segments: Vec<(EdgeId, EdgeId)> = Vec::new();
    for j in 0..ny.saturating_sub(1) {
        for i in 0..nx.saturating_sub(1) {
            // Corners counter-clockwise: 0 (i,j), 1 (i+1,j), 2 (i+1,j+1), 3 (i,j+1).
            let c = [v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1)];
            let inside: Vec<bool> = c.iter().map(|x| *x > 0.0).collect();
            // Edge k joins corner k and k+1.
            let edges: [EdgeId; 4] = [(i, j, 0), (i + 1, j, 1), (i, j + 1, 0), (i, j, 1)];
            let cut: Vec<usize> = (0..4)
                .filter(|&k| inside[k] != inside[(k + 1) % 4])
                .collect();
            match cut.len() {
                2 => segments.push((edges[cut[0]], edges[cut[1]])),
                4 => {
                    let centre_inside = c.iter().sum::<f64>() > 0.0;
                    // Pair each edge with the neighbour that keeps the centre's side connected.
                    if centre_inside == inside[0] {
                        segments.push((edges[0], edges[1]));
                        segments.push((edges[2], edges[3]));
                    } else {
                        segments.push((edges[3], edges[0]));
                        segments.push((edges[1], edges[2]));
                    }
                }
                _ => {}
            }
        }
    }
    // Join segments through shared edges.
    let mut at: HashMap<EdgeId, Vec<usize>> = HashMap::new();
    for (s, (a, b)) in segments.iter().enumerate() {
        at.entry(*a).or_default().push(s);
        at.entry(*b).or_default().push(s);
    }
    let mut used = vec![false; segments.len()];
    let mut polylines = Vec::new();
    let other = |s: usize, e: EdgeId| {
        if segments[s].0 == e {
            segments[s].1
        } else {
            segments[s].0
        }
    };
    for start in 0..segments.len() {
        if used[start] {
            continue;
        }
        used[start] = true;
        let mut chain: Vec<EdgeId> = vec![segments[start].0, segments[start].1];
        // Extend forward, then backward.
        for backward in [false, true] {
            loop {
                let end = if backward {
                    chain[0]
                } else {
                    *chain.last().unwrap()
                };
                let next = at[&end].iter().copied().find(|&s| !used[s]);
                let Some(s) = next else { break };
                used[s] = true;
                let e = other(s, end);
                if backward {
                    chain.insert(0, e);
                } else {
                    chain.push(e);
                }
            }
        }
        let closed = chain.len() > 2 && chain.first() == chain.last();
        if closed {
            chain.pop();
        }
        polylines.push(Polyline {
            points: chain.into_iter().map(crossing).collect(),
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
