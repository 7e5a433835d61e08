//! Marching tetrahedra for the reconstructed interface in 3D: the triangles of a level set of a
//! field, sampled on a sparse grid near seed points only (the 3D counterpart of
//! [`super::contour::colour_contour_near`]).
//!
//! Tetrahedra rather than marching cubes: six tetrahedra around each cube's main diagonal have no
//! ambiguous case, so the surface is closed and consistent between neighbouring cubes without a
//! case table.

use crate::Vector;
use rayon::prelude::*;
use std::collections::{HashMap, HashSet};

/// A triangulated level set.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Triangulation {
    /// Vertices, each shared by the triangles around it.
    pub vertices: Vec<Vector<3>>,
    /// Vertex indices of each triangle, counter-clockwise seen from outside (the side where the
    /// field is below the level).
    pub triangles: Vec<[usize; 3]>,
}

impl Triangulation {
    /// Total area of the triangles.
    pub fn area(&self) -> f64 {
        self.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.vertices[i]);
                0.5 * (b - a).cross(&(c - a)).norm()
            })
            .sum()
    }
}

type Node = (i64, i64, i64);

/// The six tetrahedra of a cube around its diagonal from corner 0 to corner 7; corner `c` is at
/// offset `(c & 1, (c >> 1) & 1, (c >> 2) & 1)`.
const TETS: [[usize; 4]; 6] = [
    [0, 1, 3, 7],
    [0, 3, 2, 7],
    [0, 2, 6, 7],
    [0, 6, 4, 7],
    [0, 4, 5, 7],
    [0, 5, 1, 7],
];

fn corner(n: Node, c: usize) -> Node {
    (
        n.0 + (c & 1) as i64,
        n.1 + ((c >> 1) & 1) as i64,
        n.2 + ((c >> 2) & 1) as i64,
    )
}

/// The level set `f = level` within `reach` of the seeds, on a grid of spacing `spacing` whose
/// nodes are multiples of it (so that the surface does not move with the seeds). `f` above the
/// level is inside.
pub fn isosurface_near(
    f: impl Fn(&Vector<3>) -> f64 + Sync,
    seeds: &[Vector<3>],
    spacing: f64,
    reach: f64,
    level: f64,
) -> Triangulation {
    let at = |n: Node| Vector::<3>::new(n.0 as f64, n.1 as f64, n.2 as f64) * spacing;
    let r = (reach / spacing).ceil() as i64;
    let mut cells: HashSet<Node> = HashSet::new();
    for x in seeds {
        let c = (x / spacing).map(f64::floor);
        let c = (c.x as i64, c.y as i64, c.z as i64);
        for k in -r..=r {
            for j in -r..=r {
                for i in -r..=r {
                    cells.insert((c.0 + i, c.1 + j, c.2 + k));
                }
            }
        }
    }
    let mut cells: Vec<Node> = cells.into_iter().collect();
    // A fixed order, so that the vertex numbering does not depend on the hash.
    cells.sort_unstable();
    let nodes: HashSet<Node> = cells
        .iter()
        .flat_map(|&n| (0..8).map(move |c| corner(n, c)))
        .collect();
    let mut nodes: Vec<Node> = nodes.into_iter().collect();
    nodes.sort_unstable();
    let values: Vec<f64> = nodes.par_iter().map(|&n| f(&at(n)) - level).collect();
    let value: HashMap<Node, f64> = nodes.into_iter().zip(values).collect();

    let mut out = Triangulation::default();
    let mut on_edge: HashMap<(Node, Node), usize> = HashMap::new();
    let mut vertex = |a: Node, b: Node, out: &mut Triangulation| -> usize {
        let key = if a < b { (a, b) } else { (b, a) };
        *on_edge.entry(key).or_insert_with(|| {
            let (fa, fb) = (value[&key.0], value[&key.1]);
            let t = fa / (fa - fb);
            out.vertices.push(at(key.0) + (at(key.1) - at(key.0)) * t);
            out.vertices.len() - 1
        })
    };
    for &cell in &cells {
        let v: [f64; 8] = std::array::from_fn(|c| value[&corner(cell, c)]);
        if v.iter().all(|&x| x > 0.0) || v.iter().all(|&x| x <= 0.0) {
            continue;
        }
        for tet in TETS {
            let n: [Node; 4] = tet.map(|c| corner(cell, c));
            let inside: Vec<usize> = (0..4).filter(|&k| v[tet[k]] > 0.0).collect();
            let outside: Vec<usize> = (0..4).filter(|&k| v[tet[k]] <= 0.0).collect();
            if inside.is_empty() || outside.is_empty() {
                continue;
            }
            let centre =
                |ks: &[usize]| ks.iter().map(|&k| at(n[k])).sum::<Vector<3>>() / ks.len() as f64;
            let outward = centre(&outside) - centre(&inside);
            let mut polygon: Vec<usize> = Vec::new();
            match (inside.len(), outside.len()) {
                (1, _) => {
                    for &o in &outside {
                        polygon.push(vertex(n[inside[0]], n[o], &mut out));
                    }
                }
                (_, 1) => {
                    for &i in &inside {
                        polygon.push(vertex(n[i], n[outside[0]], &mut out));
                    }
                }
                _ => {
                    let (i0, i1, o0, o1) = (inside[0], inside[1], outside[0], outside[1]);
                    polygon.push(vertex(n[i0], n[o0], &mut out));
                    polygon.push(vertex(n[i0], n[o1], &mut out));
                    polygon.push(vertex(n[i1], n[o1], &mut out));
                    polygon.push(vertex(n[i1], n[o0], &mut out));
                }
            }
            for k in 1..polygon.len() - 1 {
                let mut t = [polygon[0], polygon[k], polygon[k + 1]];
                let [a, b, c] = t.map(|i| out.vertices[i]);
                if (b - a).cross(&(c - a)).dot(&outward) < 0.0 {
                    t.swap(1, 2);
                }
                out.triangles.push(t);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sphere's level set: closed (every edge in two triangles), on the sphere, oriented
    /// outward, with its area within 1% at a tenth of the radius.
    #[test]
    fn a_sphere_is_closed_outward_and_of_the_right_area() {
        let r = 1.0;
        let f = |x: &Vector<3>| r - x.norm();
        let seeds: Vec<Vector<3>> = (0..200)
            .map(|k| {
                let z = -1.0 + (2 * k + 1) as f64 / 200.0;
                let phi = k as f64 * 2.399_963;
                let s = (1.0 - z * z).sqrt();
                Vector::<3>::new(s * phi.cos(), s * phi.sin(), z) * r
            })
            .collect();
        let tri = isosurface_near(f, &seeds, 0.1, 0.3, 0.0);
        let area = tri.area();
        let exact = 4.0 * std::f64::consts::PI * r * r;
        assert!((area / exact - 1.0).abs() < 0.01, "{area} against {exact}");
        let mut edges: HashMap<(usize, usize), usize> = HashMap::new();
        for t in &tri.triangles {
            for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
                *edges.entry((a.min(b), a.max(b))).or_default() += 1;
            }
            let [a, b, c] = t.map(|i| tri.vertices[i]);
            let n = (b - a).cross(&(c - a));
            // Slivers where the level passes through a node have no direction to check.
            if n.norm() > 1e-12 {
                assert!(n.dot(&((a + b + c) / 3.0)) > 0.0, "outward: {n:?} at {a:?}");
            }
        }
        assert!(edges.values().all(|&k| k == 2), "closed");
        for v in &tri.vertices {
            assert!((v.norm() - r).abs() < 0.01, "{}", v.norm());
        }
    }
}
