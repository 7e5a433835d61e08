//! Marching tetrahedra for the reconstructed interface in 3D: the triangles of a level set of a
//! field, sampled on a sparse grid in the cells it crosses only (the 3D counterpart of
//! [`super::contour::colour_contour_near`]).
//!
//! Tetrahedra rather than marching cubes: six tetrahedra around each cube's main diagonal have no
//! ambiguous case, so the surface is closed and consistent between neighbouring cubes without a
//! case table.

use crate::Vector;
use crate::neighbors::CellGrid;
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

/// The two grids of [`extrapolated_area`], in particle spacings.
pub const AREA_GRIDS: [f64; 2] = [1.5, 2.0];

/// The area of a level set from its triangulations `surface(g)` on the two grids
/// [`AREA_GRIDS`], extrapolated to `g = 0` by their `g^2` error (Richardson). Flat triangles
/// under a curved surface miss about `0.1 g^2` of the integral of the squared total curvature;
/// the extrapolation removes it. Measured on the reconstruction of lattice spheres
/// (R/dx 6, 10, 20) and 2:1:1 ellipsoids, against the extrapolation from grids of a half and one
/// spacing: within 0.09%, 0.016% and 0.001%, at an eighth of its cost; grids of 1 and 1.5
/// spacings are within 0.04% at twice the cost, grids of 2 and 3 within 0.44%.
pub fn extrapolated_area(surface: impl Fn(f64) -> Triangulation + Sync, spacing: f64) -> f64 {
    let [g1, g2] = AREA_GRIDS.map(|g| g * spacing);
    let (a1, a2) = rayon::join(|| surface(g1).area(), || surface(g2).area());
    a1 + (a1 - a2) / ((g2 / g1).powi(2) - 1.0)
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

/// The most cells a level set is followed through (about 2 GB of samples).
const MAX_CELLS: usize = 20_000_000;

fn corner(n: Node, c: usize) -> Node {
    (
        n.0 + (c & 1) as i64,
        n.1 + ((c >> 1) & 1) as i64,
        n.2 + ((c >> 2) & 1) as i64,
    )
}

/// The level set `f = level` through the cells of the seeds, followed from cell to cell across
/// every face on which it crosses, on a grid of spacing `spacing` whose nodes are multiples of
/// it. Only the crossed cells are sampled: on a reconstructed sphere of R/dx 10 half the time of
/// sampling every cell within `h` of the band particles. The seeds must lie on the level set
/// (data points, projected particles); a component with no seed in a crossed cell is not found,
/// and the following stops after 20 million cells. `f` above the level is inside. For an `f`
/// known only near the seeds (a fit to data), [`isosurface_near`] bounds the following.
pub fn isosurface_following(
    f: impl Fn(&Vector<3>) -> f64 + Sync,
    seeds: &[Vector<3>],
    spacing: f64,
    level: f64,
) -> Triangulation {
    follow(f, seeds, spacing, level, |_| true)
}

/// [`isosurface_following`] through the cells whose centre lies within `reach` of a seed only.
/// A fit is known near its data points: away from them a fit gone wild (a broken-up drop's) can
/// have a level set without end, and following it exhausted 23.7 GB before the count bound
/// stopped it. Here the work is bounded by the seeds' neighbourhood whatever `f` does there.
pub fn isosurface_near(
    f: impl Fn(&Vector<3>) -> f64 + Sync,
    seeds: &[Vector<3>],
    spacing: f64,
    level: f64,
    reach: f64,
) -> Triangulation {
    let grid = CellGrid::new(seeds, reach);
    let half = Vector::<3>::repeat(0.5 * spacing);
    follow(f, seeds, spacing, level, |n: Node| {
        let centre = Vector::<3>::new(n.0 as f64, n.1 as f64, n.2 as f64) * spacing + half;
        grid.any_near(seeds, &centre, reach)
    })
}

/// The following of [`isosurface_following`] through the cells `keep` accepts (and the seeds').
fn follow(
    f: impl Fn(&Vector<3>) -> f64 + Sync,
    seeds: &[Vector<3>],
    spacing: f64,
    level: f64,
    keep: impl Fn(Node) -> bool,
) -> Triangulation {
    let at = |n: Node| Vector::<3>::new(n.0 as f64, n.1 as f64, n.2 as f64) * spacing;
    // A level set without end (a fit gone wild where `keep` accepts everything) stops at a
    // number of cells far above any interface's.
    let mut visited: HashSet<Node> = HashSet::new();
    let mut frontier: Vec<Node> = Vec::new();
    for x in seeds {
        let c = (x / spacing).map(f64::floor);
        let c = (c.x as i64, c.y as i64, c.z as i64);
        if visited.insert(c) {
            frontier.push(c);
        }
    }
    let mut value: HashMap<Node, f64> = HashMap::new();
    let mut crossed: Vec<Node> = Vec::new();
    // A seed on a node or a face may sit in a cell the surface only touches; the first round
    // looks around such cells once.
    let mut first = true;
    while !frontier.is_empty() {
        let mut fresh: Vec<Node> = frontier
            .iter()
            .flat_map(|&n| (0..8).map(move |c| corner(n, c)))
            .filter(|n| !value.contains_key(n))
            .collect();
        fresh.sort_unstable();
        fresh.dedup();
        let values: Vec<f64> = fresh.par_iter().map(|&n| f(&at(n)) - level).collect();
        value.extend(fresh.into_iter().zip(values));
        let mut next = Vec::new();
        for &cell in &frontier {
            let v: [f64; 8] = std::array::from_fn(|c| value[&corner(cell, c)]);
            if v.iter().all(|&x| x > 0.0) || v.iter().all(|&x| x <= 0.0) {
                if first {
                    for d in 0..27 {
                        let nb = (
                            cell.0 + d % 3 - 1,
                            cell.1 + (d / 3) % 3 - 1,
                            cell.2 + d / 9 - 1,
                        );
                        if visited.len() < MAX_CELLS
                            && !visited.contains(&nb)
                            && keep(nb)
                            && visited.insert(nb)
                        {
                            next.push(nb);
                        }
                    }
                }
                continue;
            }
            crossed.push(cell);
            // Each face as (axis, side): its four corners are those with that bit equal to side.
            for axis in 0..3 {
                for side in 0..2 {
                    let on_face = (0..8).filter(|c| (c >> axis) & 1 == side);
                    let (mut above, mut below) = (false, false);
                    for c in on_face {
                        if v[c] > 0.0 {
                            above = true;
                        } else {
                            below = true;
                        }
                    }
                    if !(above && below) {
                        continue;
                    }
                    let d = if side == 1 { 1 } else { -1 };
                    let nb = match axis {
                        0 => (cell.0 + d, cell.1, cell.2),
                        1 => (cell.0, cell.1 + d, cell.2),
                        _ => (cell.0, cell.1, cell.2 + d),
                    };
                    if visited.len() < MAX_CELLS
                        && !visited.contains(&nb)
                        && keep(nb)
                        && visited.insert(nb)
                    {
                        next.push(nb);
                    }
                }
            }
        }
        frontier = next;
        first = false;
    }
    // A fixed order, so that the vertex numbering does not depend on the seeds' order.
    crossed.sort_unstable();
    triangulate(&crossed, &value, spacing)
}

/// Marching tetrahedra over `cells`, whose corners' `f - level` are in `value`.
fn triangulate(cells: &[Node], value: &HashMap<Node, f64>, spacing: f64) -> Triangulation {
    let at = |n: Node| Vector::<3>::new(n.0 as f64, n.1 as f64, n.2 as f64) * spacing;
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
    for &cell in cells {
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
        let tri = isosurface_following(f, &seeds, 0.1, 0.0);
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

    /// One seed on a component is enough: the surface is followed around the whole sphere, and
    /// a second sphere with no seed of its own is not found; seeded, it is.
    #[test]
    fn one_seed_finds_its_whole_component_and_only_it() {
        let c2 = Vector::<3>::new(3.0, 0.0, 0.0);
        let f = |x: &Vector<3>| (1.0 - x.norm()).max(1.0 - (x - c2).norm());
        let one = isosurface_following(f, &[Vector::<3>::new(1.0, 0.0, 0.0)], 0.1, 0.0);
        let exact = 4.0 * std::f64::consts::PI;
        assert!((one.area() / exact - 1.0).abs() < 0.01, "{}", one.area());
        assert!(one.vertices.iter().all(|v| v.norm() < 1.01));
        let seeds = [
            Vector::<3>::new(-1.0, 0.0, 0.0),
            c2 + Vector::<3>::new(0.0, 0.0, 1.0),
        ];
        let both = isosurface_following(f, &seeds, 0.1, 0.0);
        assert!(
            (both.area() / (2.0 * exact) - 1.0).abs() < 0.01,
            "{}",
            both.area()
        );
    }

    /// A level set without end (planes of `sin x sin y sin z = 0` every unit) seeded along a row
    /// is followed only through the cells near the seeds: every vertex lies within the
    /// reach and a cell's diagonal of a seed, and the part near the seeds is all there.
    #[test]
    fn a_level_set_without_end_is_followed_near_the_seeds_only() {
        // Off the grid's nodes, so that no plane runs through them.
        let s = 0.0123;
        let f = |x: &Vector<3>| {
            let pi = std::f64::consts::PI;
            (pi * (x.x + s)).sin() * (pi * (x.y + s)).sin() * (pi * (x.z + s)).sin()
        };
        let seeds: Vec<Vector<3>> = (0..20)
            .map(|k| Vector::<3>::new(0.05 * k as f64, 0.3, -s))
            .collect();
        let (spacing, reach) = (0.05, 0.5);
        let tri = isosurface_near(f, &seeds, spacing, 0.0, reach);
        let far = reach + 3f64.sqrt() * spacing;
        for v in &tri.vertices {
            let d = seeds
                .iter()
                .map(|s| (v - s).norm())
                .fold(f64::MAX, f64::min);
            assert!(d <= far, "vertex {v:?} is {d} from the seeds");
        }
        // The seeds' plane within the reach of their row: a stadium of area
        // 2 reach (row length) + pi reach^2 (1.74; the cells reach a little beyond: 1.77).
        let on_plane: f64 = tri
            .triangles
            .iter()
            .filter(|t| {
                t.iter()
                    .all(|&i| (tri.vertices[i].z + s).abs() < 0.5 * spacing)
            })
            .map(|t| {
                let [a, b, c] = t.map(|i| tri.vertices[i]);
                0.5 * (b - a).cross(&(c - a)).norm()
            })
            .sum();
        let stadium = 2.0 * reach * 0.95 + std::f64::consts::PI * reach * reach;
        assert!(
            on_plane > 0.95 * stadium && on_plane < 1.1 * stadium,
            "{on_plane} against {stadium}"
        );
    }

    /// The extrapolated area of spheres of radius 6, 10 and 20 spacings, centred on a node and
    /// off it, is within 0.15%, 0.03% and 0.01% of `4 pi R^2`, where the coarser of its two grids
    /// alone is 2-3%, 1% and 0.3% short.
    #[test]
    fn the_extrapolated_area_removes_the_grid_error() {
        for (r, bound) in [(6.0, 1.5e-3), (10.0, 3e-4), (20.0, 1e-4)] {
            for c in [Vector::<3>::zeros(), Vector::<3>::new(0.31, 0.17, 0.53)] {
                let f = move |x: &Vector<3>| r - (x - c).norm();
                let seeds = [c + Vector::<3>::new(0.0, 0.0, r)];
                let exact = 4.0 * std::f64::consts::PI * r * r;
                let coarse = isosurface_following(f, &seeds, AREA_GRIDS[1], 0.0).area();
                let area = extrapolated_area(|g| isosurface_following(f, &seeds, g, 0.0), 1.0);
                eprintln!(
                    "R {r}, centre {c:?}: coarse grid {:+.3}%, extrapolated {:+.4}%",
                    100.0 * (coarse / exact - 1.0),
                    100.0 * (area / exact - 1.0)
                );
                assert!(
                    (area / exact - 1.0).abs() < bound,
                    "R {r}: {area} vs {exact}"
                );
                assert!(coarse < exact * (1.0 - 10.0 * bound), "R {r}: {coarse}");
            }
        }
    }
}
